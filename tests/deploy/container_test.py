#!/usr/bin/python3
"""The container image on its real engine: built, exported, and its binaries run.

deploy/container/build makes the image with podman (`--isolation chroot`; the base from
mmdebstrap on the first build, then reused). This machine cannot *run* containers, so
the test exports the image's filesystem (`podman create` + `podman export`) and runs the
image's own binaries from it under `chroot`, as the image's non-root user, each node in
a network namespace of its own on a bridge: the coordinator in one, two workers in two
others. A job submitted with the image's `mural` ends with the bytes of the image's
`mural run` of the same spec and scale. Also checked: the OCI labels, the user, and that
the runtime image holds no compiler.

  container_test.py REPO_ROOT

Exit 77 (skipped, with the reason) without root, podman, mmdebstrap or network
namespaces. Everything it starts it stops by PID; its namespaces and temporary files go
at the end, also on failure.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tarfile
import tempfile
import time

SKIP = 77
IMAGE = "localhost/mural-cluster:ctest"
UID = 10001
SCALE = "0.02"
SPEC = "/usr/share/mural/plans/experiments/singlepass.textpb"
NET = "10.214.0"  # only inside the namespaces this test makes


def log(*args):
    print("container_test:", *args, flush=True)


def skip(why):
    print(f"SKIPPED: {why}", flush=True)
    sys.exit(SKIP)


def run(cmd, timeout=120, check=True, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, **kw)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}:\n{r.stdout}\n{r.stderr}")
    return r


class Topology:
    """Namespaces NAME-{br,c,w1,w2}: a bridge in br, one veth to it from each node."""

    def __init__(self, prefix):
        self.prefix = prefix
        self.nodes = {"c": f"{NET}.1", "w1": f"{NET}.11", "w2": f"{NET}.12"}
        self.made = []

    def ns(self, node):
        return f"{self.prefix}-{node}"

    def up(self):
        br = self.ns("br")
        r = run(["ip", "netns", "add", br], check=False)
        if r.returncode != 0:
            skip(f"`ip netns add {br}` failed: {r.stderr.strip()}")
        self.made.append(br)
        run(["ip", "-n", br, "link", "add", "br0", "type", "bridge"])
        run(["ip", "-n", br, "link", "set", "br0", "up"])
        run(["ip", "-n", br, "link", "set", "lo", "up"])
        for i, (node, addr) in enumerate(self.nodes.items()):
            name = self.ns(node)
            run(["ip", "netns", "add", name])
            self.made.append(name)
            # Both ends are made in br, so the host's namespace never holds one.
            run(["ip", "-n", br, "link", "add", f"v{i}", "type", "veth", "peer", "name", "eth0",
                 "netns", name])
            run(["ip", "-n", br, "link", "set", f"v{i}", "master", "br0", "up"])
            run(["ip", "-n", name, "addr", "add", f"{addr}/24", "dev", "eth0"])
            run(["ip", "-n", name, "link", "set", "eth0", "up"])
            run(["ip", "-n", name, "link", "set", "lo", "up"])

    def down(self):
        for name in reversed(self.made):
            subprocess.run(["ip", "netns", "delete", name], capture_output=True)
        self.made = []


class Rootfs:
    """The image's filesystem, exported, and its programs run in it by chroot."""

    def __init__(self, path):
        self.path = path

    def command(self, ns, argv):
        # A private mount namespace per program: /dev and /proc are mounted into the rootfs
        # for it alone and vanish with it. `exec` keeps one PID from `ip` to the program.
        script = ('mount --bind /dev "$1/dev" && mount -t proc proc "$1/proc" && '
                  f'root=$1 && shift && exec chroot --userspec={UID}:{UID} "$root" "$@"')
        inner = ["unshare", "--mount", "--propagation", "private", "sh", "-c", script, "sh",
                 self.path] + argv
        return (["ip", "netns", "exec", ns] if ns else []) + inner

    def host(self, path):  # a path inside the image, seen from the host
        return os.path.join(self.path, path.lstrip("/"))


class Daemon:
    def __init__(self, name, cmd, logfile):
        self.name = name
        self.logfile = logfile
        self.out = open(logfile, "w")
        self.proc = subprocess.Popen(cmd, stdout=self.out, stderr=subprocess.STDOUT)

    def wait_for(self, pattern, timeout=60):
        deadline = time.time() + timeout
        while time.time() < deadline:
            with open(self.logfile) as f:
                m = re.search(pattern, f.read())
            if m:
                return m
            if self.proc.poll() is not None:
                raise RuntimeError(f"{self.name} exited {self.proc.returncode} before {pattern!r}")
            time.sleep(0.1)
        raise RuntimeError(f"{self.name}: no {pattern!r} within {timeout} s")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.out.close()
        return self.proc.returncode


def check_image(repo):
    version = re.search(r"project\(mural_cluster VERSION ([0-9.]+)",
                        open(os.path.join(repo, "CMakeLists.txt")).read()).group(1)
    info = json.loads(run(["podman", "image", "inspect", IMAGE]).stdout)[0]
    labels = info["Config"].get("Labels") or {}
    assert labels.get("org.opencontainers.image.version") == version, labels
    assert labels.get("org.opencontainers.image.source", "").startswith("https://"), labels
    assert info["Config"].get("User") == f"{UID}:{UID}", info["Config"].get("User")
    log(f"image {IMAGE}: version {version}, user {UID}, source "
        f"{labels['org.opencontainers.image.source']}")


def export(tmp):
    name = f"mural-ctest-{os.getpid()}"
    run(["podman", "create", "--name", name, IMAGE])
    try:
        tar = os.path.join(tmp, "image.tar")
        run(["podman", "export", "-o", tar, name])
    finally:
        run(["podman", "rm", name], check=False)
    root = os.path.join(tmp, "rootfs")
    os.mkdir(root)
    with tarfile.open(tar) as t:
        t.extractall(root, numeric_owner=True)
    os.remove(tar)
    for tool in ("usr/bin/g++", "usr/bin/cmake", "usr/bin/cc"):
        assert not os.path.exists(os.path.join(root, tool)), f"the runtime image has /{tool}"
    return Rootfs(root)


def main():
    repo = os.path.abspath(sys.argv[1])
    if os.geteuid() != 0:
        skip("needs root (chroot, network namespaces)")
    for tool in ("podman", "mmdebstrap", "ip", "unshare", "chroot"):
        if shutil.which(tool) is None:
            skip(f"{tool} not found (scripts/setup-deps installs it)")

    started = time.time()
    r = subprocess.run([os.path.join(repo, "deploy/container/build"), "--tag", IMAGE],
                       cwd=repo, capture_output=True, text=True, timeout=3000)
    if r.returncode != 0:
        raise RuntimeError(f"deploy/container/build exited {r.returncode}:\n{r.stdout}\n{r.stderr}")
    log(f"built {IMAGE} in {time.time() - started:.0f} s")
    check_image(repo)

    tmp = tempfile.mkdtemp(prefix="mural-container-test-")
    topo = Topology(f"mct{os.getpid()}")
    daemons = []
    ok = False
    try:
        rootfs = export(tmp)
        state = "/var/lib/mural/state"
        os.makedirs(rootfs.host(state))
        for role in ("user", "worker"):
            with open(rootfs.host(f"{state}/{role}.token"), "w") as f:
                f.write(os.urandom(16).hex() + "\n")
        for p in [state] + [f"{state}/{r}.token" for r in ("user", "worker")]:
            os.chown(rootfs.host(p), UID, UID)
        os.chmod(rootfs.host(f"{state}/user.token"), 0o600)
        os.chmod(rootfs.host(f"{state}/worker.token"), 0o600)

        topo.up()
        address = f"{topo.nodes['c']}:7400"
        coordinator = Daemon("coordinator", rootfs.command(topo.ns("c"), [
            "/usr/local/bin/mural-coordinator", "--listen", address, "--allow-insecure",
            "--db", f"{state}/coordinator.db", "--user-token-file", f"{state}/user.token",
            "--worker-token-file", f"{state}/worker.token"]), os.path.join(tmp, "coordinator.log"))
        daemons.append(coordinator)
        coordinator.wait_for(r"listening on ")
        for node in ("w1", "w2"):
            w = Daemon(f"worker {node}", rootfs.command(topo.ns(node), [
                "/usr/local/bin/mural-worker", "--coordinator", address, "--token-file",
                f"{state}/worker.token", "--threads", "1", "--name", f"node-{node}"]),
                os.path.join(tmp, f"worker-{node}.log"))
            daemons.append(w)
            w.wait_for(r"registered with ")
        log(f"coordinator on {address} in {topo.ns('c')}, workers in {topo.ns('w1')} and "
            f"{topo.ns('w2')}, all from the image's filesystem as uid {UID}")

        # The job, submitted from the coordinator's node with the image's mural.
        sub = run(rootfs.command(topo.ns("c"), [
            "/usr/local/bin/mural", "job", "submit", SPEC, "--scale", SCALE, "--wait",
            "--coordinator", address, "--token-file", f"{state}/user.token"]), timeout=600)
        job = re.search(r"(\d+)", sub.stdout).group(1)
        log(f"job {job} ended: {(sub.stderr.strip().splitlines() or [''])[-1]}")
        out = f"{state}/out"
        os.makedirs(rootfs.host(out))
        os.chown(rootfs.host(out), UID, UID)
        for what in ("merged", "rl"):
            run(rootfs.command(topo.ns("c"), [
                "/usr/local/bin/mural", "job", "download", job, "--what", what, "-o", out,
                "--coordinator", address, "--token-file", f"{state}/user.token"]))
        run(rootfs.command(topo.ns("c"), [
            "/usr/local/bin/mural", "job", "report", job, "-o", out,
            "--coordinator", address, "--token-file", f"{state}/user.token"]))

        # The image's own `mural run` of the same spec and scale: the same bytes.
        ref = "/var/lib/mural/ref"
        run(rootfs.command(None, ["/usr/local/bin/mural", "run", SPEC, "--scale", SCALE,
                                  "--threads", "2", "--out", ref]), timeout=600)
        want = sorted(os.listdir(rootfs.host(ref)))
        got = sorted(os.listdir(rootfs.host(out)))
        assert want == got, f"files: the job gave {got}, mural run {want}"
        for name in want:
            a = open(rootfs.host(f"{ref}/{name}"), "rb").read()
            b = open(rootfs.host(f"{out}/{name}"), "rb").read()
            assert a == b, f"{name} differs from mural run's"
        log(f"{len(want)} outputs, the bytes of the image's mural run: {' '.join(want)}")
        for d in reversed(daemons):
            code = d.stop()
            assert code == 0, f"{d.name} exited {code} on SIGTERM"
        daemons = []
        ok = True
    finally:
        for d in reversed(daemons):
            d.stop()
        if not ok:
            for name in sorted(os.listdir(tmp)):
                if name.endswith(".log"):
                    print(f"---- {name}\n" + open(os.path.join(tmp, name)).read()[-4000:])
        topo.down()
        shutil.rmtree(tmp, ignore_errors=True)
    log(f"PASS in {time.time() - started:.0f} s")


if __name__ == "__main__":
    main()
