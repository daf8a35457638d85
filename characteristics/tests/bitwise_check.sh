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
S=$src/scenes
BND="--set string.left_end=-1 --set string.right_end=1.5 --set impactor.position=0.2 --set impactor.angle_deg=30 --set run.t_max=100"
# name | output? (o/-) | verb | arguments (scripts/bitwise-lib.sh)
cases=(
  "default_tol1e-4|o|run --solver moc|--tol 1e-4"
  "default_tol1e-6|-|run --solver moc|--tol 1e-6"
  "default_tol1e-9|-|run --solver moc|--tol 1e-9"
  "default_res64|o|run --solver moc|--resolution 64"
  "central_beta1|o|run --solver moc|$S/central_beta1.toml"
  "central_beta1_tol1e-9|-|run --solver moc|$S/central_beta1.toml --tol 1e-9"
  "h0_skew30|o|run --solver moc|$S/h0_skew30.toml"
  "h0_skew30_tol1e-9|-|run --solver moc|$S/h0_skew30.toml --tol 1e-9"
  "bounded_canonical|o|run --solver moc|$S/bounded_canonical.toml"
  "bounded_canonical_tol1e-9|-|run --solver moc|$S/bounded_canonical.toml --tol 1e-9"
  "bounded_canonical_res64|o|run --solver moc|$S/bounded_canonical.toml --resolution 64"
  "bounded_skew|o|run --solver moc|$BND"
  "bounded_skew_res32|-|run --solver moc|$BND --resolution 32"
  "semi_infinite|o|run --solver moc|--set string.right_end=2 --set run.t_max=50"
  "snapshots|o|run --solver moc|--set output.snapshot_times=[1.0,5.0,20.0]"
  "snapshots_bounded|o|run --solver moc|$S/bounded_canonical.toml --set output.snapshot_times=[0.5,3.0,10.0,40.0]"
  "snapshots_bounded_skew|o|run --solver moc|$BND --set output.snapshot_times=[1.0,2.5,4.0]"
  "snapshots_bounded_skew_err|o|$BND --set output.snapshot_times=[2.0,7.5,30.0]"  # fails (end)
  # a support with κ = h²/4 not a power of two (0.005) on a bounded string: two contacts
  "bounded_supported|o|run --solver moc|$S/bounded_canonical.toml --set string.support_stiffness=0.02"
  "bounded_supported_snap|o|run --solver moc|$S/bounded_canonical.toml --set string.support_stiffness=0.02 --set output.snapshot_times=[2.0,4.2,8.0] --resolution 64"
  "bounded_supported_skew|o|run --solver moc|$BND --set string.support_stiffness=0.3 --resolution 48"
  "long_contact|o|run --solver moc|--set string.support_stiffness=0.0001 --set impactor.angle_deg=0"
  "bounded_light|o|run --solver moc|$S/bounded_canonical.toml --set impactor.mass=0.05"
  "bounded_light_tol1e-8|-|run --solver moc|$S/bounded_canonical.toml --set impactor.mass=0.05 --tol 1e-8"
  # near the first critical ratio beta1 = 1.728332188762 (mass 2 beta): the decided fronts
  "critical_below_tol1e-9|-|run --solver moc|$S/bounded_canonical.toml --set impactor.mass=3.456464377524 --tol 1e-9"
  "critical_above_tol1e-9|-|run --solver moc|$S/bounded_canonical.toml --set impactor.mass=3.456864377524 --tol 1e-9"
  # refusals: the messages
  "refused_resolution|-|run --solver moc|--resolution 2000000"
  "unsupported_slide|-|run --solver moc|$S/bounded_canonical.toml --set impactor.angle_deg=80"
  "critical_near|o|run --solver moc|$S/bounded_canonical.toml --set impactor.mass=3.4566643775 --tol 1e-7"
  # a slide towards a fixed end: the steps refined near the turn (retry), three levels' patience
  "near_end_slide|-|run --solver moc|--tol 1e-4 --set impactor.speed=0.5 --set impactor.angle_deg=80 --set impactor.position=0.5 --set string.left_end=-1 --set string.right_end=1 --set run.t_max=100"
)

source "$src/scripts/bitwise-lib.sh"
compare_cases
