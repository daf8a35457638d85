#!/usr/bin/env python3
"""app/tests/grid_agree_with_analytic.py MINE_DIR ANALYTIC_DIR — exit 0 when two `sweep --grid`
directories of one grid agree row by row within their estimates, as agree_with_analytic.py
compares two run records: the same grid points in the same order, the same `ended`, and at each
point the largest difference of the end state (normal_velocity, tangential_velocity: scale V0;
slide: V0 t; deflection: V0 mu; the duration, when the contact ended: t), t the duration or
run.t_max, at most the sum of the two error_estimate cells plus 1e-12. V0, mu and run.t_max
are the manifest's scene (sweep-manifest.json, args.scene; the grid keys must not change
them). Prints the worst row. Used by the tests plugins and package on h0-euler, a plugin."""
import csv
import json
import math
import os
import sys


def load(d):
    with open(os.path.join(d, "sweep.csv"), newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    head, body = rows[0], rows[1:]
    scene = json.load(open(os.path.join(d, "sweep-manifest.json")))["args"]["scene"]
    return head, [dict(zip(head, r)) for r in body], scene


mine_dir, exact_dir = sys.argv[1:3]
hm, mine, sc = load(mine_dir)
he, exact, _ = load(exact_dir)
assert hm == he, (hm, he)
assert len(mine) == len(exact) > 0, (len(mine), len(exact))
keys = hm[: hm.index("ended")]
a = math.sqrt(sc["string"]["tension"] / sc["string"]["density"])
mu = sc["impactor"]["mass"] / (2 * sc["string"]["density"] * a)
V0 = sc["impactor"]["speed"]
worst, worst_row, failed = -1.0, None, 0
for x, y in zip(mine, exact):
    assert [x[k] for k in keys] == [y[k] for k in keys], (x, y)
    assert x["ended"] == y["ended"], (x, y)
    t = float(y["duration"]) if y["ended"] == "1" else sc["run"]["t_max"]
    scales = {"normal_velocity": V0, "tangential_velocity": V0, "slide": V0 * t,
              "deflection": V0 * mu}
    if y["ended"] == "1":
        scales["duration"] = t
    d = max(abs(float(x[k]) - float(y[k])) / s for k, s in scales.items())
    bound = float(x["error_estimate"]) + float(y["error_estimate"]) + 1e-12
    failed += d > bound
    if d / bound > worst:
        worst, worst_row = d / bound, (x, d, bound)
x, d, bound = worst_row
print(f"      {len(mine)} points; worst at {', '.join(k + ' = ' + x[k] for k in keys)}: "
      f"difference {d:.3g} <= bound {bound:.3g}: " + ("agree" if not failed else
                                                    f"{failed} points DISAGREE"))
sys.exit(0 if not failed else 1)
