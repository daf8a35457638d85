#!/usr/bin/env bash
# app/tests/readme_table_test.sh BIN README — the README's solver table is the one
# `stringimpact solvers --markdown` prints from the solvers' traits (one source for both).
set -uo pipefail
BIN=${1:?usage: readme_table_test.sh BIN README}
README=${2:?usage: readme_table_test.sh BIN README}
want=$("$BIN" solvers --markdown) || { echo "FAIL: solvers --markdown exited $?"; exit 1; }
have=$(sed -n '/^| name | what | `--resolution` unit | order |$/,/^$/p' "$README" | sed '/^$/d')
if [[ "$want" != "$have" ]]; then
  echo "FAIL: README's solver table differs from 'stringimpact solvers --markdown':"
  diff <(echo "$have") <(echo "$want")
  echo "(regenerate it: the table in README.md is the output of 'stringimpact solvers --markdown')"
  exit 1
fi
json=$("$BIN" solvers --json) || { echo "FAIL: solvers --json exited $?"; exit 1; }
python3 - "$json" <<'PY' || exit 1
import json, sys
lst = json.loads(sys.argv[1])
keys = {"name", "summary", "order", "resolution_unit", "supports", "reason"}
assert lst and all(keys <= set(e) for e in lst), "missing keys"
assert [e["default"] for e in lst].count(True) == 1
for e in lst:
    assert (e["reason"] is None) == e["supports"], e["name"]
    assert (e["order"] is None) == (e["resolution_unit"] is None), e["name"]
print("ok: %d solvers, README table and --json agree with the traits" % len(lst))
PY
