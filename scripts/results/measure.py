#!/usr/bin/python3
"""scripts/results/measure.py BIN OUT.json STEP [--quick] [ARGS...] — the measurements of
scripts/results.sh that are runs of the CLI (`stringimpact run|critical ... --json`), each
written as one JSON document OUT.json for scripts/results/pages.py.

Steps:
  default            the default scene: moc and integral at --tol 1e-8 (repeated, median solve
                     time), fresh processes of `run --solver moc --tol 1e-9|1e-12 --json`
                     (cost.wall_seconds and the whole process's wall time), moc's raw levels
                     (--resolution 32 ... 256) against integral at --tol 1e-11, and what
                     `--solver auto` takes at --tol 1e-11 and 1e-12
  central            central impact against the Laplace oracle: moc --tol 1e-9 and analytic at
                     beta = 100, 1, 0.1, 0.01
  extremes           seed 000's matrix of issue 11 (scripts/extremes-matrix.py's cells and
                     references): beta x phi0, moc, spectral and integral at --tol 1e-6, the
                     whole process timed, a 30 s limit a run; --quick: moc only, references
                     from analytic only
  skew BETA          moc --tol 1e-6 on the skew grid of scripts/figure-skew.sh at one more beta
                     (support_stiffness = beta^2, V0 = a, t_max = 1e6)
  confirm SKEW.csv   the two departures at beta = 100 re-solved by integral (and moc) at
                     --tol 1e-8: the angle of the lowest phi* - phi0 and of the lowest K
  bounded            seed 001: tau3 and K = u0'/V at beta = 0.5, 1, 2, 5, 10 (analytic, moc
                     --tol 1e-9, spectral --tol 1e-7), and `critical --json` with analytic
                     (--tol 1e-12) and moc (--tol 1e-9) over mass (0, 56]

Every solve is a subprocess with its arguments as a list (no shell); a run that fails, is refused
or times out is recorded with its status and message, never a crash. Progress on stderr.
Debian's python (/usr/bin/python3), standard library only. Run from the repository root.
"""
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import time

BIN, OUT, STEP = sys.argv[1], sys.argv[2], sys.argv[3]
REST = [a for a in sys.argv[4:] if a != "--quick"]
QUICK = "--quick" in sys.argv[4:]
T0 = time.monotonic()
DEFAULT = "scenes/default.toml"
BOUNDED = "scenes/bounded_canonical.toml"


def log(msg):
    print(f"measure.py {STEP}: [{time.monotonic() - T0:6.1f} s] {msg}", file=sys.stderr, flush=True)


def cli(args, timeout=60.0):
    """One `BIN ARGS...`: dict(status, record|None, message, process_seconds)."""
    t0 = time.monotonic()
    try:
        p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"status": "timeout", "record": None, "process_seconds": time.monotonic() - t0,
                "message": f"still running after {timeout:g} s, stopped"}
    wall = time.monotonic() - t0
    lines = [l for l in p.stderr.splitlines() if l.strip()]
    err = [l for l in lines if l.startswith("stringimpact: error: ")]
    msg = err[0][len("stringimpact: error: "):] if err else (lines[-1] if lines else "")
    if p.returncode != 0:
        return {"status": f"exit {p.returncode}", "record": None, "process_seconds": wall,
                "message": msg[:400]}
    return {"status": "ok", "record": json.loads(p.stdout), "process_seconds": wall,
            "message": "", "stderr": "\n".join(lines[:5])}


def run(scene_args, solver, tol, timeout=60.0, extra=()):
    return cli(["run", *scene_args, "--solver", solver, "--tol", tol, *extra, "--json"], timeout)


def summary(rec):
    """The numbers of a record the pages use (the names of the JSON record, flattened)."""
    c, a, d = rec["contact"], rec["accuracy"], rec.get("dimensionless", {})
    g = rec.get("diagnostics", {})
    return {
        "solver": rec["solver"], "solver_choice": rec.get("solver_choice"),
        "duration": c["duration"], "tau_star": d.get("tau_star"), "z_star": d.get("z_star"),
        "restitution": c["restitution"], "reflection_angle_deg": c["reflection_angle_deg"],
        "normal_velocity": c["normal_velocity"], "tangential_velocity": c["tangential_velocity"],
        "slide": c["slide"], "deflection": c["deflection"], "ended": c["ended"],
        "error_estimate": a["error_estimate"], "tolerance_met": a["tolerance_met"],
        "requested_tol": a.get("requested_tol"), "method": a.get("method"),
        "wall_seconds": rec["cost"]["wall_seconds"], "resolution": rec["cost"].get("resolution"),
        "levels": rec["cost"].get("levels"), "work": rec["cost"].get("work"),
        "energy_drift": g.get("energy_drift"), "wave_momentum_drift": g.get("wave_momentum_drift"),
        "contacts": [{k: x.get(k) for k in ("start", "end", "ended", "normal_velocity",
                                             "error_estimate")} for x in rec.get("contacts", [])],
    }


def result(r):
    """A cli() result without the whole record: status, message, process time, summary."""
    out = {"status": r["status"], "message": r["message"], "process_seconds": r["process_seconds"]}
    if r["record"] is not None:
        out.update(summary(r["record"]))
    return out


def spread(xs):
    xs = sorted(xs)
    return {"median": statistics.median(xs), "min": xs[0], "max": xs[-1], "n": len(xs)}


def step_default():
    reps = 3 if QUICK else 7
    fresh = 5 if QUICK else 21
    out = {"repeats": reps, "fresh_runs": fresh, "scene": DEFAULT}
    for solver in ("moc", "integral"):
        rs = [run([DEFAULT], solver, "1e-8") for _ in range(reps)]
        bad = [r for r in rs if r["status"] != "ok"]
        if bad:
            raise SystemExit(f"measure.py default: {solver} --tol 1e-8: {bad[0]['status']}: "
                             f"{bad[0]['message']}")
        s = result(rs[-1])
        s["wall"] = spread([r["record"]["cost"]["wall_seconds"] for r in rs])
        out[f"{solver}_1e-8"] = s
        log(f"{solver} --tol 1e-8: tau* {s['duration']!r}, median solve {s['wall']['median']:.3g} s")
    for tol in ("1e-9", "1e-12"):
        rs = [run([DEFAULT], "moc", tol) for _ in range(fresh)]
        ok = [r for r in rs if r["status"] == "ok"]
        if not ok:
            raise SystemExit(f"measure.py default: moc --tol {tol}: {rs[0]['message']}")
        s = result(ok[-1])
        s["wall"] = spread([r["record"]["cost"]["wall_seconds"] for r in ok])
        s["process"] = spread([r["process_seconds"] for r in ok])
        out[f"moc_fresh_{tol}"] = s
        log(f"moc --tol {tol} x {fresh} fresh processes: median solve {s['wall']['median']:.3g} s")
    # moc's raw levels (one level at --resolution N steps per mu, not extrapolated) against
    # integral at --tol 1e-11: the error's expansion c2/N^2 + c3/N^3 + c4/N^4 (pages.py fits it)
    ref = run([DEFAULT], "integral", "1e-11")
    if ref["status"] != "ok":
        raise SystemExit(f"measure.py default: integral --tol 1e-11: {ref['message']}")
    out["levels_reference"] = result(ref)
    out["levels"] = []
    for n in (32, 64, 128, 256):
        r = cli(["run", DEFAULT, "--solver", "moc", "--resolution", str(n), "--json"])
        if r["status"] != "ok":
            raise SystemExit(f"measure.py default: moc --resolution {n}: {r['message']}")
        out["levels"].append({"resolution": n, **result(r)})
    log("moc --resolution 32 ... 256 and integral --tol 1e-11")
    for tol in ("1e-11", "1e-12"):
        out[f"auto_{tol}"] = result(cli(["run", DEFAULT, "--tol", tol, "--json"]))
        log(f"auto --tol {tol}: {out[f'auto_{tol}'].get('solver')}")
    return out


def central_scene(beta):
    return [DEFAULT, "--set", "impactor.angle_deg=0",
            "--set", f"string.support_stiffness={float(beta) ** 2!r}", "--set", "run.t_max=1e4"]


def step_central():
    rows = []
    for beta in ("100", "1", "0.1", "0.01"):
        m = run(central_scene(beta), "moc", "1e-9")
        x = run(central_scene(beta), "analytic", "1e-12")
        rows.append({"beta": float(beta), "moc": result(m), "oracle": result(x)})
        log(f"beta = {beta}: moc {m['status']}, analytic {x['status']}")
    return {"rows": rows, "moc_tol": 1e-9}


BETAS = ("1e-3", "1e-2", "1", "1e2", "1e4")
ANGLES = ("0", "45", "80", "85", "89", "89.9", "89.99")


def extremes_scene(beta, phi):
    return [DEFAULT, "--set", "string.support_stiffness=%r" % (float(beta) ** 2),
            "--set", "impactor.angle_deg=" + phi, "--set", "run.t_max=1e6"]


def step_extremes():
    limit = 30.0
    refs = {}
    plan = [(b, "0", "analytic") for b in BETAS]
    if not QUICK:
        plan += ([("1e-2", "45", "integral")] + [("1", p, "integral") for p in ("45", "80", "85", "89")]
                 + [("1e2", p, "integral") for p in ("45", "80", "85", "89")])
    for beta, phi, name in plan:
        r = run(extremes_scene(beta, phi), name, "1e-8", timeout=limit)
        ok = r["status"] == "ok" and r["record"]["accuracy"]["tolerance_met"]
        log(f"reference beta = {beta}, phi0 = {phi}: {name} --tol 1e-8 {r['status']}"
            + ("" if ok else " (not used)"))
        if ok:
            refs[(beta, phi)] = {"solver": name, **result(r)}
    solvers = ("moc",) if QUICK else ("moc", "spectral", "integral")
    cells = []
    for beta in BETAS:
        for phi in ANGLES:
            cell = {"beta": beta, "phi0": phi, "reference": refs.get((beta, phi))}
            for s in solvers:
                cell[s] = result(run(extremes_scene(beta, phi), s, "1e-6", timeout=limit))
            log(f"beta = {beta}, phi0 = {phi}: " + ", ".join(f"{s} {cell[s]['status']}" for s in solvers))
            cells.append(cell)
    # The supersonic cell: (v1, v2) = (2a, 0.999999a) at beta = 1 (a scene file: the default
    # scene's velocity is given as speed and angle, this one as components).
    scene = os.path.join(os.path.dirname(os.path.abspath(OUT)), "supersonic.toml")
    with open(scene, "w", encoding="utf-8") as f:
        f.write("# scripts/results/measure.py: extremes, (v1, v2) = (2a, 0.999999a), beta = 1\n"
                "[string]\ndensity = 1.0\ntension = 1.0\nsupport_stiffness = 1.0\n"
                "[impactor]\nmass = 2.0\nnormal_speed = 2.0\ntangential_speed = 0.999999\n"
                "[run]\nt_max = 1e6\n")
    cell = {"beta": "1", "phi0": "v1 = 2a, v2 = 0.999999a", "reference": None}
    for s in solvers:
        cell[s] = result(run([scene], s, "1e-6", timeout=limit))
    log("beta = 1, (v1, v2) = (2a, 0.999999a): " + ", ".join(f"{s} {cell[s]['status']}" for s in solvers))
    cells.append(cell)
    return {"cells": cells, "solvers": list(solvers), "tol": 1e-6, "limit_seconds": limit,
            "betas": list(BETAS), "angles": list(ANGLES)}


def skew_angles():
    if QUICK:
        return ["0", "15", "30", "45", "60", "75"]
    return [str(d) for d in range(90)] + ["89.5", "89.9", "89.99"]


def step_skew():
    beta = REST[0]
    float(beta)  # a number, or ValueError
    rows = []
    for phi in skew_angles():
        r = run(extremes_scene(beta, phi), "moc", "1e-6", timeout=30)
        rows.append({"beta": float(beta), "phi0_deg": float(phi), **result(r)})
    bad = [r for r in rows if r["status"] != "ok"]
    log(f"beta = {beta}: {len(rows)} runs, {len(bad)} without a result")
    return {"beta": float(beta), "tol": 1e-6, "rows": rows}


def read_skew(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: float(v) for k, v in r.items()} for r in rows]


def step_confirm():
    rows = [r for r in read_skew(REST[0]) if r["beta"] == 100 and math.isfinite(r["K"])]
    if not rows:
        raise SystemExit("measure.py confirm: no beta = 100 rows in " + REST[0])
    dip = min(rows, key=lambda r: r["phi_star_deg"] - r["phi0_deg"])
    kmin = min(rows, key=lambda r: r["K"])
    tol = "1e-7" if QUICK else "1e-8"
    out = {"tol": float(tol), "points": []}
    for what, r in (("phi_star_dip", dip), ("K_min", kmin)):
        phi = repr(r["phi0_deg"])
        pt = {"what": what, "phi0_deg": r["phi0_deg"], "beta": 100.0}
        for s in ("integral", "moc"):
            pt[s] = result(run(extremes_scene("100", phi), s, tol, timeout=60))
            log(f"{what} at phi0 = {phi}: {s} --tol {tol} {pt[s]['status']}")
        out["points"].append(pt)
    return out


def step_bounded():
    out = {"tau3": [], "critical": {}}
    for beta in (0.5, 1.0, 2.0, 5.0, 10.0):
        scene = [BOUNDED, "--set", f"impactor.mass={2 * beta!r}"]
        row = {"beta": beta}
        for s, tol in (("analytic", "1e-12"), ("moc", "1e-9"), ("spectral", "1e-7")):
            row[s] = result(run(scene, s, tol, extra=("--set", "run.t_max=20")))
        log(f"beta = {beta}: " + ", ".join(f"{s} {row[s]['status']}" for s in ("analytic", "moc", "spectral")))
        out["tau3"].append(row)
    for s, tol in (("analytic", "1e-12"), ("moc", "1e-9")):
        r = cli(["critical", BOUNDED, "--vary", "impactor.mass", "--from", "0", "--to", "56",
                 "--solver", s, "--tol", tol, "--json"], timeout=300)
        out["critical"][s] = {"status": r["status"], "message": r["message"], "tol": float(tol),
                              "process_seconds": r["process_seconds"], "jumps": r["record"]}
        log(f"critical with {s} --tol {tol}: {r['status']}, {len(r['record'] or [])} jumps, "
            f"{r['process_seconds']:.2f} s")
    return out


STEPS = {"default": step_default, "central": step_central, "extremes": step_extremes,
         "skew": step_skew, "confirm": step_confirm, "bounded": step_bounded}

if __name__ == "__main__":
    if STEP not in STEPS:
        raise SystemExit(f"measure.py: unknown step '{STEP}' (one of {', '.join(STEPS)})")
    doc = STEPS[STEP]()
    doc["quick"] = QUICK
    doc["seconds"] = time.monotonic() - T0
    with open(OUT + ".tmp", "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=1, allow_nan=False, default=lambda x: None)
    os.replace(OUT + ".tmp", OUT)
    log(f"wrote {OUT}")
