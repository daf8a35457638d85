#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS] — fuzz the scene parser and --set (libFuzzer, clang) for a bounded
# time (default 60 s). Builds fuzz/scene_fuzzer in build-fuzz/ (or $STRINGIMPACT_FUZZ_BUILD_DIR)
# with -DSTRINGIMPACT_FUZZ=ON; the growing corpus and any findings go to
# $STRINGIMPACT_FUZZ_OUT (default /tmp/stringimpact-fuzz), outside the source tree. Seeds:
# fuzz/corpus/, fuzz/regressions/, scenes/. Exits non-zero when libFuzzer reports a finding;
# save each finding under fuzz/regressions/ (fuzz_regression_tests replays them).
# Extra arguments after SECONDS go to libFuzzer (e.g. -seed=1, -jobs=2).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
SECS=${1:-60}
[[ $# -gt 0 ]] && shift
BUILD_DIR=${STRINGIMPACT_FUZZ_BUILD_DIR:-build-fuzz}
OUT=${STRINGIMPACT_FUZZ_OUT:-/tmp/stringimpact-fuzz}
CXX_CLANG=$(command -v clang++ || command -v clang++-14 || true)
if [[ -z $CXX_CLANG ]]; then
  echo "fuzz.sh: needs clang++ with libFuzzer (Debian: apt-get install clang libclang-rt-14-dev)" >&2
  exit 1
fi

cmake -S . -B "$BUILD_DIR" -G Ninja -DSTRINGIMPACT_FUZZ=ON -DCMAKE_CXX_COMPILER="$CXX_CLANG" \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" >/dev/null
cmake --build "$BUILD_DIR" --target scene_fuzzer -j2

mkdir -p "$OUT/corpus" "$OUT/findings"
echo "fuzz.sh: fuzzing for $SECS s; corpus $OUT/corpus, findings $OUT/findings/" >&2
status=0
"$BUILD_DIR/fuzz/scene_fuzzer" "$OUT/corpus" fuzz/corpus fuzz/regressions scenes \
  -dict=fuzz/scene.dict -max_len=4096 -timeout=5 -rss_limit_mb=2048 \
  -max_total_time="$SECS" -print_final_stats=1 -artifact_prefix="$OUT/findings/" "$@" ||
  status=$?
if ((status)); then
  echo "fuzz.sh: FINDING (exit $status): the input is in $OUT/findings/;" \
    "replay it with $BUILD_DIR/fuzz/scene_fuzzer FILE" >&2
fi
exit "$status"
