#!/usr/bin/env bash
# app/tests/sweep_slurm_test.sh BIN — issue 12: a sweep as a 4-task Slurm job array, for real.
#
# Starts a single-node Slurm on this machine (munged if none answers, slurmctld and slurmd,
# no cgroups; /work/shared/cluster-recipes.md), with its configuration, state, spool, pid and
# log files in a temporary directory and free ports; submits scripts/sweep-slurm.sh (the array
# of scripts/sweep-slurm.sbatch, then the merge as a dependent job), waits for the merge, and
# compares OUTDIR with the unsharded sweep: sweep.csv and jumps.json byte for byte. The daemons
# it started are stopped by PID on exit, whatever happens (trap EXIT).
# Needs root and Debian's slurmctld slurmd slurm-client munge (scripts/setup.sh installs them):
# without the packages it is skipped (exit 77); with them but not root it fails, saying so.
# Run by ctest (labels "cli", "sweep", "slurm"). About 10–20 s.
set -uo pipefail

BIN=$(realpath "${1:?usage: sweep_slurm_test.sh path/to/stringimpact}")
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
for c in slurmctld slurmd sbatch scontrol munged munge unmunge; do
  if ! command -v "$c" >/dev/null 2>&1 && [[ ! -x /usr/sbin/$c ]]; then
    echo "SKIP: $c is not installed (Debian: slurmctld slurmd slurm-client munge; scripts/setup.sh)"
    exit 77
  fi
done
if [[ $(id -u) -ne 0 ]]; then
  echo "FAIL: the Slurm test must run as root (it starts munged, slurmctld and slurmd itself)"
  exit 1
fi
unset SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_COUNT SLURM_ARRAY_TASK_MIN SLURM_JOB_ID
W=$(mktemp -d /tmp/stringimpact-slurm.XXXXXX)
chmod 755 "$W"
PIDS=()
MUNGE_PID=""
cleanup() {
  [[ -n ${SLURM_CONF:-} && -e $W/ctld.pid ]] && scancel --quiet --name=stringimpact-sweep,stringimpact-merge 2>/dev/null
  local p
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null
  done
  if [[ -n $MUNGE_PID ]]; then
    kill -TERM "$MUNGE_PID" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$MUNGE_PID" 2>/dev/null || break; sleep 0.1; done
  fi
  rm -rf "$W"
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP  # so that the EXIT trap stops the daemons on a signal too
fail() {
  echo "FAIL  $1"
  for f in "$W"/*.log "$W"/out.parts/*.log; do
    [[ -e $f ]] && { echo "---- $f"; tail -n 15 "$f"; }
  done
  exit 1
}

# munge: ours unless one already answers.
if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  echo "munged: already running"
else
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge
  runuser -u munge -- /usr/sbin/munged || fail "munged did not start"
  for _ in $(seq 50); do [[ -s /run/munge/munged.pid ]] && break; sleep 0.1; done
  MUNGE_PID=$(cat /run/munge/munged.pid 2>/dev/null)
  munge -n | unmunge >/dev/null 2>&1 || fail "munge -n | unmunge does not say Success"
  echo "munged: started (pid $MUNGE_PID)"
fi

# Two free TCP ports.
read -r CTLD_PORT SLURMD_PORT < <(python3 -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in ss))')
HOST=$(hostname -s)
export SLURM_CONF=$W/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=stringimpact-test
SlurmctldHost=$HOST
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/ctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/slurmctld.log
SlurmdLogFile=$W/slurmd.log
SchedulerType=sched/backfill
NodeName=$HOST CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
mkdir -p "$W/state" "$W/spool"
start=$(date +%s%N)
slurmctld -D -f "$SLURM_CONF" >"$W/slurmctld.out.log" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >"$W/slurmd.out.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 300); do
  state=$(sinfo -h -n "$HOST" -o %T 2>/dev/null | head -n 1)
  [[ $state == idle ]] && break
  sleep 0.1
done
[[ $state == idle ]] || fail "the node is not idle after 30 s (state: '${state:-none}')"
echo "slurm: node $HOST idle after $((($(date +%s%N) - start) / 1000000)) ms (ports $CTLD_PORT, $SLURMD_PORT)"

# The sweep: moc on a 8 x 12 grid (0.4 s of solving in all).
ARGS=(--grid string.support_stiffness=log:0.01:100:8 --grid impactor.angle_deg=0:77:12)
"$BIN" sweep "${ARGS[@]}" --output "$W/unsharded" >/dev/null 2>"$W/unsharded.log" || fail "the unsharded sweep failed"
submit=$(date +%s%N)
ids=$(STRINGIMPACT=$BIN bash "$ROOT/scripts/sweep-slurm.sh" 4 "$W/out" "${ARGS[@]}" 2>"$W/submit.log") \
  || fail "sweep-slurm.sh: $(cat "$W/submit.log")"
read -r ARRAY MERGE <<<"$ids"
echo "submitted: array job $ARRAY (4 tasks), merge job $MERGE"
for _ in $(seq 1200); do
  js=$(scontrol show job "$MERGE" -o 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2)
  case $js in
    COMPLETED) break ;;
    FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE) fail "the merge job ended $js" ;;
  esac
  # A dependency that can never be met (a task failed) leaves the merge pending for ever.
  if scontrol show job "$MERGE" -o 2>/dev/null | grep -q 'Reason=DependencyNeverSatisfied'; then
    fail "a task of the array failed (the merge's dependency can never be met)"
  fi
  sleep 0.1
done
[[ $js == COMPLETED ]] || fail "the merge job is not done after 120 s (state: ${js:-gone})"
echo "slurm: array and merge done $((($(date +%s%N) - submit) / 1000000)) ms after submission"
for i in 1 2 3 4; do
  grep -q "^shard $i/4 of the sweep" "$W/out.parts/task-$i.log" || fail "task $i did not compute shard $i/4"
done
for f in sweep.csv jumps.json; do
  cmp -s "$W/unsharded/$f" "$W/out/$f" || fail "$f of the Slurm array differs from the unsharded sweep's"
done
echo "ok    slurm_array_merge (sweep.csv jumps.json byte-identical to the unsharded sweep)"
echo "all checks passed"
