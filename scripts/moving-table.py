#!/usr/bin/env python3
"""scripts/moving-table.py BIN [--tol T] — the moving loads' error, estimate and time (issue 28).

Every solver that supports the scene (moc, integral, spectral, fd: whichever `BIN solvers`
says), at --tol T (default 1e-6), whole process timed, on the issue's grid: v/a = 0.2, 0.5, 0.9
with beta = 0.1, 1, 10 for
  force       a massless force P = 1 (canonical rho = T = 1; k = beta^2 so h = beta; t_max = 20),
              against analytic (Duhamel);
  mass        a rigid mass m = 2 with its weight P = 1, v1 = 0.5, held, t_max = 20 (mu = 1),
              against analytic (the central impact at beta gamma);
  oscillator  the same mass on a held linear spring K = 10, against moc at --tol 1e-10 (no exact
              reduction on a support);
the supersonic massless force at v/a = 1.5 and 3 (beta = 1) against analytic; and on fixed ends
-1 and 1 from x0 = -0.6, for 0.9 of the time to the right end (t_max = 1.44/v), at v/a = 0.2,
0.5, 0.9 with beta = 0 and 1:
  force (ends)  the massless force against analytic (the image sources);
  mass (ends)   the weighted held mass against analytic at beta = 0 (the image sources and the
                method of steps), against moc at --tol 1e-10 at beta = 1 (no exact reduction).
Prints a
Markdown table (error relative in the driver's scales: u0' per V0, u0 per V0 mu; the bound is
the estimate plus the reference's own: analytic 1e-12, moc's at 1e-10) and a summary line per
solver (rows, largest error/bound, slowest). Python's standard library only.
"""
import json
import subprocess
import sys
import time

BIN = sys.argv[1]
TOL = float(sys.argv[sys.argv.index("--tol") + 1]) if "--tol" in sys.argv else 1e-6
SOLVERS = ["moc", "integral", "spectral", "fd"]


def sets(kind, v, beta):
    ends = kind.endswith("(ends)")
    s = {"string.density": 1, "string.tension": 1, "string.support_stiffness": beta * beta,
         "impactor.normal_speed": 0.5, "impactor.tangential_speed": v,
         "impactor.path": '"prescribed"', "impactor.force": 1, "impactor.mass": 2,
         "run.t_max": 20, "contact.hold": "true"}
    if kind.startswith("force"):
        s.update({"impactor.mass": 0, "impactor.normal_speed": 0, "contact.hold": "false"})
    if ends:
        s.update({"string.left_end": -1, "string.right_end": 1, "impactor.position": -0.6,
                  "run.t_max": 0.9 * 1.6 / v})
    if kind == "oscillator":
        s.update({"contact.law": '"hertz"', "contact.stiffness": 10, "contact.exponent": 1})
    return s


SCENE = """[string]
density = 1
tension = 1
[impactor]
mass = 2
normal_speed = 0.5
tangential_speed = 0
[run]
t_max = 20
"""


def run(solver, s, tol):
    import os
    import tempfile
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(SCENE)
        path = f.name
    cmd = [BIN, "run", path, "--json", "--solver", solver]
    if tol:
        cmd += ["--tol", repr(tol)]
    for k, v in s.items():
        cmd += ["--set", f"{k}={v}"]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    os.unlink(path)
    if p.returncode != 0:
        return None, wall, p.stderr.strip().splitlines()[0] if p.stderr.strip() else f"exit {p.returncode}"
    return json.loads(p.stdout), wall, ""


def error(rec, ref, s):
    mu = 1.0 if s["impactor.mass"] else 1.0 / max(s["string.support_stiffness"] ** 0.5, 1e-300) if s["string.support_stiffness"] else 1.0
    V0 = max((s["impactor.normal_speed"] ** 2 + s["impactor.tangential_speed"] ** 2) ** 0.5,
             s["impactor.force"] / 2)
    a, b = rec["contact"], ref["contact"]
    st_a = a["state_at_t_max"] or a
    st_b = b["state_at_t_max"] or b
    return max(abs(st_a["normal_velocity"] - st_b["normal_velocity"]) / V0,
               abs(st_a["deflection"] - st_b["deflection"]) / (V0 * mu))


grid = [(k, v, b) for k in ("force", "mass", "oscillator") for v in (0.2, 0.5, 0.9)
        for b in (0.1, 1.0, 10.0)]
grid += [("force (supersonic)", v, 1.0) for v in (1.5, 3.0)]
grid += [(k, v, b) for k in ("force (ends)", "mass (ends)") for v in (0.2, 0.5, 0.9)
         for b in (0.0, 1.0)]
rows, summary = [], {}
print("| case | v/a | beta | solver | error | estimate | error/(estimate + reference's) | wall [s] |")
print("|---|---|---|---|---|---|---|---|")
for kind, v, beta in grid:
    s = sets(kind, v, beta)
    tight = kind == "oscillator" or (kind == "mass (ends)" and beta > 0)
    ref, _, why = (run("moc", s, 1e-10) if tight else run("analytic", s, None))
    ref_est = ref["accuracy"]["error_estimate"] if ref else 0
    if ref is None:
        print(f"| {kind} | {v:g} | {beta:g} | reference | {why} | | | |")
        continue
    for solver in SOLVERS:
        rec, wall, why = run(solver, s, TOL)
        if rec is None:
            if "does not support" in why or "not modelled" in why or "refused" in why:
                summary.setdefault(solver, {"rows": 0, "worst": 0.0, "slowest": 0.0, "refused": 0})
                summary[solver]["refused"] += 1
            continue
        err, est = error(rec, ref, s), rec["accuracy"]["error_estimate"]
        r = summary.setdefault(solver, {"rows": 0, "worst": 0.0, "slowest": 0.0, "refused": 0})
        r["rows"] += 1
        bound = est + ref_est  # the reference's own estimate (analytic: 1e-12)
        r["worst"] = max(r["worst"], err / bound)
        r["slowest"] = max(r["slowest"], wall)
        print(f"| {kind} | {v:g} | {beta:g} | {solver} | {err:.2e} | {est:.2e} | "
              f"{err / bound:.2f} | {wall:.2f} |")
print()
for solver, r in summary.items():
    print(f"{solver}: {r['rows']} rows answered, {r['refused']} refused; largest "
          f"error/(estimate + the reference's) {r['worst']:.2f}; slowest {r['slowest']:.2f} s")
