#!/usr/bin/env bash
# scripts/figure-skew.sh [--force] [OUTDIR] — seed 000's Figs. 1 and 2: lg tau*, K, phi* and z*
# against the impact angle phi0 in [0, 90) deg, for beta = 100, 1 and 0.01 at V0 = a, by moc at
# --tol 1e-6 (issue 11). The scene is scenes/default.toml (rho = T = 1, m = 2: t is seed 000's
# tau and l is z; beta = h = sqrt(support_stiffness)) with --set impactor.angle_deg=PHI0,
# --set string.support_stiffness=BETA^2 and --set run.t_max=1e6; phi0 every 1 deg up to 89,
# then 89.5, 89.9, 89.99: 279 runs, two at a time, the cheapest first.
#
# Writes OUTDIR (default out/figure-skew):
#   skew-failures.csv  beta,phi0_deg,status,reason: one row per cell that did not give a result
#                      (status "failed": the run exited non-zero, the reason its message;
#                      "timeout": it ran past $SKEW_TIMEOUT; "not_run": the figure's time budget
#                      was spent) or missed the tolerance ("tolerance_not_met": the numbers are in
#                      skew.csv, with their error estimate)
#   skew.png           the four panels (if gnuplot is installed), the line phi* = phi0 dashed;
#                      PLOT_FORMAT=pdf or svg: skew.pdf or skew.svg (style: scripts/gp/style.gp)
#   skew.csv           beta,phi0_deg,tau_star,K,phi_star_deg,z_star,error_estimate: one row per
#                      cell, beta = 100, 1, 0.01 in turn, phi0 in the grid's order (ascending;
#                      SKEW_ANGLES's order if given); a cell without a result has NaN in the
#                      last five columns. Written last, so its presence means the set is complete.
# tau_star is the JSON record's dimensionless.tau_star (the contact's end), K contact.restitution,
# phi_star_deg contact.reflection_angle_deg (atan(l'/u0') at the end), z_star
# dimensionless.z_star (the slide), error_estimate accuracy.error_estimate (relative).
# Every run is `stringimpact run ... --json` under `timeout`; progress goes to stderr, one line a
# run, and the failures are listed at the end. Exit 0 if every cell gave a result within the
# tolerance; 3 if some did not (every file is written all the same); 2 on bad input (usage,
# OUTDIR, SKEW_*, no binary); 1 on an internal error.
# The binary: $STRINGIMPACT, default build/stringimpact (bash scripts/setup.sh builds it).
# OUTDIR must not exist or be empty, unless --force: then our three files in it are replaced
# (skew.csv removed first) and nothing else in it is touched. Relative paths are relative to the
# repository's root, as in figure-bounded.sh.
# Knobs (environment): SKEW_ANGLES (phi0 list, space separated, each in [0, 90); default the
# grid above), SKEW_TIMEOUT (seconds a run, default 10), SKEW_BUDGET (seconds for all the runs,
# default 105: cells not started by then are "not_run"), SKEW_JOBS (runs at a time, default 2).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
me=figure-skew.sh
usage() {
  echo "usage: bash scripts/$me [--force] [OUTDIR]" >&2
  exit 2
}
force=0
if [[ ${1:-} == --force ]]; then
  force=1
  shift
fi
(($# <= 1)) || usage
[[ ${1:-} == -* ]] && usage
OUT=${1:-out/figure-skew}
BIN=${STRINGIMPACT:-build/stringimpact}
if [[ ! -x $BIN ]]; then
  echo "$me: no executable $BIN; build first (bash scripts/setup.sh) or set STRINGIMPACT" >&2
  exit 2
fi
[[ $BIN == */* ]] || BIN=./$BIN  # a name without a slash would be looked up on PATH

# ---- the knobs: numbers only (they reach the command lines as arguments, never as code) ----
uint() {  # NAME VALUE: a positive integer, or exit 2
  [[ $2 =~ ^[1-9][0-9]{0,5}$ ]] || { echo "$me: $1 must be a positive integer, got '$2'" >&2; exit 2; }
}
TIMEOUT=${SKEW_TIMEOUT:-10}; uint SKEW_TIMEOUT "$TIMEOUT"
case ${PLOT_FORMAT:=png} in
  png | pdf | svg) ext=$PLOT_FORMAT ;;
  *) echo "$me: PLOT_FORMAT must be png, pdf or svg, got '$PLOT_FORMAT'" >&2; exit 2 ;;
esac
BUDGET=${SKEW_BUDGET:-105}; uint SKEW_BUDGET "$BUDGET"
JOBS=${SKEW_JOBS:-2}; uint SKEW_JOBS "$JOBS"
if [[ -n ${SKEW_ANGLES:-} ]]; then
  read -r -a angles <<<"$SKEW_ANGLES"
else
  angles=()
  for ((d = 0; d <= 89; d++)); do angles+=("$d"); done
  angles+=(89.5 89.9 89.99)
fi
((${#angles[@]})) || { echo "$me: SKEW_ANGLES is empty" >&2; exit 2; }
for a in "${angles[@]}"; do
  if ! [[ $a =~ ^[0-9]{1,2}(\.[0-9]{1,6})?$ ]] || ((10#${a%%.*} >= 90)); then
    echo "$me: SKEW_ANGLES: '$a' is not an angle in [0, 90) deg (digits, at most 6 decimals)" >&2
    exit 2
  fi
done
# beta = h m/(2 rho a) = h here, and support_stiffness = rho h^2 = beta^2.
betas=(100 1 0.01)
declare -A stiffness=([100]=10000 [1]=1 [0.01]=0.0001)

# ---- OUTDIR: checked before any run, written only at the end ---------------------------------
names=(skew.csv skew.png skew.pdf skew.svg skew-failures.csv)
source scripts/outdir-lib.sh  # (the working directory is the repository root)
check_outdir "$me" "$OUT" "$force" "${names[@]}"

WORK=$(mktemp -d)
tmp_csv=.skew.csv.tmp-$$ tmp_png=.skew.$ext.tmp-$$ tmp_fail=.skew-failures.csv.tmp-$$
cleanup() {
  rm -rf -- "$WORK"
  if [[ -d $OUT ]]; then rm -f -- "$OUT/$tmp_csv" "$OUT/$tmp_png" "$OUT/$tmp_fail"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
mkdir "$WORK/cells"

# ---- the runs ---------------------------------------------------------------------------------
# The job list: IDX BETA STIFFNESS PHI0, the cheapest first (beta = 100 and 1 take ~0.1 s a run;
# beta = 0.01 from ~0.2 s at phi0 = 0 to ~1-4 s at 45-80 deg and more than 10 s near 90 deg),
# so that when the time budget is spent the cells left out are the costliest ones.
njobs=0
: >"$WORK/jobs"
for ((bi = 0; bi < ${#betas[@]}; bi++)); do
  b=${betas[bi]}
  for ((ai = 0; ai < ${#angles[@]}; ai++)); do
    printf '%s\0%s\0%s\0%s\0' "$bi.$ai" "$b" "${stiffness[$b]}" "${angles[ai]}" >>"$WORK/jobs"
    njobs=$((njobs + 1))
  done
done

# cell IDX BETA STIFFNESS PHI0: one run; its stdout, stderr and "STATUS SECONDS" in the work
# directory, and a progress line. Called by xargs through a fixed `bash -c` text; the values
# are its arguments.
cell() {
  local idx=$1 beta=$2 k=$3 phi0=$4 start now left t rc status
  start=${EPOCHREALTIME/./}
  left=$(((DEADLINE_US - start) / 1000000))
  if ((left < 1)); then
    status=not_run
  else
    t=$((left < TIMEOUT ? left : TIMEOUT))
    rc=0
    timeout -k 2 "$t" "$BIN" run scenes/default.toml --solver moc --tol 1e-6 --json \
      --set "impactor.angle_deg=$phi0" --set "string.support_stiffness=$k" \
      --set run.t_max=1e6 >"$CELLS/$idx.json" 2>"$CELLS/$idx.err" || rc=$?
    if ((rc == 0)); then status=ok
    elif ((rc == 124 || rc == 137)); then
      status=timeout
      echo "$t $((t < TIMEOUT))" >"$CELLS/$idx.limit"  # 1: cut short by the budget
    else status=failed; echo "$rc" >"$CELLS/$idx.rc"
    fi
  fi
  now=${EPOCHREALTIME/./}
  printf '%s %d.%06d\n' "$status" $(((now - start) / 1000000)) $(((now - start) % 1000000)) \
    >"$CELLS/$idx.meta"
  local done_count tenths=$(((now - start) / 100000))
  done_count=$(find "$CELLS" -name '*.meta' | wc -l)
  printf '%s: %3d/%d  beta = %-4s phi0 = %-5s deg  %s (%d.%d s)\n' "$ME" "$done_count" \
    "$NJOBS" "$beta" "$phi0" "$status" $((tenths / 10)) $((tenths % 10)) >&2
}
export -f cell
t0=${EPOCHREALTIME/./}
export BIN TIMEOUT ME=$me NJOBS=$njobs CELLS=$WORK/cells DEADLINE_US=$((t0 + BUDGET * 1000000))
echo "$me: $njobs runs (moc, --tol 1e-6), $JOBS at a time, ${TIMEOUT} s each at most" >&2
# shellcheck disable=SC2016  # the text is bash's, for the child: its arguments are the values
xargs -0 -n 4 -P "$JOBS" bash -c 'cell "$@"' _ <"$WORK/jobs"
t1=${EPOCHREALTIME/./}
wall=$(((t1 - t0) / 1000000))

# ---- the table, the failures, the summary -----------------------------------------------------
python3 - "$WORK" "${#betas[@]}" "${#angles[@]}" "${betas[@]}" "${angles[@]}" <<'EOF'
import csv, json, math, os, sys

work, nb, na = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
betas = sys.argv[4:4 + nb]
angles = sys.argv[4 + nb:4 + nb + na]
cells = os.path.join(work, "cells")
TOL = 1e-6

def read(name):
    try:
        with open(os.path.join(cells, name)) as f:
            return f.read()
    except FileNotFoundError:
        return None

def reason_of(err):
    lines = [l for l in (err or "").splitlines() if l.strip()]
    for l in lines:
        if l.startswith("stringimpact: error: "):
            return l[len("stringimpact: error: "):]
    return lines[-1] if lines else ""

def num(x):
    return repr(float(x)) if math.isfinite(x) else "NaN"

rows, failures = [], []
for bi, b in enumerate(betas):
    for ai, a in enumerate(angles):
        idx = f"{bi}.{ai}"
        meta = (read(idx + ".meta") or "not_run 0").split()
        status = meta[0]
        vals = [math.nan] * 5
        if status == "ok":
            d = json.loads(read(idx + ".json"))
            vals = [d["dimensionless"]["tau_star"], d["contact"]["restitution"],
                    d["contact"]["reflection_angle_deg"], d["dimensionless"]["z_star"],
                    d["accuracy"]["error_estimate"]]
            if not d["contact"]["ended"]:
                status, reason = "failed", "the contact had not ended by run.t_max = 1e6"
                vals = [math.nan] * 5
            elif d["accuracy"]["tolerance_met"] is False:
                status = "tolerance_not_met"
                reason = f"error estimate {vals[4]:.3g} > --tol {TOL:g} (moc)"
        elif status == "failed":
            reason = f"exit {(read(idx + '.rc') or '?').strip()}: " + reason_of(read(idx + ".err"))
        elif status == "timeout":
            t, by_budget = (read(idx + ".limit") or "? 0").split()
            reason = (f"still running after {t} s, stopped: " +
                      ("the figure's time budget (SKEW_BUDGET) ran out" if by_budget == "1"
                       else "the limit a run (SKEW_TIMEOUT)"))
        else:
            status, reason = "not_run", "the figure's time budget (SKEW_BUDGET) was spent first"
        rows.append([b, a] + [num(v) for v in vals])
        if status != "ok":
            failures.append([b, a, status, reason])

with open(os.path.join(work, "skew.csv"), "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["beta", "phi0_deg", "tau_star", "K", "phi_star_deg", "z_star", "error_estimate"])
    w.writerows(rows)
with open(os.path.join(work, "skew-failures.csv"), "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["beta", "phi0_deg", "status", "reason"])
    w.writerows(failures)
with open(os.path.join(work, "summary"), "w") as f:
    counts = {}
    for x in failures:
        counts[x[2]] = counts.get(x[2], 0) + 1
    f.write(f"{len(rows) - len(failures)} ok" +
            "".join(f", {n} {s.replace('_', ' ')}" for s, n in sorted(counts.items())) + "\n")
    for b, a, s, r in failures:
        f.write(f"  beta = {b}, phi0 = {a} deg: {s}: {r}\n")
EOF

# ---- into OUTDIR: temporary names, renamed; skew.csv last ---------------------------------------
mkdir -p -- "$OUT"
if ((force)); then
  rm -f -- "$OUT/skew.csv"  # the marker first
  rm -f -- "$OUT/skew.png" "$OUT/skew.pdf" "$OUT/skew.svg" "$OUT/skew-failures.csv"
  find "$OUT" -maxdepth 1 -name '.skew*.tmp-*' -exec rm -f -- {} +
fi
place() {  # SRC TMPNAME NAME: SRC copied to OUTDIR/TMPNAME (created, never through a link), synced, renamed
  (set -o noclobber && cat -- "$1" >"$OUT/$2")
  sync -- "$OUT/$2"
  mv -fT -- "$OUT/$2" "$OUT/$3"
}
(set -o noclobber && cat -- "$WORK/skew.csv" >"$OUT/$tmp_csv")  # the plot's data, under its temporary name
place "$WORK/skew-failures.csv" "$tmp_fail" skew-failures.csv
cat >"$WORK/skew.gp" <<'EOF'
# ARG1: the picture to write, ARG2: the CSV to read (both names in the current directory),
# ARG3: the format (png, pdf, svg), ARG4: scripts/gp/style.gp.
plot_format = ARG3
plot_w = 1400
plot_h = 1050
load ARG4
set output ARG1
set datafile separator ','
set datafile missing 'NaN'
set grid
set xrange [0:90]
set xtics 10
set xlabel 'impact angle φ_0 from the normal [°]'
set multiplot layout 2,2 title 'seed 000, Figs. 1–2: moc --tol 1e-6, V_0 = a; β = 100, 1, 0.01 (dimensionless: τ = 2ρa t/m, z = 2ρ l/m)'."\n" font ',13'
sel(b, v) = (abs($1 - b) <= 1e-9 * b ? v : NaN)
set key above horizontal
set title 'contact time'
set ylabel 'lg τ^*'
plot ARG2 skip 1 using 2:(sel(100, log10($3))) with linespoints lt 1 pt 7 ps 0.5 title 'β = 100', \
     ARG2 skip 1 using 2:(sel(1, log10($3))) with linespoints lt 2 pt 7 ps 0.5 title 'β = 1', \
     ARG2 skip 1 using 2:(sel(0.01, log10($3))) with linespoints lt 3 pt 7 ps 0.5 title 'β = 0.01'
set title 'energy restitution'
set ylabel 'K (dimensionless)'
set yrange [0:1.05]
plot ARG2 skip 1 using 2:(sel(100, $4)) with linespoints lt 1 pt 7 ps 0.5 title 'β = 100', \
     ARG2 skip 1 using 2:(sel(1, $4)) with linespoints lt 2 pt 7 ps 0.5 title 'β = 1', \
     ARG2 skip 1 using 2:(sel(0.01, $4)) with linespoints lt 3 pt 7 ps 0.5 title 'β = 0.01'
set title 'reflection angle from the normal'
set ylabel 'φ^* [°]'
set yrange [0:92]
plot ARG2 skip 1 using 2:(sel(100, $5)) with linespoints lt 1 pt 7 ps 0.5 title 'β = 100', \
     ARG2 skip 1 using 2:(sel(1, $5)) with linespoints lt 2 pt 7 ps 0.5 title 'β = 1', \
     ARG2 skip 1 using 2:(sel(0.01, $5)) with linespoints lt 3 pt 7 ps 0.5 title 'β = 0.01', \
     x with lines dt 2 lw 1.5 lc rgb '#666666' title 'φ^* = φ_0'
set title 'slide (log scale: z^* = 0 at φ_0 = 0 not shown)'
set ylabel 'z^* (dimensionless)'
set autoscale y
set logscale y
set format y '10^{%L}'
plot ARG2 skip 1 using 2:(sel(100, $6)) with linespoints lt 1 pt 7 ps 0.5 title 'β = 100', \
     ARG2 skip 1 using 2:(sel(1, $6)) with linespoints lt 2 pt 7 ps 0.5 title 'β = 1', \
     ARG2 skip 1 using 2:(sel(0.01, $6)) with linespoints lt 3 pt 7 ps 0.5 title 'β = 0.01'
unset multiplot
set output
EOF
plotted=0
if command -v gnuplot >/dev/null 2>&1; then
  (set -o noclobber && : >"$OUT/$tmp_png")
  case $ext in png) magic=89504e47 ;; pdf) magic=25504446 ;; svg) magic=3c3f786d ;; esac  # ‰PNG, %PDF, <?xm
  style=$PWD/scripts/gp/style.gp  # (the working directory is the repository root)
  if (cd -- "$OUT" && gnuplot -c "$WORK/skew.gp" "$tmp_png" "$tmp_csv" "$ext" "$style") \
       >"$WORK/gnuplot.log" 2>&1 &&
     [[ $(head -c 4 -- "$OUT/$tmp_png" | od -An -tx1 | tr -d ' \n') == "$magic" ]]; then
    sync -- "$OUT/$tmp_png"
    mv -fT -- "$OUT/$tmp_png" "$OUT/skew.$ext"
    plotted=1
  else
    echo "$me: gnuplot failed; skew.$ext not written:" >&2
    sed 's/^/  gnuplot: /' "$WORK/gnuplot.log" | head -5 >&2
  fi
else
  echo "$me: gnuplot not found; skew.$ext not written" >&2
fi
sync -- "$OUT/$tmp_csv"
mv -fT -- "$OUT/$tmp_csv" "$OUT/skew.csv"  # last: the set is complete
sync -- "$OUT"

summary=$(head -n 1 "$WORK/summary")
echo "$me: $njobs runs in $wall s: $summary" >&2
tail -n +2 "$WORK/summary" >&2
for n in skew-failures.csv "skew.$ext" skew.csv; do
  [[ $n == "skew.$ext" ]] && ((!plotted)) && continue
  echo "wrote $OUT/$n" >&2
done
[[ $summary == "$njobs ok" ]] || exit 3
