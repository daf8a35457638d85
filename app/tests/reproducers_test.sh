#!/usr/bin/env bash
# app/tests/reproducers_test.sh BIN — issue 9's hostile scenes and command lines, as a user
# types them: each ends in exit 0 with a right answer, or exit 2/3 with the reason, and never
# in exit 1 (internal error) or a NaN. Refusals must come before the work: every command runs
# under `timeout 10` (a guard against a hang, not a speed goal — bench/ measures speed), and
# a refusal must say it was refused before starting (predicted) or name the limit.
# Run by ctest (label "cli") with the path of the built binary.
set -uo pipefail

BIN=${1:?usage: reproducers_test.sh path/to/stringimpact}
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
BND="$ROOT/scenes/bounded_canonical.toml"
failures=0

# expect CODE PATTERN ARGS...: exit CODE, and PATTERN (grep -E) in stderr (CODE 0: in stdout).
expect() {
  local code=$1 pattern=$2
  shift 2
  timeout 10 "$BIN" "$@" >"$WORK/out" 2>"$WORK/err"
  local rc=$?
  local where="$WORK/err"
  [[ $code == 0 ]] && where="$WORK/out"
  if [[ $rc != "$code" ]]; then
    echo "FAIL  $*: exit $rc, expected $code"
    sed 's/^/      stderr: /' "$WORK/err" | head -5
    failures=$((failures + 1))
  elif ! grep -Eq -- "$pattern" "$where"; then
    echo "FAIL  $*: no /$pattern/ in $(basename "$where")"
    sed 's/^/      /' "$where" | head -5
    failures=$((failures + 1))
  elif grep -qi 'nan' "$WORK/out"; then
    echo "FAIL  $*: NaN in the output"
    failures=$((failures + 1))
  else
    echo "ok    $* -> $rc"
  fi
}

# Sizes that cannot be allocated or run are predicted and refused (was exit 1, vector::reserve).
expect 0 '"ended": true' run --solver moc --set run.t_max=1e18 --json
# Contacts ~1e17 mu long (mass 1e-17, tension 1e36: beta ~ 1e-18) were refused before the
# work; moc's graded steps (issue 11) then answered "not ended at t_max", wrongly (the contact
# ends at t ~ 1.84/h): moc now refuses beta < 1e-9 with the reason, exit 2.
expect 2 'below the softest support moc resolves' run --solver moc --set impactor.mass=1e-17 --json
expect 2 'below the softest support moc resolves' run --solver moc --set string.tension=1e36 --json
expect 3 'refused before' run --set impactor.mass=1e-17 --solver integral
# Squares of the speed would underflow: refused as bad input (was K -nan with exit 0).
expect 2 "scene key 'impactor.speed'.*1e-100" run --solver moc --set impactor.speed=1e-200
expect 2 "scene key 'impactor.speed'.*1e-100" run --solver moc --set impactor.speed=1e-200 --json
# A support stiffer than any solver resolves: not supported, the limit named (was K = 7.03).
expect 2 'beta = .* above the largest moc resolves, 1e\+06' run --solver moc --set string.support_stiffness=1e308
expect 2 'above the largest moc resolves' run --solver moc --set string.support_stiffness=1e30
# The impact far from the origin: the slide is kept (z* was 16).
expect 0 'z\* = 2 rho l\(t\*\)/m +2\.17643' run --solver moc --set impactor.position=1e17
expect 0 '"z_star": 2\.17643' run --set impactor.position=1e17 --solver integral --json
# Snapshot points have a documented limit.
expect 2 "scene key 'output.snapshot_points'.*100000" run --solver moc --set output.snapshot_points=2147483647
expect 2 "scene key 'output.snapshot_points'" run --solver moc --set output.snapshot_points=10000000
# A directory as the scene.
expect 2 'is a directory' run --solver moc "$WORK"
# Refuse in seconds: the work is predicted, and the message fits what the user gave.
expect 3 'refused.*largest --resolution that fits is [0-9]+' run --solver moc --resolution 1000000
expect 3 'refused.*largest --resolution that fits is [0-9]+' run --solver moc --resolution 2147483647
expect 3 'refused.*largest --resolution that fits' run --solver integral --resolution 1000000
# A contact 4.2e6 mu long (beta = 5e-7): integral refuses it up front, naming run.t_max;
# moc answers it (graded steps), central impact matching the closed form (Laplace contour).
expect 3 'refused before.*lower run.t_max' run --set impactor.mass=1e-6 --solver integral
expect 0 'tau\* = 2 rho a t\*/m +42018' run --solver moc --set impactor.mass=1e-6
# (moc to its --tol 1e-6: the closed form's 3682369.912 ± 3.7)
expect 0 'tau\* = 2 rho a t\*/m +36823(6[6-9]|7[0-3])\.[0-9]' run --solver moc --set impactor.mass=1e-6 --set impactor.angle_deg=0
expect 0 'tau\* = 2 rho a t\*/m +3682369\.9' run --set impactor.mass=1e-6 --set impactor.angle_deg=0 --solver analytic
expect 3 'refused before' run --solver moc "$BND" --set string.density=1e9
expect 3 'largest --resolution that fits' run --solver spectral --resolution 2147483647
# Nothing said "raise --tol" when --resolution was given.
timeout 10 "$BIN" run --solver moc --resolution 1000000 >/dev/null 2>"$WORK/err"
if grep -q -- '--tol' "$WORK/err"; then
  echo "FAIL  --resolution refusal mentions --tol"; failures=$((failures + 1))
else
  echo "ok    the --resolution refusal does not mention --tol"
fi
# Heavy and light points on a bounded string.
expect 2 'closer than moc resolves' run --solver moc "$BND" --set impactor.mass=1e9
expect 2 'below the smallest checked' run "$BND" --solver analytic --set impactor.mass=1e-300

if ((failures)); then
  echo "$failures failure(s)"
  exit 1
fi
echo "all reproducers behave"
