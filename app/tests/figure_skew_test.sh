#!/usr/bin/env bash
# app/tests/figure_skew_test.sh BIN — scripts/figure-skew.sh on a 3-angle grid (SKEW_ANGLES):
# skew.csv's header and rows, each row equal to a direct `stringimpact run`; a cell that runs
# too long (a wrapper binary sleeping at beta = 0.01, phi0 = 89.9 deg, SKEW_TIMEOUT=5; moc itself
# answers that cell in ~0.05 s since its graded steps) and one that fails (a wrapper exiting 3) are NaN rows and rows of skew-failures.csv, the script exits 3
# and still writes the picture; OUTDIR is refused when not empty (without --force) and --force
# replaces only the script's files; bad SKEW_ANGLES are refused (exit 2).
# Run by ctest (label "cli") with the path of the built binary.
set -uo pipefail

BIN=${1:?usage: figure_skew_test.sh path/to/stringimpact}
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
SCRIPT="$ROOT/scripts/figure-skew.sh"
source "$(dirname "${BASH_SOURCE[0]}")/testlib.sh"  # WORK, failures, ok, bad

# A binary that runs past the limit at one cell (beta = 0.01, phi0 = 89.9 deg), the real one
# elsewhere.
cat >"$WORK/slow" <<EOF
#!/usr/bin/env bash
s=0; a=0
for x in "\$@"; do
  [[ \$x == string.support_stiffness=0.0001 ]] && s=1
  [[ \$x == impactor.angle_deg=89.9 ]] && a=1
done
(( s && a )) && exec sleep 60
exec "$BIN" "\$@"
EOF
chmod +x "$WORK/slow"

# fig OUTDIR [--force]: the script with the test's grid; status in $RC, stderr in $WORK/err.
fig() {
  STRINGIMPACT=$WORK/slow SKEW_ANGLES="0 45 89.9" SKEW_TIMEOUT=5 bash "$SCRIPT" "$@" >"$WORK/out" 2>"$WORK/err"
  RC=$?
}

fig "$WORK/fig"
if [[ $RC -ne 3 ]]; then bad figure_runs "exit $RC, expected 3 (one cell times out)"
elif [[ -s $WORK/out ]]; then bad figure_runs "stdout not empty"
elif ! grep -q '^figure-skew.sh:   9/9  beta = ' "$WORK/err"; then bad figure_runs "no progress line 9/9"
elif ! grep -q '^figure-skew.sh: 9 runs in [0-9]* s: 8 ok, 1 timeout$' "$WORK/err"; then
  bad figure_runs "summary line: $(grep 'runs in' "$WORK/err")"
else ok figure_runs; fi

if [[ $(head -n 1 "$WORK/fig/skew.csv") == "beta,phi0_deg,tau_star,K,phi_star_deg,z_star,error_estimate" ]]; then
  ok csv_header
else bad csv_header "$(head -n 1 "$WORK/fig/skew.csv")"; fi
if [[ $(head -n 1 "$WORK/fig/skew-failures.csv") == "beta,phi0_deg,status,reason" ]] &&
   [[ $(tail -n +2 "$WORK/fig/skew-failures.csv") == '0.01,89.9,timeout,"still running after 5 s, stopped: the limit a run (SKEW_TIMEOUT)"' ]]; then
  ok failures_csv
else bad failures_csv "$(cat "$WORK/fig/skew-failures.csv")"; fi
if command -v gnuplot >/dev/null 2>&1; then
  if [[ $(head -c 4 "$WORK/fig/skew.png" | od -An -tx1 | tr -d ' \n') == 89504e47 ]]; then ok png
  else bad png "skew.png is not a PNG"; fi
fi
if [[ -z $(find "$WORK/fig" -name '.*') ]]; then ok no_temporaries; else bad no_temporaries "$(ls -A "$WORK/fig")"; fi

# Every row: the direct run's numbers, bit for bit (NaN for the one that timed out).
if python3 - "$WORK/fig/skew.csv" "$BIN" "$ROOT/scenes/default.toml" <<'EOF'
import csv, json, math, subprocess, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [(r["beta"], r["phi0_deg"]) for r in rows] == [
    (b, a) for b in ("100", "1", "0.01") for a in ("0", "45", "89.9")], rows
k = {"100": "10000", "1": "1", "0.01": "0.0001"}
for r in rows:
    vals = [r[c] for c in ("tau_star", "K", "phi_star_deg", "z_star", "error_estimate")]
    if (r["beta"], r["phi0_deg"]) == ("0.01", "89.9"):
        assert vals == ["NaN"] * 5, r
        continue
    out = subprocess.run([sys.argv[2], "run", sys.argv[3], "--solver", "moc", "--tol", "1e-6",
                          "--json", "--set", "impactor.angle_deg=" + r["phi0_deg"],
                          "--set", "string.support_stiffness=" + k[r["beta"]],
                          "--set", "run.t_max=1e6"], check=True, capture_output=True, text=True)
    d = json.loads(out.stdout)
    want = [d["dimensionless"]["tau_star"], d["contact"]["restitution"],
            d["contact"]["reflection_angle_deg"], d["dimensionless"]["z_star"],
            d["accuracy"]["error_estimate"]]
    assert [float(v) for v in vals] == want, (r, want)
# A check on the physics, not only on the plumbing: seed 000 (d) and (c) at phi0 = 45.
t45 = {r["beta"]: float(r["tau_star"]) for r in rows if r["phi0_deg"] == "45"}
assert t45["100"] < t45["1"] < t45["0.01"], t45
EOF
then ok rows_match_direct_runs; else bad rows_match_direct_runs "see above"; fi

# A run that fails (exit 3): a wrapper standing in for the binary at beta = 1, phi0 = 45.
cat >"$WORK/wrapper" <<EOF
#!/usr/bin/env bash
for a in "\$@"; do
  [[ \$a == string.support_stiffness=1 ]] && { echo "stringimpact: error: solver 'moc' failed: a test failure" >&2; exit 3; }
done
exec "$BIN" "\$@"
EOF
chmod +x "$WORK/wrapper"
STRINGIMPACT=$WORK/wrapper SKEW_ANGLES="45" bash "$SCRIPT" "$WORK/fig_fail" >"$WORK/out" 2>"$WORK/err"
RC=$?
if [[ $RC -eq 3 ]] &&
   [[ $(tail -n +2 "$WORK/fig_fail/skew-failures.csv") == "1,45,failed,exit 3: solver 'moc' failed: a test failure" ]] &&
   grep -q '^1,45,NaN,NaN,NaN,NaN,NaN$' "$WORK/fig_fail/skew.csv" &&
   [[ $(grep -c ',45,[0-9]' "$WORK/fig_fail/skew.csv") -eq 2 ]] &&
   grep -q "^  beta = 1, phi0 = 45 deg: failed: exit 3: solver 'moc' failed: a test failure$" "$WORK/err"; then
  ok failed_cell
else bad failed_cell "exit $RC; $(cat "$WORK/fig_fail/skew-failures.csv" 2>/dev/null)"; fi

# OUTDIR not empty: refused before any run, untouched; --force replaces our files only.
mkdir -p "$WORK/full" && echo keep >"$WORK/full/keep.txt"
fig "$WORK/full"
if [[ $RC -eq 2 && $(ls -A "$WORK/full") == keep.txt ]] && grep -q -- '--force' "$WORK/err" &&
   ! grep -q 'runs in' "$WORK/err"; then
  ok refuses_not_empty
else bad refuses_not_empty "exit $RC; $(ls -A "$WORK/full")"; fi
echo old >"$WORK/fig/notes.txt"
SKEW_ANGLES="10" STRINGIMPACT=$BIN SKEW_TIMEOUT=5 bash "$SCRIPT" --force "$WORK/fig" >"$WORK/out" 2>"$WORK/err"
RC=$?
if [[ $RC -eq 0 && $(cat "$WORK/fig/notes.txt") == old && $(wc -l <"$WORK/fig/skew.csv") -eq 4 &&
      $(wc -l <"$WORK/fig/skew-failures.csv") -eq 1 ]]; then
  ok force_replaces_ours
else bad force_replaces_ours "exit $RC"; fi

# Bad knobs: exit 2, nothing created.
for angles in "90" "45;true" "1e1" "-1" '$(id)'; do
  STRINGIMPACT=$BIN SKEW_ANGLES="$angles" bash "$SCRIPT" "$WORK/bad" >"$WORK/out" 2>"$WORK/err"
  RC=$?
  if [[ $RC -eq 2 && ! -e $WORK/bad ]]; then ok "bad_angles $angles"; else bad "bad_angles $angles" "exit $RC"; fi
done
bash "$SCRIPT" "$WORK/a" "$WORK/b" >"$WORK/out" 2>"$WORK/err"
RC=$?
if [[ $RC -eq 2 ]] && grep -q usage "$WORK/err"; then ok usage; else bad usage "exit $RC"; fi
STRINGIMPACT=$BIN bash "$SCRIPT" "$(printf 'x\ny')" >"$WORK/out" 2>"$WORK/err"
RC=$?
if [[ $RC -eq 2 ]] && grep -q 'control character' "$WORK/err"; then ok outdir_newline; else bad outdir_newline "exit $RC"; fi

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
