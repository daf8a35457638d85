// Graded steps (moc.hpp, "GRADED STEPS"): the map itself, the order of the scheme on it,
// and long contacts on a soft support against the Laplace oracle at every tolerance; and
// the refined map (moc.hpp, "REFINED STEPS"): its inverse and the scheme's order on it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "characteristics/moc.hpp"
#include "convolution/integral.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
using si::characteristics::moc_run;
using si::characteristics::MocSolver;
using si::characteristics::Refinement;
using si::characteristics::StepMap;

namespace {

StepMap graded(double dt, double L, double W) {
  StepMap m;
  m.dt = dt;
  m.growth_length = L;
  m.max_ratio = W;
  return m;
}

}  // namespace

// The map's inverse, its local step and its two regimes: dt/dσ = yW/(y + W), y = 1 + t/L.
TEST(StepMap, InverseStepAndLimits) {
  for (double W : {10.0, 1e3, 1e6, static_cast<double>(INFINITY)}) {
    const StepMap m = graded(1.0 / 64, 4.0, W);
    double prev = 0;
    for (double k : {1.0, 10.0, 1e3, 1e5, 1e7}) {
      if (!std::isfinite(W) && k > 1e5) break;  // geometric: e^(k Δσ/L) overflows
      const double t = m.time(k);
      ASSERT_GT(t, prev) << "W " << W << " k " << k;
      prev = t;
      EXPECT_NEAR(m.index(t), k, 1e-10 * k) << "W " << W;
      // The local step is the derivative of the map (central difference, O(h²)).
      const double fd = (m.time(k + 0.5) - m.time(k - 0.5));
      EXPECT_NEAR(m.step_at(t), fd, 1e-5 * fd) << "W " << W << " k " << k;
    }
    // The step starts at dt W/(1 + W) (the midpoint rule gives the first one); far out it
    // is dt W (W finite) or grows like t.
    EXPECT_DOUBLE_EQ(m.step_at(0), std::isfinite(W) ? m.dt * W / (1 + W) : m.dt);
    EXPECT_NEAR(m.time(1), m.step_at(0.5 * m.time(1)), 1e-5 * m.dt);
    if (std::isfinite(W)) {
      EXPECT_NEAR(m.step_at(1e12 * W), m.dt * W, 1e-6 * m.dt * W);
    }
  }
  StepMap u;
  u.dt = 0.125;
  EXPECT_EQ(u.time(12), 1.5);  // uniform: exactly k Δσ
  EXPECT_EQ(u.index(1.5), 12);
}

// The refined map: σ(t) increasing, time() its inverse at every node, step_at() its
// derivative, and 1/R of the step inside a stretch. The nodes around k = 2523 of this map
// (Δσ = 1/2048, the stretch a solve placed for φ0 = 80°) once made plain Newton alternate
// between the two sides of the stretch's edge and return t = 1.23 for σ = 1.23 (index 63415).
TEST(StepMap, RefinedInverseStepAndPlateau) {
  StepMap m;
  m.dt = 1.0 / 2048;
  m.refine = {Refinement{0.7375, 1.2471479961041847, 0.1, 64}};
  double prev = 0;
  long long k = 1;
  for (; k < 200000; ++k) {
    const double t = m.time(static_cast<double>(k));
    ASSERT_GT(t, prev) << "k " << k;
    ASSERT_NEAR(m.index(t), static_cast<double>(k), 1e-9 * static_cast<double>(k)) << "k " << k;
    prev = t;
    if (t > 2) break;
  }
  // Inside the stretch the step is Δσ/R (to erfc of the distance to the edges over s),
  // outside Δσ; between, the derivative of the map.
  EXPECT_NEAR(m.step_at(1.0), m.dt / 64, 1e-3 * m.dt / 64);  // 2.5 edge widths from t2
  EXPECT_NEAR(m.step_at(0.1), m.dt, 1e-9 * m.dt);
  EXPECT_NEAR(m.step_at(2.0), m.dt, 1e-9 * m.dt);
  for (double t : {0.7, 0.7375, 0.8, 1.2, 1.25, 1.3}) {
    const double kk = m.index(t);
    const double fd = m.time(kk + 0.5) - m.time(kk - 0.5);
    EXPECT_NEAR(m.step_at(t), fd, 1e-5 * fd) << "t " << t;
  }
  // σ(2) = 2 + 63 × (t2 − t1): the stretch adds R − 1 steps per step it covers.
  EXPECT_NEAR(m.index(2.0) * m.dt, 2 + 63 * (1.2471479961041847 - 0.7375), 1e-9);
  std::printf("refined map: %lld nodes up to t = 2 (uniform: 4096)\n", k);
}

// Second order on a refined map, as on the uniform one: raw runs of central impact at
// β = 1 on Δσ = μ/16, μ/32, μ/64 with the steps 8× finer over [0.5, 1.5] μ (edges 0.2 μ),
// against the Laplace oracle.
TEST(MocRefinedOrder, SecondOrderInTheStepOfTheMap) {
  const si::Scene s = si::canonical_scene(1.0, 0, 100);
  const auto ref = si::validation::central_impact_end(1.0);
  double e[3];
  for (int k = 0; k < 3; ++k) {
    StepMap m;
    m.dt = 1.0 / (16 << k);
    m.refine = {Refinement{0.5, 1.5, 0.2, 8}};
    const auto r = moc_run(s, m);
    ASSERT_TRUE(r.ended);
    e[k] = std::abs(r.end.t - ref.tau_star);
  }
  const double p1 = std::log2(e[0] / e[1]), p2 = std::log2(e[1] / e[2]);
  std::printf("refined, beta 1: tau* errors %.3e %.3e %.3e, orders %.2f %.2f\n", e[0], e[1],
              e[2], p1, p2);
  EXPECT_GT(p1, 1.8);
  EXPECT_GT(p2, 1.8);
  EXPECT_LT(p2, 2.5);
}

// Second order on the graded grid, as on the uniform one: raw runs at Δσ, Δσ/2, Δσ/4
// (central impact at β = 1e-3, τ* ≈ 1843.5 μ, the steps growing 250-fold), against the
// oracle.
TEST(MocGradedOrder, SecondOrderInTheStepOfTheMap) {
  const double beta = 1e-3;
  const si::Scene s = si::canonical_scene(beta, 0, 1e6);
  const auto ref = si::validation::central_impact_end(beta);
  double e[3];
  long long cells = 0;
  for (int k = 0; k < 3; ++k) {
    const auto r = moc_run(s, graded(1.0 / (16 << k), 4.0, 1 / beta));
    ASSERT_TRUE(r.ended);
    e[k] = std::abs(r.end.t - ref.tau_star);
    cells = r.cells;
  }
  const double p1 = std::log2(e[0] / e[1]), p2 = std::log2(e[1] / e[2]);
  std::printf("graded, beta 1e-3: tau* errors %.3e %.3e %.3e, orders %.2f %.2f, %lld cells\n",
              e[0], e[1], e[2], p1, p2, cells);
  EXPECT_GT(p1, 1.8);
  EXPECT_GT(p2, 1.8);
  // The finest run (64 steps per μ at the start) needs ~1700 steps, not 1843 × 64.
  EXPECT_LT(cells, 5e6);
}

// Long contacts: central impact at β = 1e-3 … 1e-5 (τ* from 1843 to 184121 μ). At every
// tolerance from 1e-4 to 1e-10 the measured error is within the claimed estimate, and the
// tolerance is met down to 1e-7 with the work of a short contact.
class MocLongContact : public ::testing::TestWithParam<double> {};

TEST_P(MocLongContact, HonestAtEveryToleranceAgainstTheOracle) {
  const double beta = GetParam();
  const si::Scene s = si::canonical_scene(beta, 0, 1e6);
  const auto ref = si::validation::central_impact_end(beta);
  for (double tol : {1e-4, 1e-6, 1e-7, 1e-8, 1e-10}) {
    si::SolverOptions o;
    o.tol = tol;
    const auto out = MocSolver{}.solve(s, o);
    ASSERT_TRUE(out.contact.ended);
    const double err = std::max(std::abs(out.contact.duration - ref.tau_star) / ref.tau_star,
                                std::abs(out.contact.normal_velocity - ref.w_dot));
    std::printf("beta %.0e tol %.0e: tau* %.10f (oracle %.10f), error %.2e, estimate %.2e, "
                "work %lld, %.3f s\n",
                beta, tol, out.contact.duration, ref.tau_star, err, out.accuracy.error_estimate,
                out.cost.work, out.cost.wall_seconds);
    EXPECT_LE(err, out.accuracy.error_estimate) << "tol " << tol;
    if (tol >= 1e-7) {
      EXPECT_LE(out.accuracy.error_estimate, tol) << "tol " << tol;
    }
    if (tol >= 1e-6) {
      EXPECT_LT(out.cost.work, 1e8) << "tol " << tol;
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Betas, MocLongContact, ::testing::Values(1e-3, 1e-4, 1e-5));

// Skew long contact (β = 0.01, 45°: τ* ≈ 212 μ, the steps growing 25-fold): moc on graded
// steps against the independent convolution integral, within the two estimates.
TEST(MocGradedSkew, AgreesWithTheIntegralSolverAtBeta001) {
  const si::Scene s = si::canonical_scene(0.01, 45, 1e6);
  si::SolverOptions om, oi;
  om.tol = 1e-8;
  oi.tol = 1e-6;  // its estimate is ~1e-8 already (2 s)
  const auto m = MocSolver{}.solve(s, om);
  const auto i = si::convolution::IntegralSolver{}.solve(s, oi);
  ASSERT_TRUE(m.contact.ended);
  ASSERT_TRUE(i.contact.ended);
  const double d = std::max({std::abs(m.contact.duration - i.contact.duration) / i.contact.duration,
                             std::abs(m.contact.normal_velocity - i.contact.normal_velocity),
                             std::abs(m.contact.tangential_velocity - i.contact.tangential_velocity)});
  std::printf("skew beta 0.01: tau* moc %.10f integral %.10f, difference %.2e, estimates %.2e "
              "%.2e, moc work %lld\n",
              m.contact.duration, i.contact.duration, d, m.accuracy.error_estimate,
              i.accuracy.error_estimate, m.cost.work);
  EXPECT_LE(d, m.accuracy.error_estimate + i.accuracy.error_estimate);
  EXPECT_LE(m.accuracy.error_estimate, 1e-8);
  EXPECT_LT(m.cost.work, 1e8);
}

// The softest support moc resolves (moc.cpp kMinBeta = 1e-9): at β = 1e-9 (central) it still
// answers within its estimate against the oracle, and below it refuses with the reason, where
// it had answered wrongly with small estimates (β = 1e-11, 45°: τ*β = 81 against ~1.84,
// estimate 0.018; β = 1e-15, 45°: "not ended" with an estimate of 3e-8). β = 0 stays supported.
TEST(MocSoftestSupport, HonestAtTheLimitAndRefusedBelowIt) {
  const double beta = 1e-9;
  const si::Scene s = si::canonical_scene(beta, 0, 1e10);
  const auto ref = si::validation::central_impact_end(beta);
  si::SolverOptions o;
  o.tol = 1e-6;
  const auto out = MocSolver{}.solve(s, o);
  ASSERT_TRUE(out.contact.ended);
  const double err = std::abs(out.contact.duration - ref.tau_star) / ref.tau_star;
  std::printf("beta 1e-9: tau* %.10g (oracle %.10g), error %.2e, estimate %.2e\n",
              out.contact.duration, ref.tau_star, err, out.accuracy.error_estimate);
  EXPECT_LE(err, out.accuracy.error_estimate);
  for (double b : {9e-10, 1e-11, 1e-15}) {
    for (double angle : {0.0, 45.0}) {
      const auto sup = MocSolver{}.supports(si::canonical_scene(b, angle, 100));
      EXPECT_FALSE(sup) << b << " " << angle;
      EXPECT_NE(sup.reason.find("below the softest support moc resolves, 1e-09"),
                std::string::npos)
          << sup.reason;
    }
  }
  EXPECT_TRUE(MocSolver{}.supports(si::canonical_scene(0, 45, 100)));
}
