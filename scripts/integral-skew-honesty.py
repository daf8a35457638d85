#!/usr/bin/env python3
"""scripts/integral-skew-honesty.py BIN — integral's estimate on fast slides (docs/notes/estimates.md).

For the default scene with phi0 = 41, 45, ..., 89 deg and support_stiffness k = 0.01, 0.1, 1, 10,
100, runs `BIN run --solver integral --tol TOL --json` at --tol 1e-4, 1e-6, 1e-8, 1e-10 and
compares t* (relative), u0' and l' (relative to V0 = 1) with integral at --tol 1e-12. A scene
whose references disagree (moc at --tol 1e-11 against integral at 1e-12) by d is allowed that d
on top of the estimate; a scene without both references is left out. Prints a line a scene and
the count of answers over their estimate, the median estimate/error (both floored at 1e-11) and
the summed cells. Run from the repository root; about 10 minutes on 2 cores.
"""
import importlib.util, json, os, statistics, subprocess, sys

TOLS = ["1e-4", "1e-6", "1e-8", "1e-10"]
# The distance of two answers (t* relative, u0' and l' relative to V0 = 1): the family's.
_spec = importlib.util.spec_from_file_location(
    "random_bounded_family", os.path.join(os.path.dirname(__file__), "random-bounded-family.py"))
_family = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_family)
distance = _family.difference


def run(binary, args):
    p = subprocess.run([binary, "run", "scenes/default.toml"] + args + ["--json"],
                       capture_output=True, text=True, timeout=900)
    return json.loads(p.stdout) if p.returncode == 0 else None


def main():
    binary = sys.argv[1]
    under = answers = work = 0
    ratios = []
    for k in (0.01, 0.1, 1, 10, 100):
        for phi in range(41, 90, 4):
            sc = ["--set", "impactor.angle_deg=%g" % phi, "--set", "string.support_stiffness=%g" % k]
            m = run(binary, sc + ["--solver", "moc", "--tol", "1e-11"])
            r = run(binary, sc + ["--solver", "integral", "--tol", "1e-12"])
            if not m or not r or m["contact"]["duration"] is None or r["contact"]["duration"] is None:
                print("%2d %5g no reference" % (phi, k))
                continue
            d = distance(m, r)
            cells = []
            for tol in TOLS:
                o = run(binary, sc + ["--solver", "integral", "--tol", tol])
                if not o:
                    cells.append("%s exit != 0" % tol)
                    continue
                e, est = distance(o, r), o["accuracy"]["error_estimate"]
                bad = e > est + d + 1e-12
                answers += 1
                under += bad
                work += o["cost"]["work"]
                ratios.append(max(est, 1e-11) / max(e, 1e-11))
                cells.append("%s error %.1e estimate %.1e%s" % (tol, e, est, " OVER" if bad else ""))
            print("%2d %5g references %.1e apart | %s" % (phi, k, d, " | ".join(cells)), flush=True)
    print("%d answers, %d over their estimate; median estimate/error %.1f; cells %d" % (
        answers, under, statistics.median(ratios), work))
    return 1 if under else 0


if __name__ == "__main__":
    sys.exit(main())
