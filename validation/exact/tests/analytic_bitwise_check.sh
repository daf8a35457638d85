#!/usr/bin/env bash
# validation/exact/tests/analytic_bitwise_check.sh — compare two stringimpact binaries byte for byte
# on the analytic solver's three reductions: the bounded string (seed 001), h = 0 and central
# impact on the infinite string.
#
# Usage: analytic_bitwise_check.sh REF_BINARY NEW_BINARY [SOURCE_DIR]
#
# Each case runs `run SCENE --solver analytic --json` (timing fields removed) and, for the
# cases marked o, `--output DIR` (every file but *.png compared, timing removed from
# summary.json); the critical case runs `critical ... --json`. One line per case; exit 1 on
# any difference. ONLY=REGEX runs the cases whose name matches.
set -u
ref=$1; new=$2
src=${3:-$(cd "$(dirname "$0")/../../.." && pwd)}
S=$src/scenes/bounded_canonical.toml
# name | output? (o/-) | command | arguments
cases=("default|o|run $S --solver analytic|")
for m in 0.05 0.5 2 5 10 20 40 56; do cases+=("mass_$m|o|run $S --solver analytic|--set impactor.mass=$m"); done
for t in 5 20 60; do cases+=("t_max_$t|o|run $S --solver analytic|--set run.t_max=$t"); done
cases+=("critical_mass_1_30|-|critical $S --solver analytic|--vary impactor.mass --from 1 --to 30")
# The infinite string: h = 0 (skew and central) and central impact on the Klein–Gordon string.
for a in 0 30 75; do cases+=("h0_angle_$a|o|run --solver analytic|--set string.support_stiffness=0 --set impactor.angle_deg=$a --set run.t_max=6"); done
for k in 0.01 1 100; do cases+=("central_k_$k|o|run --solver analytic|--set impactor.angle_deg=0 --set string.support_stiffness=$k"); done
cases+=("central_t_max_2|o|run --solver analytic|--set impactor.angle_deg=0 --set string.support_stiffness=1 --set run.t_max=2")

source "$src/scripts/bitwise-lib.sh"
compare_cases
