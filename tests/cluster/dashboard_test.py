#!/usr/bin/python3
"""The coordinator's dashboard in a real headless Chromium (docs/monitoring.md#the-dashboard).

The test starts, on loopback with ports the system picks, a mural-coordinator (--http-listen
127.0.0.1:0, a user, a worker and a viewer token), submits a small Singlepass job with
`mural job submit`, starts a mural-worker with one thread once the page shows the job
waiting, and drives Debian's chromium through
chromedriver with python3-selenium:
  * a wrong token typed into the login form gets the login form again, saying why;
  * the user's token logs in (the session cookie); the job list shows the job;
  * the job page shows progress advancing (two different trial counts while it runs) and,
    for the user, a cancel button;
  * the job ends done; the success rates the page shows (three decimals) are report.json's
    (from `mural job report -o`), and the t-test table has a row per test of report.json;
  * merged.mpl downloaded by clicking the page's link (into Chromium's download directory)
    is byte for byte what `mural job download --what merged` writes;
  * the viewer's token, logged in after logging out, reads a second, running job but gets no
    cancel button, and its POST to /api/v1/jobs/ID/cancel from the page (with its session's
    CSRF token) is refused with 403; the job keeps running until the user cancels it with
    `mural job cancel`, which the viewer's page then shows. Over gRPC too: `mural job list`
    works with the viewer token, `mural job cancel` fails.
Screenshots (PNG): the job list, the job page running and done, into --screenshots DIR
(docs/images/ holds the ones docs/monitoring.md shows).

Everything it starts it stops by PID: the daemons (SIGTERM, then SIGKILL after 10 s),
chromedriver and the Chromium processes it started (after the driver's quit, any left).
Without chromium, chromedriver or selenium it exits 77 (ctest: skipped) and says why. Every
wait has a timeout; on failure the daemons' logs are printed.

usage: dashboard_test.py MURAL MURAL_COORDINATOR MURAL_WORKER [--screenshots DIR]
       (from the repository root)
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from daemon import Daemon, Failure  # noqa: E402

SKIP = 77
SPEC = "plans/experiments/singlepass.textpb"
SCALE = "0.2"  # 5,000 trials: some seconds on one thread, polled once a second
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


def until(what, probe, timeout=60, interval=0.2):
    """probe() until it returns something true, up to `timeout` s."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        try:
            last = probe()
        except Exception as e:  # the page is being redrawn: try again
            last = e
            if isinstance(e, Failure):
                raise
        else:
            if last:
                return last
        time.sleep(interval)
    raise Failure(f"{what}: not within {timeout} s (last: {last!r})")


def children(pid):
    """The PIDs of a process's children and their descendants, from /proc."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        try:
            for task in os.listdir(f"/proc/{p}/task"):
                with open(f"/proc/{p}/task/{task}/children") as f:
                    for c in f.read().split():
                        out.append(int(c))
                        todo.append(int(c))
        except OSError:
            continue
    return out


class Browser:
    """Headless Chromium under chromedriver, downloads into `downloads`."""

    def __init__(self, directory, downloads):
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
        options = webdriver.ChromeOptions()
        options.binary_location = CHROMIUM
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                    "--window-size=1280,1000", "--no-first-run", "--disable-extensions",
                    "--disable-background-networking", "--disable-sync",
                    "--disable-component-update", "--disable-default-apps",
                    f"--user-data-dir={os.path.join(directory, 'chromium-profile')}"):
            options.add_argument(arg)
        options.add_experimental_option("prefs", {
            "download.default_directory": downloads,
            "download.prompt_for_download": False,
            "safebrowsing.enabled": False,
        })
        self.service = Service(CHROMEDRIVER, log_path=os.path.join(directory, "chromedriver.log"))
        self.driver = webdriver.Chrome(service=self.service, options=options)
        self.driver.set_page_load_timeout(30)
        self.driver.execute_cdp_cmd("Page.setDownloadBehavior",
                                    {"behavior": "allow", "downloadPath": downloads})
        self.pids = [self.service.process.pid] + children(self.service.process.pid)

    def find(self, css):
        from selenium.webdriver.common.by import By
        return self.driver.find_elements(By.CSS_SELECTOR, css)

    def text(self, css):
        found = self.find(css)
        return found[0].text if found else None

    def screenshot(self, path):
        """The whole page, not only the window: the window made as tall as the page."""
        height = self.driver.execute_script(
            "return Math.max(document.body.scrollHeight, document.documentElement.scrollHeight)")
        self.driver.set_window_size(1280, min(max(height + 40, 600), 6000))
        time.sleep(0.3)
        self.driver.save_screenshot(path)
        self.driver.set_window_size(1280, 1000)
        print(f"screenshot {path}")

    def quit(self):
        pids = self.pids + children(self.service.process.pid)
        try:
            self.driver.quit()
        finally:
            for pid in reversed(pids):
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            try:
                self.service.process.wait(timeout=10)
            except Exception:
                pass


class Test:
    def __init__(self, mural, coordinator, worker, directory, screenshots):
        self.mural, self.coordinator_bin, self.worker_bin = mural, coordinator, worker
        self.dir = directory
        self.screenshots = screenshots
        self.daemons = []
        self.browser = None
        for name in ("user", "worker", "viewer"):
            with open(self.path(name + ".token"), "w") as f:
                f.write(f"{name}-token-for-the-dashboard-test\n")
        self.tokens = {name: f"{name}-token-for-the-dashboard-test"
                       for name in ("user", "worker", "viewer")}

    def path(self, name):
        return os.path.join(self.dir, name)

    def start(self, name, argv):
        d = Daemon(name, argv, self.dir)
        self.daemons.append(d)
        return d

    def start_worker(self):
        worker = self.start("worker", [
            self.worker_bin, "--coordinator", self.address, "--token-file",
            self.path("worker.token"), "--threads", "1", "--name", "dashboard-test-worker"])
        worker.wait_for(r"registered with")
        return worker

    def job(self, args, token="user", check=True):
        r = subprocess.run([self.mural, "job"] + args + ["--coordinator", self.address,
                                                         "--token-file", self.path(token + ".token")],
                           capture_output=True, text=True, timeout=120)
        if check and r.returncode != 0:
            raise Failure(f"mural job {' '.join(args)}: exit {r.returncode}: {r.stderr}")
        return r

    def api(self, path, token, method="GET"):
        """(HTTP status, parsed JSON body) of an API call with a bearer token."""
        req = urllib.request.Request(f"{self.base}{path}", method=method,
                                     data=b"" if method == "POST" else None,
                                     headers={"Authorization": f"Bearer {self.tokens[token]}"})
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())

    def shot(self, name):
        if self.screenshots:
            self.browser.screenshot(os.path.join(self.screenshots, name))

    def login(self, token):
        from selenium.webdriver.common.by import By
        d = self.browser.driver
        d.get(f"{self.base}/login")
        field = d.find_element(By.ID, "token")
        field.clear()
        field.send_keys(token)
        d.find_element(By.ID, "login-submit").click()

    def run(self):
        coordinator = self.start("coordinator", [
            self.coordinator_bin, "--listen", "127.0.0.1:0", "--http-listen", "127.0.0.1:0",
            "--db", self.path("coordinator.db"), "--user-token-file", self.path("user.token"),
            "--worker-token-file", self.path("worker.token"),
            "--viewer-token-file", self.path("viewer.token")])
        self.address = coordinator.wait_for(r"listening on (127\.0\.0\.1:\d+)").group(1)
        http = coordinator.wait_for(r"http on (127\.0\.0\.1:\d+)").group(1)
        self.base = f"http://{http}"
        print(f"coordinator {self.address}, dashboard {self.base}")

        downloads = self.path("downloads")
        os.makedirs(downloads)
        self.browser = Browser(self.dir, downloads)
        b = self.browser

        # A wrong token: the login form again, with the reason.
        self.login("not-a-token-anyone-knows-0123")
        until("the login page saying why", lambda: "unknown token" in (b.text("#login-error") or ""))
        if b.find("#jobs") or not b.find("form#login"):
            raise Failure("a wrong token did not get the login page")
        d = b.driver
        d.get(f"{self.base}/")
        if not b.find("form#login"):
            raise Failure("/ without a session did not show the login form")
        print("wrong token: the login page (unknown token)")

        job_id = self.job(["submit", SPEC, "--scale", SCALE]).stdout.split()[-1]
        self.login(self.tokens["user"])
        until("the job in the list", lambda: b.find(f'#jobs tr[data-job="{job_id}"]'))
        until("the user's role shown", lambda: b.text("#who") == "logged in as user")

        # The worker starts once the page shows the job waiting, so the page sees it move
        # however fast the trials run.
        d.get(f"{self.base}/#/jobs/{job_id}")
        until("the job page waiting in training", lambda: b.text("#job-state") == "training"
              and (b.text("#job-done") or "").startswith("0 /"))
        worker = self.start_worker()
        first = until("a trial count on the job page", lambda: (
            lambda t: t if t and not t.startswith("0 /") else None)(b.text("#job-done")))
        if b.text("#job-state") in ("done", "failed", "cancelled"):
            raise Failure(f"the job ended before the page showed it running ({first})")
        if not b.find("#cancel"):
            raise Failure("the user's page has no cancel button for a running job")
        second = until("progress advancing", lambda: (
            lambda t: t if t and t != first else None)(b.text("#job-done")), timeout=120)
        print(f"progress advances: {first!r} then {second!r}")
        d.get(f"{self.base}/#/")
        until("progress in the list", lambda: "/" in (b.text(f'#jobs tr[data-job="{job_id}"]') or ""))
        until("the worker in the list", lambda: "dashboard-test-worker" in (b.text("#workers") or ""))
        self.shot("dashboard-jobs.png")
        d.get(f"{self.base}/#/jobs/{job_id}")
        # The running page once RL has begun (its curves drawn), if the job is still running.
        until("RL under way or the job ended", lambda: b.find("#curves polyline")
              or b.text("#job-state") in ("done", "failed", "cancelled"), timeout=240)
        if b.text("#job-state") not in ("done", "failed", "cancelled"):
            self.shot("dashboard-job-running.png")

        until("the job done with its report", lambda: b.text("#job-state") == "done"
              and b.find("#success-rates"), timeout=300)
        if b.find("#cancel"):
            raise Failure("a done job still has a cancel button")

        report_dir = self.path("report")
        self.job(["report", job_id, "-o", report_dir])
        with open(os.path.join(report_dir, "report.json")) as f:
            report = json.load(f)
        compared = 0
        for mode, by_count in report["success_rate"].items():
            for k, v in by_count.items():
                cell = b.find(f'#success-rates span.rate[data-mode="{mode}"][data-k="{k}"]')
                if not cell:
                    raise Failure(f"no success rate for {mode} with {k} opponents on the page")
                if cell[0].text != f"{v:.3f}":
                    raise Failure(f"{mode}, {k} opponents: the page shows {cell[0].text}, "
                                  f"report.json has {v}")
                compared += 1
        if compared != 15:
            raise Failure(f"compared {compared} success rates, not 3 modes x 5 counts")
        rows = len(b.find("#t-tests tbody tr"))
        if rows != len(report["t_tests"]) or rows == 0:
            raise Failure(f"the t-test table has {rows} rows, report.json {len(report['t_tests'])}")
        if not b.find("#report-md table") or not b.find("#cases tbody tr"):
            raise Failure("no rendered report.md or cases table on the done job's page")
        print(f"done: the page's {compared} success rates and {rows} t-tests are report.json's")
        self.shot("dashboard-job-done.png")

        # merged.mpl through the page, against `mural job download`.
        b.find("#dl-merged")[0].click()
        got = os.path.join(downloads, "merged.mpl")
        until("merged.mpl downloaded", lambda: os.path.exists(got) and not any(
            n.endswith(".crdownload") for n in os.listdir(downloads)), timeout=30)
        self.job(["download", job_id, "--what", "merged", "-o", self.path("cli")])
        with open(got, "rb") as f1, open(self.path("cli/merged.mpl"), "rb") as f2:
            page_bytes, cli_bytes = f1.read(), f2.read()
        if page_bytes != cli_bytes or not cli_bytes:
            raise Failure(f"merged.mpl from the page ({len(page_bytes)} bytes) is not "
                          f"`mural job download`'s ({len(cli_bytes)} bytes)")
        print(f"merged.mpl from the page = `mural job download`'s, {len(cli_bytes)} bytes")

        # The viewer: reads a running job, cannot cancel it. No worker runs it, so it is still
        # running when the user cancels it.
        if worker.stop() != 0:
            raise Failure(f"the worker exited {worker.proc.returncode} on SIGTERM")
        b.find("#logout")[0].click()
        until("the login page after logging out", lambda: b.find("form#login"))
        second_job = self.job(["submit", SPEC, "--scale", SCALE]).stdout.split()[-1]
        self.login(self.tokens["viewer"])
        until("the viewer's role shown", lambda: b.text("#who") == "logged in as viewer")
        d.get(f"{self.base}/#/jobs/{second_job}")
        until("the second job shown running", lambda: b.text("#job-state") in (
            "submitted", "training", "merging", "application"))
        if b.find("#cancel"):
            raise Failure("the viewer's page has a cancel button")
        status = d.execute_async_script("""
            const done = arguments[arguments.length - 1];
            fetch('/api/v1/session').then((r) => r.json()).then((s) =>
              fetch('/api/v1/jobs/' + arguments[0] + '/cancel',
                    {method: 'POST', headers: {'X-CSRF-Token': s.csrf}}))
              .then((r) => done(r.status), (e) => done(String(e)));""", second_job)
        if status != 403:
            raise Failure(f"the viewer's cancel POST from the page: {status}, not 403")
        code, body = self.api(f"/api/v1/jobs/{second_job}/cancel", "viewer", method="POST")
        if code != 403 or body["error"]["status"] != "PERMISSION_DENIED":
            raise Failure(f"the viewer's cancel POST with its bearer token: {code} {body}")
        if self.job(["cancel", second_job], token="viewer", check=False).returncode == 0:
            raise Failure("`mural job cancel` with the viewer token succeeded")
        listed = self.job(["list"], token="viewer").stdout
        if f"{second_job}" not in listed:
            raise Failure(f"`mural job list` with the viewer token: {listed!r}")
        code, job = self.api(f"/api/v1/jobs/{second_job}", "viewer")
        if code != 200 or job["state"] in ("JOB_STATE_CANCELLED", "JOB_STATE_DONE"):
            raise Failure(f"job {second_job} after the viewer's attempts: {code} {job.get('state')}")
        print("viewer: no cancel button; its POSTs 403, `mural job cancel` refused; job runs on")
        self.job(["cancel", second_job])
        until("the viewer's page showing the cancel", lambda: b.text("#job-state") == "cancelled")
        print(f"job {second_job} cancelled by the user; the viewer's page shows it")

        # §6.1 item 2: a job with refinement rounds shows the round its progress is of, and
        # links each round's plan once done.
        b.find("#logout")[0].click()
        until("the login page after logging out", lambda: b.find("form#login"))
        with open(SPEC) as f:
            spec = f.read().replace('plan_file: "../library/',
                                    f'plan_file: "{os.path.abspath("plans/library")}/')
        refine_spec = self.path("refine.textpb")
        with open(refine_spec, "w") as f:
            f.write(spec + "refine_rounds: 2\n")
        refine_job = self.job(["submit", refine_spec, "--scale", "0.1"]).stdout.split()[-1]
        self.login(self.tokens["user"])
        until("the user's role shown again", lambda: b.text("#who") == "logged in as user")
        d.get(f"{self.base}/#/jobs/{refine_job}")
        until("the refinement job's page at round 0", lambda: b.text("#job-round") == "0 of 2")
        worker = self.start_worker()
        rounds_seen = set()

        def round_or_done():
            shown = b.text("#job-round")
            if shown:
                rounds_seen.add(shown)
            return b.text("#job-state") == "done"
        until("the refinement job done", round_or_done, timeout=300)
        if not rounds_seen & {"1 of 2", "2 of 2"}:
            raise Failure(f"the page never showed a refinement round under way: {rounds_seen}")
        until("each round's plan linked", lambda: b.find("#dl-refined-1") and b.find("#dl-refined-2"))
        print(f"refinement job {refine_job}: the page showed rounds {sorted(rounds_seen)} and "
              "links refined-1.mpl and refined-2.mpl")
        if worker.stop() != 0:
            raise Failure(f"the worker exited {worker.proc.returncode} on SIGTERM")

        b.quit()
        self.browser = None
        for dmn in (coordinator,):
            code = dmn.stop()
            if code != 0:
                raise Failure(f"{dmn.name} exited {code} on SIGTERM")

    def stop_all(self):
        if self.browser:
            self.browser.quit()
        for d in reversed(self.daemons):
            d.stop()


def main():
    args = sys.argv[1:]
    screenshots = None
    if "--screenshots" in args:
        i = args.index("--screenshots")
        screenshots = os.path.abspath(args[i + 1])
        del args[i:i + 2]
    if len(args) != 3:
        print(__doc__.strip().splitlines()[-2].strip(), file=sys.stderr)
        return 2
    for tool in (CHROMIUM, CHROMEDRIVER):
        if not os.access(tool, os.X_OK):
            print(f"SKIP: no {tool} (Debian: apt-get install chromium chromium-driver; "
                  f"scripts/setup-deps installs them)")
            return SKIP
    try:
        import selenium  # noqa: F401
    except ImportError:
        print("SKIP: no python3-selenium (scripts/setup-deps installs it)")
        return SKIP
    if screenshots:
        os.makedirs(screenshots, exist_ok=True)
    mural, coordinator, worker = (os.path.abspath(p) for p in args)
    with tempfile.TemporaryDirectory(prefix="mural-dashboard-") as directory:
        test = Test(mural, coordinator, worker, directory, screenshots)
        try:
            test.run()
        except Exception as e:
            print(f"FAIL: {type(e).__name__}: {e}")
            for d in test.daemons:
                print(f"=== {d.name}\n{d.logs()}")
            return 1
        finally:
            test.stop_all()
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
