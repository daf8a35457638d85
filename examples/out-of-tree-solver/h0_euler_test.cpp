// h0_euler_test.cpp — the example's tests: the conformance suite passes on h0-euler (no case
// "fail"), h0-euler agrees with the built-in `analytic` solver within the two estimates, and
// the `sweep` verb's library function runs it like any built-in solver.
#include <gtest/gtest.h>

#include <cmath>

#include "app/sweep.hpp"
#include "example_checks.hpp"

using namespace stringimpact;

TEST(H0Euler, IsRegisteredWithItsTraits) {
  const SolverEntry& e = h0euler::registered();
  EXPECT_EQ(find_solver("h0-euler"), &e);
  ASSERT_TRUE(e.traits.order.has_value());
  EXPECT_EQ(*e.traits.order, 2);
  EXPECT_EQ(e.traits.error_exponents, (std::vector<double>{2, 3, 4}));
  EXPECT_TRUE(e.supports(h0euler::h0_default_scene()));
  EXPECT_FALSE(e.supports(default_scene()));  // k = 1: refused, with a reason
  EXPECT_NE(e.supports(default_scene()).reason.find("support stiffness"), std::string::npos);
}

TEST(H0Euler, PassesTheConformanceSuite) {
  const auto rows = conformance::run_all(conformance::as_solver(h0euler::registered()),
                                         conformance::solvers_from(solver_registry()),
                                         /*quick=*/true);
  const auto verdicts = h0euler::case_verdicts(rows);
  EXPECT_EQ(verdicts.size(), conformance::case_names().size());
  for (const auto& [name, verdict] : verdicts) EXPECT_NE(verdict, "fail") << name;
  // What it can do it must pass, not skip: the h = 0 state, its order, honest supports.
  EXPECT_EQ(verdicts.at("h0-exact"), "pass");
  EXPECT_EQ(verdicts.at("order"), "pass");
  EXPECT_EQ(verdicts.at("supports-honest"), "pass");
  if (HasFailure()) std::fputs(conformance::format_table(rows).c_str(), stderr);
}

TEST(H0Euler, AgreesWithAnalyticWithinTheEstimates) {
  const double tol = 1e-8;
  const h0euler::Agreement a = h0euler::agree_with_analytic(h0euler::h0_default_scene(), tol);
  EXPECT_FALSE(a.mine.contact.ended);
  EXPECT_FALSE(a.exact.contact.ended);
  EXPECT_LE(a.mine.accuracy.error_estimate, tol);
  EXPECT_LE(a.difference, a.bound) << "h0-euler " << a.mine.accuracy.error_estimate
                                   << " + analytic " << a.exact.accuracy.error_estimate;
  EXPECT_LT(a.mine.diagnostics.energy_drift, 1e-6);
  EXPECT_LT(a.mine.diagnostics.wave_momentum_drift, 1e-6);
}

TEST(H0Euler, RefusesBeforeWorking) {
  Scene s = h0euler::h0_default_scene();
  s.run.t_max = 1e9;  // 4e9 steps at the first level, over the 1e8 limit
  SolverOptions opt;
  try {
    h0euler::registered().solve(s, opt);
    FAIL() << "expected a refusal";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("refused before starting"), std::string::npos) << e.what();
  }
}

// The verbs' library functions take any registered solver: `sweep` (run_sweep) over the
// impact angle with h0-euler, every row against analytic's within the two estimates.
TEST(H0Euler, SweepsThroughTheLibrary) {
  SolverOptions opt;
  opt.tol = 1e-7;
  const auto through = [&](const SolverEntry& e) {
    return [&e, &opt](const Scene& s) { return e.solve(s, opt); };
  };
  SweepOptions so;
  so.points = 5;
  const Scene base = h0euler::h0_default_scene();
  const SweepResult mine =
      run_sweep(base, "impactor.angle_deg", 10, 70, through(h0euler::registered()), so);
  const SweepResult exact =
      run_sweep(base, "impactor.angle_deg", 10, 70, through(*find_solver("analytic")), so);
  ASSERT_EQ(mine.rows.size(), 5u);
  ASSERT_EQ(exact.rows.size(), mine.rows.size());
  for (std::size_t i = 0; i < mine.rows.size(); ++i) {
    const Outcome& a = mine.rows[i].outcome;
    const Outcome& b = exact.rows[i].outcome;
    EXPECT_EQ(mine.rows[i].value, exact.rows[i].value);
    const double V0 = mine.rows[i].speed;
    EXPECT_LE(std::abs(a.contact.tangential_velocity - b.contact.tangential_velocity) / V0,
              a.accuracy.error_estimate + b.accuracy.error_estimate + 1e-12)
        << "angle " << mine.rows[i].value;
  }
  EXPECT_TRUE(mine.jumps.empty());  // h = 0: the contact never ends, nothing jumps
}
