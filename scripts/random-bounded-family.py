#!/usr/bin/env python3
# scripts/random-bounded-family.py BIN [SOLVER] — issue 11's random bounded family, run from the
# repository root: 60 skew scenes on a fixed-fixed string (ends -1, 1; position U(-0.8, 0.8),
# mass U(0.1, 10), phi0 U(0, 60) deg, V0 = a, support k = 1 on every other one; seed 11 in
# random.Random) and off-centre central impact (x0 = 0.3, 0.6; 21 masses 0.1 ... 10 each), each
# `run --tol 1e-6 --json` with SOLVER (default moc) under a 60 s limit. Prints the counts of
# exit codes per family, a line of the answered scenes' (tolerance met, whole-process wall
# time: median, max and the slowest scene), then one line per failure (scene, exit code, last
# line of stderr).
import json, random, subprocess, sys, collections, time, statistics
BIN = sys.argv[1]; solver = sys.argv[2] if len(sys.argv) > 2 else "moc"
rng = random.Random(11)
scenes = []
for i in range(60):
    x0 = rng.uniform(-0.8, 0.8); m = rng.uniform(0.1, 10); phi = rng.uniform(0, 60)
    k = 1.0 if i % 2 else 0.0
    scenes.append(("skew", x0, m, phi, k))
for x0 in (0.3, 0.6):
    for j in range(21):
        m = 0.1 * (100 ** (j / 20))
        scenes.append(("central", x0, m, 0.0, 0.0))
cnt = collections.Counter(); fails = []; answered = []
for kind, x0, m, phi, k in scenes:
    cmd = [BIN, "run", "scenes/default.toml", "--solver", solver, "--tol", "1e-6", "--json",
           "--set", "string.left_end=-1", "--set", "string.right_end=1",
           "--set", f"impactor.position={x0!r}", "--set", f"impactor.mass={m!r}",
           "--set", f"impactor.angle_deg={phi!r}", "--set", f"string.support_stiffness={k!r}",
           "--set", "run.t_max=100"]
    try:
        t0 = time.monotonic()
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        wall = time.monotonic() - t0
        rc = p.returncode
        err = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
    except subprocess.TimeoutExpired:
        rc = "timeout"; err = "timeout"
    cnt[(kind, rc)] += 1
    if rc != 0:
        fails.append((kind, x0, m, phi, k, rc, err[:200]))
    else:
        j = json.loads(p.stdout)
        answered.append((wall, j["accuracy"]["tolerance_met"], kind, x0, m, phi, k))
print(dict(cnt))
if answered:
    walls = [a[0] for a in answered]
    print("answered %d: tolerance met %d; wall median %.3f s, max %.2f s (%s)" % (
        len(answered), sum(1 for a in answered if a[1]), statistics.median(walls), max(walls),
        max(answered)[2:]))
for f in fails: print(f)
