"""Processes a Python system test starts and stops by PID (tests/cluster/*_test.py).

    d = Daemon("coordinator", [binary, "--listen", "127.0.0.1:0", ...], test_dir)
    address = d.wait_for(r"listening on (127\\.0\\.0\\.1:\\d+)").group(1)
    ...
    d.stop()      # SIGTERM, then SIGKILL after 10 s; returns the exit code
    print(d.logs())

Each process's stdout and stderr go to NAME.out and NAME.err in the test's directory, so a
failing test can print the ends of both.
"""

import os
import re
import signal
import subprocess
import time


class Failure(Exception):
    """A test's failure, with what went wrong."""


class Daemon:
    """A process started here, its stdout and stderr in files of the test's directory."""

    def __init__(self, name, argv, directory):
        self.name = name
        self.out_path = os.path.join(directory, name + ".out")
        self.err_path = os.path.join(directory, name + ".err")
        with open(self.out_path, "wb") as out, open(self.err_path, "wb") as err:
            self.proc = subprocess.Popen(argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL)

    def wait_for(self, pattern, timeout=30):
        """The first match of `pattern` in its stdout (or stderr), waiting up to `timeout` s."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for path in (self.out_path, self.err_path):
                with open(path, encoding="utf-8", errors="replace") as f:
                    m = re.search(pattern, f.read())
                if m:
                    return m
            if self.proc.poll() is not None:
                raise Failure(f"{self.name} exited ({self.proc.returncode}) before {pattern!r}")
            time.sleep(0.05)
        raise Failure(f"{self.name} did not print {pattern!r} within {timeout} s")

    def stop(self):
        """SIGTERM, then SIGKILL after 10 s; the exit code."""
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.kill(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        return self.proc.returncode

    def logs(self):
        """The last 4,000 characters of its stdout and stderr."""
        text = ""
        for path in (self.out_path, self.err_path):
            with open(path, encoding="utf-8", errors="replace") as f:
                text += f"--- {os.path.basename(path)}\n{f.read()[-4000:]}\n"
        return text
