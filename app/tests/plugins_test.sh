#!/usr/bin/env bash
# app/tests/plugins_test.sh BIN PLUGIN_DIR dynamic|static — solvers from plugins (issue 25;
# app/plugin.hpp, app/plugins.hpp): `--plugin LIB` and STRINGIMPACT_PLUGINS.
#   Every bad plugin is exit 2 with "stringimpact: error: plugin 'LIB': REASON", nothing on
#   stdout and nothing run: a missing file, a directory, a file that is not a shared library,
#   a library without the entry point, one built for another plugin ABI or another version, a
#   registration that throws, a name taken (by a built-in, by another plugin, by the same
#   library loaded twice), traits that fail validation (no name, order -1), no solver at all.
#   A good plugin's solvers are listed with their origin (`solvers`, --json, --markdown), run
#   when named, never taken by --solver auto (the test solver claims to be exact with
#   auto_rank 0); h0-euler (examples/out-of-tree-solver) agrees with analytic within the two
#   estimates at k = 0 and passes `validate --quick`; a plugin's non-finite answer is exit 3;
#   a plugin exports nothing but its entry point.
# "static" (STRINGIMPACT_STATIC_CLI=ON): only the refusal of every plugin is checked.
# "front" (STRINGIMPACT_FAST_START, the default): BIN is static and hands plugin runs to its
# companion stringimpact-plugins beside it: the dynamic checks, through BIN; a BIN copied away
# from its companion refuses a plugin (exit 2, naming the companion); without a plugin it is
# the same program as its companion (the same `solvers --json`) and never starts it.
# PLUGIN_DIR holds libtest_plugin_CASE.so (app/tests/plugins/CMakeLists.txt).
set -uo pipefail
BIN=${1:?usage: plugins_test.sh BIN PLUGIN_DIR dynamic|static}
DIR=${2:?usage: plugins_test.sh BIN PLUGIN_DIR dynamic|static}
KIND=${3:-dynamic}
source "$(dirname "${BASH_SOURCE[0]}")/testlib.sh"  # WORK, failures, ok, bad, run

lib() { echo "$DIR/libtest_plugin_$1.so"; }

# refused NAME PATH REASON ARGS...: exit 2, stderr exactly one line
# "stringimpact: error: plugin 'PATH': " followed by text containing REASON, stdout empty.
refused() {
  local name=$1 path=$2 reason=$3
  shift 3
  run "$@"
  local want="stringimpact: error: plugin '$path': "
  if [[ $RC -ne 2 ]]; then
    bad "$name" "exit $RC, not 2"
  elif [[ -s $WORK/out ]]; then
    bad "$name" "stdout not empty: $(head -c 200 "$WORK/out")"
  elif [[ $(wc -l <"$WORK/err") -ne 1 ]]; then
    bad "$name" "stderr is not one line"
  elif [[ $(cat "$WORK/err") != "$want"* || $(cat "$WORK/err") != *"$reason"* ]]; then
    bad "$name" "stderr is not '$want…$reason…'"
  else
    ok "$name: $(cat "$WORK/err")"
  fi
}

if [[ $KIND == static ]]; then
  refused "static program refuses plugins" "$(lib good)" "linked statically" \
    --plugin "$(lib good)" solvers
  STRINGIMPACT_PLUGINS="$(lib good)" refused "static program refuses STRINGIMPACT_PLUGINS" \
    "$(lib good)" "linked statically" solvers
  ((failures == 0)) && echo "all plugin checks passed (static program)" || echo "$failures failed"
  ((failures == 0))
  exit
fi

if [[ $KIND == front ]]; then
  if ! readelf -l "$BIN" >/dev/null 2>&1 || readelf -l "$BIN" | grep -q "INTERP"; then
    bad "front is static" "readelf finds a program interpreter in $BIN (or cannot read it)"
  else
    ok "front is static"
  fi
  HOST=$(dirname "$BIN")/stringimpact-plugins
  "$BIN" solvers --json >"$WORK/front.json" 2>&1
  "$HOST" solvers --json >"$WORK/host.json" 2>&1
  if cmp -s "$WORK/front.json" "$WORK/host.json"; then
    ok "front and companion list the same solvers"
  else
    bad "front and companion list the same solvers" "solvers --json differs"
  fi
  mkdir "$WORK/alone"
  cp "$BIN" "$WORK/alone/stringimpact"
  (
    BIN=$WORK/alone/stringimpact
    refused "front without its companion" "$(lib good)" \
      "runs plugins in its companion '$WORK/alone/stringimpact-plugins', which cannot be run" \
      --plugin "$(lib good)" solvers
    STRINGIMPACT_PLUGINS="$(lib good)" refused "front without its companion (environment)" \
      "$(lib good)" "which cannot be run" solvers
    run --version  # no plugin asked: the front runs alone
    [[ $RC -eq 0 ]] && ok "front alone runs without a plugin" ||
      bad "front alone runs without a plugin" "exit $RC"
    exit "$failures"
  )
  failures=$((failures + $?))
fi

# ---- bad plugins ----------------------------------------------------------------------------
refused "missing file" "$WORK/missing.so" "cannot open: No such file or directory" \
  --plugin "$WORK/missing.so" solvers
refused "a directory" "$DIR" "is a directory" --plugin "$DIR" solvers
echo "not a shared library" >"$WORK/text.so"
refused "a text file" "$WORK/text.so" "not a loadable shared library: " \
  --plugin "$WORK/text.so" solvers
refused "no entry point" "$(lib no_entry)" "no entry point 'stringimpact_plugin_entry'" \
  --plugin "$(lib no_entry)" solvers
refused "another plugin ABI" "$(lib abi)" "built for plugin ABI 999, stringimpact " \
  --plugin "$(lib abi)" solvers
refused "another version" "$(lib version)" "built for stringimpact 0.0.0-other; this is stringimpact " \
  --plugin "$(lib version)" solvers
refused "registration throws" "$(lib throws)" \
  "its registration threw: the test plugin refuses to register" --plugin "$(lib throws)" solvers
refused "name of a built-in" "$(lib moc)" "solver 'moc': the name is taken by a built-in solver" \
  --plugin "$(lib moc)" solvers
refused "loaded twice" "$(lib good)" \
  "solver 'plugin-fixed': the name is taken by plugin '$(cd "$DIR" && pwd)/libtest_plugin_good.so' (the same library, loaded twice)" \
  --plugin "$(lib good)" --plugin "$(lib good)" solvers
cp "$(lib good)" "$WORK/copy.so"
refused "name of another plugin" "$WORK/copy.so" \
  "solver 'plugin-fixed': the name is taken by plugin '$(cd "$DIR" && pwd)/libtest_plugin_good.so'" \
  --plugin "$(lib good)" --plugin "$WORK/copy.so" solvers
grep -q "loaded twice" "$WORK/err" && bad "name of another plugin" "called the copy the same library"
refused "no name" "$(lib noname)" "a solver without a name" --plugin "$(lib noname)" solvers
refused "negative order" "$(lib order)" \
  "solver 'plugin-order': traits.order = -1: an order must be positive and finite" \
  --plugin "$(lib order)" solvers
refused "no solver" "$(lib none)" "it registered no solver" --plugin "$(lib none)" solvers
STRINGIMPACT_PLUGINS="$(lib good):$WORK/missing.so" refused "STRINGIMPACT_PLUGINS, missing file" \
  "$WORK/missing.so" "cannot open" solvers
# Nothing runs after a bad plugin: not the verb, not its output directory.
refused "bad after good: nothing run" "$(lib moc)" "is taken by a built-in" \
  --plugin "$(lib good)" --plugin "$(lib moc)" run --output "$WORK/never"
[[ -e $WORK/never ]] && bad "bad after good: nothing run" "the output directory was made"
run run --plugin "$(lib good)"
[[ $RC -eq 2 ]] && grep -q "not expected: --plugin" "$WORK/err" &&
  ok "--plugin after the verb is a usage error" || bad "--plugin after the verb" "exit $RC"

# ---- a good plugin --------------------------------------------------------------------------
GOOD=$(lib good)
run --plugin "$GOOD" solvers --json
if [[ $RC -ne 0 ]]; then
  bad "solvers --json with a plugin" "exit $RC"
else
  python3 - "$WORK/out" "$(cd "$DIR" && pwd)/libtest_plugin_good.so" <<'PY' &&
import json, sys
lst, path = json.load(open(sys.argv[1])), sys.argv[2]
by = {e["name"]: e for e in lst}
assert by["plugin-fixed"]["origin"] == path, by["plugin-fixed"]["origin"]
assert all(e["origin"] == "built-in" for e in lst if e["name"] != "plugin-fixed"), lst
assert by["plugin-fixed"]["supports"] and by["plugin-fixed"]["exact"], by["plugin-fixed"]
assert not by["plugin-fixed"]["default"], "auto's default is the plugin's"
assert [e["default"] for e in lst].count(True) == 1
PY
    ok "solvers --json: origin built-in / the plugin's path, the plugin not the default" ||
    bad "solvers --json with a plugin" "see above"
fi
run --plugin "$GOOD" solvers
grep -q "^    from plugin .*libtest_plugin_good.so (only when named: --solver plugin-fixed)" "$WORK/out" &&
  ok "solvers: the plugin's origin" || bad "solvers: the plugin's origin" "$(grep -A3 plugin-fixed "$WORK/out")"
run --plugin "$GOOD" solvers --markdown
grep -q "^| \`plugin-fixed\` | .*(plugin .*libtest_plugin_good.so; only when named)" "$WORK/out" &&
  ok "solvers --markdown: the plugin's row" || bad "solvers --markdown" "no plugin row"

# --solver auto never takes it, on scenes where it would win on its traits.
for set in "" "--set string.support_stiffness=0" "--set impactor.angle_deg=0"; do
  run run $set --json
  cp "$WORK/out" "$WORK/plain.json"
  run --plugin "$GOOD" run $set --json
  python3 - "$WORK/plain.json" "$WORK/out" <<'PY' && ok "auto without the plugin's solver (${set:-default scene})" || bad "auto (${set:-default})" "took the plugin's solver"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert b["solver"] != "plugin-fixed" and b["solver"] == a["solver"], (a["solver"], b["solver"])
assert b["solver_choice"] == "auto" and a["contact"] == b["contact"]
PY
done
run --plugin "$GOOD" sweep --vary impactor.angle_deg --from 10 --to 80 --points 3 --output "$WORK/sw"
if [[ $RC -eq 0 ]] && grep -q '"solver": "moc"' "$WORK/sw/sweep-manifest.json" &&
  ! grep -q 'plugin-fixed' "$WORK/sw/sweep-manifest.json"; then
  ok "sweep --solver auto: moc, not the plugin's solver"
else
  bad "sweep auto" "exit $RC, or the plugin's solver in sweep-manifest.json"
fi
run --plugin "$GOOD" run --solver plugin-fixed --json
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["solver"]=="plugin-fixed" and d["solver_choice"]=="user"' "$WORK/out" 2>/dev/null &&
  ok "--solver plugin-fixed runs the plugin's solver" || bad "--solver plugin-fixed" "exit $RC"
run --plugin "$(lib nonfinite)" run --solver plugin-nan --json
[[ $RC -eq 3 ]] && grep -q "solver 'plugin-nan' produced a bad outcome: non-finite" "$WORK/err" &&
  ok "a plugin's non-finite answer: exit 3, $(cat "$WORK/err")" || bad "non-finite answer" "exit $RC"

run --plugin "$(lib solvethrows)" run --solver plugin-throws
[[ $RC -eq 3 && ! -s $WORK/out ]] && grep -q "its solve threw: the test plugin's solve fails" "$WORK/err" &&
  ok "a plugin's solve that throws: exit 3, $(cat "$WORK/err")" || bad "solve throws" "exit $RC: $(cat "$WORK/err")"

run --plugin "$GOOD" critical --solver plugin-fixed --vary impactor.mass --from 1 --to 3 --json
python3 -c 'import json,sys; assert json.load(open(sys.argv[1])) == []' "$WORK/out" 2>/dev/null && [[ $RC -eq 0 ]] &&
  ok "critical --solver plugin-fixed: exit 0, no jumps (its duration is constant)" || bad "critical with a plugin" "exit $RC: $(cat "$WORK/err")"

# STRINGIMPACT_PLUGINS: ':'-separated, empty parts skipped, with --plugin after it.
H0=$(lib h0_euler)
STRINGIMPACT_PLUGINS="$GOOD::" run --plugin "$H0" solvers --json
python3 -c 'import json,sys; n=[e["name"] for e in json.load(open(sys.argv[1]))]; assert n[-2:]==["plugin-fixed","h0-euler"], n' "$WORK/out" 2>/dev/null &&
  ok "STRINGIMPACT_PLUGINS then --plugin, in that order" || bad "STRINGIMPACT_PLUGINS" "exit $RC"

# ---- h0-euler, the example, as a plugin -----------------------------------------------------
run --plugin "$H0" run --solver h0-euler --set string.support_stiffness=0 --json
cp "$WORK/out" "$WORK/h0.json"
h0_rc=$RC
run run --solver analytic --set string.support_stiffness=0 --json
if [[ $h0_rc -ne 0 || $RC -ne 0 ]]; then
  bad "h0-euler vs analytic" "exit $h0_rc / $RC"
else
  python3 "$(dirname "${BASH_SOURCE[0]}")/agree_with_analytic.py" "$WORK/h0.json" "$WORK/out" &&
    grep -q '"solver": "h0-euler"' "$WORK/h0.json" &&
    ok "h0-euler agrees with analytic within the estimates" || bad "h0-euler vs analytic" "see above"
fi
run --plugin "$H0" validate --solver h0-euler --quick
[[ $RC -eq 0 ]] && ok "validate --solver h0-euler --quick: exit 0" ||
  { bad "validate --solver h0-euler --quick" "exit $RC"; tail -5 "$WORK/out"; }

# The run record and the summary name the plugin: name, its own version, digest, file.
run --plugin "$H0" run --solver h0-euler --set string.support_stiffness=0 --json
python3 - "$WORK/out" "$(cd "$DIR" && pwd)/libtest_plugin_h0_euler.so" <<'PY' &&
import json, re, sys
p = json.load(open(sys.argv[1]))["plugin"]
assert p["name"] == "h0_euler_plugin" and p["version"] == "1.0", p
assert p["file"] == sys.argv[2] and re.fullmatch(r"fnv1a64:[0-9a-f]{16}", p["digest"]), p
PY
  ok "run --json: \"plugin\" names h0_euler_plugin 1.0, its digest and file" ||
  bad "run --json: plugin" "$(grep -A5 '"plugin"' "$WORK/out")"
run run --json
python3 -c 'import json,sys; assert json.load(open(sys.argv[1]))["plugin"] is None' "$WORK/out" &&
  ok "run --json: \"plugin\" null for a built-in" || bad "built-in plugin field" "not null"
run --plugin "$H0" run --solver h0-euler --set string.support_stiffness=0
grep -q "^  plugin  *h0_euler_plugin 1.0 (.*libtest_plugin_h0_euler.so)$" "$WORK/out" &&
  ok "run: the summary's plugin row" || bad "run: the summary's plugin row" "$(head -4 "$WORK/out")"
run --plugin "$(lib nonfinite)" run --solver plugin-nan
[[ $RC -eq 3 && ! -s $WORK/out ]] && grep -q "solver 'plugin-nan' produced a bad outcome: non-finite" "$WORK/err" &&
  ok "a plugin's non-finite answer in the text summary: exit 3, nothing printed" ||
  bad "non-finite answer (text)" "exit $RC, stdout $(head -c 100 "$WORK/out")"

# ---- sweeps: the manifest records the plugin; resume and merge check it -------------------
GOOD2=$(lib good2)
sw=(sweep --solver plugin-fixed --vary impactor.mass --from 1 --to 2 --points 4)
run --plugin "$GOOD" "${sw[@]}" --output "$WORK/r"
python3 - "$WORK/r/sweep-manifest.json" <<'PY' && ok "sweep-manifest.json: args.plugin and inputs.plugins" || bad "manifest plugin" "see above"
import json, sys
m = json.load(open(sys.argv[1]))
p, q = m["args"]["plugin"], m["inputs"]["plugins"]
assert set(p) == {"name", "version", "digest"} and p["name"] == "test_plugin", p
assert len(q) == 1 and q[0]["digest"] == p["digest"] and q[0]["file"].endswith("libtest_plugin_good.so"), q
PY
cp "$WORK/r/sweep.csv" "$WORK/r.csv"
run --plugin "$GOOD2" "${sw[@]}" --output "$WORK/r"
[[ $RC -eq 2 ]] && grep -q "holds a sweep with other arguments: plugin differs" "$WORK/err" &&
  cmp -s "$WORK/r.csv" "$WORK/r/sweep.csv" &&
  ok "resume with another build of the plugin: exit 2, $(cut -c1-140 "$WORK/err")..." ||
  bad "resume with another plugin build" "exit $RC: $(cat "$WORK/err")"
run "${sw[@]}" --output "$WORK/r"
[[ $RC -eq 2 ]] && grep -q "unknown solver 'plugin-fixed'" "$WORK/err" &&
  ok "resume without the plugin: exit 2 (unknown solver)" || bad "resume without the plugin" "exit $RC"
run --plugin "$GOOD" "${sw[@]}" --output "$WORK/r"
[[ $RC -eq 0 ]] && ok "resume with the same plugin: exit 0" || bad "resume, same plugin" "exit $RC: $(cat "$WORK/err")"

# A grid with h0-euler (k = 0: the contact never ends; each point is its state at t_max) in
# two shards, merged: the unsharded sweep's bytes, and the analytic solver's rows within the
# estimates; a merge without the plugin names it.
grid=(sweep --grid impactor.angle_deg=10:80:5 --set string.support_stiffness=0 --set run.t_max=5)
run --plugin "$H0" "${grid[@]}" --solver h0-euler --output "$WORK/g-whole"
for i in 1 2; do run --plugin "$H0" "${grid[@]}" --solver h0-euler --shard $i/2 --output "$WORK/g$i"; done
run merge "$WORK/g-merged" "$WORK/g1" "$WORK/g2"
[[ $RC -eq 2 && ! -e $WORK/g-merged ]] && grep -q "merge: '.*g1' was computed by solver 'h0-euler' of a plugin that is not loaded" "$WORK/err" &&
  grep -q "plugin 'h0_euler_plugin' version 1.0 (fnv1a64:.*), built as .*libtest_plugin_h0_euler.so" "$WORK/err" &&
  ok "merge without the plugin: exit 2, it names the plugin" || bad "merge without the plugin" "exit $RC: $(cat "$WORK/err")"
run --plugin "$H0" merge "$WORK/g-merged" "$WORK/g1" "$WORK/g2"
if [[ $RC -eq 0 ]] && cmp -s "$WORK/g-whole/sweep.csv" "$WORK/g-merged/sweep.csv" &&
  grep -q '"name": "h0_euler_plugin"' "$WORK/g-merged/sweep-manifest.json"; then
  ok "2-shard grid sweep --solver h0-euler merged: the unsharded sweep.csv, the manifest names the plugin"
else
  bad "h0-euler shards merged" "exit $RC: $(cat "$WORK/err")"
fi
run "${grid[@]}" --solver analytic --output "$WORK/g-analytic"
python3 "$(dirname "${BASH_SOURCE[0]}")/grid_agree_with_analytic.py" "$WORK/g-merged" "$WORK/g-analytic" &&
  ok "the merged h0-euler grid agrees with analytic within the estimates" ||
  bad "h0-euler grid vs analytic" "see above"
run --plugin "$H0" sweep --vary impactor.mass --from 1 --to 2 --points 4 --solver h0-euler \
  --set string.support_stiffness=0 --output "$WORK/never"
[[ $RC -eq 3 && ! -e $WORK/never ]] && grep -q "the contact never ends on this scene" "$WORK/err" &&
  ok "sweep --vary where the contact never ends: exit 3 with the reason" || bad "vary, never ends" "exit $RC"

# A plugin exports its entry point and nothing else of its own (STB_GNU_UNIQUE objects of the
# standard library's headers, nm's "u", aside).
if command -v nm >/dev/null; then
  for p in "$GOOD" "$H0"; do
    syms=$(nm -D --defined-only "$p" | awk '$2 != "u" {print $3}' | sort | tr '\n' ' ')
    [[ $syms == "stringimpact_plugin_entry " ]] && ok "$(basename "$p") exports only the entry point" ||
      bad "$(basename "$p") exports" "$syms"
  done
fi

((failures == 0)) && echo "all plugin checks passed" || echo "$failures plugin checks failed"
((failures == 0))
