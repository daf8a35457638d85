#!/usr/bin/env python3
"""scripts/work-saved.py [--solver S] [--repeat R] BIN [OLD_BIN] — the work a --tol solve pays, per
tolerance (issue 26: the levels stop as soon as the estimate meets the tolerance).

Runs `BIN run SCENE --solver S --tol TOL --json` (S: moc unless given) at every --tol 1e-4 ...
1e-10 on the exact references of the honesty test (central impact at beta = 0.01, 1, 100; h = 0
skew 30 deg; the bounded canonical case) and three default-scene variants (the default, phi0 = 20
deg, k = 10), R times each (3 unless given), and prints a line per tolerance: the scenes answered,
the summed `cost.work` (grid cells for moc, kernel evaluations for integral) and the summed median
`cost.wall_seconds` (the solve, not the process). With OLD_BIN as well, the same for it and the
ratios old / new, both summed over the scenes both answer (a scene the solver does not support,
exit code != 0, is left out).
Run from the repository root.
"""
import json, statistics, subprocess, sys

S = "scenes/"
CASES = [[S + "default.toml", "--set", "impactor.angle_deg=0", "--set",
          "string.support_stiffness=%r" % (b * b), "--set", "run.t_max=1e6"] for b in (0.01, 1.0, 100.0)]
CASES += [[S + "h0_skew30.toml"], [S + "bounded_canonical.toml"], [S + "default.toml"],
          [S + "default.toml", "--set", "impactor.angle_deg=20"],
          [S + "default.toml", "--set", "string.support_stiffness=10"]]
TOLS = ["1e-%d" % k for k in range(4, 11)]


def measure(binary, solver, tol, repeat):
    """{case index: (work, median solve time)} over the CASES answered at tol."""
    out = {}
    for i, case in enumerate(CASES):
        walls = []
        for _ in range(repeat):
            p = subprocess.run([binary, "run", *case, "--solver", solver, "--tol", tol, "--json"],
                               capture_output=True, text=True, timeout=600)
            if p.returncode != 0:
                break
            cost = json.loads(p.stdout)["cost"]
            walls.append(cost["wall_seconds"])
        if len(walls) == repeat:
            out[i] = (cost["work"], statistics.median(walls))
    return out


def sums(runs, keys):
    return sum(runs[k][0] for k in keys), sum(runs[k][1] for k in keys)


def main():
    args, solver, repeat = sys.argv[1:], "moc", 3
    while args and args[0].startswith("--"):
        if args[0] == "--solver":
            solver, args = args[1], args[2:]
        elif args[0] == "--repeat":
            repeat, args = int(args[1]), args[2:]
        else:
            sys.exit("unknown option " + args[0])
    if not args:
        sys.exit(__doc__)
    new, old = args[0], args[1] if len(args) > 1 else None
    print("%s, %d scenes, median of %d runs" % (solver, len(CASES), repeat))
    for tol in TOLS:
        a = measure(new, solver, tol, repeat)
        b = measure(old, solver, tol, repeat) if old else a
        keys = sorted(set(a) & set(b))
        w, t = sums(a, keys)
        line = "--tol %-6s %d scenes  work %11d  solve time %.2e s" % (tol, len(keys), w, t)
        if old:
            w0, t0 = sums(b, keys)
            line += "  | old: work %11d  solve time %.2e s  | old/new: work %.2fx, time %.2fx" % (
                w0, t0, w0 / max(w, 1), t0 / max(t, 1e-300))
        print(line)

if __name__ == "__main__":
    main()
