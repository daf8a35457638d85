#!/usr/bin/env bash
# convolution/tests/integral_bitwise_check.sh — compare two stringimpact binaries' integral
# outputs byte for byte.
#
# Usage: integral_bitwise_check.sh REF_BINARY NEW_BINARY [SOURCE_DIR]
#
# For each case, runs both binaries with `run --json` (cost.wall_seconds removed) and, for the
# cases marked with output, `--output DIR` (every file but *.png compared, timing fields
# removed from summary.json). Prints one line per case, exits 1 on any difference. For
# refactors of the integral solver or the driver that must not change a digit.
# ONLY=REGEX runs the cases whose name matches.
set -u
ref=$1; new=$2
src=${3:-$(cd "$(dirname "$0")/../.." && pwd)}
S=$src/scenes
# name | output? (o/-) | verb | arguments (scripts/bitwise-lib.sh)
cases=(
  "default_tol1e-6|o|run --solver integral|--tol 1e-6"
  "default_tol1e-9|-|run --solver integral|--tol 1e-9"
  "default_tol1e-12|-|run --solver integral|--tol 1e-12"
  "default_res64|o|run --solver integral|--resolution 64"
  "default_res33|-|run --solver integral|--resolution 33"
  "central_beta1_tol1e-8|o|run --solver integral|$S/central_beta1.toml --tol 1e-8"
  "central_beta100|-|run --solver integral|$S/central_beta1.toml --set string.support_stiffness=10000"
  "h0_skew30|o|run --solver integral|$S/h0_skew30.toml"
  "h0_skew30_res16|-|run --solver integral|$S/h0_skew30.toml --resolution 16"
  "soft_skew60|-|run --solver integral|--set string.support_stiffness=0.0001 --set impactor.angle_deg=60"
  "skew80|-|run --solver integral|--set impactor.angle_deg=80"
  "snapshots|o|run --solver integral|--set output.snapshot_times=[0.5,1.5]"
  "work_limit|-|run --solver integral|--tol 1e-15"
  "refused_bounded|-|run --solver integral|$S/bounded_canonical.toml"
)

source "$src/scripts/bitwise-lib.sh"
compare_cases
