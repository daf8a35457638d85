// spectral/tests/moving_test.cpp — moving loads (spectral.hpp, MOVING LOADS): the massless
// force against the exact deflection, the guided unweighted mass against the central impact at
// beta*gamma (the Laplace oracle), the weighted mass (held, lifting off) against analytic.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "spectral/spectral.hpp"
#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_load.hpp"

namespace si = stringimpact;
using namespace si::spectral;

namespace {

si::Scene moving(double beta, double v, double P, double V0, bool hold, double t_max) {
  si::Scene s = si::canonical_scene(beta, 0, t_max);
  s.impactor.path = si::PathKind::Prescribed;
  s.impactor.tangential_speed = v;
  s.impactor.normal_speed = V0;
  s.impactor.force = P;
  s.contact.hold = hold;
  return s;
}

si::Scene massless(double h, double v, double P, double t_max) {
  si::Scene s = moving(1, v, P, 0, false, t_max);
  s.impactor.mass = 0;
  s.string.support_stiffness = h * h;
  return s;
}

si::SolverOptions at_tol(double tol) {
  si::SolverOptions o;
  o.tol = tol;
  return o;
}

}  // namespace

TEST(SpectralMoving, MasslessForceMatchesExact) {
  for (double h : {0.1, 1.0, 10.0})
    for (double v : {0.2, 0.5, 0.9}) {
      const double t_max = 20 / h;
      const si::Scene s = massless(h, v, 1, t_max);
      ASSERT_TRUE(SpectralSolver{}.supports(s).ok) << SpectralSolver{}.supports(s).reason;
      const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-8));
      si::validation::MovingForce m;
      m.support = h * h;
      m.speed = v;
      const double exact = si::validation::moving_force_deflection(m, t_max);
      // Relative to the driver's scale: P/(2 rho a) times the time unit 1/h.
      const double err = std::abs(o.contact.deflection - exact) / (0.5 / h);
      std::printf("h %g v %g: u0 %.12g exact %.12g err %.2e est %.2e modes %lld\n", h, v,
                  o.contact.deflection, exact, err, o.accuracy.error_estimate,
                  o.cost.resolution);
      const double g = std::sqrt(1 - v * v);
      const double vexact = -0.5 * std::cyl_bessel_j(0.0, h * g * t_max);  // −P J0(hγt)/(2ρa)
      const double verr = std::abs(o.contact.normal_velocity - vexact) / 0.5;
      std::printf("    u0' %.12g exact %.12g err %.2e\n", o.contact.normal_velocity, vexact, verr);
      EXPECT_LE(std::max(err, verr), std::max(o.accuracy.error_estimate, 1e-13));
      EXPECT_LE(std::max(err, verr), 1e-8);
      EXPECT_FALSE(o.contact.ended);
      EXPECT_EQ(o.contact.end_reason, "t_max");
      ASSERT_TRUE(o.contact.max_deflection && o.contact.steady_state_deflection);
      EXPECT_LE(*o.contact.max_deflection, o.contact.deflection + 1e-12);
      EXPECT_DOUBLE_EQ(*o.contact.max_force, 1.0);
    }
}

TEST(SpectralMoving, MasslessForceWithoutSupportIsLinear) {
  si::Scene s = massless(1, 0.5, 2, 10);
  s.string.support_stiffness = 0;
  const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
  EXPECT_NEAR(o.contact.deflection, -10.0, 1e-9);
  EXPECT_NEAR(o.contact.normal_velocity, -1.0, 1e-9);
}

TEST(SpectralMoving, MasslessForceOrderInModes) {
  const si::Scene s = massless(1, 0.5, 1, 20);
  si::validation::MovingForce m;
  m.support = 1;
  m.speed = 0.5;
  const double exact = si::validation::moving_force_deflection(m, 20);
  double prev = 0;
  for (int M : {512, 1024, 2048, 4096}) {
    si::SolverOptions o;
    o.resolution = M;
    const double err = std::abs(SpectralSolver{}.solve(s, o).contact.deflection - exact);
    if (prev > 0) std::printf("M %d: err %.3e order %.2f\n", M, err, std::log2(prev / err));
    prev = err;
  }
  EXPECT_LT(prev, 1e-6);
}

// The guided unweighted mass lifting off is the central impact at beta*gamma.
TEST(SpectralMoving, UnweightedMassIsCentralImpactAtBetaGamma) {
  for (double beta : {0.1, 1.0, 10.0})
    for (double v : {0.2, 0.5, 0.9}) {
      const si::Scene s = moving(beta, v, 0, 1, false, 1000);
      const si::Support sup = SpectralSolver{}.supports(s);
      ASSERT_TRUE(sup.ok) << sup.reason;
      const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
      const double g = std::sqrt(1 - v * v);
      const auto ref = si::validation::central_impact_end(beta * g);
      const double et = std::abs(o.contact.duration - ref.tau_star) / ref.tau_star;
      const double ev = std::abs(o.contact.normal_velocity - ref.w_dot);
      std::printf("beta %g v %g: t* %.10g ref %.10g (%.1e)  u0' %.10g ref %.10g (%.1e) est %.1e\n",
                  beta, v, o.contact.duration, ref.tau_star, et, o.contact.normal_velocity,
                  ref.w_dot, ev, o.accuracy.error_estimate);
      EXPECT_TRUE(o.contact.ended);
      EXPECT_LE(std::max(et, ev), 3 * o.accuracy.error_estimate + 1e-9);
      EXPECT_LE(std::max(et, ev), 2e-6);
      EXPECT_NEAR(o.contact.slide, v * o.contact.duration, 1e-12);
    }
}

// The weighted mass against analytic (its exact reduction of the moving mass).
TEST(SpectralMoving, WeightedMassMatchesAnalytic) {
  for (bool hold : {true, false})
    for (double beta : {0.1, 1.0, 10.0})
      for (double v : {0.2, 0.5, 0.9}) {
        const si::Scene s = moving(beta, v, 1, hold ? 0 : 1, hold, 20);
        const si::Support sup = SpectralSolver{}.supports(s);
        ASSERT_TRUE(sup.ok) << sup.reason;
        const si::validation::AnalyticSolver an;
        if (!an.supports(s).ok) {
          std::printf("analytic refuses beta %g v %g hold %d: %s\n", beta, v, hold,
                      an.supports(s).reason.c_str());
          continue;
        }
        const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
        const si::Outcome r = an.solve(s, at_tol(1e-10));
        const double V = s.speed_scale();
        const double et = std::abs(o.contact.duration - r.contact.duration) /
                          std::max(r.contact.duration, 1e-3);
        const double ev = std::abs(o.contact.normal_velocity - r.contact.normal_velocity) / V;
        const double eu = std::abs(o.contact.deflection - r.contact.deflection) /
                          (V * std::max(r.contact.duration, 1e-3));
        const double e = std::max({et, ev, eu});
        std::printf("hold %d beta %g v %g: t %.10g u0 %.10g u0' %.10g  err %.1e est %.1e "
                    "max F %.6g min F %.6g max u %.6g (analytic %.6g %.6g %.6g)\n",
                    hold, beta, v, o.contact.duration, o.contact.deflection,
                    o.contact.normal_velocity, e, o.accuracy.error_estimate,
                    o.contact.max_force.value_or(-1), o.contact.min_force.value_or(-1),
                    o.contact.max_deflection.value_or(-1), r.contact.max_force.value_or(-1),
                    r.contact.min_force.value_or(-1), r.contact.max_deflection.value_or(-1));
        EXPECT_EQ(o.contact.ended, r.contact.ended);
        EXPECT_LE(e, 3 * o.accuracy.error_estimate + 1e-9);
        EXPECT_LE(e, 1e-5);
        ASSERT_TRUE(o.contact.max_force && o.contact.min_force && o.contact.max_deflection);
        if (r.contact.max_deflection) {
          EXPECT_NEAR(*o.contact.max_deflection, *r.contact.max_deflection,
                      1e-4 * std::abs(*r.contact.max_deflection));
        }
      }
}

TEST(SpectralMoving, RefusesWhatItDoesNotSolve) {
  si::Scene s = moving(1, 0.5, 1, 0, true, 20);
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = 10;
  s.contact.exponent = 1;
  EXPECT_FALSE(SpectralSolver{}.supports(s).ok);
  si::Scene b = moving(1, 0.5, 1, 0, true, 20);
  b.string.left_end = -5.0;
  b.string.right_end = 5.0;
  EXPECT_FALSE(SpectralSolver{}.supports(b).ok);
  si::Scene f = moving(1, 1.5, 1, 0, true, 20);
  EXPECT_FALSE(SpectralSolver{}.supports(f).ok);
}

// The moving oscillator (the held linear spring) against integral's convolution (exact to
// 1e-13 there): spectral at --tol 1e-6.
TEST(SpectralMoving, HeldOscillatorMatchesIntegral) {
  for (double v : {0.0, 0.5, 0.9}) {
    si::Scene s = moving(1, v, 1, 1, true, 20);
    s.contact.law = si::ContactLaw::Hertz;
    s.contact.stiffness = 10;
    s.contact.exponent = 1;
    const si::Support sup = SpectralSolver{}.supports(s);
    ASSERT_TRUE(sup.ok) << sup.reason;
    const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
    // integral at --tol 1e-10 (recorded from the CLI): u0, u0' at t_max = 20.
    const double ref_u[3] = {-1.486511322, -1.233547239, -2.05644893};
    const double ref_v[3] = {0.3405972146, -0.5903966862, -0.2192024895};
    const int i = v == 0 ? 0 : (v == 0.5 ? 1 : 2);
    const double e = std::max(std::abs(o.contact.deflection - ref_u[i]) / 20,
                              std::abs(o.contact.normal_velocity - ref_v[i]));
    std::printf("oscillator v %g: u0 %.10g u0' %.10g err %.1e est %.1e\n", v, o.contact.deflection,
                o.contact.normal_velocity, e, o.accuracy.error_estimate);
    EXPECT_FALSE(o.contact.ended);
    EXPECT_LE(e, 3 * o.accuracy.error_estimate + 1e-9);
    ASSERT_TRUE(o.contact.max_compression.has_value());
  }
}

// Issue 28's stiff support: β = 10 (k = 100, ρ = T = 1, m = 2), the held mass with its weight
// (P = 1, V0 = 0.5) and the held linear spring K = 10 on it, at v/a = 0.2, 0.5, 0.9 over t_max = 20,
// --tol 1e-6: the start reference (spectral.hpp, MOVING LOADS) must meet the tolerance, and the
// error against the reference (the mass: analytic, the central impact at βγ; the oscillator:
// moc --tol 1e-10, recorded from the CLI with its estimate) must be within the estimate.
TEST(SpectralMoving, StiffSupportHeldLoadsMeetTolerance) {
  const double ref_u[3] = {0.1428441188274, -0.03357231886583, 0.136445368145};
  const double ref_v[3] = {0.1945017339115, 0.5250767777334, 0.2413544969153};
  const double ref_est = 1.6e-9;  // moc's own estimate there
  const double vs[3] = {0.2, 0.5, 0.9};
  for (int spring = 0; spring < 2; ++spring)
    for (int i = 0; i < 3; ++i) {
      si::Scene s = moving(10, vs[i], 1, 0.5, true, 20);
      if (spring) {
        s.contact.law = si::ContactLaw::Hertz;
        s.contact.stiffness = 10;
        s.contact.exponent = 1;
      }
      const si::Support sup = SpectralSolver{}.supports(s);
      ASSERT_TRUE(sup.ok) << sup.reason;
      const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
      double u = ref_u[i], ud = ref_v[i], re = ref_est;
      if (!spring) {
        const si::validation::AnalyticSolver an;
        ASSERT_TRUE(an.supports(s).ok) << an.supports(s).reason;
        const si::Outcome r = an.solve(s, at_tol(1e-10));
        u = r.contact.deflection;
        ud = r.contact.normal_velocity;
        re = 1e-12;
      }
      const double V = s.speed_scale(), tu = s.time_unit();
      const double e = std::max(std::abs(o.contact.deflection - u) / (V * tu),
                                std::abs(o.contact.normal_velocity - ud) / V);
      std::printf("%s beta 10 v %g: u0 %.12g (ref %.12g) u0' %.12g (ref %.12g) err %.2e est "
                  "%.2e modes %lld levels %d\n",
                  spring ? "oscillator" : "mass", vs[i], o.contact.deflection, u,
                  o.contact.normal_velocity, ud, e, o.accuracy.error_estimate,
                  o.cost.resolution, o.cost.levels);
      EXPECT_FALSE(o.contact.ended);
      // (tolerance_met is the report's, settle_tolerance: the estimate against --tol.)
      if (o.accuracy.tolerance_met) {
        EXPECT_TRUE(*o.accuracy.tolerance_met);
      }
      EXPECT_LE(o.accuracy.error_estimate, 1e-6);
      EXPECT_LE(e, o.accuracy.error_estimate + re);
    }
}
