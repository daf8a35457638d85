"""The package as Python users expect it: __version__, the record's values as
attributes, StringImpactWarning, FileNotFoundError, __all__ and a clean namespace,
_repr_html_, sweep(progress=True). Run by ctest (`python`) with the other tests."""

import os
import re
import subprocess
import sys
import types
import warnings
from pathlib import Path

import pytest

import stringimpact as si

SRC = Path(os.environ.get("STRINGIMPACT_SOURCE_DIR") or Path(__file__).resolve().parents[2])
CLI = os.environ.get("STRINGIMPACT_CLI", str(SRC / "build" / "stringimpact"))
SCENES = SRC / "scenes"

# A tolerance moc cannot reach on the default scene (its estimate stops near 8e-13), cheap.
UNMET = dict(solver="moc", tol=1e-13)


def test_version_is_the_projects():
    text = (SRC / "CMakeLists.txt").read_text()
    version = re.search(r"project\(stringimpact\s+VERSION\s+([0-9.]+)", text).group(1)
    assert si.__version__ == version
    out = subprocess.run([CLI, "--version"], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["stringimpact", si.__version__]


def test_attributes_mirror_the_record():
    r = si.run(si.Scene().with_(**{"impactor.angle_deg": 30}))
    d = r.to_dict()
    sections = {"contact": ["ended", "end_reason", "duration", "normal_velocity",
                            "tangential_velocity", "slide", "restitution",
                            "reflection_angle_deg", "deflection", "state_at_t_max"],
                "dimensionless": ["beta", "tau_star", "tau_at_t_max", "z_star",
                                  "impact_angle_deg"],
                "accuracy": ["error_estimate", "requested_tol", "tolerance_met"],
                "diagnostics": ["energy_drift", "wave_momentum_drift"],
                "cost": ["wall_seconds", "resolution"]}
    for sec, keys in sections.items():
        assert getattr(r, sec) == d[sec]  # the sections as dicts
        for k in keys:
            assert getattr(r, k) == d[sec][k], k
    assert r.error_method == d["accuracy"]["method"]
    assert (r.solver, r.solver_choice) == (d["solver"], d["solver_choice"])
    assert r.contacts == d["contacts"] and r.contacts_complete == d["contacts_complete"]
    assert r.tolerance_met is True and r.ended is True
    assert r.state_at_t_max is None and r.tau_at_t_max is None  # it ended: t* is there
    assert r.trace_level is None and d["trace_level"] is None  # no trace kept
    # The dict-style access stays.
    assert r.contact["restitution"] == r.restitution == d["contact"]["restitution"]
    assert r.duration == d["contact"]["duration"]
    # Read-only, and copies: changing them does not change the record.
    with pytest.raises(AttributeError):
        r.tau_star = 1.0
    r.contact["restitution"] = -1
    assert r.restitution == d["contact"]["restitution"]
    assert "energy restitution" in type(r).restitution.__doc__


def test_no_warning_when_all_is_well():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = si.run(si.Scene())
        si.sweep(si.Scene.from_toml(SCENES / "bounded_canonical.toml"), vary="impactor.mass",
                 start=1, stop=2, points=3, solver="analytic")
    assert r.tolerance_met


def test_warning_when_the_tolerance_is_not_met():
    with pytest.warns(si.StringImpactWarning, match="tolerance was not met") as w:
        r = si.run(si.Scene(), **UNMET)
    assert len(w) == 1 and w[0].filename == __file__  # points at the caller
    assert r.tolerance_met is False
    assert issubclass(si.StringImpactWarning, UserWarning)


def test_warning_when_the_contact_did_not_end():
    with pytest.warns(si.StringImpactWarning, match=r"had not ended at t_max = 1\b") as w:
        r = si.run(si.Scene().with_(**{"run.t_max": 1.0}), solver="moc")
    assert len(w) == 1 and w[0].filename == __file__  # points at the caller
    assert str(w[0].message).startswith("the contact had not ended at t_max = 1 (run.t_max")
    assert r.ended is False and r.end_reason == "t_max"
    # No t*: None, as the record's null; the state where the run stopped under its own name.
    assert r.tau_star is None and r.duration is None
    d = r.to_dict()
    assert d["dimensionless"]["tau_star"] is None and d["contact"]["duration"] is None
    s = r.state_at_t_max
    assert abs(s["time"] - 1.0) < 1e-12 and abs(r.tau_at_t_max - 1.0) < 1e-12  # mu = 1 here
    assert s["restitution"] == r.restitution and s["normal_velocity"] == r.normal_velocity
    assert s == d["contact"]["state_at_t_max"]
    assert "tau_at_t_max" in r._repr_html_()


def test_contact_warning_equals_the_clis(tmp_path):
    """The same text as `stringimpact run`'s stderr line, and -W error makes it an exception."""
    p = subprocess.run([CLI, "run", "--set", "run.t_max=0.5", "--json"], capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stderr
    prefix = "stringimpact: warning: "
    line = p.stderr.strip()
    assert line.startswith(prefix + "the contact had not ended at t_max = 0.5 "), p.stderr
    with pytest.warns(si.StringImpactWarning) as w:
        si.run(si.Scene().with_(**{"run.t_max": 0.5}))
    assert [str(x.message) for x in w] == [line[len(prefix):]]
    code = ("import stringimpact as si\n"
            "si.run(si.Scene().with_(**{'run.t_max': 0.5}))\n"
            "print('no exception')\n")
    p = subprocess.run([sys.executable, "-W", "error::stringimpact.StringImpactWarning", "-c",
                        code], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 1, p.stdout + p.stderr
    assert "stringimpact.StringImpactWarning: the contact had not ended at t_max = 0.5" \
        in p.stderr
    assert "no exception" not in p.stdout


def test_trace_level_names_the_traces_run():
    """The trace is one run, not extrapolated: the record says which (its resolution is the
    run's), and how far its end is from the (extrapolated) summary."""
    r = si.run(si.Scene(), solver="moc", trace=True)
    t = r.trace_level
    assert t == r.to_dict()["trace_level"]
    assert t["resolution"] == r.resolution == r.cost["resolution"]
    assert t["extrapolated"] is False and "not extrapolated" in t["description"]
    assert 0 < t["difference_from_summary"] < 1e-3  # one level: ~4e-5 at the default tol
    assert abs(r.trace["t"][-1] - r.duration) / r.duration < 10 * t["difference_from_summary"]
    fixed = si.run(si.Scene(), solver="moc", resolution=16, trace=True)
    assert fixed.trace_level["resolution"] == 16 == fixed.resolution
    assert fixed.trace_level["difference_from_summary"] == 0  # the summary is that run


@pytest.mark.parametrize("kw", [
    dict(vary="impactor.angle_deg", start=0, stop=60, points=5),
    dict(grid=["impactor.angle_deg=0:60:5"]),
])
def test_one_warning_for_a_sweep(kw):
    with pytest.warns(si.StringImpactWarning) as w:
        rows = si.sweep(si.Scene(), **kw, **UNMET)
    assert len(w) == 1
    assert f"not met at {len(rows)} of {len(rows)} points" in str(w[0].message)


@pytest.mark.parametrize("option", ["-W", "PYTHONWARNINGS", "-W, found late"])
def test_W_error_makes_it_an_exception(option, tmp_path):
    """"found late": the package is not importable when Python reads -W (as for one in
    dist-packages, which site.py adds after): Python drops the option, the package applies it."""
    late = option.endswith("late")
    code = ((f"import sys; sys.path.insert(0, {str(Path(si.__file__).parent.parent)!r})\n"
             if late else "") +
            "import stringimpact as si\n"
            f"si.run(si.Scene(), solver={UNMET['solver']!r}, tol={UNMET['tol']!r})\n"
            "print('no exception')\n")
    env = dict(os.environ)
    if late:
        env.pop("PYTHONPATH", None)
    spec = "error::stringimpact.StringImpactWarning"
    args = [sys.executable] + (["-W", spec] if option != "PYTHONWARNINGS" else []) + ["-c", code]
    if option == "PYTHONWARNINGS":
        env["PYTHONWARNINGS"] = spec
    p = subprocess.run(args, capture_output=True, text=True, env=env, cwd=tmp_path)
    assert p.returncode == 1, p.stdout + p.stderr
    assert ("Invalid -W option ignored" in p.stderr) == late  # dropped by Python, or not
    assert "stringimpact.StringImpactWarning: the tolerance was not met" in p.stderr
    assert "no exception" not in p.stdout
    # Without the option: a warning on stderr, and the run goes on.
    env.pop("PYTHONWARNINGS", None)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       cwd=tmp_path)
    assert p.returncode == 0 and "no exception" in p.stdout, p.stderr
    assert "StringImpactWarning: the tolerance was not met" in p.stderr


def test_missing_scene_file(tmp_path):
    missing = tmp_path / "nosuch.toml"
    with pytest.raises(FileNotFoundError) as e:
        si.Scene.from_toml(missing)
    assert str(missing) in str(e.value) and e.value.filename == str(missing)
    assert not isinstance(e.value, ValueError)
    with pytest.raises(FileNotFoundError):
        si.run(str(missing))
    with pytest.raises(IsADirectoryError):
        si.Scene.from_toml(tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_text("[string]\ndensity = -1\n")
    with pytest.raises(ValueError):  # a file that is there but wrong: still ValueError
        si.Scene.from_toml(bad)


def test_all_and_a_clean_namespace():
    public = {n for n in dir(si) if not n.startswith("_")}
    assert public == set(si.__all__) - {"__version__"}, public ^ set(si.__all__)
    for name in si.__all__:
        assert hasattr(si, name), name
    for leaked in ("np", "os", "json", "math", "io", "Any", "Dict", "Optional", "Mapping",
                   "annotations", "warnings"):
        assert not hasattr(si, leaked), leaked
    ns = {}
    exec("from stringimpact import *", ns)
    assert {n for n in ns if n != "__builtins__"} == set(si.__all__)


def test_repr_html():
    r = si.run(si.Scene())
    h = r._repr_html_()
    assert h.startswith("<table>") and h.endswith("</table>")
    assert "tau_star" in h and f"{r.tau_star:.10g}" in h and "restitution" in h
    sc = si.Scene().with_(**{"impactor.angle_deg": 30})
    h = sc._repr_html_()
    assert h.startswith("<table>") and "impactor.angle_deg" in h and "<td>30</td>" in h
    # Text is escaped.
    assert si._html_table("<x>", ["a&b"], [("<script>",)]).count("<script>") == 0


SWEEP = dict(vary="impactor.mass", start=0, stop=12, points=21, solver="analytic")


def test_progress_with_tqdm(monkeypatch):
    bars = []

    class FakeTqdm:
        def __init__(self, total, **kw):
            self.total, self.n, self.closed = total, 0, False
            bars.append(self)

        def update(self, n=1):
            self.n += n

        def close(self):
            self.closed = True

    monkeypatch.setitem(sys.modules, "tqdm", types.SimpleNamespace(tqdm=FakeTqdm))
    scene = si.Scene.from_toml(SCENES / "bounded_canonical.toml")
    plain = si.sweep(scene, csv=True, **SWEEP)
    for jobs in (1, 2):
        assert si.sweep(scene, progress=True, jobs=jobs, csv=True, **SWEEP) == plain
    assert [(b.total, b.n, b.closed) for b in bars] == [(21, 21, True)] * 2
    si.sweep(si.Scene(), grid=["impactor.angle_deg=0:60:4", "impactor.mass=1:2:2"],
             progress=True)
    assert (bars[-1].total, bars[-1].n, bars[-1].closed) == (8, 8, True)


def test_progress_without_tqdm(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "tqdm", None)  # import tqdm raises ImportError
    scene = si.Scene.from_toml(SCENES / "bounded_canonical.toml")
    si.sweep(scene, progress=True, **SWEEP)
    err = capsys.readouterr().err
    assert err.endswith("sweep: 21/21 points\n") and err.startswith("\rsweep: 0/21 points")
    si.sweep(scene, **SWEEP)
    assert capsys.readouterr().err == ""  # progress=False: quiet


def test_stubs_name_the_new_api():
    stub = (Path(si.__file__).parent / "__init__.pyi").read_text()
    for name in ("__version__", "StringImpactWarning", "tau_star", "restitution",
                 "reflection_angle_deg", "slide", "error_estimate", "tolerance_met", "ended",
                 "_repr_html_", "progress", "__all__"):
        assert name in stub, name
