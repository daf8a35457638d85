#!/usr/bin/env bash
# scripts/test.sh — install, build, and run every test; exits with ctest's status.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
BUILD_DIR=${STRINGIMPACT_BUILD_DIR:-build}

bash scripts/setup.sh
status=0
ctest --test-dir "$BUILD_DIR" --output-on-failure -j2 || status=$?
exit "$status"
