#!/usr/bin/env bash
# scripts/results/test_quick.sh BUILD OUTDIR — the ctest test results_quick (label slow):
# scripts/results.sh --quick --build BUILD OUTDIR (OUTDIR in the build tree, removed first), then
# scripts/results/check.py OUTDIR --quick (each page exists, has the header, its tables' numbers
# parse, its pictures exist); and, before the run, the refusals that cost nothing: a non-empty
# OUTDIR without --force, and with --force one that results.sh did not write (exit 2, untouched).
# After the run: a second run without --force is refused. About 2 minutes.
set -uo pipefail

BUILD=${1:?usage: test_quick.sh BUILD OUTDIR}
OUT=${2:?usage: test_quick.sh BUILD OUTDIR}
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
SCRIPT=$ROOT/scripts/results.sh
fails=0
bad() { echo "results_quick: FAIL $*" >&2; fails=$((fails + 1)); }
ok() { echo "results_quick: ok $*"; }

rm -rf -- "$OUT" "$OUT.foreign"
mkdir -p -- "$OUT.foreign" && echo keep >"$OUT.foreign/x"
bash "$SCRIPT" --quick --build "$BUILD" "$OUT.foreign" >/dev/null 2>"$OUT.err"
rc=$?
if ((rc != 2)) || ! grep -q 'not empty' "$OUT.err"; then bad "non-empty OUTDIR without --force: exit $rc"
else ok "non-empty OUTDIR refused"; fi
bash "$SCRIPT" --quick --force --build "$BUILD" "$OUT.foreign" >/dev/null 2>"$OUT.err"
rc=$?
if ((rc != 2)) || ! grep -q 'not written by' "$OUT.err"; then bad "--force on a directory not ours: exit $rc"
elif [[ $(ls -A -- "$OUT.foreign") != x ]]; then bad "--force on a directory not ours: it was changed"
else ok "--force on a directory not ours refused"; fi
bash "$SCRIPT" --quick --bogus "$OUT" >/dev/null 2>"$OUT.err"
rc=$?
if ((rc != 2)) || [[ -e $OUT ]]; then bad "unknown option: exit $rc"; else ok "unknown option refused"; fi
rm -rf -- "$OUT.foreign"

start=$SECONDS
bash "$SCRIPT" --quick --build "$BUILD" "$OUT" 2>"$OUT.err"
rc=$?
if ((rc != 0)); then
  bad "results.sh --quick: exit $rc"
  tail -n 20 "$OUT.err" >&2
else
  ok "results.sh --quick in $((SECONDS - start)) s"
  n=$(grep -c '^results.sh: \[' "$OUT.err")
  if ((n >= 10)); then ok "$n progress lines"; else bad "only $n progress lines on stderr"; fi
  if /usr/bin/python3 "$ROOT/scripts/results/check.py" "$OUT" --quick; then ok "check.py"; else bad "check.py"; fi
  leftovers=$(find "$(dirname -- "$OUT")" -maxdepth 1 -name ".$(basename -- "$OUT").*" | head -n 3)
  [[ -z $leftovers ]] && ok "no temporary directory left" || bad "left behind: $leftovers"
  bash "$SCRIPT" --quick --build "$BUILD" "$OUT" >/dev/null 2>"$OUT.err2"
  rc=$?
  if ((rc != 2)); then bad "a second run without --force: exit $rc"; else ok "a second run without --force refused"; fi
  rm -f -- "$OUT.err2"
fi
((fails == 0)) && { echo "results_quick: all passed"; rm -f -- "$OUT.err"; exit 0; }
echo "results_quick: $fails failure(s)" >&2
exit 1
