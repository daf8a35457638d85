#!/usr/bin/env bash
# app/tests/auto_test.sh BIN — `--solver auto`, the default (issue 11): an exact reduction when
# the scene has one (analytic: h = 0; central impact on an infinite string; central impact in
# the middle of a bounded string without support), otherwise the fastest solver that supports
# the scene (moc); the JSON's "solver" is the solver used and "solver_choice" "auto" or "user";
# sweep and critical choose one solver for the whole scan and say so.
# Run by ctest (label "cli") with the path of the built binary.
set -uo pipefail

BIN=${1:?usage: auto_test.sh path/to/stringimpact}
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
S="$ROOT/scenes"
source "$(dirname "${BASH_SOURCE[0]}")/testlib.sh"  # WORK, failures, ok, bad

# run OUT ARGS...: stdout in OUT, stderr in $WORK/err, status in $RC.
run() {
  local out=$1
  shift
  "$BIN" "$@" >"$out" 2>"$WORK/err"
  RC=$?
}

# same_as NAME AUTO_ARGS -- SOLVER: the default run (no --solver) and `--solver auto` pick
# SOLVER with solver_choice "auto", and their contact, dimensionless and accuracy blocks are
# exactly those of `--solver SOLVER` (solver_choice "user").
same_as() {
  local name=$1 solver=${!#}
  local args=("${@:2:$#-3}")
  run "$WORK/a.json" run "${args[@]}" --json
  [[ $RC -eq 0 ]] || { bad "$name" "default run: exit $RC"; return; }
  run "$WORK/b.json" run "${args[@]}" --solver auto --json
  [[ $RC -eq 0 ]] || { bad "$name" "--solver auto: exit $RC"; return; }
  run "$WORK/u.json" run "${args[@]}" --solver "$solver" --json
  [[ $RC -eq 0 ]] || { bad "$name" "--solver $solver: exit $RC"; return; }
  if python3 - "$WORK/a.json" "$WORK/b.json" "$WORK/u.json" "$solver" <<'EOF'
import json, sys
a, b, u = (json.load(open(p)) for p in sys.argv[1:4])
solver = sys.argv[4]
for d in (a, b):
    assert d["solver"] == solver, ("solver", d["solver"], solver)
    assert d["solver_choice"] == "auto", d["solver_choice"]
assert u["solver"] == solver and u["solver_choice"] == "user", (u["solver"], u["solver_choice"])
for block in ["contact", "dimensionless", "contacts", "contacts_complete"]:
    for d in (a, b):
        assert d[block] == u[block], (block, d[block], u[block])
assert a["accuracy"] == u["accuracy"], (a["accuracy"], u["accuracy"])
EOF
  then ok "$name"; else bad "$name" "auto's record differs from --solver $solver's"; fi
}

# The exact reductions.
same_as h0_skew_analytic "$S/h0_skew30.toml" -- analytic
same_as h0_central_analytic "$S/h0_skew30.toml" --set impactor.angle_deg=0 -- analytic
same_as central_infinite_analytic "$S/central_beta1.toml" -- analytic
same_as central_infinite_beta100_analytic "$S/central_beta1.toml" --set string.support_stiffness=1e4 -- analytic
same_as bounded_central_analytic "$S/bounded_canonical.toml" -- analytic
# No exact reduction: moc, the fastest general solver.
same_as default_scene_moc -- moc
same_as bounded_skew_moc "$S/bounded_canonical.toml" --set impactor.angle_deg=30 -- moc
same_as bounded_supported_moc "$S/bounded_canonical.toml" --set string.support_stiffness=0.02 -- moc
same_as central_off_middle_moc "$S/bounded_canonical.toml" --set impactor.position=0.25 -- moc
# analytic's central inversion is checked for beta >= 1e-14 only: below, auto takes the first
# ranked solver that supports the scene (`solvers` only: that contact lasts ~1e15 mu; moc
# refuses beta < 1e-9, so integral, which then refuses the run before starting).
run "$WORK/o.json" solvers "$S/central_beta1.toml" --set string.support_stiffness=1e-30 --json
if [[ $RC -eq 0 ]] && python3 - "$WORK/o.json" <<'EOF'
import json, sys
lst = json.load(open(sys.argv[1]))
ok = [e for e in lst if e["supports"]]
chosen = [e["name"] for e in lst if e["default"]]
assert "analytic" not in [e["name"] for e in ok], ok
ranked = sorted((e for e in ok if e["auto_rank"] is not None), key=lambda e: e["auto_rank"])
assert "moc" not in [e["name"] for e in ok], ok
assert ranked and chosen == [ranked[0]["name"]], (chosen, ranked)
EOF
then ok beyond_analytic_range_next_ranked; else bad beyond_analytic_range_next_ranked "exit $RC"; fi

# At a --tol a solver declares it cannot reach (traits.finest_tol), auto passes it over for
# the next that supports the scene and declares it (issue 11): --tol 1e-12 goes to integral
# (moc's reliable reach is 1e-11; 1e-12 is its rounding floor, met on 39 of 800 angles 0-60°),
# and its answer meets the tolerance and agrees with moc's; 1e-11 stays with moc. Below every
# declared reach (central impact at --tol 1e-15) the first that supports the scene is taken
# (analytic, not fd), and its answer says not met.
same_as tol_1e-11_moc --tol 1e-11 -- moc
same_as tol_1e-12_integral --tol 1e-12 -- integral
run "$WORK/a.json" run --tol 1e-12 --json
run "$WORK/u.json" run --tol 1e-12 --solver moc --json
if python3 - "$WORK/a.json" "$WORK/u.json" <<'EOF'
import json, sys
a, u = (json.load(open(p)) for p in sys.argv[1:3])
assert a["accuracy"]["tolerance_met"] and a["accuracy"]["error_estimate"] <= 1e-12, a["accuracy"]
# the two agree within the sum of their estimates (relative, on tau*)
ta, tu = a["dimensionless"]["tau_star"], u["dimensionless"]["tau_star"]
assert abs(ta - tu) <= (a["accuracy"]["error_estimate"] + u["accuracy"]["error_estimate"]) * ta, (ta, tu)
EOF
then ok tol_1e-12_met_and_agrees_with_moc; else bad tol_1e-12_met_and_agrees_with_moc "records"; fi
run "$WORK/o.txt" run --tol 1e-12
if [[ $RC -eq 0 ]] && grep -Eq '^  solver choice +auto \(.*declares reaching --tol 1e-12; passed over: moc \(its finest --tol is 1e-11\)\)$' "$WORK/o.txt"; then
  ok tol_choice_note
else bad tol_choice_note "exit $RC; $(grep 'solver choice' "$WORK/o.txt")"; fi
same_as tol_below_every_reach_analytic "$S/central_beta1.toml" --tol 1e-15 -- analytic

# The main job's numbers (scripts/run-default.sh): unchanged by the new default.
run "$WORK/o.json" run --json
if [[ $RC -eq 0 ]] && python3 - "$WORK/o.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["solver"] == "moc" and d["solver_choice"] == "auto", d["solver"]
# Within the claimed estimate of the reference (integral at --tol 1e-13, estimate 6.5e-14).
est = d["accuracy"]["error_estimate"]
assert est <= 1e-6, d["accuracy"]
assert abs(d["dimensionless"]["tau_star"] - 4.235274792781663) <= est * 4.2353, d["dimensionless"]
assert abs(d["contact"]["restitution"] - 0.377159810573045) <= 2 * est, d["contact"]
EOF
then ok default_scene_numbers; else bad default_scene_numbers "exit $RC or numbers"; fi

# The summary says how the solver was chosen.
run "$WORK/o.txt" run "$S/h0_skew30.toml"
if [[ $RC -eq 0 ]] && grep -Eq '^  solver +analytic$' "$WORK/o.txt" &&
   grep -Eq '^  solver choice +auto \(an exact reduction of the scene\)$' "$WORK/o.txt"; then
  ok summary_auto
else bad summary_auto "exit $RC; $(grep solver "$WORK/o.txt")"; fi
run "$WORK/o.txt" run --solver moc
if [[ $RC -eq 0 ]] && grep -Eq '^  solver choice +user$' "$WORK/o.txt"; then ok summary_user
else bad summary_user "exit $RC; $(grep solver "$WORK/o.txt")"; fi
# summary.json (--output) carries solver_choice as the --json record does.
run "$WORK/o.txt" run "$S/central_beta1.toml" --output "$WORK/outdir"
if [[ $RC -eq 0 ]] && python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert (d["solver"], d["solver_choice"]) == ("analytic", "auto"), d["solver"]' "$WORK/outdir/summary.json"; then
  ok summary_json_output
else bad summary_json_output "exit $RC"; fi

# Nothing supports the scene: exit 2, nothing on stdout, every solver's reason.
run "$WORK/o.txt" run --set string.support_stiffness=1e308
if [[ $RC -eq 2 && ! -s $WORK/o.txt ]] &&
   grep -q '^stringimpact: error: --solver auto: no registered solver supports this scene:$' "$WORK/err" &&
   grep -q '^  moc: .*above the largest moc resolves' "$WORK/err" &&
   grep -q '^  analytic: ' "$WORK/err" && grep -q '^  fd: ' "$WORK/err"; then
  ok nothing_supports
else bad nothing_supports "exit $RC"; fi
# "auto" is not a solver one can register or name as unknown; the unknown-name message offers it.
run "$WORK/o.txt" run --solver nosuch
if [[ $RC -eq 2 ]] && grep -q "available: moc, .*, or auto" "$WORK/err"; then ok unknown_offers_auto
else bad unknown_offers_auto "exit $RC"; fi

# `solvers` marks the one auto takes for the scene.
for case in "default|moc|" "h0|analytic|$S/h0_skew30.toml" "bounded|analytic|$S/bounded_canonical.toml"; do
  IFS='|' read -r name want scene <<<"$case"
  run "$WORK/o.json" solvers ${scene:+"$scene"} --json
  if [[ $RC -eq 0 ]] && python3 -c '
import json, sys
lst = json.load(open(sys.argv[1]))
assert [e["name"] for e in lst if e["default"]] == [sys.argv[2]], lst
assert all("exact" in e and "auto_rank" in e for e in lst)
' "$WORK/o.json" "$want"; then ok "solvers_json_default_$name"; else bad "solvers_json_default_$name" "exit $RC"; fi
  run "$WORK/o.txt" solvers ${scene:+"$scene"}
  if [[ $RC -eq 0 ]] && grep -q "^$want (default: --solver auto takes it here)$" "$WORK/o.txt" &&
     grep -Eq "^    .*: $want \(" "$WORK/o.txt"; then
    ok "solvers_text_$name"
  else bad "solvers_text_$name" "$(cat "$WORK/o.txt")"; fi
done

# critical: one solver for the scan, named with its choice (bounded central: analytic).
run "$WORK/o.json" critical "$S/bounded_canonical.toml" --vary impactor.mass --from 2 --to 6 --samples 41 --json
if [[ $RC -eq 0 ]] && python3 - "$WORK/o.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert len(d) == 1 and d[0]["solver"] == "analytic" and d[0]["solver_choice"] == "auto", d
assert abs(d[0]["value"] / 2 - 1.7283321887616) < 1e-5, d
EOF
then ok critical_auto_json; else bad critical_auto_json "exit $RC"; fi
run "$WORK/o.txt" critical "$S/bounded_canonical.toml" --vary impactor.mass --from 2 --to 6 --samples 41
if [[ $RC -eq 0 ]] && grep -q "(solver analytic, chosen by --solver auto for the whole scan, 41 samples" "$WORK/o.txt"; then
  ok critical_auto_text
else bad critical_auto_text "$(head -n 1 "$WORK/o.txt")"; fi
run "$WORK/o.json" critical "$S/bounded_canonical.toml" --solver analytic --vary impactor.mass --from 2 --to 6 --samples 41 --json
if [[ $RC -eq 0 ]] && python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d[0]["solver_choice"] == "user", d' "$WORK/o.json"; then
  ok critical_user_json
else bad critical_user_json "exit $RC"; fi

# sweep over the angle on the default scene: analytic does phi0 = 0 alone (central), so the
# scan is moc's throughout, and says so.
run "$WORK/o.txt" sweep --vary impactor.angle_deg --from 0 --to 40 --points 5 --output "$WORK/sw"
if [[ $RC -ne 0 ]]; then bad sweep_auto_one_solver "exit $RC"
elif ! grep -q "(solver moc, chosen by --solver auto for the whole scan)" "$WORK/o.txt"; then
  bad sweep_auto_one_solver "stdout: $(head -n 1 "$WORK/o.txt")"
elif ! head -n 1 "$WORK/sw/sweep.csv" | grep -q ", solver moc (--solver auto: no exact reduction of every scene of the scan; the fastest solver that supports them all);"; then
  bad sweep_auto_one_solver "sweep.csv: $(head -n 1 "$WORK/sw/sweep.csv")"
else ok sweep_auto_one_solver; fi
# ... and its phi0 = 0 row is moc's own, not analytic's.
run "$WORK/o.json" run --solver moc --set impactor.angle_deg=0 --json
if [[ $RC -eq 0 ]] && python3 - "$WORK/sw/sweep.csv" "$WORK/o.json" <<'EOF'
import csv, json, sys
rows = [r for r in csv.reader(l for l in open(sys.argv[1]) if not l.startswith("#") and l.strip())]
hdr, first = rows[0], rows[1]
d = json.load(open(sys.argv[2]))
assert float(first[hdr.index("impactor.angle_deg")]) == 0, first
assert float(first[hdr.index("duration")]) == d["contact"]["duration"], (first, d["contact"])
EOF
then ok sweep_auto_row_is_moc; else bad sweep_auto_row_is_moc "exit $RC"; fi

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
