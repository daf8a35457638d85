# scripts/bitwise-lib.sh — sourced by the bit-identical checks of refactors
# (characteristics/tests/bitwise_check.sh, validation/exact/tests/analytic_bitwise_check.sh).
#
# The caller sets ref and new (two stringimpact binaries) and the array `cases`, each entry
# "name|out|verb and leading arguments|arguments" (out: o to compare the --output files too,
# - not), then calls compare_cases: both binaries run `VERB… ARGS --json` (and --output DIR
# for o cases) in the same directory path (it appears in their messages); stdout, stderr, the
# exit code and every output file but the *.png plots are compared, with every key holding
# "wall_seconds" removed from the JSON. One line per case; returns 1 on any difference.
# ONLY=REGEX runs the cases whose name matches.

strip_json() {  # delete timing fields (any key containing wall_seconds) from a JSON file
  python3 - "$1" <<'PY'
import json, sys
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if "wall_seconds" not in k}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o
p = sys.argv[1]
with open(p) as f:
    txt = f.read()
try:
    o = json.loads(txt)
except Exception:
    sys.exit(0)  # not JSON (e.g. an error message): compare as is
with open(p, "w") as f:
    json.dump(strip(o), f, indent=1, sort_keys=True)
PY
}

compare_cases() {
  local work fail=0 c name out cmd args status which bin d cur nfiles nbytes
  work=$(mktemp -d)
  for c in "${cases[@]}"; do
    IFS='|' read -r name out cmd args <<<"$c"
    [[ -n ${ONLY:-} && ! $name =~ $ONLY ]] && continue
    status=identical
    for which in ref new; do
      bin=${!which}
      d=$work/$name.$which
      cur=$work/cur
      rm -rf "$cur"; mkdir -p "$cur"
      local extra=()
      [[ $out == o ]] && extra=(--output "$cur/out")
      # shellcheck disable=SC2086
      "$bin" $cmd $args --json "${extra[@]}" >"$cur/stdout.json" 2>"$cur/stderr.txt"
      echo "rc=$?" >"$cur/rc"
      mv "$cur" "$d"
      strip_json "$d/stdout.json"
      if [[ -d $d/out ]]; then
        rm -f "$d"/out/*.png
        [[ -f $d/out/summary.json ]] && strip_json "$d/out/summary.json"
      fi
    done
    if ! diff -r "$work/$name.ref" "$work/$name.new" >"$work/$name.diff" 2>&1; then
      status=DIFFERENT; fail=1
    fi
    nfiles=$(find "$work/$name.ref" -type f | wc -l)
    nbytes=$(wc -c <"$work/$name.ref/stdout.json")
    printf '%-28s %-10s (%s, %d files, stdout %d B)\n' "$name" "$status" \
      "$(cat "$work/$name.ref/rc")" "$nfiles" "$nbytes"
    [[ $status == DIFFERENT ]] && head -20 "$work/$name.diff"
  done
  rm -rf "$work"
  if [[ $fail == 0 ]]; then echo "ALL IDENTICAL"; else echo "DIFFERENCES FOUND"; fi
  return $fail
}
