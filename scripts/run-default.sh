#!/usr/bin/env bash
# scripts/run-default.sh — install, build, and run the main job on the default scene:
# the human summary, then the same run as one JSON object.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
BUILD_DIR=${STRINGIMPACT_BUILD_DIR:-build}

bash scripts/setup.sh
"./$BUILD_DIR/stringimpact" run
"./$BUILD_DIR/stringimpact" run --json
