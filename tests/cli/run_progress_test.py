#!/usr/bin/python3
"""`mural run`'s progress on stderr, as a user sees it (docs/usage.md).

Runs `mural run plans/experiments/singlepass.textpb --scale 0.01` five ways and checks:
  * stderr on a pseudo-terminal (python3's pty module; 100 columns set with TIOCSWINSZ,
    TERM=xterm, a UTF-8 locale): the bars are drawn and redrawn in place (cursor up, erase
    to the end of the line), with block characters, one line per phase, no line over 99
    columns, the last drawing says done with every phase at 100%;
  * the same with LANG=C: ASCII bars ('#'), no block characters;
  * stderr a pipe: plain lines, no escape byte at all, the last progress line is the job's
    and says done;
  * on a terminal with NO_COLOR=1, and with TERM=dumb: plain lines, no escape byte;
and in every case stdout is what it was before progress bars (nothing: the summary line is
on stderr), the summary line comes last, and the files written are the same bytes.

Every run is bounded (120 s); a process still running then is killed by its PID.

usage: run_progress_test.py MURAL   (from the repository root)
"""

import fcntl
import os
import pty
import re
import struct
import subprocess
import sys
import tempfile
import termios
import threading

SPEC = "plans/experiments/singlepass.textpb"
COLUMNS = 100
TIMEOUT = 120
ESCAPE = re.compile(rb"\x1b\[[0-9;?]*[A-Za-z]")


class Failure(Exception):
    pass


def base_env(**extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("NO_COLOR", "TERM", "LANG", "LC_ALL", "LC_CTYPE", "COLUMNS")}
    env.update(extra)
    return env


def run(mural, out_dir, env, stderr_tty):
    """Runs `mural run`; returns (exit code, stdout bytes, stderr bytes)."""
    argv = [mural, "run", SPEC, "--scale", "0.01", "--threads", "2", "--out", out_dir]
    if not stderr_tty:
        p = subprocess.run(argv, stdin=subprocess.DEVNULL, capture_output=True, env=env,
                           timeout=TIMEOUT)
        return p.returncode, p.stdout, p.stderr
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, COLUMNS, 0, 0))
    p = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave,
                         env=env)
    os.close(slave)
    err = bytearray()

    def drain():
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # EIO: the last writer closed the terminal
                return
            if not chunk:
                return
            err.extend(chunk)

    reader = threading.Thread(target=drain)
    reader.start()
    try:
        out, _ = p.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
        raise Failure(f"mural run did not end within {TIMEOUT} s")
    finally:
        reader.join(TIMEOUT)
        os.close(master)
    # The terminal turns "\n" into "\r\n" (onlcr); undo it to compare lines.
    return p.returncode, out, bytes(err).replace(b"\r\n", b"\n")


def check(condition, what, err):
    if not condition:
        raise Failure(what + "\n--- stderr ---\n" + err.decode("utf-8", "replace"))


def files_of(directory):
    return {name: open(os.path.join(directory, name), "rb").read()
            for name in sorted(os.listdir(directory))}


def check_summary_last(err):
    lines = err.decode("utf-8").rstrip("\n").split("\n")
    check(re.match(r"mural run: 250 trials in .* wrote ", lines[-1]) is not None,
          "the summary line is not last", err)
    return lines[:-1]


def check_plain(err, how):
    check(b"\x1b" not in err, f"{how}: an escape byte in plain lines", err)
    lines = check_summary_last(err)
    check(lines[-1].startswith("singlepass (Singlepass, scale 0.01): done; train 50/50;"),
          f"{how}: the last progress line is not the job's, done", err)
    for phase, total in (("train", 50), ("retrieval", 50), ("search", 50), ("rl", 100)):
        check(any(l.startswith(f"{phase} {total}/{total} 100%") for l in lines),
              f"{how}: no line with {phase} complete", err)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    mural = os.path.abspath(sys.argv[1])
    with tempfile.TemporaryDirectory(prefix="run_progress_test.") as tmp:
        results = {}

        code, out, err = run(mural, f"{tmp}/tty", base_env(TERM="xterm", LANG="C.UTF-8"), True)
        check(code == 0, f"exit {code} on a terminal", err)
        results["tty"] = (out, files_of(f"{tmp}/tty"))
        check(b"\x1b[5A" in err, "no cursor-up over the five lines of the drawing", err)
        check(b"\x1b[K\n" in err, "no erase-to-end-of-line", err)
        check("█".encode() in err, "no block characters in a UTF-8 locale", err)
        # The last drawing: the text after the last cursor-up, up to the summary line.
        last = err[err.rindex(b"\x1b[5A") + len(b"\x1b[5A"):]
        frame = check_summary_last(last)
        check(len(frame) == 5, f"the last drawing has {len(frame)} lines, not 5", err)
        check(frame[0].startswith("singlepass (Singlepass, scale 0.01): done"),
              "the last drawing's header does not say done", err)
        for line, phase in zip(frame[1:], ("train", "retrieval", "search", "rl")):
            check(re.match(rf"  {phase} +\[█+\] +\d+/\d+ +100% +done", line) is not None,
                  f"the last drawing's {phase} line: {line!r}", err)
        text = ESCAPE.sub(b"", err).decode("utf-8")
        for line in text.split("\n"):
            if line.startswith("mural run: "):
                continue
            check(len(line) <= COLUMNS - 1, f"a line of {len(line)} columns: {line!r}", err)

        code, out, err = run(mural, f"{tmp}/ascii", base_env(TERM="xterm", LANG="C"), True)
        check(code == 0, f"exit {code} on a terminal, LANG=C", err)
        results["ascii"] = (out, files_of(f"{tmp}/ascii"))
        check(b"\x1b[5A" in err and b"#" in err, "LANG=C: no ASCII bars", err)
        check(not any(b >= 0x80 for b in ESCAPE.sub(b"", err).replace("—".encode(), b"")),
              "LANG=C: bytes beyond ASCII in the bars", err)

        code, out, err = run(mural, f"{tmp}/pipe", base_env(TERM="xterm", LANG="C.UTF-8"),
                             False)
        check(code == 0, f"exit {code} with stderr a pipe", err)
        results["pipe"] = (out, files_of(f"{tmp}/pipe"))
        check_plain(err, "a pipe")

        for name, env in (("no_color", base_env(TERM="xterm", LANG="C.UTF-8", NO_COLOR="1")),
                          ("dumb", base_env(TERM="dumb", LANG="C.UTF-8"))):
            code, out, err = run(mural, f"{tmp}/{name}", env, True)
            check(code == 0, f"exit {code} on a terminal, {name}", err)
            results[name] = (out, files_of(f"{tmp}/{name}"))
            check_plain(err, name)

        for name, (out, files) in results.items():
            if out != b"":
                raise Failure(f"{name}: stdout is {out!r}, not empty as before")
            if files != results["pipe"][1]:
                raise Failure(f"{name}: the files differ from the run without a terminal")
        if sorted(results["pipe"][1]) != sorted(
                ["curves.svg", "merged.mpl", "report.json", "report.md"] +
                [f"rl-{r}-{k}opp.mpl" for r in "AB" for k in range(1, 6)]):
            raise Failure(f"unexpected files: {sorted(results['pipe'][1])}")
    print("run_progress_test: ok")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Failure as e:
        print(f"run_progress_test: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
