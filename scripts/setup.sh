#!/usr/bin/env bash
# scripts/setup.sh — install the build dependencies (fresh Debian 12) and build.
# Idempotent: installs only the packages that are missing (apt-get update runs once,
# and only then), then configures and builds into build/ (or $STRINGIMPACT_BUILD_DIR).
# Run as root, or as a user with sudo.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
BUILD_DIR=${STRINGIMPACT_BUILD_DIR:-build}

packages=(cmake ninja-build g++ pkg-config libeigen3-dev libboost-dev libfftw3-dev libgtest-dev
          libtomlplusplus-dev nlohmann-json3-dev libcli11-dev gnuplot-nox python3
          parallel slurmctld slurmd slurm-client munge  # the sweep tests (issue 12)
          pybind11-dev python3-dev python3-pybind11 python3-numpy python3-pytest
          python3-distributed python3-pandas  # the Python module and its tests (issue 13; python/)
          python3-matplotlib  # examples/python/ (issue 24)
          python3-sphinx python3-myst-parser  # the documentation site and man page (docs/, issue 24)
          jupyter-nbconvert python3-ipykernel python3-nbformat python3-tqdm  # examples/notebooks (issue 24)
          python3-setuptools python3-wheel python3-pip)  # pip install . (pyproject.toml, issue 24)

missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done

if ((${#missing[@]})); then
  SUDO=()
  if [[ $(id -u) -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
      SUDO=(sudo)
    else
      echo "setup.sh: need root (or sudo) to install: ${missing[*]}" >&2
      exit 1
    fi
  fi
  echo "setup.sh: installing ${missing[*]}" >&2
  "${SUDO[@]}" apt-get update
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all packages present" >&2
fi

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j2
