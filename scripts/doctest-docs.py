#!/usr/bin/env python3
"""scripts/doctest-docs.py — run the shell and Python blocks of the README and the docs, and
compare what they print with what the page shows.

    /usr/bin/python3 scripts/doctest-docs.py --build build [FILE|DIR ...]
        [--list] [-k PATTERN] [--python /usr/bin/python3] [--timeout SECONDS]

FILE|DIR: Markdown files, or folders searched for *.md (leaving out _generated/, notes/,
_build/ and hidden folders: name such a file to check it). Default: README.md and docs/.
Prints one line a block, "FILE:LINE ok|FAIL|skip (...)", and for a failure the reason and a
diff of the expected and the actual output; then a count. Exit 0 when no block failed, 1 when
one did, 2 on bad usage. The ctest test `docs_blocks` runs it on README.md and docs/.

THE CONVENTION (the blocks a page's author writes)
--------------------------------------------------
Fenced blocks (``` or ~~~; MyST's ```{code-block} LANG too) by their info string:

  console   (or shell-session) Lines "$ COMMAND", each followed by the output it is expected
            to print; the first line is a command, and a command line ending in a backslash
            continues on the next. The block's commands run in one bash process (so `cd` and
            variables carry on to the block's next command, not to the next block), stdin
            /dev/null, stdout and stderr merged as a pipe gets them (`COMMAND 2>&1 | cat`
            shows that order: a program that buffers stdout may print its stderr lines
            first). Each command must exit 0, unless its expected output ends with a line
            "[exit N]": then with N.
  python    (or py, python3) A script, run from a file by Debian's /usr/bin/python3
            (--python), with PYTHONPATH=BUILD/python and MPLBACKEND=Agg. It must exit 0 (or
            as "[exit N]" says). If the next block (only blank lines between) is a ```text
            block, that block is its expected output (stdout and stderr merged), compared as
            for console. Doctest-style ">>>" lines are not run: a python block holding them,
            and a pycon block, are errors (write a script and a text block, or skip it).
  bash, sh, shell
            A script, run by `bash -e` (the first failing command fails the block); its
            output is not compared. A line starting with "$ " in one is an error (that is a
            console block).
  anything else (text not after a python block, toml, json, cpp, none, ...): not run.

A block is not run when the last non-blank line before its fence is

    <!-- doctest: skip REASON -->      (or, in MyST only:  % doctest: skip REASON)

A skip without a reason, an unknown "doctest:" directive, or one not followed by a block is
an error. A skipped python block's text block is skipped with it.

Comparing output (expected = the page's lines, actual = what ran):
  - trailing white space and trailing blank lines are dropped, and inside a line every run of
    white space counts as one space (a column that moved is not a difference);
  - a line that is just "..." matches any number of lines (none too): elide wall times, a
    table's middle, progress;  "..." inside a line matches any text within that line, the
    white space around it kept ("wall time ... s" wants a space before the "s");
  - a number (123, -1.5, 4.235274791, 3.4e-08) matches a number within 0.51 units of the last
    digit shown on the page: half a unit for the rounding, plus 1% of a unit as an allowance
    for a value that lies on the half. So "0.3772" accepts 0.3772, 0.37716 and 0.377249, but
    not 0.3773 or 0.37714; "1e-06" accepts 1.5e-6 but not 1.6e-6; an integer must be equal.
    The text between the numbers must be equal (white space aside).

Where the blocks run: each page gets a fresh scratch directory in which every top-level
folder of the repository (the tracked and not-ignored ones: scenes, scripts, examples,
python, ...) is a symbolic link, every top-level file (CMakeLists.txt, setup.py, README.md,
...) a copy, and `build` a link to --build. So `./build/stringimpact run scenes/default.toml
--output out` works as in the repository's root, and writes into the scratch directory (out/
is not linked), never into the source tree. (The files are copies so that a block's
`cmake -S . -B build` is refused by CMake, "does not match the source used to generate
cache", instead of re-pointing the build directory at the scratch directory, and so that
setup.py finds the scratch directory as its root.) A block that writes into build/ writes
into the build directory; one that writes into a linked folder writes into the source
tree: skip it. A page's blocks run in
order and share that directory's files. PATH starts with /usr/bin:/bin (python3 is Debian's,
as on the fresh Debian the README assumes); PYTHONPATH is unset for shell blocks (the page
says what to set). Each block runs under --timeout seconds (default 300).

-k PATTERN: run only the blocks whose "FILE:LINE" or first line contains PATTERN (a plain
substring); the page's other blocks are not run, so what they would have written is missing.
--list: show the blocks found (kind, skip, first line); run nothing.

Nothing but the pages' own blocks is ever handed to an interpreter: file names, the pattern
and the paths reach the commands as arguments or working directories, never as code.
"""
from __future__ import annotations

import argparse
import difflib
import math
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

ROOT = Path(__file__).resolve().parent.parent
EXCLUDED_DIRS = {"_generated", "notes", "_build"}
RUN_KINDS = {"console", "python", "bash", "sh", "shell", "pycon"}
ALIASES = {"py": "python", "python3": "python", "shell-session": "console"}
ELLIPSIS = "..."


# ---- comparing -------------------------------------------------------------------------------

NUMBER_RE = re.compile(r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?")
INLINE_ELLIPSIS_RE = re.compile(r"\.\.\.")
EXIT_RE = re.compile(r"^\[exit (\d{1,3})\]$")
# The allowance: |actual - expected| <= ULP_FRACTION units of the expected's last digit.
ULP_FRACTION = 0.51


@dataclass(frozen=True)
class Num:
    text: str
    value: float
    tol: float


class _Ell:
    """The inline "..." token: any run of tokens within the line."""

    def __repr__(self) -> str:
        return "..."


ELL = _Ell()


def number_tolerance(text: str) -> float:
    """0.51 units of the last digit shown: "4.235" -> 5.1e-4, "3.4e-08" -> 5.1e-10, "12" ->
    0.51."""
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    try:
        return ULP_FRACTION * 10.0 ** (int(exponent or 0) - decimals)
    except OverflowError:
        return math.inf


def tokens(line: str, expected: bool) -> list:
    """A line as tokens: one per character of text (white space runs as one space), a Num
    per number, and (on the expected side) ELL for an inline "..."."""
    line = " ".join(line.split())
    parts = INLINE_ELLIPSIS_RE.split(line) if expected else [line]
    out: list = []
    for k, part in enumerate(parts):
        if k:
            out.append(ELL)
        pos = 0
        for m in NUMBER_RE.finditer(part):
            out.extend(part[pos:m.start()])
            try:
                value = float(m.group())
            except ValueError:  # (cannot happen with NUMBER_RE; kept as text)
                out.extend(m.group())
            else:
                out.append(Num(m.group(), value, number_tolerance(m.group())))
            pos = m.end()
        out.extend(part[pos:])
    return out


def numbers_match(want: Num, got: Num) -> bool:
    if not (math.isfinite(want.value) and math.isfinite(got.value)):
        return want.value == got.value
    return abs(got.value - want.value) <= want.tol * (1 + 1e-9)


def _token_match(want, got) -> bool:
    if isinstance(want, Num):
        return isinstance(got, Num) and numbers_match(want, got)
    return not isinstance(got, Num) and want == got


def line_matches(expected: str, actual: str) -> bool:
    """One expected line against one actual line (see the module's docstring)."""
    if expected.strip() == actual.strip():
        return True
    return _tokens_match(tokens(expected, True), tokens(actual, False))


def _tokens_match(w: list, g: list) -> bool:
    # reach[j]: whether the expected tokens so far match g[:j]
    reach = [True] + [False] * len(g)
    for t in w:
        if t is ELL:
            for j in range(1, len(g) + 1):
                reach[j] = reach[j] or reach[j - 1]
        else:
            reach = [False] + [reach[j] and _token_match(t, g[j]) for j in range(len(g))]
    return reach[-1]


def number_note(expected: str, actual: str) -> Optional[str]:
    """For two lines of the same text whose numbers differ: which number and by how much."""
    w = [t for t in tokens(expected, True) if t is not ELL]
    g = tokens(actual, False)
    skel = lambda ts: ["#" if isinstance(t, Num) else t for t in ts]  # noqa: E731
    if skel(w) != skel(g):
        return None
    for a, b in zip(w, g):
        if isinstance(a, Num) and not numbers_match(a, b):
            return (f"{b.text} differs from the page's {a.text} by {abs(b.value - a.value):.2g} "
                    f"(allowed: {a.tol:.2g}, {ULP_FRACTION:g} units of its last digit)")
    return None


def _trim(lines: Sequence[str]) -> List[str]:
    out = [l.rstrip() for l in lines]
    while out and not out[-1]:
        out.pop()
    return out


def compare(expected: Sequence[str], actual: Sequence[str]) -> Tuple[bool, List[str]]:
    """(whether they match, a diff): the alignment of least cost, a line matching (or
    absorbed by a "..." line) costing 0, a line only on one side or a line changed 1."""
    e, a = _trim(expected), _trim(actual)
    n, m = len(e), len(a)
    if n * m > 4_000_000:  # too big to align: compare plainly
        ok = n == m and all(line_matches(x, y) for x, y in zip(e, a))
        return ok, [] if ok else list(difflib.unified_diff(e, a, "expected", "actual", lineterm=""))
    et = [tokens(x, True) for x in e]
    at = [tokens(y, False) for y in a]
    same = lambda i, j: e[i].strip() == a[j].strip() or _tokens_match(et[i], at[j])  # noqa: E731
    INF = 1 << 30
    # cost[i][j]: the least cost of aligning e[i:] with a[j:]
    cost = [[INF] * (m + 1) for _ in range(n + 1)]
    move = [[""] * (m + 1) for _ in range(n + 1)]
    cost[n][m] = 0
    for i in range(n, -1, -1):
        ell = i < n and e[i].strip() == ELLIPSIS
        for j in range(m, -1, -1):
            if i == n and j == m:
                continue
            best, how = INF, ""
            if ell:
                if cost[i + 1][j] < best:  # "..." matches nothing more
                    best, how = cost[i + 1][j], "ell-end"
                if j < m and cost[i][j + 1] < best:  # "..." absorbs a[j]
                    best, how = cost[i][j + 1], "ell"
            else:
                if i < n and j < m and cost[i + 1][j + 1] < best and same(i, j):
                    best, how = cost[i + 1][j + 1], "match"
                if i < n and j < m and cost[i + 1][j + 1] + 1 < best:
                    best, how = cost[i + 1][j + 1] + 1, "sub"
                if i < n and cost[i + 1][j] + 1 < best:
                    best, how = cost[i + 1][j] + 1, "del"
                if j < m and cost[i][j + 1] + 1 < best:
                    best, how = cost[i][j + 1] + 1, "ins"
            cost[i][j], move[i][j] = best, how
    ok = cost[0][0] == 0
    if ok:
        return True, []
    diff, notes = [], []
    i = j = 0
    shown = -1  # the "..." line last shown (once, before the lines it absorbed)
    while i < n or j < m:
        how = move[i][j]
        if how in ("ell", "ell-end") and shown != i:
            diff.append("  " + e[i])
            shown = i
        if how == "match":
            diff.append("  " + a[j]); i += 1; j += 1
        elif how == "ell":
            diff.append("~ " + a[j]); j += 1
        elif how == "ell-end":
            i += 1
        elif how == "sub":
            diff += ["- " + e[i], "+ " + a[j]]
            note = number_note(e[i], a[j])
            if note and len(notes) < 3:
                notes.append(note)
            i += 1; j += 1
        elif how == "del":
            diff.append("- " + e[i]); i += 1
        else:  # ins
            diff.append("+ " + a[j]); j += 1
    return False, notes + diff


# ---- reading the pages -----------------------------------------------------------------------

FENCE_RE = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|~{3,})(?P<info>.*)$")
DIRECTIVE_RE = re.compile(r"^\s*(?:<!--\s*doctest:(?P<html>.*?)-->|%\s*doctest:(?P<myst>.*))\s*$")


class PageError(Exception):
    pass


@dataclass
class Block:
    path: Path
    label: str          # "FILE:LINE" (the opening fence's line)
    kind: str           # console, python, bash, ... (the info string's language), or ""
    lines: List[str]
    skip: Optional[str] = None   # the reason
    error: Optional[str] = None  # a convention error: the block fails
    expected: Optional[List[str]] = None  # python: the text block after it
    expected_label: Optional[str] = None
    runs: bool = False

    @property
    def first_line(self) -> str:
        return next((l.strip() for l in self.lines if l.strip()), "")


def _language(info: str) -> str:
    info = info.strip()
    m = re.match(r"^\{(?:code-block|code|sourcecode)\}\s*(\S*)", info)
    if m:
        return ALIASES.get(m.group(1).lower(), m.group(1).lower())
    if info.startswith("{"):
        return info.split("}")[0] + "}"  # a MyST directive ({include}, {literalinclude}, ...)
    lang = info.split()[0].lower() if info else ""
    return ALIASES.get(lang, lang)


def parse_page(text: str, path: Path, label_name: str) -> List[Block]:
    """The fenced blocks of a Markdown page, with their skips and the convention's errors."""
    lines = text.splitlines()
    blocks: List[Block] = []
    directive: Optional[Tuple[int, str]] = None  # (line number, text) of a pending doctest:
    last_nonblank: Optional[int] = None
    i = 0
    end_of_prev = -1  # the index of the previous block's closing fence
    while i < len(lines):
        line = lines[i]
        m = FENCE_RE.match(line)
        if not m or ("`" in m.group("info") and m.group("fence")[0] == "`"):
            d = DIRECTIVE_RE.match(line)
            if d:
                if directive is not None:
                    blocks.append(_error_block(path, f"{label_name}:{directive[0]}",
                                               "doctest directive not followed by a block"))
                directive = (i + 1, (d.group("html") if d.group("html") is not None
                                     else d.group("myst")).strip())
            elif line.strip():
                if directive is not None:
                    blocks.append(_error_block(path, f"{label_name}:{directive[0]}",
                                               "doctest directive not followed by a block"))
                    directive = None
            if line.strip():
                last_nonblank = i
            i += 1
            continue
        indent, fence, info = m.group("indent"), m.group("fence"), m.group("info")
        start = i
        body: List[str] = []
        i += 1
        closed = False
        while i < len(lines):
            cm = re.match(r"^[ \t]*(`{3,}|~{3,})[ \t]*$", lines[i])
            if cm and cm.group(1)[0] == fence[0] and len(cm.group(1)) >= len(fence):
                closed = True
                break
            l = lines[i]
            body.append(l[len(indent):] if l.startswith(indent) else l.lstrip())
            i += 1
        kind = _language(info)
        if info.strip().startswith("{"):  # MyST directive options (":caption: ...") first
            while body and re.match(r"^:[\w-]+:", body[0]):
                body.pop(0)
        b = Block(path, f"{label_name}:{start + 1}", kind, body)
        if not closed:
            b.error = "the fence is not closed"
        if directive is not None and last_nonblank == directive[0] - 1:
            word, _, reason = directive[1].partition(" ")
            if word != "skip":
                b.error = f"unknown doctest directive '{directive[1]}' (known: skip REASON)"
            elif not reason.strip():
                b.error = "'doctest: skip' needs a reason: <!-- doctest: skip REASON -->"
            else:
                b.skip = reason.strip()
        elif directive is not None:
            blocks.append(_error_block(path, f"{label_name}:{directive[0]}",
                                       "doctest directive not followed by a block"))
        directive = None
        # A text block right after a python block (only blank lines between): its output.
        prev = blocks[-1] if blocks else None
        between = lines[end_of_prev + 1:start] if prev is not None else []
        if (kind == "text" and prev is not None and prev.kind == "python"
                and prev.expected is None and all(not l.strip() for l in between)
                and end_of_prev >= 0):
            prev.expected = body
            prev.expected_label = b.label
            end_of_prev = i
            last_nonblank = i
            i += 1
            continue
        b.runs = kind in RUN_KINDS
        if b.runs and b.error is None and b.skip is None:  # (a skipped block may be anything)
            b.error = _convention_error(b)
        blocks.append(b)
        end_of_prev = i
        last_nonblank = i
        i += 1
    if directive is not None:
        blocks.append(_error_block(path, f"{label_name}:{directive[0]}",
                                   "doctest directive not followed by a block"))
    return blocks


def _error_block(path: Path, label: str, error: str) -> Block:
    return Block(path, label, "", [], error=error, runs=True)


def _convention_error(b: Block) -> Optional[str]:
    if b.kind == "pycon":
        return ("a pycon block is not run: write a python block (a script) and its output as "
                "the text block after it, or <!-- doctest: skip REASON -->")
    if b.kind == "python" and any(l.lstrip().startswith(">>>") for l in b.lines):
        return ("'>>>' lines in a python block are not run: write a script and its output as "
                "the text block after it, or <!-- doctest: skip REASON -->")
    if b.kind in ("bash", "sh", "shell") and any(l.startswith("$ ") for l in b.lines):
        return "'$ ' lines in a shell block: a command with its output is a console block"
    if b.kind == "console":
        first = next((l for l in b.lines if l.strip()), None)
        if first is None or not (first.startswith("$ ") or first == "$"):
            return "a console block holds '$ COMMAND' lines, each followed by its output"
    return None


@dataclass
class Command:
    text: str
    expected: List[str] = field(default_factory=list)
    exit_code: int = 0


def console_commands(lines: Sequence[str]) -> List[Command]:
    """A console block as its commands, each with its expected output and exit status."""
    cmds: List[Command] = []
    i = 0
    while i < len(lines):
        l = lines[i]
        if l.startswith("$ ") or l == "$":
            text = l[2:]
            while text.endswith("\\") and i + 1 < len(lines):
                i += 1
                text += "\n" + lines[i]
            cmds.append(Command(text))
        elif cmds:
            cmds[-1].expected.append(l)
        i += 1
    for c in cmds:
        c.expected, c.exit_code = split_exit(c.expected)
    return cmds


def split_exit(expected: Sequence[str]) -> Tuple[List[str], int]:
    """The expected lines without a final "[exit N]" line, and N (default 0)."""
    e = _trim(expected)
    if e and EXIT_RE.match(e[-1].strip()):
        return e[:-1], int(EXIT_RE.match(e[-1].strip()).group(1))
    return e, 0


# ---- running ---------------------------------------------------------------------------------

def top_level_entries(root: Path) -> List[str]:
    """The repository's top-level names that are tracked or not ignored (so no build*/ or
    out*/); without git, every entry but hidden ones, build* and out*."""
    try:
        p = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "--cached", "--others",
                            "--exclude-standard"], capture_output=True, check=True, timeout=60)
        names = {f.split("/", 1)[0] for f in p.stdout.decode("utf-8", "replace").split("\0") if f}
        names = {n for n in names if (root / n).exists() or (root / n).is_symlink()}
    except (OSError, subprocess.SubprocessError):
        names = {p.name for p in root.iterdir()
                 if not p.name.startswith((".", "build", "out"))}
    names.discard("build")
    return sorted(names)


def make_scratch(parent: Path, root: Path, build: Path) -> Path:
    """The scratch directory: the repository's top-level folders as symbolic links, its
    top-level files as copies, `build` a link to the build directory."""
    scratch = parent / "scratch"
    scratch.mkdir()
    for name in top_level_entries(root):
        src = root / name
        if src.is_file() and not src.is_symlink():
            shutil.copy2(src, scratch / name)
        else:
            (scratch / name).symlink_to(src)
    (scratch / "build").symlink_to(build)
    return scratch


@dataclass
class Outcome:
    ok: bool
    message: str = ""
    detail: List[str] = field(default_factory=list)


class Runner:
    def __init__(self, build: Path, python: str, timeout: float):
        self.build, self.python, self.timeout = build, python, timeout
        base = dict(os.environ)
        base["PATH"] = "/usr/bin:/bin" + (":" + base["PATH"] if base.get("PATH") else "")
        base.pop("PYTHONPATH", None)
        base["MPLBACKEND"] = "Agg"
        self.shell_env = base
        self.python_env = dict(base, PYTHONPATH=str(build / "python"))

    def _run(self, argv: List[str], cwd: Path, env: dict) -> Tuple[Optional[int], str, float]:
        """Run a block in a session of its own; on a timeout, or when this script is
        terminated (SIGTERM, SIGINT, SIGHUP), that session's process group is killed."""
        t0 = time.monotonic()
        p = subprocess.Popen(argv, cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             start_new_session=True)
        _running.append(p)
        try:
            out, _ = p.communicate(timeout=self.timeout)
            rc: Optional[int] = p.returncode
        except subprocess.TimeoutExpired:
            _kill_group(p)
            out, _ = p.communicate()
            rc = None
        finally:
            _running.remove(p)
        _kill_group(p)  # what the block left running in the background
        return rc, out.decode("utf-8", "replace"), time.monotonic() - t0

    def run_block(self, b: Block, scratch: Path, files: Path, n: int) -> Outcome:
        if b.kind == "console":
            return self._console(b, scratch, files, n)
        if b.kind == "python":
            f = files / f"block{n}.py"
            f.write_text("\n".join(b.lines) + "\n", encoding="utf-8")
            rc, out, dt = self._run([self.python, str(f)], scratch, self.python_env)
            if b.expected is None:
                return self._status(rc, 0, dt, out)
            expected, code = split_exit(b.expected)
            return self._compared(rc, code, dt, expected, out.split("\n"),
                                  f"output (the text block at {b.expected_label})")
        f = files / f"block{n}.sh"
        f.write_text("\n".join(b.lines) + "\n", encoding="utf-8")
        rc, out, dt = self._run(["bash", "-e", str(f)], scratch, self.shell_env)
        return self._status(rc, 0, dt, out)

    def _status(self, rc: Optional[int], want: int, dt: float, out: str) -> Outcome:
        if rc is None:
            return Outcome(False, f"timed out after {self.timeout:g} s", _tail(out))
        if rc != want:
            return Outcome(False, f"exit status {rc}, expected {want}", _tail(out))
        return Outcome(True, f"{dt:.2f} s")

    def _compared(self, rc, want, dt, expected, actual, what) -> Outcome:
        if rc is None:
            return Outcome(False, f"timed out after {self.timeout:g} s", _tail("\n".join(actual)))
        ok, diff = compare(expected, actual)
        if not ok:
            return Outcome(False, f"{what} differs (- the page, + actual, ~ elided by ...)", diff)
        if rc != want:
            return Outcome(False, f"exit status {rc}, expected {want}"
                           + (" (write '[exit N]' as the last expected line)" if want == 0 else ""),
                           _tail("\n".join(actual)))
        return Outcome(True, f"{dt:.2f} s")

    def _console(self, b: Block, scratch: Path, files: Path, n: int) -> Outcome:
        cmds = console_commands(b.lines)
        marker = "__doctest_" + secrets.token_hex(8) + "__"
        script = []
        for c in cmds:
            script.append(c.text)
            script.append(f"printf '\\n{marker} %d\\n' \"$?\"")
        f = files / f"block{n}.sh"
        f.write_text("\n".join(script) + "\n", encoding="utf-8")
        rc, out, dt = self._run(["bash", str(f)], scratch, self.shell_env)
        chunks = re.split(r"\n" + marker + r" (\d+)\n", out)
        # chunks: out0, rc0, out1, rc1, ..., rest
        for k, c in enumerate(cmds):
            head = f"$ {c.text.splitlines()[0]}"
            if 2 * k + 1 >= len(chunks):
                rest = chunks[-1]
                why = (f"timed out after {self.timeout:g} s" if rc is None else
                       f"the block's shell ended (exit {rc}) before this command finished")
                return Outcome(False, f"{head}: {why}", _tail(rest))
            text, code = chunks[2 * k], int(chunks[2 * k + 1])
            if text.endswith("\n"):
                text = text[:-1]
            actual = text.split("\n") if text else []
            o = self._compared(0, 0, dt, c.expected, actual, "output")
            if not o.ok:
                return Outcome(False, f"{head}: {o.message}", o.detail)
            if code != c.exit_code:
                return Outcome(False, f"{head}: exit status {code}, expected {c.exit_code}"
                               + (" (write '[exit N]' as its last expected line)"
                                  if c.exit_code == 0 else ""), _tail(text))
        return Outcome(True, f"{len(cmds)} command{'s' if len(cmds) != 1 else ''}, {dt:.2f} s")


_running: List[subprocess.Popen] = []


def _kill_group(p: subprocess.Popen) -> None:
    try:
        os.killpg(p.pid, signal.SIGKILL)  # the block's own process group (its session)
    except (ProcessLookupError, PermissionError):
        pass


def _on_signal(signum, frame) -> None:
    for p in list(_running):
        _kill_group(p)
    raise SystemExit(128 + signum)  # (the scratch directories are removed on the way out)


def _tail(out: str, n: int = 20) -> List[str]:
    lines = out.rstrip("\n").split("\n") if out.strip() else []
    if len(lines) > n:
        lines = [f"... ({len(lines) - n} lines before)"] + lines[-n:]
    return ["| " + l for l in lines]


# ---- the command line ------------------------------------------------------------------------

def find_pages(args: Sequence[str]) -> List[Path]:
    pages: List[Path] = []
    for a in args:
        p = Path(a)
        if p.is_dir():
            for f in sorted(p.rglob("*.md")):
                rel = f.relative_to(p).parts[:-1]
                if any(part in EXCLUDED_DIRS or part.startswith(".") for part in rel):
                    continue
                pages.append(f)
        elif p.is_file():
            pages.append(p)
        else:
            raise FileNotFoundError(a)
    return pages


def label_of(p: Path) -> str:
    try:
        return str(p.resolve().relative_to(ROOT))
    except ValueError:
        return str(p)


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(
        prog="doctest-docs.py", description="Run the shell and Python blocks of Markdown pages "
        "and compare their output (the convention: this script's docstring).")
    ap.add_argument("pages", nargs="*", metavar="FILE|DIR",
                    help="Markdown files or folders (default: README.md docs/)")
    ap.add_argument("--build", metavar="DIR", help="the build directory (`build` in the "
                    "scratch directory links to it; its python/ is the module)")
    ap.add_argument("--list", action="store_true", help="show the blocks found; run nothing")
    ap.add_argument("-k", metavar="PATTERN", help="only the blocks whose FILE:LINE or first "
                    "line contains PATTERN")
    ap.add_argument("--python", default="/usr/bin/python3", help="the Python for python "
                    "blocks (default /usr/bin/python3)")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds a block (300)")
    args = ap.parse_args(argv)
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, _on_signal)
    page_args = args.pages or [str(ROOT / "README.md"), str(ROOT / "docs")]
    try:
        pages = find_pages(page_args)
    except FileNotFoundError as e:
        print(f"doctest-docs.py: no such file or folder: {e}", file=sys.stderr)
        return 2
    if not args.list:
        if not args.build:
            print("doctest-docs.py: --build DIR is needed (the build directory)", file=sys.stderr)
            return 2
        build = Path(args.build).resolve()
        if not build.is_dir():
            print(f"doctest-docs.py: --build {args.build}: not a directory", file=sys.stderr)
            return 2
    counts = {"ok": 0, "FAIL": 0, "skip": 0}
    runner = None if args.list else Runner(build, args.python, args.timeout)
    for page in pages:
        label = label_of(page)
        try:
            blocks = parse_page(page.read_text(encoding="utf-8"), page, label)
        except (OSError, UnicodeDecodeError) as e:
            print(f"{label}: FAIL (cannot read: {e})")
            counts["FAIL"] += 1
            continue
        chosen = [b for b in blocks if b.runs or b.error]
        if args.k is not None:
            chosen = [b for b in chosen if args.k in b.label or args.k in b.first_line]
        if args.list:
            for b in blocks:
                if args.k is not None and b not in chosen:
                    continue
                state = ("error: " + b.error if b.error else f"skip ({b.skip})" if b.skip
                         else "run" if b.runs else "not run")
                extra = f", output {b.expected_label}" if b.expected is not None else ""
                print(f"{b.label} {b.kind or '-'} {state}{extra}: {b.first_line[:70]}")
            continue
        if not chosen:
            continue
        with tempfile.TemporaryDirectory(prefix="doctest-docs-") as tmp:
            scratch = make_scratch(Path(tmp), ROOT, build)
            files = Path(tmp) / "blocks"
            files.mkdir()
            for n, b in enumerate(chosen):
                if b.error:
                    print(f"{b.label} FAIL ({b.error})")
                    counts["FAIL"] += 1
                    continue
                if b.skip:
                    print(f"{b.label} skip ({b.skip})")
                    counts["skip"] += 1
                    continue
                o = runner.run_block(b, scratch, files, n)
                if o.ok:
                    print(f"{b.label} ok ({b.kind}, {o.message})")
                    counts["ok"] += 1
                else:
                    print(f"{b.label} FAIL ({b.kind}: {o.message})")
                    for l in o.detail:
                        print("    " + l)
                    counts["FAIL"] += 1
                sys.stdout.flush()
    if not args.list:
        print(f"doctest-docs.py: {counts['ok']} ok, {counts['FAIL']} failed, "
              f"{counts['skip']} skipped")
    return 1 if counts["FAIL"] else 0


if __name__ == "__main__":
    sys.exit(main())
