#!/usr/bin/env python3
"""validation/conformance/tests/honesty_test.py BIN [SOLVER:TOLS ...] — the honesty rule (issue 11) on every
exact reference case at every tolerance: for central impact on the infinite string (beta = 0.01,
1, 100), h = 0 skew impact (scenes/h0_skew30.toml) and seed 001's bounded canonical case
(beta = 1), each solver's `run --tol TOL --json` must have measured error <= its claimed
estimate (+1e-12, the references' accuracy), the reference being `--solver analytic --tol
1e-12`. The error is the largest of t* relative to t*, u0'(t*) and l'(t*) relative to V0 (the
solvers' relative scales). A scene a solver does not support (exit 2) is skipped; a refusal or
failure (exit 3) is reported and allowed (the rule is about answers); an answer over its estimate
fails the test (exit 1). SOLVER:TOLS is e.g. moc:1e-4..1e-10 (every decade) or spectral:1e-4..1e-6.

Tightness (issue 26): for moc and integral the median of estimate / error over their answers must
be at most 10, over all of them and at each tolerance alone (exit 1 otherwise). Both are counted
from the references' accuracy, 1e-12: an error below it cannot be measured against them, and an
estimate below it cannot be checked.
Run from anywhere; the scenes are found next to this file.
"""
import json, os, statistics, subprocess, sys

REF_ACCURACY = 1e-12  # the analytic reference's stated accuracy
TIGHT = {"moc": 10.0, "integral": 10.0}  # the largest median estimate / error allowed

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
S = os.path.join(ROOT, "scenes")
CASES = [("central beta=%g" % b, [os.path.join(S, "default.toml"), "--set", "impactor.angle_deg=0",
                                   "--set", "string.support_stiffness=%r" % (b * b), "--set", "run.t_max=1e6"])
         for b in (0.01, 1.0, 100.0)]
CASES += [("h0 skew30", [os.path.join(S, "h0_skew30.toml")]),
          ("bounded canonical beta=1", [os.path.join(S, "bounded_canonical.toml")])]


def tols(spec):
    lo, hi = spec.split("..")
    a, b = int(lo.split("e-")[1]), int(hi.split("e-")[1])
    return ["1e-%d" % k for k in range(a, b + 1)]


def run(binary, solver, args, tol):
    p = subprocess.run([binary, "run", *args, "--solver", solver, "--tol", tol, "--json"],
                       capture_output=True, text=True, timeout=300)
    last = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
    return (json.loads(p.stdout) if p.returncode == 0 else None), p.returncode, last


def t_end(c):
    """The end of the contact, or t_max where it had not ended (h = 0: it never does); the
    record's duration is then null and the time is in contact.state_at_t_max."""
    return c["duration"] if c["ended"] else c["state_at_t_max"]["time"]


def main():
    binary = sys.argv[1]
    specs = sys.argv[2:] or ["moc:1e-4..1e-10", "integral:1e-4..1e-10"]
    under = answered = 0
    ratios = {}
    per_tol = {}  # (solver, tol): the ratios at that tolerance
    for name, args in CASES:
        ref, rc, why = run(binary, "analytic", args, "1e-12")
        if ref is None:
            print("FAIL  %s: no reference (%s)" % (name, why))
            return 1
        r = ref["contact"]
        for spec in specs:
            solver, span = spec.split(":")
            for tol in tols(span):
                o, rc, why = run(binary, solver, args, tol)
                if rc == 2:
                    print("skip  %-26s %-8s --tol %-6s not supported" % (name, solver, tol))
                    break
                if o is None:
                    print("note  %-26s %-8s --tol %-6s exit %d: %s" % (name, solver, tol, rc, why[:100]))
                    continue
                c, V0 = o["contact"], 1.0
                err = max(abs(t_end(c) - t_end(r)) / t_end(r),
                          abs(c["normal_velocity"] - r["normal_velocity"]) / V0,
                          abs(c["tangential_velocity"] - r["tangential_velocity"]) / V0)
                est = o["accuracy"]["error_estimate"]
                answered += 1
                ratio = max(est, REF_ACCURACY) / max(err, REF_ACCURACY)
                ratios.setdefault(solver, []).append(ratio)
                per_tol.setdefault((solver, tol), []).append(ratio)
                ok = err <= est + 1e-12
                under += not ok
                print("%s  %-26s %-8s --tol %-6s error %.2e estimate %.2e tolerance_met %s" % (
                    "ok  " if ok else "FAIL", name, solver, tol, err, est, o["accuracy"]["tolerance_met"]))
    print("%d answers, %d over their estimate" % (answered, under))
    loose = 0
    for solver, r in ratios.items():
        med = statistics.median(r)
        bound = TIGHT.get(solver)
        bad = bound is not None and med > bound
        loose += bad
        print("%s  %-8s estimate / error over %d answers: median %.2f, smallest %.2f, largest %.3g%s" % (
            "FAIL" if bad else "ok  ", solver, len(r), med, min(r), max(r),
            " (bound %g)" % bound if bound is not None else ""))
        if bound is None:
            continue
        meds = [(tol, statistics.median(v)) for (sv, tol), v in per_tol.items() if sv == solver]
        worst = [(tol, m) for tol, m in meds if m > bound]
        loose += bool(worst)
        print("%s  %-8s median estimate / error at each --tol: %s%s" % (
            "FAIL" if worst else "ok  ", solver, ", ".join("%s %.2f" % tm for tm in meds),
            " (bound %g)" % bound))
    return 1 if under or loose or not answered else 0


if __name__ == "__main__":
    sys.exit(main())
