#!/usr/bin/env bash
#SBATCH --job-name=mural-cluster
#SBATCH --ntasks-per-node=1
#SBATCH --output=mural-cluster-%j.out
#
# One MuRAL Cluster job on a SLURM allocation: a coordinator on the allocation's first node,
# one worker per node, the experiment submitted, waited for and its outputs downloaded, then
# everything stopped (also on scancel).
#
# Usage:
#   sbatch [SBATCH OPTIONS] mural-cluster.sbatch [SPEC [SCALE [OUT]]]
#
#   sbatch --nodes=4 --cpus-per-task=32 deploy/slurm/mural-cluster.sbatch \
#       plans/experiments/givengo.textpb 1 results/givengo
#
# Arguments (each also read from the environment; an argument wins):
#   SPEC   MURAL_SPEC   experiment spec (default plans/experiments/givengo.textpb); relative
#                       paths are taken from the submit directory
#   SCALE  MURAL_SCALE  multiply the spec's trial counts, in (0, 100] (default 1)
#   OUT    MURAL_OUT    where the merged and RL plans and the report go
#                       (default mural-out-$SLURM_JOB_ID)
# Environment only:
#   MURAL_BIN    directory of mural, mural-coordinator and mural-worker, either side by side
#                (an install) or a build tree (cli/, coordinator/, worker/); default: $PATH
#   MURAL_STATE  the coordinator's state: SQLite database, tokens, TLS files, logs and PIDs.
#                Every node must see it (a shared file system): the workers read the token
#                and the CA certificate from it (default mural-state-$SLURM_JOB_ID). One
#                that holds a job already (requeued, cancelled, out of time) resumes it:
#                what was stored is kept, the rest runs, the outputs are the same bytes
#   MURAL_COORDINATOR_HOST  the name the workers reach the first node by (default: its
#                $(hostname)); it is put in the coordinator's certificate
#
# Each worker runs --threads $SLURM_CPUS_PER_TASK (else the CPUs SLURM gave the job on the
# first node). The coordinator serves TLS on a port the kernel picks, with a certificate made
# for this job by a CA whose key is deleted once it has signed; both tokens are 32 random hex
# digits in 0600 files. Exit status: 0 when the job is done and downloaded, 1 when it failed,
# 2 for a usage error, 143 when cancelled.
set -euo pipefail

me="mural-cluster"
say() { echo "$me: $*" >&2; }
die() { say "$*"; exit "${2:-1}"; }

[[ -n ${SLURM_JOB_ID:-} ]] || die "not inside a SLURM job: submit with sbatch (see the usage at the top)" 2

spec=${1:-${MURAL_SPEC:-plans/experiments/givengo.textpb}}
scale=${2:-${MURAL_SCALE:-1}}
out=${3:-${MURAL_OUT:-mural-out-$SLURM_JOB_ID}}
state=${MURAL_STATE:-mural-state-$SLURM_JOB_ID}
threads=${SLURM_CPUS_PER_TASK:-${SLURM_CPUS_ON_NODE:-1}}
nodes=${SLURM_JOB_NUM_NODES:-1}
host=${MURAL_COORDINATOR_HOST:-$(hostname)}

[[ -f $spec ]] || die "spec $spec: no such file" 2
[[ $scale =~ ^[0-9]*\.?[0-9]+$ ]] || die "scale $scale: not a number" 2

# A binary from MURAL_BIN (an install directory or a build tree), else from PATH.
find_bin() {
  local name=$1 sub=$2
  if [[ -n ${MURAL_BIN:-} ]]; then
    for p in "$MURAL_BIN/$name" "$MURAL_BIN/$sub/$name"; do
      [[ -x $p ]] && { realpath "$p"; return; }
    done
    die "$name: not in MURAL_BIN=$MURAL_BIN (nor its $sub/)" 2
  fi
  command -v "$name" || die "$name: not on PATH (set MURAL_BIN)" 2
}
mural=$(find_bin mural cli)
coordinator=$(find_bin mural-coordinator coordinator)
worker=$(find_bin mural-worker worker)

# A state directory that holds a submitted job (a requeued job, or a new one given the
# MURAL_STATE of one that was cancelled or ran out of time) resumes that job.
resume=
if [[ -s $state/job && -f $state/coordinator.db ]]; then
  resume=$(head -n1 "$state/job")
  [[ $resume =~ ^[0-9]+$ ]] || die "$state/job: not a job id" 2
fi

mkdir -p "$state" "$out"
state=$(realpath "$state")
out=$(realpath "$out")
chmod 700 "$state"
umask 077

srun_pid=
coordinator_pid=
submit_pid=

# Waits up to $2 seconds for process $1 to end; true when it has.
wait_gone() {
  local pid=$1 deadline=$((SECONDS + $2))
  while kill -0 "$pid" 2>/dev/null; do
    ((SECONDS < deadline)) || return 1
    sleep 0.2
  done
}

# Stops what this script started: the workers (srun passes SIGTERM to each of them: they
# finish and report what they run, then exit), then the coordinator. Each gets 30 s before
# SIGKILL (after scancel, SLURM's own SIGKILL at KillWait may come first).
stop_all() {
  trap - TERM INT EXIT
  if [[ -n $submit_pid ]]; then kill -TERM "$submit_pid" 2>/dev/null || true; fi
  if [[ -n $srun_pid ]] && kill -0 "$srun_pid" 2>/dev/null; then
    kill -TERM "$srun_pid" 2>/dev/null || true
    wait_gone "$srun_pid" 30 || { say "workers still running after 30 s: SIGKILL"; kill -KILL "$srun_pid" 2>/dev/null || true; }
  fi
  if [[ -n $coordinator_pid ]] && kill -0 "$coordinator_pid" 2>/dev/null; then
    kill -TERM "$coordinator_pid" 2>/dev/null || true
    wait_gone "$coordinator_pid" 30 || { say "coordinator still running after 30 s: SIGKILL"; kill -KILL "$coordinator_pid" 2>/dev/null || true; }
  fi
  wait 2>/dev/null || true
  say "stopped the coordinator and the workers"
}
on_signal() {
  say "got SIG$1: stopping"
  stop_all
  exit 143
}
trap 'on_signal TERM' TERM
trap 'on_signal INT' INT
trap 'stop_all' EXIT

# Tokens: 32 hex digits from the kernel's generator, one 0600 file each.
for role in user worker; do
  od -An -N16 -tx1 /dev/urandom | tr -d ' \n' > "$state/$role.token"
  echo >> "$state/$role.token"
done

# TLS: a CA for this job only and the coordinator's certificate for every name the workers
# may use; the CA key is deleted once it has signed.
sans="DNS:$host,DNS:localhost,IP:127.0.0.1"
for name in $(hostname -s) $(hostname -f 2>/dev/null || true); do
  [[ $name == "$host" ]] || sans+=",DNS:$name"
done
for ip in $(hostname -I 2>/dev/null || true); do
  [[ $ip == *:* ]] || sans+=",IP:$ip"
done
newkey="-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes"
# shellcheck disable=SC2086
{
  openssl req -x509 $newkey -keyout "$state/ca.key" -out "$state/ca.pem" -days 30 \
    -subj "/CN=mural-cluster job $SLURM_JOB_ID CA"
  openssl req $newkey -keyout "$state/server.key" -out "$state/server.csr" -subj "/CN=$host"
  echo "subjectAltName=$sans" > "$state/server.ext"
  openssl x509 -req -in "$state/server.csr" -CA "$state/ca.pem" -CAkey "$state/ca.key" \
    -CAcreateserial -days 30 -extfile "$state/server.ext" -out "$state/server.pem"
} > "$state/openssl.log" 2>&1 || { cat "$state/openssl.log" >&2; die "openssl could not make the certificates"; }
rm -f "$state/ca.key" "$state/server.csr"
chmod 644 "$state/ca.pem" "$state/server.pem"

# The coordinator, here on the first node; the kernel picks the port. (What a previous run
# left, its log and PIDs, goes first: its "listening on" line is not this one's.)
rm -f "$state/coordinator.log" "$state/workers.log" "$state"/*.pid
"$coordinator" --listen 0.0.0.0:0 --http-listen off --db "$state/coordinator.db" \
  --user-token-file "$state/user.token" --worker-token-file "$state/worker.token" \
  --tls-cert "$state/server.pem" --tls-key "$state/server.key" \
  > "$state/coordinator.log" 2>&1 &
coordinator_pid=$!
echo "$coordinator_pid" > "$state/coordinator.pid"
port=
for ((i = 0; i < 300; i++)); do
  line=$(grep -s -m1 'listening on' "$state/coordinator.log" || true)
  if [[ -n $line ]]; then port=${line##*:}; port=${port%% *}; break; fi
  kill -0 "$coordinator_pid" 2>/dev/null || { cat "$state/coordinator.log" >&2; die "the coordinator exited"; }
  sleep 0.1
done
[[ $port =~ ^[0-9]+$ ]] || { cat "$state/coordinator.log" >&2; die "the coordinator did not start within 30 s"; }
address="$host:$port"
say "coordinator at $address (state in $state)"

export MURAL_COORDINATOR=$address MURAL_TOKEN_FILE=$state/user.token MURAL_TLS_CA=$state/ca.pem

# One worker per node. Each writes its PID to the state directory (so that what runs can be
# found by PID) and becomes mural-worker.
srun_args=(--nodes="$nodes" --ntasks="$nodes" --ntasks-per-node=1 --kill-on-bad-exit=0)
[[ -n ${SLURM_CPUS_PER_TASK:-} ]] && srun_args+=(--cpus-per-task="$SLURM_CPUS_PER_TASK")
# shellcheck disable=SC2016  # expanded by the bash on each node
srun "${srun_args[@]}" bash -c 'echo $$ > "$1/worker-$(hostname)-$SLURM_PROCID.pid"; exec "$2" --coordinator "$3" --token-file "$1/worker.token" --tls-ca "$1/ca.pem" --threads "$4"' \
  mural-worker-step "$state" "$worker" "$address" "$threads" > "$state/workers.log" 2>&1 &
srun_pid=$!
echo "$srun_pid" > "$state/srun.pid"
say "$nodes worker(s), $threads thread(s) each"

# The job: submitted (or resumed) and waited for in the background, so that a signal reaches
# the trap at once instead of after the wait. Workers that all end first (mural-worker cannot
# run on the nodes, srun cannot start them) end the job instead of leaving it waiting for none.
if [[ -n $resume ]]; then
  say "resuming job $resume as it was submitted (SPEC and SCALE are not read again)"
  "$mural" job watch "$resume" >&2 &
else
  "$mural" job submit "$spec" --scale "$scale" --wait > "$state/job" &
fi
submit_pid=$!
status=0
ended=
wait -n -p ended "$submit_pid" "$srun_pid" || status=$?
if [[ $ended == "$srun_pid" ]]; then
  srun_pid=
  tail -n 20 "$state/workers.log" >&2
  die "the workers ended (status $status) before the job: see $state/workers.log"
fi
submit_pid=
job=$(head -n1 "$state/job")
[[ $job =~ ^[0-9]+$ ]] || die "the job was not submitted (see above)"
if ((status != 0)); then
  "$mural" job status "$job" >&2 || true
  die "job $job did not finish"
fi
say "job $job done; downloading into $out"
"$mural" job download "$job" --what merged -o "$out" >/dev/null
"$mural" job download "$job" --what rl -o "$out" >/dev/null
"$mural" job report "$job" -o "$out" >/dev/null
"$mural" workers || true
stop_all
say "outputs in $out: $(cd "$out" && echo *)"
