#!/usr/bin/env python3
# app/tests/bounded_family_test.py BIN — issue 26's random bounded family, reduced: the skew
# scenes of seed 11 (scripts/random-bounded-family.py) that uniform steps could not meet at
# --tol 1e-6 and the kicked steps do (characteristics/moc.hpp, KICKED STEPS). For each: the
# --tol 1e-6 solve meets its tolerance, and it agrees with a --tol 1e-8 solve within the sum of
# the two estimates (t* relative, u0' and l' relative to V0 = a), the first contact. Exit 1 on
# any failure, with one line a scene.
import importlib.util, os, subprocess, sys

# The family's draw, its --set arguments and its difference: scripts/random-bounded-family.py.
_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                     "random-bounded-family.py")
_spec = importlib.util.spec_from_file_location("random_bounded_family", _path)
family = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(family)

BIN = sys.argv[1]
PICK = [9, 20, 26, 29, 30, 41]  # indices in the family's draw order
scenes = family.skew_scenes(11)


bad = 0
for i in PICK:
    x0, m, phi, k = scenes[i]
    name = "scene %d (x0 = %+.3f, m = %.3f, phi0 = %.2f, k = %g)" % (i, x0, m, phi, k)
    try:
        a, b = family.solve(BIN, "1e-6", scenes[i]), family.solve(BIN, "1e-8", scenes[i])
    except (RuntimeError, subprocess.TimeoutExpired) as e:
        print("FAIL", name, e); bad += 1; continue
    d = family.difference(a, b)
    ea, eb = a["accuracy"]["error_estimate"], b["accuracy"]["error_estimate"]
    ok = a["accuracy"]["tolerance_met"] and ea <= 1e-6 and d <= ea + eb
    print("%s %s: --tol 1e-6 estimate %.2e (met %s), --tol 1e-8 estimate %.2e, difference %.2e" % (
        "ok  " if ok else "FAIL", name, ea, a["accuracy"]["tolerance_met"], eb, d), flush=True)
    bad += not ok
print("%d of %d scenes failed" % (bad, len(PICK)))
sys.exit(1 if bad else 0)
