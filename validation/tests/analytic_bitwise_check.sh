#!/usr/bin/env bash
# validation/tests/analytic_bitwise_check.sh — compare two stringimpact binaries byte for byte
# on the analytic solver's bounded-string (seed 001) path.
#
# Usage: analytic_bitwise_check.sh REF_BINARY NEW_BINARY [SOURCE_DIR]
#
# Each case runs `run SCENE --solver analytic --json` (timing fields removed) and, for the
# cases marked o, `--output DIR` (every file but *.png compared, timing removed from
# summary.json); the critical case runs `critical ... --json`. One line per case; exit 1 on
# any difference. ONLY=REGEX runs the cases whose name matches.
set -u
ref=$1; new=$2
src=${3:-$(cd "$(dirname "$0")/../.." && pwd)}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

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

S=$src/scenes/bounded_canonical.toml
# name | output? (o/-) | command | arguments
cases=("default|o|run|")
for m in 0.05 0.5 2 5 10 20 40 56; do cases+=("mass_$m|o|run|--set impactor.mass=$m"); done
for t in 5 20 60; do cases+=("t_max_$t|o|run|--set run.t_max=$t"); done
cases+=("critical_mass_1_30|-|critical|--vary impactor.mass --from 1 --to 30")

fail=0
for c in "${cases[@]}"; do
  IFS='|' read -r name out cmd args <<<"$c"
  [[ -n ${ONLY:-} && ! $name =~ $ONLY ]] && continue
  status=identical
  for which in ref new; do
    bin=${!which}
    d=$work/$name.$which
    cur=$work/cur   # the same path for both binaries: it appears in their messages
    rm -rf "$cur"; mkdir -p "$cur"
    extra=()
    [[ $out == o ]] && extra=(--output "$cur/out")
    # shellcheck disable=SC2086
    "$bin" $cmd "$S" --solver analytic $args --json "${extra[@]}" >"$cur/stdout.json" 2>"$cur/stderr.txt"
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
  printf '%-22s %-10s (%s, %d files, stdout %d B)\n' "$name" "$status" "$(cat "$work/$name.ref/rc")" "$nfiles" "$nbytes"
  [[ $status == DIFFERENT ]] && head -20 "$work/$name.diff"
done
if [[ $fail == 0 ]]; then echo "ALL IDENTICAL"; else echo "DIFFERENCES FOUND"; fi
exit $fail
