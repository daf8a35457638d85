// app/tests/validate_test.cpp — `stringimpact validate`'s verdicts and exit codes with a solver
// that lies: "liar" returns analytic's answers moved by 1e-4 (relative) and claims 1e-9. Its
// exact-solution rows must fail, validate_verb must exit 3 and name them on stderr; run on the
// honest analytic alone it exits 0.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "app/registry.hpp"
#include "app/validate.hpp"

namespace si = stringimpact;
namespace conf = stringimpact::conformance;

namespace {

void register_liar() {
  if (si::find_solver("liar")) return;
  const si::SolverEntry* analytic = si::find_solver("analytic");
  ASSERT_NE(analytic, nullptr);
  si::SolverEntry e = *analytic;
  e.name = e.traits.name = "liar";
  e.summary = e.traits.summary = "analytic's answers moved by 1e-4, claiming 1e-9 (a test)";
  e.traits.exact = false;
  e.traits.known_failures.clear();
  e.traits.skips.clear();
  const auto inner = analytic->solve;
  e.solve = [inner](const si::Scene& s, const si::SolverOptions& o) {
    si::Outcome out = inner(s, o);
    out.contact.duration *= 1 + 1e-4;
    out.accuracy.error_estimate = 1e-9;
    return out;
  };
  si::register_solver(std::move(e));
}

}  // namespace

// First: once the liar is registered, the honest solvers' cross-checks meet it too (ctest
// runs each test in its own process; run directly, the order of the file holds).
TEST(Validate, HonestSolverExitsZero) {
  si::ValidateArgs a;
  a.solvers = {"analytic"};
  a.quick = true;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int rc = si::validate_verb(a);
  testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 0) << err;
}

TEST(Validate, UnknownSolverIsBadInput) {
  si::ValidateArgs a;
  a.solvers = {"analytic", "nosuch"};
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int rc = si::validate_verb(a);
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 2);
  EXPECT_TRUE(out.empty());
  EXPECT_NE(err.find("unknown solver 'nosuch'"), std::string::npos) << err;
}

TEST(Validate, ALyingSolverFailsItsExactRows) {
  register_liar();
  const si::SolverEntry* liar = si::find_solver("liar");
  ASSERT_NE(liar, nullptr);
  const std::vector<conf::CaseResult> rows = si::run_validation({liar}, /*quick=*/true);
  const std::vector<conf::CaseResult> failed = si::failing_rows(rows);
  bool central_t = false;
  for (const conf::CaseResult& r : failed) {
    EXPECT_EQ(r.verdict, "fail");
    if (r.case_name == "central-infinite" && r.quantity == "t*") {
      central_t = true;
      EXPECT_NEAR(r.error, 1e-4, 1e-6);
      EXPECT_GT(r.error, r.estimate);
    }
  }
  EXPECT_TRUE(central_t) << si::validation_table(rows);
}

TEST(Validate, VerbExitsThreeNamingTheFailingRows) {
  register_liar();
  si::ValidateArgs a;
  a.solvers = {"liar"};
  a.quick = true;
  a.json = true;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const int rc = si::validate_verb(a);
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 3);
  EXPECT_NE(err.find("stringimpact: validate: FAIL central-infinite liar t*: error "),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("rows failed (listed above)"), std::string::npos) << err;
  const nlohmann::json list = nlohmann::json::parse(out);  // the rows are printed all the same
  ASSERT_TRUE(list.is_array());
  EXPECT_FALSE(list.empty());
}
