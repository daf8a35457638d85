#!/usr/bin/env python3
"""`pip install .` as a user would, from the repository, with Debian's pip and
setuptools (no PyPI: --no-build-isolation), into a fresh target directory T; then the module
from T alone: its __version__ and the default scene's tau_star. The ctest test `python_pip`
(label slow).

    /usr/bin/python3 python/tests/pip_install_run.py SOURCE_DIR WORK_DIR [CMAKE_BUILD_DIR]

With CMAKE_BUILD_DIR (the test command's own build) pip takes the module from that build
(STRINGIMPACT_CMAKE_BUILD_DIR, setup.py) instead of configuring and compiling the project again.
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path


def main(src: Path, work: Path, cmake_build: Path | None) -> int:
    target = work / "target"
    shutil.rmtree(target, ignore_errors=True)
    env = dict(os.environ, STRINGIMPACT_PIP_BUILD_DIR=str(work / "build"))
    if cmake_build:
        env["STRINGIMPACT_CMAKE_BUILD_DIR"] = str(cmake_build)
    env.pop("PYTHONPATH", None)
    cmd = [sys.executable, "-m", "pip", "install", "--no-build-isolation",
           "--target", str(target), "."]
    print("$", " ".join(cmd), flush=True)
    p = subprocess.run(cmd, cwd=src, env=env)
    if p.returncode != 0:
        print(f"pip install failed (exit {p.returncode})", file=sys.stderr)
        return 1
    # The check, as written, with T alone on the path.
    code = ("import stringimpact as si; print(si.__version__, si.run(si.Scene()).tau_star); "
            "print(si.__file__)")
    env = dict(os.environ, PYTHONPATH=str(target))
    empty = work / "cwd"  # not the build directory: its stringimpact/ would come first
    empty.mkdir(exist_ok=True)
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       cwd=empty)
    print(p.stdout, p.stderr, sep="")
    if p.returncode != 0:
        return 1
    version = re.search(r"project\(\s*stringimpact\s+VERSION\s+([0-9.]+)",
                        (src / "CMakeLists.txt").read_text()).group(1)
    first, where = p.stdout.splitlines()[:2]
    got_version, tau = first.split()
    ok = got_version == version and float(tau) > 0 and Path(where).resolve().is_relative_to(
        target.resolve())
    for f in ("__init__.py", "__init__.pyi", "py.typed"):
        ok = ok and (target / "stringimpact" / f).is_file()
    print("ok" if ok else f"FAILED: expected version {version} from {target}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve(),
                  Path(sys.argv[3]).resolve() if len(sys.argv) > 3 else None))
