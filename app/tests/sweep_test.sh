#!/usr/bin/env bash
# app/tests/sweep_test.sh BIN — issue 12's sweeps: --grid, --jobs, --shard and merge, resume.
#   - bad input (--grid malformed, N < 1, log: with a bound <= 0, an unknown or repeated key,
#     --shard 0/2, --jobs 0, --grid with --vary, a bad Slurm array): exit 2, the flag named,
#     nothing on stdout, nothing written;
#   - sweep.csv and jumps.json byte-identical for --jobs 1, 2, 3 (a grid and a --vary sweep);
#     timings.csv has sweep.csv's rows in sweep.csv's order;
#   - 2 shards (--shard, and a simulated Slurm array of 3) merged = the unsharded sweep, byte
#     for byte (sweep.csv, jumps.json, and sweep.png when gnuplot is there), for --grid and --vary;
#     merge refuses a missing, repeated, incomplete or foreign part (exit 2, the reason named);
#   - a rerun with other arguments into DIR is refused (exit 2, naming what differs) unless
#     --force; the same arguments resume (nothing solved again);
#   - a sweep killed with SIGKILL three times at random moments and resumed writes the same
#     sweep.csv and jumps.json as an uninterrupted one, with one journal line per point.
# Run by ctest (labels "cli", "sweep") with the path of the built binary. About 20 s.
set -uo pipefail

BIN=${1:?usage: sweep_test.sh path/to/stringimpact}
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
failures=0
unset SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_COUNT SLURM_ARRAY_TASK_MIN SLURM_CPUS_PER_TASK

ok() { echo "ok    $1"; }
bad() { echo "FAIL  $1: $2"; sed 's/^/      stderr: /' "$WORK/err" | head -5; failures=$((failures + 1)); }
run() {
  "$BIN" "$@" >"$WORK/out" 2>"$WORK/err"
  RC=$?
}
# refused NAME PATTERN ARGS...: exit 2, empty stdout, stderr matching PATTERN, no --output made.
refused() {
  local name=$1 pattern=$2
  shift 2
  local dir="$WORK/refused_$name"
  run "$@" --output "$dir"
  if [[ $RC -ne 2 ]]; then bad "$name" "exit $RC, expected 2"
  elif [[ -s $WORK/out ]]; then bad "$name" "stdout not empty"
  elif [[ -e $dir ]]; then bad "$name" "created the output directory"
  elif ! grep -Eq -- "$pattern" "$WORK/err"; then bad "$name" "stderr does not match /$pattern/"
  else ok "$name"; fi
}
# same NAME DIR1 DIR2 FILES...: the files byte-identical.
same() {
  local name=$1 a=$2 b=$3 f
  shift 3
  for f in "$@"; do
    if ! cmp -s "$a/$f" "$b/$f"; then bad "$name" "$a/$f and $b/$f differ"; return; fi
  done
  ok "$name ($*)"
}
PNG=()
command -v gnuplot >/dev/null && PNG=(sweep.png)

BND="$ROOT/scenes/bounded_canonical.toml"
# A cheap grid: moc on the default scene, 6 x 9 points (about 0.2 s).
GRID=(sweep --grid string.support_stiffness=log:0.01:100:6 --grid impactor.angle_deg=0:80:9)
VARY=(sweep "$BND" --solver analytic --vary impactor.mass --from 0 --to 20 --points 201 --tol 1e-10)

# --- bad input ------------------------------------------------------------------------------
refused grid_no_equals "option '--grid'.*no KEY=" sweep --grid impactor.mass
refused grid_fields "option '--grid'.*three fields" sweep --grid impactor.mass=1:2
refused grid_n_zero "option '--grid'.*N = '0'" sweep --grid impactor.mass=1:2:0
refused grid_n_fraction "option '--grid'.*N = '2.5'" sweep --grid impactor.mass=1:2:2.5
refused grid_a_ge_b "option '--grid'.*A must be < B" sweep --grid impactor.mass=2:1:5
refused grid_nan "option '--grid'.*not a finite number" sweep --grid impactor.mass=nan:1:5
refused grid_log_nonpositive "option '--grid'.*log: spacing needs A > 0" sweep --grid string.support_stiffness=log:0:1:5
refused grid_unknown_key "option '--grid'.*'impactor.colour' is not a numeric scene key" sweep --grid impactor.colour=1:2:3
refused grid_repeated_key "option '--grid'.*given twice" sweep --grid impactor.mass=1:2:3 --grid impactor.mass=3:4:3
refused grid_invalid_scene "impactor.mass.*at impactor.mass = 0" sweep --grid impactor.mass=0:2:3
refused grid_with_vary "--grid excludes --vary" sweep --grid impactor.mass=1:2:3 --vary impactor.mass --from 1 --to 2
refused sweep_nothing "needs --vary KEY --from A --to B, or --grid" sweep
refused shard_zero "option '--shard'.*I must be in \[1, N\]" "${GRID[@]}" --shard 0/2
refused shard_over "option '--shard'.*I must be in \[1, N\]" "${GRID[@]}" --shard 3/2
refused shard_form "option '--shard'.*form I/N" "${GRID[@]}" --shard 2
refused jobs_zero "--jobs must be >= 1" "${GRID[@]}" --jobs 0
SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_COUNT=4 SLURM_ARRAY_TASK_MIN=1 \
  refused slurm_not_contiguous "SLURM_ARRAY_TASK_ID.*not a contiguous job array" "${GRID[@]}"

# A solver failure (the contact not ended by run.t_max): exit 3, the point named, nothing left.
run sweep "$BND" --solver analytic --grid impactor.mass=1:5:9 --set run.t_max=3 --jobs 2 --output "$WORK/failed"
if [[ $RC -eq 3 && ! -e $WORK/failed && ! -s $WORK/out ]] && grep -q "failed at impactor.mass = 2: the contact had not ended" "$WORK/err"; then
  ok grid_solver_failure
else bad grid_solver_failure "exit $RC"; fi

# --- --jobs: the same bytes ---------------------------------------------------------------------
for j in 1 2 3; do
  run "${GRID[@]}" --jobs $j --output "$WORK/grid_j$j"
  [[ $RC -eq 0 ]] || bad "grid_jobs_$j" "exit $RC"
  run "${VARY[@]}" --jobs $j --output "$WORK/vary_j$j"
  [[ $RC -eq 0 ]] || bad "vary_jobs_$j" "exit $RC"
done
same grid_jobs_2 "$WORK/grid_j1" "$WORK/grid_j2" sweep.csv jumps.json "${PNG[@]}"
same grid_jobs_3 "$WORK/grid_j1" "$WORK/grid_j3" sweep.csv jumps.json
same vary_jobs_2 "$WORK/vary_j1" "$WORK/vary_j2" sweep.csv jumps.json "${PNG[@]}"
same vary_jobs_3 "$WORK/vary_j1" "$WORK/vary_j3" sweep.csv jumps.json
G1="$WORK/grid_j1"
if [[ $(head -n 2 "$G1/sweep.csv" | tail -n 1) == "string.support_stiffness,impactor.angle_deg,ended,end_reason,duration,normal_velocity,tangential_velocity,slide,restitution,reflection_angle_deg,deflection,error_estimate,tolerance_met" ]] \
   && [[ $(tail -n +3 "$G1/sweep.csv" | wc -l) -eq 54 ]] \
   && diff <(tail -n +3 "$G1/sweep.csv" | cut -d, -f1,2) <(tail -n +2 "$G1/timings.csv" | cut -d, -f1,2) >/dev/null \
   && [[ $(head -n 1 "$G1/timings.csv") == "string.support_stiffness,impactor.angle_deg,wall_seconds" ]]; then
  ok grid_csv_rows
else bad grid_csv_rows "header, 54 rows, or timings.csv's rows"; fi
# The grid's row order: the first key slowest; the log axis from 0.01 to 100 exactly.
if [[ $(sed -n 3p "$G1/sweep.csv" | cut -d, -f1,2) == "0.01,0" && $(sed -n 4p "$G1/sweep.csv" | cut -d, -f1,2) == "0.01,10" && $(tail -n 1 "$G1/sweep.csv" | cut -d, -f1,2) == "100,80" ]]; then
  ok grid_row_order
else bad grid_row_order "$(sed -n 3,4p "$G1/sweep.csv" | cut -d, -f1,2 | tr '\n' ' ')"; fi

# --- shards and merge -------------------------------------------------------------------------------
for i in 1 2; do
  run "${GRID[@]}" --shard $i/2 --output "$WORK/gpart$i"
  [[ $RC -eq 0 && ! -e $WORK/gpart$i/sweep.csv ]] || bad "grid_shard_$i" "exit $RC (or a sweep.csv in a part)"
  run "${VARY[@]}" --shard $i/2 --output "$WORK/vpart$i"
  [[ $RC -eq 0 ]] || bad "vary_shard_$i" "exit $RC"
done
run merge "$WORK/gmerged" "$WORK/gpart2" "$WORK/gpart1"
[[ $RC -eq 0 ]] || bad grid_merge "exit $RC"
same grid_merge "$G1" "$WORK/gmerged" sweep.csv jumps.json "${PNG[@]}"
run merge "$WORK/vmerged" "$WORK/vpart1" "$WORK/vpart2"
[[ $RC -eq 0 ]] || bad vary_merge "exit $RC"
same vary_merge "$WORK/vary_j1" "$WORK/vmerged" sweep.csv jumps.json "${PNG[@]}"
# The shard from a (simulated) Slurm job array of 3, --array=0-2.
for id in 0 1 2; do
  SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_COUNT=3 SLURM_ARRAY_TASK_MIN=0 \
    run "${GRID[@]}" --output "$WORK/spart$id"
  [[ $RC -eq 0 ]] && grep -q "^shard $((id + 1))/3 of the sweep" "$WORK/out" || bad "slurm_env_$id" "exit $RC: $(cat "$WORK/out")"
done
run merge "$WORK/smerged" "$WORK/spart0" "$WORK/spart1" "$WORK/spart2"
same slurm_env_merge "$G1" "$WORK/smerged" sweep.csv jumps.json

# merge_refused NAME PATTERN PARTS...: exit 2, the reason, no OUTDIR.
merge_refused() {
  local name=$1 pattern=$2
  shift 2
  run merge "$WORK/mr_$name" "$@"
  if [[ $RC -ne 2 ]]; then bad "$name" "exit $RC, expected 2"
  elif [[ -e $WORK/mr_$name ]]; then bad "$name" "created OUTDIR"
  elif ! grep -Eq -- "$pattern" "$WORK/err"; then bad "$name" "stderr does not match /$pattern/"
  else ok "$name"; fi
}
merge_refused merge_missing "merge: shard\(s\) 2/2 missing" "$WORK/gpart1"
merge_refused merge_twice "merge: shard 1/2 is given twice" "$WORK/gpart1" "$WORK/gpart1" "$WORK/gpart2"
merge_refused merge_foreign "merge: .*not a shard of the same sweep" "$WORK/gpart1" "$WORK/vpart2"
merge_refused merge_mixed_counts "merge: .*shard 2/3" "$WORK/gpart1" "$WORK/spart1"
merge_refused merge_whole "merge: .*a whole sweep, not a shard" "$G1"
merge_refused merge_not_a_sweep "merge: .*holds no sweep-manifest.json" "$WORK"
cp -r "$WORK/gpart2" "$WORK/gpart2_cut"
head -n 5 "$WORK/gpart2/sweep-points.jsonl" >"$WORK/gpart2_cut/sweep-points.jsonl"
merge_refused merge_incomplete "merge: .*gpart2_cut' \(shard 2/2\) has 5 of its 27 points" "$WORK/gpart1" "$WORK/gpart2_cut"

# --- the same DIR: resume with the same arguments, refuse others ---------------------------------
run "${GRID[@]}" --output "$G1"
if [[ $RC -eq 0 ]] && grep -q " 54 points, .* [0-9]* solves" "$WORK/out" && [[ $(grep -c '"i":' "$G1/sweep-points.jsonl") -eq 54 ]]; then
  ok rerun_same_arguments
else bad rerun_same_arguments "exit $RC"; fi
# The bisection points of the jumps are journaled too: a rerun reads them back, the same bytes.
V1="$WORK/vary_j1"
cp -r "$V1" "$WORK/vary_again"
run "${VARY[@]}" --output "$WORK/vary_again" --progress
nb=$(grep -c '"b":' "$V1/sweep-points.jsonl")
if [[ $RC -eq 0 && $nb -gt 0 ]] && grep -q "resuming: 201 of 201 points from the journal, and $nb bisection points" "$WORK/err"; then
  same rerun_reads_bisections "$V1" "$WORK/vary_again" sweep.csv jumps.json
else bad rerun_reads_bisections "exit $RC, $nb bisection lines"; fi
cp -r "$G1" "$WORK/before"
run "${GRID[@]}" --tol 1e-8 --output "$G1"
if [[ $RC -eq 2 && ! -s $WORK/out ]] && grep -q "option '--output'.*holds a sweep with other arguments: tol differs" "$WORK/err" \
   && diff -r "$G1" "$WORK/before" >/dev/null; then
  ok rerun_other_arguments_refused
else bad rerun_other_arguments_refused "exit $RC"; fi
run "${GRID[@]}" --shard 1/2 --output "$G1"
if [[ $RC -eq 2 ]] && grep -q "shard differs" "$WORK/err"; then ok rerun_as_shard_refused; else bad rerun_as_shard_refused "exit $RC"; fi
run "${GRID[@]}" --tol 1e-5 --output "$G1" --force
if [[ $RC -eq 0 ]] && grep -q '"tol": 1e-05' "$G1/sweep-manifest.json" && ! cmp -s "$G1/sweep.csv" "$WORK/before/sweep.csv"; then
  ok rerun_other_arguments_force
else bad rerun_other_arguments_force "exit $RC"; fi

# --- kill -9 three times, resume: the same bytes ---------------------------------------------------
# (Journal lines: {"i": …} a point, {"b": […]} a bisection point of the jumps.)
# About 3 s uninterrupted: moc, 20 x 80 points, 2 threads.
KGRID=(sweep --grid string.support_stiffness=log:0.1:10:20 --grid impactor.angle_deg=0:60:80 --jobs 2)
NK=1600
start=$(date +%s%N)
run "${KGRID[@]}" --output "$WORK/kref"
T=$((($(date +%s%N) - start) / 1000000))
[[ $RC -eq 0 ]] || bad kill_reference "exit $RC"
echo "uninterrupted: $T ms"
K="$WORK/killed"
# Three kills that hit a running sweep (exit 137), each at a random moment of what is left of it.
kills=0
for ((try = 1; try <= 12 && kills < 3; try++)); do
  lines=$(cat "$K/sweep-points.jsonl" 2>/dev/null | wc -l)
  "$BIN" "${KGRID[@]}" --output "$K" >/dev/null 2>&1 &
  pid=$!
  ms=$(((RANDOM * 32768 + RANDOM) % (T * (NK - lines) / NK + 1)))
  sleep "$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  st=$?
  ((st == 137)) && kills=$((kills + 1))
  echo "run $try killed after ${ms} ms: exit $st, $(cat "$K/sweep-points.jsonl" 2>/dev/null | wc -l) journal lines"
  # Never a final file cut short: sweep.csv, when there, is the reference's.
  if [[ -e $K/sweep.csv ]] && ! cmp -s "$K/sweep.csv" "$WORK/kref/sweep.csv"; then bad "kill_$try" "a sweep.csv unlike the reference"; fi
  # Every journal line but a torn last one is whole: JSON, a space, 8 hex digits.
  if [[ -e $K/sweep-points.jsonl ]] && head -n -1 "$K/sweep-points.jsonl" | grep -qvE '^\{.*\} [0-9a-f]{8}$'; then bad "kill_$try" "a journal line is not whole"; fi
  if ((st != 137)); then rm -rf "$K"; fi  # it finished: start again
done
((kills == 3)) && ok "three kills ($kills)" || bad kills "only $kills of the runs were killed"
run "${KGRID[@]}" --output "$K" --progress
if [[ $RC -ne 0 ]]; then bad kill_resume "exit $RC"
else
  same kill_resume "$WORK/kref" "$K" sweep.csv jumps.json
  n=$(grep -c '"i":' "$K/sweep-points.jsonl")
  uniq=$(grep -o '"i":[0-9]*' "$K/sweep-points.jsonl" | sort -u | wc -l)
  if [[ $n -eq $NK && $uniq -eq $NK ]]; then ok "kill_resume_journal ($NK lines, $NK points)"; else bad kill_resume_journal "$n lines, $uniq points"; fi
fi
# A torn last line (a kill mid-write) is dropped and that point solved again.
cp -r "$WORK/kref" "$WORK/torn"
python3 - "$WORK/torn/sweep-points.jsonl" <<'PY'
import sys
p = sys.argv[1]
lines = open(p, "rb").read().split(b"\n")[:-1]
open(p, "wb").write(b"\n".join(lines[:100]) + b"\n" + lines[100][:40])
PY
run "${KGRID[@]}" --output "$WORK/torn" --progress
if [[ $RC -eq 0 ]] && grep -q "resuming: 100 of $NK points from the journal (a torn line dropped)" "$WORK/err"; then
  same torn_line_dropped "$WORK/kref" "$WORK/torn" sweep.csv jumps.json
else bad torn_line_dropped "exit $RC"; fi
# Progress, not on a terminal: lines with done, to go and an ETA.
if grep -Eq "^sweep: [0-9]+/$NK points done, [0-9]+ to go, ETA [0-9]+ s$" "$WORK/err"; then ok progress_lines; else bad progress_lines "no progress line"; fi

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
