#!/usr/bin/env python3
# scripts/family-honesty.py BIN [--seed S] [--tol TOL] [--ref REF] [--max-seconds T] — moc's
# first-contact estimate on the random bounded family (scripts/random-bounded-family.py's skew
# scenes) against moc itself at a tighter tolerance, run from the repository root. Each scene
# that answers `--tol TOL` (1e-6 unless given) within T seconds (1 unless given) is run again at
# `--tol REF` (1e-9 unless given); where that reference's estimate is under a tenth of the
# answer's, the answer's error is the largest of |Δt*| / t*, |Δu0'| and |Δl'| (V0 = 1; the
# family's `difference`), against its estimate. Prints one line a scene checked ("OVER" where
# the error is above the estimate) and a count; exit 1 if any answer is over its estimate.
import importlib.util, json, os, subprocess, sys, time

here = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("family", os.path.join(here, "random-bounded-family.py"))
family = importlib.util.module_from_spec(spec)
spec.loader.exec_module(family)


def run(binary, scene, tol, timeout):
    cmd = [binary, "run", "scenes/default.toml", "--solver", "moc", "--tol", tol, "--json"]
    cmd += family.overrides(*scene)
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, timeout
    wall = time.perf_counter() - t0
    try:
        return json.loads(p.stdout), wall
    except ValueError:
        return None, wall


def main():
    args = sys.argv[1:]
    opts = {"--seed": "2026", "--tol": "1e-6", "--ref": "1e-9", "--max-seconds": "1"}
    binary = None
    while args:
        if args[0] in opts and len(args) > 1:
            opts[args[0]], args = args[1], args[2:]
        elif binary is None and not args[0].startswith("--"):
            binary, args = args[0], args[1:]
        else:
            sys.exit("usage: family-honesty.py BIN [--seed S] [--tol TOL] [--ref REF] "
                     "[--max-seconds T]")
    if binary is None:
        sys.exit("usage: family-honesty.py BIN [--seed S] [--tol TOL] [--ref REF] [--max-seconds T]")
    limit = float(opts["--max-seconds"])
    checked = over = 0
    for scene in family.skew_scenes(int(opts["--seed"])):
        a, wall = run(binary, scene, opts["--tol"], 10 * limit)
        if a is None or wall > limit:
            continue
        b, _ = run(binary, scene, opts["--ref"], 60)
        if b is None:
            continue
        ca, cb = a["contacts"][0], b["contacts"][0]
        if not cb["error_estimate"] < 0.1 * ca["error_estimate"]:
            continue
        err = family.difference(a, b)  # the first contact's (a["contact"] is contacts[0])
        checked += 1
        bad = err > ca["error_estimate"]
        over += bad
        print("%-4s x0=%+.3f m=%.3f phi=%.2f k=%g" % ((("OVER" if bad else "ok"),) + tuple(scene)),
              "error %.2e estimate %.2e (reference's %.1e)" % (err, ca["error_estimate"], cb["error_estimate"]),
              flush=True)
    print("checked %d, over their estimate %d" % (checked, over))
    sys.exit(1 if over else 0)


if __name__ == "__main__":
    main()
