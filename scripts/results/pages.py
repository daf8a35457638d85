#!/usr/bin/python3
"""scripts/results/pages.py WORK STAGE — the Markdown pages of scripts/results.sh, from the
outputs of its runs in WORK, written into STAGE (renamed onto OUTDIR by results.sh):

  validation.md   `stringimpact validate`: verdicts per solver and per case, observed orders,
                  the closest calls, failures and skips, the two pictures
  benchmarks.md   the default scene, fresh-process times, the benches' tables, the
                  work-precision and convergence pictures, the extremes matrix, each step's time
  papers.md       seed 000's Figs. 1-2 and its conclusions (a)-(d) checked, the two departures,
                  seed 001's tau3(beta), K(beta) and critical ratios, the impact pictured
  data/           the small CSV/JSON files the pages were computed from (download links)
  *.png, *.pdf    the pictures (PDF where it was drawn)
  results.json    the header and the numbers each page printed; written last

Every number printed is computed here from the JSON/CSV in WORK (never typed); a missing or
malformed input is an error (exit 1), not a page with a hole. Text that came from a program (a
solver's reason, a command line) is escaped for Markdown. The pages are MyST Markdown for
Sphinx: pipe tables, ```{figure} directives, {download} roles.
Debian's python (/usr/bin/python3), standard library only; gnuplot on the fixed scripts beside
this file (data and names as ARG strings).
"""
import csv
import json
import math
import os
import re
import shlex
import shutil
import statistics
import subprocess
import sys
import time

WORK, STAGE = sys.argv[1], sys.argv[2]
HERE = os.path.dirname(os.path.abspath(__file__))
META = json.load(open(os.path.join(WORK, "meta.json"), encoding="utf-8"))
ROOT = META["root"]
QUICK = META["quick"]
DATA = os.path.join(STAGE, "data")
os.makedirs(DATA, exist_ok=True)

TAU, PHI, Z = "τ\\*", "φ\\*", "z\\*"  # Markdown: the asterisk escaped


def _link_base():
    """How the pages name their pictures and data files. The site (docs/) includes these pages
    from its own (```{include} results/papers.md``` in docs/papers.md), and Sphinx resolves a
    relative picture or download against the including page: so when OUTDIR is inside docs/,
    the names are Sphinx's source-absolute ones (/results/x.png); elsewhere, plain names."""
    docs = os.path.join(ROOT, "docs")
    out = os.path.abspath(META["out"])
    if out.startswith(docs + os.sep):
        return "/" + os.path.relpath(out, docs).replace(os.sep, "/") + "/"
    return ""


BASE = _link_base()
# The pages' title level: the site includes them into its own pages (docs/validation.md,
# docs/papers.md: ```{include} results/papers.md``` after a level-2 heading, with or without
# `:start-line: 1`, which drops our title; myst-parser 0.18's include has no heading-offset), so
# a page's title is ## and its sections ###, ####: consecutive levels either way.
TOP = 2


# ---- numbers ---------------------------------------------------------------------------------------
def _exp(s):
    """'1.4e-08' -> '1.4e-8', '2.0e+03' -> '2.0e3'."""
    return re.sub(r"e([-+])0*(\d)", lambda m: "e" + ("-" if m[1] == "-" else "") + m[2], s)


def fin(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def sci(x, d=2):
    """d significant digits, scientific: 1.4e-8 (0 as 0)."""
    if not fin(x):
        return "—"
    return "0" if x == 0 else _exp(f"{x + 0.0:.{d - 1}e}")


def sig(x, d=4):
    """d significant digits, %g style: 0.3772, 1843.5, 2.4e-5 (no negative zero)."""
    return _exp(f"{x + 0.0:.{d}g}") if fin(x) else "—"


def fix(x, d=3):
    return f"{x + 0.0:.{d}f}" if fin(x) else "—"


def ms(seconds, d=3):
    """A time in ms, d significant digits below 1000 ms, whole ms above."""
    if not fin(seconds):
        return "—"
    v = seconds * 1e3
    return f"{v:.0f}" if v >= 10 ** d else sig(v, d)


def secs(x, d=3):
    """A time in s: d significant digits, whole seconds from 10^d s."""
    return (f"{x:.0f}" if x >= 10 ** d else sig(x, d)) if fin(x) else "—"


def ratio(x):
    """A cost ratio: whole numbers from 10 on."""
    return (f"{x:.0f}" if x >= 10 else sig(x, 2)) if fin(x) else "—"


def tolf(x):
    """A tolerance as typed: 1e-4, 3e-7 (one digit times a power of ten; else %g)."""
    if not fin(x) or x <= 0 or x >= 1:
        return sig(x)
    e = math.floor(math.log10(x) + 1e-9)
    m = round(x / 10 ** e, 9)
    return f"{int(m)}e{e}" if m == int(m) else sig(x)


# ---- Markdown ----------------------------------------------------------------------------------------
def md(s):
    """Text from a program, shown as text: Markdown's punctuation escaped, newlines as spaces."""
    s = " ".join(str(s).split())
    return re.sub(r"([\\`*_\[\]{}<>#+!|$~&])", r"\\\1", s)


def code(s, in_table=False):
    """A code span that holds any text (the fence longer than any run of backticks in it)."""
    s = " ".join(str(s).split())
    run = max((len(m) for m in re.findall(r"`+", s)), default=0)
    fence = "`" * (run + 1)
    pad = " " if s.startswith("`") or s.endswith("`") or not s.strip() else ""
    out = f"{fence}{pad}{s}{pad}{fence}"
    return out.replace("|", "\\|") if in_table else out


def table(headers, rows):
    """A pipe table; cells are strings (already formatted and escaped)."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    for r in rows:
        if len(r) != len(headers):
            raise SystemExit(f"pages.py: a table row of {len(r)} cells under {len(headers)} headers: {r}")
        lines.append("| " + " | ".join(str(c) if str(c) != "" else " " for c in r) + " |")
    return "\n".join(lines) + "\n"


def rel_path(p):
    """A path as the reader should see it: WORK/... for the run's temporary directory, relative
    to the repository's root inside it."""
    p = str(p)
    m = re.fullmatch(r"([A-Z_][A-Z0-9_]*)=(/.*)", p)
    if m:  # an environment assignment: VAR=PATH
        return m[1] + "=" + rel_path(m[2])
    for base, shown in ((WORK, "WORK"), (ROOT, "")):
        if p == base:
            return shown or "."
        if p.startswith(base + "/"):
            rest = p[len(base) + 1:]
            return f"{shown}/{rest}" if shown else rest
    return p


def command_of(step):
    return " ".join(shlex.quote(rel_path(a)) for a in STEPS[step]["argv"])


def load_json(*parts):
    with open(os.path.join(WORK, *parts), encoding="utf-8") as f:
        return json.load(f)


def read_csv(*parts, comments=True):
    with open(os.path.join(WORK, *parts), newline="", encoding="utf-8") as f:
        lines = [l for l in f if not (comments and l.startswith("#")) and l.strip()]
    return list(csv.DictReader(lines))


def csv_comments(*parts):
    with open(os.path.join(WORK, *parts), encoding="utf-8") as f:
        return [l[2:].rstrip("\n") for l in f if l.startswith("# ")]


def fl(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


# ---- the steps: argv, exit code, time ---------------------------------------------------------------------
def read_steps():
    steps = {}
    with open(os.path.join(WORK, "logs", "steps"), encoding="utf-8") as f:
        names = [l.strip() for l in f if l.strip()]
    for n in names:
        base = os.path.join(WORK, "logs", n)
        with open(base + ".argv", "rb") as f:
            argv = [a.decode("utf-8", "replace") for a in f.read().split(b"\0")[:-1]]
        with open(base + ".rc", encoding="utf-8") as f:
            rc = int(f.read().strip())
        wall = user = system = None
        try:
            with open(base + ".time", encoding="utf-8") as f:
                last = f.read().strip().splitlines()[-1].split()
            wall, user, system = (float(x) for x in last[:3])
        except (OSError, IndexError, ValueError):
            pass
        with open(base + ".out", encoding="utf-8", errors="replace") as f:
            out = f.read()
        steps[n] = {"argv": argv, "rc": rc, "wall": wall, "user": user, "system": system, "stdout": out}
    return names, steps


STEP_NAMES, STEPS = read_steps()
RUN_SECONDS = time.time() - META["start_epoch"]


def step_time(*names):
    """'W s wall, C s CPU' of the steps named."""
    w = sum(STEPS[n]["wall"] or 0 for n in names if n in STEPS)
    c = sum((STEPS[n]["user"] or 0) + (STEPS[n]["system"] or 0) for n in names if n in STEPS)
    return w, c


# ---- a page ---------------------------------------------------------------------------------------------------
class Page:
    def __init__(self, name, title, steps):
        self.name, self.title, self.steps = name, title, steps
        self.parts = []
        self.numbers = {}
        self.pictures = []
        self.data = []

    def num(self, key, value, formatted):
        """A number the text prints: recorded in results.json under KEY."""
        if key in self.numbers:
            raise SystemExit(f"pages.py: {self.name}: number '{key}' recorded twice")
        self.numbers[key] = value if fin(value) or isinstance(value, (int, str)) else None
        return formatted

    def add(self, text):
        self.parts.append(text.rstrip("\n") + "\n")

    def h(self, level, text):
        """A heading LEVEL levels below the page's title (level 1 would be the title)."""
        self.add("#" * (level + TOP - 1) + " " + text)

    def picture(self, src, name, caption, alt, pdf=None):
        """Copy SRC to STAGE/NAME and show it with CAPTION (Markdown); PDF: a real PDF beside it."""
        copy_checked(src, name, b"\x89PNG")
        self.pictures.append(name)
        links = ""
        if pdf and is_kind(pdf, b"%PDF"):
            pdf_name = os.path.splitext(name)[0] + ".pdf"
            copy_checked(pdf, pdf_name, b"%PDF")
            self.pictures.append(pdf_name)
            links = f" ({{download}}`PDF <{BASE}{pdf_name}>`)"
        alt = json.dumps(" ".join(alt.split()), ensure_ascii=False)  # a YAML string, whatever it holds
        self.add(f"```{{figure}} {BASE}{name}\n:alt: {alt}\n:width: 100%\n\n{caption}{links}\n```")

    def datafile(self, src, name):
        """Copy SRC to STAGE/data/NAME; returns the download link's Markdown."""
        shutil.copyfile(src, os.path.join(DATA, name))
        self.data.append("data/" + name)
        return f"{{download}}`{name} <{BASE}data/{name}>`"

    def header(self):
        m = META
        commit = m["commit"] + ("+dirty" if m["dirty"] else "")
        w, c = step_time(*self.steps)
        cwd = rel_path(m["cwd"])
        mode = ("**quick** (`--quick`: a reduced subset for testing — fewer tolerances, repeats, "
                "angles and cells; not the published numbers)" if QUICK else "full")
        lines = [
            f"{'#' * TOP} {self.title}", "",
            "*Generated by `scripts/results.sh`: every number below was computed from this run's "
            "outputs. Do not edit by hand; rerun the command.*", "",
            f"- **Date (UTC):** {m['date_utc']}",
            f"- **Commit:** {code(commit)}",
            f"- **Machine:** {code(m['uname'])}, {md(m['cpu'])}, "
            f"{self.num('header.cores', m['cores'], str(m['cores']))} cores "
            f"(load average {self.num('header.load_average', m['load_average'], fix(m['load_average'], 2))} "
            "at the start)",
            f"- **Build:** {code(rel_path(m['build']))} ({md(m['build_type'] or 'build type unknown')}; "
            f"{code(m['version'] or 'no --version output')})",
            f"- **Command:** {code(m['command'])}"
            + (f" (run in {code(cwd)})" if cwd not in (".", "") else " (run in the repository's root)"),
            f"- **Mode:** {mode}",
            f"- **Time:** this page's runs {self.num('header.page_wall_seconds', w, fix(w, 1))} s wall "
            f"({self.num('header.page_cpu_seconds', c, fix(c, 1))} s CPU); the whole command "
            f"{self.num('header.run_wall_seconds', RUN_SECONDS, fix(RUN_SECONDS, 0))} s", ""]
        return "\n".join(lines) + "\n"

    def write(self):
        text = self.header() + "\n".join(self.parts)
        with open(os.path.join(STAGE, self.name), "w", encoding="utf-8") as f:
            f.write(text)
        return {"title": self.title, "numbers": self.numbers, "pictures": self.pictures,
                "data": self.data, "steps": self.steps}


def is_kind(path, magic):
    try:
        with open(path, "rb") as f:
            return f.read(len(magic)) == magic
    except OSError:
        return False


def copy_checked(src, name, magic):
    if not is_kind(src, magic):
        raise SystemExit(f"pages.py: {src} is missing or not a {magic!r} file")
    dst = os.path.join(STAGE, name)
    if os.path.abspath(src) != os.path.abspath(dst):
        shutil.copyfile(src, dst)


def gnuplot(script, picture, *args):
    """gnuplot -c scripts/results/SCRIPT PICTURE ARGS... in STAGE (fixed text; the arguments are
    strings). The picture's format from its extension, given as ARG2."""
    fmt = os.path.splitext(picture)[1][1:]
    p = subprocess.run(["gnuplot", "-c", os.path.join(HERE, script), picture, fmt,
                        os.path.join(os.path.dirname(HERE), "gp", "style.gp"), *args],
                       cwd=STAGE, capture_output=True, text=True)
    if p.returncode != 0 or not os.path.exists(os.path.join(STAGE, picture)):
        raise SystemExit(f"pages.py: gnuplot {script} -> {picture} failed: {p.stderr.strip()[:600]}")


# =============================================================================================================
# validation.md
# =============================================================================================================
def validation_page():
    steps = ["validate"] + (["validate_quick"] if "validate_quick" in STEPS else [])
    p = Page("validation.md", "Validation: every solver on every conformance case", steps)
    rows = load_json("validate", "validate.json")
    orders = read_csv("validate", "validate-orders.csv")
    st = STEPS["validate"]
    solvers = list(dict.fromkeys(r["solver"] for r in rows))
    cases = list(dict.fromkeys(r["case"] for r in rows))
    verdicts = ["pass", "fail", "known-failure", "skip"]
    count = {v: sum(r["verdict"] == v for r in rows) for v in verdicts}
    m = re.search(r"(\d+) rows, .* in ([0-9.]+) s", st["stdout"].strip().splitlines()[-1])
    own = float(m[2]) if m else None

    p.add("`stringimpact validate` runs every registered solver on every conformance case it "
          "supports (the cases of `validation/conformance/`, the library the gtest suite "
          "`conformance_tests` runs) and compares each measured error with the error the solver "
          "claimed. A row **passes** when its error is at most its estimate (+1e-12, the "
          "references' own accuracy) or an observed order is at least the declared one − 0.3.")
    p.add(f"Command: {code(command_of('validate'))}")
    p.add(f"**{p.num('rows', len(rows), str(len(rows)))} rows: "
          f"{p.num('pass', count['pass'], str(count['pass']))} pass, "
          f"{p.num('fail', count['fail'], str(count['fail']))} fail, "
          f"{p.num('known_failure', count['known-failure'], str(count['known-failure']))} known failures, "
          f"{p.num('skip', count['skip'], str(count['skip']))} skipped**; exit code "
          f"{p.num('exit_code', st['rc'], str(st['rc']))} (0: no row fails). Wall time "
          f"{p.num('wall_seconds', st['wall'], fix(st['wall'], 1))} s, CPU "
          f"{p.num('cpu_seconds', st['user'] + st['system'], fix(st['user'] + st['system'], 1))} s"
          + (f" (validate's own count: {p.num('validate_reported_seconds', own, fix(own, 1))} s)" if own else "")
          + ".")

    p.h(2, "Verdicts per solver")
    trs = []
    for s in solvers:
        c = [sum(r["solver"] == s and r["verdict"] == v for r in rows) for v in verdicts]
        trs.append([md(s)] + [p.num(f"verdicts.{s}.{v}", n, str(n)) for v, n in zip(verdicts, c)])
    p.add(table(["solver"] + verdicts, trs))

    p.h(2, "Verdicts per case")
    p.add("The tightest margin is the largest measured error over claimed estimate among the "
          "case's passing rows (1 would be at the limit).")
    trs = []
    for cs in cases:
        rr = [r for r in rows if r["case"] == cs]
        c = [sum(r["verdict"] == v for r in rr) for v in verdicts]
        ratios = [r["error"] / r["estimate"] for r in rr if r["verdict"] == "pass" and cs != "order"
                  and fin(r["error"]) and fin(r["estimate"]) and r["estimate"] > 0]
        worst = max(ratios) if ratios else None
        trs.append([code(cs, True), str(len(rr))] + [str(n) for n in c]
                   + [p.num(f"case.{cs}.tightest_margin", worst, sig(worst, 2)) if worst is not None else "—"])
    p.add(table(["case", "rows"] + verdicts + ["tightest margin"], trs))

    p.h(2, "Observed orders")
    p.add("The `order` case: the solver at doubling `--resolution`, the observed order against "
          "the one it declares (`validate-orders.csv`).")
    trs = [[md(o["solver"]), p.num(f"order.{o['solver']}.observed", fl(o["observed"]), fix(fl(o["observed"]), 3)),
            sig(fl(o["declared"]), 3), md(o["verdict"])] for o in orders]
    p.add(table(["solver", "observed order", "declared order", "verdict"], trs))

    p.h(2, "The closest calls")
    p.add("For each case and solver, the passing row whose measured error comes closest to the "
          "claimed estimate; the ten closest of those.")
    best = {}
    for r in rows:
        if (r["verdict"] == "pass" and r["case"] != "order" and fin(r["error"]) and fin(r["estimate"])
                and r["estimate"] > 0 and r["error"] > 0):
            k = (r["case"], r["solver"])
            if k not in best or r["error"] / r["estimate"] > best[k]["error"] / best[k]["estimate"]:
                best[k] = r
    cand = sorted(best.values(), key=lambda r: -r["error"] / r["estimate"])
    trs = [[code(r["case"], True), md(r["solver"]), md(r["quantity"]), sci(r["error"]), sci(r["estimate"]),
            p.num(f"closest.{i}.ratio", r["error"] / r["estimate"], sig(r["error"] / r["estimate"], 2)),
            md(r["detail"][:160])] for i, r in enumerate(cand[:10])]
    p.add(table(["case", "solver", "quantity", "error", "estimate", "error / estimate", "scene and rule"], trs)
          if trs else "No row has both an error and an estimate.")

    p.h(2, "Failures and known failures")
    bad = [r for r in rows if r["verdict"] in ("fail", "known-failure")]
    if bad:
        p.add(table(["case", "solver", "quantity", "verdict", "error", "estimate", "detail"],
                    [[code(r["case"], True), md(r["solver"]), md(r["quantity"]), md(r["verdict"]),
                      sci(r["error"]), sci(r["estimate"]), md(r["detail"][:200])] for r in bad]))
    else:
        p.add("No row failed, and no solver declares a known failure.")

    p.h(2, "Skipped rows")
    p.add("A row is skipped when the solver does not support the scene, refuses it for its work, "
          "or the case does not apply; grouped by case and solver, with the first row's reason.")
    groups = {}
    for r in rows:
        if r["verdict"] == "skip":
            groups.setdefault((r["case"], r["solver"]), []).append(r)
    trs = [[code(cs, True), md(s), str(len(g)), md(g[0]["detail"][:180])] for (cs, s), g in groups.items()]
    p.add(table(["case", "solver", "rows", "first reason"], trs) if trs else "No row was skipped.")

    p.h(2, "Pictures")
    p.picture(os.path.join(WORK, "validate", "validate-errors.png"), "validate-errors.png",
              "Measured error against claimed estimate, log–log, one colour a solver; the line "
              "error = estimate: a point above it fails; failures and known failures ringed.",
              "validate: measured error against claimed estimate")
    p.picture(os.path.join(WORK, "validate", "validate-orders.png"), "validate-orders.png",
              "Observed order against the declared one, per solver, with the pass line "
              "(declared − 0.3).", "validate: observed against declared order")

    if "validate_quick" in STEPS:
        p.h(2, "The quick variant")
        q = load_json("validate-quick", "validate.json")
        qs = STEPS["validate_quick"]
        qc = {v: sum(r["verdict"] == v for r in q) for v in verdicts}
        p.add(f"{code(command_of('validate_quick'))} (the test command's `validate_quick`, fewer "
              f"scenes at `--tol 1e-4`): {p.num('quick.rows', len(q), str(len(q)))} rows, "
              f"{p.num('quick.pass', qc['pass'], str(qc['pass']))} pass, "
              f"{p.num('quick.fail', qc['fail'], str(qc['fail']))} fail, "
              f"{p.num('quick.known_failure', qc['known-failure'], str(qc['known-failure']))} known failures, "
              f"{p.num('quick.skip', qc['skip'], str(qc['skip']))} skipped; exit code {qs['rc']}; "
              f"{p.num('quick.wall_seconds', qs['wall'], fix(qs['wall'], 1))} s wall.")

    p.h(2, "Data")
    p.add("The rows behind this page: "
          + p.datafile(os.path.join(WORK, "validate", "validate.csv"), "validate.csv") + ", "
          + p.datafile(os.path.join(WORK, "validate", "validate.json"), "validate.json") + ", "
          + p.datafile(os.path.join(WORK, "validate", "validate-orders.csv"), "validate-orders.csv") + ".")
    return p


# =============================================================================================================
# benchmarks.md
# =============================================================================================================
def fitted_slope(points):
    """Least-squares slope of log(error) against log(N) through the last three points."""
    pts = [(math.log(n), math.log(e)) for n, e in points if n > 0 and e and e > 0][-3:]
    if len(pts) < 2:
        return None
    mx = statistics.fmean(x for x, _ in pts)
    my = statistics.fmean(y for _, y in pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    return -sum((x - mx) * (y - my) for x, y in pts) / sxx if sxx > 0 else None


def lstsq(rows, ys):
    """Least squares for a few unknowns: the normal equations, by Gaussian elimination."""
    k = len(rows[0])
    a = [[sum(r[i] * r[j] for r in rows) for j in range(k)] + [sum(r[i] * y for r, y in zip(rows, ys))]
         for i in range(k)]
    for c in range(k):
        piv = max(range(c, k), key=lambda i: abs(a[i][c]))
        a[c], a[piv] = a[piv], a[c]
        for i in range(k):
            if i != c:
                f = a[i][c] / a[c][c]
                a[i] = [x - f * y for x, y in zip(a[i], a[c])]
    return [a[i][k] / a[i][i] for i in range(k)]


def benchmarks_page():
    steps = ["default", "central", "bench_moc", "bench_moc_1e-12", "bench_solvers", "bench_spectral",
             "bench_integral", "bench_bounded", "extremes", "figures", "figures_pdf"]
    p = Page("benchmarks.md", "Benchmarks: timings, work and precision", steps)
    p.add("Solve times are `cost.wall_seconds` of the JSON record (the solve alone) or a bench's "
          "in-process median; a *process* time is the whole `stringimpact` process. Errors are "
          "relative, in the solvers' scales (t\\* to t\\*, velocities to V₀), against the reference "
          "named. The machine is the one in the header: on a shared machine the times are loaded.")

    # ---- the default scene ----
    d = load_json("default.json")
    p.h(2, "The default scene")
    p.add(f"Seed 000's β = 1, φ₀ = 45°, V₀ = a (`scenes/default.toml`): `stringimpact run --solver "
          f"S --tol 1e-8 --json`, {d['repeats']} runs each; the solve time is the median "
          "(min–max in the next columns).")
    trs = []
    for s in ("moc", "integral"):
        r = d[f"{s}_1e-8"]
        trs.append([md(s), p.num(f"default.{s}.tau_star", r["duration"], sig(r["duration"], 10)),
                    p.num(f"default.{s}.K", r["restitution"], sig(r["restitution"], 10)),
                    p.num(f"default.{s}.phi_star_deg", r["reflection_angle_deg"], sig(r["reflection_angle_deg"], 10)),
                    p.num(f"default.{s}.z_star", r["z_star"], sig(r["z_star"], 10)),
                    p.num(f"default.{s}.estimate", r["error_estimate"], sci(r["error_estimate"])),
                    sci(r["energy_drift"]), sci(r["wave_momentum_drift"]),
                    p.num(f"default.{s}.solve_ms", r["wall"]["median"], ms(r["wall"]["median"])),
                    ms(r["wall"]["min"]), ms(r["wall"]["max"]), str(r["resolution"]), str(r["levels"])])
    p.add(table(["solver", TAU, "K", PHI + " [°]", Z, "estimate", "energy drift", "wave-momentum drift",
                 "solve [ms]", "min [ms]", "max [ms]", "steps/μ", "levels"], trs))
    a, b = d["moc_1e-8"], d["integral_1e-8"]
    dt = abs(a["duration"] - b["duration"])
    p.add(f"moc and integral differ by {p.num('default.diff_tau', dt, sci(dt))} in {TAU} "
          f"({p.num('default.diff_tau_rel', dt / b['duration'], sci(dt / b['duration']))} relative), "
          f"by {p.num('default.diff_K', abs(a['restitution'] - b['restitution']), sci(abs(a['restitution'] - b['restitution'])))} in K "
          f"and by {p.num('default.diff_phi_deg', abs(a['reflection_angle_deg'] - b['reflection_angle_deg']), sci(abs(a['reflection_angle_deg'] - b['reflection_angle_deg'])))}° in {PHI}.")

    p.h(3, "A fresh process's one solve")
    p.add(f"{d['fresh_runs']} fresh processes of each command (the JSON read after each run): "
          "the record's solve time and the whole process's wall time as seen from Python.")
    trs = []
    for tol in ("1e-9", "1e-12"):
        r = d[f"moc_fresh_{tol}"]
        trs.append([code(f"stringimpact run --solver moc --tol {tol} --json", True),
                    p.num(f"fresh.{tol}.solve_ms", r["wall"]["median"], ms(r["wall"]["median"])),
                    ms(r["wall"]["min"]), ms(r["wall"]["max"]),
                    p.num(f"fresh.{tol}.process_ms", r["process"]["median"], ms(r["process"]["median"])),
                    sci(r["error_estimate"]), md(str(r["tolerance_met"]).lower()), str(r["resolution"])])
    p.add(table(["command", "solve, median [ms]", "min [ms]", "max [ms]", "process, median [ms]",
                 "estimate", "tolerance met", "steps/μ"], trs))
    for tol in ("1e-11", "1e-12"):
        r = d[f"auto_{tol}"]
        if r["status"] != "ok":
            p.add(f"`stringimpact run --tol {tol}` (`--solver auto`): {md(r['status'])}: {md(r['message'])}")
            continue
        p.add(f"`stringimpact run --tol {tol}` (`--solver auto`, the default) takes "
              f"**{md(r['solver'])}**: estimate {p.num(f'auto.{tol}.estimate', r['error_estimate'], sci(r['error_estimate']))}, "
              f"tolerance met: {str(r['tolerance_met']).lower()}, solve "
              f"{p.num(f'auto.{tol}.solve_ms', r['wall_seconds'], ms(r['wall_seconds']))} ms.")

    # ---- bench_moc ----
    bm = load_json("bench_moc.json")
    b12 = load_json("bench_moc_1e-12.json")
    p.h(2, "Work–precision of moc (`bench_moc`)")
    p.add(f"{code(command_of('bench_moc'))} and {code(command_of('bench_moc_1e-12'))}: moc in "
          "process on the default scene, the median of the repeats; errors against "
          f"{md(bm['reference']['solver'])} at --tol {sig(bm['reference']['tol'])} (its estimate "
          f"{p.num('bench_moc.reference_estimate', bm['reference']['estimate'], sci(bm['reference']['estimate']))}).")
    trs = [[tolf(r["tol"]), p.num(f"bench_moc.{tolf(r['tol'])}.wall_ms", r["wall_ms"], sig(r["wall_ms"], 3)),
            sci(r["error_tau"]), sci(r["error_K"]), sci(r["estimate"]), str(r["resolution"]), str(r["cells"])]
           for r in bm["rows"] + b12["rows"]]
    p.add(table(["--tol", "solve [ms]", f"error {TAU}", "error K", "estimate", "steps/μ", "cells"], trs))
    if bm.get("process"):
        pr = bm["process"]
        p.add(f"The whole process {code(pr['command'])}: median "
              f"{p.num('bench_moc.process_median_ms', pr['median_ms'], sig(pr['median_ms'], 3))} ms, min "
              f"{p.num('bench_moc.process_min_ms', pr['min_ms'], sig(pr['min_ms'], 3))} ms over {pr['runs']} runs.")
    p.add("Data: " + p.datafile(os.path.join(WORK, "bench_moc.csv"), "bench_moc.csv") + ".")

    if d.get("levels"):
        ref = d["levels_reference"]
        lv = d["levels"]
        p.h(3, "The error expansion of moc's levels")
        p.add(f"moc's raw levels (`stringimpact run --solver moc --resolution N --json`: one level, "
              f"not extrapolated) against integral at --tol 1e-11 (estimate {sci(ref['error_estimate'])}). "
              "On an infinite string the error should expand in even powers of 1/N only (the "
              "levels are Richardson-extrapolated in 2, 4, 6, …): a least-squares fit of "
              "c₂/N² + c₃/N³ + c₄/N⁴ through N = " + ", ".join(str(r["resolution"]) for r in lv)
              + " steps per μ gives the odd term's weight c₃/c₂.")
        trs = []
        for key, what in (("duration", TAU), ("tangential_velocity", "l′ (end)")):
            ys = [r[key] - ref[key] for r in lv]
            c2, c3, c4 = lstsq([[r["resolution"] ** -2.0, r["resolution"] ** -3.0, r["resolution"] ** -4.0] for r in lv], ys)
            trs.append([what, sci(c2, 3), sci(c3, 3), sci(c4, 3),
                        p.num(f"levels.{key}.c3_over_c2", c3 / c2, sci(c3 / c2, 2))]
                       + [sci(y, 3) for y in ys])
        p.add(table(["quantity", "c₂", "c₃", "c₄", "c₃/c₂"] + [f"error at N = {r['resolution']}" for r in lv], trs))

    # ---- central impact against the oracle ----
    c = load_json("central.json")
    p.h(2, "Central impact against the Laplace oracle")
    p.add(f"`scenes/default.toml` with φ₀ = 0 and support_stiffness = β²: moc at --tol "
          f"{sig(c['moc_tol'])} against `analytic` (the Laplace-transform solution).")
    trs = []
    for r in c["rows"]:
        mo, ox = r["moc"], r["oracle"]
        if mo["status"] != "ok" or ox["status"] != "ok":
            trs.append([sig(r["beta"]), md(mo["status"]), md(ox["status"]), "—", "—", "—", "—", "—"])
            continue
        err = abs(mo["duration"] - ox["duration"]) / ox["duration"]
        bkey = sig(r["beta"])
        trs.append([bkey, p.num(f"central.{bkey}.tau_moc", mo["duration"], sig(mo["duration"], 12)),
                    p.num(f"central.{bkey}.tau_oracle", ox["duration"], sig(ox["duration"], 12)),
                    sig(mo["restitution"], 12), sig(ox["restitution"], 12), sci(mo["error_estimate"]),
                    p.num(f"central.{bkey}.error_tau", err, sci(err)),
                    ms(mo["wall_seconds"])])
    p.add(table(["β", f"{TAU} moc", f"{TAU} oracle", "K moc", "K oracle", "moc estimate",
                 f"error {TAU} (relative)", "moc solve [ms]"], trs))

    # ---- figures.sh: work-precision and convergence ----
    fj = load_json("figures", "figures.json")
    p.h(2, "Work–precision pictures (`scripts/figures.sh`)")
    tols = sorted({fl(r["tol"]) for tag in ("default", "central", "bounded")
                   for r in read_csv("figures", f"wp-{tag}.csv") if fl(r["tol"])})
    p.add(f"{code(command_of('figures'))}: every solver that supports the scene at `--tol` "
          f"{tolf(tols[-1])} … {tolf(tols[0])}, each point a `stringimpact run … --json` under a timeout; "
          "measured error solid, claimed estimate dashed, against the solve time. A point above its "
          "estimate would be a solver overclaiming.")
    for tag in ("default", "central", "bounded"):
        k = f"wp-{tag}"
        rows = read_csv("figures", k + ".csv")
        note = csv_comments("figures", k + ".csv")[1]
        p.h(3, md(fj[k]["title"]))
        p.add("Reference: " + md(note.removeprefix("reference: ")) + ".")
        trs, over = [], 0
        for s in fj[k]["solvers"]:
            pts = [r for r in rows if r["solver"] == s and r["status"] == "ok" and fl(r["error"]) is not None]
            drawn = [r for r in pts if fl(r["error"]) > 0]
            over_s = sum(fl(r["error"]) > fl(r["estimate"]) + 1e-12 for r in drawn if fl(r["estimate"]) is not None)
            over += over_s
            other = sorted({r["status"] for r in rows if r["solver"] == s and r["status"] != "ok"})
            if not drawn:
                trs.append([md(s), "—", "—", "—", "—", str(len(pts)), "—",
                            md(", ".join(other) or ("the reference" if pts else "no answer"))])
                continue
            best = min(drawn, key=lambda r: (fl(r["error"]), fl(r["wall_seconds"])))
            trs.append([md(s), p.num(f"{k}.{s}.best_error", fl(best["error"]), sci(fl(best["error"]))),
                        tolf(fl(best["tol"])), p.num(f"{k}.{s}.best_ms", fl(best["wall_seconds"]), ms(fl(best["wall_seconds"]))),
                        sci(fl(best["estimate"])), str(len(drawn)), p.num(f"{k}.{s}.over", over_s, str(over_s)),
                        md(", ".join(other) or "—")])
        p.add(table(["solver", "smallest error", "at --tol", "solve [ms]", "its estimate", "points",
                     "errors above the estimate", "other points"], trs))
        p.num(f"{k}.over_total", over, str(over))
        p.picture(os.path.join(WORK, "figures", k + ".png"), k + ".png",
                  f"Work–precision, {md(fj[k]['title'])}: relative error (dimensionless) against the "
                  "solve time `cost.wall_seconds` [s], log–log; " +
                  ("every measured error is below its estimate." if over == 0 else
                   f"{over} measured error(s) above their estimate."),
                  f"work-precision diagram, {fj[k]['title']}", os.path.join(WORK, "figures", k + ".pdf"))
        p.add("Data: " + p.datafile(os.path.join(WORK, "figures", k + ".csv"), k + ".csv") + ".")

    p.h(2, "Convergence pictures (`scripts/figures.sh`)")
    for tag in ("central", "bounded"):
        k = f"conv-{tag}"
        rows = read_csv("figures", k + ".csv")
        p.h(3, md(fj[k]["title"]))
        trs = []
        for s, order in zip(fj[k]["solvers"], fj[k]["orders"]):
            pts = [(int(r["resolution"]), fl(r["error"])) for r in rows
                   if r["solver"] == s and r["status"] == "ok" and fl(r["error"]) is not None]
            slope = fitted_slope(pts)
            over = sum(fl(r["error"]) > fl(r["estimate"]) for r in rows if r["solver"] == s and r["status"] == "ok"
                       and fl(r["error"]) is not None and fl(r["estimate"]) is not None)
            trs.append([md(s), sig(order, 3), p.num(f"{k}.{s}.slope", slope, fix(slope, 2)),
                        str(len(pts)), f"{pts[0][0]} … {pts[-1][0]}" if pts else "—",
                        sci(pts[-1][1]) if pts else "—", p.num(f"{k}.{s}.over", over, str(over))])
        p.add("The observed order is the least-squares slope of log error against log N through "
              "each solver's last three resolutions.")
        p.add(table(["solver", "declared order", "observed order", "points", "N", "last error",
                     "errors above the estimate"], trs))
        p.picture(os.path.join(WORK, "figures", k + ".png"), k + ".png",
                  f"Convergence, {md(fj[k]['title'])}: relative error (dimensionless) against "
                  "`--resolution` N (each solver's unit), log–log, the declared order drawn as "
                  "N^−p (dotted), the estimate at each N.", f"convergence, {fj[k]['title']}",
                  os.path.join(WORK, "figures", k + ".pdf"))
        p.add("Data: " + p.datafile(os.path.join(WORK, "figures", k + ".csv"), k + ".csv") + ".")

    # ---- bench_solvers ----
    bs = load_json("bench_solvers.json")
    p.h(2, "Every solver at equal error (`bench_solvers`)")
    p.add(f"{code(command_of('bench_solvers'))}: every registered solver, in process, --tol 1e-3 … "
          "1e-8; then each solver's most accurate point against the time moc needs for an error "
          "at least as small.")
    trs = []
    for ci, cs in enumerate(bs["cases"]):
        for e in cs["equal_error"]:
            trs.append([md(cs["name"]), md(e["solver"]),
                        p.num(f"bench_solvers.{ci}.{e['solver']}.error", e["error"], sci(e["error"])),
                        p.num(f"bench_solvers.{ci}.{e['solver']}.seconds", e["seconds"], sig(e["seconds"], 3)),
                        sig(e["moc_seconds"], 3) if e["moc_seconds"] is not None else "—",
                        p.num(f"bench_solvers.{ci}.{e['solver']}.ratio", e["ratio"], ratio(e["ratio"]))
                        if e["ratio"] is not None else "moc does not reach it"])
    p.add(table(["scene", "solver", "its smallest error", "its time [s]", "moc's time [s]", "ratio"], trs))
    for cs in bs["cases"]:
        for r in cs["refusals"]:
            p.add(f"- {md(cs['name'])}: {md(r['solver'])} refuses: {md(r['reason'][:200])}")
    trs = [[md(cs["name"]), md(pt["solver"]), tolf(pt["tol"]), sci(pt["error"]), sci(pt["estimate"]),
            sig(pt["seconds"], 3)] for cs in bs["cases"] for pt in cs["points"]]
    p.add("Every point, with the reference of each scene: " + "; ".join(
        f"{md(cs['name'])}: {md(cs['reference'])} (estimate {sci(cs['reference_estimate'])})" for cs in bs["cases"]) + ".")
    p.add(table(["scene", "solver", "--tol", "error", "estimate", "time [s]"], trs))

    # ---- bench_spectral ----
    sp = load_json("bench_spectral.json")
    p.h(2, "spectral against moc (`bench_spectral`)")
    p.add(f"{code(command_of('bench_spectral'))}: the default scene, errors against moc at --tol "
          f"{sig(sp['reference']['tol'])} (absolute in {TAU} and K).")
    trs = [[md(r["solver"]), tolf(r["tol"]),
            p.num(f"bench_spectral.{r['solver']}.{tolf(r['tol'])}.wall_ms", r["wall_ms"], ms(r["wall_ms"] / 1e3)),
            sci(r["error_tau"]), sci(r["error_K"]), sci(r["estimate"]), str(r["resolution"])] for r in sp["rows"]]
    p.add(table(["solver", "--tol", "solve [ms]", f"error {TAU}", "error K", "estimate", "resolution"], trs))
    p.add("spectral's convergence in the number of sine modes M at a fixed horizon, default scene, "
          f"with the kink correction (error against moc), and the end time {TAU} without it "
          "(the truncated series' Gibbs oscillation ends the contact spuriously early):")
    p.add(table(["M", f"error {TAU}", "error K", f"{TAU} without the correction"],
                [[str(r["modes"]), sci(r["error_tau"]), sci(r["error_K"]), sig(r["tau_no_correction"], 6)]
                 for r in sp["modes_default"]]))
    p.add("The same at h = 0, φ₀ = 30°, t = 2, against the closed form (— : the run failed, the "
          "point reaching the wave speed):")
    p.add(table(["M", "error u₀, corrected", "error l′, corrected", "error u₀, uncorrected", "error l′, uncorrected"],
                [[str(r["modes"]), sci(r["u0"]), sci(r["l_dot"]), sci(r["u0_no_correction"]),
                  sci(r["l_dot_no_correction"])] for r in sp["modes_h0"]]))

    # ---- bench_integral ----
    bi = load_json("bench_integral.json")
    p.h(2, "The integral solver (`bench_integral`)")
    ref = bi["reference"]
    p.add(f"{code(command_of('bench_integral'))}. Default scene, against the reference {TAU} = "
          f"{sig(ref['tau_star']['integral'], 14)} (integral at 1e-12; moc at 1e-12 is "
          f"{p.num('bench_integral.ref_diff_tau', ref['tau_star']['difference'], sci(ref['tau_star']['difference']))} from it):")
    trs = [[md(r["solver"]), tolf(r["tol"]),
            p.num(f"bench_integral.{r['solver']}.{tolf(r['tol'])}.wall_ms", r["wall_ms"], ms(r["wall_ms"] / 1e3)),
            sci(r["error_tau"]), sci(r["error_K"]), sci(r["estimate"]), str(r["resolution"]), str(r["levels"]),
            "yes" if r["estimate_too_small"] else "no"] for r in bi["wp"]]
    p.add(table(["solver", "--tol", "solve [ms]", f"error {TAU} (relative)", "error K", "estimate",
                 "steps/μ", "levels", "estimate below the error"], trs))
    o = bi["oracle"]
    p.add(f"Central impact at β = {sig(o['beta'])} to --tol {sig(o['tol'])} ({TAU} = "
          f"{sig(o['tau_star'], 12)} from the oracle): the fast convolution path against direct quadrature.")
    p.add(table(["path", "wall [s]", f"error {TAU} (relative)", "error K", "estimate", "steps/μ", "work"],
                [[md(r["path"]), p.num(f"bench_integral.central.{r['path']}.seconds", r["wall_seconds"], sig(r["wall_seconds"], 3)),
                  sci(r["error_tau"]), sci(r["error_K"]), sci(r["estimate"]), str(r["resolution"]), str(r["work"])]
                 for r in bi["central"]]))
    p.add(table(["steps/μ", "steps", "fast [s]", "direct [s]"],
                [[str(r["steps_per_mu"]), str(r["steps"]), sig(r["fast_seconds"], 3),
                  sig(r["direct_seconds"], 3) if r["direct_seconds"] is not None else "—"] for r in bi["single"]]))
    p.add("Bessel functions J₀, J₁ on 0 ≤ z ≤ 60 (the kernel's range), against Boost.Math in long double:")
    p.add(table(["function", "max abs error", "max rel error where \\|J\\| > 0.1", "ns per call"],
                [[md(r["function"]), sci(r["max_abs_error"]), sci(r["max_rel_error"]), sig(r["ns_per_call"], 3)]
                 for r in bi["bessel"]]))

    # ---- bench_bounded ----
    bb = load_json("bench_bounded.json")
    p.h(2, "Bounded strings (`bench_bounded`)")
    p.add(f"{code(command_of('bench_bounded'))}: seed 001's canonical central impact (ends ∓1), "
          "errors against `analytic` (the method of steps); *last end* is the end of the last "
          "contact, *its estimate* that contact's own estimate times its end (the bound its error "
          "is held to), *estimate* the first contact's.")
    trs = []
    for r in bb["rows"]:
        if "failed" in r:
            trs.append([md(r["solver"]), sig(r["beta"]), tolf(r["tol"]), md("failed: " + r["failed"][:80])] + ["—"] * 6)
            continue
        key = f"bench_bounded.{r['solver']}.{sig(r['beta'])}.{tolf(r['tol'])}"
        trs.append([md(r["solver"]), sig(r["beta"]), tolf(r["tol"]), p.num(key + ".wall_ms", r["wall_ms"], ms(r["wall_ms"] / 1e3)),
                    sci(r["error_tau3"]), sci(r["error_K"]),
                    sci(r["error_last_end"]) if r["error_last_end"] is not None else md(r["last_end_note"]),
                    sci(r["estimate_last_end"]), sci(r["estimate"]), str(r["contacts"])])
    p.add(table(["solver", "β", "--tol", "solve [ms]", "error τ₃", "error K", "error last end",
                 "its estimate", "estimate", "contacts"], trs))
    if bb["critical"]:
        cr = bb["critical"]
        p.add(f"`critical` with moc over mass ∈ (0, 56] at --tol {sig(cr['tol'])}: "
              f"{p.num('bench_bounded.critical.jumps', cr['jumps'], str(cr['jumps']))} jumps, "
              f"{cr['solves']} solves, {p.num('bench_bounded.critical.seconds', cr['seconds'], sig(cr['seconds'], 3))} s, "
              f"each β_n within {p.num('bench_bounded.critical.max_beta_error', cr['max_beta_error'], sci(cr['max_beta_error']))} "
              "of the bench's exact values.")

    # ---- the extremes matrix ----
    ex = load_json("extremes.json")
    p.h(2, "The extremes: seed 000's matrix")
    p.add("`scenes/default.toml` with `--set string.support_stiffness=β² --set impactor.angle_deg=φ₀ "
          f"--set run.t_max=1e6`, each solver named, --tol {sig(ex['tol'])}, the whole process timed, "
          f"one run at a time, a {sig(ex['limit_seconds'])} s limit a run. The error of moc (relative, in "
          f"{TAU}) is against `analytic` (central impact: the Laplace oracle) or, where no exact "
          "reduction exists, `integral` at --tol 1e-8 where it met that (its estimate given); blank "
          "where no reference was computed."
          + (" **Quick run: moc only, references from analytic only.**" if QUICK else ""))
    sol = ex["solvers"]

    def why(r):
        """A refusal or failure in few words: the CLI's prefixes ("solver 'X' does not support this
        scene: X: ", "solver 'X' failed: X: refused before starting: ") said shortly."""
        m = r["message"]
        for pat, say in ((r"solver '([^']+)' does not support this scene: \1: ", "not supported: "),
                         (r"solver '([^']+)' failed: \1: refused before starting: ", "refused up front: "),
                         (r"solver '([^']+)' failed: \1: ", "failed: ")):
            mm = re.match(pat, m)
            if mm:
                m = say + m[mm.end():]
                break
        else:
            m = f"{r['status']}: {m}"
        if len(m) > 90:
            m = m[:90].rsplit(" ", 1)[0] + " …"
        return m

    def cellstr(r):
        if r["status"] != "ok":
            return md(why(r)) + f" ({fix(r['process_seconds'], 2)} s)"
        return (f"{sig(r['duration'], 10)}, {sci(r['error_estimate'], 1)}, {fix(r['process_seconds'], 2)} s"
                + ("" if r["tolerance_met"] else " **not met**"))

    trs, over, answered = [], 0, 0
    for cl in ex["cells"]:
        m = cl["moc"]
        err = ""
        if m["status"] == "ok":
            answered += 1
            if cl["reference"]:
                rf = cl["reference"]
                e = abs(m["duration"] - rf["duration"]) / rf["duration"]
                over += e > m["error_estimate"]
                err = (p.num(f"extremes.{cl['beta']}.{cl['phi0']}.moc_error", e, sci(e)) + f" ({md(rf['solver'])}"
                       + ("" if rf["solver"] == "analytic" else f", est. {sci(rf['error_estimate'], 1)}") + ")"
                       + (" **above the estimate**" if e > m["error_estimate"] else ""))
        trs.append([md(cl["beta"]), md(cl["phi0"]), cellstr(m), err] + [cellstr(cl[s]) for s in sol[1:]])
    p.add(table(["β", "φ₀ [°]", f"moc: {TAU}, estimate, wall", "error of moc (against)"]
                + [md(s) + f": {TAU}, estimate, wall" for s in sol[1:]], trs))
    mx = max((cl["moc"]["process_seconds"] for cl in ex["cells"] if cl["moc"]["status"] == "ok"), default=None)
    p.add(f"moc answers {p.num('extremes.moc_answered', answered, str(answered))} of {len(ex['cells'])} cells, "
          f"each in at most {p.num('extremes.moc_max_seconds', mx, fix(mx, 2))} s; "
          f"{p.num('extremes.moc_over', over, str(over))} of its errors against a reference exceed its estimate.")

    # ---- how long each step took ----
    p.h(2, "How long each step of this run took")
    p.add(f"The whole command took {p.num('run_seconds', RUN_SECONDS, fix(RUN_SECONDS, 0))} s "
          "(wall, one step at a time).")
    trs = [[code(n, True), code(command_of(n)[:150] + ("…" if len(command_of(n)) > 150 else ""), True),
            str(STEPS[n]["rc"]), p.num(f"step.{n}.wall", STEPS[n]["wall"], fix(STEPS[n]["wall"], 1)),
            fix((STEPS[n]["user"] or 0) + (STEPS[n]["system"] or 0), 1)] for n in STEP_NAMES]
    p.add(table(["step", "command (WORK: the run's temporary directory)", "exit", "wall [s]", "CPU [s]"], trs))
    return p


# =============================================================================================================
# papers.md
# =============================================================================================================
def read_skew_rows():
    rows = []
    for r in read_csv("figures", "skew", "skew.csv"):
        rows.append({k: fl(v) for k, v in r.items()})
    s10 = load_json("skew_beta10.json")
    for r in s10["rows"]:
        ok = r["status"] == "ok" and r.get("ended")
        rows.append({"beta": r["beta"], "phi0_deg": r["phi0_deg"],
                     "tau_star": r.get("tau_star") if ok else None, "K": r.get("restitution") if ok else None,
                     "phi_star_deg": r.get("reflection_angle_deg") if ok else None,
                     "z_star": r.get("z_star") if ok else None,
                     "error_estimate": r.get("error_estimate") if ok else None})
    return rows


def by_beta(rows):
    out = {}
    for r in rows:
        if r["K"] is not None:
            out.setdefault(r["beta"], []).append(r)
    for b in out:
        out[b].sort(key=lambda r: r["phi0_deg"])
    return dict(sorted(out.items(), key=lambda kv: -kv[0]))


def ang(x):
    """An angle of the grid as typed: 45, 89.99."""
    return sig(x, 6)


def papers_page():
    steps = ["figures", "skew_beta10", "confirm", "bounded", "figure_bounded_pdf"]
    p = Page("papers.md", "The papers' results reproduced", steps)
    rows = read_skew_rows()
    B = by_beta(rows)
    betas = list(B)
    fails = read_csv("figures", "skew", "skew-failures.csv")
    n_script = sum(1 for r in rows if r["beta"] != 10)
    p.add("The two source papers, recomputed by this program: seed 000 (skew impact of a point "
          "on an infinite string on an elastic support) and seed 001 (central impact on a bounded "
          "fixed–fixed string). Dimensionless as in seed 000: τ = 2ρa t/m, z = 2ρl/m, "
          "β = hm/(2ρa), K = (l′² + u₀′²)/V₀² (the energy coefficient of restitution), "
          "φ\\* = atan(l′/u₀′) at the end of contact; in `scenes/default.toml` ρ = T = 1 and "
          "m = 2, so t = τ and β = h = √(support_stiffness).")

    # ---- seed 000 ----
    p.h(2, "Seed 000: Figs. 1–2, K and φ\\* against the impact angle φ₀")
    grid = sorted({r["phi0_deg"] for r in rows if r["beta"] != 10})
    p.add(f"moc at --tol 1e-6, V₀ = a, φ₀ at {len(grid)} angles from {ang(grid[0])}° to {ang(grid[-1])}°: "
          f"β = 100, 1, 0.01 from {code(command_of('figures'))} (its "
          f"`scripts/figure-skew.sh`, {p.num('skew.cells', n_script, str(n_script))} cells, "
          f"{p.num('skew.cells_without_result', len(fails), str(len(fails)))} without a result or "
          "below the tolerance"
          + (": " + "; ".join(md(f"β = {f['beta']}, φ₀ = {f['phi0_deg']}: {f['status']}") for f in fails[:6]) if fails else "")
          + f"), and β = 10 from {code(command_of('skew_beta10'))}.")
    csvp = os.path.join(STAGE, "data", "seed000.csv")
    with open(csvp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["beta", "phi0_deg", "tau_star", "K", "phi_star_deg", "z_star", "error_estimate",
                    "phi_star_minus_phi0_deg", "K_minus_K0"])
        for b, rr in B.items():
            k0 = rr[0]["K"] if rr[0]["phi0_deg"] == 0 else None
            for r in rr:
                w.writerow([repr(b), repr(r["phi0_deg"])] + [repr(r[k]) for k in ("tau_star", "K", "phi_star_deg", "z_star", "error_estimate")]
                           + [repr(r["phi_star_deg"] - r["phi0_deg"]), repr(r["K"] - k0) if k0 is not None else "NaN"])
            w.writerow([])
            w.writerow([])
    p.data.append("data/seed000.csv")
    blist = " ".join(repr(b) for b in betas)
    for ext in ("png", "pdf"):
        gnuplot("seed000.gp", f"seed000-figs.{ext}", "data/seed000.csv", blist)
    p.picture(os.path.join(STAGE, "seed000-figs.png"), "seed000-figs.png",
              "Seed 000's Figs. 1–2 recomputed: the energy coefficient of restitution K "
              "(dimensionless) and the reflection angle φ\\* [°] against the impact angle φ₀ [°], for "
              + ", ".join(f"β = {sig(b)}" for b in betas) + "; the line φ\\* = φ₀ dashed.",
              "K and phi* against phi0 for several beta", os.path.join(STAGE, "seed000-figs.pdf"))
    p.picture(os.path.join(WORK, "figures", "skew", "skew.png"), "skew.png",
              "The four quantities of seed 000's figures as `scripts/figure-skew.sh` draws them: "
              "lg τ\\*, K, φ\\* [°] and z\\* (log scale) against φ₀ [°], β = 100, 1, 0.01.",
              "figure-skew.sh: lg tau*, K, phi*, z* against phi0")
    p.add("Data: " + p.datafile(os.path.join(WORK, "figures", "skew", "skew.csv"), "skew.csv")
          + f" (figure-skew.sh), {{download}}`seed000.csv <{BASE}data/seed000.csv>` (all β, with φ\\* − φ₀ and K − K(0°)), "
          f"{{download}}`seed000-confirm.csv <{BASE}data/seed000-confirm.csv>` (the re-solves below).")

    show = [0, 15, 30, 45, 60, 75, 85, 89, 89.99]
    trs = []
    for b, rr in B.items():
        for r in rr:
            if any(abs(r["phi0_deg"] - a) < 1e-9 for a in show):
                trs.append([sig(b), ang(r["phi0_deg"]), sig(r["tau_star"], 6), sig(r["K"], 6),
                            sig(r["phi_star_deg"], 7), sig(r["z_star"], 5), sci(r["error_estimate"])])
    p.add("Selected values:")
    p.add(table(["β", "φ₀ [°]", TAU, "K", PHI + " [°]", Z, "estimate"], trs))

    # ---- the conclusions ----
    p.h(3, "Seed 000's conclusions, checked one by one")
    p.add("Each check is over the grid of angles above, for each β computed (a rise or fall "
          "smaller than 1e-6 relative, the solves' tolerance, is not counted).")

    def monotone(rr, key):
        """The largest fall of KEY as phi0 grows (from the highest value before to a later one),
        relative to that value, and the two angles: (fall, (from, to)); fall 0 if it never falls."""
        worst, where, top = 0.0, None, None
        for r in rr:
            v = r[key]
            if v is None:
                continue
            if top is None or v >= top[0]:
                top = (v, r["phi0_deg"])
                continue
            fall = (top[0] - v) / max(abs(top[0]), 1e-300)
            if fall > worst:
                worst, where = fall, (top[1], r["phi0_deg"])
        return worst, where

    items, holds, broken = [], [], []
    for key, what in (("tau_star", "the contact time τ\\*"), ("z_star", "the slide z\\*"), ("K", "the restitution K")):
        rising, falling = [], []
        for b, rr in B.items():
            fall, where = monotone(rr, key)
            bk = sig(b)
            if fall <= 1e-6:
                rising.append(bk)
            else:
                falling.append(f"β = {bk} (by {p.num(f'a.{key}.{bk}.fall', fall, sci(fall))} relative, "
                               f"from φ₀ = {ang(where[0])}° to {ang(where[1])}°)")
        if not falling:
            items.append(f"{what} rises at every β computed")
            holds.append(what.split()[-1])
        else:
            broken.append(what.split()[-1])
            items.append(f"{what} " + (f"rises at β = {', '.join(rising)} but " if rising else "")
                         + "**falls** at " + " and ".join(falling))
    p.add("**(a) “An increase in the angle of impact leads to an increase in the time of contact, "
          "the distance covered by the material point, and the coefficient of restitution.”** "
          "As φ₀ grows, " + "; ".join(items) + ". "
          + (f"So (a) holds for {' and '.join(holds) or 'none of the three'}"
             + ("" if not broken else f", not for {' and '.join(broken)} at every β")) + ".")

    parts = []
    for b, rr in B.items():
        r = min((r for r in rr if r["phi0_deg"] > 0), key=lambda r: r["phi_star_deg"] - r["phi0_deg"])
        dmin = r["phi_star_deg"] - r["phi0_deg"]
        bk = sig(b)
        v = p.num(f"b.{bk}.min_phi_star_minus_phi0", dmin, sci(dmin))
        parts.append(f"β = {bk}: min(φ\\* − φ₀) = {v}° at φ₀ = {ang(r['phi0_deg'])}°"
                     + (" (**below**)" if dmin < -1e-9 else ""))
    p.add("**(b) “The inequality φ\\* ≥ φ₀ holds for any β ≠ 0.”** " + "; ".join(parts) + ".")

    # (c): as beta falls, at each common angle
    common = sorted(set.intersection(*[{r["phi0_deg"] for r in rr} for rr in B.values()]))
    look = {b: {r["phi0_deg"]: r for r in rr} for b, rr in B.items()}
    order = sorted(B, reverse=True)  # beta falling

    def grows_as_beta_falls(key, sign=1):
        bad = [a for a in common if any(sign * (look[b1][a][key] - look[b0][a][key]) < 0
                                        for b0, b1 in zip(order, order[1:]))]
        return bad
    lo, hi = order[0], order[-1]
    tb, zb, kb = grows_as_beta_falls("tau_star"), grows_as_beta_falls("z_star", 1), grows_as_beta_falls("K", -1)
    phib = grows_as_beta_falls("phi_star_deg")
    a45 = min(common, key=lambda a: abs(a - 45))
    near = None
    b1 = next((b for b in order if abs(b - 1) < 1e-12), None)
    if b1 is not None:
        for a in sorted(common, reverse=True):
            if abs(look[hi][a]["K"] - look[b1][a]["K"]) >= 0.02:
                break
            near = a
    kmin_hi = min(look[hi][a]["K"] for a in common)
    kmax_hi = max(look[hi][a]["K"] for a in common)
    M = len(common)
    first = min((a for a in common if a > 0), default=None)
    kclause = (f"K → 0 holds only at small φ₀: at β = {sig(hi)} K ranges over "
               f"[{p.num('c.K_min_lowest_beta', kmin_hi, sig(kmin_hi, 3))}, "
               f"{p.num('c.K_max_lowest_beta', kmax_hi, sig(kmax_hi, 4))}] on the grid"
               if kmax_hi > 0.1 else
               f"At β = {sig(hi)} K ≤ {p.num('c.K_max_lowest_beta', kmax_hi, sig(kmax_hi, 3))} on the grid")
    p.add(f"**(c) “When β decreases, τ\\* → +∞, z\\* → ∞, K → 0, φ\\* → π/2.”** As β falls from "
          f"{sig(lo)} through {', '.join(sig(b) for b in order[1:-1])} to {sig(hi)}, at the {M} angles "
          f"computed for every β: τ\\* grows at {p.num('c.tau_grows', M - len(tb), str(M - len(tb)))} of "
          f"them, z\\* at {p.num('c.z_grows', M - len(zb), str(M - len(zb)))}, φ\\* at "
          f"{p.num('c.phi_grows', M - len(phib), str(M - len(phib)))} (at φ₀ = 0, z\\* = φ\\* = 0 for every β), "
          f"and K falls at {p.num('c.K_falls', M - len(kb), str(M - len(kb)))}. "
          f"At φ₀ = {ang(a45)}°: τ\\* = " + ", ".join(sig(look[b][a45]["tau_star"], 4) for b in order)
          + ", z\\* = " + ", ".join(sig(look[b][a45]["z_star"], 4) for b in order)
          + ", K = " + ", ".join(sig(look[b][a45]["K"], 4) for b in order)
          + ", φ\\* = " + ", ".join(sig(look[b][a45]["phi_star_deg"], 4) for b in order) + "°. "
          + (f"At β = {sig(hi)}, φ\\* = {p.num('c.phi_lowest_beta_first', look[hi][first]['phi_star_deg'], sig(look[hi][first]['phi_star_deg'], 4))}° "
             f"already at φ₀ = {ang(first)}°. " if first is not None else "")
          + kclause
          + (f", and from φ₀ = {p.num('c.K_close_from_deg', near, ang(near))}° on it is within 0.02 of K at β = 1" if near is not None else "")
          + ".")

    rr = B[lo]
    below80 = [r for r in rr if r["phi0_deg"] < 80]
    tmax = max(r["tau_star"] for r in below80) if below80 else None
    kmin = min(r["K"] for r in rr)
    dmax = max(abs(r["phi_star_deg"] - r["phi0_deg"]) for r in rr)
    p.add(f"**(d) “When β → +∞, τ\\* → 0, z\\* → 0, K → 1, φ\\* → φ₀.”** At β = {sig(lo)}: τ\\* ≤ "
          f"{p.num('d.tau_max_below_80', tmax, sig(tmax, 3))} below φ₀ = 80°, z\\* ≤ "
          f"{p.num('d.z_max', max(r['z_star'] for r in rr), sig(max(r['z_star'] for r in rr), 3))}, K ≥ "
          f"{p.num('d.K_min', kmin, sig(kmin, 4))}, |φ\\* − φ₀| ≤ {p.num('d.phi_dev_max', dmax, sci(dmax))}°.")

    # ---- the departures ----
    p.h(3, "Where this model departs from seed 000")
    conf = load_json("confirm.json")
    cpts = {c["what"]: c for c in conf["points"]}
    dep = []
    for b in [x for x in order if x >= 10]:
        rr = B[b]
        k0 = rr[0]
        kmin_r = min(rr, key=lambda r: r["K"])
        last = rr[-1]
        bk = sig(b)
        s = (f"at β = {bk}, K = {p.num(f'dep1.{bk}.K0', k0['K'], sig(k0['K'], 6))} at φ₀ = {ang(k0['phi0_deg'])}°"
             f" falls to {p.num(f'dep1.{bk}.Kmin', kmin_r['K'], sig(kmin_r['K'], 6))} at φ₀ = "
             f"{p.num(f'dep1.{bk}.Kmin_phi0', kmin_r['phi0_deg'], ang(kmin_r['phi0_deg']))}° (by "
             f"{p.num(f'dep1.{bk}.fall', k0['K'] - kmin_r['K'], sci(k0['K'] - kmin_r['K']))})")
        if kmin_r is not last:
            s += f" and then rises, to {sig(last['K'], 6)} at φ₀ = {ang(last['phi0_deg'])}°"
        else:
            s += " and has not risen again by the grid's last angle"
        dep.append(s)
    km = cpts.get("K_min")
    conf1 = ""
    if km and km["integral"]["status"] == "ok":
        kd = abs(km["integral"]["restitution"] - km["moc"]["restitution"]) if km["moc"]["status"] == "ok" else None
        conf1 = (f" Re-solved by the independent `integral` solver at --tol {sig(conf['tol'])} at φ₀ = "
                 f"{ang(km['phi0_deg'])}° (β = 100): K = {p.num('dep1.integral_K', km['integral']['restitution'], sig(km['integral']['restitution'], 10))}"
                 f" (estimate {sci(km['integral']['error_estimate'])}), moc at the same tolerance "
                 f"{p.num('dep1.integral_moc_diff', kd, sci(kd))} from it.")
    p.add("**1. K falls with φ₀ before it rises on a stiff support** (against (a)): " + "; ".join(dep) + "." + conf1)

    dep, zoom = [], []
    for b in [x for x in order if x >= 10]:
        rr = B[b]
        r = min((r for r in rr if r["phi0_deg"] > 0), key=lambda r: r["phi_star_deg"] - r["phi0_deg"])
        dmin = r["phi_star_deg"] - r["phi0_deg"]
        zoom += [repr(4 * dmin), repr(-4 * dmin)] if dmin < 0 else ["auto", "auto"]
        neg = [x["phi0_deg"] for x in rr if x["phi_star_deg"] - x["phi0_deg"] < 0 and x["phi0_deg"] > 0]
        bk = sig(b)
        # moc's own bound on phi*: its relative velocity error over |v*| = sqrt(K) V0, in degrees
        bound = math.degrees(r["error_estimate"] / math.sqrt(r["K"])) if fin(r["error_estimate"]) else None
        if dmin < 0:
            dep.append(f"at β = {bk}, φ\\* − φ₀ = {p.num(f'dep2.{bk}.min', dmin, sci(dmin))}° at φ₀ = "
                       f"{p.num(f'dep2.{bk}.min_phi0', r['phi0_deg'], ang(r['phi0_deg']))}° (φ\\* = "
                       f"{sig(r['phi_star_deg'], 9)}°), negative at "
                       + (f"{len(neg)} angles of the grid, between {ang(min(neg))}° and {ang(max(neg))}°"
                          if len(neg) > 1 else f"that angle only of the grid")
                       + "; moc's own error bound on φ\\* there is "
                       f"~{p.num(f'dep2.{bk}.bound', bound, sci(bound, 1))}° (its estimate over √K)")
        else:
            dep.append(f"at β = {bk} φ\\* ≥ φ₀ on this grid (min(φ\\* − φ₀) = {sci(dmin)}°)")
    dp = cpts.get("phi_star_dip")
    conf2 = ""
    if dp and dp["integral"]["status"] == "ok":
        di = dp["integral"]["reflection_angle_deg"] - dp["phi0_deg"]
        dm = dp["moc"]["reflection_angle_deg"] - dp["phi0_deg"] if dp["moc"]["status"] == "ok" else None
        conf2 = (f" Re-solved at --tol {sig(conf['tol'])} at φ₀ = {ang(dp['phi0_deg'])}° (β = 100): "
                 f"integral gives φ\\* − φ₀ = {p.num('dep2.integral_dip', di, sci(di, 3))}° (estimate "
                 f"{sci(dp['integral']['error_estimate'])}), moc {p.num('dep2.moc_dip', dm, sci(dm, 3))}°.")
    p.add("**2. φ\\* dips below φ₀** (against (b)): " + "; ".join(dep) + "." + conf2)
    dcsv = os.path.join(STAGE, "data", "seed000-confirm.csv")
    with open(dcsv, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        # K - K(0 deg) with moc's K(0 deg) of the grid (the curve the points sit on)
        w.writerow(["beta", "phi0_deg", "solver", "tol", "K", "phi_star_minus_phi0_deg", "error_estimate",
                    "K_minus_K0"])
        for c in conf["points"]:
            g = B.get(c["beta"])
            k0 = g[0]["K"] if g and g[0]["phi0_deg"] == 0 else math.nan
            for s in ("integral", "moc"):
                if c[s]["status"] == "ok":
                    w.writerow([repr(c["beta"]), repr(c["phi0_deg"]), s, repr(conf["tol"]), repr(c[s]["restitution"]),
                                repr(c[s]["reflection_angle_deg"] - c["phi0_deg"]), repr(c[s]["error_estimate"]),
                                repr(c[s]["restitution"] - k0)])
    p.data.append("data/seed000-confirm.csv")
    stiff = " ".join(repr(b) for b in order if b >= 10)
    for ext in ("png", "pdf"):
        gnuplot("departures.gp", f"seed000-departures.{ext}", "data/seed000.csv", stiff, "data/seed000-confirm.csv",
                " ".join(zoom))
    p.picture(os.path.join(STAGE, "seed000-departures.png"), "seed000-departures.png",
              "The two departures on stiff supports: K − K(0°) (dimensionless, left) and φ\\* − φ₀ [°] "
              "(right, the vertical axis zoomed on the dip) against φ₀ [°], one row a β (" + ", ".join(f"β = {sig(b)}" for b in order if b >= 10)
              + "), moc at --tol 1e-6; the open circles are the integral solver's re-solves at "
              f"--tol {sig(conf['tol'])}.", "K - K(0) and phi* - phi0 against phi0 on stiff supports",
              os.path.join(STAGE, "seed000-departures.pdf"))

    # ---- seed 001 ----
    bd = load_json("bounded.json")
    p.h(2, "Seed 001: τ₃(β), K(β) and the critical mass ratios")
    p.add("Central impact at the middle of a fixed–fixed string on [−1, 1] (`scenes/bounded_canonical.toml`: "
          "ρ = T = 1, so c = L = 1 and t = τ; V = 1; β = m/(2ρL) = mass/2); τ₃ the end of the first "
          "contact, K = u₀′(τ₃)/V.")
    sw = read_csv("figures", "bounded", "sweep.csv")
    jumps = load_json("figures", "bounded", "jumps.json")
    first = sw[0]
    p.picture(os.path.join(WORK, "figures", "bounded", "sweep.png"), "seed001-tau3.png",
              "Seed 001's figure recomputed (`scripts/figure-bounded.sh`: the `analytic` solver, the "
              "method of steps, at --tol 1e-12): τ₃ (dimensionless) above, K = u₀′/V and the energy "
              "ratio below, against β = m/(2ρL) ∈ [0, 28]; the branches between the jumps are "
              "drawn separately.", "tau3 and K against beta",
              os.path.join(WORK, "bounded-pdf", "sweep.pdf"))
    v0 = fl(first["velocity_ratio"])
    p.add(f"The sweep: {p.num('seed001.sweep_rows', len(sw), str(len(sw)))} rows, "
          f"{p.num('seed001.sweep_jumps', len(jumps), str(len(jumps)))} jumps; at the first point, β = "
          f"{sig(fl(first['x']), 3)}, τ₃ = {p.num('seed001.tau3_first', fl(first['duration']), sig(fl(first['duration']), 6))} "
          f"and K = {p.num('seed001.K_first', v0, sig(v0, 6))} (2/e = {sig(2 / math.e, 6)}, the limit β → 0). Data: "
          + p.datafile(os.path.join(WORK, "figures", "bounded", "jumps.json"), "seed001-jumps.json") + ".")

    an, mc = bd["critical"]["analytic"], bd["critical"]["moc"]
    if an["status"] != "ok":
        raise SystemExit(f"pages.py: critical with analytic failed: {an['message']}")
    p.h(3, "The critical ratios β_n")
    p.add(f"`stringimpact critical scenes/bounded_canonical.toml --vary impactor.mass --from 0 --to 56 "
          f"--solver S --tol T --json` with analytic (--tol {sig(an['tol'])}, "
          f"{p.num('seed001.critical_analytic_seconds', an['process_seconds'], fix(an['process_seconds'], 3))} s) "
          f"and moc (--tol {sig(mc['tol'])}, "
          f"{p.num('seed001.critical_moc_seconds', mc['process_seconds'], fix(mc['process_seconds'], 2))} s): "
          "β_n = mass/2 at each jump, with τ₃ just below and above it (the force reaches zero exactly "
          "when the n-th reflection arrives, τ₃ = 2n + 2 below).")
    mj = mc["jumps"] or []
    trs, worst = [], 0.0
    for i, j in enumerate(an["jumps"]):
        bn = j["value"] / 2
        mb = mj[i]["value"] / 2 if i < len(mj) else None
        dd = abs(mb - bn) if mb is not None else None
        if dd is not None:
            worst = max(worst, dd)
        trs.append([str(i + 1), p.num(f"seed001.beta_{i + 1}", bn, sig(bn, 14)), sci(j["bracket"] / 2),
                    sig(j["duration_below"], 12), p.num(f"seed001.tau3_above_{i + 1}", j["duration_above"], sig(j["duration_above"], 10)),
                    sig(j["jump"], 10), sig(mb, 12) if mb is not None else "—", sci(dd) if dd is not None else "—"])
    p.add(table(["n", "β_n (analytic)", "bracket in β", "τ₃ below", "τ₃ above", "jump", "β_n (moc)",
                 "moc − analytic"], trs))
    p.add(f"moc finds {p.num('seed001.moc_jumps', len(mj), str(len(mj)))} jumps, each within "
          f"{p.num('seed001.moc_max_beta_diff', worst, sci(worst))} of analytic's.")

    p.h(3, "τ₃ and K at the test values of β")
    p.add("analytic at --tol 1e-12, moc at --tol 1e-9, spectral at --tol 1e-7; the errors against analytic.")
    trs = []
    for r in bd["tau3"]:
        a = r["analytic"]
        if a["status"] != "ok":
            raise SystemExit(f"pages.py: analytic at beta = {r['beta']}: {a['message']}")
        row = [sig(r["beta"]), p.num(f"seed001.tau3.{sig(r['beta'])}", a["duration"], sig(a["duration"], 13)),
               p.num(f"seed001.K.{sig(r['beta'])}", a["normal_velocity"], sig(a["normal_velocity"], 12))]
        for s in ("moc", "spectral"):
            x = r[s]
            if x["status"] == "ok":
                et = abs(x["duration"] - a["duration"])
                ek = abs(x["normal_velocity"] - a["normal_velocity"])
                row += [p.num(f"seed001.{s}.{sig(r['beta'])}.error_tau3", et, sci(et)), sci(ek),
                        fix(x["wall_seconds"], 3)]
            else:
                row += [md(x["status"]), "—", "—"]
        trs.append(row)
    p.add(table(["β", "τ₃ (analytic)", "K = u₀′/V (analytic)", "moc: error τ₃", "moc: error K", "moc: solve [s]",
                 "spectral: error τ₃", "spectral: error K", "spectral: solve [s]"], trs))

    p.h(3, "Repeated contacts")
    p.add("After the first contact the point flies while the string rings; the reflections can "
          "catch it again. Every contact to `run.t_max` = 20, analytic (--tol 1e-12) and moc "
          "(--tol 1e-9, each later contact with its own estimate); spectral follows the first only.")
    trs = []
    for r in bd["tau3"]:
        a, m = r["analytic"], r["moc"]
        mc_ = m.get("contacts", []) if m["status"] == "ok" else []
        for i, c in enumerate(a.get("contacts", [])):
            mm = mc_[i] if i < len(mc_) else None
            de = abs(mm["end"] - c["end"]) if mm else None
            ds = abs(mm["start"] - c["start"]) if mm else None
            trs.append([sig(r["beta"]), str(i + 1), sig(c["start"], 11), sig(c["end"], 11),
                        sig(mm["start"], 11) if mm else "—", sig(mm["end"], 11) if mm else "—",
                        p.num(f"seed001.contact.{sig(r['beta'])}.{i + 1}.moc_error", max(de, ds), sci(max(de, ds)))
                        if mm else "—", sci(mm["error_estimate"] * mm["end"]) if mm and fin(mm.get("error_estimate")) else "—"])
        if len(mc_) != len(a.get("contacts", [])):
            trs.append([sig(r["beta"]), "—", md(f"analytic: {len(a.get('contacts', []))} contacts"), "",
                        md(f"moc: {len(mc_)} contacts"), "", "", ""])
    p.add(table(["β", "contact", "start (analytic)", "end (analytic)", "start (moc)", "end (moc)",
                 "moc's largest difference", "moc's estimate × end"], trs))

    # ---- the impact pictured ----
    fj = load_json("figures", "figures.json")
    p.h(2, "The impact pictured")
    for tag, what in (("default", "the default scene (seed 000's β = 1, φ₀ = 45°, V₀ = a)"),
                      ("bounded", "seed 001's canonical case at β = 1 (ends ∓1)")):
        k = f"impact-{tag}"
        info = fj[k]
        p.h(3, what[0].upper() + what[1:])
        p.add(f"moc at --tol 1e-6 (`run --output`, snapshots); contacts: {md(info['contacts'])}.")
        p.picture(os.path.join(WORK, "figures", k + "-snapshots.png"), k + "-snapshots.png",
                  f"The string u(x, t) at t = {md(', '.join(info['times']))} with the point on it "
                  "(filled in contact, open in flight); x and u in the scene's units.",
                  f"snapshots of the string, {tag}", os.path.join(WORK, "figures", k + "-snapshots.pdf"))
        p.picture(os.path.join(WORK, "figures", k + "-spacetime.png"), k + "-spacetime.png",
                  "u over the light cone: u(x, t) as a map, the point's path l(t) (thick in contact) "
                  "and the fronts x = x₀ ± at (reflected at the ends); x, t and u in the scene's units.",
                  f"space-time map, {tag}", os.path.join(WORK, "figures", k + "-spacetime.pdf"))
    return p


# =============================================================================================================
# moving-loads.md
# =============================================================================================================
def moving_page():
    steps = [n for n in ("resonance", "moving_table") if n in STEPS]
    p = Page("moving-loads.md", "Moving loads: the resonance curve, errors and times", steps)
    if "resonance" in STEPS:
        info = load_json("resonance", "resonance.json")
        p.add(f"Command: {code(command_of('resonance'))}")
        rows = [[md(k), md(v["solver"]), p.num(f"resonance.{k}.points", v["points"], str(v["points"])),
                 p.num(f"resonance.{k}.max_over_steady", v["max_over_steady"], fix(v["max_over_steady"], 4)),
                 p.num(f"resonance.{k}.seconds", v["sweep_seconds"], fix(v["sweep_seconds"], 1))]
                for k, v in info.items()]
        p.add(table(["curve", "solver", "points", "largest max/steady below a", "sweep [s]"], rows))
        p.picture(os.path.join(WORK, "resonance", "resonance.png"), "resonance.png",
                  "The largest deflection under a held moving load per the static deflection "
                  "P/(2√(kT)), against v/a, with the steady state 1/√(1 − v²/a²) (dashed): a "
                  "weighted mass set down at rest (the β of the table) and the massless force.",
                  "resonance curve of a moving load")
    if "moving_table" in STEPS:
        p.add(f"Command: {code(command_of('moving_table'))}")
        p.add(STEPS["moving_table"]["stdout"])
    return p


def main():
    pages = [validation_page(), benchmarks_page(), papers_page(), moving_page()]
    out = {"generator": "scripts/results.sh", "header": META, "run_seconds": RUN_SECONDS, "link_base": BASE,
           "steps": {n: {k: v for k, v in STEPS[n].items() if k != "stdout"} for n in STEP_NAMES},
           "pages": {}}
    for pg in pages:
        out["pages"][pg.name] = pg.write()
    with open(os.path.join(STAGE, "results.json.tmp"), "w", encoding="utf-8") as f:
        json.dump(out, f, indent=1, ensure_ascii=False, allow_nan=False)
    os.replace(os.path.join(STAGE, "results.json.tmp"), os.path.join(STAGE, "results.json"))
    print(f"pages.py: {', '.join(pg.name for pg in pages)} in {STAGE}", file=sys.stderr)


if __name__ == "__main__":
    main()
