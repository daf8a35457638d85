"""Solvers from plugins in Python (issue 25): si.load_plugin, si.plugins, si.PluginError,
STRINGIMPACT_PLUGINS on import, plugin solvers in si.solvers / si.run / si.sweep, and a Dask
sweep that ships the plugin to its workers. The plugins are the CLI test's (app/tests/plugins,
app/tests/plugins_test.sh): STRINGIMPACT_TEST_PLUGIN_DIR (set by the ctest test `python`),
default build/app/tests/plugins.

A loaded plugin stays loaded for the life of the process, and the other test files compare
si.solvers() with the CLI's list of built-in solvers; so in the pytest process that runs them
all, this file has one test, which runs this file again in a pytest process of its own
(STRINGIMPACT_PLUGIN_TESTS_CHILD=1), where the real tests below run, in file order, sharing
what they load."""

import json
import math
import os
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

import stringimpact as si
from records import compare

CHILD = os.environ.get("STRINGIMPACT_PLUGIN_TESTS_CHILD") == "1"
SRC = Path(os.environ.get("STRINGIMPACT_SOURCE_DIR") or Path(__file__).resolve().parents[2])
CLI = os.environ.get("STRINGIMPACT_CLI", str(SRC / "build" / "stringimpact"))
PLUGINS = Path(os.environ.get("STRINGIMPACT_TEST_PLUGIN_DIR") or
               SRC / "build" / "app" / "tests" / "plugins").resolve()


def lib(case):
    return str(PLUGINS / f"libtest_plugin_{case}.so")


if not CHILD:
    def test_plugins_in_a_process_of_their_own(capsys):
        env = dict(os.environ, STRINGIMPACT_PLUGIN_TESTS_CHILD="1")
        env.pop("STRINGIMPACT_PLUGINS", None)
        t0 = time.monotonic()
        p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                            __file__], env=env, capture_output=True, text=True, timeout=240)
        wall = time.monotonic() - t0
        assert p.returncode == 0, p.stdout[-8000:] + p.stderr[-4000:]
        last = [l for l in p.stdout.splitlines() if l.strip()][-1]
        with capsys.disabled():
            print(f"\n[plugins] {last} (child process, {wall:.1f} s)")


def child_only(f):
    """A test of the child process only (the module docstring): None in the parent, where
    pytest then does not collect it."""
    return f if CHILD else None


def solver_names():
    return [s.name for s in si.solvers()]


K0 = {"string.support_stiffness": 0, "run.t_max": 5}  # h = 0: the contact never ends


def quiet(f, *a, **kw):
    """f(*a, **kw) without the StringImpactWarning of a contact that never ends."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", si.StringImpactWarning)
        return f(*a, **kw)


# ---- bad plugins: PluginError "plugin 'PATH': REASON", nothing registered ------------------

def _text_file(tmp):
    p = tmp / "text.so"
    p.write_text("not a shared library\n")
    return str(p)


BAD = [
    ("missing file", lambda tmp: str(tmp / "missing.so"), "cannot open: No such file or directory"),
    ("a directory", lambda tmp: str(PLUGINS), "is a directory, not a shared library"),
    ("a text file", _text_file, "not a loadable shared library: "),
    ("no entry point", lambda tmp: lib("no_entry"), "no entry point 'stringimpact_plugin_entry'"),
    ("another plugin ABI", lambda tmp: lib("abi"), "built for plugin ABI 999, stringimpact "),
    ("another version", lambda tmp: lib("version"),
     "built for stringimpact 0.0.0-other; this is stringimpact "),
    ("registration throws", lambda tmp: lib("throws"),
     "its registration threw: the test plugin refuses to register"),
    ("name of a built-in", lambda tmp: lib("moc"),
     "solver 'moc': the name is taken by a built-in solver"),
    ("no name", lambda tmp: lib("noname"), "a solver without a name"),
    ("negative order", lambda tmp: lib("order"),
     "solver 'plugin-order': traits.order = -1: an order must be positive and finite"),
    ("no solver", lambda tmp: lib("none"), "it registered no solver"),
]


@child_only
@pytest.mark.parametrize("name,make,reason", BAD, ids=[b[0] for b in BAD])
def test_bad_plugin_raises_plugin_error(tmp_path, name, make, reason):
    path = make(tmp_path)
    before, loaded = solver_names(), si.plugins()
    with pytest.raises(si.PluginError) as e:
        si.load_plugin(path)
    msg = str(e.value)
    assert msg.startswith(f"plugin '{path}': ") and reason in msg, msg
    assert isinstance(e.value, ValueError)
    assert solver_names() == before and si.plugins() == loaded  # all or none


@child_only
def test_good_then_good2_name_taken_by_another_plugin():
    good = si.load_plugin(lib("good"))
    with pytest.raises(si.PluginError) as e:
        si.load_plugin(lib("good2"))
    want = (f"plugin '{lib('good2')}': solver 'plugin-fixed': the name is taken by plugin "
            f"'{good['file']}'")
    assert str(e.value) == want  # another build: not "the same library, loaded twice"
    assert [p["file"] for p in si.plugins()].count(good["file"]) == 1


@child_only
def test_the_same_library_through_a_link_is_loaded_twice(tmp_path):
    link = tmp_path / "link.so"
    link.symlink_to(lib("good"))
    si.load_plugin(lib("good"))
    with pytest.raises(si.PluginError) as e:
        si.load_plugin(str(link))
    assert str(e.value).startswith(f"plugin '{link}': solver 'plugin-fixed': the name is taken")
    assert str(e.value).endswith("(the same library, loaded twice)")


# ---- a good plugin -------------------------------------------------------------------------

@child_only
def test_load_plugin_is_idempotent(monkeypatch):
    info = si.load_plugin(lib("good"))
    assert info == {"name": "test_plugin", "version": "unversioned",
                    "digest": info["digest"], "file": lib("good"),
                    "stringimpact": si.__version__, "solvers": ["plugin-fixed"]}
    assert info["digest"].startswith("fnv1a64:") and len(info["digest"]) == 8 + 16
    assert si.load_plugin(Path(lib("good"))) == info  # a PathLike, the same file again
    monkeypatch.chdir(PLUGINS)
    assert si.load_plugin("libtest_plugin_good.so") == info  # relative: the same file
    assert [p for p in si.plugins() if p["file"] == info["file"]] == [info]
    assert solver_names().count("plugin-fixed") == 1


@child_only
def test_solvers_list_the_plugin_with_its_origin():
    si.load_plugin(lib("good"))
    infos = si.solvers()
    by = {s.name: s for s in infos}
    assert by["plugin-fixed"].origin == lib("good")
    assert by["plugin-fixed"].to_dict()["origin"] == lib("good")
    assert by["plugin-fixed"].exact and by["plugin-fixed"].supports(si.Scene())
    assert not by["plugin-fixed"].to_dict()["default"]
    for s in infos:
        if s.name not in ("plugin-fixed", "h0-euler", "plugin-nan"):
            assert s.origin == "built-in", (s.name, s.origin)


@child_only
@pytest.mark.parametrize("overrides", [{}, {"string.support_stiffness": 0},
                                       {"impactor.angle_deg": 0}])
def test_auto_never_takes_the_plugins_solver(overrides):
    si.load_plugin(lib("good"))
    r = quiet(si.run, si.Scene().with_(**overrides))
    assert r.solver != "plugin-fixed" and r.solver_choice == "auto" and r.plugin is None
    rows = si.sweep(si.Scene(), vary="impactor.angle_deg", start=10, stop=80, points=3,
                    csv=True)
    assert "plugin-fixed" not in rows


@child_only
def test_a_named_plugin_solver_runs_and_its_record_names_the_plugin():
    info = si.load_plugin(lib("good"))
    r = si.run(si.Scene(), solver="plugin-fixed")
    assert r.solver == "plugin-fixed" and r.solver_choice == "user"
    assert r.duration == si.Scene().value("run.t_max") / 2
    want = {k: info[k] for k in ("name", "version", "digest", "file")}
    assert r.plugin == want and r.to_dict()["plugin"] == want


def end_state(rec):
    """The state at the end of a record (app/tests/agree_with_analytic.py): the contact's end,
    or t_max where it did not end."""
    c = rec["contact"]
    if c["ended"]:
        return {"time": c["duration"], **{k: c[k] for k in
                ("normal_velocity", "tangential_velocity", "slide", "deflection")}}
    return c["state_at_t_max"]


def agree(x, y, scene, e1, e2):
    """The largest difference of two end states in their summary scales (t, V0, V0 t, V0 mu)
    and the bound: the sum of the two estimates plus 1e-12 (agree_with_analytic.py)."""
    mu, v0 = scene.mass_ratio_time, scene.value("impactor.speed")
    t = max(y["time"], 1e-3 * mu)
    scales = {"time": t, "normal_velocity": v0, "tangential_velocity": v0, "slide": v0 * t,
              "deflection": v0 * mu}
    d = max(abs(x[k] - y[k]) / s for k, s in scales.items())
    return d, e1 + e2 + 1e-12


@child_only
def test_h0_euler_agrees_with_analytic_and_the_cli():
    info = si.load_plugin(lib("h0_euler"))
    assert info["solvers"] == ["h0-euler"] and info["version"] == "1.0"
    k0 = si.Scene().with_(**K0)
    with pytest.warns(si.StringImpactWarning, match="never ends"):
        mine = si.run(k0, solver="h0-euler")
    exact = quiet(si.run, k0, solver="analytic")
    assert not mine.ended and not exact.ended and mine.state_at_t_max is not None
    d, bound = agree(end_state(mine.to_dict()), end_state(exact.to_dict()), k0,
                     mine.error_estimate, exact.error_estimate)
    assert d <= bound, (d, bound)
    assert mine.plugin == {k: info[k] for k in ("name", "version", "digest", "file")}
    # The CLI's record, with the same plugin: key for key.
    p = subprocess.run([CLI, "--plugin", lib("h0_euler"), "run", "--solver", "h0-euler",
                        "--set", "string.support_stiffness=0", "--set", "run.t_max=5",
                        "--json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    compare(mine.to_dict(), json.loads(p.stdout))
    with pytest.raises(ValueError, match="does not support this scene"):
        si.run(si.Scene(), solver="h0-euler")  # k = 1: refused by its supports()


@child_only
def test_a_plugin_solver_that_throws_raises_solver_error():
    si.load_plugin(lib("h0_euler"))
    k0 = si.Scene().with_(**K0)
    with pytest.raises(si.SolverError, match="no field u"):
        si.run(k0, solver="h0-euler", snapshots=[1.0])  # h0-euler's solve throws
    # A one-key sweep cannot scan a contact that never ends (the grid keeps its state).
    with pytest.raises(si.SolverError, match="never ends"):
        si.sweep(k0, vary="impactor.angle_deg", start=10, stop=80, points=3,
                 solver="h0-euler")


@pytest.fixture(scope="module")
def nan_copy(tmp_path_factory):
    """libtest_plugin_nonfinite.so copied to a temporary file, loaded (plugin-nan)."""
    path = tmp_path_factory.mktemp("plugins") / "libnan_copy.so"
    shutil.copyfile(lib("nonfinite"), path)
    return si.load_plugin(str(path))


@child_only
def test_plugin_nan_raises_solver_error(nan_copy):
    with pytest.raises(si.SolverError) as e:
        si.run(si.Scene(), solver="plugin-nan")
    assert str(e.value).startswith("solver 'plugin-nan' produced a bad outcome: non-finite")
    with pytest.raises(si.SolverError, match="non-finite contact duration"):
        si.sweep(si.Scene(), vary="impactor.angle_deg", start=10, stop=80, points=3,
                 solver="plugin-nan")


# ---- grids, serially, on threads and on Dask ------------------------------------------------

GRID = ["impactor.angle_deg=10:80:15"]  # 15 points, 5 degrees apart


def rows_of(text):
    """sweep.csv's rows (the comment lines left out)."""
    return [l for l in text.splitlines() if not l.startswith("#")]


@pytest.fixture(scope="module")
def client():
    import distributed  # python3-distributed (scripts/setup.sh): required, not skipped
    # The workers are processes: they import stringimpact from the PYTHONPATH they inherit,
    # and no STRINGIMPACT_PLUGINS (the child's environment has none): what they load is what
    # the sweeps ship.
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PYTHONPATH", os.pathsep.join(
            [str(Path(si.__file__).parent.parent)] + os.environ.get("PYTHONPATH", "").split(
                os.pathsep)))
        mp.delenv("STRINGIMPACT_PLUGINS", raising=False)
        with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                      dashboard_address=None) as cluster, \
                distributed.Client(cluster) as c:
            yield c


@child_only
def test_grid_with_h0_euler_serial_threads_and_dask(client, capsys):
    info = si.load_plugin(lib("h0_euler"))
    k0 = si.Scene().with_(**K0)
    # A built-in on Dask: nothing shipped, nothing loaded on the workers.
    exact = quiet(si.sweep, k0, grid=GRID, solver="analytic", csv=True)
    assert quiet(si.sweep, k0, grid=GRID, solver="analytic", client=client, csv=True) == exact
    assert list(client.run(si.plugins).values()) == [[], []]

    t0 = time.monotonic()
    serial = quiet(si.sweep, k0, grid=GRID, solver="h0-euler", csv=True)
    t_serial = time.monotonic() - t0
    assert rows_of(quiet(si.sweep, k0, grid=GRID, solver="h0-euler", jobs=2, csv=True)) == \
        rows_of(serial)
    t0 = time.monotonic()
    on_dask = quiet(si.sweep, k0, grid=GRID, solver="h0-euler", client=client, csv=True)
    t_dask = time.monotonic() - t0
    assert rows_of(on_dask) == rows_of(serial)
    # Each worker loaded the plugin the tasks named: the same file, the same build.
    for worker, loaded in client.run(si.plugins).items():
        assert [p["digest"] for p in loaded if p["file"] == info["file"]] == \
            [info["digest"]], worker

    # The rows: the contact never ends (ended 0, no duration), and the state at t_max agrees
    # with the exact solver's within the two estimates.
    mine = quiet(si.sweep, k0, grid=GRID, solver="h0-euler")
    ref = quiet(si.sweep, k0, grid=GRID, solver="analytic")
    assert len(mine) == len(ref) == 15
    assert (mine["ended"] == 0).all() and all(math.isnan(x) for x in mine["duration"])
    assert (mine["impactor.angle_deg"] == ref["impactor.angle_deg"]).all()
    t_max = k0.value("run.t_max")
    worst = 0.0
    for a, b in zip(mine, ref):
        state = [{"time": t_max, **{k: r[k] for k in ("normal_velocity", "tangential_velocity",
                                                      "slide", "deflection")}} for r in (a, b)]
        d, bound = agree(*state, k0, a["error_estimate"], b["error_estimate"])
        assert d <= bound, (a["impactor.angle_deg"], d, bound)
        worst = max(worst, d / bound)
    with capsys.disabled():
        print(f"\n[plugins] h0-euler grid of 15 points: serial {1e3 * t_serial:.1f} ms, Dask "
              f"(2 workers) {1e3 * t_dask:.1f} ms; largest difference from analytic "
              f"{worst:.2g} of the bound")


@child_only
def test_a_worker_with_another_build_raises_plugin_error(client, nan_copy):
    path = nan_copy["file"]
    # Another build at the same path (a new file renamed over it: the loaded one, mapped by
    # this process, is not touched).
    other = path + ".new"
    shutil.copyfile(path, other)
    with open(other, "ab") as f:
        f.write(b"\0")
    os.replace(other, path)
    with pytest.raises(si.PluginError) as e:
        si.load_plugin(path)  # here: the bytes changed since it was loaded
    assert str(e.value).startswith(f"plugin '{path}': its bytes changed since it was loaded")
    # The workers have not loaded it: each finds the new bytes, not the digest shipped.
    with pytest.raises(si.PluginError) as e:
        si.sweep(si.Scene(), grid=GRID, solver="plugin-nan", client=client)
    msg = str(e.value)
    assert msg.startswith(f"plugin '{path}': the file here has digest "), msg
    assert f", not {nan_copy['digest']} (the one loaded where the sweep started)" in msg
    assert list(client.run(si.plugins).values()) != [] and all(
        p["file"] != path for loaded in client.run(si.plugins).values() for p in loaded)


# ---- STRINGIMPACT_PLUGINS on import ----------------------------------------------------------

def _import(value):
    env = dict(os.environ, STRINGIMPACT_PLUGINS=value)
    code = ("import json\n"
            "try:\n"
            "    import stringimpact as si\n"
            "except ValueError as e:\n"
            "    print(type(e).__name__, e)\n"
            "    raise\n"
            "print(json.dumps([[p['file'], p['solvers']] for p in si.plugins()]))\n"
            "print(json.dumps([s.name for s in si.solvers()][-2:]))\n")
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True)


@child_only
def test_stringimpact_plugins_on_import(tmp_path):
    p = _import(f"{lib('good')}::{lib('h0_euler')}:")  # empty parts skipped
    assert p.returncode == 0, p.stderr
    files, last = (json.loads(l) for l in p.stdout.splitlines())
    assert files == [[lib("good"), ["plugin-fixed"]], [lib("h0_euler"), ["h0-euler"]]]
    assert last == ["plugin-fixed", "h0-euler"]
    assert _import("").returncode == 0 and _import("::").stdout.splitlines()[0] == "[]"

    missing = str(tmp_path / "missing.so")
    p = _import(f"{lib('good')}:{missing}")
    assert p.returncode != 0
    want = f"plugin '{missing}': cannot open: No such file or directory"
    assert p.stdout.startswith(f"PluginError {want}"), p.stdout
    assert f"stringimpact._core.PluginError: {want}" in p.stderr, p.stderr
    assert "STRINGIMPACT_PLUGINS" in p.stderr  # the note: where the path came from
    p = _import(lib("moc"))
    assert p.returncode != 0 and "the name is taken by a built-in solver" in p.stdout
