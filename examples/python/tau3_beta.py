#!/usr/bin/env python3
"""Seed 001's figure: the contact duration tau3 against beta = m/(2 rho L) on the canonical
bounded string (scenes/bounded_canonical.toml: fixed ends at -1, 1, central impact in the
middle, c = 1, so t = tau and beta = mass/2), by the analytic solver, with its jumps at the
critical ratios beta_n drawn as separate branches.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/tau3_beta.py [OUT.png] [--dask N]

Needs matplotlib (apt-get install python3-matplotlib). --dask N: the points on a LocalCluster
of N worker processes (python3-distributed)."""
import os
import sys
from pathlib import Path

import numpy as np

import stringimpact as si

ROOT = Path(__file__).resolve().parents[2]


def main(argv):
    out = next((a for a in argv if a.endswith(".png")), "tau3_beta.png")
    scene = si.Scene.from_toml(ROOT / "scenes" / "bounded_canonical.toml")
    kw = dict(vary="impactor.mass", start=0, stop=56, points=561, solver="analytic", tol=1e-12)
    if "--dask" in argv:
        import distributed
        n = int(argv[argv.index("--dask") + 1])
        os.environ["PYTHONPATH"] = str(Path(si.__file__).parent.parent)  # for the workers
        with distributed.LocalCluster(n_workers=n, processes=True, threads_per_worker=1) as c, \
                distributed.Client(c) as client:
            rows = si.sweep(scene, client=client, **kw)
    else:
        rows = si.sweep(scene, **kw)
    jumps = si.critical(scene, vary="impactor.mass", start=0, stop=56, solver="analytic",
                        tol=1e-12)
    print("critical ratios beta_n:", ", ".join(f"{v / 2:.6f}" for v in jumps["value"]))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for s in np.unique(rows["segment"]):
        b = rows[rows["segment"] == s]
        ax.plot(b["impactor.mass"] / 2, b["duration"], color="C0")
    for v in jumps["value"]:
        ax.axvline(v / 2, color="0.8", lw=0.8, zorder=0)
    ax.set_xlabel(r"$\beta = m/(2\rho L)$")
    ax.set_ylabel(r"$\tau_3$ (contact duration, $c\,t/L$)")
    ax.set_title("Central impact on a fixed-fixed string (seed 001), analytic solver")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main(sys.argv[1:])
