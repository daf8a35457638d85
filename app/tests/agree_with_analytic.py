#!/usr/bin/env python3
"""app/tests/agree_with_analytic.py MINE.json ANALYTIC.json — exit 0 when two `run --json`
records of one scene agree within their estimates: the largest difference of the state at the
end (the contact's end, or t_max when it did not end: contact.state_at_t_max), each in its
summary scale (t: the time; u0', l': V0; the slide: V0 t; u0: V0 mu; core/numerics/levels.hpp,
summary_scales), is at most the sum of the two error estimates plus 1e-12 (the reference's
accuracy). Prints the two states and the comparison. Used by the tests plugins
(app/tests/plugins_test.sh) and package (cmake/package_test.sh) on h0-euler, a plugin."""
import json
import math
import sys


def end_state(record):
    c = record["contact"]
    if c.get("ended"):
        return {"time": c["duration"], **{k: c[k] for k in
                ("normal_velocity", "tangential_velocity", "slide", "deflection")}}
    return c["state_at_t_max"]


mine, exact = (json.load(open(p)) for p in sys.argv[1:3])
sc = exact["scene"]
a = math.sqrt(sc["string"]["tension"] / sc["string"]["density"])
mu = sc["impactor"]["mass"] / (2 * sc["string"]["density"] * a)
V0 = sc["impactor"]["speed"]
x, y = end_state(mine), end_state(exact)
t = max(y["time"], 1e-3 * mu)
scales = {"time": t, "normal_velocity": V0, "tangential_velocity": V0, "slide": V0 * t,
          "deflection": V0 * mu}
d = max(abs(x[k] - y[k]) / s for k, s in scales.items())
e1, e2 = mine["accuracy"]["error_estimate"], exact["accuracy"]["error_estimate"]
bound = e1 + e2 + 1e-12
for k in scales:
    print(f"      {k:20s} {mine['solver']} {x[k]: .12g}  {exact['solver']} {y[k]: .12g}")
print(f"      difference {d:.3g} <= bound {bound:.3g} (estimates {e1:.3g}, {e2:.3g}): "
      + ("agree" if d <= bound else "DISAGREE"))
sys.exit(0 if d <= bound else 1)
