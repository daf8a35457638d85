// fuzz/harness.hpp — one fuzz input through the scene parser, judged.
//
// Shared by the libFuzzer target (fuzz/scene_fuzzer.cpp, which aborts on a finding) and the
// regression test (fuzz/tests/regression_test.cpp, built with the normal build), so that a
// saved input is replayed exactly as the fuzzer ran it.
//
// Input format: the bytes up to the first NUL are a TOML document; each further NUL-separated
// chunk is one `--set` override (at most max_overrides; the rest are ignored), passed to
// parse_scene(toml, overrides, "<fuzz>") — which is what the CLI does with a scene file and its
// --set flags. An input with a NUL is also parsed whole, as a TOML document with no overrides
// (a scene file may hold NUL bytes; argv strings cannot).
//
// Verdicts: a SceneError is a refusal (expected). A Scene returned is accepted only if it
// satisfies every invariant validate() promises (checked here independently of validate(),
// and validate() must accept it again), its derived groups (a, h, μ, β, V0, φ0) are finite,
// and it survives a round trip: printed back as TOML at full precision and parsed again, it
// gives the same scene. Any other exception, or a scene failing those checks, is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/scene.hpp"

namespace stringimpact::fuzz {

inline constexpr std::size_t max_overrides = 16;

struct SceneInput {
  std::string toml;
  std::vector<std::string> overrides;
};

// Splits the fuzz bytes as described above.
SceneInput split_input(const std::uint8_t* data, std::size_t size);

// "" when `sc` satisfies the invariants of a validated scene; otherwise what is wrong.
std::string invariant_violation(const Scene& sc);

// The scene as a TOML document (components form, numbers printed round-trip exact).
std::string scene_to_toml(const Scene& sc);

enum class Outcome { Accepted, Refused, Finding };

struct Verdict {
  Outcome outcome = Outcome::Refused;
  std::string detail;  // the finding, or the SceneError's message, or "" when accepted
};

// One parse, judged.
Verdict check_scene(const std::string& toml, const std::vector<std::string>& overrides);

// What the fuzz target runs on its bytes: the split parse, and the whole-document parse when
// the input holds a NUL. The first finding wins; otherwise the split parse's verdict.
Verdict check_input(const std::uint8_t* data, std::size_t size);

}  // namespace stringimpact::fuzz
