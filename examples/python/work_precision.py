#!/usr/bin/env python3
"""A work-precision diagram from stringimpact.run calls: for each solver that supports the
scene (default: the default scene), the error of the contact duration against the wall time,
over a range of tolerances; the reference is the finest moc run (or the exact solution when
the scene has one).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/work_precision.py [SCENE.toml] [OUT.png]

Needs matplotlib (apt-get install python3-matplotlib)."""
import sys

import stringimpact as si


def main(argv):
    scene_path = next((a for a in argv if a.endswith(".toml")), None)
    out = next((a for a in argv if a.endswith(".png")), "work_precision.png")
    scene = si.Scene.from_toml(scene_path) if scene_path else si.Scene()
    able = [s for s in si.solvers(scene) if s.supports(scene)]
    exact = [s for s in able if s.exact]
    ref = si.run(scene, solver=exact[0].name if exact else "moc", tol=1e-12).duration
    print(f"reference duration {ref!r}")
    curves = {}
    for s in able:
        if s.exact or s.name == "fd":
            continue
        pts = []
        for tol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
            try:
                r = si.run(scene, solver=s.name, tol=tol)
            except si.SolverError as e:
                print(f"{s.name} tol {tol:g}: {e}")
                break
            d = r.to_dict()
            err = abs(r.duration - ref) / abs(ref)
            pts.append((d["cost"]["wall_seconds"], max(err, 1e-16)))
            print(f"{s.name:9s} tol {tol:7.0e}: error {err:.2e}, {d['cost']['wall_seconds']:.4f} s")
            if d["cost"]["wall_seconds"] > 2:  # finer would take minutes
                break
        curves[s.name] = pts

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for name, pts in curves.items():
        if pts:
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=name)
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("relative error of the contact duration")
    ax.set_title("work-precision (stringimpact.run)")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main(sys.argv[1:])
