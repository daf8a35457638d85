"""stringimpact: a point mass striking a taut string, from Python.

The same C++ libraries as the ``stringimpact`` command-line program (built by pybind11 into
``stringimpact._core``), with the same scene files, solvers and records:

>>> import stringimpact as si
>>> r = si.run(si.Scene())              # the default scene, --solver auto
>>> r.duration                          # tau*, the contact duration
>>> r.to_dict()                         # == `stringimpact run --json`, key for key

Scenes: :meth:`Scene.from_toml`, :meth:`Scene.from_dict`, :meth:`Scene.with_`.
Verbs: :func:`run`, :func:`solvers`, :func:`critical`, :func:`sweep` (locally, or over a
Dask cluster with ``client=``). Bad input raises ``ValueError`` naming the key; a solver
failure raises :class:`SolverError`. Every solve releases the GIL.
"""

from __future__ import annotations

import io
import json
import math
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core

SolverError = _core.SolverError

__all__ = ["Scene", "Result", "SolverInfo", "SolverError", "run", "solvers", "critical",
           "sweep", "variable_keys", "TRACE_COLUMNS"]

# The columns of timeseries.csv (`stringimpact run --output DIR`), in order.
TRACE_COLUMNS = ("t", "u0", "u0_dot", "l", "l_dot", "contact_force", "string_energy",
                 "point_energy")


# ---- scenes --------------------------------------------------------------------------------

def _toml_value(key: str, v: Any) -> str:
    """A Python value as TOML text (floats round-trip exact)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(key, x) for x in v) + "]"
    if isinstance(v, np.generic):
        return _toml_value(key, v.item())
    raise ValueError(f"scene key '{key}': cannot be given as {type(v).__name__}")


def _dict_to_toml(d: Mapping[str, Any]) -> str:
    """{"string": {"density": 1, ...}, ...} or {"string.density": 1, ...} as TOML text."""
    lines: List[str] = []
    sections: Dict[str, List[str]] = {}
    for k, v in d.items():
        if not isinstance(k, str):
            raise ValueError(f"scene key {k!r}: keys must be strings")
        if isinstance(v, Mapping):
            body = sections.setdefault(k, [])
            for kk, vv in v.items():
                if not isinstance(kk, str):
                    raise ValueError(f"scene key '{k}.{kk!r}': keys must be strings")
                if isinstance(vv, Mapping):
                    raise ValueError(f"scene key '{k}.{kk}': expected a value, got a table")
                body.append(f"{json.dumps(kk)} = {_toml_value(k + '.' + kk, vv)}")
        elif "." in k:
            sec, _, kk = k.partition(".")
            sections.setdefault(sec, []).append(f"{json.dumps(kk)} = {_toml_value(k, v)}")
        else:
            lines.append(f"{json.dumps(k)} = {_toml_value(k, v)}")
    for sec, body in sections.items():
        lines.append(f"[{json.dumps(sec)}]")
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

        Raises ValueError naming the key for bad input (or naming the path when unreadable).
        """
        return cls(_core.Scene.from_file(os.fspath(path)))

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
        return f"stringimpact.Scene({json.dumps(self.to_dict())})"


def _scene_from_state(text: str, overrides: List[str], source: str) -> Scene:
    return Scene(_core.Scene.from_toml_text(text, overrides, source))


def _scene_arg(scene: Optional[Any]) -> Scene:
    if scene is None:
        return Scene()
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, Mapping):
        return Scene.from_dict(scene)
    if isinstance(scene, (str, os.PathLike)):
        return Scene.from_toml(scene)
    raise TypeError(f"expected a Scene, a dict or a path, got {type(scene).__name__}")


# ---- run -----------------------------------------------------------------------------------

class Result:
    """The outcome of :func:`run`.

    ``to_dict()`` is the CLI's JSON record (`stringimpact run --json`), key for key.
    ``trace``: a dict of 1-D NumPy arrays named as timeseries.csv's columns (TRACE_COLUMNS),
    or None without ``trace=True``; ``snapshots``: a list of {"t", "x", "u"} (NumPy arrays).
    The arrays own the solver's buffers (no copy).
    """

    __slots__ = ("_r", "_record", "trace", "snapshots")

    def __init__(self, r: Any, trace: bool):
        self._r = r
        self._record = r.to_dict()
        self.trace: Optional[Dict[str, np.ndarray]] = r.take_trace() if trace else None
        self.snapshots: List[Dict[str, Any]] = r.take_snapshots()

    def to_dict(self) -> Dict[str, Any]:
        """The JSON record, as `stringimpact run --json` prints it."""
        return json.loads(json.dumps(self._record))

    @property
    def solver(self) -> str:
        return self._record["solver"]

    @property
    def contact(self) -> Dict[str, Any]:
        return dict(self._record["contact"])

    @property
    def duration(self) -> float:
        """tau* (t*), the duration of the first contact."""
        return self._record["contact"]["duration"]

    def trace_array(self) -> np.ndarray:
        """The trace as one structured array (a copy) with timeseries.csv's columns."""
        if self.trace is None:
            raise ValueError("run(..., trace=True) keeps the trace")
        out = np.empty(len(self.trace["t"]), dtype=[(c, "f8") for c in TRACE_COLUMNS])
        for c in TRACE_COLUMNS:
            out[c] = self.trace[c]
        return out

    def summary(self) -> str:
        """The CLI's human summary (`stringimpact run`)."""
        return self._r.summary()

    def __repr__(self) -> str:
        c = self._record["contact"]
        return (f"<stringimpact.Result solver={self.solver} duration={c['duration']!r} "
                f"restitution={c['restitution']!r}>")


def run(scene: Any = None, solver: str = "auto", tol: Optional[float] = 1e-6,
        resolution: Optional[int] = None, trace: bool = False,
        snapshots: Optional[Sequence[float]] = None) -> Result:
    """Solve one scene: `stringimpact run [--solver S] [--tol T | --resolution N]`.

    scene: a Scene (default: the default scene), a dict or a TOML path.
    solver: a registered solver's name or "auto" (the CLI's default: an exact reduction when
        the scene has one, otherwise the fastest solver that supports it).
    tol: the target relative accuracy (ignored when resolution is given).
    resolution: the solver's raw knob (its unit: solvers()[i].resolution_unit).
    trace: keep the time series (Result.trace).
    snapshots: times at which to keep u(x, t) (default: the scene's output.snapshot_times).
    Returns a Result whose to_dict() is the CLI's JSON record. Raises ValueError for bad
    input, SolverError when the solver fails. Releases the GIL while solving.
    """
    sc = _scene_arg(scene)
    if snapshots is not None:
        sc = sc.with_(**{"output.snapshot_times": [float(t) for t in snapshots]})
    if resolution is not None:
        tol = None
    elif tol is not None and tol == 1e-6:
        tol = None  # the default: requested_tol still 1e-6, as the CLI without --tol
    r = _core.run(sc._s, solver, tol, resolution, bool(trace) or snapshots is not None)
    return Result(r, bool(trace) or snapshots is not None)


# ---- solvers -------------------------------------------------------------------------------

class SolverInfo:
    """One registered solver's traits (`stringimpact solvers --json`)."""

    __slots__ = ("name", "summary", "order", "error_exponents", "resolution_unit",
                 "order_note", "exact", "auto_rank", "finest_tol", "_data")

    def __init__(self, d: Dict[str, Any]):
        self._data = d
        self.name: str = d["name"]
        self.summary: str = d["summary"]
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
    """The registered solvers' traits, in registration order: name, summary, order (None:
    exact), error_exponents, resolution_unit (None: none), exact, auto_rank, finest_tol
    (None: not declared), and supports(scene). ``to_dict()`` of each adds, for `scene` (default: the default scene),
    "default", "supports" and "reason" as `stringimpact solvers --json`.
    """
    return [SolverInfo(d) for d in _core.solvers_json(_scene_arg(scene)._s)]


def variable_keys() -> List[str]:
    """The numeric scene keys that critical and sweep can vary."""
    return list(_core.variable_keys())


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
    `segment` int; every other column float64 (round-trip exact)."""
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
    out = np.empty(len(rows), dtype=dtype)
    for j, (name, kind) in enumerate(dtype):
        col = [r[j] for r in rows]
        if kind == "U16":
            out[name] = col
        elif kind in ("i1", "i4"):
            out[name] = [int(v) if v != "" else -1 for v in col]
        else:
            out[name] = [float(v) for v in col]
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
    out = np.empty(len(jumps), dtype=[(c, "f8") for c in _CRITICAL_COLUMNS])
    for i, j in enumerate(jumps):
        out[i] = tuple(j[c] for c in _CRITICAL_COLUMNS)
    return _frame(out, as_frame)


# ---- sweep ---------------------------------------------------------------------------------

def _solve_batch(state: tuple, keys: List[str], batch: List[Tuple[int, List[float]]],
                 solver: str, tol: Optional[float]) -> List[str]:
    """Consecutive points of a sweep as one task (on a Dask worker): their journal lines."""
    scene = _scene_from_state(*state)
    return [_core.solve_point(scene._s, keys, values, index, solver, tol)
            for index, values in batch]


# A Dask task costs a few ms of scheduling; a moc point on the default scene is ~5 ms. The
# points go out in at most this many tasks (batches of consecutive points), enough to keep
# every worker of a small cluster busy to the end.
_MAX_DASK_TASKS = 64


def _solve_points(scene: Scene, keys: List[str], points: List[List[float]], solver: str,
                  tol: Optional[float], client: Any, jobs: int) -> List[str]:
    state = scene.__reduce__()[1]
    if client is not None:
        size = max(1, -(-len(points) // _MAX_DASK_TASKS))
        numbered = list(enumerate(points))
        batches = [numbered[i:i + size] for i in range(0, len(numbered), size)]
        futures = client.map(_solve_batch, [state] * len(batches), [keys] * len(batches),
                             batches, [solver] * len(batches), [tol] * len(batches), pure=False)
        return [line for lines in client.gather(futures) for line in lines]  # in order
    if jobs > 1:
        from concurrent.futures import ThreadPoolExecutor  # the GIL is released while solving
        with ThreadPoolExecutor(jobs) as pool:
            return list(pool.map(lambda i: _core.solve_point(scene._s, keys, points[i], i,
                                                             solver, tol), range(len(points))))
    return [_core.solve_point(scene._s, keys, p, i, solver, tol) for i, p in enumerate(points)]


def sweep(scene: Any = None, vary: Optional[str] = None, start: Optional[float] = None,
          stop: Optional[float] = None, points: int = 201, solver: str = "auto",
          tol: Optional[float] = None, client: Any = None, grid: Optional[Sequence[str]] = None,
          jobs: int = 1, as_frame: bool = False, csv: bool = False):
    """The contact summary over a range of one key, or over a grid of several:
    `stringimpact sweep --vary KEY --from A --to B --points N` or `--grid KEY=[log:]A:B:N...`.

    Returns the rows of the CLI's sweep.csv, in its order, as a structured array whose
    columns carry the CSV's names (KEY, x, segment, duration, ended, velocity_ratio,
    energy_ratio, normal_velocity, ...; with grid: KEY1..KEYk, ended, end_reason, duration,
    ..., tolerance_met), or a pandas DataFrame with as_frame=True, or sweep.csv's text with
    csv=True. The jumps of the duration are located as the CLI does (their bracket ends are
    rows too, segment counting the branches).

    client: a dask.distributed.Client: the points are solved on its workers (the same rows
        whatever the number of workers); the jump bisections run here. Without one, `jobs`
        threads solve the points here (the GIL is released while solving).
    """
    sc = _scene_arg(scene)
    if grid is not None:
        if vary is not None or start is not None or stop is not None:
            raise ValueError("option '--grid': excludes vary, start and stop (a one-key grid "
                             "is grid=['KEY=A:B:N'])")
        specs = [grid] if isinstance(grid, str) else list(grid)
        plan = _core.grid_plan(sc._s, specs, solver)
        lines = _solve_points(sc, plan["keys"], plan["points"], plan["solver"], tol, client,
                              jobs)
        text = _core.grid_finish(sc._s, specs, plan["solver"], plan["heading"], tol, lines,
                                 max(1, jobs))
    else:
        if vary is None or start is None or stop is None:
            raise ValueError("sweep needs vary=KEY, start=A, stop=B, or grid=['KEY=A:B:N']")
        plan = _core.vary_plan(sc._s, vary, float(start), float(stop), int(points), solver)
        lines = _solve_points(sc, [vary], [[x] for x in plan["values"]], plan["solver"], tol,
                              client, jobs)
        text = _core.vary_finish(sc._s, vary, float(start), float(stop), int(points),
                                 plan["solver"], plan["solver_choice"],
                                 plan["solver_choice_note"], tol, lines)
    if csv:
        return text
    return _frame(_parse_csv(text), as_frame)
