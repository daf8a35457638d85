#!/usr/bin/env python3
# app/tests/kicked_honesty_test.py BIN — moc's estimate on kicked maps (characteristics/moc.hpp,
# KICKED STEPS; core/numerics/levels.hpp, raw_floor): four scenes of the random bounded family
# (scripts/random-bounded-family.py) whose first contact's estimate at --tol 1e-6 was below its
# error without the raw floor (26x, 1.4x and 3.2x; the third scene 1.5x with a confirming level
# tried instead; docs/notes/moc.md). For each: the
# --tol 1e-6 solve meets its tolerance, a --tol 1e-8 solve's first-contact estimate is under a
# tenth of its, and the first contact's error against that solve (t* relative, u0' and l'
# relative to V0 = a) is within the --tol 1e-6 estimate. Exit 1 on any failure, one line a
# scene.
import importlib.util, os, subprocess, sys

_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                     "random-bounded-family.py")
_spec = importlib.util.spec_from_file_location("random_bounded_family", _path)
family = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(family)

BIN = sys.argv[1]
PICK = [(2026, 59), (11, 19), (11, 52), (7, 17)]  # (seed, index in the family's draw order)


bad = 0
for seed, i in PICK:
    scene = family.skew_scenes(seed)[i]
    name = "seed %d scene %d (x0 = %+.3f, m = %.3f, phi0 = %.2f, k = %g)" % ((seed, i) + scene)
    try:
        a, b = family.solve(BIN, "1e-6", scene), family.solve(BIN, "1e-8", scene)
    except (RuntimeError, subprocess.TimeoutExpired) as e:
        print("FAIL", name, e); bad += 1; continue
    err = family.difference(a, b)  # the first contact's (a["contact"] is contacts[0])
    ea, eb = a["contacts"][0]["error_estimate"], b["contacts"][0]["error_estimate"]
    ok = a["accuracy"]["tolerance_met"] and eb < 0.1 * ea and err <= ea
    print("%s %s: --tol 1e-6 estimate %.2e, error %.2e against --tol 1e-8 (estimate %.2e)" % (
        "ok  " if ok else "FAIL", name, ea, err, eb), flush=True)
    bad += not ok
print("%d of %d scenes failed" % (bad, len(PICK)))
sys.exit(1 if bad else 0)
