"""Tests of scripts/doctest-docs.py: its comparison of expected and actual output, its reading
of the Markdown convention, and whole runs on the fixture pages in fixtures/.

    DOCTEST_BUILD_DIR=build /usr/bin/python3 -m pytest -q scripts/tests/test_doctest_docs.py

The ctest test `doctest_docs_selftest` (examples/CMakeLists.txt) runs it with the build
directory set; without DOCTEST_BUILD_DIR (or a build/ holding the CLI) the whole-run tests
that need the program are skipped.
"""
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SCRIPT = ROOT / "scripts" / "doctest-docs.py"
FIXTURES = HERE / "fixtures"

_spec = importlib.util.spec_from_file_location("doctest_docs", SCRIPT)
dd = importlib.util.module_from_spec(_spec)
sys.modules["doctest_docs"] = dd  # (dataclasses look their module up)
_spec.loader.exec_module(dd)


def matches(expected: str, actual: str) -> bool:
    return dd.compare(expected.split("\n"), actual.split("\n"))[0]


# ---- numbers at the digits shown ---------------------------------------------------------

@pytest.mark.parametrize("expected, actual", [
    ("4.235274791", "4.235274791"),
    ("4.2353", "4.235274791"),              # the page shows fewer digits
    ("0.3772", "0.37716"),
    ("0.3772", "0.377249"),
    ("tau* = 4.235", "tau* = 4.2353"),
    ("3.37e-08", "3.374282220303115e-08"),
    ("1e-06", "1.5e-06"),
    ("201 points", "201 points"),
    ("-0.5", "-0.50004"),
    ("x = 1.5e3", "x = 1500.2"),              # the same number written otherwise
])
def test_a_number_matching_at_the_shown_digits_passes(expected, actual):
    assert matches(expected, actual)


@pytest.mark.parametrize("expected, actual", [
    ("4.235274791", "4.235274792"),          # the last digit changed
    ("4.235274791", "4.245274791"),          # a middle digit changed
    ("0.3772", "0.3773"),
    ("0.3771", "0.37716"),                   # 0.37716 rounds to 0.3772
    ("1e-06", "1.6e-06"),
    ("201 points", "202 points"),
    ("3.37e-08", "3.37e-09"),                # the exponent
    ("0.5", "-0.5"),                         # the sign
    ("version 0.1.0", "version 0.1.1"),
    ("4.2353", "4.24"),                      # printed with fewer digits than the page
])
def test_a_changed_digit_fails(expected, actual):
    assert not matches(expected, actual)


def test_tolerance_is_half_a_unit_of_the_last_digit_plus_one_percent():
    assert dd.number_tolerance("4.235") == pytest.approx(0.51e-3)
    assert dd.number_tolerance("3.4e-08") == pytest.approx(0.51e-9)
    assert dd.number_tolerance("12") == pytest.approx(0.51)
    assert dd.number_tolerance("3.") == pytest.approx(0.51)
    assert dd.number_tolerance("1e400") == float("inf")  # no OverflowError


def test_text_between_numbers_must_be_equal_but_white_space_runs_are_one():
    assert matches("  K (energy restitution)   0.3772", "K (energy restitution) 0.37716  ")
    assert not matches("K (energy restitution) 0.3772", "K (energy ratio) 0.3772")
    assert not matches("tolerance met yes", "tolerance met no")


# ---- "..." ----------------------------------------------------------------------------------

def test_an_ellipsis_line_elides_any_number_of_lines():
    assert matches("first\n...\nlast", "first\nlast")                       # none
    assert matches("first\n...\nlast", "first\na\nb\nc\nlast")               # several
    assert matches("...\nlast", "a\nb\nlast")                                # at the start
    assert matches("first\n...", "first\nwall time 0.00175 s\nresolution 24")  # at the end
    assert matches("a\n...\n2.0\n...\nz", "a\nx\n2.00001\ny\ny\nz")          # two of them
    assert not matches("first\n...\nlast", "first\na\nb")                    # last missing
    assert not matches("first\n...\nlast", "a\nlast")                        # first changed


def test_an_inline_ellipsis_matches_any_text_within_the_line():
    assert matches("wall time ... s", "wall time 0.000294 s")
    assert matches("sweep: ... points", "sweep: 120/201 points")
    assert matches("exponents 2, 4, 6, ...)", "exponents 2, 4, 6, ...)")  # a literal "..."
    assert not matches("wall time ... s", "wall time 0.000294 ms")
    assert not matches("wall time ... s", "wall time 0.000294 s\nextra")


def test_trailing_blank_lines_do_not_count_but_other_lines_do():
    assert matches("a\nb", "a\nb\n\n")
    assert not matches("a\nb", "a\n\nb")
    assert not matches("a\nb", "a\nb\nc")


def test_the_diff_marks_the_page_the_actual_and_the_elided_lines():
    ok, diff = dd.compare(["solver moc", "...", "K 0.3773"],
                          ["solver moc", "wall 1 s", "K 0.3772"])
    assert not ok
    assert any(l.startswith("0.3772 differs from the page's 0.3773") for l in diff)
    assert "  solver moc" in diff and "~ wall 1 s" in diff
    assert "- K 0.3773" in diff and "+ K 0.3772" in diff


# ---- reading the pages -------------------------------------------------------------------

def parse(text: str):
    return dd.parse_page(text, Path("page.md"), "page.md")


def test_a_skip_without_a_reason_is_an_error():
    for text in ("<!-- doctest: skip -->\n```sh\ntrue\n```\n",
                 "<!-- doctest: skip    -->\n```console\n$ true\n```\n",
                 "% doctest: skip\n```sh\ntrue\n```\n"):
        (b,) = parse(text)
        assert b.error and "needs a reason" in b.error and b.skip is None


def test_a_skip_with_a_reason_skips_the_block_and_its_output():
    blocks = parse("<!-- doctest: skip needs Slurm -->\n\n```python\nprint(1)\n```\n\n"
                   "```text\n1\n```\n")
    (b,) = blocks
    assert b.skip == "needs Slurm" and b.error is None and b.expected == ["1"]


def test_a_skipped_block_may_break_the_convention():
    (b,) = parse("<!-- doctest: skip shows the interpreter -->\n```pycon\n>>> 1\n1\n```\n")
    assert b.skip == "shows the interpreter" and b.error is None


def test_directive_errors():
    (b,) = parse("<!-- doctest: skipp typo -->\n```sh\ntrue\n```\n")
    assert "unknown doctest directive" in b.error
    blocks = parse("<!-- doctest: skip reason -->\nsome paragraph\n\n```sh\ntrue\n```\n")
    assert blocks[0].error == "doctest directive not followed by a block"
    assert blocks[1].skip is None and blocks[1].error is None


def test_kinds_and_conventions():
    text = ("```console\n$ echo 1\n1\n$ echo a \\\n  b\n```\n"
            "```python\nprint(2)\n```\n```text\n2\n```\n"
            "```toml\n[a]\n```\n"
            "```text\nnot output\n```\n"
            "```python\n>>> 1\n```\n"
            "```pycon\n>>> 1\n```\n"
            "```sh\n$ ls\n```\n"
            "```console\nno prompt\n```\n"
            "```{code-block} bash\n:caption: x\ntrue\n```\n")
    b = parse(text)
    assert [x.kind for x in b] == ["console", "python", "toml", "text", "python", "pycon",
                                   "sh", "console", "bash"]
    assert b[0].runs and b[0].error is None
    cmds = dd.console_commands(b[0].lines)
    assert [c.text for c in cmds] == ["echo 1", "echo a \\\n  b"]
    assert cmds[0].expected == ["1"]
    assert b[1].expected == ["2"] and b[1].expected_label == "page.md:10"
    assert not b[2].runs and not b[3].runs
    assert "'>>>'" in b[4].error and "pycon" in b[5].error
    assert "console block" in b[6].error and "'$ COMMAND'" in b[7].error
    assert b[8].lines == ["true"] and b[8].error is None


def test_a_text_block_is_output_only_right_after_a_python_block():
    b = parse("```python\nprint(1)\n```\nbetween\n```text\n1\n```\n")
    assert b[0].expected is None and b[1].kind == "text"


def test_exit_status_line():
    (c,) = dd.console_commands(["$ false", "[exit 1]"])
    assert c.exit_code == 1 and c.expected == []
    (c,) = dd.console_commands(["$ x", "out", "[exit 3]", ""])
    assert c.exit_code == 3 and c.expected == ["out"]


def test_fences_longer_and_tilde():
    b = parse("````markdown\n```console\n$ x\n```\n````\n~~~console\n$ echo 1\n1\n~~~\n")
    assert [x.kind for x in b] == ["markdown", "console"]
    assert b[0].lines == ["```console", "$ x", "```"]
    (b,) = parse("```console\n$ echo\n")
    assert b.error == "the fence is not closed"


# ---- whole runs on the fixture pages -------------------------------------------------------

def build_dir():
    d = os.environ.get("DOCTEST_BUILD_DIR")
    if d:
        return Path(d)
    if (ROOT / "build" / "stringimpact").exists():
        return ROOT / "build"
    pytest.skip("no build directory: set DOCTEST_BUILD_DIR")


def run_script(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)


def test_the_passing_fixture_passes_and_writes_only_into_its_scratch_directory():
    p = run_script("--build", build_dir(), FIXTURES / "pass.md")
    assert p.returncode == 0, p.stdout + p.stderr
    lines = p.stdout.splitlines()
    assert any(l.startswith("scripts/tests/fixtures/pass.md:6 ok (console") for l in lines)
    assert "scripts/tests/fixtures/pass.md:64 skip (needs a Slurm cluster)" in lines
    assert lines[-1] == "doctest-docs.py: 5 ok, 0 failed, 2 skipped"
    assert not (ROOT / "out" / "doctest-fixture-run").exists()


@pytest.mark.parametrize("page, want", [
    ("fail-digit.md", ["fail-digit.md:3 FAIL (console: $ printf",
                       "0.3772 differs from the page's 0.3773", "- 0.3773", "+ 0.3772"]),
    ("fail-skip-reason.md", ["fail-skip-reason.md:4 FAIL ('doctest: skip' needs a reason"]),
    ("fail-pycon.md", ["fail-pycon.md:3 FAIL ('>>>' lines in a python block"]),
    ("fail-exit.md", ["fail-exit.md:3 FAIL (console: $ echo before; false: exit status 1, "
                      "expected 0"]),
    ("fail-python-output.md", ["fail-python-output.md:5 FAIL (python: output (the text block "
                               "at scripts/tests/fixtures/fail-python-output.md:9) differs",
                               "- K = 0.3771", "+ K = 0.37716"]),
])
def test_each_failing_fixture_fails_with_its_reason(page, want):
    p = run_script("--build", build_dir(), FIXTURES / page)
    assert p.returncode == 1, p.stdout + p.stderr
    for w in want:
        assert w in p.stdout, p.stdout


def test_k_selects_blocks_and_list_runs_nothing():
    p = run_script("--build", build_dir(), "-k", "pass.md:46", FIXTURES)
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stdout.splitlines() == ["scripts/tests/fixtures/pass.md:46 ok (python, "
                                     + p.stdout.split("(python, ")[1].split("\n")[0],
                                     "doctest-docs.py: 1 ok, 0 failed, 0 skipped"]
    p = run_script("--list", FIXTURES / "pass.md")
    assert p.returncode == 0
    assert "scripts/tests/fixtures/pass.md:76 toml not run: [string]" in p.stdout
    assert "scripts/tests/fixtures/pass.md:46 python run, output " \
           "scripts/tests/fixtures/pass.md:52: import stringimpact as si" in p.stdout


def test_usage_errors():
    assert run_script("--build", "/nonexistent-dir", FIXTURES / "pass.md").returncode == 2
    assert run_script("--build", build_dir(), FIXTURES / "no-such.md").returncode == 2
    assert run_script(FIXTURES / "pass.md").returncode == 2  # no --build


def test_aliases_and_a_console_block_starts_with_a_command():
    b = parse("```py\nprint(1)\n```\n\n```python3\nprint(1)\n```\n"
              "```shell-session\n$ true\n```\n```console\noutput first\n$ true\n```\n")
    assert [x.kind for x in b] == ["python", "python", "console", "console"]
    assert all(x.runs for x in b)
    assert [x.error is None for x in b] == [True, True, True, False]
    assert "'$ COMMAND'" in b[3].error


def test_the_scratch_directory_links_folders_copies_files_and_links_build(tmp_path):
    root, build = tmp_path / "repo", tmp_path / "b"
    (root / "scenes").mkdir(parents=True)
    (root / "CMakeLists.txt").write_text("project(x)\n")
    (root / "out").mkdir()   # not tracked: without git every out* and build* is left out
    (root / "build-x").mkdir()
    build.mkdir()
    (tmp_path / "s").mkdir()
    scratch = dd.make_scratch(tmp_path / "s", root, build)
    assert (scratch / "scenes").is_symlink() and (scratch / "scenes").resolve() == root / "scenes"
    # a copy: `cmake -S . -B build` in a block is then refused by CMake (not the same file)
    assert (scratch / "CMakeLists.txt").is_file() and not (scratch / "CMakeLists.txt").is_symlink()
    assert (scratch / "build").resolve() == build
    assert not (scratch / "out").exists() and not (scratch / "build-x").exists()


def test_the_repository_scratch_directory_holds_no_ignored_entries():
    names = dd.top_level_entries(ROOT)
    assert "scenes" in names and "scripts" in names and "CMakeLists.txt" in names
    assert "build" not in names and ".git" not in names
    assert not any(n.startswith(("out", "build")) for n in names)
