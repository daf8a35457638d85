"""The Python module against the CLI (issue 13). Run by ctest (`python`):
    PYTHONPATH=build/python /usr/bin/python3 -m pytest -q python/tests
The module must be importable: a missing module fails here (no skip)."""

import json
import os
import pickle
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from records import compare

import stringimpact as si

SRC = Path(os.environ.get("STRINGIMPACT_SOURCE_DIR") or Path(__file__).resolve().parents[2])
CLI = os.environ.get("STRINGIMPACT_CLI", str(SRC / "build" / "stringimpact"))
SCENES = SRC / "scenes"


def cli(*args, cwd=None):
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert p.returncode == 0, p.stderr
    return p.stdout


CASES = [
    (None, [], {}),
    (SCENES / "default.toml", ["--solver", "moc", "--tol", "1e-8"], dict(solver="moc", tol=1e-8)),
    (SCENES / "central_beta1.toml", [], {}),
    (SCENES / "h0_skew30.toml", ["--solver", "integral"], dict(solver="integral")),
    (SCENES / "bounded_canonical.toml", ["--solver", "moc", "--resolution", "64"],
     dict(solver="moc", resolution=64)),
    (SCENES / "bounded_canonical.toml", ["--solver", "analytic"], dict(solver="analytic")),
    # auto at a --tol moc declares it cannot reach (1e-12): integral, as the CLI's (issue 11)
    (None, ["--tol", "1e-12"], dict(tol=1e-12)),
]


@pytest.mark.parametrize("path,flags,kw", CASES)
def test_record_equals_cli_json(path, flags, kw):
    args = ["run"] + ([path] if path else []) + flags + ["--json"]
    expected = json.loads(cli(*args))
    scene = si.Scene.from_toml(path) if path else si.Scene()
    compare(si.run(scene, **kw).to_dict(), expected)


def test_overrides_equal_cli_set():
    expected = json.loads(cli("run", "--set", "impactor.angle_deg=60",
                              "--set", "string.support_stiffness=0.25", "--json"))
    scene = si.Scene().with_(**{"impactor.angle_deg": 60, "string.support_stiffness": 0.25})
    compare(si.run(scene).to_dict(), expected)


def test_from_dict_equals_toml():
    scene = si.Scene.from_toml(SCENES / "bounded_canonical.toml")
    d = {"string": {"density": 1.0, "tension": 1.0, "left_end": -1.0, "right_end": 1.0},
         "impactor": {"mass": 2.0, "speed": 1.0, "angle_deg": 0.0, "position": 0.0},
         "run": {"t_max": 100.0}}
    assert si.Scene.from_dict(d) == scene
    flat = {f"{s}.{k}": v for s, kv in d.items() for k, v in kv.items()}
    assert si.Scene.from_dict(flat) == scene
    assert pickle.loads(pickle.dumps(scene.with_(**{"impactor.mass": 3}))).value(
        "impactor.mass") == 3


@pytest.mark.parametrize("make,key", [
    (lambda: si.Scene.from_dict({"string": {"density": -1.0, "tension": 1.0},
                                 "impactor": {"mass": 2.0, "speed": 1.0, "angle_deg": 0.0},
                                 "run": {"t_max": 3.0}}),
     "string.density"),
    (lambda: si.Scene.from_dict({"string": {"density": 1.0, "tension": 1.0},
                                 "impactor": {"mass": 2.0, "speed": 1.0, "angle_deg": 0.0},
                                 "run": {"t_maxx": 3.0}}), "t_maxx"),
    (lambda: si.Scene().with_(**{"impactor.mass": 0}), "impactor.mass"),
    (lambda: si.Scene().with_(**{"impactor.mass": "heavy"}), "impactor.mass"),
    (lambda: si.run(si.Scene(), solver="nosuch"), "nosuch"),
    (lambda: si.sweep(si.Scene(), vary="impactor.colour", start=1, stop=2, points=3),
     "impactor.colour"),
])
def test_bad_input_names_the_key(make, key):
    with pytest.raises(ValueError) as e:
        make()
    assert key in str(e.value)


def test_trace_equals_timeseries_csv(tmp_path):
    out = tmp_path / "run"
    expected = json.loads(cli("run", "--solver", "moc", "--output", out, "--json"))
    r = si.run(si.Scene(), solver="moc", trace=True)
    compare(r.to_dict(), expected)
    csv = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    assert csv.dtype.names == si.TRACE_COLUMNS
    assert list(r.trace) == list(si.TRACE_COLUMNS)
    for c in si.TRACE_COLUMNS:
        assert isinstance(r.trace[c], np.ndarray) and r.trace[c].ndim == 1
        np.testing.assert_array_equal(r.trace[c], csv[c])
    # No copy: the array views the solver's buffer, owned by a capsule.
    assert not r.trace["t"].flags.owndata and r.trace["t"].base is not None
    np.testing.assert_array_equal(r.trace_array()["u0"], csv["u0"])


def test_snapshots_are_arrays():
    r = si.run(si.Scene(), solver="moc", snapshots=[1.0, 2.0])
    assert [s["t"] for s in r.snapshots] == [1.0, 2.0]
    for s in r.snapshots:
        assert isinstance(s["x"], np.ndarray) and s["x"].shape == s["u"].shape
        assert len(s["x"]) == si.Scene().to_dict()["output"]["snapshot_points"]


def test_solvers_as_data():
    expected = json.loads(cli("solvers", "--json"))
    infos = si.solvers()
    assert [s.name for s in infos] == [e["name"] for e in expected]
    for s, e in zip(infos, expected):
        assert (s.order, s.resolution_unit, s.exact) == (e["order"], e["resolution_unit"],
                                                         e["exact"])
        assert s.supports(si.Scene()) == e["supports"]
        assert s.support_reason(si.Scene()) == e["reason"]
        compare(s.to_dict(), e)


def test_solver_error():
    scene = si.Scene.from_toml(SCENES / "bounded_canonical.toml").with_(**{"run.t_max": 0.5})
    with pytest.raises(si.SolverError) as e:
        si.sweep(scene, vary="impactor.mass", start=1, stop=2, points=3, solver="analytic")
    assert "t_max" in str(e.value)
    assert issubclass(si.SolverError, RuntimeError)


def test_docstrings_and_stubs():
    assert "JSON record" in si.run.__doc__ and si.sweep.__doc__ and si.critical.__doc__
    assert (Path(si.__file__).parent / "__init__.pyi").is_file()


def test_critical_equals_cli():
    path = SCENES / "bounded_canonical.toml"
    expected = json.loads(cli("critical", path, "--vary", "impactor.mass", "--from", "0",
                              "--to", "12", "--solver", "analytic", "--samples", "61",
                              "--json"))
    got = si.critical(si.Scene.from_toml(path), vary="impactor.mass", start=0, stop=12,
                      solver="analytic", samples=61)
    assert len(got) == len(expected) >= 2
    for row, e in zip(got, expected):
        for c in got.dtype.names:
            assert row[c] == e[c], c


def csv_rows(text):
    return [l for l in text.splitlines() if not l.startswith("#")]


def test_sweep_equals_cli(tmp_path):
    path = SCENES / "bounded_canonical.toml"
    cli("sweep", path, "--vary", "impactor.mass", "--from", "0", "--to", "12", "--points", "41",
        "--solver", "analytic", "--output", tmp_path / "s")
    text = (tmp_path / "s" / "sweep.csv").read_text()
    scene = si.Scene.from_toml(path)
    kw = dict(vary="impactor.mass", start=0, stop=12, points=41, solver="analytic")
    assert csv_rows(si.sweep(scene, csv=True, **kw)) == csv_rows(text)
    arr = si.sweep(scene, **kw)
    assert arr.dtype.names[:6] == ("impactor.mass", "x", "segment", "duration", "ended",
                                   "velocity_ratio")
    assert "normal_velocity" in arr.dtype.names
    assert len(arr) == len([l for l in csv_rows(text)[1:] if l])
    assert arr["segment"].max() >= 1  # jumps found, their bracket ends are rows
    np.testing.assert_array_equal(si.sweep(scene, jobs=2, **kw), arr)


def test_grid_equals_cli(tmp_path):
    grid = ["string.support_stiffness=log:1e-2:1e2:3", "impactor.angle_deg=0:80:3"]
    cli("sweep", "--grid", grid[0], "--grid", grid[1], "--output", tmp_path / "g")
    text = (tmp_path / "g" / "sweep.csv").read_text()
    assert csv_rows(si.sweep(si.Scene(), grid=grid, csv=True)) == csv_rows(text)
    arr = si.sweep(si.Scene(), grid=grid)
    assert arr.dtype.names[:4] == ("string.support_stiffness", "impactor.angle_deg", "ended",
                                   "end_reason")
    assert len(arr) == 9 and set(arr["end_reason"]) == {"force_zero"}


def test_frames_carry_the_csv_columns():
    import pandas as pd  # scripts/setup.sh installs python3-pandas: a missing one fails here
    grid = ["string.support_stiffness=log:1e-2:1e2:3", "impactor.angle_deg=0:80:3"]
    arr = si.sweep(si.Scene(), grid=grid)
    df = si.sweep(si.Scene(), grid=grid, as_frame=True)
    assert isinstance(df, pd.DataFrame)
    assert tuple(df.columns) == arr.dtype.names
    np.testing.assert_array_equal(df["duration"].to_numpy(), arr["duration"])
    crit = si.critical(si.Scene.from_toml(SCENES / "bounded_canonical.toml"), vary="impactor.mass",
                       start=0, stop=12, solver="analytic", tol=1e-10, as_frame=True)
    assert isinstance(crit, pd.DataFrame) and len(crit) >= 2


def test_threads_solve_in_parallel(capsys):
    """The GIL is released during a solve: two solves in two threads overlap in time. The
    timing ratio is printed, not asserted (no timed tests for speed goals)."""
    kw = dict(solver="moc", resolution=1500)
    t0 = time.monotonic()
    one = si.run(si.Scene(), **kw)
    single = time.monotonic() - t0
    stamps = {}

    def work(name):
        a = time.monotonic()
        r = si.run(si.Scene(), **kw)
        stamps[name] = (a, time.monotonic(), r)

    threads = [threading.Thread(target=work, args=(n,)) for n in "ab"]
    t0 = time.monotonic()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    both = time.monotonic() - t0
    (a0, a1, ra), (b0, b1, rb) = stamps["a"], stamps["b"]
    overlap = min(a1, b1) - max(a0, b0)
    assert overlap > 0.5 * min(a1 - a0, b1 - b0), (a0, a1, b0, b1)
    assert ra.duration == rb.duration == one.duration
    with capsys.disabled():
        print(f"\n[threads] one solve {single:.3f} s, two in two threads {both:.3f} s: "
              f"ratio {both / single:.2f}")


def test_dask_sweep_equals_serial(monkeypatch, capsys):
    import distributed  # python3-distributed (scripts/setup.sh): required, not skipped
    # The workers are processes: they import stringimpact from the PYTHONPATH they inherit.
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(
        [str(Path(si.__file__).parent.parent)] + os.environ.get("PYTHONPATH", "").split(
            os.pathsep)))
    scene = si.Scene.from_toml(SCENES / "bounded_canonical.toml")
    kw = dict(vary="impactor.mass", start=0, stop=12, points=41, solver="analytic", csv=True)
    t0 = time.monotonic()
    serial = si.sweep(scene, **kw)
    t_serial = time.monotonic() - t0
    grid = ["string.support_stiffness=log:1e-2:1e2:3", "impactor.angle_deg=0:80:3"]
    times = {}
    for n in (1, 2):
        with distributed.LocalCluster(n_workers=n, processes=True, threads_per_worker=1,
                                      dashboard_address=None) as cluster, \
                distributed.Client(cluster) as client:
            t0 = time.monotonic()
            assert si.sweep(scene, client=client, **kw) == serial
            times[n] = time.monotonic() - t0
            if n == 2:
                # progress=True counts the futures as they complete: the same rows.
                assert si.sweep(scene, client=client, progress=True, **kw) == serial
                assert csv_rows(si.sweep(si.Scene(), grid=grid, client=client, csv=True)) == \
                    csv_rows(si.sweep(si.Scene(), grid=grid, csv=True))
    with capsys.disabled():
        print(f"\n[dask] sweep of 41 points: serial {t_serial:.3f} s, 1 worker {times[1]:.3f} s, "
              f"2 workers {times[2]:.3f} s")


def test_gil_released_during_a_solve():
    """A Python thread keeps running while the main thread solves. Held for the solve, the GIL
    would stop it for the whole solve: its longest pause would be about the solve's wall time.
    Released, its pauses are the interpreter's switch interval and the OS's time slices."""
    stop = threading.Event()
    state = {"last": None, "gap": 0.0, "n": 0}

    def spin():
        while not stop.is_set():
            now = time.monotonic()
            if state["last"] is not None:
                state["gap"] = max(state["gap"], now - state["last"])
            state["last"] = now
            state["n"] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        while state["n"] < 10:
            time.sleep(0.001)
        state["gap"] = 0.0
        t0 = time.monotonic()
        _core = si._core
        r = _core.run(si.Scene()._s, "moc", None, 2500, False)  # no Python code around it
        wall = time.monotonic() - t0
        gap = state["gap"]
    finally:
        stop.set()
        t.join()
    assert r.to_dict()["solver"] == "moc"
    assert wall > 0.05
    assert gap < 0.5 * wall, (gap, wall)


def test_compliant_head_matches_the_cli_and_carries_the_compression():
    """[contact] law = "hertz" from Python (with_ and a dict) answers as the CLI does, and the
    trace gains the compression column (issue 27)."""
    sets = {"contact.law": "hertz", "contact.stiffness": 100, "contact.exponent": 1.5}
    r = si.run(si.Scene.from_toml(SCENES / "default.toml").with_(**sets), tol=1e-6, trace=True)
    rec = r.to_dict()
    want = json.loads(cli("run", SCENES / "default.toml", "--json", "--tol", "1e-6",
                          *sum((["--set", f"{k}={json.dumps(v)}"] for k, v in sets.items()), [])))
    assert rec["contact"]["duration"] == want["contact"]["duration"]
    assert rec["contact"]["max_force"] == want["contact"]["max_force"] > 0
    assert rec["scene"]["contact"] == {"law": "hertz", "stiffness": 100.0, "exponent": 1.5,
                                       "damping": 0.0, "hold": False}
    assert rec["accuracy"]["error_estimate"] <= 1e-6
    assert list(r.trace_array().dtype.names)[-1] == "compression"
    comp = r.trace["compression"]
    assert comp[0] == 0 and comp[-1] == 0
    assert abs(comp.max() - rec["contact"]["max_compression"]) < 1e-3 * comp.max()
    with pytest.raises(ValueError, match="contact.stiffness"):
        si.Scene.from_toml(SCENES / "default.toml").with_(**{"contact.stiffness": 5})


def test_a_guided_head_stays_at_x0_and_a_free_one_slides():
    """impactor.path = "prescribed" from Python: off the middle of a string with ends a guided
    compliant head keeps l' = 0 and agrees with the exact delay ODE (analytic); the free head
    slides once the nearer end's reflection reaches it, and analytic refuses it."""
    sets = {"string.support_stiffness": 0, "string.left_end": -1, "string.right_end": 1,
            "impactor.position": 0.3, "impactor.angle_deg": 0, "run.t_max": 20,
            "contact.law": "hertz", "contact.stiffness": 50, "contact.exponent": 1.5}
    free = si.Scene.from_toml(SCENES / "default.toml").with_(**sets)
    guided = free.with_(**{"impactor.path": "prescribed"})
    exact = si.run(guided, solver="analytic").to_dict()
    moc = si.run(guided, solver="moc", tol=1e-6).to_dict()
    assert moc["scene"]["impactor"]["path"] == "prescribed"
    assert moc["contact"]["tangential_velocity"] == 0
    err = abs(moc["contact"]["duration"] - exact["contact"]["duration"]) / exact["contact"]["duration"]
    assert err <= moc["accuracy"]["error_estimate"] + exact["accuracy"]["error_estimate"]
    slid = si.run(free, solver="moc", tol=1e-6).to_dict()
    assert slid["scene"]["impactor"]["path"] == "free"
    assert slid["contact"]["tangential_velocity"] < -0.1
    with pytest.raises(Exception, match="free path"):
        si.run(free, solver="analytic")


def test_a_moving_force_from_python_matches_its_steady_state():
    """A massless moving force (issue 28) from Python: scenes/moving_force.toml at v/a = 0.5 and
    0.9 with a long run; the deflection under the load approaches -P/(2 sqrt(kT(1 - v^2/a^2)))
    (the record's steady_state_deflection) within the decaying oscillation of int J0, and the
    largest deflection is the transient's, 1.4703 times the steady state (int_0^j01 J0)."""
    base = si.Scene.from_toml(SCENES / "moving_force.toml").with_(**{"run.t_max": 2000})
    for v in (0.5, 0.9):
        rec = si.run(base.with_(**{"impactor.tangential_speed": v}), solver="analytic").to_dict()
        c = rec["contact"]
        steady = -1 / (2 * (1 - v * v) ** 0.5)
        assert c["end_reason"] == "t_max" and not c["ended"]
        assert abs(c["steady_state_deflection"] - steady) < 1e-14
        assert abs(c["state_at_t_max"]["deflection"] - steady) < 0.05 * abs(steady)
        assert abs(c["max_deflection"] / steady - 1.4703003) < 1e-6
        assert rec["scene"]["impactor"]["force"] == 1.0 and rec["scene"]["impactor"]["mass"] == 0
