#!/usr/bin/env bash
# app/tests/validate_test.sh BIN — `stringimpact validate` (issue 12): the JSON list's and the
# CSV's shapes (the same rows, the fields and verdicts named in app/validate.hpp), --solver
# restricting the rows, an unknown --solver refused (exit 2, named, nothing on stdout, nothing
# written), --force without --output and a non-empty --output refused (exit 2), --output writing
# validate.csv, validate-orders.csv, the two PNGs and validate.json (equal to --json's stdout),
# --force replacing them and leaving other files alone. The exit code on a failing row (3) is
# tested in validate_tests (a solver that lies about its accuracy).
# Run by ctest (label "cli;validate") with the path of the built binary; about 10 s.
set -uo pipefail

BIN=${1:?usage: validate_test.sh path/to/stringimpact}
source "$(dirname "${BASH_SOURCE[0]}")/testlib.sh"  # WORK, failures, ok, bad
v() {  # validate ARGS...: stdout in $WORK/out, stderr in $WORK/err, status in $RC
  "$BIN" validate "$@" >"$WORK/out" 2>"$WORK/err"
  RC=$?
}

# ---- bad input: exit 2, nothing run, nothing on stdout ------------------------------------
v --quick --solver moc --solver nosuch --output "$WORK/never"
if [[ $RC -ne 2 ]]; then bad unknown_solver "exit $RC, expected 2"
elif [[ -s $WORK/out ]]; then bad unknown_solver "stdout not empty"
elif ! grep -q "unknown solver 'nosuch'" "$WORK/err"; then bad unknown_solver "not named"
elif [[ -e $WORK/never ]]; then bad unknown_solver "the output directory was created"
else ok unknown_solver; fi

v --quick --force
if [[ $RC -ne 2 ]]; then bad force_needs_output "exit $RC, expected 2"; else ok force_needs_output; fi

mkdir "$WORK/full" && echo keep >"$WORK/full/notes.txt"
v --quick --solver analytic --output "$WORK/full"
if [[ $RC -ne 2 ]]; then bad nonempty_output "exit $RC, expected 2"
elif [[ -s $WORK/out ]]; then bad nonempty_output "stdout not empty"
elif ! grep -q "option '--output'" "$WORK/err"; then bad nonempty_output "$(cat "$WORK/err")"
else ok nonempty_output; fi

# ---- the JSON list ------------------------------------------------------------------------
v --quick --solver moc --solver analytic --json
if [[ $RC -ne 0 ]]; then bad json_exit "exit $RC"; else ok json_exit; fi
cp "$WORK/out" "$WORK/rows.json"
if python3 - "$WORK/rows.json" <<'EOF'
import json, math, sys
rows = json.load(open(sys.argv[1]))
assert isinstance(rows, list) and rows, "not a non-empty list"
keys = {"case", "solver", "quantity", "value", "reference", "error", "estimate", "verdict", "detail"}
cases = {"h0-exact", "central-infinite", "central-bounded", "balance", "order", "supports-honest",
         "cross-check", "field-output", "compliant-h0-exact", "compliant-bounded-exact",
         "compliant-rigid-limit", "compliant-balance", "compliant-cross-check",
         "moving-load-exact", "moving-load-cross-check", "moving-load-ends",
         "moving-load-ends-cross-check"}
for r in rows:
    assert set(r) == keys, f"fields {sorted(r)}"
    assert r["verdict"] in ("pass", "fail", "known-failure", "skip"), r["verdict"]
    assert r["case"] in cases, r["case"]
    assert r["solver"] in ("moc", "analytic"), r["solver"]
    for k in ("value", "reference", "error", "estimate"):
        assert r[k] is None or isinstance(r[k], (int, float)), (k, r[k])
    if r["verdict"] == "pass" and r["case"] in ("h0-exact", "central-infinite", "central-bounded",
                                                "compliant-h0-exact", "compliant-bounded-exact",
                                                "moving-load-exact", "moving-load-ends"):
        assert r["error"] <= r["estimate"] + 1e-12, r
assert {r["case"] for r in rows} == cases, "a case is missing"
assert {r["solver"] for r in rows} == {"moc", "analytic"}
# moc, then analytic: the solvers in the order given, each case in case_names()'s order.
first = [r["solver"] for r in rows]
assert first.index("analytic") > max(i for i, s in enumerate(first) if s == "moc")
order = [r for r in rows if r["case"] == "order" and r["solver"] == "moc" and r["quantity"] == "order"]
assert len(order) == 1 and order[0]["reference"] == 2 and order[0]["value"] >= 1.7, order
EOF
then ok json_shape; else bad json_shape "see above"; fi

# ---- the table ----------------------------------------------------------------------------
v --quick --solver analytic
if [[ $RC -ne 0 ]]; then bad table "exit $RC"
elif ! head -n 1 "$WORK/out" | grep -q '^case  *solver  *quantity  *value  *reference  *error  *estimate  *verdict  *detail'; then
  bad table "header: $(head -n 1 "$WORK/out")"
elif ! grep -q '^  analytic  *[0-9]* pass, 0 fail, [0-9]* known-failure, [0-9]* skip$' "$WORK/out"; then
  bad table "no verdict count line for analytic"
elif ! tail -n 1 "$WORK/out" | grep -q '^stringimpact validate --quick: [0-9]* rows, '; then
  bad table "last line: $(tail -n 1 "$WORK/out")"
else ok table; fi

# ---- --output -----------------------------------------------------------------------------
v --quick --solver moc --solver analytic --json --output "$WORK/o" --progress
if [[ $RC -ne 0 ]]; then bad output_exit "exit $RC"; else ok output_exit; fi
missing=""
for f in validate.csv validate-orders.csv validate-errors.png validate-orders.png validate.json; do
  [[ -s $WORK/o/$f ]] || missing+=" $f"
done
if [[ -n $missing ]]; then bad output_files "missing:$missing"; else ok output_files; fi
for f in validate-errors.png validate-orders.png; do
  if [[ $(head -c 4 -- "$WORK/o/$f" | od -An -tx1 | tr -d ' \n') != 89504e47 ]]; then
    bad png "$f is not a PNG"
  fi
done
if ! grep -q '^validate: 34/34 analytic  moving-load-ends-cross-check' "$WORK/err"; then bad progress "no line 34/34"
else ok progress; fi
if cmp -s "$WORK/out" "$WORK/o/validate.json"; then ok json_file; else bad json_file "validate.json != stdout"; fi
if python3 - "$WORK/o/validate.csv" "$WORK/o/validate.json" "$WORK/o/validate-orders.csv" <<'EOF'
import csv, json, math, sys
rows = list(csv.reader(open(sys.argv[1])))
js = json.load(open(sys.argv[2]))
assert rows[0] == ["case", "solver", "quantity", "value", "reference", "error", "estimate",
                   "verdict", "detail"], rows[0]
assert len(rows) - 1 == len(js), (len(rows) - 1, len(js))
for r, j in zip(rows[1:], js):
    assert len(r) == 9, r
    assert r[0] == j["case"] and r[1] == j["solver"] and r[2] == j["quantity"] and r[7] == j["verdict"]
    assert r[8] == j["detail"]
    for c, k in zip(r[3:7], ("value", "reference", "error", "estimate")):
        x = float(c)
        assert (j[k] is None and not math.isfinite(x)) or x == j[k], (k, c, j[k])
orders = list(csv.reader(open(sys.argv[3])))
assert orders[0] == ["index", "solver", "observed", "declared", "margin", "verdict"], orders[0]
assert [o[1] for o in orders[1:]] == ["moc"], orders  # analytic is exact: no order
EOF
then ok csv_shape; else bad csv_shape "see above"; fi

# --force: our files replaced, others left alone.
echo keep >"$WORK/o/notes.txt"
v --quick --solver analytic --output "$WORK/o" --force
if [[ $RC -ne 0 ]]; then bad force "exit $RC"
elif [[ $(cat "$WORK/o/notes.txt") != keep ]]; then bad force "notes.txt changed"
elif grep -q '"moc"' "$WORK/o/validate.json"; then bad force "validate.json still has the previous run's rows"
elif [[ -n $(find "$WORK/o" -name '.*tmp-*') ]]; then bad force "temporaries left"
else ok force; fi

echo "$failures failure(s)"
((failures == 0))
