#!/usr/bin/env python3
"""examples/python/dask_timing.py — a sweep serially and on a Dask LocalCluster of 1 and 2 worker
processes (the rows must be equal): the default scene over impactor.angle_deg 0-60, 800
points, moc at --tol 1e-12 (about 5 ms a point; 40 points before moc's Bulirsch levels). Run
from the repository root: PYTHONPATH=build/python /usr/bin/python3
examples/python/dask_timing.py (measured on the idle 2-core machine, 2026-12-19: serial 4.07 s,
1 worker 4.45 s, 2 workers 2.48 s)."""
import os, time, distributed, stringimpact as si
if __name__ == "__main__":
    sc = si.Scene()
    kw = dict(vary="impactor.angle_deg", start=0, stop=60, points=800, solver="moc", tol=1e-12)
    t0 = time.perf_counter(); serial = si.sweep(sc, **kw); ts = time.perf_counter() - t0
    print("serial %.2f s" % ts)
    for n in (1, 2):
        with distributed.LocalCluster(n_workers=n, processes=True, threads_per_worker=1, dashboard_address=None) as c, distributed.Client(c) as cl:
            si.sweep(sc, client=cl, vary="impactor.angle_deg", start=0, stop=60, points=4, solver="moc", tol=1e-6)  # warm the workers
            t0 = time.perf_counter(); rows = si.sweep(sc, client=cl, **kw); t = time.perf_counter() - t0
            print("%d worker(s) %.2f s, rows equal to serial: %s" % (n, t, bool((rows == serial).all())))
