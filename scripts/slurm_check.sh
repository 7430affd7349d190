#!/usr/bin/env bash
# avn's grid on a real Slurm, on this machine: installs Debian's slurm-wlm and munge when missing,
# starts munged, slurmctld and slurmd with a generated one-node slurm.conf (in a temporary folder,
# through SLURM_CONF; nothing under /etc/slurm is touched), submits a tiny grid (2 configs × 2
# seeds) with `avn experiment --slurm --submit`, requeues one task from outside while it runs
# (`scontrol requeue`: SIGTERM) and sends another Slurm's time-limit warning (USR1 to the batch
# shell), waits, and checks that every run finished, that both interrupted runs' metrics equal
# uninterrupted runs' line for line, and that the collection job ran. Needs root (the daemons and
# apt-get). Prints a summary; exits non-zero on any failed check.
#
#   bash scripts/slurm_check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq slurm-wlm munge >/dev/null
fi
cargo build --workspace --release --locked -q
avn="$root/target/release/avn"

work=$(mktemp -d -t avn-slurm.XXXXXX)
echo "work folder: $work"
cleanup() {
  [ -f "$work/slurmd.pid" ] && kill "$(cat "$work/slurmd.pid")" 2>/dev/null || true
  [ -f "$work/slurmctld.pid" ] && kill "$(cat "$work/slurmctld.pid")" 2>/dev/null || true
}
trap cleanup EXIT

# munge: one key, the daemon as its own user.
if ! pgrep -x munged >/dev/null; then
  mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
  fi
  chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
  chmod 400 /etc/munge/munge.key
  runuser -u munge -- /usr/sbin/munged
fi

host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 8 / 10 ))
mkdir -p "$work/state" "$work/spool" "$work/jobs"
cat >"$work/slurm.conf" <<EOF
ClusterName=avncheck
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobRequeue=1
KillWait=30
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$work/slurm.conf"
/usr/sbin/slurmctld -c
/usr/sbin/slurmd
for _ in $(seq 60); do
  sinfo -h -o '%T' 2>/dev/null | grep -qx idle && break
  sleep 1
done
sinfo -h -o '%T' | grep -qx idle || { echo "the node never became idle"; tail -20 "$work"/slurm*.log; exit 1; }
echo "slurm $(sinfo -V | awk '{print $2}'): node $host idle, $cpus CPUs"

# The grid: two configs × two seeds, 60 short updates each, and the same grid run straight.
cat >"$work/base.toml" <<'EOF'
[world]
scenes = "val"
episodes_per_scene = 4
max_steps = 200

[model]
preset = "cpu"
visual = "depth"

[train]
n_envs = 2
num_steps = 8
num_updates = 60
seed = 0
checkpoint_interval = 100

[ppo]
epochs = 2
minibatches = 2

[eval]
interval = 10
val_episodes = 3
test_episodes = 4
EOF
sed 's/^epochs = 2/epochs = 1/' "$work/base.toml" >"$work/one_epoch.toml"
for which in grid ref; do
  cat >"$work/$which.toml" <<EOF
out = "$work/$which"
configs = ["$work/base.toml", "$work/one_epoch.toml"]
seeds = [0, 1]

[[evaluations]]
name = "heard"
scenes = "test"
sounds = "train"
episodes = 2
EOF
done
RAYON_NUM_THREADS=1 "$avn" experiment "$work/ref.toml" >/dev/null 2>"$work/ref.log"

submitted=$("$avn" experiment "$work/grid.toml" --slurm "$work/jobs" --cpus-per-task 1 --submit)
array=$(awk '/^array/ {print $2}' <<<"$submitted")
collect=$(awk '/^collect/ {print $2}' <<<"$submitted")
echo "submitted: array job $array (4 tasks), collection job $collect after it"

# Interrupt two tasks mid-run: task 0 requeued from outside (SIGTERM), task 1 warned (USR1).
lines() { [ -f "$1/metrics.jsonl" ] && wc -l <"$1/metrics.jsonl" || echo 0; }
# Fires the interruption once the run is under way, then waits for the task's log to show avn's
# clean stop. (scancel may report "try again later" and retry by itself while the signal has
# already been delivered: the log, not its status, says what happened.)
interrupt() {
  local dir=$1 how=$2 task=$3 sig=$4 n=0
  for _ in $(seq 600); do
    n=$(lines "$dir")
    [ "$n" -ge 3 ] && break
    sleep 0.1
  done
  case $how in
    requeue) timeout 60 scontrol requeue "${array}_$task" 2>>"$work/interrupt.log" & ;;
    usr1) timeout 60 scancel --batch --signal=USR1 "${array}_$task" 2>>"$work/interrupt.log" & ;;
  esac
  for _ in $(seq 300); do
    if grep -qs "stopped by $sig" "$work"/jobs/logs/*_"$task".out; then
      echo "task $task: $how after $n updates: avn stopped cleanly ($sig)"
      return 0
    fi
    sleep 0.1
  done
  echo "FAIL: task $task: no clean stop seen after $how"
  return 1
}
# One at a time: Slurm refuses to signal a task while another task of the array changes state.
interrupt "$work/grid/one_epoch-seed0" usr1 1 SIGUSR1
interrupt "$work/grid/base-seed0" requeue 0 SIGTERM

for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$array,$collect" 2>/dev/null)" ] && break
  sleep 1
done
if [ -n "$(squeue -h -j "$array,$collect" 2>/dev/null)" ]; then
  echo "jobs still queued after 10 minutes:"; squeue; exit 1
fi

echo "--- avn experiment --status"
"$avn" experiment "$work/grid.toml" --status | tee "$work/status.txt"
fail=0
[ "$(grep -c 'finished' "$work/status.txt")" -eq 4 ] || { echo "FAIL: not every run finished"; fail=1; }
for run in base-seed0 one_epoch-seed0 base-seed1 one_epoch-seed1; do
  if python3 - "$work/grid/$run/metrics.jsonl" "$work/ref/$run/metrics.jsonl" <<'EOF'
import json, sys
drop = {"fps", "env_s", "infer_s", "learn_s"}
a, b = ([{k: v for k, v in json.loads(l).items() if k not in drop} for l in open(p)] for p in sys.argv[1:])
sys.exit(0 if a == b and len(a) == 60 else 1)
EOF
  then echo "$run: metrics.jsonl equal to the uninterrupted run's (60 lines)"
  else echo "FAIL: $run: metrics.jsonl differs from the uninterrupted run's"; fail=1; fi
done
for task in 0 1; do
  log=$(ls "$work"/jobs/logs/*_"$task".out)
  restarts=$(grep -c '^task ' "$log")
  stops=$(grep -c 'requeueing' "$log" || true)
  echo "task $task: started $restarts times, $stops clean stop(s) requeued by the task itself"
  [ "$restarts" -ge 2 ] || { echo "FAIL: task $task was not restarted"; fail=1; }
done
stopped=$(grep -h 'stopped by' "$work"/jobs/logs/*.out | sed 's/^error: //' | sort -u || true)
echo "stops logged: ${stopped:-none}"
clog=$(ls "$work"/jobs/logs/*collect*.out)
if grep -q 'paired differences' "$clog" && ls "$work"/grid/*/eval-heard.json >/dev/null; then
  echo "collection job $collect: evaluations written, comparison printed"
else
  echo "FAIL: the collection job did not compare"; tail -20 "$clog"; fail=1
fi
[ "$fail" -eq 0 ] && echo "slurm check passed" || { echo "slurm check FAILED (logs in $work)"; exit 1; }
