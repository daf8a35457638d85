// fuzz/scene_fuzzer.cpp — libFuzzer target: the scene parser and its --set overrides.
// Built with -DSTRINGIMPACT_FUZZ=ON and clang (scripts/fuzz.sh). The input format and what
// counts as a finding are in fuzz/harness.hpp; a finding is printed and aborts, so that
// libFuzzer saves the input.
#include <cstdio>
#include <cstdlib>

#include "fuzz/harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto v = stringimpact::fuzz::check_input(data, size);
  if (v.outcome == stringimpact::fuzz::Outcome::Finding) {
    std::fprintf(stderr, "scene_fuzzer: FINDING: %s\n", v.detail.c_str());
    std::abort();
  }
  return 0;
}
