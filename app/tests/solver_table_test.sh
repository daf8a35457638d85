#!/usr/bin/env bash
# app/tests/solver_table_test.sh BIN — the solver table (`stringimpact solvers --markdown`, which
# the docs include as docs/_generated/solvers.md) and `solvers --json` come from the same traits:
# one row a solver, the same names in the same order, and the JSON's fields consistent.
set -uo pipefail
BIN=${1:?usage: solver_table_test.sh BIN}
md=$("$BIN" solvers --markdown) || { echo "FAIL: solvers --markdown exited $?"; exit 1; }
json=$("$BIN" solvers --json) || { echo "FAIL: solvers --json exited $?"; exit 1; }
python3 - "$md" "$json" <<'PY' || exit 1
import json, re, sys
md, lst = sys.argv[1].splitlines(), json.loads(sys.argv[2])
assert md[0] == "| name | what | `--resolution` unit | order | compliant head | moving load |", md[0]
rows = [re.match(r"\| `([^`]+)`", l).group(1) for l in md[2:]]
assert rows == [e["name"] for e in lst], (rows, [e["name"] for e in lst])
keys = {"name", "summary", "order", "resolution_unit", "supports", "reason"}
assert lst and all(keys <= set(e) for e in lst), "missing keys"
assert [e["default"] for e in lst].count(True) == 1
assert sum("(default)" in l for l in md[2:]) == 1
for e in lst:
    assert (e["reason"] is None) == e["supports"], e["name"]
    assert (e["order"] is None) == (e["resolution_unit"] is None), e["name"]
    assert isinstance(e["compliant"], bool), e["name"]
    assert isinstance(e["moving_load"], bool), e["name"]
for l, e in zip(md[2:], lst):
    tail = ("| yes |" if e["compliant"] else "| no |") + (" yes |" if e["moving_load"] else " no |")
    assert l.rstrip().endswith(tail), (l, e["compliant"], e["moving_load"])
print("ok: %d solvers, the table and --json agree with the traits" % len(lst))
PY
