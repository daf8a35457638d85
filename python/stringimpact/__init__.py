"""stringimpact: a point mass striking a taut string, from Python.

The same C++ libraries as the ``stringimpact`` command-line program (built by pybind11 into
``stringimpact._core``), with the same scene files, solvers and records:

>>> import stringimpact as si
>>> r = si.run(si.Scene())              # the default scene, --solver auto
>>> r.tau_star, r.restitution           # the record's values as attributes
>>> r.to_dict()                         # == `stringimpact run --json`, key for key

Scenes: :meth:`Scene.from_toml`, :meth:`Scene.from_dict`, :meth:`Scene.with_`.
Verbs: :func:`run`, :func:`solvers`, :func:`critical`, :func:`sweep` (locally, or over a
Dask cluster with ``client=``). Solvers from plugins (shared libraries built with
stringimpact_add_plugin, as for `stringimpact --plugin LIB`): :func:`load_plugin`,
:func:`plugins`, and the ``STRINGIMPACT_PLUGINS`` paths, loaded on import. Bad input raises
``ValueError`` naming the key, a missing scene file ``FileNotFoundError``, a plugin that
cannot be loaded :class:`PluginError`; a solver failure raises :class:`SolverError`. A
tolerance not met or a contact that had not ended by run.t_max issues a
:class:`StringImpactWarning`.
Every solve releases the GIL. ``__version__`` is the project's version (the CLI's
``--version``)."""

from __future__ import annotations

# The namespace holds the API only (__all__): the modules used here are imported under
# private names, and the typing names only for type checkers (the annotations are strings).
import errno as _errno
import html as _html
import json as _json
import math as _math
import os as _os
import sys as _sys
import time as _time
import warnings as _warnings
from collections.abc import Mapping as _Mapping
from typing import TYPE_CHECKING as _TYPE_CHECKING

from . import _core

# NumPy is imported where it is used, not here: `python3 -W error::stringimpact.String...`
# imports this package before site.py has put dist-packages (NumPy's home) on sys.path.

if _TYPE_CHECKING:
    import os
    from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

    import numpy as np

__version__: str = _core.__version__
"""The project's version: the top-level CMakeLists.txt's ``project(stringimpact VERSION ...)``,
the same string as ``stringimpact --version``."""

SolverError = _core.SolverError

PluginError = _core.PluginError
PluginError.__doc__ = """A plugin that cannot be loaded (:func:`load_plugin`,
``STRINGIMPACT_PLUGINS``), or a plugin that a Dask worker has in another build: a ValueError
whose message is the CLI's "plugin 'PATH': REASON" (a missing file, not a shared library, no
entry point, built for another plugin ABI or stringimpact version, its registration threw, a
solver name taken, the file changed since it was loaded, ...). Nothing of a plugin that
fails is registered."""


class StringImpactWarning(UserWarning):
    """A result that is there but not what was asked for: the tolerance was not met (the
    error estimate is above ``tol``), or the contact had not ended by the scene's
    ``run.t_max`` (then there is no t*: ``Result.tau_star`` and ``Result.duration`` are None,
    and ``Result.state_at_t_max`` holds the state at t_max). The text is the CLI's stderr
    line ("the contact had not ended at t_max = ..."). Issued by :func:`run` and
    :func:`sweep` with :func:`warnings.warn`, so the :mod:`warnings` filters apply:
    ``python3 -W error::stringimpact.StringImpactWarning`` makes it an exception,
    ``warnings.simplefilter("ignore", stringimpact.StringImpactWarning)`` silences it."""


def _apply_warnoptions() -> None:
    """-W / PYTHONWARNINGS options naming StringImpactWarning, applied again here: Python
    resolves them before site.py runs, so for a package in dist-packages it prints
    "Invalid -W option ignored" and drops them."""
    names = ("stringimpact.StringImpactWarning", "StringImpactWarning")
    for opt in _sys.warnoptions:
        parts = [p.strip() for p in opt.split(":")]
        if len(parts) < 3 or parts[2] not in names or len(parts) > 5:
            continue
        parts += [""] * (5 - len(parts))
        action, message, _, module, lineno = parts
        actions = {"error", "ignore", "always", "default", "module", "once"}
        action = next((a for a in actions if action and a.startswith(action)), None)
        if action is None or (lineno and not lineno.isdigit()):
            continue
        _warnings.filterwarnings(action, message=_re_escape(message),
                                 category=StringImpactWarning,
                                 module=(_re_escape(module) + r"\Z") if module else "",
                                 lineno=int(lineno or 0))


def _re_escape(text: str) -> str:
    import re
    return re.escape(text)


_apply_warnoptions()

__all__ = ["__version__", "Scene", "Result", "SolverInfo", "SolverError", "PluginError",
           "StringImpactWarning", "run", "solvers", "critical", "sweep", "variable_keys",
           "load_plugin", "plugins", "TRACE_COLUMNS", "COMPLIANT_TRACE_COLUMN"]

TRACE_COLUMNS = ("t", "u0", "u0_dot", "l", "l_dot", "contact_force", "string_energy",
                 "point_energy")
"""The columns of timeseries.csv (`stringimpact run --output DIR`) and the keys of
Result.trace, in order. A compliant head ([contact] law = "hertz") adds a last column,
"compression" (COMPLIANT_TRACE_COLUMN)."""

COMPLIANT_TRACE_COLUMN = "compression"


# ---- scenes --------------------------------------------------------------------------------

def _toml_value(key: str, v: Any) -> str:
    """A Python value as TOML text (floats round-trip exact)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if _math.isnan(v):
            return "nan"
        if _math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _json.dumps(v)  # a TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(key, x) for x in v) + "]"
    if type(v).__module__ == "numpy" and hasattr(v, "item"):  # a NumPy scalar
        return _toml_value(key, v.item())
    raise ValueError(f"scene key '{key}': cannot be given as {type(v).__name__}")


def _dict_to_toml(d: Mapping[str, Any]) -> str:
    """{"string": {"density": 1, ...}, ...} or {"string.density": 1, ...} as TOML text."""
    lines: List[str] = []
    sections: Dict[str, List[str]] = {}
    for k, v in d.items():
        if not isinstance(k, str):
            raise ValueError(f"scene key {k!r}: keys must be strings")
        if isinstance(v, _Mapping):
            body = sections.setdefault(k, [])
            for kk, vv in v.items():
                if not isinstance(kk, str):
                    raise ValueError(f"scene key '{k}.{kk!r}': keys must be strings")
                if isinstance(vv, _Mapping):
                    raise ValueError(f"scene key '{k}.{kk}': expected a value, got a table")
                body.append(f"{_json.dumps(kk)} = {_toml_value(k + '.' + kk, vv)}")
        elif "." in k:
            sec, _, kk = k.partition(".")
            sections.setdefault(sec, []).append(f"{_json.dumps(kk)} = {_toml_value(k, v)}")
        else:
            lines.append(f"{_json.dumps(k)} = {_toml_value(k, v)}")
    for sec, body in sections.items():
        lines.append(f"[{_json.dumps(sec)}]")
        lines.extend(body)
    return "\n".join(lines) + "\n"


class Scene:
    """A scene: string, impactor, run length, outputs (plain physical data).

    ``Scene()`` is the built-in default scene (seed 000's case beta = 1, phi0 = 45 deg,
    V0 = a). Scenes are immutable: :meth:`with_` returns a new one. A scene pickles as
    its TOML text and overrides (so it can be sent to Dask workers).
    """

    __slots__ = ("_s",)

    def __init__(self, _core_scene: Optional[Any] = None):
        self._s = _core_scene if _core_scene is not None else _core.Scene()

    @classmethod
    def from_toml(cls, path: "os.PathLike[str] | str") -> "Scene":
        """Read a scene file (TOML), validated as `stringimpact run SCENE.toml` does.

        Raises FileNotFoundError (an OSError: PermissionError, IsADirectoryError, ...) when
        the file cannot be opened, ValueError naming the key for bad input.
        """
        p = _os.fspath(path)
        if not _os.path.exists(p):
            raise FileNotFoundError(_errno.ENOENT, "no such scene file", p)
        with open(p, "rb"):  # the OS's error, as open() raises it (permissions, directory)
            pass
        return cls(_core.Scene.from_file(p))

    @classmethod
    def from_toml_string(cls, text: str, source: str = "<scene>") -> "Scene":
        """Parse TOML text, validated as a scene file."""
        return cls(_core.Scene.from_toml_text(text, [], source))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Scene":
        """A scene from a dict with the TOML file's sections and keys, e.g.
        ``{"string": {"density": 1, "tension": 1}, "impactor": {...}, "run": {...}}``
        (dotted keys ``{"string.density": 1}`` also work). The same validation as a TOML
        file: bad input raises ValueError naming the key.
        """
        return cls(_core.Scene.from_toml_text(_dict_to_toml(d), [], "<dict>"))

    def with_(self, **overrides: Any) -> "Scene":
        """A new scene with ``section.key=value`` overrides, as the CLI's ``--set``:
        ``scene.with_(**{"impactor.angle_deg": 60})``. Raises ValueError naming the key.
        """
        sets = [f"{k}={_toml_value(k, v)}" for k, v in overrides.items()]
        return Scene(self._s.with_overrides(sets))

    def to_dict(self) -> Dict[str, Any]:
        """The scene as the JSON record's "scene" (defaults filled in)."""
        return self._s.to_dict()

    def value(self, key: str) -> float:
        """The value of a variable key ("impactor.mass", ...)."""
        return self._s.value(key)

    @property
    def beta(self) -> float:
        """beta = h m / (2 rho a)."""
        return self._s.beta

    @property
    def mass_ratio_time(self) -> float:
        """mu = m / (2 rho a), the natural time unit."""
        return self._s.mass_ratio_time

    @property
    def toml_text(self) -> str:
        """The TOML text the scene was parsed from (before the overrides)."""
        return self._s.toml_text

    @property
    def overrides(self) -> List[str]:
        """The ``section.key=value`` overrides applied to toml_text."""
        return list(self._s.overrides)

    def __reduce__(self):
        return (_scene_from_state, (self._s.toml_text, list(self._s.overrides), self._s.source))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scene) and self.to_dict() == other.to_dict()

    def __repr__(self) -> str:
        return f"stringimpact.Scene({_json.dumps(self.to_dict())})"

    def _repr_html_(self) -> str:
        """The scene as an HTML table (Jupyter): one row per key, by section, and beta."""
        rows = [("beta", "h m / (2 rho a)", self.beta)]
        for sec, body in self.to_dict().items():
            if isinstance(body, _Mapping):
                rows.extend((f"{sec}.{k}", "", v) for k, v in body.items())
            else:
                rows.append((sec, "", body))
        return _html_table("stringimpact.Scene", ("key", "", "value"), rows)


def _scene_from_state(text: str, overrides: List[str], source: str) -> Scene:
    return Scene(_core.Scene.from_toml_text(text, overrides, source))


def _scene_arg(scene: Optional[Any]) -> Scene:
    if scene is None:
        return Scene()
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, _Mapping):
        return Scene.from_dict(scene)
    if isinstance(scene, (str, _os.PathLike)):
        return Scene.from_toml(scene)
    raise TypeError(f"expected a Scene, a dict or a path, got {type(scene).__name__}")


# ---- run -----------------------------------------------------------------------------------

def _html_cell(v: Any) -> str:
    if isinstance(v, float):
        return _html.escape(f"{v:.10g}")
    if isinstance(v, (list, tuple)):
        return _html.escape(", ".join(f"{x:.10g}" if isinstance(x, float) else str(x)
                                      for x in v))
    return _html.escape("null" if v is None else str(v))


def _html_table(caption: str, heads: Sequence[str], rows: Sequence[Tuple[Any, ...]]) -> str:
    """A small HTML table: a caption, a header row, one row per tuple."""
    out = [f"<table><caption>{_html.escape(caption)}</caption>", "<tr>"]
    out += [f"<th>{_html.escape(h)}</th>" for h in heads]
    out.append("</tr>")
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{_html_cell(v)}</td>" for v in r) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


# The Result attributes that mirror the JSON record: name -> (section, key, docstring).
_RECORD_FIELDS: Dict[str, Tuple[str, str, str]] = {
    "ended": ("contact", "ended", "Whether the first contact ended before the scene's "
              "run.t_max (False: the record holds the state at t_max)."),
    "end_reason": ("contact", "end_reason", "Why the contact ended (\"force_zero\", "
                   "\"t_max\", ...)."),
    "duration": ("contact", "duration", "t*, the duration of the first contact (the "
                 "scene's time unit); None when the contact had not ended by run.t_max "
                 "(see state_at_t_max)."),
    "normal_velocity": ("contact", "normal_velocity", "u0'(t*), the normal velocity at the "
                        "end of the contact."),
    "tangential_velocity": ("contact", "tangential_velocity", "l'(t*), the tangential "
                            "velocity at the end of the contact."),
    "slide": ("contact", "slide", "The distance the impactor slid along the string."),
    "restitution": ("contact", "restitution", "K, the energy restitution (the impactor's "
                    "kinetic energy after / before), (l'^2 + u0'^2)/V0^2; the sweep CSVs' "
                    "`restitution` column. (The velocity ratio u0'/V0 is a sweep's "
                    "`velocity_ratio` column.)"),
    "reflection_angle_deg": ("contact", "reflection_angle_deg", "phi*, the reflection angle "
                             "(degrees)."),
    "deflection": ("contact", "deflection", "u0(t*), the string's deflection under the "
                   "impactor at the end of the contact."),
    "state_at_t_max": ("contact", "state_at_t_max", "None when the contact ended; else the "
                       "impactor's state at run.t_max, a dict {time, normal_velocity, "
                       "tangential_velocity, slide, restitution, reflection_angle_deg, "
                       "deflection} (the contact had not ended: there is no t*)."),
    "beta": ("dimensionless", "beta", "beta = h m / (2 rho a)."),
    "tau_star": ("dimensionless", "tau_star", "tau* = 2 rho a t* / m, the dimensionless "
                 "contact duration; None when the contact had not ended by run.t_max (see "
                 "tau_at_t_max)."),
    "tau_at_t_max": ("dimensionless", "tau_at_t_max", "None when the contact ended; else "
                     "2 rho a t / m at the time the run stopped (run.t_max)."),
    "z_star": ("dimensionless", "z_star", "z* = 2 rho l(t*) / m, the dimensionless slide."),
    "impact_angle_deg": ("dimensionless", "impact_angle_deg", "phi0, the impact angle "
                         "(degrees)."),
    "error_estimate": ("accuracy", "error_estimate", "The solver's estimate of the relative "
                       "error."),
    "error_method": ("accuracy", "method", "How the error was estimated."),
    "requested_tol": ("accuracy", "requested_tol", "The tolerance asked for (None with "
                      "resolution=)."),
    "tolerance_met": ("accuracy", "tolerance_met", "Whether the error estimate is within "
                      "requested_tol (None when none was asked)."),
    "energy_drift": ("diagnostics", "energy_drift", "The relative drift of the total "
                     "energy (None where the solver did not check it: a moving load in "
                     "integral or spectral)."),
    "wave_momentum_drift": ("diagnostics", "wave_momentum_drift", "The drift of the wave "
                            "momentum (None where not checked)."),
    "wall_seconds": ("cost", "wall_seconds", "The wall time of the solve (seconds)."),
    "resolution": ("cost", "resolution", "The finest resolution the solver used."),
}

# The record's sections, as dicts (copies).
_RECORD_SECTIONS = ("contact", "dimensionless", "accuracy", "diagnostics", "cost")


class Result:
    """The outcome of :func:`run`.

    The record's values are attributes: ``r.tau_star``, ``r.restitution``,
    ``r.reflection_angle_deg``, ``r.slide``, ``r.error_estimate``, ``r.tolerance_met``,
    ``r.ended``, ... (each named as its key in the record; ``error_method`` is
    accuracy.method), and its sections dicts: ``r.contact["restitution"]``,
    ``r.dimensionless``, ``r.accuracy``, ``r.diagnostics``, ``r.cost``, ``r.contacts``
    (every contact). ``to_dict()`` is the CLI's JSON record (`stringimpact run --json`),
    key for key. A contact that had not ended by run.t_max (``r.ended`` False) has no t*:
    ``r.duration`` and ``r.tau_star`` are None, and ``r.state_at_t_max`` /
    ``r.tau_at_t_max`` hold the state where the run stopped (run() warns).
    ``trace``: a dict of 1-D NumPy arrays named as timeseries.csv's columns (TRACE_COLUMNS),
    or None without ``trace=True``; ``snapshots``: a list of {"t", "x", "u"} (NumPy arrays).
    The arrays own the solver's buffers (no copy). ``trace_level`` (the record's
    "trace_level") says which run they are: one level, not extrapolated.
    """

    __slots__ = ("_r", "_record", "trace", "snapshots")

    def __init__(self, r: Any, trace: bool):
        self._r = r
        self._record = r.to_dict()
        self.trace: Optional[Dict[str, np.ndarray]] = r.take_trace() if trace else None
        self.snapshots: List[Dict[str, Any]] = r.take_snapshots()

    def to_dict(self) -> Dict[str, Any]:
        """The JSON record, as `stringimpact run --json` prints it."""
        return _json.loads(_json.dumps(self._record))

    @property
    def solver(self) -> str:
        """The solver that ran."""
        return self._record["solver"]

    @property
    def solver_choice(self) -> str:
        """How the solver was chosen (the record's solver_choice)."""
        return self._record["solver_choice"]

    @property
    def plugin(self) -> Optional[Dict[str, str]]:
        """The record's "plugin": None for a built-in solver; for a plugin's, a dict {name,
        version (the plugin's own), digest (of the library's bytes), file (its absolute
        path)}: which build computed the result."""
        p = self._record["plugin"]
        return None if p is None else dict(p)

    @property
    def contacts(self) -> List[Dict[str, Any]]:
        """Every contact: [{"start", "end", "ended", "end_reason", "normal_velocity", ...}]."""
        return [dict(c) for c in self._record["contacts"]]

    @property
    def contacts_complete(self) -> bool:
        """Whether `contacts` lists every contact (False: more may follow)."""
        return self._record["contacts_complete"]

    @property
    def trace_level(self) -> Optional[Dict[str, Any]]:
        """The record's "trace_level": which run the trace and snapshots are, a dict
        {resolution, extrapolated, description, difference_from_summary}, or None without
        trace=True. The trace is one run (with tol: the best level, not extrapolated), so it
        differs from the summary by about difference_from_summary (relative)."""
        t = self._record["trace_level"]
        return None if t is None else dict(t)

    def trace_array(self) -> np.ndarray:
        """The trace as one structured array (a copy) with timeseries.csv's columns."""
        if self.trace is None:
            raise ValueError("run(..., trace=True) keeps the trace")
        import numpy as _np
        cols = TRACE_COLUMNS + ((COMPLIANT_TRACE_COLUMN,)
                                if COMPLIANT_TRACE_COLUMN in self.trace else ())
        out = _np.empty(len(self.trace["t"]), dtype=[(c, "f8") for c in cols])
        for c in cols:
            out[c] = self.trace[c]
        return out

    def summary(self) -> str:
        """The CLI's human summary (`stringimpact run`)."""
        return self._r.summary()

    def _warnings(self) -> List[str]:
        """What run() warns about: the tolerance not met, the contact not ended (the CLI's
        stderr lines, without "stringimpact: warning: ")."""
        return [w for w in (self._r.tolerance_warning(), self._r.contact_warning()) if w]

    def __repr__(self) -> str:
        c = self._record["contact"]
        return (f"<stringimpact.Result solver={self.solver} duration={c['duration']!r} "
                f"restitution={c['restitution']!r}>")

    def _repr_html_(self) -> str:
        """The main quantities as an HTML table (Jupyter)."""
        rows = [("solver", "", self.solver), ("contact ended", "", self.ended)]
        for name, label in (("beta", "h m/(2 rho a)"), ("impact_angle_deg", "phi0 (deg)"),
                            ("tau_star", "2 rho a t*/m"), ("duration", "t*"),
                            ("restitution", "K (energy)"),
                            ("reflection_angle_deg", "phi* (deg)"), ("z_star", "2 rho l(t*)/m"),
                            ("slide", "l(t*)"), ("normal_velocity", "u0'(t*)"),
                            ("tangential_velocity", "l'(t*)"), ("error_estimate", ""),
                            ("tolerance_met", ""), ("wall_seconds", "s")):
            rows.append((name, label, getattr(self, name)))
        if not self.ended:  # no t*: the time the run stopped at, and the rows are the state there
            rows.insert(5, ("tau_at_t_max", "2 rho a t/m at run.t_max", self.tau_at_t_max))
        return _html_table("stringimpact.Result", ("quantity", "", "value"), rows)


def _record_property(section: str, key: str, doc: str) -> property:
    def get(self: Result) -> Any:
        v = self._record[section][key]
        return dict(v) if isinstance(v, dict) else v  # state_at_t_max: a copy
    get.__doc__ = doc
    return property(get, doc=doc)


def _section_property(section: str) -> property:
    def get(self: Result) -> Dict[str, Any]:
        return dict(self._record[section])
    doc = f"The record's \"{section}\" (a dict, a copy)."
    get.__doc__ = doc
    return property(get, doc=doc)


for _name, (_sec, _key, _doc) in _RECORD_FIELDS.items():
    setattr(Result, _name, _record_property(_sec, _key, _doc))
for _sec in _RECORD_SECTIONS:
    setattr(Result, _sec, _section_property(_sec))
del _name, _sec, _key, _doc


def run(scene: Any = None, solver: str = "auto", tol: Optional[float] = 1e-6,
        resolution: Optional[int] = None, trace: bool = False,
        snapshots: Optional[Sequence[float]] = None) -> Result:
    """Solve one scene: `stringimpact run [--solver S] [--tol T | --resolution N]`.

    Args:
        scene: a Scene (default: the default scene), a dict or a TOML path.
        solver: a registered solver's name, or "auto" (the CLI's default: an exact reduction
            when the scene has one, otherwise the fastest solver that supports it).
        tol: the target relative accuracy (ignored when resolution is given).
        resolution: the solver's raw knob (its unit: solvers()[i].resolution_unit).
        trace: keep the time series (Result.trace).
        snapshots: times at which to keep u(x, t) (default: the scene's output.snapshot_times).

    Returns:
        A Result whose to_dict() is the CLI's JSON record.

    Raises:
        ValueError: bad input (the message names the key or argument).
        FileNotFoundError: a missing scene file.
        SolverError: the solver failed.

    Issues a StringImpactWarning (warnings.warn) when the tolerance was not met or the
    contact had not ended by run.t_max. Releases the GIL while solving.
    """
    sc = _scene_arg(scene)
    if snapshots is not None:
        sc = sc.with_(**{"output.snapshot_times": [float(t) for t in snapshots]})
    if resolution is not None:
        tol = None
    elif tol is not None and tol == 1e-6:
        tol = None  # the default: requested_tol still 1e-6, as the CLI without --tol
    r = _core.run(sc._s, solver, tol, resolution, bool(trace) or snapshots is not None)
    result = Result(r, bool(trace) or snapshots is not None)
    for w in result._warnings():
        _warnings.warn(w, StringImpactWarning, stacklevel=2)
    return result


# ---- solvers -------------------------------------------------------------------------------

class SolverInfo:
    """One registered solver's traits (`stringimpact solvers --json`)."""

    __slots__ = ("name", "summary", "origin", "order", "error_exponents", "resolution_unit",
                 "order_note", "exact", "auto_rank", "finest_tol", "_data")

    def __init__(self, d: Dict[str, Any]):
        self._data = d
        self.name: str = d["name"]
        self.summary: str = d["summary"]
        # "built-in", or for a plugin's solver the plugin's absolute path (load_plugin);
        # "program" for one a program linking the C++ registry added itself.
        self.origin: str = d["origin"]
        self.order: Optional[float] = d["order"]
        self.error_exponents: List[float] = d["error_exponents"]
        self.resolution_unit: Optional[str] = d["resolution_unit"]
        self.order_note: str = d["order_note"]
        self.exact: bool = d["exact"]
        self.auto_rank: Optional[int] = d["auto_rank"]
        # The finest --tol it declares reaching (None: not declared); auto passes over a
        # solver whose finest_tol is above the tol asked for.
        self.finest_tol: Optional[float] = d.get("finest_tol")

    def supports(self, scene: Any = None) -> bool:
        """Whether the solver supports `scene` (see support_reason for why not)."""
        return _core.supports(self.name, _scene_arg(scene)._s)[0]

    def support_reason(self, scene: Any = None) -> Optional[str]:
        """None when supported, else why not."""
        ok, why = _core.supports(self.name, _scene_arg(scene)._s)
        return None if ok else why

    def to_dict(self) -> Dict[str, Any]:
        return dict(self._data)

    def __repr__(self) -> str:
        return f"<stringimpact.SolverInfo {self.name}: {self.summary}>"


def solvers(scene: Any = None) -> List[SolverInfo]:
    """The registered solvers' traits, in registration order (the built-in ones first, then
    the plugins' in the order they were loaded): name, summary, origin ("built-in", or a
    plugin's absolute path), order (None: exact), error_exponents, resolution_unit (None:
    none), exact, auto_rank, finest_tol (None: not declared), and supports(scene).
    ``to_dict()`` of each adds, for `scene` (default: the default scene), "default",
    "supports" and "reason" as `stringimpact solvers --json`. A plugin's solver runs only
    when named (solver="NAME"): solver="auto" never takes it.
    """
    return [SolverInfo(d) for d in _core.solvers_json(_scene_arg(scene)._s)]


def variable_keys() -> List[str]:
    """The numeric scene keys that critical and sweep can vary."""
    return list(_core.variable_keys())


# ---- plugins -------------------------------------------------------------------------------

def load_plugin(path: "os.PathLike[str] | str") -> Dict[str, Any]:
    """Load the solvers of a plugin: a shared library built with stringimpact_add_plugin
    (app/plugin.hpp), as `stringimpact --plugin LIB` does. `path` is a file (one without a
    "/" is relative to the working directory; the library path is never searched).

    Returns the plugin's info: a dict {name, version (the plugin's own), digest (of the
    file's bytes), file (its absolute path), stringimpact (the version it was built for),
    solvers (the names it registered)}. Its solvers then appear in :func:`solvers` (their
    ``origin`` is ``file``) and run when named (``run(scene, solver=NAME)``; solver="auto"
    never takes one); their results' records name the plugin (Result.plugin).

    Idempotent: loading the file again (the same absolute path, the same bytes) returns the
    loaded plugin's info. Raises PluginError ("plugin 'PATH': REASON") when it cannot be
    loaded, with nothing of it registered; also when the file at a path loaded before has
    changed (another build cannot be loaded over a loaded one: start a new process). A
    loaded plugin stays loaded for the life of the process. (It may be called while other
    threads solve: the module uses the registry of solvers only with the GIL held.)
    """
    return _core.load_plugin(_os.fspath(path))


def plugins() -> List[Dict[str, Any]]:
    """The plugins loaded in this process (load_plugin, STRINGIMPACT_PLUGINS), in load
    order, each as load_plugin returns it."""
    return _core.plugins()


def _plugins_of(solver: str) -> Tuple[Tuple[str, str], ...]:
    """What a Dask worker must load before it solves with `solver`: ((file, digest),) of the
    plugin that registered it, () for a built-in."""
    p = _core.solver_plugin(solver)
    return () if p is None else ((p["file"], p["digest"]),)


def _load_plugins_from_env() -> None:
    """import stringimpact: the plugins of STRINGIMPACT_PLUGINS (':'-separated paths, empty
    parts skipped), in order, as the CLI loads them; a bad one raises PluginError."""
    for path in _core.plugin_path_list(_os.environ.get("STRINGIMPACT_PLUGINS", "")):
        try:
            _core.load_plugin(path)
        except PluginError as e:
            if hasattr(e, "add_note"):  # Python 3.11
                e.add_note("(a path of the environment variable STRINGIMPACT_PLUGINS, loaded "
                           "by `import stringimpact`)")
            raise


# ---- tables --------------------------------------------------------------------------------

_CRITICAL_COLUMNS = ("value", "duration_below", "duration_above", "jump", "value_below",
                     "value_above", "bracket")


def _frame(arr: np.ndarray, as_frame: bool):
    if not as_frame:
        return arr
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("as_frame=True needs pandas (apt-get install python3-pandas)") \
            from None
    return pd.DataFrame.from_records(arr)


def _parse_csv(text: str) -> np.ndarray:
    """sweep.csv (either form) as a structured array: header names as columns; `ended`,
    `tolerance_met` as int8 (1, 0; tolerance_met -1 when none asked), `end_reason` text,
    `segment` int; every other column float64 (round-trip exact; an empty cell, the duration
    of a contact that had not ended, NaN)."""
    lines = [l for l in text.splitlines() if l and not l.startswith("#")]
    header = lines[0].split(",")
    rows = [l.split(",") for l in lines[1:]]
    dtype = []
    for name in header:
        if name in ("ended", "tolerance_met"):
            dtype.append((name, "i1"))
        elif name == "segment":
            dtype.append((name, "i4"))
        elif name == "end_reason":
            dtype.append((name, "U16"))
        else:
            dtype.append((name, "f8"))
    import numpy as _np
    out = _np.empty(len(rows), dtype=dtype)
    for j, (name, kind) in enumerate(dtype):
        col = [r[j] for r in rows]
        if kind == "U16":
            out[name] = col
        elif kind in ("i1", "i4"):
            out[name] = [int(v) if v != "" else -1 for v in col]
        else:
            out[name] = [float(v) if v != "" else _math.nan for v in col]
    return out


# ---- critical ------------------------------------------------------------------------------

def critical(scene: Any = None, vary: str = "impactor.mass", start: float = 0.0,
             stop: float = 1.0, solver: str = "auto", tol: Optional[float] = None,
             xtol: Optional[float] = None, samples: int = 401,
             min_jump: Optional[float] = None, as_frame: bool = False):
    """The jumps of the contact duration as `vary` runs over [start, stop]:
    `stringimpact critical --vary KEY --from A --to B [--samples N] [--xtol X] ...`.

    Returns a structured array with the columns of `critical --json` (value, duration_below,
    duration_above, jump, value_below, value_above, bracket), one row per jump, or a pandas
    DataFrame with as_frame=True. Raises ValueError for bad input, SolverError on a failure.
    """
    sc = _scene_arg(scene)
    jumps = _core.critical(sc._s, vary, float(start), float(stop), solver, tol, xtol,
                           int(samples), min_jump)
    import numpy as _np
    out = _np.empty(len(jumps), dtype=[(c, "f8") for c in _CRITICAL_COLUMNS])
    for i, j in enumerate(jumps):
        out[i] = tuple(j[c] for c in _CRITICAL_COLUMNS)
    return _frame(out, as_frame)


# ---- sweep ---------------------------------------------------------------------------------

def _solve_batch(state: tuple, keys: List[str], batch: List[Tuple[int, List[float]]],
                 solver: str, tol: Optional[float], grid: bool = False,
                 plugins: Sequence[Tuple[str, str]] = ()) -> List[str]:
    """Consecutive points of a sweep as one task (on a Dask worker): their journal lines.
    `plugins`: the (file, digest) of the plugin whose solver this is (none for a built-in),
    loaded here first as load_plugin does (idempotent), and only if the file here is that
    build (PluginError naming the path otherwise)."""
    for file, digest in plugins:
        _core.load_plugin(file, digest)
    scene = _scene_from_state(*state)
    return [_core.solve_point(scene._s, keys, values, index, solver, tol, grid)
            for index, values in batch]


# A Dask task costs a few ms of scheduling; a moc point on the default scene is ~5 ms. The
# points go out in at most this many tasks (batches of consecutive points), enough to keep
# every worker of a small cluster busy to the end.
_MAX_DASK_TASKS = 64


class _Progress:
    """sweep(progress=True): a tqdm bar when tqdm is importable, else a line on stderr
    ("sweep: 120/201 points"), rewritten at most 5 times a second. Thread-safe enough for
    update() from the pool's threads (each update is one call under the GIL)."""

    def __init__(self, total: int, desc: str):
        self.total, self.done, self._last = total, 0, 0.0
        self.desc = desc
        try:
            from tqdm import tqdm
        except ImportError:
            self._bar = None
            self._line(force=True)
        else:
            self._bar = tqdm(total=total, desc=desc, unit="point")

    def _line(self, force: bool = False) -> None:
        now = _time.monotonic()
        if force or now - self._last >= 0.2 or self.done == self.total:
            self._last = now
            _sys.stderr.write(f"\r{self.desc}: {self.done}/{self.total} points")
            _sys.stderr.flush()

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
        else:
            self._line()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        else:
            _sys.stderr.write("\n")
            _sys.stderr.flush()


def _solve_points(scene: Scene, keys: List[str], points: List[List[float]], solver: str,
                  tol: Optional[float], client: Any, jobs: int,
                  progress: Optional[_Progress] = None, grid: bool = False) -> List[str]:
    """The points' journal lines, in order. `grid`: the points of a grid sweep (a point whose
    contact never ends, h = 0 on an infinite string, is its state at run.t_max, as
    `sweep --grid`), else of a one-key sweep (such a point is a SolverError)."""
    state = scene.__reduce__()[1]
    tick = progress.update if progress is not None else (lambda n=1: None)
    if client is not None:
        size = max(1, -(-len(points) // _MAX_DASK_TASKS))
        numbered = list(enumerate(points))
        batches = [numbered[i:i + size] for i in range(0, len(numbered), size)]
        n = len(batches)
        # A plugin's solver: its file and digest go with every task (the worker loads it).
        futures = client.map(_solve_batch, [state] * n, [keys] * n, batches, [solver] * n,
                             [tol] * n, [grid] * n, [_plugins_of(solver)] * n, pure=False)
        if progress is not None:
            from distributed import as_completed
            sizes = {f.key: len(b) for f, b in zip(futures, batches)}
            for f in as_completed(futures):
                tick(sizes[f.key])
        return [line for lines in client.gather(futures) for line in lines]  # in order

    def one(i: int) -> str:
        line = _core.solve_point(scene._s, keys, points[i], i, solver, tol, grid)
        tick(1)
        return line

    if jobs > 1:
        from concurrent.futures import ThreadPoolExecutor  # the GIL is released while solving
        with ThreadPoolExecutor(jobs) as pool:
            return list(pool.map(one, range(len(points))))
    return [one(i) for i in range(len(points))]


def _sweep_warning(rows: np.ndarray, tol: Optional[float]) -> Optional[str]:
    """One warning for a sweep: how many rows did not meet the tolerance (the grid's
    tolerance_met column; a one-key sweep's error_estimate above tol) or had not ended."""
    names = rows.dtype.names or ()
    parts = []
    asked = tol if tol is not None else 1e-6  # the solvers' default tolerance
    if "tolerance_met" in names:
        missed = rows["tolerance_met"] == 0
    elif "error_estimate" in names:
        missed = rows["error_estimate"] > asked
    else:
        missed = None
    if missed is not None and missed.any():
        worst = (f"largest error estimate {rows['error_estimate'][missed].max():.2g} > "
                 if "error_estimate" in names else "")
        parts.append(f"the tolerance was not met at {int(missed.sum())} of {len(rows)} points "
                     f"({worst}--tol {asked:.3g})")
    if "ended" in names and (n := int((rows["ended"] == 0).sum())):
        parts.append(f"the contact had not ended by run.t_max at {n} of {len(rows)} points")
    return "; ".join(parts) or None


def sweep(scene: Any = None, vary: Optional[str] = None, start: Optional[float] = None,
          stop: Optional[float] = None, points: int = 201, solver: str = "auto",
          tol: Optional[float] = None, client: Any = None, grid: Optional[Sequence[str]] = None,
          jobs: int = 1, as_frame: bool = False, csv: bool = False, progress: bool = False):
    """The contact summary over a range of one key, or over a grid of several:
    `stringimpact sweep --vary KEY --from A --to B --points N` or `--grid KEY=[log:]A:B:N...`.

    Returns the rows of the CLI's sweep.csv, in its order, as a structured array whose
    columns carry the CSV's names (KEY, x, segment, duration, ended, velocity_ratio (u0'/V0),
    restitution (the energy restitution K, as Result.restitution), normal_velocity, ...; with
    grid: KEY1..KEYk, ended, end_reason, duration, ..., restitution, ..., tolerance_met), or
    a pandas DataFrame with as_frame=True, or sweep.csv's text with
    csv=True. The jumps of the duration are located as the CLI does (their bracket ends are
    rows too, segment counting the branches).

    client: a dask.distributed.Client: the points are solved on its workers (the same rows
        whatever the number of workers); the jump bisections run here. Without one, `jobs`
        threads solve the points here (the GIL is released while solving). A plugin's
        solver: each task carries the plugin's file and digest, and a worker loads it
        (load_plugin) before solving; it must find the same build at that path
        (PluginError naming the path otherwise).
    progress: show the points solved so far: a tqdm bar when tqdm is installed
        (python3-tqdm), else a line on stderr. (The jump bisections that follow are not
        counted.)

    A grid point whose contact never ends (h = 0 on an infinite string) is its state at
    run.t_max (ended 0, an empty duration), as `sweep --grid`; with vary= such a point
    raises SolverError.

    Issues one StringImpactWarning (warnings.warn) naming how many points did not meet the
    tolerance or had not ended by run.t_max.
    """
    sc = _scene_arg(scene)
    if grid is not None:
        if vary is not None or start is not None or stop is not None:
            raise ValueError("option '--grid': excludes vary, start and stop (a one-key grid "
                             "is grid=['KEY=A:B:N'])")
        specs = [grid] if isinstance(grid, str) else list(grid)
        plan = _core.grid_plan(sc._s, specs, solver)
        bar = _Progress(len(plan["points"]), "sweep") if progress else None
        try:
            lines = _solve_points(sc, plan["keys"], plan["points"], plan["solver"], tol,
                                  client, jobs, bar, grid=True)
        finally:
            if bar is not None:
                bar.close()
        text = _core.grid_finish(sc._s, specs, plan["solver"], plan["heading"], tol, lines,
                                 max(1, jobs))
    else:
        if vary is None or start is None or stop is None:
            raise ValueError("sweep needs vary=KEY, start=A, stop=B, or grid=['KEY=A:B:N']")
        plan = _core.vary_plan(sc._s, vary, float(start), float(stop), int(points), solver)
        bar = _Progress(len(plan["values"]), "sweep") if progress else None
        try:
            lines = _solve_points(sc, [vary], [[x] for x in plan["values"]], plan["solver"],
                                  tol, client, jobs, bar)
        finally:
            if bar is not None:
                bar.close()
        text = _core.vary_finish(sc._s, vary, float(start), float(stop), int(points),
                                 plan["solver"], plan["solver_choice"],
                                 plan["solver_choice_note"], tol, lines)
    rows = _parse_csv(text)
    warning = _sweep_warning(rows, tol)
    if warning:
        _warnings.warn(warning, StringImpactWarning, stacklevel=2)
    if csv:
        return text
    return _frame(rows, as_frame)


_load_plugins_from_env()

del annotations  # the __future__ import's name: not part of the API
