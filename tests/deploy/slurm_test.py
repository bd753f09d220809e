#!/usr/bin/python3
"""deploy/slurm/mural-cluster.sbatch on a real one-node SLURM started here.

Usage: slurm_test.py SOURCE_DIR MURAL COORDINATOR WORKER

Writes a slurm.conf into a temporary directory (this machine as the one node, auth/none,
proctrack/linuxproc, task/none, no cgroup plugins, free ports), starts `slurmctld -D` and
`slurmd -D` and waits for the node to be idle. Then:

1. `sbatch --wait` of the launcher for plans/experiments/singlepass.textpb at scale 0.01:
   it exits 0, its downloaded outputs are byte-equal to `mural run` of the same spec and
   scale, the tokens are 0600, and no process it started is left.
2. A second submission at scale 0.3, cancelled with `scancel` once its workers run: the job
   ends, its script says its trap stopped everything, and every PID it wrote (coordinator,
   srun, workers) is gone, as is every process of the job (found by SLURM_JOB_ID in
   /proc/PID/environ), within 20 s (KillWait is 120 s: no SIGKILL from SLURM was needed).
3. A submission whose mural-worker cannot run (/bin/false): `sbatch --wait` fails, the
   script says the workers ended before the job, and its coordinator is gone.
4. `sbatch --wait` again with the cancelled job's MURAL_STATE: it resumes that job (its
   worker runs fewer trials than the job has, by at least those job 2 had shown done) and
   its outputs are byte-equal to `mural run` at 0.3.

The daemons are stopped by their PIDs. Exit 77 (ctest: skipped) when SLURM is not installed
or its daemons cannot start here, saying why; any failed check prints the daemons' logs and
the job's output and exits 1.
"""

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SKIP = 77
SPEC = "plans/experiments/singlepass.textpb"
SCALE2 = "0.3"  # long enough to cancel in the middle


class Failure(Exception):
    pass


class Skip(Exception):
    pass


def which(name):
    return shutil.which(name) or shutil.which(name, path="/usr/sbin:/sbin")


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("", 0))
        return s.getsockname()[1]


def wait_for(what, predicate, timeout, step=0.2):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(step)
    raise Failure(f"timed out after {timeout} s waiting for {what}")


def check(condition, message):
    if not condition:
        raise Failure(message)


def alive(pid):
    """True while `pid` runs (a zombie counts as gone)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False


def job_processes(job, conf):
    """PIDs of the processes of SLURM job `job` of the cluster configured by `conf`: the
    ones whose environment says so (slurmstepd daemonizes, so they are not under slurmd)."""
    want = {f"SLURM_JOB_ID={job}".encode(), f"SLURM_CONF={conf}".encode()}
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit() or not alive(entry):
            continue
        try:
            with open(f"/proc/{entry}/environ", "rb") as f:
                env = set(f.read().split(b"\0"))
        except OSError:
            continue
        if want <= env:
            found.append(int(entry))
    return found


def exe_name(pid):
    try:
        return os.path.basename(os.readlink(f"/proc/{pid}/exe"))
    except OSError:
        return ""


class Slurm:
    """slurmctld and slurmd on this machine, configured in `dir`."""

    def __init__(self, dir):
        self.dir = dir
        self.node = socket.gethostname().split(".")[0]
        self.conf = os.path.join(dir, "slurm.conf")
        self.env = dict(os.environ, SLURM_CONF=self.conf)
        self.daemons = {}
        for d in ("state", "spool"):
            os.makedirs(os.path.join(dir, d))
        p = lambda name: os.path.join(dir, name)
        conf = f"""\
ClusterName=muraltest
SlurmctldHost={self.node}
SlurmUser=root
SlurmdUser=root
AuthType=auth/none
CredType=cred/none
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
StateSaveLocation={p("state")}
SlurmdSpoolDir={p("spool")}
SlurmctldPidFile={p("slurmctld.pid")}
SlurmdPidFile={p("slurmd.pid")}
SlurmctldLogFile={p("slurmctld.log")}
SlurmdLogFile={p("slurmd.log")}
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
KillWait=120
InactiveLimit=0
MinJobAge=300
SlurmdTimeout=300
NodeName={self.node} CPUs={os.cpu_count()} State=UNKNOWN
PartitionName=test Nodes={self.node} Default=YES MaxTime=INFINITE State=UP
"""
        with open(self.conf, "w") as f:
            f.write(conf)

    def start(self):
        for name in ("slurmctld", "slurmd"):
            out = open(os.path.join(self.dir, f"{name}.stdout"), "w")
            self.daemons[name] = subprocess.Popen(
                [which(name), "-D", "-f", self.conf], stdout=out, stderr=subprocess.STDOUT,
                env=self.env, start_new_session=True)
            if name == "slurmctld":
                time.sleep(1)  # slurmd registers more quickly when slurmctld is up
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            for name, proc in self.daemons.items():
                if proc.poll() is not None:
                    self.print_logs()
                    raise Skip(f"{name} could not start here (exit {proc.returncode}); "
                               "its log is above")
            r = self.run(["sinfo", "-h", "-N", "-n", self.node, "-o", "%T"], check_rc=False)
            if r.returncode == 0 and r.stdout.strip() == "idle":
                return
            time.sleep(0.5)
        raise Failure("the node did not become idle in 60 s: sinfo says "
                      f"{self.run(['sinfo', '-N'], check_rc=False).stdout!r}")

    def run(self, argv, check_rc=True, timeout=30, extra_env=None):
        env = dict(self.env, **(extra_env or {}))
        r = subprocess.run([which(argv[0])] + argv[1:], capture_output=True, text=True,
                           env=env, timeout=timeout)
        if check_rc and r.returncode != 0:
            raise Failure(f"{' '.join(argv)} exited {r.returncode}:\n{r.stdout}{r.stderr}")
        return r

    def job_state(self, job):
        r = self.run(["squeue", "-h", "-j", job, "-o", "%T"], check_rc=False)
        return r.stdout.strip() if r.returncode == 0 else ""

    def stop(self):
        for name in ("slurmd", "slurmctld"):
            proc = self.daemons.get(name)
            if proc is None or proc.poll() is not None:
                continue
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                print(f"slurm_test: {name} (pid {proc.pid}) ignored SIGTERM for 20 s: SIGKILL")
                proc.kill()
                proc.wait(timeout=10)

    def print_logs(self):
        for name in ("slurmctld.log", "slurmd.log", "slurmctld.stdout", "slurmd.stdout"):
            path = os.path.join(self.dir, name)
            if os.path.exists(path):
                with open(path, errors="replace") as f:
                    lines = f.readlines()
                print(f"----- {name} (last 60 lines)")
                sys.stdout.writelines(lines[-60:])


def print_file(path, title=None):
    if os.path.exists(path):
        print(f"----- {title or path}")
        with open(path, errors="replace") as f:
            sys.stdout.write(f.read())


def pid_files(state):
    """{file name: pid} of the PIDs the launcher wrote."""
    found = {}
    if os.path.isdir(state):
        for name in sorted(os.listdir(state)):
            if name.endswith(".pid"):
                with open(os.path.join(state, name)) as f:
                    text = f.read().strip()
                if text.isdigit():
                    found[name] = int(text)
    return found


def mural_of(job, conf):
    return [p for p in job_processes(job, conf) if exe_name(p).startswith("mural")]


def same_bytes(ref_dir, out_dir):
    expected = sorted(os.listdir(ref_dir))
    got = sorted(os.listdir(out_dir))
    check(got == expected, f"the job wrote {got}, mural run wrote {expected}")
    for name in expected:
        with open(os.path.join(ref_dir, name), "rb") as a, \
                open(os.path.join(out_dir, name), "rb") as b:
            check(a.read() == b.read(), f"{name} differs from mural run's")
    print(f"slurm_test: {len(expected)} outputs in {out_dir} byte-equal to mural run's: "
          f"{' '.join(expected)}")


def main():
    if len(sys.argv) != 5:
        print(__doc__)
        return 2
    source, mural, coordinator, worker = (os.path.abspath(a) for a in sys.argv[1:])
    missing = [n for n in ("slurmctld", "slurmd", "sbatch", "sinfo", "squeue", "scancel")
               if which(n) is None]
    if missing:
        print(f"slurm_test: SKIP: {', '.join(missing)} not installed "
              "(scripts/setup-deps installs slurmctld, slurmd and slurm-client)")
        return SKIP
    if os.geteuid() != 0:
        print("slurm_test: SKIP: slurmd must run as root to start jobs as their user")
        return SKIP
    script = os.path.join(source, "deploy/slurm/mural-cluster.sbatch")

    dir = tempfile.mkdtemp(prefix="mural-slurm-test-")
    slurm = Slurm(dir)
    bin_dir = os.path.join(dir, "bin")
    os.makedirs(bin_dir)
    for b in (mural, coordinator, worker):
        os.symlink(b, os.path.join(bin_dir, os.path.basename(b)))
    outputs = []
    failed = False
    try:
        # The reference while SLURM starts.
        ref_dir, ref_dir2 = os.path.join(dir, "run"), os.path.join(dir, "run2")
        reference = subprocess.Popen(
            f"'{mural}' run {SPEC} --scale 0.01 --threads 1 --out '{ref_dir}' && "
            f"'{mural}' run {SPEC} --scale {SCALE2} --threads 1 --out '{ref_dir2}'",
            shell=True, cwd=source, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            slurm.start()
        except Skip as s:
            print(f"slurm_test: SKIP: {s}")
            reference.kill()
            reference.wait()
            return SKIP
        print(f"slurm_test: slurmctld {slurm.daemons['slurmctld'].pid} and slurmd "
              f"{slurm.daemons['slurmd'].pid} up, node {slurm.node} idle")

        # 1. A job from sbatch --wait to its outputs.
        state1, out1, log1 = (os.path.join(dir, n) for n in ("state1", "out1", "job1.out"))
        outputs.append(log1)
        env = {"MURAL_BIN": bin_dir, "MURAL_STATE": state1}
        start = time.monotonic()
        r = slurm.run(["sbatch", "--wait", "--nodes=1", "--cpus-per-task=2", f"--chdir={source}",
                       f"--output={log1}", script, SPEC, "0.01", out1],
                      check_rc=False, timeout=120, extra_env=env)
        print(f"slurm_test: sbatch --wait exited {r.returncode} after "
              f"{time.monotonic() - start:.1f} s: {r.stdout.strip()} {r.stderr.strip()}")
        print_file(log1, "the job's output")
        check(r.returncode == 0, f"sbatch --wait exited {r.returncode}")
        wait_for("mural run --scale 0.01", lambda: os.path.exists(ref_dir2) or
                 reference.poll() is not None, 90)
        check(os.path.exists(os.path.join(ref_dir, "report.json")),
              f"mural run --scale 0.01 wrote no report: {reference.poll()}")
        same_bytes(ref_dir, out1)
        for token in ("user.token", "worker.token"):
            mode = os.stat(os.path.join(state1, token)).st_mode & 0o777
            check(mode == 0o600, f"{token} has mode {mode:o}, not 600")
        pids = pid_files(state1)
        check("coordinator.pid" in pids and any(n.startswith("worker-") for n in pids),
              f"the launcher wrote no coordinator and worker PIDs: {pids}")
        wait_for("the first job's processes to end",
                 lambda: not any(alive(p) for p in pids.values()), 20)
        print(f"slurm_test: tokens 0600; gone after the job: {pids}")

        # 2. scancel in the middle of a job.
        state2, out2, log2 = (os.path.join(dir, n) for n in ("state2", "out2", "job2.out"))
        outputs.append(log2)
        env = {"MURAL_BIN": bin_dir, "MURAL_STATE": state2}
        r = slurm.run(["sbatch", "--parsable", "--nodes=1", "--cpus-per-task=2",
                       f"--chdir={source}", f"--output={log2}", script, SPEC, SCALE2, out2],
                      extra_env=env)
        job = r.stdout.strip().split(";")[0]
        check(job.isdigit(), f"sbatch --parsable printed {r.stdout!r}")

        def running():
            p = pid_files(state2)
            submitted = os.path.exists(os.path.join(state2, "job")) and \
                os.path.getsize(os.path.join(state2, "job")) > 0
            workers = [v for n, v in p.items() if n.startswith("worker-")]
            return p if submitted and workers and all(alive(v) for v in p.values()) else None

        pids = wait_for("job 2's coordinator, workers and submission", running, 60)
        time.sleep(2)  # into the job's trials
        check(slurm.job_state(job) == "RUNNING", f"job {job} is {slurm.job_state(job)!r}")
        before = mural_of(job, slurm.conf)
        check(len(before) >= 3, f"job {job} runs {before}, not a coordinator, a worker and "
              "mural job submit")
        cancelled = time.monotonic()
        slurm.run(["scancel", job])
        wait_for(f"job {job} to leave the queue", lambda: slurm.job_state(job) == "", 30)
        wait_for("job 2's processes to end",
                 lambda: not any(alive(p) for p in pids.values()) and not job_processes(job, slurm.conf),
                 20)
        print(f"slurm_test: scancel {job}: every process gone "
              f"{time.monotonic() - cancelled:.1f} s later: {pids}; the job's mural processes "
              f"before: {sorted(before)}, its processes after: {job_processes(job, slurm.conf)}")
        with open(log2, errors="replace") as f:
            text = f.read()
        print_file(log2, "the cancelled job's output")
        check("got SIGTERM: stopping" in text and "stopped the coordinator and the workers" in text,
              "the cancelled job's output does not say that its trap stopped everything")
        check(not os.path.exists(os.path.join(out2, "merged.mpl")) and ": done;" not in text,
              "job 2 ended before it was cancelled: nothing is left to resume")
        shown = [int(n) for n in re.findall(r"; train (\d+)/", text)]

        # 3. Workers that cannot run (mural-worker is /bin/false here): the script fails the
        # job instead of waiting for workers that will never come, and stops the coordinator.
        bad_bin = os.path.join(dir, "badbin")
        os.makedirs(bad_bin)
        for b in (mural, coordinator):
            os.symlink(b, os.path.join(bad_bin, os.path.basename(b)))
        os.symlink("/bin/false", os.path.join(bad_bin, "mural-worker"))
        state3, log3 = os.path.join(dir, "state3"), os.path.join(dir, "job3.out")
        outputs.append(log3)
        r = slurm.run(["sbatch", "--wait", "--nodes=1", f"--chdir={source}", f"--output={log3}",
                       script, SPEC, "0.01", os.path.join(dir, "out3")],
                      check_rc=False, timeout=60,
                      extra_env={"MURAL_BIN": bad_bin, "MURAL_STATE": state3})
        with open(log3, errors="replace") as f:
            text = f.read()
        check(r.returncode != 0, f"sbatch --wait exited 0 with workers that cannot run:\n{text}")
        check("the workers ended" in text, f"job 3's output does not say why it failed:\n{text}")
        pids = pid_files(state3)
        check("coordinator.pid" in pids, f"job 3 wrote no coordinator PID: {pids}")
        wait_for("job 3's processes to end", lambda: not any(alive(p) for p in pids.values()), 20)
        print(f"slurm_test: workers that cannot run: sbatch --wait exited {r.returncode}, "
              f"the job says {[l for l in text.splitlines() if 'the workers ended' in l]}, "
              f"gone: {pids}")

        # 4. The cancelled job resumed: a new submission with job 2's MURAL_STATE restarts its
        # coordinator on its database, keeps what was stored, and ends with mural run's bytes.
        log4 = os.path.join(dir, "job4.out")
        outputs.append(log4)
        r = slurm.run(["sbatch", "--wait", "--nodes=1", "--cpus-per-task=2", f"--chdir={source}",
                       f"--output={log4}", script, SPEC, SCALE2, out2],
                      check_rc=False, timeout=150,
                      extra_env={"MURAL_BIN": bin_dir, "MURAL_STATE": state2})
        print_file(log4, "the resumed job's output")
        check(r.returncode == 0, f"sbatch --wait of the resumed job exited {r.returncode}")
        with open(log4, errors="replace") as f:
            text = f.read()
        check("resuming job 1" in text, "the second submission did not resume job 1")
        _, err = reference.communicate(timeout=120)
        check(reference.returncode == 0, f"mural run exited {reference.returncode}: {err}")
        same_bytes(ref_dir2, out2)
        # What job 2 had stored was not run again: the resumed run's worker had fewer results
        # accepted than the job has trials, by at least the training trials job 2 had shown.
        with open(os.path.join(ref_dir2, "report.json")) as f:
            total = sum(json.load(f)["trials"].values())
        accepted = [int(n) for n in re.findall(r"(\d+) accepted", text)]
        check(shown and accepted, f"no progress shown by job 2 ({shown}) or no worker line in "
              f"the resumed job's output ({accepted})")
        check(sum(accepted) <= total - max(shown),
              f"the resumed run had {sum(accepted)} results accepted of the job's {total} "
              f"trials, though job 2 had shown {max(shown)} done")
        print(f"slurm_test: resumed: {sum(accepted)} of {total} trials run again "
              f"(job 2 had shown {max(shown)} training trials done)")
        print("slurm_test: PASS")
        return 0
    except (Failure, subprocess.TimeoutExpired) as e:
        failed = True
        print(f"slurm_test: FAIL: {e}")
        return 1
    finally:
        if failed:
            for path in outputs:
                print_file(path)
            slurm.print_logs()
        slurm.stop()
        if not failed:
            shutil.rmtree(dir, ignore_errors=True)
        else:
            print(f"slurm_test: kept {dir}")


if __name__ == "__main__":
    sys.exit(main())
