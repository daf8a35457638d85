#!/usr/bin/env python3
"""scripts/figures.py BIN WORK [--quick] — the runs and CSVs behind scripts/figures.sh (issue 12).

Python's standard library only (json, csv, subprocess). Every solve is `BIN run ... --json` under
a timeout; a timed-out, refused or failed point is a row with its status, never a crash. The
gnuplot scripts (scripts/gp/*.gp, fixed text) are run by figures.sh in WORK on the CSVs written
here by fixed names; nothing here writes gnuplot code.

Errors are in the solvers' relative scales (validation/conformance/conformance.hpp, core/numerics/levels.hpp
relative_error): the largest of |dt*|/max(t*, 1e-3 mu), |du0'|/V0, |dl'|/V0, |dslide|/(V0 t*),
|du0|/(V0 mu), against a reference end state.
"""
import csv
import json
import math
import os
import subprocess
import sys
import textwrap
import time

BIN, WORK = sys.argv[1], sys.argv[2]
QUICK = "--quick" in sys.argv[3:]
PLOT_ONLY = "--plot-only" in sys.argv[3:]  # redraw from WORK's CSVs and figures.json
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TIMEOUT = float(os.environ.get("FIGURES_TIMEOUT", "20"))
EXT = os.environ.get("PLOT_FORMAT", "png")  # the pictures' format (figures.sh checks it)
if EXT not in ("png", "pdf", "svg"):
    raise SystemExit(f"figures.py: PLOT_FORMAT must be png, pdf or svg, got '{EXT}'")
TOLS = [1e-3, 1e-4, 1e-5, 1e-6] if QUICK else [10.0 ** -k for k in range(3, 13)]
T0 = time.time()


def log(msg):
    print(f"figures.py: [{time.time() - T0:6.1f} s] {msg}", file=sys.stderr, flush=True)


def run(args, timeout=TIMEOUT):
    """One `BIN run ... --json`: (status, record or None, message)."""
    try:
        p = subprocess.run([BIN, "run", *args, "--json"], capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", None, f"still running after {timeout:g} s, stopped"
    err = [l for l in p.stderr.splitlines() if l.startswith("stringimpact: error: ")]
    msg = err[0][len("stringimpact: error: "):] if err else p.stderr.strip().replace("\n", " ")
    if p.returncode != 0:
        return ("refused" if "refused" in msg else f"exit_{p.returncode}"), None, msg[:300]
    return "ok", json.loads(p.stdout), ""


def solvers_info():
    p = subprocess.run([BIN, "solvers", "--json"], capture_output=True, text=True, check=True)
    return {s["name"]: s for s in json.loads(p.stdout)}


def supported(scene_args):
    p = subprocess.run([BIN, "solvers", *scene_args, "--json"], capture_output=True, text=True,
                       check=True)
    return [s["name"] for s in json.loads(p.stdout) if s["supports"]]


def end_vector(rec):
    c = rec["contact"]
    return [c["duration"], c["normal_velocity"], c["tangential_velocity"], c["slide"],
            c["deflection"]]


def scales(rec):
    sc = rec["scene"]
    rho, T, m = sc["string"]["density"], sc["string"]["tension"], sc["impactor"]["mass"]
    mu = m / (2 * rho * math.sqrt(T / rho))
    return mu, sc["impactor"]["speed"]


def rel_error(rec, ref):
    """The relative error of rec's end state against ref's (core/numerics/levels.hpp's scales)."""
    mu, V0 = scales(ref)
    a, b = end_vector(rec), end_vector(ref)
    ts = max(b[0], mu * 1e-3)
    sc = [ts, V0, V0, V0 * ts, V0 * mu]
    return max(abs(x - y) / s for x, y, s in zip(a, b, sc))


def num(x):
    return repr(float(x)) if x is not None and math.isfinite(x) else "NaN"


def write_csv(name, comments, header, rows):
    with open(os.path.join(WORK, name), "w", newline="", encoding="utf-8") as f:
        for c in comments:
            f.write("# " + c + "\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


# ---- the scenes ---------------------------------------------------------------------------------
DEFAULT = ["scenes/default.toml"]
CENTRAL = ["scenes/default.toml", "--set", "impactor.angle_deg=0",
           "--set", "string.support_stiffness=0.0001", "--set", "run.t_max=400"]  # beta = 0.01
BOUNDED = ["scenes/bounded_canonical.toml", "--set", "run.t_max=5.5"]  # beta = 1, two contacts
CENTRAL1 = ["scenes/central_beta1.toml", "--set", "run.t_max=20"]  # beta = 1
INFO = solvers_info()
ORDER = ["moc", "integral", "spectral", "analytic", "fd"]
ORDER += [n for n in INFO if n not in ORDER]


def sweep_tols(scene_args, solver):
    """The solver at every tolerance, loosest first. A timeout stops the sweep (a tighter tol
    costs more); so does an answer identical to the previous one that misses its tolerance
    (the solver has reached its limit: it would only repeat it)."""
    rows, prev = [], None
    for i, tol in enumerate(TOLS):
        status, rec, msg = run([*scene_args, "--solver", solver, "--tol", repr(tol)])
        rows.append((tol, status, rec, msg))
        log(f"{solver:9s} --tol {tol:.0e}: {status}" +
            (f", {rec['cost']['wall_seconds']:.3g} s" if rec else f" ({msg[:90]})"))
        if status == "timeout":
            for t in TOLS[i + 1:]:
                rows.append((t, "not_run", None, f"--tol {tol:g} timed out ({TIMEOUT:g} s)"))
            break
        if rec and prev and end_vector(rec) == end_vector(prev) and \
                rec["accuracy"]["tolerance_met"] is False:
            for t in TOLS[i + 1:]:
                rows.append((t, "not_run", None,
                             f"--tol {tol:g} gave the same answer as the previous tol, "
                             "tolerance not met: the solver's limit"))
            break
        if rec:
            prev = rec
    return rows


def work_precision(tag, title, scene_args, exact):
    names = [n for n in ORDER if n in supported(scene_args)]
    log(f"work-precision {tag}: {title}; solvers {', '.join(names)}")
    results = {n: sweep_tols(scene_args, n) for n in names}
    if exact:
        refrec = next(r for t, s, r, m in results["analytic"][::-1] if r)
        ref_note = ("reference: the exact solver analytic (" +
                    refrec["accuracy"]["method"] + ", estimate " +
                    f"{refrec['accuracy']['error_estimate']:.1e}); analytic's own rows are the "
                    "reference itself (error 0, not drawn)")
    else:
        # The tightest agreeing answer of two independent solvers: of every pair of points of
        # two different solvers whose difference is within the sum of their estimates, the one
        # whose larger estimate is smallest; the reference is its point of smaller estimate.
        pts = [(n, t, r) for n in names for t, s, r, m in results[n] if r]
        best = None
        for i, (n1, t1, r1) in enumerate(pts):
            for n2, t2, r2 in pts[i + 1:]:
                if n1 == n2:
                    continue
                e1, e2 = r1["accuracy"]["error_estimate"], r2["accuracy"]["error_estimate"]
                if rel_error(r1, r2) <= e1 + e2 and (best is None or max(e1, e2) < best[0]):
                    best = (max(e1, e2), (n1, t1, r1), (n2, t2, r2))
        if best is None:
            raise SystemExit(f"figures.py: {tag}: no two solvers agree within their estimates")
        (na, ta, ra), (nb, tb, rb) = sorted(best[1:], key=lambda p: p[2]["accuracy"]["error_estimate"])
        refrec = ra
        ref_note = (f"reference: {na} --tol {ta:g} (estimate {ra['accuracy']['error_estimate']:.1e}),"
                    f" the tightest agreeing answer of two independent solvers: {nb} --tol {tb:g}"
                    f" (estimate {rb['accuracy']['error_estimate']:.1e}) differs from it by "
                    f"{rel_error(rb, ra):.1e} <= the sum of the estimates; the reference row "
                    "itself has error 0 (not drawn)")
    rows = []
    for n in names:
        for tol, status, rec, msg in results[n]:
            if rec:
                err = 0.0 if (exact and n == "analytic") or rec is refrec else rel_error(rec, refrec)
                rows.append([n, tol, status, num(rec["cost"]["wall_seconds"]), num(err),
                             num(rec["accuracy"]["error_estimate"]), rec["cost"]["resolution"],
                             rec["accuracy"]["tolerance_met"], ""])
            else:
                rows.append([n, tol, status, "NaN", "NaN", "NaN", "", "", msg])
    write_csv(f"wp-{tag}.csv", [
        f"work-precision, {title}: `stringimpact run {' '.join(scene_args)} --solver S --tol TOL"
        f" --json` under a {TIMEOUT:g} s timeout",
        ref_note,
        "wall_seconds = cost.wall_seconds; error = relative error of (t*, u0', l', slide, u0) in "
        "the solvers' scales (validation/conformance/conformance.hpp); estimate = accuracy.error_estimate",
        "status: ok | timeout | refused | exit_N (the solver failed) | not_run (see reason)"],
        ["solver", "tol", "status", "wall_seconds", "error", "estimate", "resolution",
         "tolerance_met", "reason"], rows)
    return names


def convergence(tag, title, scene_args, ref_args):
    """Error against --resolution N, N doubling from half the --tol 1e-3 resolution."""
    status, refrec, msg = run([*ref_args, "--solver", "analytic", "--tol", "1e-12"])
    if status != "ok":
        raise SystemExit(f"figures.py: {tag}: the analytic reference failed: {msg}")
    names = [n for n in ORDER if n in supported(scene_args) and INFO[n]["order"] is not None]
    log(f"convergence {tag}: {title}; solvers {', '.join(names)}")
    rows = []
    steps = 4 if QUICK else 7
    for n in names:
        st, base, msg = run([*scene_args, "--solver", n, "--tol", "1e-3"])
        if st != "ok":
            rows.append([n, "", st, "NaN", "NaN", "NaN", "NaN", msg])
            continue
        N0 = max(1, base["cost"]["resolution"] // 2)
        pts = []
        for k in range(steps):
            N = N0 << k
            st, rec, msg = run([*scene_args, "--solver", n, "--resolution", str(N)])
            log(f"{n:9s} --resolution {N}: {st}" + (f", {rec['cost']['wall_seconds']:.3g} s" if rec else ""))
            if not rec:
                rows.append([n, N, st, "NaN", "NaN", "NaN", "NaN", msg])
                break
            pts.append([n, N, st, rec["cost"]["wall_seconds"], rel_error(rec, refrec),
                        rec["accuracy"]["error_estimate"]])
            if rec["cost"]["wall_seconds"] > TIMEOUT / 4:
                break  # the next doubling would run past the timeout
        # The declared order as a line N^-p through the second point (the first may be
        # before the asymptotic range).
        p = INFO[n]["order"]
        if pts:
            a = pts[min(1, len(pts) - 1)]
            for q in pts:
                line = 0.25 * a[4] * (q[1] / a[1]) ** (-p) if a[4] > 0 else math.nan
                rows.append([*q[:3], num(q[3]), num(q[4]), num(q[5]), num(line), ""])
    write_csv(f"conv-{tag}.csv", [
        f"convergence, {title}: `stringimpact run {' '.join(scene_args)} --solver S "
        "--resolution N --json`; N in each solver's unit (solvers --json resolution_unit):",
        "; ".join(f"{n}: {INFO[n]['resolution_unit']}, declared order {INFO[n]['order']:g}"
                  for n in names),
        "reference: analytic --tol 1e-12; error in the solvers' relative scales; estimate = "
        "accuracy.error_estimate at that resolution; order_line = the declared order, "
        "error(N1) (N/N1)^-p / 4 with N1 the solver's second point (a quarter below it, to be seen)"],
        ["solver", "resolution", "status", "wall_seconds", "error", "estimate", "order_line",
         "reason"], rows)
    return names, [INFO[n]["order"] for n in names]


class Trace:
    """The point's trace from `run --output`'s timeseries.csv (t,u0,u0_dot,l,l_dot,contact_force,
    ...), continued by free flight after its last row (the run stops at the contact's end on an
    infinite string)."""

    def __init__(self, path, x0):
        with open(path) as f:
            self.rows = [list(map(float, r)) for r in list(csv.reader(f))[1:]]
        self.x0 = x0

    def at(self, t):
        """(x, u0, in contact) of the point at t."""
        ts = self.rows
        if t <= ts[-1][0]:
            for i in range(1, len(ts)):
                if ts[i][0] >= t:
                    r0, r1 = ts[i - 1], ts[i]
                    w = (t - r0[0]) / (r1[0] - r0[0]) if r1[0] > r0[0] else 0
                    return (self.x0 + r0[3] + w * (r1[3] - r0[3]), r0[1] + w * (r1[1] - r0[1]),
                            r1[5] > 0 or r0[5] > 0)
        r = ts[-1]
        return self.x0 + r[3] + r[4] * (t - r[0]), r[1] + r[2] * (t - r[0]), False

    def path(self, t_end):
        """(t, x, in contact) at every row, then 20 points of free flight to t_end."""
        ts = self.rows
        out = [(r[0], self.x0 + r[3], r[5] > 0) for r in ts]
        if ts[-1][0] < t_end:
            out += [(t, self.at(t)[0], False)
                    for t in (ts[-1][0] + (t_end - ts[-1][0]) * q / 20 for q in range(1, 21))]
        return out


def run_with_snapshots(tag, scene_args, times, npts, solver):
    """`run --output WORK/run-TAG` with the snapshot times: the record and the snapshots' (x, u)."""
    outdir = os.path.join(WORK, f"run-{tag}")
    args = [BIN, "run", *scene_args, "--solver", solver, "--tol", "1e-6", "--output", outdir,
            "--set", "output.snapshot_times=[" + ",".join(repr(t) for t in times) + "]",
            "--set", f"output.snapshot_points={npts}", "--json"]
    p = subprocess.run(args, capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        raise SystemExit(f"figures.py: impact {tag}: {p.stderr.strip()}")
    snaps = []
    for k in range(len(times)):
        with open(os.path.join(outdir, f"snapshot_{k}.csv")) as f:
            lines = f.read().splitlines()
        snaps.append([tuple(map(float, l.split(","))) for l in lines[2:]])  # after "# t", "x,u"
    return json.loads(p.stdout), snaps, os.path.join(outdir, "timeseries.csv")


def write_snapshots(tag, solver, times, snaps, trace):
    """The string at a few times (blocks of x,u) and the point at each (t,x,u0,in_contact)."""
    with open(os.path.join(WORK, f"impact-{tag}-snapshots.csv"), "w") as f:
        f.write(f"# u(x, t) at {len(times)} times ({solver} --tol 1e-6, snapshots of `run "
                "--output`), one block a time, blocks separated by two blank lines\n")
        for j, (t, snap) in enumerate(zip(times, snaps)):
            f.write(("" if j == 0 else "\n\n") + f"# t = {t!r}; x,u\n")
            for x, u in snap:
                f.write(f"{x!r},{u!r}\n")
    with open(os.path.join(WORK, f"impact-{tag}-points.csv"), "w") as f:
        f.write("# the point at those times: t,x,u0,in_contact (0: free flight)\n")
        for t in times:
            x, u, c = trace.at(t)
            f.write(f"{t!r},{x!r},{u!r},{int(c)}\n")


def write_spacetime(tag, times, snaps, xmin, xmax, nx=301):
    """The space-time map on a regular grid, linear in x between each snapshot's points; u = 0
    outside the snapshot's range, the light cone (the string at rest ahead of the fronts)."""
    with open(os.path.join(WORK, f"impact-{tag}-spacetime.csv"), "w") as f:
        f.write(f"# u(x, t) on a {nx} x {len(times)} grid, linear in x between the points of "
                "each snapshot, 0 outside the light cone |x - x0| > a t; x,t,u\n")
        for t, s in zip(times, snaps):
            j = 0
            for i in range(nx):
                x = xmin + (xmax - xmin) * i / (nx - 1)
                if x < s[0][0] or x > s[-1][0]:
                    u = 0.0
                else:
                    while j + 1 < len(s) - 1 and s[j + 1][0] < x:
                        j += 1
                    (xa, ua), (xb, ub) = s[j], s[j + 1]
                    u = ua + (ub - ua) * (x - xa) / (xb - xa) if xb > xa else ua
                f.write(f"{x!r},{t!r},{u!r}\n")
            f.write("\n")


def write_path(tag, trace, t_end):
    """Index 0: the point's path t,x; index 1: its contacts, a blank line between them."""
    rows = trace.path(t_end)
    with open(os.path.join(WORK, f"impact-{tag}-path.csv"), "w") as f:
        f.write("# index 0: the point's path t,x (the trace of `run --output`, then free flight "
                "to the last time); index 1: its contacts (force > 0), a blank line between\n")
        for t, x, c in rows:
            f.write(f"{t!r},{x!r}\n")
        f.write("\n\n")
        was = False
        for t, x, c in rows:
            if c:
                f.write(f"{t!r},{x!r}\n")
            elif was:
                f.write("\n")
            was = c


def write_fronts(tag, x0, a, left, right, t_end):
    """The fronts x = x0 +- a t from the impact, reflected at fixed ends, as x,t polylines."""
    with open(os.path.join(WORK, f"impact-{tag}-fronts.csv"), "w") as f:
        f.write("# the wave fronts from the impact, x = x0 +- a t, reflected at fixed ends; x,t\n")
        for d in (1, -1):
            x, t, pts = x0, 0.0, [(x0, 0.0)]
            while t < t_end:
                end = right if d > 0 else left
                dt = abs(end - x) / a if end is not None else math.inf
                if t + dt >= t_end:
                    pts.append((x + d * a * (t_end - t), t_end))
                    break
                t, x, d = t + dt, end, -d
                pts.append((x, t))
            for x, t in pts:
                f.write(f"{x!r},{t!r}\n")
            f.write("\n\n")


def impact(tag, scene_args, t_end, few_times, solver="moc", ntimes=90, npts=201):
    """u(x, t) from `run --output` snapshots: a few times with the point (few_times), and the
    space-time map (ntimes equally spaced times up to t_end)."""
    grid = [t_end * (k + 1) / ntimes for k in range(ntimes)]
    rec, snaps, ts_path = run_with_snapshots(tag, scene_args, grid + list(few_times), npts, solver)
    sc = rec["scene"]
    a = math.sqrt(sc["string"]["tension"] / sc["string"]["density"])
    x0 = sc["impactor"].get("position", 0.0)
    left, right = sc["string"].get("left_end"), sc["string"].get("right_end")
    trace = Trace(ts_path, x0)
    write_snapshots(tag, solver, few_times, snaps[ntimes:], trace)
    xmin = left if left is not None else x0 - a * t_end
    xmax = right if right is not None else x0 + a * t_end
    write_spacetime(tag, grid, snaps[:ntimes], xmin, xmax)
    write_path(tag, trace, t_end)
    write_fronts(tag, x0, a, left, right, t_end)
    contacts = "; ".join(f"[{c['start']:.4g}, {c['end']:.4g}]" for c in rec["contacts"])
    log(f"impact {tag}: {ntimes} snapshots to t = {t_end:g}; contacts {contacts}")
    return [f"{t:.3g}" for t in few_times], contacts, (xmin, xmax)


def main():
    info = {}
    for tag, title, scene, exact in [
            ("default", "the default scene (β = 1, φ₀ = 45°, V₀ = a)", DEFAULT, False),
            ("central", "central impact, β = 0.01", CENTRAL, True),
            ("bounded", "bounded canonical case, β = 1 (ends −1, 1)", BOUNDED, True)]:
        info[f"wp-{tag}"] = {"title": title, "solvers": work_precision(tag, title, scene, exact)}
    for tag, title, scene in [("central", "central impact, β = 1", CENTRAL1),
                              ("bounded", "bounded canonical case, β = 1", BOUNDED)]:
        names, orders = convergence(tag, title, scene, scene)
        info[f"conv-{tag}"] = {"title": title, "solvers": names, "orders": orders}
    # The default scene to its contact's end (4.235) and a little after; the bounded one over
    # both contacts ([0, 3.07] and [4.25, 4.33]).
    n = 40 if QUICK else 90
    for tag, scene, t_end, few_times in [
            ("default", DEFAULT, 5.0, [0.5, 1.5, 2.5, 3.5, 4.2, 5.0]),
            ("bounded", BOUNDED, 5.5, [0.5, 1.5, 2.5, 3.05, 3.7, 4.29, 5.2])]:
        few, contacts, xr = impact(tag, scene, t_end, few_times, ntimes=n)
        info[f"impact-{tag}"] = {"times": few, "contacts": contacts, "x_range": xr}
    with open(os.path.join(WORK, "figures.json"), "w") as f:
        json.dump(info, f, indent=1)
    plots(info)
    log("done")


def gnuplot(png, script, *args):
    """gnuplot -c scripts/gp/SCRIPT PICTURE ARGS... in WORK, without a shell (the picture's
    extension is its format); False if it failed."""
    p = subprocess.run(["gnuplot", "-c", os.path.join(ROOT, "scripts", "gp", script), png,
                        *args], cwd=WORK, capture_output=True, text=True)
    ok = p.returncode == 0 and os.path.exists(os.path.join(WORK, png))
    if not ok:
        log(f"gnuplot failed on {png}: {p.stderr.strip()[:400]}")
    elif p.stderr.strip():
        log(f"gnuplot on {png}: {p.stderr.strip()[:200]}")
    return ok


def colours(names):
    """Each solver's gnuplot colour index, the same in every plot (its place in ORDER)."""
    return " ".join(str(ORDER.index(n) + 1) for n in names)


def plots(info):
    failed = 0
    for tag in ("default", "central", "bounded"):
        k = f"wp-{tag}"
        with open(os.path.join(WORK, k + ".csv"), encoding="utf-8") as f:
            note = f.read().splitlines()[1][2:]
        failed += not gnuplot(k + "." + EXT, "wp.gp", k + ".csv", " ".join(info[k]["solvers"]),
                              "work-precision: " + info[k]["title"] + " (--tol 1e-3 … " +
                              f"{TOLS[-1]:.0e})", "\n".join(textwrap.wrap(note, 150)),
                              colours(info[k]["solvers"]))
    for tag in ("central", "bounded"):
        k = f"conv-{tag}"
        names = info[k]["solvers"]
        failed += not gnuplot(k + "." + EXT, "conv.gp", k + ".csv", " ".join(names),
                              " ".join(f"{o:g}" for o in info[k]["orders"]),
                              "convergence: " + info[k]["title"],
                              "N: " + "; ".join(f"{n}: {INFO[n]['resolution_unit']}" for n in names),
                              colours(names))
    for tag, what in (("default", "the default scene (β = 1, φ₀ = 45°, V₀ = a), moc"),
                      ("bounded", "bounded canonical, β = 1 (ends −1, 1), moc")):
        k = f"impact-{tag}"
        failed += not gnuplot(k + "-snapshots." + EXT, "snapshots.gp", k, " ".join(info[k]["times"]),
                              f"u(x, t) at {len(info[k]['times'])} times: {what}; contacts "
                              + info[k]["contacts"])
        failed += not gnuplot(k + "-spacetime." + EXT, "spacetime.gp", k,
                              f"u(x, t) over the light cone: {what}; contacts " + info[k]["contacts"])
    if failed:
        raise SystemExit(f"figures.py: {failed} plot(s) failed")


if __name__ == "__main__":
    os.chdir(ROOT)
    if PLOT_ONLY:
        with open(os.path.join(WORK, "figures.json")) as f:
            plots(json.load(f))
    else:
        main()
