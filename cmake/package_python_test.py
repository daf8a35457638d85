#!/usr/bin/env python3
"""cmake/package_python_test.py PLUGIN — the Python half of the test `package` (issue 25),
run by cmake/package_test.sh with PYTHONPATH = the install prefix's dist-packages only: the
installed module loads the plugin built against the installed package (`si.load_plugin`),
lists its solver, runs h0-euler at k = 0 against `analytic` within the two estimates, and
sweeps a grid with it on a 2-worker Dask LocalCluster (the plugin shipped to the workers),
which must give the serial rows and agree with the analytic grid within the estimates.
Prints what it compared; exit 1 on any disagreement."""
import math
import os
import sys

import stringimpact as si


def main(plugin: str) -> int:
    import distributed

    where = os.path.dirname(si.__file__)
    print(f"      stringimpact {si.__version__} from {where}")
    info = si.load_plugin(plugin)
    print(f"      load_plugin: {info['name']} {info['version']} {info['digest']} "
          f"solvers {info['solvers']}")
    assert info["solvers"] == ["h0-euler"], info
    k0 = si.Scene().with_(**{"string.support_stiffness": 0})
    origin = {s.name: s.origin for s in si.solvers(k0)}
    assert origin["h0-euler"] == info["file"], origin

    import warnings
    with warnings.catch_warnings():  # "the contact had not ended": never, at h = 0
        warnings.simplefilter("ignore", si.StringImpactWarning)
        mine, exact = si.run(k0, solver="h0-euler"), si.run(k0, solver="analytic")
    assert mine.plugin["digest"] == info["digest"] and exact.plugin is None
    V0, mu = 1.0, k0.mass_ratio_time
    x, y = mine.state_at_t_max, exact.state_at_t_max
    d = max(abs(x[k] - y[k]) / s for k, s in
            (("normal_velocity", V0), ("tangential_velocity", V0), ("deflection", V0 * mu)))
    bound = mine.error_estimate + exact.error_estimate + 1e-12
    print(f"      run: h0-euler vs analytic at t_max: difference {d:.3g} <= bound {bound:.3g}")
    if not d <= bound:
        return 1

    warnings.simplefilter("ignore", si.StringImpactWarning)  # not ended, as above
    grid = ["impactor.angle_deg=10:80:8"]
    g = k0.with_(**{"run.t_max": 5})
    serial = si.sweep(g, grid=grid, solver="h0-euler")
    # Processes, not threads: each worker imports stringimpact afresh and loads the plugin
    # that the tasks ship; PYTHONPATH (the prefix) is inherited.
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        rows = si.sweep(g, grid=grid, solver="h0-euler", client=client)
        loaded = client.run(lambda: [p["digest"] for p in __import__("stringimpact").plugins()])
    assert all(v == [info["digest"]] for v in loaded.values()), loaded
    import numpy as np
    same = all(np.array_equal(rows[n], serial[n],
                              equal_nan=np.issubdtype(rows[n].dtype, np.floating))
               for n in rows.dtype.names)
    print(f"      sweep(client=LocalCluster, 2 workers): {len(rows)} rows, equal to the serial "
          f"sweep: {same}; each worker loaded the plugin: {sorted(loaded.values())}")
    if not same:
        return 1
    ref = si.sweep(g, grid=grid, solver="analytic")
    worst = 0.0
    for r, a in zip(rows, ref):
        t = g.value("run.t_max")
        dd = max(abs(r[k] - a[k]) / s for k, s in
                 (("normal_velocity", V0), ("tangential_velocity", V0), ("slide", V0 * t),
                  ("deflection", V0 * mu)))
        b = r["error_estimate"] + a["error_estimate"] + 1e-12
        worst = max(worst, dd / b)
    print(f"      the Dask grid vs analytic: worst difference / bound = {worst:.3g}")
    return 0 if worst <= 1 and math.isfinite(worst) else 1


if __name__ == "__main__":  # worker processes re-import this file: the cluster starts only here
    sys.exit(main(sys.argv[1]))
