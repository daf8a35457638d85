#!/usr/bin/env python3
# scripts/random-bounded-family.py [--seed S] [--skew-only] [--each] BIN [SOLVER [OTHER]] — issue 11's
# random bounded family, run
# from the repository root: 60 skew scenes on a fixed-fixed string (ends -1, 1; position
# U(-0.8, 0.8), mass U(0.1, 10), phi0 U(0, 60) deg, V0 = a, support k = 1 on every other one;
# seed 11 in random.Random, or S) and off-centre central impact (x0 = 0.3, 0.6; 21 masses 0.1 ... 10
# each), each `run --tol 1e-6 --json` with SOLVER (default moc) under a 60 s limit. Prints the
# counts of exit codes per family, a line of the answered scenes' (tolerance met, whole-process
# wall time: median, how many over 2 s, max and the slowest scene), then one line per failure (scene, exit code,
# last line of stderr). With OTHER (e.g. spectral) every scene both answer is compared: the
# largest difference in t* (relative), u0'(t*), l'(t*) (relative to V0) against the sum of the
# two estimates, one line a disagreement and a count. skew_scenes, overrides and difference are
# imported by app/tests/bounded_family_test.py.
import json, random, subprocess, sys, collections, time, statistics


def skew_scenes(seed):
    """The family's 60 skew scenes in draw order: (x0, m, phi0 in degrees, k)."""
    rng = random.Random(seed)
    out = []
    for i in range(60):
        x0 = rng.uniform(-0.8, 0.8); m = rng.uniform(0.1, 10); phi = rng.uniform(0, 60)
        out.append((x0, m, phi, 1.0 if i % 2 else 0.0))
    return out


def overrides(x0, m, phi, k):
    """The --set arguments of one scene of the family."""
    return ["--set", "string.left_end=-1", "--set", "string.right_end=1",
            "--set", f"impactor.position={x0!r}", "--set", f"impactor.mass={m!r}",
            "--set", f"impactor.angle_deg={phi!r}", "--set", f"string.support_stiffness={k!r}",
            "--set", "run.t_max=100"]


def solve(binary, tol, scene, timeout=300):
    """`run --solver moc --tol TOL --json` on a scene (x0, m, phi, k): its record; RuntimeError
    on a non-zero exit, subprocess.TimeoutExpired past `timeout` seconds."""
    cmd = [binary, "run", "--solver", "moc", "--tol", tol, "--json"] + overrides(*scene)
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError("exit %d: %s" % (p.returncode, p.stderr.strip()[-300:]))
    return json.loads(p.stdout)


def difference(rec_a, rec_b):
    """Largest difference of the first contact: t* relative, u0' and l' relative to V0 = a = 1."""
    a, b = rec_a["contact"], rec_b["contact"]
    return max(abs(a["duration"] - b["duration"]) / b["duration"],
               abs(a["normal_velocity"] - b["normal_velocity"]),
               abs(a["tangential_velocity"] - b["tangential_velocity"]))


def main():
    args = sys.argv[1:]
    seed, skew_only, each = 11, False, False
    while args and args[0].startswith("--"):
        if args[0] == "--seed":
            seed = int(args[1]); args = args[2:]
        elif args[0] == "--each":
            each = True; args = args[1:]
        elif args[0] == "--skew-only":
            skew_only = True; args = args[1:]
        else:
            sys.exit("unknown option " + args[0])
    BIN = args[0]
    solver = args[1] if len(args) > 1 else "moc"
    other = args[2] if len(args) > 2 else None
    scenes = [("skew",) + s for s in skew_scenes(seed)]
    for x0 in () if skew_only else (0.3, 0.6):
        for j in range(21):
            m = 0.1 * (100 ** (j / 20))
            scenes.append(("central", x0, m, 0.0, 0.0))

    def run(name, x0, m, phi, k):
        """(exit code, record or None, last stderr line, whole-process wall time)"""
        cmd = [BIN, "run", "scenes/default.toml", "--solver", name, "--tol", "1e-6", "--json"]
        cmd += overrides(x0, m, phi, k)
        t0 = time.monotonic()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        except subprocess.TimeoutExpired:
            return "timeout", None, "timeout", time.monotonic() - t0
        err = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
        rec = json.loads(p.stdout) if p.returncode == 0 else None
        return p.returncode, rec, err, time.monotonic() - t0

    cnt = collections.Counter(); fails = []; answered = []; both = 0; disagree = []
    for kind, x0, m, phi, k in scenes:
        rc, rec, err, wall = run(solver, x0, m, phi, k)
        cnt[(kind, rc)] += 1
        if rec is None:
            fails.append((kind, x0, m, phi, k, rc, err[:200]))
            continue
        answered.append((wall, rec["accuracy"]["tolerance_met"], kind, x0, m, phi, k))
        if each:
            print("%-7s x0=%+.3f m=%6.3f phi=%5.2f k=%g: %s est %.2e, %.2f s" % (
                kind, x0, m, phi, k, "met" if rec["accuracy"]["tolerance_met"] else "NOT met",
                rec["accuracy"]["error_estimate"], wall), flush=True)
        if other:
            _, rec2, _, _ = run(other, x0, m, phi, k)
            if rec2 is None:
                continue
            both += 1
            d = difference(rec, rec2)
            e = rec["accuracy"]["error_estimate"] + rec2["accuracy"]["error_estimate"]
            if d > e:
                disagree.append((kind, x0, m, phi, k, "difference %.2e > estimates %.2e" % (d, e)))
    print(dict(cnt))
    if answered:
        walls = [a[0] for a in answered]
        print("answered %d: tolerance met %d; wall median %.3f s, over 2 s %d, max %.2f s (%s)" % (
            len(answered), sum(1 for a in answered if a[1]), statistics.median(walls),
            sum(1 for w in walls if w > 2), max(walls), max(answered)[2:]))
    for f in fails: print(f)
    if other:
        print("both %s and %s answered %d; %d agree within the sum of their estimates" % (
            solver, other, both, both - len(disagree)))
        for dd in disagree: print("disagree", dd)


if __name__ == "__main__":
    main()
