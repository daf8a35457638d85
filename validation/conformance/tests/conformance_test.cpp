// validation/tests/conformance_test.cpp — every registered solver × every conformance case
// (validation/conformance/conformance.hpp), read from the registry at start-up: a solver added to the
// registry joins with no edit here. A case that does not apply to a solver (its supports()
// says no to every scene, or its traits().skips lists it) is skipped with the reason, so
// ctest's output says which cases each solver skipped. Each instance prints its table.
// STRINGIMPACT_CONFORMANCE_QUICK=1 runs the quick variant (fewer scenes, --tol 1e-4).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <tuple>
#include <vector>

#include "app/registry.hpp"
#include "validation/conformance/conformance.hpp"

namespace si = stringimpact;
namespace conf = stringimpact::conformance;

namespace {

bool quick() {
  const char* q = std::getenv("STRINGIMPACT_CONFORMANCE_QUICK");
  return q && *q && std::string(q) != "0";
}

std::vector<std::string> solver_names() {
  std::vector<std::string> out;
  for (const si::SolverEntry& e : si::solver_registry()) out.push_back(e.name);
  return out;
}

using Param = std::tuple<std::string, std::string>;  // solver, case

std::string test_name(const ::testing::TestParamInfo<Param>& info) {
  std::string n = std::get<0>(info.param) + "_" + std::get<1>(info.param);
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

class Conformance : public ::testing::TestWithParam<Param> {};

}  // namespace

TEST_P(Conformance, Case) {
  const auto& [solver, name] = GetParam();
  const si::SolverEntry* e = si::find_solver(solver);
  ASSERT_NE(e, nullptr) << solver;
  const std::vector<conf::CaseResult> rows = conf::run_case(*e, name, quick());
  std::printf("%s", conf::format_table(rows).c_str());
  const std::string verdict = conf::case_verdict(rows);
  if (verdict == "skip") {
    std::string why;
    for (const conf::CaseResult& r : rows) why += "\n  " + r.detail;
    GTEST_SKIP() << solver << " skips " << name << ":" << why;
  }
  for (const conf::CaseResult& r : rows)
    if (r.verdict == "known-failure")
      std::printf("KNOWN FAILURE %s %s (%s): error %.3g > estimate %.3g: %s\n", solver.c_str(),
                  name.c_str(), r.quantity.c_str(), r.error, r.estimate, r.detail.c_str());
  for (const conf::CaseResult& r : rows)
    if (r.verdict == "fail")
      ADD_FAILURE() << solver << " fails " << name << " (" << r.quantity << "): value " << r.value
                    << ", reference " << r.reference << ", error " << r.error << ", estimate "
                    << r.estimate << ": " << r.detail;
}

INSTANTIATE_TEST_SUITE_P(Solvers, Conformance,
                         ::testing::Combine(::testing::ValuesIn(solver_names()),
                                            ::testing::ValuesIn(conf::case_names())),
                         test_name);
