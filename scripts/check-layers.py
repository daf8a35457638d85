#!/usr/bin/env python3
"""scripts/check-layers.py [ROOT] — fails when an #include runs upward through the layers.

Scans every non-test .hpp/.cpp under the project's source folders (a file in a `tests/`
folder, or named *_test.cpp / *_test.hpp, is a test and is not scanned) and resolves each
`#include "..."` (relative to the including file first, then to ROOT, as the compiler does
with the project's include directory). An include of a project file is checked against the
layers, lowest first:

  core                    core/ (and its numerics/): includes nothing outside core/
  solver folders          characteristics/, spectral/, convolution/, fd/: core/ and the exact
                          solutions (validation/exact/) only; never app/, the conformance
                          suite, or another solver folder
  validation/exact        the exact solutions: core/ only
  validation/conformance  the conformance suite: core/ and validation/exact/ only (the
                          solvers it checks are an argument, not an include); a file directly
                          in validation/ is held to the same rule
  app, python             the front ends: everything but bench/
  bench                   everything but python/

Every violation is printed as `file:line: includes X (layer A may not include layer B)`;
the exit status is 1 if there is one, 0 otherwise. Includes of files outside the project
(<...>, or a quoted path that names no project folder) are not checked.
"""
import os
import re
import sys

SOLVERS = ("characteristics", "spectral", "convolution", "fd")
SCANNED = ("core",) + SOLVERS + ("validation", "app", "python", "bench")

# layer -> the layers it may include (its own always).
ALLOWED = {
    "core": {"core"},
    "validation/exact": {"core"},
    "validation/conformance": {"core", "validation/exact"},
    "app": {"core", *SOLVERS, "validation/exact", "validation/conformance", "validation",
            "app", "python"},
    "python": {"core", *SOLVERS, "validation/exact", "validation/conformance", "validation",
               "app"},
    "bench": {"core", *SOLVERS, "validation/exact", "validation/conformance", "validation",
              "app"},
}
for s in SOLVERS:
    ALLOWED[s] = {"core", "validation/exact"}
# A file directly in validation/ (none in the layout; the older one had them) is held to the
# conformance suite's rule; a solver including it is flagged like any upward include.
ALLOWED["validation"] = {"core", "validation/exact"}

INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def layer_of(rel):
    """The layer of a path relative to ROOT ('/'-separated), or None outside the layers."""
    parts = rel.split("/")
    if parts[0] == "validation":
        if len(parts) > 2 and parts[1] in ("exact", "conformance"):
            return "validation/" + parts[1]
        return "validation"  # a file directly in validation/ (none today)
    if parts[0] in SCANNED:
        return parts[0]
    return None


def is_test(rel):
    parts = rel.split("/")
    name = parts[-1]
    return "tests" in parts[:-1] or re.search(r"_test\.(c|h)pp$", name) is not None


def resolve(root, including_rel, target):
    """The included file relative to ROOT, or None if it is not a project file."""
    here = os.path.dirname(including_rel)
    for base in (here, ""):
        cand = os.path.normpath(os.path.join(base, target)).replace(os.sep, "/")
        if cand.startswith("../"):
            continue
        if os.path.isfile(os.path.join(root, cand)):
            return cand
    # Not found: still a project include if it names a project folder (a stale path is a
    # build error; its layer is what it says).
    cand = os.path.normpath(target).replace(os.sep, "/")
    return cand if layer_of(cand) is not None else None


def sources(root):
    for top in SCANNED:
        d = os.path.join(root, top)
        for dirpath, dirnames, filenames in os.walk(d):
            dirnames[:] = sorted(n for n in dirnames if not n.startswith("."))
            for f in sorted(filenames):
                if f.endswith((".hpp", ".cpp")):
                    rel = os.path.relpath(os.path.join(dirpath, f), root).replace(os.sep, "/")
                    if not is_test(rel):
                        yield rel


def check(root):
    violations = []
    scanned = 0
    for rel in sources(root):
        scanned += 1
        mine = layer_of(rel)
        allowed = ALLOWED[mine]
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as fh:
            for n, line in enumerate(fh, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                target = resolve(root, rel, m.group(1))
                if target is None:
                    continue
                theirs = layer_of(target)
                if theirs is None or theirs == mine or theirs in allowed:
                    continue
                violations.append(f"{rel}:{n}: includes {m.group(1)} "
                                  f"(layer {mine} may not include layer {theirs})")
    return scanned, violations


def main(argv):
    root = os.path.abspath(argv[1] if len(argv) > 1 else
                           os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    scanned, violations = check(root)
    for v in violations:
        print(v)
    if violations:
        print(f"check-layers: {len(violations)} upward include(s) in {scanned} files",
              file=sys.stderr)
        return 1
    print(f"check-layers: {scanned} files, no upward include")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
