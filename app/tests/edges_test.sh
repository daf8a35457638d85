#!/usr/bin/env bash
# app/tests/edges_test.sh BIN — the extremes of every positive double (issue 26, edges): each of
# impactor.mass, string.density, string.tension, string.support_stiffness and impactor.speed
# at 1e-300, 1e-150, 1e-20, 1e20, 1e150 and 1e300 on the default scene, with every built-in
# solver and with auto, is answered (exit 0) or refused (exit 2, or 3 for a solver's refusal
# before starting): never a hang (a run over 30 s fails), never a crash, and no message or
# record prints inf or nan. How fast they answer is not asserted here (no timed tests); with
# --table as well, each run's exit code and whole-process wall time are printed, the slowest
# ten last, for the closing notes.
set -uo pipefail
BIN=${1:?usage: edges_test.sh BIN [--table]}
table=${2:-}
source "$(dirname "${BASH_SOURCE[0]}")/testlib.sh"  # WORK, failures, ok, bad

runs=0
cases=()
for key in impactor.mass string.density string.tension string.support_stiffness impactor.speed; do
  for v in 1e-300 1e-150 1e-20 1e20 1e150 1e300; do cases+=("$key=$v"); done
done
# and runs far longer than the contact (spectral's refusal printed "~inf mode updates")
cases+=("run.t_max=1e300" "run.t_max=1e300 string.support_stiffness=0")
for solver in auto moc spectral integral analytic fd; do
  for c in "${cases[@]}"; do
      name="$solver $c"
      sets=()
      for kv in $c; do sets+=(--set "$kv"); done
      t0=$(date +%s.%N)
      timeout 30 "$BIN" run --solver "$solver" "${sets[@]}" --json >"$WORK/out" 2>"$WORK/err"
      rc=$?
      t1=$(date +%s.%N)
      runs=$((runs + 1))
      if [[ $table == --table ]]; then
        awk -v a="$t0" -v b="$t1" -v rc="$rc" -v n="$name" \
          'BEGIN { printf "%6.2f s  exit %s  %s\n", b - a, rc, n }' >>"$WORK/table"
      fi
      if [[ $rc -eq 124 ]]; then
        bad "$name" "no answer or refusal within 30 s"
      elif [[ $rc -ne 0 && $rc -ne 2 && $rc -ne 3 ]]; then
        bad "$name" "exit $rc"
      elif grep -qiwE "nan|-nan|inf|-inf" "$WORK/err" "$WORK/out"; then
        bad "$name" "prints inf or nan: $(grep -oiwE '.{0,60}(nan|inf).{0,20}' "$WORK/err" "$WORK/out" | head -2)"
      elif [[ $rc -eq 0 ]] && ! python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$WORK/out" 2>/dev/null; then
        bad "$name" "exit 0 without a JSON record"
      elif [[ $rc -ne 0 && -s $WORK/out ]]; then
        bad "$name" "exit $rc with something on stdout"
      fi
  done
done
if [[ $table == --table ]]; then
  cat "$WORK/table"
  echo "exit codes: $(awk '{print $4}' "$WORK/table" | sort | uniq -c | tr -s ' ' | tr '\n' ',')"
  echo "slowest ten:"
  sort -n "$WORK/table" | tail -10
fi
((failures == 0)) && echo "all $runs extreme runs answered or refused, none printing inf or nan" ||
  echo "$failures of $runs failed"
((failures == 0))
