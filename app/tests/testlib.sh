# app/tests/testlib.sh — the shell tests' common preamble, sourced after `set -uo pipefail`:
# WORK, a temporary directory removed on exit; `failures`, the count of failed checks; `ok NAME`
# and `bad NAME REASON` to report a check (bad also shows the last TESTLIB_STDERR_LINES lines,
# default 8, of $WORK/err, where the tests keep the last command's stderr); `run ARGS...`, $BIN
# with stdout in $WORK/out, stderr in $WORK/err and the status in $RC (a test that runs it
# otherwise defines its own run after sourcing this).
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
failures=0
ok() { echo "ok    $1"; }
bad() {
  echo "FAIL  $1: $2"
  [[ -f $WORK/err ]] && sed 's/^/      stderr: /' "$WORK/err" | tail -"${TESTLIB_STDERR_LINES:-8}"
  failures=$((failures + 1))
}
run() {
  "$BIN" "$@" >"$WORK/out" 2>"$WORK/err"
  RC=$?
}
