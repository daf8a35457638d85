#!/usr/bin/env python3
"""examples/notebooks/generate.py — writes the example notebooks of this folder from the cell
texts below, with nbformat, outputs empty (the notebooks are stored without outputs; the
ctest tests `notebook_*` in examples/CMakeLists.txt execute them with nbconvert):

    /usr/bin/python3 examples/notebooks/generate.py           # (re)write the .ipynb files
    /usr/bin/python3 examples/notebooks/generate.py --check   # exit 1 if one differs or holds outputs

Edit the cells here, not the .ipynb files (or edit a notebook in Jupyter, clear its outputs and
bring the cells back here): the test `notebooks_current` runs --check.

  impact.ipynb       the default scene's impact: the scene, the contact summary, the trace
                     u0(t), l(t), the contact force and energies, the string u(x, t)
  seed_figure.ipynb  seed 000's Figs. 1-2 (scripts/figure-skew.sh's scenes): lg tau*, K, phi*
                     and z* against phi0 for beta = 100, 1, 0.01, on a coarser phi0 grid
  dask_sweep.ipynb   a sweep on a Dask LocalCluster of 2 worker processes, equal to the serial
                     sweep, and a two-key grid drawn as a heat map
"""
import sys
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent

KERNELSPEC = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}

# The first code cell of each notebook: which Python runs it and where the module came from.
SETUP = """\
%matplotlib inline
import sys
import numpy as np
import matplotlib.pyplot as plt
import stringimpact as si

print("python", sys.executable, sys.version.split()[0])
print("stringimpact", si.__version__, "from", si.__file__)"""

NOTE_PYTHONPATH = """\
Run it with the module on the path, e.g. from the repository root after `bash scripts/setup.sh`:
`PYTHONPATH=$PWD/build/python jupyter notebook examples/notebooks/` (Debian's `/usr/bin/python3`
kernel, where NumPy and matplotlib are installed), or after `pip install .`."""


def impact() -> list:
    return [
        new_markdown_cell("""\
# The impact of the default scene

A point mass $m$ strikes a taut string (density $\\rho$, tension $T$, wave speed
$a = \\sqrt{T/\\rho}$, Winkler support of stiffness $k = \\rho h^2$) at speed $V_0$ and
impact angle $\\varphi_0$ from the normal. The default scene (`scenes/default.toml`,
`stringimpact.Scene()`) is seed 000's case $\\beta = h m / (2 \\rho a) = 1$,
$\\varphi_0 = 45°$, $V_0 = a$, with $\\rho = T = 1$ and $m = 2$, so the scene's time $t$ is the
dimensionless time $\\tau = 2 \\rho a t / m$ and the slide $l$ is $z = 2 \\rho l / m$.

""" + NOTE_PYTHONPATH),
        new_code_cell(SETUP),
        new_markdown_cell("The scene (in Jupyter a `Scene` shows as a table):"),
        new_code_cell("""\
scene = si.Scene()
scene"""),
        new_markdown_cell("""\
One solve with the trace kept (`trace=True`, the columns of `run --output`'s timeseries.csv)
and the string's shape at a few times (`snapshots=`). The solver is `auto` (moc on this scene)
at the default tolerance 1e-6; `Result` shows as a table too."""),
        new_code_cell("""\
r = si.run(scene, trace=True, snapshots=[0.5, 1.0, 2.0, 3.0, 4.0])
r"""),
        new_markdown_cell("""\
## The contact summary

The record's values are attributes of the `Result` (`r.to_dict()` is `stringimpact run --json`,
key for key). A tolerance that was not met, or a contact that had not ended by `run.t_max`,
would have issued a `StringImpactWarning`."""),
        new_code_cell("""\
print(r.summary())
summary = {
    "tau* = 2 rho a t*/m": r.tau_star,
    "K (energy restitution)": r.restitution,
    "phi* (reflection angle, deg)": r.reflection_angle_deg,
    "z* = 2 rho l(t*)/m": r.z_star,
    "u0'(t*)": r.normal_velocity,
    "l'(t*)": r.tangential_velocity,
    "error estimate": r.error_estimate,
    "tolerance met": r.tolerance_met,
}
for name, value in summary.items():
    print(f"{name:30s} {value}")
assert r.ended and r.tolerance_met
assert r.reflection_angle_deg > r.impact_angle_deg  # the point leaves steeper than it came"""),
        new_markdown_cell("""\
## The trace: $u_0(t)$ and $l(t)$

$u_0$ is the string's deflection under the point (the point's normal position), $l$ the
distance it has slid along the string. The dotted line is the end of the contact,
$t^* = \\tau^*$ here."""),
        new_code_cell("""\
tr = r.trace
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
ax1.plot(tr["t"], tr["u0"], label="$u_0(t)$, deflection")
ax1.plot(tr["t"], tr["l"], label="$l(t)$, slide")
ax1.set_xlabel("$t$ (scene's time unit; here $\\\\tau$)")
ax1.set_ylabel("$u_0$, $l$ (scene's length unit)")
ax1.set_title("position of the point")
ax2.plot(tr["t"], tr["u0_dot"], label="$u_0'(t)$, normal")
ax2.plot(tr["t"], tr["l_dot"], label="$l'(t)$, tangential")
ax2.set_xlabel("$t$ (scene's time unit; here $\\\\tau$)")
ax2.set_ylabel("velocity (length / time)")
ax2.set_title("velocity of the point")
for ax in (ax1, ax2):
    ax.axvline(r.duration, color="0.5", ls=":", label=f"$t^* = {r.duration:.4f}$")
    ax.axhline(0, color="0.8", lw=0.8)
    ax.legend(loc="best")
plt.show()"""),
        new_markdown_cell("""\
The contact force and the energies: the point's kinetic energy goes into the string and a
fraction $K$ of it comes back."""),
        new_code_cell("""\
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
ax1.plot(tr["t"], tr["contact_force"])
ax1.set_xlabel("$t$ (scene's time unit)")
ax1.set_ylabel("contact force (mass length / time$^2$)")
ax1.set_title("contact force")
e0 = tr["point_energy"][0]
ax2.plot(tr["t"], tr["point_energy"] / e0, label="point")
ax2.plot(tr["t"], tr["string_energy"] / e0, label="string")
ax2.plot(tr["t"], (tr["point_energy"] + tr["string_energy"]) / e0, "k--", lw=1, label="total")
ax2.axhline(r.restitution, color="0.5", ls=":", label=f"$K = {r.restitution:.4f}$")
ax2.set_xlabel("$t$ (scene's time unit)")
ax2.set_ylabel("energy / initial kinetic energy (1)")
ax2.set_title("energies")
ax2.set_ylim(-0.02, 1.08)
ax2.legend(loc="lower center", ncol=2)
for ax in (ax1, ax2):
    ax.axvline(r.duration, color="0.5", ls=":")
plt.show()"""),
        new_markdown_cell("""\
## The string $u(x, t)$

The snapshots cover the light cone $|x - x_0| \\le a t$ (ahead of the fronts the string is at
rest); the dot is the point at $(x_0 + l(t), u_0(t))$, read off the trace."""),
        new_code_cell("""\
fig, ax = plt.subplots(figsize=(8, 3.8), constrained_layout=True)
for s in r.snapshots:
    (line,) = ax.plot(s["x"], s["u"], label=f"$t = {s['t']:g}$")
    ax.plot(np.interp(s["t"], tr["t"], tr["l"]), np.interp(s["t"], tr["t"], tr["u0"]), "o",
            color=line.get_color())
ax.set_xlabel("$x$ (scene's length unit)")
ax.set_ylabel("$u(x, t)$ (scene's length unit)")
ax.set_title("the string in contact")
ax.legend(loc="lower left", ncol=2)
plt.show()"""),
        new_markdown_cell("""\
## The trace and the summary

The summary is the solver's extrapolated answer; the trace is one level of the solver,
not extrapolated, so its last point differs from the summary by about the error of that level
(printed below), well above the summary's error estimate. Quote the summary, draw the trace."""),
        new_code_cell("""\
for name, trace_value, record_value in (
        ("t* ", tr["t"][-1], r.duration),
        ("u0'(t*)", tr["u0_dot"][-1], r.normal_velocity),
        ("l'(t*)", tr["l_dot"][-1], r.tangential_velocity),
        ("l(t*)", tr["l"][-1], r.slide)):
    print(f"{name:8s} trace {trace_value:.10f}  summary {record_value:.10f}  "
          f"relative difference {abs(trace_value - record_value) / abs(record_value):.1e}")
print(f"summary's error estimate {r.error_estimate:.1e}")"""),
    ]


def seed_figure() -> list:
    return [
        new_markdown_cell("""\
# Seed 000's Figs. 1–2: a skew impact against the impact angle

The dimensionless contact duration $\\tau^*$, the energy restitution $K$, the reflection angle
$\\varphi^*$ and the slide $z^*$ against the impact angle $\\varphi_0$, for
$\\beta = 100$, $1$ and $0.01$ at $V_0 = a$: the scenes of `scripts/figure-skew.sh` (the
default scene with `string.support_stiffness` $= \\beta^2$, so $\\beta = h$, and
`run.t_max` $= 10^6$; moc at `--tol 1e-6`), on a coarser grid of $\\varphi_0$ (every 3°, then
88, 89, 89.5 and 89.9°) so that it runs in a few seconds. `bash scripts/figure-skew.sh OUT`
draws the full figure (279 runs).

""" + NOTE_PYTHONPATH),
        new_code_cell(SETUP),
        new_code_cell("""\
betas = (100, 1, 0.01)
phi0s = [float(p) for p in np.arange(0, 88, 3)] + [88, 89, 89.5, 89.9]
base = si.Scene().with_(**{"run.t_max": 1e6})

rows = {}  # beta -> structured columns
for beta in betas:
    scene = base.with_(**{"string.support_stiffness": beta ** 2})
    assert abs(scene.beta - beta) < 1e-12 * beta
    res = [si.run(scene.with_(**{"impactor.angle_deg": p}), solver="moc", tol=1e-6)
           for p in phi0s]
    rows[beta] = {
        "phi0": np.array(phi0s),
        "tau_star": np.array([x.tau_star for x in res]),
        "K": np.array([x.restitution for x in res]),
        "phi_star": np.array([x.reflection_angle_deg for x in res]),
        "z_star": np.array([x.z_star for x in res]),
        "error_estimate": np.array([x.error_estimate for x in res]),
    }
    assert all(x.ended and x.tolerance_met for x in res)
    print(f"beta = {beta:<5g} {len(res)} runs, largest error estimate "
          f"{rows[beta]['error_estimate'].max():.1e}")"""),
        new_code_cell("""\
fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True, constrained_layout=True)
panels = (("tau_star", "$\\\\lg \\\\tau^*$ (1)", np.log10),
          ("K", "$K$, energy restitution (1)", None),
          ("phi_star", "$\\\\varphi^*$, reflection angle (deg)", None),
          ("z_star", "$z^* = 2 \\\\rho l(t^*) / m$ (1)", None))
for ax, (key, label, f) in zip(axes.flat, panels):
    for beta in betas:
        x, y = rows[beta]["phi0"], rows[beta][key]
        if key == "z_star":  # drawn on a log scale: z* = 0 at phi0 = 0 left out
            x, y = x[y > 0], y[y > 0]
        ax.plot(x, f(y) if f else y, ".-", label=f"$\\\\beta = {beta:g}$")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
axes[1, 0].plot([0, 90], [0, 90], "k--", lw=0.8, label="$\\\\varphi^* = \\\\varphi_0$")
axes[1, 1].set_yscale("log")
for ax in axes[1]:
    ax.set_xlabel("$\\\\varphi_0$, impact angle (deg)")
axes[0, 0].legend(loc="upper left")
axes[1, 0].legend(loc="lower right")
fig.suptitle("skew impact, $V_0 = a$ (seed 000, Figs. 1–2)")
plt.show()"""),
        new_markdown_cell("""\
## Two details the figure hides

At $\\beta = 100$ the string is nearly rigid: $K$ stays near 1 but first *falls* with
$\\varphi_0$ before it rises towards 90°, and $\\varphi^*$ follows $\\varphi_0$ to within a
thousandth of a degree, dipping *below* it over part of the range. Both are small; drawn
against $\\varphi_0$ they show:"""),
        new_code_cell("""\
b = rows[100]
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
ax1.plot(b["phi0"], b["K"], ".-")
ax1.set_ylabel("$K$ at $\\\\beta = 100$ (1)")
ax2.plot(b["phi0"], b["phi_star"] - b["phi0"], ".-")
ax2.axhline(0, color="0.5", lw=0.8)
ax2.set_ylabel("$\\\\varphi^* - \\\\varphi_0$ at $\\\\beta = 100$ (deg)")
for ax in (ax1, ax2):
    ax.set_xlabel("$\\\\varphi_0$, impact angle (deg)")
    ax.grid(alpha=0.3)
plt.show()
i = int(np.argmin(b["K"]))
j = int(np.argmin(b["phi_star"] - b["phi0"]))
print(f"beta = 100: K falls from {b['K'][0]:.6f} (phi0 = 0) to {b['K'][i]:.6f} "
      f"(phi0 = {b['phi0'][i]:g} deg) before it rises")
print(f"beta = 100: phi* - phi0 is smallest, {b['phi_star'][j] - b['phi0'][j]:.1e} deg, "
      f"at phi0 = {b['phi0'][j]:g} deg")
# what the text above says
assert 0 < i < len(b["K"]) - 1 and b["K"][i] < b["K"][0] < b["K"][-1]
assert b["phi_star"][j] - b["phi0"][j] < 0"""),
    ]


def dask_sweep() -> list:
    return [
        new_markdown_cell("""\
# A sweep on a Dask cluster

`stringimpact.sweep(..., client=client)` solves the points on the workers of a
`dask.distributed` cluster (each gets the scene as text and its values, in batches of
consecutive points) and locates the jumps of the duration here; the rows are the CLI's
`sweep` rows whatever the number of workers. Here a `LocalCluster` of 2 worker processes
(Debian's `python3-distributed`). The workers import `stringimpact` from the `PYTHONPATH`
they inherit, so it is set before they start.

""" + NOTE_PYTHONPATH),
        new_code_cell(SETUP + """
import os
import time
import distributed

# The worker processes inherit the environment: put this module's folder on their path.
here = os.path.dirname(os.path.dirname(si.__file__))
os.environ["PYTHONPATH"] = os.pathsep.join(
    [here] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p and p != here])
print("distributed", distributed.__version__)"""),
        new_code_cell("""\
cluster = distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                   dashboard_address=None)
client = distributed.Client(cluster)
client"""),
        new_markdown_cell("""\
The default scene over the impact angle, 0–85°, 400 points, moc at `--tol 1e-9`: serially
here, then on the two workers (warmed first by a small sweep). `progress=True` shows a bar
(tqdm, `python3-tqdm`). On a machine with two busy cores the workers need not be faster than
the serial run; the rows are the same either way."""),
        new_code_cell("""\
scene = si.Scene()
kw = dict(vary="impactor.angle_deg", start=0, stop=85, points=400, solver="moc", tol=1e-9)

t0 = time.perf_counter()
serial = si.sweep(scene, **kw)
t_serial = time.perf_counter() - t0

si.sweep(scene, client=client, vary="impactor.angle_deg", start=0, stop=60, points=4,
         solver="moc")  # warm the workers
t0 = time.perf_counter()
rows = si.sweep(scene, client=client, progress=True, **kw)
t_dask = time.perf_counter() - t0

print(f"serial {t_serial:.2f} s, 2 workers {t_dask:.2f} s (wall time, this machine)")
print(len(rows), "rows; columns:", ", ".join(rows.dtype.names))
assert (rows == serial).all(), "the Dask rows differ from the serial ones"
print("rows equal to the serial sweep's")"""),
        new_code_cell("""\
phi0 = rows["impactor.angle_deg"]
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
ax1.plot(phi0, rows["duration"])
ax1.set_ylabel("$t^*$, contact duration (scene's time unit)")
ax2.plot(phi0, rows["reflection_angle_deg"], label="$\\\\varphi^*$")
ax2.plot(phi0, phi0, "k--", lw=0.8, label="$\\\\varphi^* = \\\\varphi_0$")
ax2.set_ylabel("$\\\\varphi^*$, reflection angle (deg)")
ax2.legend(loc="lower right")
for ax in (ax1, ax2):
    ax.set_xlabel("$\\\\varphi_0$, impact angle (deg)")
    ax.grid(alpha=0.3)
fig.suptitle(f"default scene ($\\\\beta = 1$), {len(rows)} points on 2 Dask workers")
plt.show()"""),
        new_markdown_cell("""\
## A two-key grid

`grid=` takes the CLI's `--grid` syntax (`KEY=[log:]A:B:N`); the rows come in the grid's
order, the last key fastest. The support stiffness $k$ sets $\\beta = \\sqrt{k}$ here; the
duration drawn as a heat map over ($\\varphi_0$, $\\beta$)."""),
        new_code_cell("""\
nk, na = 13, 18
long = scene.with_(**{"run.t_max": 1e4})  # small beta: long contacts
grid = si.sweep(long, grid=[f"string.support_stiffness=log:1e-2:1e2:{nk}",
                            f"impactor.angle_deg=0:85:{na}"], solver="moc", client=client)
k = grid["string.support_stiffness"].reshape(nk, na)
a = grid["impactor.angle_deg"].reshape(nk, na)
tau = grid["duration"].reshape(nk, na)  # = tau* here (rho = a = 1, m = 2)
fig, ax = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
mesh = ax.pcolormesh(a[0], np.sqrt(k[:, 0]), np.log10(tau), shading="nearest")
ax.set_yscale("log")
ax.set_xlabel("$\\\\varphi_0$, impact angle (deg)")
ax.set_ylabel("$\\\\beta = h m / (2 \\\\rho a)$ (1)")
fig.colorbar(mesh, ax=ax, label="$\\\\lg \\\\tau^*$ (1)")
ax.set_title(f"contact duration, {len(grid)} points on 2 Dask workers")
plt.show()"""),
        new_code_cell("""\
client.close()
cluster.close()"""),
    ]


NOTEBOOKS = {"impact.ipynb": impact, "seed_figure.ipynb": seed_figure,
             "dask_sweep.ipynb": dask_sweep}


def build(cells: list) -> nbformat.NotebookNode:
    nb = new_notebook(cells=cells, metadata={
        "kernelspec": dict(KERNELSPEC),
        "language_info": {"name": "python"},
    })
    # Stable cell ids (nbformat 4.5 wants them): the notebook's text depends on the cells only.
    for i, c in enumerate(nb.cells):
        c["id"] = f"cell-{i:02d}"
    nbformat.validate(nb)
    return nb


def text(nb: nbformat.NotebookNode) -> str:
    return nbformat.writes(nb) + "\n"


def has_outputs(path: Path) -> bool:
    nb = nbformat.read(path, as_version=4)
    return any(c.get("outputs") or c.get("execution_count") for c in nb.cells
               if c.cell_type == "code")


def main(argv: list) -> int:
    check = argv == ["--check"]
    if argv and not check:
        print(__doc__, file=sys.stderr)
        return 2
    bad = 0
    for name, cells in NOTEBOOKS.items():
        path = HERE / name
        want = text(build(cells()))
        if check:
            if not path.exists():
                print(f"{name}: missing (run examples/notebooks/generate.py)")
                bad += 1
            elif has_outputs(path):
                print(f"{name}: holds outputs (clear them: the notebooks are stored without)")
                bad += 1
            elif path.read_text(encoding="utf-8") != want:
                print(f"{name}: differs from generate.py's cells (run it, or bring the "
                      "notebook's cells into it)")
                bad += 1
            else:
                print(f"{name}: ok")
        else:
            path.write_text(want, encoding="utf-8")
            print(f"wrote {path}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
