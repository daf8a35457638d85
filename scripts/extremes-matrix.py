#!/usr/bin/env python3
# scripts/extremes-matrix.py BIN [SOLVER] — seed 000's matrix of issue 11, run from the
# repository root: beta in {1e-3, 1e-2, 1, 1e2, 1e4} x phi0 in {0, 45, 80, 85, 89, 89.9, 89.99}
# deg at V0 = a, each `run scenes/default.toml --solver SOLVER (default moc) --tol 1e-6 --json`
# with k = beta^2, run.t_max = 1e6, under a 60 s limit. Prints one table row a cell (docs/results):
# | beta | phi0 | t*, estimate, whole-process wall time | error of t* (relative) against the
# reference |, the reference being `analytic` (central impact) or `integral` at --tol 1e-8
# where it meets that (13 cells; computed first, ~1 min). An error over the estimate says
# **OVER**; an unmet tolerance **not met**; a failure its exit code and last line of stderr.
import json, subprocess, sys, time
BIN = sys.argv[1]
solver = sys.argv[2] if len(sys.argv) > 2 else "moc"
BETAS = ("1e-3", "1e-2", "1", "1e2", "1e4")
ANGLES = ("0", "45", "80", "85", "89", "89.9", "89.99")


def run(name, beta, phi, tol):
    cmd = [BIN, "run", "scenes/default.toml", "--solver", name, "--tol", tol, "--json",
           "--set", "string.support_stiffness=%r" % (float(beta) ** 2),
           "--set", "impactor.angle_deg=" + phi, "--set", "run.t_max=1e6"]
    t0 = time.monotonic()
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        return None, 60.0, "past 60 s"
    wall = time.monotonic() - t0
    if r.returncode != 0:
        last = r.stderr.strip().splitlines()[-1][:160] if r.stderr.strip() else ""
        return None, wall, "exit %d: %s" % (r.returncode, last)
    return json.loads(r.stdout), wall, ""


refs = {}
for beta, phi, name in ([(b, "0", "analytic") for b in BETAS] +
                        [("1e-2", "45", "integral")] +
                        [("1", p, "integral") for p in ("45", "80", "85")] +
                        [("1e2", p, "integral") for p in ("45", "80", "85", "89")]):
    j, _, _ = run(name, beta, phi, "1e-8")
    if j and j["accuracy"]["tolerance_met"]:
        refs[(beta, phi)] = (j["contact"]["duration"], j["accuracy"]["error_estimate"], name)

for beta in BETAS:
    for phi in ANGLES:
        j, wall, why = run(solver, beta, phi, "1e-6")
        if not j:
            print("| %s | %s | %s (%.2f s) | |" % (beta, phi, why, wall), flush=True)
            continue
        c, a = j["contact"], j["accuracy"]
        cell = "%.10g, %.0e, %.2f s%s" % (c["duration"], a["error_estimate"], wall,
                                          "" if a["tolerance_met"] else " **not met**")
        err = ""
        if (beta, phi) in refs:
            t, est, who = refs[(beta, phi)]
            e = abs(c["duration"] - t) / t
            err = "%.1e (%s%s)%s" % (e, who, "" if who == "analytic" else ", est. %.0e" % est,
                                     "" if e <= a["error_estimate"] else " **OVER**")
        print("| %s | %s | %s | %s |" % (beta, phi, cell, err), flush=True)
