// fuzz/tests/regression_test.cpp — every saved fuzz input replayed through the fuzz harness
// (fuzz/harness.cpp, the same code the libFuzzer target runs): fuzz/regressions/ (inputs that
// once failed), the seed corpus fuzz/corpus/ and scenes/*.toml. Each must be refused with a
// SceneError or give a valid scene; a crash or a sanitizer report fails the test too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/harness.hpp"

namespace fs = std::filesystem;
namespace fz = stringimpact::fuzz;

namespace {

const fs::path root = STRINGIMPACT_SOURCE_DIR;

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename().string().front() != '.') out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fz::Verdict replay(const std::string& bytes) {
  return fz::check_input(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

// Replays every file of `dir`; returns how many were accepted and refused.
std::pair<int, int> replay_dir(const fs::path& dir) {
  int accepted = 0, refused = 0;
  for (const fs::path& f : files_in(dir)) {
    const fz::Verdict v = replay(bytes_of(f));
    EXPECT_NE(v.outcome, fz::Outcome::Finding) << f << ": " << v.detail;
    (v.outcome == fz::Outcome::Accepted ? accepted : refused)++;
  }
  return {accepted, refused};
}

}  // namespace

TEST(FuzzHarness, SplitsOnNul) {
  using namespace std::string_literals;
  const std::string bytes = "[run]\nt_max = 1\n\0run.t_max=2\0\0impactor.mass=3"s;
  const fz::SceneInput in =
      fz::split_input(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  EXPECT_EQ(in.toml, "[run]\nt_max = 1\n");
  EXPECT_EQ(in.overrides, (std::vector<std::string>{"run.t_max=2", "", "impactor.mass=3"}));
  const std::string many(100, '\0');
  EXPECT_EQ(fz::split_input(reinterpret_cast<const std::uint8_t*>(many.data()), many.size())
                .overrides.size(),
            fz::max_overrides);
}

TEST(FuzzHarness, JudgesScenes) {
  const std::string def = stringimpact::default_scene_toml();
  EXPECT_EQ(fz::check_scene(def, {}).outcome, fz::Outcome::Accepted);
  EXPECT_EQ(fz::check_scene(def, {"impactor.mass=3", "output.snapshot_times=[1,2]"}).outcome,
            fz::Outcome::Accepted);
  EXPECT_EQ(fz::check_scene(def, {"impactor.mass=-1"}).outcome, fz::Outcome::Refused);
  EXPECT_EQ(fz::check_scene("[string", {}).outcome, fz::Outcome::Refused);
  // The invariant checker itself: a hand-built scene that validate() would refuse.
  stringimpact::Scene sc = stringimpact::default_scene();
  EXPECT_EQ(fz::invariant_violation(sc), "");
  sc.string.tension = INFINITY;
  EXPECT_NE(fz::invariant_violation(sc), "");
  sc = stringimpact::default_scene();
  sc.output.snapshot_times.assign(101, 1.0);
  EXPECT_NE(fz::invariant_violation(sc), "");
  // The round trip prints what parses back to the same scene.
  sc = stringimpact::default_scene();
  sc.string.left_end = -1e-300;
  sc.output.snapshot_times = {0.1, 5e-324, 1e17};
  EXPECT_EQ(fz::check_scene(fz::scene_to_toml(sc), {}).outcome, fz::Outcome::Accepted)
      << fz::scene_to_toml(sc);
}

TEST(FuzzRegressions, EverySavedFindingBehaves) {
  const auto [accepted, refused] = replay_dir(root / "fuzz" / "regressions");
  std::cout << "fuzz/regressions: " << accepted << " accepted, " << refused << " refused\n";
}

TEST(FuzzRegressions, SeedCorpusBehaves) {
  const auto [accepted, refused] = replay_dir(root / "fuzz" / "corpus");
  std::cout << "fuzz/corpus: " << accepted << " accepted, " << refused << " refused\n";
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, 0);
}

TEST(FuzzRegressions, ExampleScenesAreAccepted) {
  for (const fs::path& f : files_in(root / "scenes")) {
    const fz::Verdict v = replay(bytes_of(f));
    EXPECT_EQ(v.outcome, fz::Outcome::Accepted) << f << ": " << v.detail;
  }
}
