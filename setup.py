"""setup.py — the build step of pyproject.toml (setuptools.build_meta): `pip install .`.

The extension stringimpact._core is built by CMake (the repository's CMakeLists.txt, target
stringimpact_python, for the Python running pip), then copied where setuptools packages it,
next to python/stringimpact/*.py, *.pyi and py.typed.

Environment:
  STRINGIMPACT_PIP_BUILD_DIR  the directory for setuptools' and CMake's build files
                              (default: build/pip in this repository)
  STRINGIMPACT_CMAKE_BUILD_DIR  an existing, configured build of this repository to take the
                              module from (built there if out of date) instead of a CMake
                              build of its own: the test command's pip test uses the build
                              it runs in
  CMAKE_BUILD_PARALLEL_LEVEL  the build's jobs (default 2)
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
BUILD = Path(os.environ.get("STRINGIMPACT_PIP_BUILD_DIR") or ROOT / "build" / "pip").resolve()


def project_version() -> str:
    """project(stringimpact VERSION x.y.z) in CMakeLists.txt: the one source of the version."""
    text = (ROOT / "CMakeLists.txt").read_text()
    m = re.search(r"project\(\s*stringimpact\s+VERSION\s+([0-9][0-9.]*)", text)
    if not m:
        raise RuntimeError("CMakeLists.txt: no project(stringimpact VERSION ...)")
    return m.group(1)


class CMakeBuild(build_ext):
    """Builds stringimpact._core with CMake instead of compiling sources itself."""

    def build_extension(self, ext: Extension) -> None:
        reuse = os.environ.get("STRINGIMPACT_CMAKE_BUILD_DIR")
        cmake_dir = Path(reuse).resolve() if reuse else BUILD / "cmake"
        if not reuse:
            self.configure(cmake_dir)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.run(["cmake", "--build", str(cmake_dir), "--target", "stringimpact_python",
                        "-j", jobs], check=True)
        built = sorted((cmake_dir / "python" / "stringimpact").glob("_core*.so"))
        if not built:
            raise RuntimeError(f"CMake built no _core*.so in {cmake_dir}/python/stringimpact "
                               "(is pybind11 installed? scripts/setup.sh installs it)")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], dest)

    @staticmethod
    def configure(cmake_dir: Path) -> None:
        cfg = ["cmake", "-S", str(ROOT), "-B", str(cmake_dir), "-DCMAKE_BUILD_TYPE=Release",
               f"-DPython_EXECUTABLE={sys.executable}", "-DSTRINGIMPACT_BENCH=OFF"]
        if shutil.which("ninja") and not (cmake_dir / "CMakeCache.txt").exists():
            cfg += ["-G", "Ninja"]
        if shutil.which("ccache"):
            cfg.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        subprocess.run(cfg, check=True)


BUILD.mkdir(parents=True, exist_ok=True)
setup(
    version=project_version(),
    packages=["stringimpact"],
    package_dir={"": "python"},
    package_data={"stringimpact": ["*.pyi", "py.typed"]},
    ext_modules=[Extension("stringimpact._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    options={"build": {"build_base": str(BUILD / "setuptools")},
             "egg_info": {"egg_base": str(BUILD)}},
)
