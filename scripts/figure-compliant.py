#!/usr/bin/env python3
"""scripts/figure-compliant.py BIN OUTDIR — the compliant head's force histories (issue 27).

Two pictures, from `BIN run ... --output` traces (Python's standard library only; the gnuplot
script is the fixed file scripts/gp/compliant.gp, given only file names):

  force_vs_K.csv / force_vs_K.<ext>
      central impact on the infinite string with a support (beta = 1, canonical units:
      rho = T = 1, m = 2, so a = mu = 1), V0 = a, a Hertzian head (p = 1.5) with
      K = 1e1, 1e2, 1e3, 1e4 (four decades) and the rigid contact (`analytic`, exact): the
      contact force F(t); the compliant curves approach the rigid one as K grows.
  piano.csv / piano.<ext>
      the piano-like case (C4-like string: L = 0.62 m, T = 670 N, rho = 3.934 g / 0.62 m, the
      head at 0.12 L, m = 2.97 g, K = 4.5e9, p = 2.5, V = 3 m/s; no string stiffness or
      losses): F(t) over the first contact and the contacts after it, in ms and N.
  compliant.json
      per curve: the solver, t*, max force, max compression, the estimate, the wall time.

OUTDIR must not exist or be empty. PLOT_FORMAT=png|pdf|svg (png).
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

BIN, OUT = sys.argv[1], sys.argv[2]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXT = os.environ.get("PLOT_FORMAT", "png")
if EXT not in ("png", "pdf", "svg"):
    raise SystemExit(f"figure-compliant.py: PLOT_FORMAT must be png, pdf or svg, got '{EXT}'")
if os.path.exists(OUT) and os.listdir(OUT):
    raise SystemExit(f"figure-compliant.py: {OUT} exists and is not empty")
os.makedirs(OUT, exist_ok=True)

CENTRAL = ["--set", "impactor.angle_deg=0", "--set", "run.t_max=20"]
PIANO = ["--set", "string.density=0.0063451612903225806", "--set", "string.tension=670",
         "--set", "string.support_stiffness=0", "--set", "string.left_end=0",
         "--set", "string.right_end=0.62", "--set", "impactor.mass=0.00297",
         "--set", "impactor.position=0.0744", "--set", "impactor.speed=3",
         "--set", "impactor.angle_deg=0", "--set", "run.t_max=0.01",
         "--set", 'impactor.path="prescribed"',
         "--set", 'contact.law="hertz"', "--set", "contact.stiffness=4.5e9",
         "--set", "contact.exponent=2.5"]


def hertz(K, p=1.5):
    return ["--set", 'contact.law="hertz"', "--set", f"contact.stiffness={K:g}",
            "--set", f"contact.exponent={p:g}"]


def run(args, tol="1e-6"):
    """One `run --output` into a temporary directory: (record, trace rows)."""
    with tempfile.TemporaryDirectory(dir=OUT) as d:
        out = os.path.join(d, "run")
        p = subprocess.run([BIN, "run", *args, "--tol", tol, "--output", out, "--json"],
                           capture_output=True, text=True, timeout=600)
        if p.returncode != 0:
            raise SystemExit(f"figure-compliant.py: {' '.join(args)}: {p.stderr.strip()}")
        rec = json.loads(p.stdout)
        with open(os.path.join(out, "timeseries.csv")) as f:
            rows = list(csv.DictReader(f))
    return rec, rows


def summary(rec):
    c = rec["contact"]
    return {"solver": rec["solver"], "duration": c["duration"], "ended": c["ended"],
            "max_force": c.get("max_force"), "max_compression": c.get("max_compression"),
            "restitution": c["restitution"], "error_estimate": rec["accuracy"]["error_estimate"],
            "wall_seconds": rec["cost"]["wall_seconds"], "contacts": len(rec["contacts"])}


info = {}
curves = []
for K in (1e1, 1e2, 1e3, 1e4):
    rec, rows = run(CENTRAL + hertz(K) + ["--solver", "integral"])
    info[f"K={K:g}"] = summary(rec)
    curves.append((f"K = {K:g}", rows))
rec, rows = run(CENTRAL + ["--solver", "analytic"])
info["rigid"] = summary(rec)
curves.insert(0, ("rigid", rows))  # drawn first (thick), the heads over it
with open(os.path.join(OUT, "force_vs_K.csv"), "w", newline="") as f:
    w = csv.writer(f)
    for label, rows in curves:  # one block a curve, blank lines between (gnuplot's index)
        w.writerow([f"# {label}"])
        for r in rows:
            w.writerow([r["t"], r["contact_force"]])
        f.write("\n\n")

rec, rows = run(PIANO)
info["piano"] = summary(rec)
info["piano"]["contacts_list"] = rec["contacts"]
with open(os.path.join(OUT, "piano.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["# t_ms", "force_N"])
    for r in rows:
        w.writerow([1e3 * float(r["t"]), r["contact_force"]])
with open(os.path.join(OUT, "compliant.json.tmp"), "w") as f:
    json.dump(info, f, indent=2)

gp = os.path.join(ROOT, "scripts", "gp", "compliant.gp")
labels = "|".join(label for label, _ in curves)
for data, pic, kind in (("force_vs_K.csv", f"force_vs_K.{EXT}", "K"),
                        ("piano.csv", f"piano.{EXT}", "piano")):
    subprocess.run(["gnuplot", "-c", gp, pic, data, kind, labels], cwd=OUT, check=True)
os.replace(os.path.join(OUT, "compliant.json.tmp"), os.path.join(OUT, "compliant.json"))
print(json.dumps(info, indent=2))
