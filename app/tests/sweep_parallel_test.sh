#!/usr/bin/env bash
# app/tests/sweep_parallel_test.sh BIN — issue 12: a sweep run under GNU parallel as two shards
# (`parallel stringimpact sweep ... --shard {}/2 --output part{} ::: 1 2`), then merged: the
# merged sweep.csv and jumps.json (and sweep.png with gnuplot) are byte-identical to the
# unsharded sweep's, for a --grid and for a --vary sweep (whose jumps merge refines).
# Skipped (exit 77) when GNU parallel is not installed (Debian: parallel; scripts/setup.sh).
# Run by ctest (labels "cli", "sweep"). About 5 s.
set -uo pipefail

BIN=$(realpath "${1:?usage: sweep_parallel_test.sh path/to/stringimpact}")
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
if ! command -v parallel >/dev/null 2>&1 || ! parallel --version 2>/dev/null | grep -q "GNU parallel"; then
  echo "SKIP: GNU parallel is not installed (Debian: parallel; scripts/setup.sh)"
  exit 77
fi
unset SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_COUNT SLURM_ARRAY_TASK_MIN
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK" || exit 1
failures=0
FILES=(sweep.csv jumps.json)
command -v gnuplot >/dev/null && FILES+=(sweep.png)

check() {  # NAME ARGS...: unsharded vs two shards under parallel, merged
  local name=$1 f
  shift
  "$BIN" sweep "$@" --output "$name-whole" >/dev/null 2>"$name.err" || { echo "FAIL  $name: the unsharded sweep failed"; cat "$name.err"; failures=$((failures + 1)); return; }
  if ! parallel --will-cite --halt now,fail=1 "$BIN" sweep "$@" --shard {}/2 --output "$name-part{}" \
       '>' "$name-part{}.out" '2>&1' ::: 1 2; then
    echo "FAIL  $name: a shard failed under parallel"; cat "$name"-part*.out; failures=$((failures + 1)); return
  fi
  if ! "$BIN" merge "$name-merged" "$name-part1" "$name-part2" >/dev/null 2>"$name.err"; then
    echo "FAIL  $name: merge failed"; cat "$name.err"; failures=$((failures + 1)); return
  fi
  for f in "${FILES[@]}"; do
    if ! cmp -s "$name-whole/$f" "$name-merged/$f"; then
      echo "FAIL  $name: $f differs between the unsharded and the merged sweep"; failures=$((failures + 1)); return
    fi
  done
  echo "ok    $name (${FILES[*]} byte-identical; $(grep -h '^shard' "$name"-part*.out | cut -d';' -f1 | tr '\n' ' '))"
}
check grid --grid string.support_stiffness=log:0.01:100:7 --grid impactor.angle_deg=0:80:11
check vary "$ROOT/scenes/bounded_canonical.toml" --solver analytic --vary impactor.mass --from 0 --to 56 --points 1401 --tol 1e-12 --x-scale 0.5

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
