#!/usr/bin/env python3
"""scripts/compliant-table.py BIN [--tols 1e-4,1e-6,1e-8] — the compliant head's reference cases
(issue 27) × every solver × --tol: error, estimate, wall time, as one Markdown table on stdout.

Python's standard library only; every solve is `BIN run ... --json` under a timeout (a refused,
failed or timed-out solve is a row saying so). The references:
  h0-spring    infinite h = 0 string, central, p = 1, K = 0.5 (ζ = 0.25): the damped oscillator in
               closed form (t* = π/ω_d, u0'(t*) = v1 E, E = exp(−ζπ/√(1−ζ²)));
  h0-hertz     infinite h = 0, central, p = 1.5, K = 10: `analytic` (Odeint at 1e-13);
  h0-damped    infinite h = 0, central, p = 2.5, K = 50, α = 0.3: `analytic`;
  bounded      ends ±1 (h = 0), head at 0.3, p = 1.5, K = 50, first contact (the record's `contact`): `analytic` (the
               delay ODE with the ends' images);
  piano        the issue's C4-like case (SI units), first contact: `analytic`;
  default      the default scene (β = 1, φ0 = 45°) with K = 100, p = 1.5: no exact reduction;
               the reference is moc at --tol 1e-11 (cross-checked against integral);
  skew85       β = 1, φ0 = 85°, K = 100, p = 1.5: moc at --tol 1e-11.
The error is the largest of |Δt*|/t*, |Δu0'|/V0 and |Δl'|/V0 (the solvers' summary scales).
"""
import json
import math
import subprocess
import sys

BIN = sys.argv[1]
TOLS = [1e-4, 1e-6, 1e-8]
for a in sys.argv[2:]:
    if a.startswith("--tols"):
        TOLS = [float(x) for x in a.split("=", 1)[1].split(",")]
SOLVERS = ["moc", "spectral", "integral", "fd", "analytic"]
H = ['contact.law="hertz"']


def sets(*kv):
    out = []
    for k in kv:
        out += ["--set", k]
    return out


CANON0 = sets("string.support_stiffness=0", "impactor.angle_deg=0", "run.t_max=40")
CASES = {
    "h0-spring": CANON0 + sets(*H, "contact.stiffness=0.5", "contact.exponent=1"),
    "h0-hertz": CANON0 + sets(*H, "contact.stiffness=10", "contact.exponent=1.5"),
    "h0-damped": CANON0 + sets(*H, "contact.stiffness=50", "contact.exponent=2.5",
                               "contact.damping=0.3"),
    "bounded": sets("string.support_stiffness=0", "string.left_end=-1", "string.right_end=1",
                    "impactor.position=0.3", "impactor.angle_deg=0", "run.t_max=20", *H,
                    "contact.stiffness=50", "contact.exponent=1.5"),
    "bounded-guided": sets("string.support_stiffness=0", "string.left_end=-1",
                           "string.right_end=1", "impactor.position=0.3", "impactor.angle_deg=0",
                           'impactor.path="prescribed"', "run.t_max=20", *H,
                           "contact.stiffness=50", "contact.exponent=1.5"),
    "piano": sets("string.density=0.0063451612903225806", "string.tension=670",
                  "string.support_stiffness=0", "string.left_end=0", "string.right_end=0.62",
                  "impactor.mass=0.00297", "impactor.position=0.0744", "impactor.speed=3",
                  "impactor.angle_deg=0", 'impactor.path="prescribed"', "run.t_max=0.01", *H,
                  "contact.stiffness=4.5e9",
                  "contact.exponent=2.5"),
    "default": sets(*H, "contact.stiffness=100", "contact.exponent=1.5"),
    "skew85": sets("impactor.angle_deg=85", *H, "contact.stiffness=100", "contact.exponent=1.5"),
}
BOUNDED = {"bounded", "piano"}


def run(args, timeout=120):
    try:
        p = subprocess.run([BIN, "run", *args, "--json"], capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, f"timeout {timeout} s"
    if p.returncode != 0:
        err = [l for l in p.stderr.splitlines() if "error:" in l]
        return None, (err[0] if err else p.stderr.strip())[:90]
    return json.loads(p.stdout), ""


def state(rec):
    c = rec["contact"]
    return c["duration"], c["normal_velocity"], c["tangential_velocity"]


def reference(name):
    args = CASES[name]
    if name == "h0-spring":
        zeta = math.sqrt(0.5 * 2) / 4
        w0 = math.sqrt(0.5 / 2)
        wd = w0 * math.sqrt(1 - zeta * zeta)
        return (math.pi / wd, math.exp(-zeta * math.pi / math.sqrt(1 - zeta * zeta)), 0.0), \
            "closed form"
    if name in ("default", "skew85"):
        rec, err = run(args + ["--solver", "moc", "--tol", "1e-11"], 300)
        return state(rec), "moc --tol 1e-11 (estimate %.1e)" % rec["accuracy"]["error_estimate"]
    rec, err = run(args + ["--solver", "analytic"])
    return state(rec), "analytic (estimate %.1e)" % rec["accuracy"]["error_estimate"]


print("| case | reference | solver | --tol | t* | error | estimate | wall s | note |")
print("|---|---|---|---|---|---|---|---|---|")
for name, args in CASES.items():
    ref, how = reference(name)
    V0 = 3.0 if name == "piano" else 1.0
    for solver in SOLVERS:
        for tol in TOLS:
            rec, err = run(args + ["--solver", solver, "--tol", f"{tol:g}"])
            if rec is None:
                print(f"| {name} | {how} | {solver} | {tol:g} | — | — | — | — | {err} |")
                if "support" in err or "not modelled" in err:
                    break
                continue
            t, v, w = state(rec)
            e = max(abs(t - ref[0]) / ref[0], abs(v - ref[1]) / V0, abs(w - ref[2]) / V0)
            est = rec["accuracy"]["error_estimate"]
            flag = "" if e <= est + 1e-12 else "ERROR > ESTIMATE"
            met = "" if rec["accuracy"]["tolerance_met"] else "tol not met"
            print(f"| {name} | {how} | {solver} | {tol:g} | {t:.12g} | {e:.1e} | {est:.1e} | "
                  f"{rec['cost']['wall_seconds']:.3g} | {' '.join(x for x in (flag, met) if x)} |",
                  flush=True)
