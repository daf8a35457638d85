#!/usr/bin/env bash
# scripts/figures.sh [--force] OUTDIR — the pictures of issue 12, each picture beside the CSV
# behind it: PNG, or PDF or SVG with PLOT_FORMAT=pdf|svg (the extensions below follow; passed on
# to figure-bounded.sh and figure-skew.sh). gnuplot from Debian's packages (the style:
# scripts/gp/style.gp); the runs and CSVs by scripts/figures.py, Python's standard library only; the gnuplot scripts are the fixed files scripts/gp/*.gp, given file names and
# titles as ARG strings, never as code).
#
# Writes OUTDIR:
#   wp-default.{csv,png}   work-precision: error and estimate against cost.wall_seconds, log-log,
#   wp-central.{csv,png}   one curve per solver, --tol 1e-3 ... 1e-12, for the default scene
#   wp-bounded.{csv,png}   (reference: the tightest agreeing answer of two solvers, said in the CSV's
#                          header), central impact at beta = 0.01 and the bounded canonical case at
#                          beta = 1 (reference: analytic)
#   conv-central.{csv,png} convergence: error against --resolution N per solver, with the declared
#   conv-bounded.{csv,png} order drawn as N^-p (central impact beta = 1; bounded canonical beta = 1)
#   impact-default-snapshots.png, impact-bounded-snapshots.png: u(x, t) at six times with the
#                          point on it (impact-*-snapshots.csv, impact-*-points.csv)
#   impact-default-spacetime.png, impact-bounded-spacetime.png: u over the light cone, the
#                          point's path l(t) and the fronts x = x0 +- a t (impact-*-spacetime.csv,
#                          impact-*-path.csv, impact-*-fronts.csv); the bounded string (beta = 1)
#                          catches the point a second time
#   bounded/               scripts/figure-bounded.sh: tau3(beta), K(beta) (sweep.csv, sweep.png)
#   skew/                  scripts/figure-skew.sh: seed 000's Figs. 1-2 (skew.csv, skew.png)
#   figures.json           what was plotted (titles, solvers, times), written last of our files:
#                          its presence means the set above it is complete
# Every solve runs under a timeout (FIGURES_TIMEOUT seconds, default 20); a timed-out, refused or
# failed point is a CSV row with its status, and the tighter tolerances of that solver are
# "not_run". FIGURES_QUICK=1: tolerances 1e-3 ... 1e-6, 4 resolutions, 40 snapshots, and
# figure-skew.sh on 3 angles (the test's mode, app/tests/figures_test.sh). SKEW_* are passed on to
# figure-skew.sh.
# OUTDIR (relative to the current directory) must not exist or be empty, unless --force: then our
# files in it are replaced (figures.json removed first) and the two subdirectories' scripts get
# --force; nothing else in it is touched.
# Exit 0 when every picture was written (figure-skew.sh's exit 3, some cells without a result, is
# reported and not fatal: its skew-failures.csv lists them); 2 on bad input; 1 otherwise.
# The binary: $STRINGIMPACT, default build/stringimpact.
set -euo pipefail

me=figures.sh
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$here")
usage() {
  echo "usage: bash scripts/$me [--force] OUTDIR" >&2
  exit 2
}
force=0
if [[ ${1:-} == --force ]]; then
  force=1
  shift
fi
(($# == 1)) || usage
[[ $1 == -* ]] && usage
OUT=$1
BIN=${STRINGIMPACT:-$root/build/stringimpact}
[[ $BIN == /* ]] || BIN=$PWD/$BIN
if [[ ! -x $BIN ]]; then
  echo "$me: no executable $BIN; build first (bash scripts/setup.sh) or set STRINGIMPACT" >&2
  exit 2
fi
command -v gnuplot >/dev/null 2>&1 || { echo "$me: gnuplot is not installed" >&2; exit 2; }
command -v python3 >/dev/null 2>&1 || { echo "$me: python3 is not installed" >&2; exit 2; }
case ${PLOT_FORMAT:=png} in
  png | pdf | svg) export PLOT_FORMAT ;;
  *) echo "$me: PLOT_FORMAT must be png, pdf or svg, got '$PLOT_FORMAT'" >&2; exit 2 ;;
esac
if [[ -n ${FIGURES_TIMEOUT:-} && ! $FIGURES_TIMEOUT =~ ^[1-9][0-9]{0,4}$ ]]; then
  echo "$me: FIGURES_TIMEOUT must be a positive integer (seconds), got '$FIGURES_TIMEOUT'" >&2
  exit 2
fi

# ---- OUTDIR: checked before any run ------------------------------------------------------------
[[ $OUT == /* || $OUT == *[[:cntrl:]]* ]] || OUT=$PWD/$OUT
source "$here/outdir-lib.sh"
check_outdir "$me" "$OUT" "$force"

WORK=$(mktemp -d)
cleanup() {
  rm -rf -- "$WORK"
  if [[ -d $OUT ]]; then find "$OUT" -maxdepth 1 -name ".*.tmp-$$" -exec rm -f -- {} +; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

t0=$SECONDS
quick=()
[[ ${FIGURES_QUICK:-0} != 0 ]] && quick=(--quick)
echo "$me: runs and plots (scripts/figures.py${quick:+ --quick}) in $WORK" >&2
python3 "$here/figures.py" "$BIN" "$WORK" "${quick[@]}"

# ---- into OUTDIR: temporary names, renamed; figures.json last ---------------------------------
mkdir -p -- "$OUT"
ours() { find "$1" -maxdepth 1 -type f \( -name 'wp-*.csv' -o -name 'conv-*.csv' -o -name 'impact-*.csv' \
  -o -regex '.*/\(wp\|conv\|impact\)-[^/]*\.\(png\|pdf\|svg\)' \) -printf '%f\n' | sort; }
if ((force)); then
  rm -f -- "$OUT/figures.json"  # the marker first
  ours "$OUT" | while read -r n; do rm -f -- "$OUT/$n"; done
fi
place() {  # NAME: WORK/NAME copied to OUTDIR/.NAME.tmp-PID (never through a link), synced, renamed
  (set -o noclobber && cat -- "$WORK/$1" >"$OUT/.$1.tmp-$$")
  sync -- "$OUT/.$1.tmp-$$"
  mv -fT -- "$OUT/.$1.tmp-$$" "$OUT/$1"
}
mapfile -t files < <(ours "$WORK")
for n in "${files[@]}"; do place "$n"; done
place figures.json
sync -- "$OUT"
echo "$me: ${#files[@]} files and figures.json in $OUT ($((SECONDS - t0)) s)" >&2

# ---- the two existing figures, into subdirectories --------------------------------------------
sub_force=()
((force)) && sub_force=(--force)
STRINGIMPACT=$BIN bash "$here/figure-bounded.sh" "${sub_force[@]}" "$OUT/bounded" >/dev/null
skew_rc=0
if ((${#quick[@]})); then
  STRINGIMPACT=$BIN SKEW_ANGLES=${SKEW_ANGLES:-0 45 80} SKEW_BUDGET=${SKEW_BUDGET:-30} \
    bash "$here/figure-skew.sh" "${sub_force[@]}" "$OUT/skew" || skew_rc=$?
else
  STRINGIMPACT=$BIN bash "$here/figure-skew.sh" "${sub_force[@]}" "$OUT/skew" || skew_rc=$?
fi
case $skew_rc in
  0) ;;
  3) echo "$me: figure-skew.sh: some cells gave no result (listed in $OUT/skew/skew-failures.csv); the figure is written" >&2 ;;
  *) echo "$me: figure-skew.sh failed (exit $skew_rc)" >&2; exit 1 ;;
esac
echo "$me: done in $((SECONDS - t0)) s: $OUT" >&2
