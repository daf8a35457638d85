# docs/conf.py — the documentation site (Sphinx 5.3 and myst-parser 0.18, Debian's
# python3-sphinx and python3-myst-parser), Markdown sources in docs/.
#
# Build it with scripts/docs.sh [BUILD_DIR] (or `cmake --build BUILD --target docs`, or the ctest
# test docs_site): it writes the generated pages into docs/_generated/ (git-ignored; from the
# built program: scripts/gen-docs.py), then runs
#   sphinx-build -b html -W --keep-going -n              docs BUILD/docs/html
#   sphinx-build -b man  -W --keep-going -n -t manpage   docs BUILD/docs/man
# Nothing else is written into docs/. No network is needed (MathJax loads from its CDN when a
# page is viewed).
#
# Environment:
#   STRINGIMPACT_PYTHONPATH  the built Python module (BUILD/python), put first on sys.path for
#                            autodoc (python.md's API reference)
#
# The man page stringimpact(1) is docs/man/stringimpact.md; it is built alone (tag `manpage`,
# root document man/stringimpact), and left out of the HTML site, whose command-line page is
# cli.md (both include _generated/: the same text).
import os
import re
import sys
from pathlib import Path

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

_here = Path(__file__).resolve().parent
_top = _here.parent

if not (_here / "_generated").is_dir():
    from sphinx.errors import ConfigError

    raise ConfigError(
        "docs/_generated/ is missing: build the documentation with scripts/docs.sh BUILD_DIR "
        "(it generates the CLI and scene-key pages from the built program first)")

_pythonpath = os.environ.get("STRINGIMPACT_PYTHONPATH")
if _pythonpath:
    sys.path.insert(0, _pythonpath)

# -- Project ----------------------------------------------------------------------------------

project = "stringimpact"
author = "The stringimpact developers"
copyright = "The stringimpact developers (BSD-3-Clause)"
# One source for the version: the top-level CMakeLists.txt's project(... VERSION ...), as for
# the CLI's --version and Python's __version__.
_m = re.search(r"project\(\s*stringimpact\s+VERSION\s+([0-9][0-9.]*)",
               (_top / "CMakeLists.txt").read_text())
version = release = _m.group(1) if _m else "unknown"

# -- General ----------------------------------------------------------------------------------

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "markdown"}
# `text` in the docstrings (reST) is code, as in the Markdown pages: `stringimpact run --json`
# keeps its "--" and is not an italic title.
default_role = "code"
root_doc = "index"
exclude_patterns = [
    "_generated",  # included by the pages (```{include} _generated/cli.md```), not pages
    "results",     # scripts/results.sh's measured pages: included (validation.md, papers.md)
    "man",         # the man page's source: built by the man builder alone (below)
    "**/README.md",
]

myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3  # [text](page.md#a-heading) and (#a-heading) links resolve

# -- autodoc ------------------------------------------------------------------------------------

autodoc_member_order = "bysource"
autodoc_typehints = "signature"  # the docstrings are prose, not :param: lists
autodoc_typehints_format = "short"
autodoc_default_options = {"undoc-members": False}
napoleon_google_docstring = True
napoleon_numpy_docstring = True
# Types named in the module's annotations that this offline build has no inventory for (no
# intersphinx: the build needs no network); everything of the project's own must resolve.
nitpick_ignore_regex = [
    ("py:.*", r"(numpy|np|pandas|pd|dask|distributed|tqdm|os|warnings|json|typing|pathlib)"
              r"(\..*)?"),
    ("py:.*", r"(ndarray|DataFrame|PathLike|Client|Path|Any|Mapping|Sequence)"),
]


def _napoleon_not_on_attributes(app):
    """Napoleon reads an attribute's or property's first line "text: more" as "type:
    description" (Google style); the module's attribute docstrings are prose ("Every contact:
    ..."), so napoleon is applied to the other objects only (functions, classes, modules)."""
    from sphinx.ext import napoleon

    listeners = app.events.listeners.get("autodoc-process-docstring", [])
    for listener in list(listeners):
        if listener.handler is napoleon._process_docstring:
            app.disconnect(listener.id)

            def process(app, what, name, obj, options, lines, _h=listener.handler):
                if what not in ("attribute", "property", "data"):
                    _h(app, what, name, obj, options, lines)

            app.connect("autodoc-process-docstring", process, priority=listener.priority)


def setup(app):
    app.connect("builder-inited", _napoleon_not_on_attributes)

# -- HTML ---------------------------------------------------------------------------------------

html_theme = "alabaster"
html_title = f"stringimpact {release}"
html_theme_options = {
    "description": "a point mass striking a taut string",
    "fixed_sidebar": False,
    "page_width": "1100px",
    "body_max_width": "none",
}
html_show_sourcelink = False
html_copy_source = False

# -- The man page ---------------------------------------------------------------------------

man_pages = [
    ("man/stringimpact", "stringimpact", "a point mass striking a taut string", [author], 1),
]
man_show_urls = False

if tags.has("manpage"):  # noqa: F821 (`tags` is Sphinx's, set before conf.py runs)
    root_doc = "man/stringimpact"
    exclude_patterns = ["_generated", "**/README.md"]
    include_patterns = ["man/**"]
