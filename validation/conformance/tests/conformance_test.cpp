// validation/conformance/tests/conformance_test.cpp — every registered solver × every conformance case
// (validation/conformance/conformance.hpp), read from the registry at start-up and passed to the
// suite: a solver added to the registry joins with no edit here. A case that does not apply to
// a solver (its supports() says no to every scene, or its traits().skips lists it) is skipped
// with the reason, so ctest's output says which cases each solver skipped. Each instance prints
// its table. STRINGIMPACT_CONFORMANCE_QUICK=1 runs the quick variant (fewer scenes, --tol 1e-4).
//
// The cross-check compares every solver with every other on the same scenes: it is one test
// (ConformanceCrossCheck.EverySolverAgainstTheOthers) that runs the case for each solver in turn in one
// process, so that the suite's cache solves each (solver, scene) once; ctest runs every test in
// its own process, and one test per solver solved every other solver again in each.
#include <gtest/gtest.h>

#include <cctype>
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

// The registry's solvers, as the suite takes them.
const std::vector<conf::ConformanceSolver>& solvers() {
  static const std::vector<conf::ConformanceSolver> all = conf::solvers_from(si::solver_registry());
  return all;
}
const conf::ConformanceSolver* find(const std::string& name) {
  for (const conf::ConformanceSolver& s : solvers())
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<std::string> solver_names() {
  std::vector<std::string> out;
  for (const conf::ConformanceSolver& e : solvers()) out.push_back(e.name);
  return out;
}

constexpr const char* kCross = "cross-check";

// Every case but the cross-check, which runs once for all solvers (below).
std::vector<std::string> per_solver_cases() {
  std::vector<std::string> out;
  for (const std::string& c : conf::case_names())
    if (c != kCross) out.push_back(c);
  return out;
}

// The known failures printed, the failing rows as test failures.
void report(const std::string& solver, const std::string& name,
            const std::vector<conf::CaseResult>& rows) {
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
  const conf::ConformanceSolver* e = find(solver);
  ASSERT_NE(e, nullptr) << solver;
  const std::vector<conf::CaseResult> rows = conf::run_case(*e, solvers(), name, quick());
  std::printf("%s", conf::format_table(rows).c_str());
  const std::string verdict = conf::case_verdict(rows);
  if (verdict == "skip") {
    std::string why;
    for (const conf::CaseResult& r : rows) why += "\n  " + r.detail;
    GTEST_SKIP() << solver << " skips " << name << ":" << why;
  }
  report(solver, name, rows);
}

INSTANTIATE_TEST_SUITE_P(Solvers, Conformance,
                         ::testing::Combine(::testing::ValuesIn(solver_names()),
                                            ::testing::ValuesIn(per_solver_cases())),
                         test_name);

// The cross-check case of every solver, in one process: each (solver, scene) solved once.
// A solver whose every row is a skip is said so; the test is skipped if every solver's is.
TEST(ConformanceCrossCheck, EverySolverAgainstTheOthers) {
  bool any = false;
  std::string skipped;
  for (const conf::ConformanceSolver& e : solvers()) {
    const std::vector<conf::CaseResult> rows = conf::run_case(e, solvers(), kCross, quick());
    std::printf("%s", conf::format_table(rows).c_str());
    if (conf::case_verdict(rows) == "skip") {
      skipped += "\n" + e.name + " skips " + kCross + ":";
      for (const conf::CaseResult& r : rows) skipped += "\n  " + r.detail;
      continue;
    }
    any = true;
    report(e.name, kCross, rows);
  }
  if (!skipped.empty()) std::printf("%s\n", skipped.c_str());
  if (!any) GTEST_SKIP() << "every solver skips " << kCross << ":" << skipped;
}
