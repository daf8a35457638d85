#!/usr/bin/python3
"""scripts/results/check.py OUTDIR [--quick] — checks the pages scripts/results.sh wrote (the
ctest test results_quick): results.json is ours and lists the four pages; each page exists and
starts with its title and the header (date in UTC, a commit, the machine with its cores, the build,
the command, the mode: quick with --quick); every pipe table is rectangular and every cell that
starts like a number parses as one; no nan/inf/None/null and no unformatted placeholder anywhere;
every picture and download a page names exists (PNG/PDF by their first bytes); the numbers
results.json records are finite, and the key ones are there. Prints one line a failed check and
exits 1 if any failed. Debian's python (/usr/bin/python3), standard library only.
"""
import json
import math
import os
import re
import sys

OUT = sys.argv[1]
QUICK = "--quick" in sys.argv[2:]
PAGES = ("validation.md", "benchmarks.md", "papers.md", "moving-loads.md")
KEYS = {  # numbers each page must record (results.json)
    "validation.md": ["rows", "pass", "fail", "skip", "wall_seconds"],
    "benchmarks.md": ["default.moc.tau_star", "default.integral.tau_star", "fresh.1e-9.solve_ms",
                      "bench_moc.1e-8.wall_ms", "central.1.error_tau", "wp-default.moc.best_error",
                      "conv-central.moc.slope", "extremes.moc_answered", "run_seconds"],
    "papers.md": ["dep1.100.K0", "dep1.100.Kmin", "dep1.100.Kmin_phi0", "dep2.100.min",
                  "dep2.100.min_phi0", "seed001.beta_1", "seed001.beta_6", "seed001.moc_max_beta_diff",
                  "seed001.tau3.1", "d.K_min"],
    "moving-loads.md": ["resonance.massless force.points", "resonance.massless force.max_over_steady"],
}
failures = []


def bad(what):
    failures.append(what)
    print(f"check.py: FAIL {what}", file=sys.stderr)


def kind(path, magic):
    try:
        with open(path, "rb") as f:
            return f.read(len(magic)) == magic
    except OSError:
        return False


try:
    with open(os.path.join(OUT, "results.json"), encoding="utf-8") as f:
        res = json.load(f, parse_constant=lambda c: bad(f"results.json holds {c}"))
except (OSError, ValueError) as e:
    print(f"check.py: FAIL results.json: {e}", file=sys.stderr)
    sys.exit(1)
if res.get("generator") != "scripts/results.sh":
    bad("results.json: generator is not scripts/results.sh")
if bool(res.get("header", {}).get("quick")) != QUICK:
    bad(f"results.json: quick is {res.get('header', {}).get('quick')}, expected {QUICK}")

BASE = res.get("link_base", "")  # the pages' prefix of their own files (Sphinx's /results/ in docs/)


def local(target):
    return os.path.join(OUT, target[len(BASE):] if BASE and target.startswith(BASE) else target)


NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?$")
HEADER = [
    (r"- \*\*Date \(UTC\):\*\* \d{4}-\d\d-\d\d \d\d:\d\d:\d\d$", "the date"),
    (r"- \*\*Commit:\*\* `(?:[0-9a-f]{40}|unknown)(?:\+dirty)?`$", "the commit"),
    (r"- \*\*Machine:\*\* `[^`]+`, .+, \d+ cores \(load average [0-9.]+ at the start\)$", "the machine"),
    (r"- \*\*Build:\*\* `[^`]+` \(.*\)$", "the build"),
    (r"- \*\*Command:\*\* `+ ?.*results\.sh.*`+ \(run in .*\)$", "the command"),
    (r"- \*\*Mode:\*\* " + (r"\*\*quick\*\*" if QUICK else "full") + r"(?: |$)", "the mode"),
    (r"- \*\*Time:\*\* this page's runs [0-9.]+ s wall \([0-9.]+ s CPU\); the whole command [0-9]+ s$", "the times"),
]


def plain(cell):
    """A cell without Markdown: escapes, code spans' backticks, bold."""
    return re.sub(r"\\(.)", r"\1", cell.replace("`", "").replace("**", "")).strip()


def cells(line):
    """A table row's cells: split on | not escaped."""
    body = line.strip()[1:-1]
    return [c for c in re.split(r"(?<!\\)\|", body)]


for name in PAGES:
    path = os.path.join(OUT, name)
    if name not in res.get("pages", {}):
        bad(f"{name}: not in results.json")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        bad(f"{name}: {e}")
        continue
    lines = text.splitlines()
    if not lines or not re.match(r"#{1,4} \S", lines[0]):
        bad(f"{name}: does not start with a title")
    head = lines[:16]
    for pattern, what in HEADER:
        if not any(re.match(pattern, l) for l in head):
            bad(f"{name}: the header has no {what} line (pattern {pattern})")
    for i, l in enumerate(lines, 1):
        for tok in re.findall(r"\b(?:nan|NaN|inf|Infinity|None|null)\b", l):
            bad(f"{name}:{i}: '{tok}' in {l[:120]!r}")
        if re.search(r"\{[a-z_]+(?:\[[^\]]*\])?(?::[^}]*)?\}", re.sub(r"\{(?:figure|download)\}", "", l)):
            bad(f"{name}:{i}: an unformatted placeholder in {l[:120]!r}")
    # tables: rectangular, numbers parse
    ntables = 0
    i = 0
    while i < len(lines):
        if lines[i].startswith("| ") and i + 1 < len(lines) and lines[i + 1].startswith("|---"):
            ntables += 1
            width = len(cells(lines[i]))
            if lines[i + 1].count("---") != width:
                bad(f"{name}:{i + 2}: the separator has {lines[i + 1].count('---')} columns, the header {width}")
            j = i + 2
            while j < len(lines) and lines[j].startswith("|"):
                row = cells(lines[j])
                if len(row) != width:
                    bad(f"{name}:{j + 1}: {len(row)} cells under {width} headers")
                for c in row:
                    p = plain(c)
                    first = re.split(r"[\s,(]", p, maxsplit=1)[0] if p else ""
                    if re.match(r"[-+]?\.?\d", first) and not NUMBER.match(first):
                        bad(f"{name}:{j + 1}: the cell {p!r} does not start with a number that parses")
                    elif re.match(r"[-+]?\.?\d", first):
                        try:
                            if not math.isfinite(float(first)):
                                bad(f"{name}:{j + 1}: {first} is not finite")
                        except ValueError:
                            bad(f"{name}:{j + 1}: {first!r} does not parse")
                j += 1
            i = j
        else:
            i += 1
    if ntables == 0:
        bad(f"{name}: no table")
    # pictures and downloads
    for pic in re.findall(r"^```\{figure\} (\S+)$", text, re.M):
        if not kind(local(pic), b"\x89PNG"):
            bad(f"{name}: the figure {pic} is missing or not a PNG")
    for target in re.findall(r"\{download\}`[^<`]*<([^>]+)>`", text):
        fp = local(target)
        if not os.path.isfile(fp) or os.path.getsize(fp) == 0:
            bad(f"{name}: the download {target} is missing or empty")
        elif target.endswith(".pdf") and not kind(fp, b"%PDF"):
            bad(f"{name}: {target} is not a PDF")
    nums = res.get("pages", {}).get(name, {}).get("numbers", {})
    for k in KEYS[name]:
        v = nums.get(k)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            bad(f"{name}: results.json has no finite number '{k}' (got {v!r})")
    for k, v in nums.items():
        if isinstance(v, float) and not math.isfinite(v):
            bad(f"{name}: results.json number '{k}' is not finite")

if failures:
    print(f"check.py: {len(failures)} check(s) failed in {OUT}", file=sys.stderr)
    sys.exit(1)
print(f"check.py: {', '.join(PAGES)} in {OUT}: header, tables, numbers, pictures all right")
