#!/usr/bin/env bash
# app/tests/figures_test.sh BIN — scripts/figures.sh in its reduced mode (FIGURES_QUICK=1:
# --tol 1e-3 ... 1e-6, four resolutions, figure-skew.sh on three angles): every PNG (a PNG) and
# CSV exists, the numbers are sane (moc's work-precision errors do not grow as --tol falls; every
# answered point's measured error is within its estimate or within 10 x --tol, the reference
# rows excepted; each convergence curve falls and moc's slope is its declared order 2 +- 0.3),
# the CSV headers name their reference; usage and a non-empty OUTDIR are refused (exit 2).
# FIGURES_TIMEOUT=8: spectral's central beta = 0.01 solves (5-16 s here) are cut short when past 8 s (the timeout
# path). Run by ctest (label "cli") with the path of the built binary; about 30 s.
set -uo pipefail

BIN=${1:?usage: figures_test.sh path/to/stringimpact}
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
SCRIPT="$ROOT/scripts/figures.sh"
TESTLIB_STDERR_LINES=12
source "$(dirname "${BASH_SOURCE[0]}")/testlib.sh"  # WORK, failures, ok, bad

# ---- refusals first (nothing runs) ---------------------------------------------------------
STRINGIMPACT=$BIN bash "$SCRIPT" >"$WORK/out" 2>"$WORK/err"
if [[ $? -ne 2 ]]; then bad usage "no OUTDIR: expected exit 2"; else ok usage; fi
mkdir "$WORK/full" && echo x >"$WORK/full/x"
STRINGIMPACT=$BIN bash "$SCRIPT" "$WORK/full" >"$WORK/out" 2>"$WORK/err"
if [[ $? -ne 2 ]] || ! grep -q 'not empty' "$WORK/err"; then bad nonempty "expected exit 2, 'not empty'"
elif [[ -n $(ls -A "$WORK/full" | grep -v '^x$') ]]; then bad nonempty "files written"
else ok nonempty; fi

# ---- the reduced run -------------------------------------------------------------------------
FIGURES_QUICK=1 FIGURES_TIMEOUT=8 STRINGIMPACT=$BIN bash "$SCRIPT" "$WORK/fig" >"$WORK/out" 2>"$WORK/err"
RC=$?
if [[ $RC -ne 0 ]]; then bad run "exit $RC"; else ok run; fi

missing=""
for f in wp-default wp-central wp-bounded conv-central conv-bounded; do
  for e in csv png; do [[ -s $WORK/fig/$f.$e ]] || missing+=" $f.$e"; done
done
for t in default bounded; do
  for f in snapshots.png spacetime.png snapshots.csv points.csv spacetime.csv path.csv fronts.csv; do
    [[ -s $WORK/fig/impact-$t-$f ]] || missing+=" impact-$t-$f"
  done
done
for f in figures.json bounded/sweep.csv bounded/sweep.png bounded/jumps.json skew/skew.csv \
  skew/skew.png; do
  [[ -s $WORK/fig/$f ]] || missing+=" $f"
done
if [[ -n $missing ]]; then bad files "missing:$missing"; else ok files; fi
notpng=""
for f in "$WORK"/fig/*.png "$WORK"/fig/*/*.png; do
  [[ $(head -c 4 -- "$f" | od -An -tx1 | tr -d ' \n') == 89504e47 ]] || notpng+=" $f"
done
if [[ -n $notpng ]]; then bad png "not PNG:$notpng"; else ok png; fi
# The format is the picture's extension (PLOT_FORMAT): each fixed script, asked for .pdf and
# .svg, writes that format, not PNG data under the name (style.gp is loaded, and `load` clears
# ARG1, so each script reads the extension before it).
notfmt=""
SRCDIR=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
for ext in pdf svg; do
  (cd "$WORK/fig" && gnuplot -c "$SRCDIR/scripts/gp/wp.gp" "wp-default.$ext" wp-default.csv \
     "moc integral spectral" "title" "reference" "1 3 2" 2>/dev/null)
  magic=$(head -c 5 -- "$WORK/fig/wp-default.$ext" 2>/dev/null)
  case $ext in
    pdf) [[ $magic == %PDF- ]] || notfmt+=" wp-default.pdf" ;;
    svg) [[ $magic == "<?xml" ]] || notfmt+=" wp-default.svg" ;;
  esac
done
if [[ -n $notfmt ]]; then bad format "not in their extension's format:$notfmt"; else ok format; fi
if [[ -n $(find "$WORK/fig" -name '.*.tmp-*') ]]; then bad temporaries "left in OUTDIR"; else ok temporaries; fi

if python3 - "$WORK/fig" <<'EOF'
import csv, math, os, sys
d = sys.argv[1]

def rows(name):
    with open(os.path.join(d, name)) as f:
        lines = f.read().splitlines()
    comments = [l for l in lines if l.startswith("#")]
    body = list(csv.DictReader([l for l in lines if not l.startswith("#")]))
    return comments, body

for tag in ("default", "central", "bounded"):
    comments, body = rows(f"wp-{tag}.csv")
    ref = [c for c in comments if c.startswith("# reference: ")]
    assert ref, f"wp-{tag}: no reference line"
    if tag == "default":
        assert "tightest agreeing answer of two independent solvers" in ref[0], ref[0]
    else:
        assert "exact solver analytic" in ref[0], ref[0]
    want = {"default": {"moc", "integral", "spectral"},
            "central": {"moc", "integral", "spectral", "analytic", "fd"},
            "bounded": {"moc", "spectral", "analytic", "fd"}}[tag]
    assert want <= {r["solver"] for r in body}, (tag, {r["solver"] for r in body})
    for r in body:
        assert r["status"] in ("ok", "timeout", "refused", "not_run") or r["status"].startswith("exit_"), r
        if r["status"] != "ok":
            assert r["reason"], r
            continue
        tol, err, est = float(r["tol"]), float(r["error"]), float(r["estimate"])
        assert math.isfinite(err) and err >= 0 and float(r["wall_seconds"]) > 0, r
        assert err <= est + 1e-12 or err <= 10 * tol, f"wp-{tag}: {r}"
    moc = [float(r["error"]) for r in body if r["solver"] == "moc" and r["status"] == "ok"]
    assert len(moc) >= 3, moc
    floor = 1e-13
    for a, b in zip(moc, moc[1:]):
        assert b <= a * 1.01 or b <= floor, f"wp-{tag}: moc's error grew as --tol fell: {moc}"

for tag in ("central", "bounded"):
    comments, body = rows(f"conv-{tag}.csv")
    assert any("declared order" in c for c in comments), comments
    per = {}
    for r in body:
        if r["status"] == "ok":
            per.setdefault(r["solver"], []).append((int(r["resolution"]), float(r["error"])))
    assert "moc" in per and "fd" in per, per.keys()
    for s, pts in per.items():
        assert len(pts) >= 2, (s, pts)
        assert all(b[0] == 2 * a[0] for a, b in zip(pts, pts[1:])), (s, pts)
        assert pts[-1][1] < pts[0][1], f"conv-{tag}: {s}'s error did not fall: {pts}"
    m = per["moc"]
    p = math.log2(m[-2][1] / m[-1][1])
    assert abs(p - 2) <= 0.3, f"conv-{tag}: moc's observed order {p:.3f}, declared 2"

# The impact: the snapshots' blocks and the point's rows agree in number; the map is a full grid.
for tag in ("default", "bounded"):
    with open(os.path.join(d, f"impact-{tag}-snapshots.csv")) as f:
        blocks = f.read().strip("\n").split("\n\n\n")
    with open(os.path.join(d, f"impact-{tag}-points.csv")) as f:
        pts = [l for l in f.read().splitlines() if l and not l.startswith("#")]
    assert len(blocks) == len(pts) >= 5, (len(blocks), len(pts))
    with open(os.path.join(d, f"impact-{tag}-spacetime.csv")) as f:
        scans = [s for s in f.read().split("\n\n") if s.strip()]
    n = {len([l for l in s.splitlines() if not l.startswith("#")]) for s in scans}
    assert len(n) == 1 and len(scans) >= 20, (n, len(scans))
EOF
then ok numbers; else bad numbers "see above"; fi

echo "$failures failure(s)"
((failures == 0))
