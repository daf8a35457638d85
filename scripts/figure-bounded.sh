#!/usr/bin/env bash
# scripts/figure-bounded.sh [--force] [OUTDIR] — seed 001's tau3(beta) and K(beta) on the
# bounded canonical scene (scenes/bounded_canonical.toml: rho = T = 1, ends at -1 and +1,
# central impact at the middle, V = 1), for beta = m/(2 rho L) = mass/2 in [0, 28].
#
# Writes OUTDIR (default out/figure-bounded):
#   sweep.csv   impactor.mass, x = beta, segment, duration (= tau3, since c = L = 1), ended,
#               velocity_ratio (u0'(tau3)/V; seed 001 writes K), restitution (the energy
#               restitution, = velocity_ratio^2 here), ...;
#               a blank line separates the branches between the jumps of tau3
#   sweep.png   tau3(beta) above, velocity_ratio and restitution below (if gnuplot is installed;
#               PLOT_FORMAT=pdf or svg: sweep.pdf or sweep.svg)
#   jumps.json  the jumps (critical mass ratios), located to 1e-12 relative; written last, so
#               its presence means the set is complete
# --strict: if a solve misses --tol 1e-12 the sweep says so on stderr and exits 3 (the files
# are written all the same).
# The binary: $STRINGIMPACT, default build/stringimpact (bash scripts/setup.sh builds it).
# OUTDIR must not exist or be empty, unless --force.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
force=()
if [[ ${1:-} == --force ]]; then
  force=(--force)
  shift
fi
OUT=${1:-out/figure-bounded}
BIN=${STRINGIMPACT:-build/stringimpact}
if [[ ! -x $BIN ]]; then
  echo "figure-bounded.sh: no executable $BIN; build first (bash scripts/setup.sh) or set STRINGIMPACT" >&2
  exit 2
fi

# 1401 points: a step of 0.02 in beta (the jumps are >= 2.4 apart in beta); mass = 0 is not a
# scene, so the first point is half a step inside (beta = 0.01).
exec "$BIN" sweep scenes/bounded_canonical.toml --solver analytic \
  --vary impactor.mass --from 0 --to 56 --points 1401 --tol 1e-12 \
  --x-scale 0.5 --x-label 'β = m/(2ρL)' --strict --plot-format "${PLOT_FORMAT:-png}" \
  --output "$OUT" "${force[@]}"
