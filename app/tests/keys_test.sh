#!/usr/bin/env bash
# app/tests/keys_test.sh BIN — `stringimpact keys`: the scene file's keys, from the parser's own
# list (core/scene.hpp, scene_schema; the docs' scene-key table is its --format markdown). Every
# key it prints is one the program's parser takes (a bad value for it is refused for the value,
# never as an unknown key), and the three formats list the same keys.
set -uo pipefail
BIN=${1:?usage: keys_test.sh path/to/stringimpact}
source "$(dirname "${BASH_SOURCE[0]}")/testlib.sh"

"$BIN" keys >"$WORK/text" 2>"$WORK/err" && ok "keys exits 0" || bad "keys" "exit $?"
"$BIN" keys --format markdown >"$WORK/md" 2>"$WORK/err" && ok "keys --format markdown exits 0" ||
  bad "keys --format markdown" "exit $?"
"$BIN" keys --format json >"$WORK/json" 2>"$WORK/err" && ok "keys --format json exits 0" ||
  bad "keys --format json" "exit $?"
"$BIN" keys --format xml >"$WORK/out" 2>"$WORK/err"
rc=$?
[[ $rc -eq 2 && ! -s $WORK/out ]] && ok "keys --format xml: exit 2, nothing on stdout" ||
  bad "keys --format xml" "exit $rc"

# The keys of the JSON: in the text and the Markdown, and known to the parser.
if ! keys=$(python3 - "$WORK/json" <<'PY'
import json, sys
secs = json.load(open(sys.argv[1]))
assert [s["section"] for s in secs] == ["string", "impactor", "contact", "run", "output"], secs
for s in secs:
    assert s["meaning"] and s["keys"], s["section"]
    for k in s["keys"]:
        assert k["key"] == s["section"] + "." + k["name"]
        assert all(k[f] for f in ("type", "default", "unit", "meaning")), k
        assert k["required"] == (k["default"] == "required"), k
        print(k["key"])
PY
); then
  bad "keys --format json" "not the expected shape"
  keys=""
fi
n=0
for key in $keys; do
  n=$((n + 1))
  section=${key%%.*} name=${key#*.}
  grep -q "^  $name (" "$WORK/text" || bad "text lists $key" "missing"
  grep -q "^| \`$name\` | " "$WORK/md" || bad "markdown lists $key" "missing"
  # A value no key takes: refused for what it is, not as an unknown key.
  "$BIN" run --set "$key=not-a-value" >"$WORK/out" 2>"$WORK/err"
  rc=$?
  if [[ $rc -ne 2 ]] || grep -q "unknown key" "$WORK/err" || ! grep -q "'$key'" "$WORK/err"; then
    bad "the parser takes $key" "exit $rc"
  fi
done
((n >= 14)) && ok "$n keys: in text, markdown and json; each taken by the parser" ||
  bad "keys" "only $n keys"
"$BIN" run --set string.no_such_key=1 >"$WORK/out" 2>"$WORK/err"
grep -q "unknown key; \[string\] takes: density, tension" "$WORK/err" &&
  ok "an unknown key is refused, naming the keys" || bad "unknown key" "not refused so"

((failures == 0)) || { echo "$failures failure(s)"; exit 1; }
echo "all keys checks passed"
