#!/usr/bin/env bash
# scripts/sweep-slurm.sbatch — one task of a sweep run as a Slurm job array (issue 12).
#
#   sbatch --array=1-4 scripts/sweep-slurm.sbatch PARTS SWEEP-ARGS...
#
# Task I of the N tasks of the array computes shard I of N of `stringimpact sweep SWEEP-ARGS`
# (the sweep reads SLURM_ARRAY_TASK_ID, _COUNT and _MIN: no --shard needed) into
# PARTS/part-I. A task that is killed resumes where it stopped when requeued (scontrol requeue:
# the same array variables) or run with --shard I/N; `sbatch --array=I` alone would make it
# shard 1/1, which the part's manifest refuses. When all have finished, `stringimpact merge OUTDIR PARTS/part-*`
# writes into OUTDIR what the unsharded sweep writes; scripts/sweep-slurm.sh submits both
# (the merge as a job that depends on the array). STRINGIMPACT: the program (default:
# `stringimpact` on PATH). Each task uses the CPUs Slurm gives it (--cpus-per-task: --jobs
# defaults to SLURM_CPUS_PER_TASK).
#SBATCH --job-name=stringimpact-sweep
#SBATCH --array=1-4
#SBATCH --cpus-per-task=1
#SBATCH --output=stringimpact-sweep-%A_%a.log
set -euo pipefail

PARTS=${1:?usage: sbatch --array=1-N sweep-slurm.sbatch PARTS SWEEP-ARGS...}
shift
: "${SLURM_ARRAY_TASK_ID:?not a task of a job array (sbatch --array=1-N)}"
mkdir -p "$PARTS"
index=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1))
exec "${STRINGIMPACT:-stringimpact}" sweep "$@" --output "$PARTS/part-$index"
