#!/usr/bin/env bash
# scripts/docs.sh [BUILD_DIR] — the documentation site and the man page, from docs/ (Markdown,
# docs/conf.py) and the program built in BUILD_DIR (default: build):
#   BUILD_DIR/docs/html/index.html   the site
#   BUILD_DIR/docs/man/stringimpact.1  the man page (`man -l` it; `cmake --install` installs it)
# Warnings are errors (sphinx-build -W --keep-going -n): the exit status is 1 on any, after all
# of them are printed. Every run reads every page afresh (-E), so a warning is never hidden by
# an earlier build. No network is needed.
#
# First the generated pages (scripts/gen-docs.py: the CLI's help, `stringimpact keys`,
# `stringimpact solvers --markdown`) go to docs/_generated/ (git-ignored), which the pages
# include; the Python API reference is autodoc of the module built in BUILD_DIR/python.
# Builds from two build directories of one checkout take turns (a lock on docs/).
#
# Environment: STRINGIMPACT_CLI (default BUILD_DIR/stringimpact), STRINGIMPACT_PYTHONPATH
# (default BUILD_DIR/python), STRINGIMPACT_DOCS_PYTHON (default /usr/bin/python3, Debian's,
# with python3-sphinx and python3-myst-parser: scripts/setup.sh installs them).
# Used by `cmake --build BUILD --target docs` and the ctest test docs_site.
set -euo pipefail

SRC=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$(realpath -m "${1:-$SRC/build}")
CLI=${STRINGIMPACT_CLI:-$BUILD/stringimpact}
PYDIR=${STRINGIMPACT_PYTHONPATH:-$BUILD/python}
PYTHON=${STRINGIMPACT_DOCS_PYTHON:-/usr/bin/python3}
OUT=$BUILD/docs

die() { echo "docs.sh: $*" >&2; exit 1; }
[[ -x $CLI && ! -d $CLI ]] || die "no program at $CLI: build it first (cmake --build $BUILD)"
[[ -d $PYDIR/stringimpact ]] ||
  die "no Python module in $PYDIR (python/, needs pybind11: scripts/setup.sh);" \
      "the API page is autodoc of it"
"$PYTHON" -c 'import sphinx, myst_parser' 2>/dev/null ||
  die "$PYTHON has no Sphinx or myst-parser:" \
      "install python3-sphinx python3-myst-parser (scripts/setup.sh)"

exec 9<"$SRC/docs"
if command -v flock >/dev/null 2>&1; then
  flock 9
fi

export PYTHONDONTWRITEBYTECODE=1
"$PYTHON" "$SRC/scripts/gen-docs.py" "$CLI" "$SRC/docs/_generated" >/dev/null

status=0
sphinx() {  # BUILDER OUTDIR [ARGS...]
  local builder=$1 dir=$2
  shift 2
  STRINGIMPACT_PYTHONPATH=$PYDIR "$PYTHON" -m sphinx -b "$builder" -W --keep-going -n -E -q \
    -d "$OUT/doctrees/$builder" "$@" "$SRC/docs" "$dir" || status=1
}
sphinx html "$OUT/html"
sphinx man "$OUT/man" -t manpage

if ((status)); then
  echo "docs.sh: FAILED: Sphinx warned (above); the pages are docs/*.md" >&2
  exit 1
fi
grep -q '^\.TH "STRINGIMPACT" "1"' "$OUT/man/stringimpact.1" 2>/dev/null ||
  die "no man page stringimpact(1) at $OUT/man/stringimpact.1"
echo "docs.sh: $OUT/html/index.html and $OUT/man/stringimpact.1"
