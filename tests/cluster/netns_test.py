#!/usr/bin/python3
"""Many nodes on one machine: the cluster across network namespaces, with real addresses.

The test builds five network namespaces: one per node (a coordinator node "c" and three
worker nodes "w1".."w3") and one holding a bridge, the "network", which is also where the
user's `mural job` commands run. Each node has a veth pair whose other end is a port of the
bridge, and an address of 10.213.0.0/24 (a range used only inside these namespaces; nothing
is added to the host's own interfaces). The real binaries run in them with `ip netns exec`:
mural-coordinator serves TLS on 10.213.0.1 (certificates made here with openssl, the address
in the server certificate's subjectAltName), the workers connect to it by that address.

During one job (`mural job submit` of Singlepass at a small scale) the test
  1. SIGKILLs every process of node w1 (the PIDs it started there; `ip netns pids` then
     lists none) and later starts a fresh worker on it, as after a reboot;
  2. cuts node w2 off with nftables (a drop rule on its eth0 inside its namespace) for
     three leases, checks that the rule dropped packets and that the job went on, and
     heals it;
  3. SIGKILLs the coordinator and starts it again on the same --db and address.
Then the job must end done; every node (w1's fresh worker, w2 after the heal, w3) must
have had results accepted by the restarted coordinator; the downloaded plans and report
must be the bytes of `mural run` of the same spec and scale; the store (opened read-only
once the coordinator has stopped) must hold exactly one result row per trial, and
PRAGMA integrity_check must say ok.

Everything it starts it stops by PID; the namespaces (and with them the veths and nft
tables) are deleted at the end, also on failure or SIGTERM/SIGINT. Where namespaces
cannot be made or nft is missing it exits 77 (ctest: skipped) and says why. Every wait
has a timeout; on failure the daemons' logs are printed.

With --slow-link-ms MS, node w3 reaches the coordinator only through a slow link:
delay_forwarder.py in the bridge namespace (on the bridge's address, which the server
certificate names too) holds every chunk MS milliseconds in each direction; w3 must still
talk to the restarted coordinator, and the forwarder must have carried its traffic.

usage: netns_test.py MURAL MURAL_COORDINATOR MURAL_WORKER [--slow-link-ms MS]
       (from the repository root)
"""

import argparse

import os
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import traceback

SKIP = 77
SPEC = "plans/experiments/singlepass.textpb"
SCALE = "0.5"
LEASE_SECONDS = 1
NET = "10.213.0"
COORDINATOR_IP = NET + ".1"
USER_IP = NET + ".254"  # the bridge's own address, in the bridge namespace
WORKER_NODES = ["w1", "w2", "w3"]
WORKER_IPS = {"w1": NET + ".11", "w2": NET + ".12", "w3": NET + ".13"}
CUT_TABLE = "mural_netns_test_cut"
# The test as a whole: below ctest's TIMEOUT, so that the cleanup always runs.
OVERALL_SECONDS = 240


class Failure(Exception):
    pass


class Skip(Exception):
    pass


class Stopped(Exception):
    """SIGTERM or SIGINT: clean up and exit."""


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


def run(args, timeout=30, check=True):
    """Runs a short command; its CompletedProcess (text). check: failure raises Failure."""
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise Failure(f"timed out after {timeout} s: {' '.join(args)}")
    if check and p.returncode != 0:
        raise Failure(f"exit {p.returncode}: {' '.join(args)}\n{p.stdout}{p.stderr}")
    return p


class Daemon:
    """A long-running process the test started, its output in a log file; stopped by PID."""

    def __init__(self, name, args, log_path):
        self.name = name
        self.log_path = log_path
        self.log_file = open(log_path, "ab")
        self.log_file.write(f"--- {' '.join(args)}\n".encode())
        self.log_file.flush()
        # `ip netns exec NS BIN` execs BIN without forking: this PID is the daemon's.
        self.proc = subprocess.Popen(args, stdout=self.log_file, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL)
        self.pid = self.proc.pid

    def alive(self):
        return self.proc.poll() is None

    def send(self, sig):
        if self.alive():
            os.kill(self.pid, sig)

    def wait(self, timeout):
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, sig=signal.SIGTERM, grace=20):
        """Signals it and waits; SIGKILL after `grace` s. Its exit code, or None if killed."""
        if not self.alive():
            return self.proc.returncode
        self.send(sig)
        code = self.wait(grace)
        if code is None:
            self.send(signal.SIGKILL)
            self.wait(10)
        return code

    def text(self):
        with open(self.log_path, "rb") as f:
            return f.read().decode(errors="replace")


class NetnsCluster:
    def __init__(self, bins, tmp, slow_link_ms):
        self.mural, self.coordinator_bin, self.worker_bin = bins
        self.slow_link_ms = slow_link_ms
        self.forwarder = None
        self.forwarder_address = None
        self.tmp = tmp
        tag = f"mrl{os.getpid()}"
        self.ns = {node: f"{tag}-{node}" for node in ["br", "c"] + WORKER_NODES}
        self.made = []  # namespaces made, in order
        self.daemons = []  # every Daemon started, for the cleanup
        self.node_daemons = {node: [] for node in WORKER_NODES}
        self.coordinator = None
        self.port = None
        self.cuts = []  # namespaces with the cut table in place

    # --- the topology -------------------------------------------------------------------

    def build(self):
        br = self.ns["br"]
        p = run(["ip", "netns", "add", br], check=False)
        if p.returncode != 0:
            raise Skip(f"`ip netns add {br}` failed (exit {p.returncode}): {p.stderr.strip()}")
        self.made.append(br)
        p = run(["ip", "netns", "exec", br, "nft", "add", "table", "inet", CUT_TABLE],
                check=False)
        if p.returncode != 0:
            raise Skip(f"nft cannot make a table inside a network namespace: {p.stderr.strip()}")
        run(["ip", "netns", "exec", br, "nft", "delete", "table", "inet", CUT_TABLE])
        run(["ip", "-n", br, "link", "set", "lo", "up"])
        run(["ip", "-n", br, "link", "add", "br0", "type", "bridge"])
        run(["ip", "-n", br, "addr", "add", USER_IP + "/24", "dev", "br0"])
        run(["ip", "-n", br, "link", "set", "br0", "up"])
        addresses = dict(WORKER_IPS, c=COORDINATOR_IP)
        for node in ["c"] + WORKER_NODES:
            ns = self.ns[node]
            run(["ip", "netns", "add", ns])
            self.made.append(ns)
            run(["ip", "-n", ns, "link", "set", "lo", "up"])
            # Both ends made from the bridge namespace: the host's own namespace never holds
            # one, not even for a moment.
            run(["ip", "-n", br, "link", "add", "v" + node, "type", "veth", "peer", "name",
                 "eth0", "netns", ns])
            run(["ip", "-n", br, "link", "set", "v" + node, "master", "br0", "up"])
            run(["ip", "-n", ns, "addr", "add", addresses[node] + "/24", "dev", "eth0"])
            run(["ip", "-n", ns, "link", "set", "eth0", "up"])
        log("namespaces: " + " ".join(self.made) + f"; bridge br0 {USER_IP}/24 in "
            f"{br}; coordinator {COORDINATOR_IP}, workers " +
            ", ".join(f"{n} {WORKER_IPS[n]}" for n in WORKER_NODES))

    def pids_in(self, node):
        out = run(["ip", "netns", "pids", self.ns[node]]).stdout
        return sorted(int(x) for x in out.split())

    # --- nftables -----------------------------------------------------------------------

    def cut(self, node):
        ns = self.ns[node]
        rules = (f"table inet {CUT_TABLE} {{\n"
                 "  chain input { type filter hook input priority 0; policy accept;\n"
                 "    iifname \"eth0\" counter drop; }\n"
                 "  chain output { type filter hook output priority 0; policy accept;\n"
                 "    oifname \"eth0\" counter drop; }\n"
                 "}\n")
        p = subprocess.run(["ip", "netns", "exec", ns, "nft", "-f", "-"], input=rules, text=True,
                           capture_output=True, timeout=30)
        if p.returncode != 0:
            raise Failure(f"nft -f in {ns}: {p.stderr}")
        self.cuts.append(ns)

    def dropped(self, node):
        """Packets the cut table's rules dropped (input + output)."""
        out = run(["ip", "netns", "exec", self.ns[node], "nft", "list", "table", "inet",
                   CUT_TABLE]).stdout
        return sum(int(n) for n in re.findall(r"counter packets (\d+)", out))

    def heal(self, node):
        ns = self.ns[node]
        run(["ip", "netns", "exec", ns, "nft", "delete", "table", "inet", CUT_TABLE])
        self.cuts.remove(ns)

    # --- processes ----------------------------------------------------------------------

    def start(self, name, node, args):
        # One log per process: a restarted coordinator's "listening on" is its own.
        d = Daemon(name, ["ip", "netns", "exec", self.ns[node]] + args,
                   os.path.join(self.tmp, f"{name}-{len(self.daemons)}.log"))
        self.daemons.append(d)
        # The PID is the daemon's once `ip` has exec'd it: the signals go to the daemon.
        want = os.path.realpath(args[0])
        exe = lambda: os.path.realpath(f"/proc/{d.pid}/exe") if d.alive() else "exited"
        if wait_until(f"{name} to exec {want}", lambda: (e := exe()) in (want, "exited") and e,
                      10, 0.01) == "exited":
            raise Failure(f"{name} exited with {d.proc.returncode} at start:\n{d.text()}")
        return d

    def start_coordinator(self):
        listen = f"{COORDINATOR_IP}:{self.port or 0}"
        starts = sum(d.name.startswith("coordinator") for d in self.daemons)
        d = self.start(f"coordinator-{starts}", "c", [
            self.coordinator_bin, "--listen", listen, "--db", self.db(),
            "--user-token-file", self.path("user.token"),
            "--worker-token-file", self.path("worker.token"),
            "--lease-seconds", str(LEASE_SECONDS),
            # Leases of a second lapse now and then for a healthy worker on a loaded
            # machine; the test is about what lapses change, so attempts must not end the job.
            "--max-attempts", "1000",
            "--tls-cert", self.path("server.pem"), "--tls-key", self.path("server.key")])
        self.coordinator = d
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            m = re.search(r"listening on (\S+):(\d+)", d.text())
            if m:
                if m.group(1) != COORDINATOR_IP:
                    raise Failure(f"the coordinator listens on {m.group(0)}")
                self.port = int(m.group(2))
                log(f"coordinator pid {d.pid} in {self.ns['c']}: {m.group(0)}")
                return
            if not d.alive():
                raise Failure(f"the coordinator exited with {d.proc.returncode}")
            time.sleep(0.05)
        raise Failure("the coordinator did not say 'listening on' within 30 s")

    def start_forwarder(self):
        """The slow link: a delaying TCP forwarder on the bridge's address, to the coordinator."""
        script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "delay_forwarder.py")
        d = self.start("forwarder", "br", [
            sys.executable, script, "--listen", USER_IP + ":0", "--to", self.address(),
            "--delay-ms", str(self.slow_link_ms)])
        self.forwarder = d
        m = wait_until("the forwarder's first line", lambda: re.search(
            r"forwarding on (\S+:\d+)", d.text()) or (not d.alive() and "exited"), 30, 0.05)
        if m == "exited":
            raise Failure(f"the forwarder exited with {d.proc.returncode}")
        self.forwarder_address = m.group(1)
        log(f"slow link: forwarder pid {d.pid} in {self.ns['br']} on {self.forwarder_address}, "
            f"{self.slow_link_ms} ms each way to {self.address()}")

    def start_worker(self, node):
        via = self.address()
        if node == "w3" and self.slow_link_ms is not None:
            via = self.forwarder_address
        d = self.start(f"worker-{node}-{len(self.node_daemons[node])}", node, [
            self.worker_bin, "--coordinator", via,
            "--token-file", self.path("worker.token"), "--threads", "1",
            "--name", "node-" + node, "--tls-ca", self.path("ca.pem")])
        self.node_daemons[node].append(d)
        log(f"worker pid {d.pid} on node {node} ({self.ns[node]}), to {via}")
        return d

    def job(self, args, timeout=30, check=True):
        """`mural job ARGS` (or `mural workers`) from the bridge namespace, over TLS."""
        base = ["ip", "netns", "exec", self.ns["br"], self.mural]
        base += args if args[0] == "workers" else ["job"] + args
        base += ["--coordinator", self.address(), "--token-file", self.path("user.token"),
                 "--tls-ca", self.path("ca.pem")]
        return run(base, timeout=timeout, check=check)

    def status(self, job_id):
        return self.job(["status", job_id]).stdout.strip()

    def workers(self):
        """{name: results accepted} of the workers the coordinator lists as active."""
        out = self.job(["workers"]).stdout
        got = {}
        for line in out.splitlines():
            m = re.search(r"\s(node-\w+)\s.*\sactive .*\s(\d+) accepted", line)
            if m:
                got[m.group(1)] = got.get(m.group(1), 0) + int(m.group(2))
        return got

    def cleanup(self):
        problems = []
        for d in self.daemons:
            if d.alive():
                d.stop(signal.SIGTERM, grace=10)
            if d.alive():
                problems.append(f"{d.name} (pid {d.pid}) did not stop")
        for ns in list(self.cuts):
            run(["ip", "netns", "exec", ns, "nft", "delete", "table", "inet", CUT_TABLE],
                check=False)
        # A namespace's veth ends, bridge and nft tables go with it.
        for ns in reversed(self.made):
            p = run(["ip", "netns", "del", ns], check=False)
            if p.returncode != 0:
                problems.append(f"ip netns del {ns}: {p.stderr.strip()}")
        left = [ns for ns in run(["ip", "netns", "list"]).stdout.split() if ns in self.made]
        if left:
            problems.append("namespaces left behind: " + " ".join(left))
        elif self.made:
            log("cleanup: every process stopped, namespaces " + " ".join(self.made) + " deleted")
        return problems

    # --- paths --------------------------------------------------------------------------

    def path(self, name):
        return os.path.join(self.tmp, name)

    def db(self):
        return self.path("coordinator.db")

    def address(self):
        return f"{COORDINATOR_IP}:{self.port}"


def make_certificates(tmp, slow_link):
    """A test CA and a server certificate it signs for the coordinator's bridge address (and
    the forwarder's, which clients of the slow link dial)."""
    key = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    with open(os.path.join(tmp, "server.ext"), "w") as f:
        f.write(f"subjectAltName=IP:{COORDINATOR_IP}" + (f",IP:{USER_IP}" if slow_link else "") +
                "\n")
    p = lambda name: os.path.join(tmp, name)
    run(["openssl", "req", "-x509"] + key + ["-keyout", p("ca.key"), "-out", p("ca.pem"),
         "-days", "2", "-subj", "/CN=mural netns test CA"])
    run(["openssl", "req"] + key + ["-keyout", p("server.key"), "-out", p("server.csr"),
         "-subj", "/CN=mural-coordinator"])
    run(["openssl", "x509", "-req", "-in", p("server.csr"), "-CA", p("ca.pem"), "-CAkey",
         p("ca.key"), "-CAcreateserial", "-days", "2", "-extfile", p("server.ext"), "-out",
         p("server.pem")])


def progress(line):
    """{phase: done} from a `mural job status` line ("...; train 12/50; rl 0/100")."""
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"; (\w+) (\d+)/(\d+)", line)}


def ended(line):
    return any(f": {s}" in line for s in ("done", "failed", "cancelled"))


def wait_until(what, predicate, timeout, interval=0.2):
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() >= deadline:
            raise Failure(f"timed out after {timeout} s waiting for {what}")
        time.sleep(interval)


def expected_trials(spec_path, scale):
    """{phase: trials per opponent count} and the opponent counts, from the spec at scale
    (experiment::Scaled: round(n * scale), at least 1)."""
    text = open(spec_path).read()
    num = lambda field: int(re.search(rf"^{field}: (\d+)", text, re.M).group(1))
    counts = [int(x) for x in
              re.search(r"^opponent_counts: \[([\d, ]+)\]", text, re.M).group(1).split(",")]
    scaled = lambda n: max(1, int(n * float(scale) + 0.5))
    test = scaled(num("test_trials"))
    return ({"train": scaled(num("training_trials")), "retrieval": test, "search": test,
             "rl": scaled(num("rl_trials"))}, counts)


def check_store(db, job_id, per_count, counts):
    """Every (phase, opponent count, index) stored exactly once, in the runs of the tasks,
    and nothing else; integrity ok."""
    uri = "file:" + db + "?mode=ro"
    con = sqlite3.connect(uri, uri=True)
    try:
        integrity = con.execute("PRAGMA integrity_check").fetchall()
        if integrity != [("ok",)]:
            raise Failure(f"PRAGMA integrity_check: {integrity}")
        state = con.execute("SELECT state FROM jobs WHERE id = ?", (int(job_id),)).fetchone()
        if state != ("done",):
            raise Failure(f"job {job_id} is {state} in the store")
        # A row per task: a run of `count` trials from idx (coordinator/store.h); rows of
        # the older per-trial table count as runs of one.
        runs = con.execute("SELECT phase, opponents, idx, count FROM result_runs WHERE job = ?1 "
                           "UNION ALL SELECT phase, opponents, idx, 1 FROM results WHERE job = ?1",
                           (int(job_id),)).fetchall()
        rows = [(phase, k, i) for phase, k, first, count in runs
                for i in range(first, first + count)]
    finally:
        con.close()
    want = sorted((phase, k, i) for phase, n in per_count.items() for k in counts
                  for i in range(n))
    got = sorted(rows)
    if got != want:
        dup = len(got) - len(set(got))
        missing = sorted(set(want) - set(got))[:5]
        extra = sorted(set(got) - set(want))[:5]
        raise Failure(f"result rows: {len(got)} (duplicates {dup}), want {len(want)}; "
                      f"missing e.g. {missing}, unexpected e.g. {extra}")
    log(f"store: integrity_check ok, job {job_id} done, {len(got)} trials in {len(runs)} rows, "
        f"each trial once "
        f"({', '.join(f'{p} {n} x {len(counts)} counts' for p, n in per_count.items())})")


def compare_outputs(reference, got):
    names = sorted(os.listdir(reference))
    if len(names) < 6:
        raise Failure(f"mural run wrote only {names}")
    differ = [n for n in names if not os.path.exists(os.path.join(got, n)) or
              open(os.path.join(reference, n), "rb").read() !=
              open(os.path.join(got, n), "rb").read()]
    if differ:
        raise Failure(f"downloaded files differ from mural run's: {differ}")
    log(f"outputs: {len(names)} files, the bytes of mural run: {' '.join(names)}")


def scenario(c):
    c.build()
    # The reference alongside the cluster, in the test's own namespace (it needs no network).
    reference = Daemon("mural-run", [c.mural, "run", SPEC, "--scale", SCALE, "--threads", "1",
                                     "--out", c.path("reference")], c.path("mural-run.log"))
    c.daemons.append(reference)
    make_certificates(c.tmp, c.slow_link_ms is not None)
    with open(c.path("user.token"), "w") as f:
        f.write("user-token-for-the-netns-test-0123\n")
    with open(c.path("worker.token"), "w") as f:
        f.write("worker-token-for-the-netns-test-0123\n")
    c.start_coordinator()
    if c.slow_link_ms is not None:
        c.start_forwarder()
    for node in WORKER_NODES:
        c.start_worker(node)
    wait_until("three active workers", lambda: len(c.workers()) == 3, 30)
    log(f"workers active over TLS at {c.address()}: {sorted(c.workers())}")

    submitted = c.job(["submit", SPEC, "--scale", SCALE])
    job_id = submitted.stdout.strip()
    log(f"job {job_id} submitted: {SPEC} --scale {SCALE}")

    def running(when):
        line = c.status(job_id)
        if ended(line):
            raise Failure(f"the job ended before {when}: make it longer\n{line}")
        return line

    wait_until("training under way",
               lambda: progress(running("the first fault")).get("train", 0) > 0, 60, 0.05)

    # 1. Node w1 dies: SIGKILL to every process the test started on it.
    victims = [d for d in c.node_daemons["w1"] if d.alive()]
    for d in victims:
        d.send(signal.SIGKILL)
    for d in victims:
        if d.wait(10) is None:
            raise Failure(f"pid {d.pid} outlived SIGKILL")
    left = c.pids_in("w1")
    if left:
        raise Failure(f"processes left in {c.ns['w1']} after the kill: {left}")
    log(f"node w1: SIGKILLed pids {[d.pid for d in victims]}; `ip netns pids` lists none; "
        f"{running('the cut')}")

    # 2. Node w2 cut off for three leases, then healed.
    before = progress(running("the cut"))
    c.cut("w2")
    log(f"node w2 cut off (nft table inet {CUT_TABLE} in {c.ns['w2']})")
    time.sleep(3 * LEASE_SECONDS)
    during = progress(running("the heal"))
    dropped = c.dropped("w2")
    if dropped == 0:
        raise Failure("the cut dropped no packets: w2 was not talking to the coordinator")
    c.heal("w2")
    log(f"node w2 healed after {3 * LEASE_SECONDS} s; {dropped} packets dropped; progress "
        f"meanwhile {sum(before.values())} -> {sum(during.values())} trials")
    if sum(during.values()) <= sum(before.values()):
        raise Failure(f"no progress while w2 was cut off: {before} -> {during}")
    c.start_worker("w1")  # node w1 back, as after a reboot

    # 3. The coordinator killed and started again on the same database and address. (Right
    # after the heal, so that all three faults fall inside the job even on an idle machine;
    # that w2 works again shows after the restart, whose registry starts empty.)
    line = running("the coordinator restart")
    c.coordinator.send(signal.SIGKILL)
    if c.coordinator.wait(10) is None:
        raise Failure("the coordinator outlived SIGKILL")
    log(f"coordinator SIGKILLed at: {line}")
    c.start_coordinator()
    log(f"coordinator restarted on the same --db: {running('the job resumed')}")

    # To the end: watched as the coordinator streams it.
    watch = c.job(["watch", job_id], timeout=150, check=False)
    last = watch.stdout.strip().splitlines()[-1] if watch.stdout.strip() else ""
    if watch.returncode != 0 or ": done" not in last:
        raise Failure(f"mural job watch: exit {watch.returncode}, last line: {last}\n"
                      f"{watch.stderr}")
    log(f"watch: {last}")
    # Every node talks to the restarted coordinator, whose registry started empty: w1's
    # fresh worker, w2 after the heal, w3 (behind the slow link, with --slow-link-ms). Not
    # that each had results accepted: once only the RL chains are left (one piece of each
    # at a time), which nodes get them is scheduling, and on an idle machine the job can
    # end before a node's turn. An idle worker keeps polling, so it stays listed as active.
    deadline = time.time() + 30
    active = c.workers()
    while sorted(active) != ["node-w1", "node-w2", "node-w3"] and time.time() < deadline:
        time.sleep(0.5)
        active = c.workers()
    log(f"active with the restarted coordinator, results accepted: {active}")
    if sorted(active) != ["node-w1", "node-w2", "node-w3"]:
        raise Failure(f"after the restart the coordinator lists as active: {active}")

    out = c.path("out")
    for what in ("merged", "rl"):
        c.job(["download", job_id, "--what", what, "-o", out])
    c.job(["report", job_id, "-o", out])
    code = c.coordinator.stop(signal.SIGTERM)
    if code != 0:
        raise Failure(f"the coordinator exited with {code} on SIGTERM")
    for node in WORKER_NODES:
        for d in c.node_daemons[node]:
            d.stop(signal.SIGTERM)
    if c.forwarder is not None:
        if c.forwarder.stop(signal.SIGTERM) != 0:
            raise Failure(f"the forwarder exited with {c.forwarder.proc.returncode}")
        m = re.search(r"forwarded (\d+) connections, (\d+) bytes up, (\d+) bytes down",
                      c.forwarder.text())
        if not m or min(int(x) for x in m.groups()) == 0:
            raise Failure(f"the slow link carried nothing: {m and m.group(0)}")
        log(f"slow link: {m.group(0)}")

    if reference.wait(120) != 0:
        raise Failure(f"mural run exited with {reference.proc.returncode}")
    compare_outputs(c.path("reference"), out)
    per_count, counts = expected_trials(SPEC, SCALE)
    check_store(c.db(), job_id, per_count, counts)


def main():
    parser = argparse.ArgumentParser(usage=__doc__.rsplit("usage: ", 1)[1])
    parser.add_argument("bins", nargs=3, metavar="BIN")
    parser.add_argument("--slow-link-ms", type=int, default=None)
    args = parser.parse_args()
    bins = [os.path.abspath(b) for b in args.bins]
    started = time.monotonic()
    for tool in ("ip", "nft", "openssl"):
        if shutil.which(tool) is None:
            print(f"SKIPPED: {tool} not found on PATH (scripts/setup-deps installs it)")
            return SKIP
    if os.geteuid() != 0:
        # Not a skip yet: a capability without root may do; `ip netns add` decides below.
        log(f"note: not root (uid {os.geteuid()}); namespaces need CAP_NET_ADMIN")

    def stop_on_signal(signum, frame):
        raise Stopped(f"signal {signum}")

    for s in (signal.SIGTERM, signal.SIGINT, signal.SIGALRM):
        signal.signal(s, stop_on_signal)
    signal.alarm(OVERALL_SECONDS)
    tmp = tempfile.mkdtemp(prefix="mural-netns-")
    c = NetnsCluster(bins, tmp, args.slow_link_ms)
    failure = skipped = None
    try:
        scenario(c)
    except Skip as e:
        skipped = str(e)
    except BaseException as e:  # noqa: anything at all still cleans up below
        failure = f"{type(e).__name__}: {e}"
        if not isinstance(e, (Failure, Stopped)):
            failure += "\n" + traceback.format_exc()
    signal.alarm(0)
    for s in (signal.SIGTERM, signal.SIGINT, signal.SIGALRM):
        signal.signal(s, signal.SIG_IGN)  # the cleanup runs to its end
    if failure:
        print(f"FAILED: {failure}", flush=True)
        for d in c.daemons:
            print(f"===== {d.name} (pid {d.pid}) log, last 80 lines =====")
            print("\n".join(d.text().splitlines()[-80:]), flush=True)
    problems = c.cleanup()
    for p in problems:
        print(f"FAILED cleanup: {p}")
    shutil.rmtree(tmp, ignore_errors=True)
    if failure or problems:
        return 1
    if skipped:
        print(f"SKIPPED: {skipped}")
        return SKIP
    log(f"PASSED in {time.monotonic() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
