#!/usr/bin/env bash
# characteristics/tests/bitwise_check.sh — compare two stringimpact binaries byte for byte.
#
# Usage: bitwise_check.sh REF_BINARY NEW_BINARY [SOURCE_DIR]
#
# For each case, runs both binaries with `run --json` (cost.wall_seconds removed) and,
# for the cases marked with output, `--output DIR` (every file but *.png compared, with
# timing fields removed from summary.json). Prints one line per case, exits 1 on any
# difference. Meant for refactors of the moc solver that must keep numbers bit-identical.
# ONLY=REGEX runs the cases whose name matches. A whole run takes about a minute.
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

S=$src/scenes
BND="--set string.left_end=-1 --set string.right_end=1.5 --set impactor.position=0.2 --set impactor.angle_deg=30 --set run.t_max=100"
# name | output? (o/-) | arguments
cases=(
  "default_tol1e-4|o|--tol 1e-4"
  "default_tol1e-6|-|--tol 1e-6"
  "default_tol1e-9|-|--tol 1e-9"
  "default_res64|o|--resolution 64"
  "central_beta1|o|$S/central_beta1.toml"
  "central_beta1_tol1e-9|-|$S/central_beta1.toml --tol 1e-9"
  "h0_skew30|o|$S/h0_skew30.toml"
  "h0_skew30_tol1e-9|-|$S/h0_skew30.toml --tol 1e-9"
  "bounded_canonical|o|$S/bounded_canonical.toml"
  "bounded_canonical_tol1e-9|-|$S/bounded_canonical.toml --tol 1e-9"
  "bounded_canonical_res64|o|$S/bounded_canonical.toml --resolution 64"
  "bounded_skew|o|$BND"
  "bounded_skew_res32|-|$BND --resolution 32"
  "semi_infinite|o|--set string.right_end=2 --set run.t_max=50"
  "snapshots|o|--set output.snapshot_times=[1.0,5.0,20.0]"
  "snapshots_bounded|o|$S/bounded_canonical.toml --set output.snapshot_times=[0.5,3.0,10.0,40.0]"
  "snapshots_bounded_skew|o|$BND --set output.snapshot_times=[1.0,2.5,4.0]"
  "snapshots_bounded_skew_err|o|$BND --set output.snapshot_times=[2.0,7.5,30.0]"  # fails (end)
  # a support with κ = h²/4 not a power of two (0.005) on a bounded string: two contacts
  "bounded_supported|o|$S/bounded_canonical.toml --set string.support_stiffness=0.02"
  "bounded_supported_snap|o|$S/bounded_canonical.toml --set string.support_stiffness=0.02 --set output.snapshot_times=[2.0,4.2,8.0] --resolution 64"
  "bounded_supported_skew|o|$BND --set string.support_stiffness=0.3 --resolution 48"
  "long_contact|o|--set string.support_stiffness=0.0001 --set impactor.angle_deg=0"
  "bounded_light|o|$S/bounded_canonical.toml --set impactor.mass=0.05"
  "bounded_light_tol1e-8|-|$S/bounded_canonical.toml --set impactor.mass=0.05 --tol 1e-8"
  # near the first critical ratio beta1 = 1.728332188762 (mass 2 beta): the decided fronts
  "critical_below_tol1e-9|-|$S/bounded_canonical.toml --set impactor.mass=3.456464377524 --tol 1e-9"
  "critical_above_tol1e-9|-|$S/bounded_canonical.toml --set impactor.mass=3.456864377524 --tol 1e-9"
  # refusals: the messages
  "refused_resolution|-|--resolution 2000000"
  "unsupported_slide|-|$S/bounded_canonical.toml --set impactor.angle_deg=80"
  "critical_near|o|$S/bounded_canonical.toml --set impactor.mass=3.4566643775 --tol 1e-7"
)

fail=0
for c in "${cases[@]}"; do
  IFS='|' read -r name out args <<<"$c"
  [[ -n ${ONLY:-} && ! $name =~ $ONLY ]] && continue   # ONLY=regex: a subset of the cases
  status=identical
  for which in ref new; do
    bin=${!which}
    d=$work/$name.$which
    cur=$work/cur   # the same path for both binaries: it appears in their messages
    rm -rf "$cur"; mkdir -p "$cur"
    extra=()
    [[ $out == o ]] && extra=(--output "$cur/out")
    # shellcheck disable=SC2086
    "$bin" run $args --json "${extra[@]}" >"$cur/stdout.json" 2>"$cur/stderr.txt"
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
  printf '%-28s %-10s (%s, %d files)\n' "$name" "$status" "$(cat "$work/$name.ref/rc")" "$nfiles"
  [[ $status == DIFFERENT ]] && head -20 "$work/$name.diff"
done
if [[ $fail == 0 ]]; then echo "ALL IDENTICAL"; else echo "DIFFERENCES FOUND"; fi
exit $fail
