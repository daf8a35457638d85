#!/usr/bin/env bash
# app/tests/cli_test.sh BIN — the command-line contract of `stringimpact`:
# exit codes (0 ok, 2 bad input, 3 solver failure or, with --strict, an unmet tolerance),
# nothing on stdout and nothing written to --output on error, --json printing exactly one
# JSON object, accuracy.requested_tol / tolerance_met with the warning when unmet, a contact
# that had not ended (a warning, null t*, the state at t_max) and the trace's level.
# (Hostile strings and output directories: hostile_output_test.sh and kill_test.sh.)
# Run by ctest (label "cli") with the path of the built binary.
set -uo pipefail

BIN=${1:?usage: cli_test.sh path/to/stringimpact}
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
failures=0

ok() { echo "ok    $1"; }
bad() { echo "FAIL  $1: $2"; sed 's/^/      stderr: /' "$WORK/err"; failures=$((failures + 1)); }

# run ARGS...: runs the binary, stdout in $WORK/out, stderr in $WORK/err, status in $RC.
run() {
  "$BIN" "$@" >"$WORK/out" 2>"$WORK/err"
  RC=$?
}

# refused NAME CODE PATTERN ARGS...: must exit CODE with empty stdout, stderr matching
# PATTERN (grep -E), and must not create the --output directory it is given.
refused() {
  local name=$1 code=$2 pattern=$3
  shift 3
  local dir="$WORK/out_$name"
  run "$@" --output "$dir"
  if [[ $RC -ne $code ]]; then bad "$name" "exit $RC, expected $code"; return; fi
  if [[ -s $WORK/out ]]; then bad "$name" "stdout not empty: $(head -c 200 "$WORK/out")"; return; fi
  if [[ -e $dir ]]; then bad "$name" "created the output directory"; return; fi
  if ! grep -Eq -- "$pattern" "$WORK/err"; then bad "$name" "stderr does not match /$pattern/"; return; fi
  ok "$name"
}

# --- bad input: exit 2, nothing written ------------------------------------------------
refused unknown_solver 2 "unknown solver 'nosuch'.*moc.*analytic.*or auto" run --solver nosuch
refused unknown_scene_key 2 "scene key 'impactor.colour'" run --set impactor.colour=red
# A moving load (a prescribed path with v2 != 0): fd refuses a massless force (its u0' does
# not converge on the grid), moc a guided mass whose run reaches an end (the singular case);
# a free head off the middle of a string with ends has no exact reduction.
refused prescribed_moving_load_fd 2 "fd: a massless moving force is not answered" \
  run "$ROOT/scenes/moving_force.toml" --solver fd
refused prescribed_moving_load_ends 2 "moc: the guided rigid mass reaches the fixed end .*singular case" \
  run --solver moc --set impactor.path='"prescribed"' --set string.right_end=5
refused free_head_off_middle 2 "analytic: with a free path .*prescribed" \
  run --solver analytic --set string.support_stiffness=0 --set impactor.angle_deg=0 \
  --set string.left_end=-1 --set string.right_end=1 --set impactor.position=0.3 \
  --set contact.law='"hertz"' --set contact.stiffness=50
refused unknown_scene_section 2 "scene key 'colour'" run --set colour.red=1
refused bad_scene_value 2 "scene key 'impactor.mass'" run --set impactor.mass=-1
refused bad_scene_type 2 "scene key 'impactor.mass'" run --set impactor.mass=heavy
refused malformed_override 2 "scene key 'impactor.mass'" run --set impactor.mass
refused both_velocity_forms 2 "both velocity forms" run --set impactor.normal_speed=1
refused tol_and_resolution 2 "tol.*resolution|resolution.*tol" run --tol 1e-3 --resolution 10
refused tol_too_big 2 "--tol" run --tol 2
refused tol_zero 2 "--tol" run --tol 0
refused tol_nan 2 "--tol" run --tol nan
refused resolution_zero 2 "--resolution" run --resolution 0
refused unknown_flag 2 "colour" run --colour
refused missing_scene_file 2 "nonexistent.toml" run "$WORK/nonexistent.toml"
printf '[string]\ndensity = 1\ntension = = 1\n' >"$WORK/syntax.toml"
refused toml_syntax_error 2 "syntax.toml.*line 3" run "$WORK/syntax.toml"

# --force needs --output (so no directory argument here).
run run --force
if [[ $RC -eq 2 && ! -s $WORK/out ]]; then ok force_without_output; else bad force_without_output "exit $RC"; fi

run
if [[ $RC -eq 2 && ! -s $WORK/out ]]; then ok no_subcommand; else bad no_subcommand "exit $RC"; fi

# --output into an existing non-empty directory without --force: refused, left untouched.
mkdir -p "$WORK/full"
echo keep >"$WORK/full/keep.txt"
run run --output "$WORK/full"
if [[ $RC -ne 2 ]]; then bad output_not_empty "exit $RC, expected 2"
elif [[ -s $WORK/out ]]; then bad output_not_empty "stdout not empty"
elif [[ $(ls -A "$WORK/full") != keep.txt ]]; then bad output_not_empty "directory was changed: $(ls -A "$WORK/full")"
elif ! grep -q -- "--force" "$WORK/err"; then bad output_not_empty "message does not mention --force"
else ok output_not_empty; fi

# A solver that does not support the scene: exit 2, its reason, the alternatives.
# The default scene (h > 0, skew) has no exact solution, so `analytic` refuses it.
refused analytic_unsupported 2 "analytic.*does not support" run --solver analytic
if grep -q "moc" "$WORK/err"; then ok analytic_unsupported_names_alternatives
else bad analytic_unsupported_names_alternatives "stderr does not name moc"; fi

# --- informational verbs ---------------------------------------------------------------
run --version
if [[ $RC -eq 0 ]] && grep -q "stringimpact" "$WORK/out"; then ok version; else bad version "exit $RC"; fi
run solvers
if [[ $RC -eq 0 ]] && grep -q "^moc" "$WORK/out" && grep -q "^analytic" "$WORK/out"; then
  ok solvers
else bad solvers "exit $RC"; fi

# --- successful runs (conditional while the solvers are being written) -----------------
# check_json FILE: exactly one JSON object with the contract fields, all numbers finite.
check_json() {
  python3 - "$1" <<'EOF'
import json, math, sys

def no_constants(name):
    raise ValueError("non-finite number in JSON: " + name)

with open(sys.argv[1]) as f:
    d = json.load(f, parse_constant=no_constants)  # one document, nothing after it
assert isinstance(d, dict), "not a JSON object"
contract = {
    "contact": ["ended", "duration", "normal_velocity", "tangential_velocity", "slide",
                "restitution", "reflection_angle_deg", "deflection"],
    "dimensionless": ["beta", "tau_star", "z_star", "impact_angle_deg"],
    "accuracy": ["error_estimate", "method", "requested_tol", "tolerance_met"],
    "diagnostics": ["energy_drift", "wave_momentum_drift"],
    "cost": ["wall_seconds", "resolution", "work", "levels", "path"],
}
missing = [k for k in ["solver", "solver_choice", "scene", *contract] if k not in d]
missing += [f"{s}.{k}" for s, ks in contract.items() if s in d for k in ks if k not in d[s]]
assert not missing, f"missing fields: {missing}"
for s in ["string", "impactor", "run", "output"]:
    assert s in d["scene"], f"scene.{s} missing"

def walk(x):
    if isinstance(x, float):
        assert math.isfinite(x)
    elif isinstance(x, dict):
        for v in x.values(): walk(v)
    elif isinstance(x, list):
        for v in x: walk(v)
walk(d)
EOF
}

# json_run NAME ARGS...: the run must succeed and its stdout pass check_json.
json_run() {
  local name=$1
  shift
  run "$@"
  if [[ $RC -ne 0 ]]; then bad $name "exit $RC"; return; fi
  if check_json "$WORK/out" 2>"$WORK/err"; then ok "$name"; else bad "$name" "bad JSON on stdout"; fi
}
json_run json_default run --json
json_run json_central_analytic run "$ROOT/scenes/central_beta1.toml" --solver analytic --json
json_run json_h0_analytic run "$ROOT/scenes/h0_skew30.toml" --solver analytic --json

# A bounded string (seed 001, β = 1): two contacts, listed in "contacts"; "contact" is the first.
run run "$ROOT/scenes/bounded_canonical.toml" --solver moc --json
if [[ $RC -ne 0 ]]; then bad json_bounded_contacts "exit $RC"
elif python3 - "$WORK/out" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
c = d["contacts"]
assert len(c) == 2 and d["contacts_complete"] is True, c
for k in ["start", "end", "ended", "normal_velocity", "tangential_velocity", "restitution"]:
    assert all(k in x for x in c), k
assert c[0]["end"] == d["contact"]["duration"] and c[0]["start"] == 0, c[0]
assert abs(c[0]["end"] - 3.067667641618) < 1e-9 and abs(c[1]["start"] - 4.2492464699) < 1e-8, c
assert c[1]["start"] > c[0]["end"], c
EOF
then ok json_bounded_contacts; else bad json_bounded_contacts "contacts list"; fi

# --output writes the files, and summary.json is the --json record.
run run --output "$WORK/result" --set 'output.snapshot_times=[0.5,1]'
if [[ $RC -ne 0 ]]; then
  bad output_files "exit $RC"
else
  header=$(head -n 1 "$WORK/result/timeseries.csv" 2>/dev/null)
  if [[ $header != "t,u0,u0_dot,l,l_dot,contact_force,string_energy,point_energy" ]]; then
    bad output_files "timeseries.csv header: '$header'"
  elif ! check_json "$WORK/result/summary.json" 2>"$WORK/err"; then
    bad output_files "summary.json"
  elif [[ $(wc -l <"$WORK/result/timeseries.csv") -lt 3 ]]; then
    bad output_files "timeseries.csv has no rows"
  else
    ok output_files
  fi
  # With --force the same directory may be reused.
  run run --output "$WORK/result" --force
  if [[ $RC -eq 0 ]]; then ok output_force; else bad output_force "exit $RC"; fi
fi

# --- silent states said (issue 24) --------------------------------------------------------
# A contact that had not ended by run.t_max: exit 0 (a state, not an error), one warning line
# on stderr, no t* (duration and tau_star null), the state at t_max under its own names.
run run --set run.t_max=0.5 --json
if [[ $RC -ne 0 ]]; then bad not_ended_json "exit $RC, expected 0"
elif [[ $(grep -c . "$WORK/err") -ne 1 ]] || ! grep -Eq '^stringimpact: warning: the contact had not ended at t_max = 0\.5 \(run\.t_max; tau = 2 rho a t/m = 0\.5\): ' "$WORK/err"; then
  bad not_ended_json "not one warning line on stderr"
elif ! check_json "$WORK/out" 2>>"$WORK/err"; then bad not_ended_json "bad JSON on stdout"
elif ! python3 - "$WORK/out" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
c, n = d["contact"], d["dimensionless"]
assert c["ended"] is False and c["end_reason"] == "t_max", c
assert c["duration"] is None and n["tau_star"] is None, (c, n)
s = c["state_at_t_max"]
assert abs(s["time"] - 0.5) < 1e-12 and abs(n["tau_at_t_max"] - 0.5) < 1e-12, (s, n)
for k in ["normal_velocity", "tangential_velocity", "slide", "restitution",
          "reflection_angle_deg", "deflection"]:
    assert s[k] == c[k], k
assert d["trace_level"] is None  # no --output: no trace
EOF
then bad not_ended_json "the record: $(head -c 600 "$WORK/out")"
else ok not_ended_json; fi
# The table says so; --strict is about the tolerance only (exit 0 here).
run run --set run.t_max=0.5 --strict
if [[ $RC -ne 0 ]]; then bad not_ended_table "exit $RC, expected 0"
elif ! grep -Eq '^  contact ended +no \(had not ended at t_max = 0\.5\)$' "$WORK/out"; then bad not_ended_table "contact ended row: $(grep 'contact ended' "$WORK/out")"
elif ! grep -Eq '^  tau\* = 2 rho a t\*/m +- \(contact had not ended at t_max; tau at t_max = 0\.5\)$' "$WORK/out"; then bad not_ended_table "tau* row: $(grep 'tau\*' "$WORK/out")"
elif ! grep -Eq '^  K \(energy restitution\) +[0-9.]+ \(at t_max\)$' "$WORK/out"; then bad not_ended_table "K row: $(grep '^  K' "$WORK/out")"
elif ! grep -q "warning: the contact had not ended at t_max = 0.5" "$WORK/err"; then bad not_ended_table "no warning"
else ok not_ended_table; fi
# A contact that ended: no such warning, state_at_t_max and tau_at_t_max null.
run run --json
if [[ $RC -eq 0 ]] && ! grep -q "had not ended" "$WORK/err" && python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert d["contact"]["ended"] and d["contact"]["state_at_t_max"] is None
assert d["dimensionless"]["tau_at_t_max"] is None and d["dimensionless"]["tau_star"] > 0' "$WORK/out"; then
  ok ended_no_t_max_state
else bad ended_no_t_max_state "exit $RC"; fi

# The trace's level is in the record: one run, at the record's resolution, not extrapolated,
# and how far its end is from the (extrapolated) summary; its last row is that run's end.
# trace_level_check DIR RES_EXPR: summary.json's trace_level against cost.resolution.
trace_level_check() {
  python3 - "$1" "$2" <<'EOF'
import csv, json, sys
d = json.load(open(sys.argv[1] + "/summary.json"))
t, cost = d["trace_level"], d["cost"]
assert t is not None, "no trace_level"
assert t["resolution"] == cost["resolution"], (t, cost)
assert t["extrapolated"] is False and t["description"], t
diff = t["difference_from_summary"]
assert eval(sys.argv[2]), (sys.argv[2], t)
rows = list(csv.DictReader(open(sys.argv[1] + "/timeseries.csv")))
end = float(rows[-1]["t"])
dur = d["contact"]["duration"]
assert abs(end - dur) <= max(10 * diff * dur, 1e-12), (end, dur, diff)
EOF
}
run run --solver moc --output "$WORK/trace_tol"
if [[ $RC -eq 0 ]] && trace_level_check "$WORK/trace_tol" '1e-7 < diff < 1e-3 and "best level, not extrapolated" in t["description"]' 2>"$WORK/err"; then
  ok trace_level_tol
else bad trace_level_tol "exit $RC"; fi
run run --solver moc --resolution 16 --output "$WORK/trace_res"
if [[ $RC -eq 0 ]] && trace_level_check "$WORK/trace_res" 'diff == 0 and t["resolution"] == 16' 2>"$WORK/err"; then
  ok trace_level_resolution
else bad trace_level_resolution "exit $RC"; fi
run run --solver integral --output "$WORK/trace_integral"
if [[ $RC -eq 0 ]] && trace_level_check "$WORK/trace_integral" '1e-7 < diff < 1e-3' 2>"$WORK/err"; then
  ok trace_level_integral
else bad trace_level_integral "exit $RC"; fi
run run "$ROOT/scenes/central_beta1.toml" --solver analytic --output "$WORK/trace_exact"
if [[ $RC -eq 0 ]] && trace_level_check "$WORK/trace_exact" 'diff == 0 and "exact" in t["description"]' 2>"$WORK/err"; then
  ok trace_level_exact
else bad trace_level_exact "exit $RC"; fi
run run --solver moc --output "$WORK/trace_table"
if [[ $RC -eq 0 ]] && grep -Eq '^  trace +resolution [0-9]+, the best level, not extrapolated .*; [0-9.e+-]+ from the summary$' "$WORK/out"; then
  ok trace_level_table
else bad trace_level_table "exit $RC; $(grep '^  trace' "$WORK/out")"; fi

# --- the tolerance: said when it is not met (issue 9) -------------------------------------
# (moc named: its estimates and messages are the ones checked.)
# tol_json FILE EXPR: the JSON record in FILE satisfies the python expression EXPR on `a`
# (its "accuracy").
tol_json() {
  python3 -c 'import json, sys; a = json.load(open(sys.argv[1]))["accuracy"]; sys.exit(0 if eval(sys.argv[2]) else 1)' "$1" "$2"
}
run run --solver moc --tol 1e-300 --json
if [[ $RC -ne 0 ]]; then bad tol_unmet "exit $RC, expected 0 (without --strict)"
elif ! tol_json "$WORK/out" 'a["tolerance_met"] is False and a["requested_tol"] == 1e-300'; then bad tol_unmet "accuracy: $(head -c 300 "$WORK/out")"
elif [[ $(grep -c . "$WORK/err") -ne 1 ]] || ! grep -Eq '^stringimpact: warning: the tolerance was not met: error estimate [0-9.e+-]+ > --tol 1e-300 \(solver moc\)$' "$WORK/err"; then
  bad tol_unmet "not one warning line on stderr"
else ok tol_unmet; fi
run run --solver moc --tol 1e-300 --json --strict
if [[ $RC -ne 3 ]]; then bad tol_unmet_strict "exit $RC, expected 3"
elif ! tol_json "$WORK/out" 'a["tolerance_met"] is False'; then bad tol_unmet_strict "the record is still printed with --strict"
elif ! grep -q "warning: the tolerance was not met" "$WORK/err"; then bad tol_unmet_strict "no warning"
else ok tol_unmet_strict; fi
run run --solver moc --tol 1e-300
if [[ $RC -eq 0 ]] && grep -Eq '^  tolerance met +NO \(estimate [0-9.e+-]+ > 1e-300\)$' "$WORK/out"; then ok tol_unmet_table
else bad tol_unmet_table "exit $RC; table: $(grep -i toler "$WORK/out")"; fi
run run --solver moc --tol 1e-300 --strict --output "$WORK/strict_out"
if [[ $RC -eq 3 ]] && tol_json "$WORK/strict_out/summary.json" 'a["tolerance_met"] is False'; then ok tol_unmet_strict_output
else bad tol_unmet_strict_output "exit $RC"; fi
run run --solver moc --json --strict
if [[ $RC -ne 0 ]]; then bad tol_default_met "exit $RC"
elif ! tol_json "$WORK/out" 'a["tolerance_met"] is True and a["requested_tol"] == 1e-6 and a["error_estimate"] <= 1e-6'; then bad tol_default_met "accuracy"
elif grep -q warning "$WORK/err"; then bad tol_default_met "a warning on stderr"
else ok tol_default_met; fi
run run --solver moc --tol 1e-8
if [[ $RC -eq 0 ]] && grep -Eq '^  tolerance met +yes \(estimate [0-9.e+-]+ <= 1e-08\)$' "$WORK/out"; then ok tol_met_table
else bad tol_met_table "table: $(grep -i toler "$WORK/out")"; fi
run run --solver moc --resolution 16 --json --strict
if [[ $RC -eq 0 ]] && tol_json "$WORK/out" 'a["tolerance_met"] is None and a["requested_tol"] is None' && ! grep -q warning "$WORK/err"; then
  ok tol_resolution_null
else bad tol_resolution_null "exit $RC"; fi
run run --solver moc --tol 1e-8 --progress
if [[ $RC -eq 0 ]] && [[ $(tail -n 1 "$WORK/err") =~ ^moc:\ done:\ resolution\ [0-9]+,\ [0-9]+\ levels?,\ error\ estimate\ [0-9.e+-]+\ \(tolerance\ 1e-08\ met\),\ [0-9.e+-]+\ s$ ]]; then
  ok progress_done_line
else bad progress_done_line "last stderr line: $(tail -n 1 "$WORK/err")"; fi
run run --solver moc --tol 1e-300 --progress
if grep -q "^moc: done: .*(tolerance 1e-300 NOT met)" "$WORK/err"; then ok progress_done_unmet; else bad progress_done_unmet "no done line"; fi

# --- critical and sweep (issue 5) -------------------------------------------------------
BND="$ROOT/scenes/bounded_canonical.toml"

# refused_plain NAME CODE PATTERN ARGS...: like `refused`, for verbs without --output.
refused_plain() {
  local name=$1 code=$2 pattern=$3
  shift 3
  run "$@"
  if [[ $RC -ne $code ]]; then bad "$name" "exit $RC, expected $code"; return; fi
  if [[ -s $WORK/out ]]; then bad "$name" "stdout not empty: $(head -c 200 "$WORK/out")"; return; fi
  if ! grep -Eq -- "$pattern" "$WORK/err"; then bad "$name" "stderr does not match /$pattern/"; return; fi
  ok "$name"
}
CRIT=(critical "$BND" --solver analytic)
refused_plain critical_unknown_key 2 "option '--vary'.*impactor.colour" "${CRIT[@]}" --vary impactor.colour --from 1 --to 2
refused_plain critical_nonnumeric_key 2 "option '--vary'.*output.snapshot_points" "${CRIT[@]}" --vary output.snapshot_points --from 2 --to 5
refused_plain critical_from_eq_to 2 "option '--from'.*--to" "${CRIT[@]}" --vary impactor.mass --from 5 --to 5
refused_plain critical_from_gt_to 2 "option '--from'.*--to" "${CRIT[@]}" --vary impactor.mass --from 6 --to 5
refused_plain critical_from_nonnumeric 2 "--from" "${CRIT[@]}" --vary impactor.mass --from abc --to 5
refused_plain critical_to_nonnumeric 2 "--to" "${CRIT[@]}" --vary impactor.mass --from 1 --to 5x
refused_plain critical_from_nan 2 "--from" "${CRIT[@]}" --vary impactor.mass --from nan --to 5
refused_plain critical_missing_vary 2 "--vary" "${CRIT[@]}" --from 1 --to 5
refused_plain critical_missing_to 2 "--to" "${CRIT[@]}" --vary impactor.mass --from 1
refused_plain critical_invalid_range 2 "scene key 'impactor.mass'.*-1" "${CRIT[@]}" --vary impactor.mass --from -1 --to 5
refused_plain critical_bad_set 2 "scene key 'impactor.colour'" "${CRIT[@]}" --vary impactor.mass --from 1 --to 5 --set impactor.colour=red
refused_plain critical_samples 2 "--samples" "${CRIT[@]}" --vary impactor.mass --from 1 --to 5 --samples 3
refused_plain critical_tol 2 "--tol" "${CRIT[@]}" --vary impactor.mass --from 1 --to 5 --tol 2
refused_plain critical_xtol 2 "--xtol" "${CRIT[@]}" --vary impactor.mass --from 1 --to 5 --xtol 0
refused_plain critical_min_jump 2 "--min-jump" "${CRIT[@]}" --vary impactor.mass --from 1 --to 5 --min-jump -1
refused_plain critical_unknown_solver 2 "unknown solver 'nosuch'" critical "$BND" --solver nosuch --vary impactor.mass --from 1 --to 5
refused_plain critical_velocity_form 2 "scene key 'impactor.normal_speed'" "${CRIT[@]}" --vary impactor.normal_speed --from 0.5 --to 1
refused_plain critical_output_flag 2 "output" "${CRIT[@]}" --vary impactor.mass --from 1 --to 5 --output "$WORK/crit_out"
if [[ -e $WORK/crit_out ]]; then bad critical_output_flag_dir "created $WORK/crit_out"; fi
# A solver that does not support the scene at some scan value: analytic has the bounded
# string only for an impact at the middle.
refused_plain critical_unsupported 2 "analytic' does not support this scene at impactor.position = -0.5" "${CRIT[@]}" --vary impactor.position --from -0.5 --to 0.5

SWP=(sweep "$BND" --solver analytic)
refused sweep_unknown_key 2 "option '--vary'" "${SWP[@]}" --vary impactor.colour --from 1 --to 2
refused sweep_from_ge_to 2 "option '--from'" "${SWP[@]}" --vary impactor.mass --from 5 --to 1
refused sweep_from_nonnumeric 2 "--from" "${SWP[@]}" --vary impactor.mass --from one --to 5
refused sweep_invalid_range 2 "scene key 'impactor.mass'" "${SWP[@]}" --vary impactor.mass --from -2 --to 5
refused sweep_points 2 "--points" "${SWP[@]}" --vary impactor.mass --from 1 --to 5 --points 1
refused sweep_x_scale 2 "--x-scale" "${SWP[@]}" --vary impactor.mass --from 1 --to 5 --x-scale 0
refused sweep_tol 2 "--tol" "${SWP[@]}" --vary impactor.mass --from 1 --to 5 --tol -1
refused sweep_unsupported 2 "does not support this scene at impactor.position" "${SWP[@]}" --vary impactor.position --from -0.5 --to 0.5
refused_plain sweep_missing_output 2 "--output" "${SWP[@]}" --vary impactor.mass --from 1 --to 5
run "${SWP[@]}" --vary impactor.mass --from 1 --to 5 --output "$WORK/full"
if [[ $RC -ne 2 ]]; then bad sweep_output_not_empty "exit $RC, expected 2"
elif [[ -s $WORK/out ]]; then bad sweep_output_not_empty "stdout not empty"
elif [[ $(ls -A "$WORK/full") != keep.txt ]]; then bad sweep_output_not_empty "directory was changed"
else ok sweep_output_not_empty; fi

# A solver failure at a value: exit 3, the value named, nothing on stdout (here: the contact
# has not ended by run.t_max = 3 for the larger masses).
refused_plain critical_solver_failure 3 "failed at impactor.mass = .*run.t_max" "${CRIT[@]}" --vary impactor.mass --from 1 --to 5 --set run.t_max=3
refused sweep_solver_failure 3 "failed at impactor.mass = .*run.t_max" "${SWP[@]}" --vary impactor.mass --from 1 --to 5 --set run.t_max=3

# Successful runs: the JSON list, and the sweep's files.
run "${CRIT[@]}" --vary impactor.mass --from 2 --to 6 --samples 41 --json
if [[ $RC -ne 0 ]]; then bad critical_json "exit $RC"
elif python3 - "$WORK/out" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert isinstance(d, list) and len(d) == 1, d
j = d[0]
for k in ["value", "duration_below", "duration_above", "jump", "value_below", "value_above",
          "bracket", "key", "solver"]:
    assert k in j, k
assert abs(j["value"] / 2 - 1.7283321887616) < 1e-5, j
assert abs(j["duration_below"] - 4) < 1e-5 and abs(j["duration_above"] - 4.580240688) < 1e-5, j
EOF
then ok critical_json; else bad critical_json "bad JSON list on stdout"; fi

run "${SWP[@]}" --vary impactor.mass --from 0 --to 10 --points 41 --x-scale 0.5 --output "$WORK/sweep"
if [[ $RC -ne 0 ]]; then bad sweep_files "exit $RC"
elif ! grep -q '^impactor.mass,x,segment,duration,ended,velocity_ratio,restitution,' "$WORK/sweep/sweep.csv"; then
  bad sweep_files "sweep.csv header"
elif [[ $(grep -c '^$' "$WORK/sweep/sweep.csv") -ne 2 ]]; then
  bad sweep_files "expected 2 blank lines (2 jumps in mass (0, 10]) in sweep.csv"
elif ! python3 -c 'import json,sys; assert len(json.load(open(sys.argv[1]))) == 2' "$WORK/sweep/jumps.json"; then
  bad sweep_files "jumps.json"
else ok sweep_files; fi

# The tolerance over a scan: one warning line, --strict exits 3 with the results printed and
# written as without it. (analytic estimates 1e-12: --tol 1e-300 cannot be met.)
CRIT_T=("${CRIT[@]}" --vary impactor.mass --from 2 --to 6 --samples 41 --xtol 1e-6 --min-jump 0.01 --tol 1e-300)
run "${CRIT_T[@]}" --json
if [[ $RC -eq 0 ]] && grep -q '^stringimpact: warning: the tolerance was not met at [0-9]* of [0-9]* solves: largest error estimate .* > --tol 1e-300 at impactor.mass = ' "$WORK/err" \
   && python3 -c 'import json,sys; assert len(json.load(open(sys.argv[1]))) == 1' "$WORK/out"; then
  ok critical_tol_unmet
else bad critical_tol_unmet "exit $RC"; fi
run "${CRIT_T[@]}" --json --strict
if [[ $RC -eq 3 ]] && python3 -c 'import json,sys; assert len(json.load(open(sys.argv[1]))) == 1' "$WORK/out"; then
  ok critical_tol_unmet_strict
else bad critical_tol_unmet_strict "exit $RC"; fi
run "${CRIT[@]}" --vary impactor.mass --from 2 --to 6 --samples 41 --strict
if [[ $RC -eq 0 ]] && ! grep -q warning "$WORK/err"; then ok critical_tol_met_strict; else bad critical_tol_met_strict "exit $RC"; fi
run "${SWP[@]}" --vary impactor.mass --from 1 --to 5 --points 11 --tol 1e-300 --strict --output "$WORK/sweep_strict"
if [[ $RC -eq 3 && -s $WORK/sweep_strict/jumps.json && -s $WORK/sweep_strict/sweep.csv ]] && grep -q "warning: the tolerance was not met at" "$WORK/err"; then
  ok sweep_tol_unmet_strict
else bad sweep_tol_unmet_strict "exit $RC"; fi

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
