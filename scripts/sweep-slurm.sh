#!/usr/bin/env bash
# scripts/sweep-slurm.sh TASKS OUTDIR SWEEP-ARGS... — a sweep on a Slurm cluster (issue 12):
# submits scripts/sweep-slurm.sbatch as a job array of TASKS tasks (shard I of TASKS into
# OUTDIR.parts/part-I, beside OUTDIR), then the merge into OUTDIR as a job that runs when
# every task has succeeded (--dependency=afterok). Logs: OUTDIR.parts/task-I.log, merge.log.
# Prints the two job ids ("ARRAY_ID MERGE_ID") on stdout.
# Extra sbatch options (partition, time, CPUs per task): SBATCH_OPTIONS, e.g.
#   SBATCH_OPTIONS="--partition=short --cpus-per-task=4" scripts/sweep-slurm.sh 8 out/big \
#     --grid string.support_stiffness=log:1e-2:1e2:41 --grid impactor.angle_deg=0:80:81
# STRINGIMPACT: the program (default: `stringimpact` on PATH), passed on to the jobs.
set -euo pipefail

TASKS=${1:?usage: sweep-slurm.sh TASKS OUTDIR SWEEP-ARGS...}
OUTDIR=${2:?usage: sweep-slurm.sh TASKS OUTDIR SWEEP-ARGS...}
shift 2
[[ $TASKS =~ ^[1-9][0-9]*$ ]] || { echo "sweep-slurm.sh: TASKS must be a whole number >= 1" >&2; exit 2; }
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
BIN=${STRINGIMPACT:-stringimpact}
OUTDIR=$(realpath -m "$OUTDIR")
PARTS=$OUTDIR.parts
mkdir -p "$PARTS"
read -r -a extra <<<"${SBATCH_OPTIONS:-}"
array=$(STRINGIMPACT=$BIN sbatch --parsable "${extra[@]}" --array=1-"$TASKS" \
  --output="$PARTS/task-%a.log" "$HERE/sweep-slurm.sbatch" "$PARTS" "$@")
array=${array%%;*}
merge_cmd=$(printf '%q merge %q' "$BIN" "$OUTDIR")
for i in $(seq 1 "$TASKS"); do merge_cmd+=$(printf ' %q' "$PARTS/part-$i"); done
merge=$(sbatch --parsable "${extra[@]}" --job-name=stringimpact-merge \
  --dependency=afterok:"$array" --output="$PARTS/merge.log" --wrap="$merge_cmd")
merge=${merge%%;*}
echo "$array $merge"
