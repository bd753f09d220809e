#!/usr/bin/python3
"""The daemons' /metrics scraped by a real Prometheus (docs/monitoring.md).

The test starts, on loopback with ports the system picks, a mural-coordinator
(--http-listen 127.0.0.1:0) and a mural-worker (--metrics-listen 127.0.0.1:0), then the real
`prometheus` binary with a scrape config for both (a 1 s interval, its own
--storage.tsdb.path in a temporary directory, --web.listen-address on a free loopback port).
It submits a small Singlepass job with `mural job submit`, waits for it to end done, and asks
Prometheus' HTTP API (/api/v1/query) for
  * up of both targets: 1;
  * sum(mural_trials_accepted_total): the job's trials (the totals of `mural job status`),
    once Prometheus has scraped after the job's end;
  * sum(mural_worker_trials_total): at least that many (a trial may run twice);
  * sum(mural_worker_simulated_cycles_total) > 0 and a trial-duration histogram count;
and runs `promtool check metrics` on the text of both endpoints (it must pass).
It also checks the HTTP side of the coordinator on its own: HTTPS with --tls-cert/--tls-key
(a self-signed certificate made with openssl; plaintext HTTP on that port fails), and a
non-loopback --http-listen without TLS refused with exit 2 and the reason.

Everything it starts it stops by PID (SIGTERM, then SIGKILL after 10 s). Without prometheus,
promtool or openssl it exits 77 (ctest: skipped) and says why. Every wait has a timeout; on
failure the daemons' logs are printed.

usage: prometheus_test.py MURAL MURAL_COORDINATOR MURAL_WORKER   (from the repository root)
"""

import json
import os
import re
import shutil
import signal
import socket
import ssl
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from daemon import Daemon, Failure  # noqa: E402

SKIP = 77
SPEC = "plans/experiments/singlepass.textpb"
SCALE = "0.02"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def fetch(url, context=None, timeout=10):
    with urllib.request.urlopen(url, timeout=timeout, context=context) as r:
        return r.status, r.headers.get("Content-Type", ""), r.read().decode()


def query(prometheus, expr):
    """The value of an instant query's single result, or None when it has none."""
    url = f"http://{prometheus}/api/v1/query?" + urllib.parse.urlencode({"query": expr})
    _, _, body = fetch(url)
    data = json.loads(body)
    if data.get("status") != "success":
        raise Failure(f"query {expr!r}: {body}")
    result = data["data"]["result"]
    if not result:
        return None
    if len(result) != 1:
        raise Failure(f"query {expr!r}: {len(result)} series, not one: {body}")
    return float(result[0]["value"][1])


def poll(what, probe, timeout=60):
    """probe() until it returns something true, up to `timeout` s; its last value otherwise."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        last = probe()
        if last:
            return last
        time.sleep(0.5)
    raise Failure(f"{what}: not within {timeout} s (last: {last!r})")


def promtool_check(text, what):
    r = subprocess.run(["promtool", "check", "metrics"], input=text, capture_output=True,
                       text=True, timeout=60)
    if r.returncode != 0:
        raise Failure(f"promtool check metrics on {what}: exit {r.returncode}: "
                      f"{r.stdout}{r.stderr}")
    print(f"promtool check metrics: {what}: ok")


class Test:
    def __init__(self, mural, coordinator, worker, directory):
        self.mural, self.coordinator_bin, self.worker_bin = mural, coordinator, worker
        self.dir = directory
        self.daemons = []
        for name in ("user", "worker"):
            with open(self.path(name + ".token"), "w") as f:
                f.write(f"{name}-token-for-the-prometheus-test\n")

    def path(self, name):
        return os.path.join(self.dir, name)

    def start(self, name, argv):
        d = Daemon(name, argv, self.dir)
        self.daemons.append(d)
        return d

    def coordinator_args(self, db, extra):
        return [self.coordinator_bin, "--listen", "127.0.0.1:0", "--db", self.path(db),
                "--user-token-file", self.path("user.token"),
                "--worker-token-file", self.path("worker.token")] + extra

    def job(self, args, address):
        r = subprocess.run([self.mural, "job"] + args + ["--coordinator", address,
                                                         "--token-file", self.path("user.token")],
                           capture_output=True, text=True, timeout=60)
        if r.returncode != 0:
            raise Failure(f"mural job {' '.join(args)}: exit {r.returncode}: {r.stderr}")
        return r.stdout.strip()

    def scraped_job(self):
        coordinator = self.start("coordinator", self.coordinator_args(
            "coordinator.db", ["--http-listen", "127.0.0.1:0"]))
        address = coordinator.wait_for(r"listening on (127\.0\.0\.1:\d+)").group(1)
        http = coordinator.wait_for(r"http on (127\.0\.0\.1:\d+)").group(1)
        worker = self.start("worker", [
            self.worker_bin, "--coordinator", address, "--token-file", self.path("worker.token"),
            "--threads", "2", "--metrics-listen", "127.0.0.1:0"])
        worker_http = worker.wait_for(r"metrics on (127\.0\.0\.1:\d+)").group(1)
        worker.wait_for(r"registered with")

        web = f"127.0.0.1:{free_port()}"
        with open(self.path("prometheus.yml"), "w") as f:
            f.write(f"""global:
  scrape_interval: 1s
  scrape_timeout: 1s
scrape_configs:
  - job_name: mural-coordinator
    static_configs:
      - targets: ["{http}"]
  - job_name: mural-worker
    static_configs:
      - targets: ["{worker_http}"]
""")
        prometheus = self.start("prometheus", [
            "prometheus", "--config.file", self.path("prometheus.yml"),
            "--storage.tsdb.path", self.path("tsdb"), "--web.listen-address", web])
        prometheus.wait_for(r"Server is ready to receive web requests")
        for job in ("mural-coordinator", "mural-worker"):
            poll(f"up of {job}", lambda: query(web, f'up{{job="{job}"}}') == 1)
        print(f"prometheus on {web} scrapes {http} and {worker_http}")

        job_id = self.job(["submit", SPEC, "--scale", SCALE], address).split()[-1]
        status = poll(f"job {job_id} ending", lambda: (
            lambda s: s if re.search(r": (done|failed|cancelled)", s) else None)(
                self.job(["status", job_id], address)), timeout=240)
        print(status)
        if ": done" not in status:
            raise Failure(f"job {job_id} did not end done: {status}")
        trials = sum(int(total) for total in re.findall(r"\b\d+/(\d+)", status))
        if trials <= 0:
            raise Failure(f"no trial counts in {status!r}")

        # Scrapes after the job's end show every accepted trial.
        accepted = poll("sum(mural_trials_accepted_total) reaching the job's trials",
                        lambda: (lambda v: v if v == trials else None)(
                            query(web, "sum(mural_trials_accepted_total)")), timeout=30)
        print(f"sum(mural_trials_accepted_total) = {accepted:g} = the job's {trials} trials")
        ran = poll("sum(mural_worker_trials_total)", lambda: (
            lambda v: v if v is not None and v >= trials else None)(
                query(web, "sum(mural_worker_trials_total)")), timeout=30)
        print(f"sum(mural_worker_trials_total) = {ran:g}")
        for expr, want in (("sum(mural_worker_simulated_cycles_total)", 0),
                           ("sum(mural_worker_trial_duration_seconds_count)", trials - 1),
                           ("sum(mural_sqlite_commit_duration_seconds_count)", 0),
                           ('sum(mural_rpc_duration_seconds_count{method='
                            '"/mural.v1.WorkerService/ReportResults",code="OK"})', 0),
                           ("mural_leases_granted_total", 0),
                           ('mural_jobs{state="done"}', 0),
                           ("process_resident_memory_bytes{job=\"mural-coordinator\"}", 0)):
            got = poll(expr, lambda: query(web, expr), timeout=30)
            if not got > want:
                raise Failure(f"{expr} = {got}, expected more than {want}")
            print(f"{expr} = {got:g}")

        for what, url in (("the coordinator's /metrics", f"http://{http}/metrics"),
                          ("the worker's /metrics", f"http://{worker_http}/metrics")):
            code, content_type, text = fetch(url)
            if code != 200 or not content_type.startswith("text/plain; version=0.0.4"):
                raise Failure(f"{what}: HTTP {code}, Content-Type {content_type!r}")
            promtool_check(text, what)

        for d in (prometheus, worker, coordinator):
            code = d.stop()
            if code != 0:
                raise Failure(f"{d.name} exited {code} on SIGTERM")

    def https(self):
        r = subprocess.run([
            "openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1",
            "-nodes", "-keyout", self.path("server.key"), "-out", self.path("server.pem"),
            "-days", "2", "-subj", "/CN=localhost", "-addext", "subjectAltName=IP:127.0.0.1"],
            capture_output=True, text=True, timeout=60)
        if r.returncode != 0:
            raise Failure(f"openssl: {r.stderr}")
        tls = ["--tls-cert", self.path("server.pem"), "--tls-key", self.path("server.key")]
        # Without TLS, HTTP beyond loopback is refused before anything starts.
        r = subprocess.run(self.coordinator_args("refused.db", ["--http-listen", "0.0.0.0:0"]),
                           capture_output=True, text=True, timeout=30)
        if r.returncode != 2 or "--http-listen 0.0.0.0:0 is not a loopback address" not in r.stderr:
            raise Failure(f"plaintext --http-listen 0.0.0.0:0: exit {r.returncode}: {r.stderr}")
        coordinator = self.start("coordinator-tls", self.coordinator_args(
            "tls.db", tls + ["--http-listen", "127.0.0.1:0"]))
        http = coordinator.wait_for(r"http on (127\.0\.0\.1:\d+) \(TLS\)").group(1)
        context = ssl.create_default_context(cafile=self.path("server.pem"))
        code, _, text = fetch(f"https://{http}/metrics", context=context)
        if code != 200 or "mural_trials_accepted_total" not in text:
            raise Failure(f"https://{http}/metrics: HTTP {code}")
        try:
            fetch(f"http://{http}/metrics", timeout=5)
            raise Failure(f"plaintext http://{http}/metrics was answered on the TLS port")
        except (OSError, ValueError) as e:
            if isinstance(e, Failure):
                raise
        print(f"https://{http}/metrics: ok; plaintext refused; 0.0.0.0 without TLS refused")
        if coordinator.stop() != 0:
            raise Failure("the TLS coordinator did not exit 0 on SIGTERM")

    def stop_all(self):
        for d in reversed(self.daemons):
            d.stop()


def main():
    if len(sys.argv) != 4:
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    for tool in ("prometheus", "promtool", "openssl"):
        if not shutil.which(tool):
            print(f"SKIP: no {tool} on PATH (Debian: apt-get install prometheus openssl; "
                  f"scripts/setup-deps installs them)")
            return SKIP
    mural, coordinator, worker = (os.path.abspath(p) for p in sys.argv[1:])
    with tempfile.TemporaryDirectory(prefix="mural-prometheus-") as directory:
        test = Test(mural, coordinator, worker, directory)
        try:
            test.scraped_job()
            test.https()
        except Failure as e:
            print(f"FAIL: {e}")
            for d in test.daemons:
                print(f"=== {d.name}\n{d.logs()}")
            return 1
        finally:
            test.stop_all()
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
