#!/usr/bin/env python3
"""scripts/figure-resonance.py BIN OUTDIR — the critical-speed resonance curve (issue 28).

One `BIN sweep --vary impactor.tangential_speed` a curve (Python's standard library only; the
gnuplot script is the fixed file scripts/gp/resonance.gp, given only file names):

  a held rigid mass with its weight P set down at rest (v1 = 0) on the infinite string on a
  Winkler support and guided along it at v (scenes/moving_mass.toml: canonical units rho = T = 1,
  m = 2, so a = mu = 1; k = beta^2), for beta = 0.1, 1, 10, v/a from 0 to 0.96; and the massless
  moving force (scenes/moving_force.toml, the limit m -> 0), v/a from 0 to 2.5 across the wave
  speed. Plotted: the largest deflection under the load over the run, |u(l(t), t)|, per the
  static deflection P/(2 sqrt(kT)), against v/a, with the steady state 1/sqrt(1 - v^2/a^2)
  drawn (the formula -P/(2 sqrt(kT(1 - v^2/a^2))), which the curves must approach from above
  as the transient of the set-down decays: a step load overshoots its static deflection).

  resonance.csv: blocks "v/a, |max deflection|/static, steady/static", one a curve;
  resonance.<ext>; resonance.json: per curve the solver, the points, the wall time of its
  sweep, and the largest |max deflection|/|steady| over its points.

OUTDIR must not exist or be empty. PLOT_FORMAT=png|pdf|svg (png). RESONANCE_QUICK=1: beta = 1
and the massless force only, 13 points each (scripts/results.sh --quick).
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

BIN, OUT = sys.argv[1], sys.argv[2]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXT = os.environ.get("PLOT_FORMAT", "png")
if EXT not in ("png", "pdf", "svg"):
    raise SystemExit(f"figure-resonance.py: PLOT_FORMAT must be png, pdf or svg, got '{EXT}'")
if os.path.exists(OUT) and os.listdir(OUT):
    raise SystemExit(f"figure-resonance.py: {OUT} exists and is not empty")
os.makedirs(OUT, exist_ok=True)

# (label, scene, extra --set keys, v/a range and points). The mass's runs last 40 support
# periods 1/h or 40 mu, whichever is longer; the points avoid v = a (resonant, refused).
QUICK = os.environ.get("RESONANCE_QUICK") == "1"  # beta = 1 and 13 points a curve (a test)
CURVES = [
    (f"mass, beta = {b:g}", "moving_mass.toml",
     [f"string.support_stiffness={b * b!r}", f"run.t_max={40 / min(b, 1.0)!r}"], 0.0, 0.96,
     13 if QUICK else 49)
    for b in ((1.0,) if QUICK else (0.1, 1.0, 10.0))
] + [("massless force", "moving_force.toml", [], 0.0, 2.5, 13 if QUICK else 125)]

info, blocks = {}, []
with tempfile.TemporaryDirectory() as tmp:
    for k, (label, scene, sets, lo, hi, n) in enumerate(CURVES):
        out = os.path.join(tmp, str(k))
        cmd = [BIN, "sweep", os.path.join(ROOT, "scenes", scene), "--vary",
               "impactor.tangential_speed", "--from", repr(lo), "--to", repr(hi),
               "--points", str(n), "--x-label", "v/a", "--output", out]
        for s in sets:
            cmd += ["--set", s]
        t0 = time.monotonic()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        wall = time.monotonic() - t0
        with open(os.path.join(out, "sweep.csv")) as f:
            rows = list(csv.DictReader(line for line in f if not line.startswith("#") and line.strip()))
        rows = [r for r in rows if r["impactor.tangential_speed"] != "impactor.tangential_speed"]
        pts, worst = [], 0.0
        for r in rows:
            v = float(r["x"])  # a = 1 in both scenes
            k_ = float(r.get("steady_state_deflection") or "nan")
            static = 1.0 / (2 * math.sqrt(float(sets[0].split("=")[1]) if sets else 1.0))
            dmax = abs(float(r["max_deflection"])) / static
            steady = 1 / math.sqrt(1 - v * v) if v < 1 else float("nan")
            pts.append((v, dmax, steady))
            if v < 1:
                worst = max(worst, dmax / steady)
        solver = open(os.path.join(out, "sweep.csv")).readline().split("solver ")[1].split()[0]
        info[label] = {"solver": solver, "points": len(pts), "sweep_seconds": round(wall, 2),
                       "max_over_steady": worst, "command": " ".join(cmd[1:3] + cmd[3:])}
        blocks.append((label, pts))

with open(os.path.join(OUT, "resonance.csv"), "w", newline="") as f:
    w = csv.writer(f)
    for label, pts in blocks:  # one block a curve, blank lines between (gnuplot's index)
        w.writerow([f"# {label}"])
        for v, d, s in pts:
            w.writerow([repr(v), repr(d), "" if math.isnan(s) else repr(s)])
        f.write("\n\n")
gp = os.path.join(ROOT, "scripts", "gp", "resonance.gp")
labels = "|".join(label for label, _ in blocks)
subprocess.run(["gnuplot", "-c", gp, f"resonance.{EXT}", "resonance.csv", labels], cwd=OUT,
               check=True)
with open(os.path.join(OUT, "resonance.json.tmp"), "w") as f:
    json.dump(info, f, indent=2)
os.replace(os.path.join(OUT, "resonance.json.tmp"), os.path.join(OUT, "resonance.json"))
print(json.dumps(info, indent=2))
