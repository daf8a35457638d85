// validation/exact/tests/analytic_test.cpp — the exact references checked against
// themselves, against independent inversions, and against the physics they encode.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <vector>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "core/units.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
using namespace stringimpact::validation;

namespace {

constexpr double pi = std::numbers::pi;

// A scene built field by field (no parser): density ρ, tension T, support k, mass m.
si::Scene make_scene(double v1, double v2, double k = 0, double rho = 1, double T = 1,
                     double m = 2, double t_max = 100) {
  si::Scene s;
  s.string.density = rho;
  s.string.tension = T;
  s.string.support_stiffness = k;
  s.impactor.mass = m;
  s.impactor.normal_speed = v1;
  s.impactor.tangential_speed = v2;
  s.run.t_max = t_max;
  return s;
}
double wave_speed(const si::Scene& s) { return std::sqrt(s.string.tension / s.string.density); }
double mu_of(const si::Scene& s) {
  return s.impactor.mass / (2 * s.string.density * wave_speed(s));
}
// V0 = a at angle φ0 from the normal, as in seed 000's figures.
si::Scene angled_scene(double phi_deg, double rho = 1, double T = 1, double m = 2) {
  si::Scene s = make_scene(0, 0, 0, rho, T, m);
  const double a = wave_speed(s), phi = phi_deg * pi / 180;
  s.impactor.normal_speed = a * std::cos(phi);
  s.impactor.tangential_speed = a * std::sin(phi);
  return s;
}
// A central-impact scene with a given β: k = ρ h², h = β/μ.
si::Scene central_scene(double beta, double v1 = 1, double rho = 1, double T = 1, double m = 2,
                        double t_max = 1e4) {
  si::Scene s = make_scene(v1, 0, 0, rho, T, m, t_max);
  const double h = beta / mu_of(s);
  s.string.support_stiffness = rho * h * h;
  return s;
}

double omega_star(double beta) { return std::sqrt((std::sqrt(1 + 4 * beta * beta) - 1) / 2); }

template <class F>
double integrate(F f, double a, double b) {
  double err = 0;
  return boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, a, b, 12, 1e-13, &err);
}

}  // namespace

// ---- 1. h = 0 ------------------------------------------------------------------------

TEST(H0, OdeintTangentialVelocityMatchesImplicitClosedForm) {
  for (double phi : {30.0, 60.0}) {
    for (const si::Scene& s : {angled_scene(phi), angled_scene(phi, 2.0, 8.0, 3.0)}) {
      const double mu = mu_of(s), a = wave_speed(s);
      for (double t_mu : {0.05, 0.3, 1.0, 2.0, 5.0, 20.0}) {
        const double t = t_mu * mu;
        const si::PointState p = h0_state(s, t);
        const double w = h0_tangential_velocity(s, t);
        EXPECT_NEAR(p.w, w, 1e-12 * a) << "phi0=" << phi << " t/mu=" << t_mu;
        // The closed form really solves its implicit relation.
        const double v1 = s.impactor.normal_speed, v2 = s.impactor.tangential_speed;
        const double resid = a * a * std::log(w / v2) - 0.5 * (w * w - v2 * v2) +
                             0.5 * v1 * v1 * (1 - std::exp(-2 * t / mu));
        EXPECT_NEAR(resid, 0.0, 1e-14 * a * a);
        // l' slows down but keeps its sign.
        EXPECT_GT(w, 0.0);
        EXPECT_LT(w, v2);
      }
    }
  }
}

TEST(H0, TangentialVelocityTendsToTerminalValue) {
  for (double phi : {30.0, 60.0, 89.0}) {
    const si::Scene s = angled_scene(phi);
    const double a = wave_speed(s), v1 = s.impactor.normal_speed, v2 = s.impactor.tangential_speed;
    const double vs = h0_terminal_tangential_velocity(s);
    EXPECT_GT(vs, 0.0);
    EXPECT_LT(vs, v2);
    EXPECT_NEAR(std::log(vs / v2), (vs * vs - v1 * v1 - v2 * v2) / (2 * a * a), 1e-14);
    const double mu = mu_of(s);
    EXPECT_NEAR(h0_tangential_velocity(s, 40 * mu), vs, 1e-14);
    EXPECT_NEAR(h0_state(s, 40 * mu).w, vs, 1e-12);
    // The approach is monotone: l'(t) − v* > 0 shrinking like e^{−2t/μ}.
    EXPECT_GT(h0_tangential_velocity(s, 2 * mu) - vs, h0_tangential_velocity(s, 4 * mu) - vs);
  }
  // φ0 = 45°, V0 = a = 1 → v1 = v2 = 1/√2, ln(√2 v*) = (v*² − 1)/2.
  const si::Scene s = angled_scene(45);
  const double vs = h0_terminal_tangential_velocity(s);
  EXPECT_NEAR(std::log(std::sqrt(2.0) * vs), (vs * vs - 1) / 2, 1e-15);
  // Symmetry in v2 and the central case.
  si::Scene neg = s;
  neg.impactor.tangential_speed = -s.impactor.tangential_speed;
  EXPECT_DOUBLE_EQ(h0_terminal_tangential_velocity(neg), -vs);
  EXPECT_NEAR(h0_state(neg, 3.0).w, -h0_state(s, 3.0).w, 1e-13);
  EXPECT_NEAR(h0_state(neg, 3.0).l, -h0_state(s, 3.0).l, 1e-13);
  const si::Scene central = make_scene(1, 0);
  EXPECT_EQ(h0_terminal_tangential_velocity(central), 0.0);
  EXPECT_EQ(h0_state(central, 5.0).w, 0.0);
  EXPECT_EQ(h0_state(central, 5.0).l, 0.0);
}

TEST(H0, NormalMotionAndSlideAreConsistentWithFiniteDifferences) {
  for (const si::Scene& s : {angled_scene(30), angled_scene(60, 2.0, 8.0, 3.0)}) {
    const double mu = mu_of(s), v1 = s.impactor.normal_speed;
    const si::PointState p0 = h0_state(s, 0);
    EXPECT_EQ(p0.u0, 0.0);
    EXPECT_EQ(p0.v, -v1);
    EXPECT_EQ(p0.l, 0.0);
    EXPECT_EQ(p0.w, s.impactor.tangential_speed);
    for (double t_mu : {0.2, 1.0, 3.0}) {
      const double t = t_mu * mu, d = 1e-4 * mu;
      const si::PointState p = h0_state(s, t), pp = h0_state(s, t + d), pm = h0_state(s, t - d);
      EXPECT_NEAR(p.v, -v1 * std::exp(-t / mu), 1e-15 * v1);
      EXPECT_NEAR((pp.u0 - pm.u0) / (2 * d), p.v, 1e-8 * v1);
      EXPECT_NEAR((pp.l - pm.l) / (2 * d), p.w, 1e-8 * wave_speed(s));
      // l'' from the reduced law, against the difference of l'.
      const double a2 = wave_speed(s) * wave_speed(s), f = (v1 / mu) * std::exp(-t / mu);
      const double lpp = -mu * f * f * p.w / (a2 - p.w * p.w);
      EXPECT_NEAR((pp.w - pm.w) / (2 * d), lpp, 1e-7 * std::abs(lpp) + 1e-10);
    }
    // u0 → −μ v1: the point sinks by μ v1 and stops.
    EXPECT_NEAR(h0_state(s, 50 * mu).u0, -mu * v1, 1e-13);
  }
}

// ---- 2. central impact -------------------------------------------------------------------

TEST(Central, InitialValues) {
  const double tau = 1e-6;
  for (double beta : {0.01, 1.0, 100.0}) {
    for (const CentralValue& v : {central_impact(beta, tau), central_impact_contour(beta, tau),
                                  central_impact_taylor(beta, tau)}) {
      // w = −τ + τ²/2 + O(τ³), w' = −1 + τ + O(τ²), w'' = 1 − τ + O(τ²(1 + β²/2)).
      EXPECT_NEAR(v.w, -tau + tau * tau / 2, 1e-12) << "beta=" << beta;
      EXPECT_NEAR(v.w_dot, -1 + tau, 1e-11) << "beta=" << beta;
      EXPECT_NEAR(v.force, 1 - tau, 1e-11 * (1 + beta * beta / 2)) << "beta=" << beta;
    }
  }
}

TEST(Central, TaylorAndContourAgreeWhereTheyMeet) {
  for (double beta : {0.01, 0.1, 1.0, 10.0, 100.0}) {
    for (double f : {0.01, 0.25, 0.5}) {
      const double tau = f / std::max(1.0, beta);
      const CentralValue c = central_impact_contour(beta, tau), t = central_impact_taylor(beta, tau);
      EXPECT_NEAR(c.w, t.w, 1e-13) << beta << " " << tau;
      EXPECT_NEAR(c.w_dot, t.w_dot, 1e-13) << beta << " " << tau;
      EXPECT_NEAR(c.force, t.force, 1e-13) << beta << " " << tau;
    }
  }
}

TEST(Central, ContourAgreesWithFixedTalbotAtBenignPoints) {
  struct P {
    double beta, tau;
  };
  for (P p : {P{1, 0.5}, P{1, 1}, P{1, 3}, P{0.1, 2}, P{0.01, 3}, P{10, 0.3}}) {
    const double f = central_impact(p.beta, p.tau).force;
    EXPECT_NEAR(f, central_force_talbot(p.beta, p.tau, 24), 1e-10) << p.beta << " " << p.tau;
    EXPECT_NEAR(f, central_force_talbot(p.beta, p.tau, 32), 1e-10) << p.beta << " " << p.tau;
  }
  // Without the hairpins (or with them the wrong way round) the answer is far off: the
  // residues alone do not satisfy w''(0) = 1.
  const double om = omega_star(1);
  const double pole_only = 2 * om * om * om * std::sin(om) / (1 + 2 * om * om);
  EXPECT_GT(std::abs(central_impact(1, 1).force - pole_only), 0.1);
}

TEST(Central, DerivativesAreConsistent) {
  struct P {
    double beta, t1, t2;
  };
  for (P p : {P{1, 0.5, 4}, P{0.1, 0.1, 30}, P{0.01, 10, 200}, P{100, 0.001, 1.0}, P{3, 1, 20}}) {
    const double dwd = central_impact(p.beta, p.t2).w_dot - central_impact(p.beta, p.t1).w_dot;
    const double dw = central_impact(p.beta, p.t2).w - central_impact(p.beta, p.t1).w;
    EXPECT_NEAR(dwd, integrate([&](double t) { return central_force(p.beta, t); }, p.t1, p.t2),
                1e-10)
        << "beta=" << p.beta;
    EXPECT_NEAR(dw, integrate([&](double t) { return central_impact(p.beta, t).w_dot; }, p.t1, p.t2),
                1e-10)
        << "beta=" << p.beta;
  }
}

// The time-domain law of physics.md (the second-kind Volterra equation with l' = 0):
// w'' = −w' + β ∫_0^τ w''(σ) J1(β(τ − σ)) dσ. Independent of the transform, and valid
// where the fixed Talbot contour is not (large βτ).
TEST(Central, SatisfiesTheVolterraEquation) {
  struct P {
    double beta, tau;
  };
  for (P p : {P{100, 0.3}, P{100, 1.0}, P{100, 3.0}, P{10, 3.0}, P{1, 10}, P{0.1, 50},
              P{0.01, 186}}) {
    const CentralValue v = central_impact(p.beta, p.tau);
    const double conv = integrate(
        [&](double s) { return central_force(p.beta, s) * j1(p.beta * (p.tau - s)); }, 0,
        p.tau);
    EXPECT_NEAR(v.force, -v.w_dot + p.beta * conv, 1e-10 * (1 + p.beta))
        << "beta=" << p.beta << " tau=" << p.tau;
  }
}

// Long times: the force is the trapped mode 2ω*³ sin(ω*τ)/(1 + 2ω*²) plus the cut part,
// which decays like τ^{−3/2}. With g(Y) = q s²/E on the cut (Y = y², s = iβ − Y,
// q = √(2iβ − Y), E = s⁴ − s² − β²) and g = Σ g_k Y^k, Watson's lemma gives the cut part
// −(4/π) Re e^{iβτ} Σ_k g_k Γ(k + 3/2)/(2 τ^{k+3/2}). The g_k come from a Cauchy integral
// on a small circle, independently of the quadrature in the oracle.
TEST(Central, LongTimeIsTrappedModePlusAlgebraicTail) {
  using cplx = std::complex<double>;
  for (double beta : {1.0, 3.0, 10.0}) {
    const double om = omega_star(beta);
    auto g = [beta](cplx Y) {
      const cplx s = cplx(0, beta) - Y, q = std::sqrt(cplx(0, 2 * beta) - Y);
      return q * s * s / (s * s * s * s - s * s - beta * beta);
    };
    // Nearest singularity of g: Y = i(β − ω*) (the trapped mode). Circle at a third of it.
    const double r = (beta - om) / 3;
    constexpr int K = 10, N = 64;
    std::vector<cplx> gk(K);
    for (int k = 0; k < K; ++k) {
      cplx sum = 0;
      for (int j = 0; j < N; ++j) {
        const cplx e = std::polar(1.0, 2 * pi * j / N);
        sum += g(r * e) * std::pow(e, -k);
      }
      gk[k] = sum / (double(N) * std::pow(r, k));
    }
    for (double tau : {200.0, 300.0}) {
      const double pole = 2 * om * om * om * std::sin(om * tau) / (1 + 2 * om * om);
      cplx series = 0;
      for (int k = 0; k < K; ++k)
        series += gk[k] * std::tgamma(k + 1.5) / (2 * std::pow(tau, k + 1.5));
      const cplx ph(std::cos(beta * tau), std::sin(beta * tau));
      const double tail = -(4 / pi) * std::real(ph * series);
      const double f = central_impact(beta, tau).force;
      EXPECT_NEAR(f, pole + tail, 1e-11) << "beta=" << beta << " tau=" << tau;
      // The cut part is small against the mode.
      EXPECT_LT(std::abs(f - pole), 1e-3);
    }
  }
  // β = 1, τ = 200: force ≈ trapped mode, up to the τ^{−3/2} tail (~3e-4 here, so
  // 1e-6 agreement with the mode alone would need τ ~ 1e4).
  const double om = omega_star(1);
  const double pole = 2 * om * om * om * std::sin(om * 200.0) / (1 + 2 * om * om);
  EXPECT_NEAR(central_impact(1, 200).force, pole, 1e-3);
}

TEST(Central, ContactEndIsTheFirstZeroOfTheForce) {
  for (double beta : {100.0, 3.0, 1.0, 0.3, 0.1, 0.01}) {
    const CentralEnd e = central_impact_end(beta);
    ASSERT_GT(e.tau_star, 0.0);
    EXPECT_NEAR(central_impact(beta, e.tau_star).force, 0.0, 1e-12);
    EXPECT_EQ(central_force(beta, e.tau_star), central_impact(beta, e.tau_star).force);
    EXPECT_LT(central_impact(beta, e.tau_star * (1 + 1e-6)).force, 0.0);
    EXPECT_NEAR(central_impact(beta, e.tau_star).w_dot, e.w_dot, 1e-15);
    // No earlier zero: the force stays positive on a fine grid over (0, τ*).
    const int n = 1000;
    for (int i = 1; i < n; ++i) {
      const double t = e.tau_star * i / n;
      ASSERT_GT(central_impact(beta, t).force, 0.0) << "beta=" << beta << " tau=" << t;
    }
    // Leaving the string: moving away (w' > 0), with less energy than it came with.
    EXPECT_GT(e.w_dot, 0.0);
    EXPECT_LT(e.w_dot * e.w_dot, 1.0);
  }
}

TEST(Central, RestitutionIsBelowOne) {
  double last_K = 2;
  for (double beta : {1e4, 1e3, 100.0, 30.0, 10.0, 3.0, 1.0, 0.3, 0.1, 0.03, 0.01}) {
    const CentralEnd e = central_impact_end(beta);
    const double K = e.w_dot * e.w_dot;
    EXPECT_GT(K, 0.0) << beta;
    EXPECT_LT(K, 1.0) << beta;
    EXPECT_LT(K, last_K) << "K should fall as the support softens; beta=" << beta;
    last_K = K;
  }
}

TEST(Central, StiffSupportLimit) {
  const double beta = 1e4;
  const CentralEnd e = central_impact_end(beta);
  EXPECT_NEAR(e.tau_star, pi / std::sqrt(beta), 0.03 * pi / std::sqrt(beta));
  EXPECT_GT(e.w_dot * e.w_dot, 0.95);
}

TEST(Central, TableOfContactEnd) {
  std::ostringstream table;
  table << "\n  beta        tau*                 K = w'(tau*)^2       time [s]\n";
  for (double beta : {100.0, 1.0, 0.1, 0.01}) {
    const auto t0 = std::chrono::steady_clock::now();
    const CentralEnd e = central_impact_end(beta);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char line[160];
    std::snprintf(line, sizeof line, "  %-8g  %.14f  %.14e  %.4f\n", beta, e.tau_star,
                  e.w_dot * e.w_dot, dt);
    table << line;
    RecordProperty("tau_star_beta_" + std::to_string(beta), std::to_string(e.tau_star));
    RecordProperty("K_beta_" + std::to_string(beta), std::to_string(e.w_dot * e.w_dot));
  }
  std::cout << table.str();
  // The pinned values (from this oracle; independent checks are the tests above).
  EXPECT_NEAR(central_impact_end(1.0).tau_star, 3.885064015828, 1e-9);
  EXPECT_NEAR(central_impact_end(0.01).tau_star, 186.473791018, 1e-6);
}

// ---- 3. the solver --------------------------------------------------------------------------

TEST(AnalyticSolver, SupportsExactlyTheExactReductions) {
  const AnalyticSolver s;
  EXPECT_TRUE(s.supports(angled_scene(45)));          // h = 0, skew
  EXPECT_TRUE(s.supports(central_scene(1.0)));        // h > 0, central
  EXPECT_TRUE(s.supports(make_scene(1, 0)));          // h = 0, central
  si::Scene skew = central_scene(1.0);
  skew.impactor.tangential_speed = 0.3;
  const si::Support no = s.supports(skew);
  EXPECT_FALSE(no);
  EXPECT_NE(no.reason.find("skew"), std::string::npos);
  EXPECT_THROW(s.solve(skew, {}), si::SolverError);
  si::Scene bounded = angled_scene(45);
  bounded.string.left_end = -1;
  bounded.string.right_end = 1;
  EXPECT_FALSE(s.supports(bounded));
  si::Scene half = central_scene(1.0);
  half.string.right_end = 3;
  EXPECT_FALSE(s.supports(half));
  static_assert(si::Solver<AnalyticSolver>);
  EXPECT_EQ(AnalyticSolver::name, "analytic");
}

TEST(AnalyticSolver, H0NeverEnds) {
  si::Scene s = angled_scene(60, 2.0, 8.0, 3.0);
  s.run.t_max = 4.0;
  const double mu = mu_of(s), v1 = s.impactor.normal_speed;
  si::SolverOptions opt;
  opt.record_trace = true;
  const si::Outcome o = AnalyticSolver{}.solve(s, opt);
  EXPECT_EQ(o.solver, "analytic");
  EXPECT_FALSE(o.contact.ended);
  EXPECT_DOUBLE_EQ(o.contact.duration, 4.0);
  EXPECT_NEAR(o.contact.normal_velocity, -v1 * std::exp(-4.0 / mu), 1e-15);
  EXPECT_NEAR(o.contact.tangential_velocity, h0_tangential_velocity(s, 4.0), 1e-12);
  EXPECT_NEAR(o.contact.deflection, mu * v1 * std::expm1(-4.0 / mu), 1e-15);
  EXPECT_EQ(o.cost.path, "h0-closed-form");
  EXPECT_EQ(o.accuracy.method, "exact");
  ASSERT_GE(o.trace.t.size(), 100u);
  const double E0 = 0.5 * s.impactor.mass * (v1 * v1 + std::pow(s.impactor.tangential_speed, 2));
  for (std::size_t i = 0; i < o.trace.t.size(); ++i) {
    EXPECT_NEAR(o.trace.string_energy[i] + o.trace.point_energy[i], E0, 1e-13 * E0);
    EXPECT_GE(o.trace.string_energy[i], -1e-13 * E0);
    EXPECT_NEAR(o.trace.contact_force[i],
                s.impactor.mass * (v1 / mu) * std::exp(-o.trace.t[i] / mu), 1e-12);
    EXPECT_NEAR(o.trace.l_dot[i], h0_tangential_velocity(s, o.trace.t[i]), 1e-12);
  }
}

TEST(AnalyticSolver, CentralImpactInCanonicalAndOtherUnits) {
  const CentralEnd e = central_impact_end(1.0);
  // Canonical: ρ = 1, T = 1, m = 2 → μ = 1, t = τ.
  {
    const si::Outcome o = AnalyticSolver{}.solve(central_scene(1.0), {});
    EXPECT_TRUE(o.contact.ended);
    EXPECT_NEAR(o.contact.duration, e.tau_star, 1e-13);
    EXPECT_NEAR(o.contact.normal_velocity, e.w_dot, 1e-15);
    EXPECT_NEAR(o.contact.restitution, e.w_dot * e.w_dot, 1e-15);
    EXPECT_EQ(o.contact.tangential_velocity, 0.0);
    EXPECT_EQ(o.contact.slide, 0.0);
    EXPECT_NEAR(o.contact.reflection_angle_deg, 0.0, 1e-12);
    EXPECT_EQ(o.cost.path, "central-laplace-contour");
    EXPECT_EQ(o.accuracy.method, "laplace-contour");
    EXPECT_LE(o.accuracy.error_estimate, 1e-10);
  }
  // ρ = 2, T = 8 (a = 2), m = 3 → μ = 3/8; v1 = 1.5.
  {
    const si::Scene s = central_scene(1.0, 1.5, 2.0, 8.0, 3.0);
    const double mu = 3.0 / 8.0;
    si::SolverOptions opt;
    opt.record_trace = true;
    const si::Outcome o = AnalyticSolver{}.solve(s, opt);
    EXPECT_TRUE(o.contact.ended);
    EXPECT_NEAR(o.contact.duration, mu * e.tau_star, 1e-13);
    EXPECT_NEAR(o.contact.normal_velocity, 1.5 * e.w_dot, 1e-14);
    EXPECT_NEAR(o.contact.deflection, mu * 1.5 * central_impact(1.0, e.tau_star).w, 1e-14);
    EXPECT_NEAR(o.contact.restitution, e.w_dot * e.w_dot, 1e-14);
    ASSERT_GE(o.trace.t.size(), 100u);
    EXPECT_NEAR(o.trace.t.back(), o.contact.duration, 1e-15);
    EXPECT_NEAR(o.trace.contact_force.back(), 0.0, 1e-11);
    EXPECT_NEAR(o.trace.contact_force.front(), 3.0 * 1.5 / mu, 1e-12);  // m v1/μ at t = 0
    const double E0 = 0.5 * 3.0 * 1.5 * 1.5;
    for (std::size_t i = 0; i < o.trace.t.size(); ++i) {
      EXPECT_NEAR(o.trace.string_energy[i] + o.trace.point_energy[i], E0, 1e-13);
      EXPECT_GE(o.trace.string_energy[i], -1e-13);  // the string never gives back more
      EXPECT_GT(o.trace.contact_force[i], -1e-11);  // it pushes throughout the contact
    }
  }
  // t_max before the end: the state at t_max, not ended.
  {
    si::Scene s = central_scene(1.0);
    s.run.t_max = 2.0;
    const si::Outcome o = AnalyticSolver{}.solve(s, {});
    EXPECT_FALSE(o.contact.ended);
    EXPECT_DOUBLE_EQ(o.contact.duration, 2.0);
    EXPECT_NEAR(o.contact.normal_velocity, central_impact(1.0, 2.0).w_dot, 1e-15);
  }
}

// ---- 4. central impact on a bounded fixed–fixed string (physics.md, Exact results 3) ---------

namespace {

// The Laguerre closed form of physics.md in long double (independent of the method of steps).
long double laguerre(int n, long double x) {
  if (n < 0) return 0;
  long double l0 = 1, l1 = 1 - x;
  if (n == 0) return l0;
  for (int k = 1; k < n; ++k) {
    const long double l2 = ((2 * k + 1 - x) * l1 - k * l0) / (k + 1);
    l0 = l1;
    l1 = l2;
  }
  return l1;
}
// u0'/V = −(e^{−ατ} + Σ_{n ≥ 1} e^{−q}(L_n(2q) − L_{n−1}(2q)) θ(q)), q = α(τ − 2n).
long double cf_w_dot(long double alpha, long double tau) {
  long double sum = std::exp(-alpha * tau);
  for (int n = 1; 2 * n < tau; ++n) {
    const long double q = alpha * (tau - 2 * n);
    sum += std::exp(-q) * (laguerre(n, 2 * q) - laguerre(n - 1, 2 * q));
  }
  return -sum;
}
// The force ∝ 1 + Σ_{k=1}^{n} F_k(α, τ), F_k = e^{2kα}(L_k(y) + L_{k−1}(y)), y = 2ατ − 4αk:
// on [2n, 2n+2] (the left limit at 2n + 2). It is e^{ατ} × the normalised force.
long double cf_force(long double alpha, long double tau, int n) {
  long double f = 1;
  for (int k = 1; k <= n; ++k) {
    const long double y = 2 * alpha * tau - 4 * alpha * k;
    f += std::exp(2 * k * alpha) * (laguerre(k, y) + laguerre(k - 1, y));
  }
  return f;
}
struct CfEnd {
  long double tau3, K;
};
// First zero of the closed-form force: scan each [2n, 2n+2] in steps 1e-3, bisect in long double.
CfEnd cf_end(long double beta) {
  const long double alpha = 1 / beta;
  for (int n = 0; n < 200; ++n) {
    const int steps = 2000;
    long double t0 = 2.0L * n, f0 = cf_force(alpha, t0, n);
    for (int i = 1; i <= steps; ++i) {
      const long double t1 = 2.0L * n + 2.0L * i / steps;
      const long double f1 = cf_force(alpha, t1, n);
      if (f1 <= 0) {
        long double a = t0, b = t1;
        for (int it = 0; it < 200 && b - a > 1e-17L * b; ++it) {
          const long double m = 0.5L * (a + b);
          if (cf_force(alpha, m, n) > 0) a = m; else b = m;
        }
        const long double ts = 0.5L * (a + b);
        return {ts, cf_w_dot(alpha, ts)};
      }
      t0 = t1;
      f0 = f1;
    }
    (void)f0;
  }
  return {-1, 0};
}

// The canonical scene of seed 001: ρ = 1, T = 1, ends at ±1, m = 2β, V = 1 (t = τ).
si::Scene bounded_scene(double beta, double V = 1, double rho = 1, double T = 1, double L = 1,
                        double x0 = 0, double t_max = 1e4) {
  si::Scene s = make_scene(V, 0, 0, rho, T, 2 * rho * L * beta, t_max);
  s.impactor.position = x0;
  s.string.left_end = x0 - L;
  s.string.right_end = x0 + L;
  return s;
}

const double bounded_betas[] = {0.5, 1.0, 2.0, 5.0, 10.0};

}  // namespace

TEST(BoundedCentral, EndAgreesWithLaguerreClosedForm) {
  std::printf("  %6s %22s %22s %10s %10s\n", "beta", "tau3", "K = u0'(tau3)/V", "dtau3", "dK");
  for (double beta : bounded_betas) {
    const BoundedCentralEnd e = bounded_central_end(beta);
    const CfEnd c = cf_end(beta);
    std::printf("  %6.2f %22.15f %22.15f %10.2e %10.2e\n", beta, e.tau3, e.K,
                double(e.tau3 - c.tau3), double(e.K - c.K));
    EXPECT_NEAR(e.tau3, double(c.tau3), 1e-9) << "beta = " << beta;
    EXPECT_NEAR(e.K, double(c.K), 1e-9) << "beta = " << beta;
    EXPECT_GT(e.K, 0.0);   // the point leaves the string moving away from it
    EXPECT_LE(e.K, 1.0);   // and with no more than its impact speed
    EXPECT_GE(e.tau3, 2.0);  // no support: the force stays > 0 until the first reflection
  }
}

TEST(BoundedCentral, ValuesAgreeWithLaguerreClosedForm) {
  for (double beta : bounded_betas) {
    const long double alpha = 1.0L / beta;
    for (double tau = 0.0137; tau < 24; tau += 0.173) {
      const BoundedCentralValue v = bounded_central(beta, tau);
      const int n = int(std::floor(tau / 2));
      EXPECT_NEAR(v.w_dot, double(cf_w_dot(alpha, tau)), 1e-12) << beta << " " << tau;
      const double f_cf = double(cf_force(alpha, tau, n) * std::exp(-alpha * tau));
      EXPECT_NEAR(v.force, f_cf, 1e-12 * std::max(1.0, std::abs(f_cf))) << beta << " " << tau;
    }
  }
}

TEST(BoundedCentral, SelfConsistency) {
  for (double beta : bounded_betas) {
    const double alpha = 1 / beta;
    // Before the first reflection it is the h = 0 infinite string (μ = β in τ).
    EXPECT_NEAR(bounded_central(beta, 1.3).w_dot, -std::exp(-1.3 / beta), 1e-15);
    EXPECT_NEAR(bounded_central(beta, 1.3).w, beta * std::expm1(-1.3 / beta), 1e-15);
    // The force jumps by +2 at τ = 2n; u0' is continuous there.
    for (int n = 1; n <= 4; ++n) {
      const BoundedCentralValue a = bounded_central(beta, std::nextafter(2.0 * n, 0.0));
      const BoundedCentralValue b = bounded_central(beta, 2.0 * n);
      EXPECT_NEAR(b.force - a.force, 2.0, 1e-12);
      EXPECT_NEAR(b.w_dot, a.w_dot, 1e-12);
      EXPECT_NEAR(b.w, a.w, 1e-12);
    }
    // d(u0'/V)/dτ = α·force and w = ∫ u0'/V (piecewise Gauss–Kronrod between the jumps).
    double w = 0;
    for (int n = 0; n < 6; ++n) {
      const double t0 = 2.0 * n;
      for (double s : {0.31, 1.07, 1.9}) {
        const double h = 1e-5;
        const double d = (bounded_central(beta, t0 + s + h).w_dot -
                          bounded_central(beta, t0 + s - h).w_dot) / (2 * h);
        EXPECT_NEAR(d, alpha * bounded_central(beta, t0 + s).force, 1e-7 * std::max(1.0, alpha));
      }
      w += boost::math::quadrature::gauss_kronrod<double, 31>::integrate(
          [&](double t) { return bounded_central(beta, t).w_dot; }, t0, t0 + 2.0, 0, 1e-14);
      EXPECT_NEAR(bounded_central(beta, std::nextafter(t0 + 2.0, 0.0)).w, w, 1e-12)
          << beta << " " << n;
    }
  }
}

TEST(BoundedCentral, FirstCriticalRatio) {
  // τ3 jumps where the force reaches zero exactly at τ = 4: bisect on β in [1.5, 2].
  auto interval = [](double beta) { return int(std::floor(bounded_central_end(beta).tau3 / 2)); };
  double lo = 1.5, hi = 2.0;
  ASSERT_EQ(interval(lo), 1);
  ASSERT_GE(interval(hi), 2);
  while (hi - lo > 1e-14) {
    const double mid = 0.5 * (lo + hi);
    (interval(mid) == 1 ? lo : hi) = mid;
  }
  const double beta1 = 0.5 * (lo + hi);
  const double below = bounded_central_end(lo).tau3, above = bounded_central_end(hi).tau3;
  std::printf("  beta1 = %.15f  tau3 just below = %.12f  just above = %.12f  jump = %.12f\n",
              beta1, below, above, above - below);
  // Independent: 1 + F_1(α1, 4) = 0, i.e. 4α1 − 2 = e^{−2α1} (bisection in long double).
  long double a = 0.5L, b = 1.0L;
  for (int it = 0; it < 200; ++it) {
    const long double m = 0.5L * (a + b);
    (cf_force(m, 4.0L, 1) > 0 ? a : b) = m;  // 1 + e^{2α}(2 − 4α): > 0 for α small
  }
  EXPECT_NEAR(beta1, double(1 / (0.5L * (a + b))), 1e-12);
  EXPECT_NEAR(beta1, 1.73, 0.01);
  EXPECT_NEAR(below, 4.0, 1e-10);  // the jump starts at τ = 2n + 2
  EXPECT_GT(above - below, 0.5);
}

TEST(BoundedCentral, Solver) {
  const AnalyticSolver solver;
  // Canonical units: t = τ.
  for (double beta : bounded_betas) {
    const si::Scene s = bounded_scene(beta);
    ASSERT_TRUE(solver.supports(s));
    si::SolverOptions opt;
    opt.record_trace = true;
    const si::Outcome o = solver.solve(s, opt);
    const BoundedCentralEnd e = bounded_central_end(beta);
    EXPECT_TRUE(o.contact.ended);
    EXPECT_EQ(o.cost.path, "bounded-method-of-steps");
    EXPECT_DOUBLE_EQ(o.contact.duration, e.tau3);
    EXPECT_DOUBLE_EQ(o.contact.normal_velocity, e.K);
    EXPECT_NEAR(o.contact.deflection, bounded_central(beta, e.tau3).w, 1e-14);
    EXPECT_EQ(o.contact.slide, 0.0);
    EXPECT_NEAR(o.trace.contact_force.front(), 2.0, 1e-14);  // 2ρcV
    EXPECT_NEAR(o.trace.contact_force.back(), 0.0, 1e-14);
    for (std::size_t i = 0; i < o.trace.t.size(); ++i) {
      EXPECT_GE(o.trace.string_energy[i], -1e-13);
      EXPECT_GT(o.trace.contact_force[i], -1e-11);
    }
  }
  // Other units: ρ = 2, T = 8 (c = 2), L = 1.5 about x = 3, V = 0.7: t = τ L/c.
  {
    const double beta = 2.0, V = 0.7, L = 1.5, c = 2.0;
    const si::Scene s = bounded_scene(beta, V, 2.0, 8.0, L, 3.0);
    const si::Outcome o = solver.solve(s, {});
    const BoundedCentralEnd e = bounded_central_end(beta);
    EXPECT_TRUE(o.contact.ended);
    EXPECT_NEAR(o.contact.duration, e.tau3 * L / c, 1e-14);
    EXPECT_NEAR(o.contact.normal_velocity, V * e.K, 1e-15);
    EXPECT_NEAR(o.contact.deflection, V * L / c * bounded_central(beta, e.tau3).w, 1e-14);
    EXPECT_NEAR(o.contact.restitution, e.K * e.K, 1e-14);
  }
  // t_max before the end.
  {
    const si::Scene s = bounded_scene(5.0, 1, 1, 1, 1, 0, 3.0);
    const si::Outcome o = solver.solve(s, {});
    EXPECT_FALSE(o.contact.ended);
    EXPECT_DOUBLE_EQ(o.contact.duration, 3.0);
    EXPECT_NEAR(o.contact.normal_velocity, bounded_central(5.0, 3.0).w_dot, 1e-15);
  }
  // Refusals, each with its reason.
  auto refused = [&](const si::Scene& s, const char* word) {
    const si::Support no = solver.supports(s);
    EXPECT_FALSE(no);
    EXPECT_NE(no.reason.find(word), std::string::npos) << no.reason;
    EXPECT_THROW(solver.solve(s, {}), si::SolverError);
  };
  si::Scene off = bounded_scene(1.0);
  off.impactor.position = 0.25;
  refused(off, "middle");
  si::Scene supported = bounded_scene(1.0);
  supported.string.support_stiffness = 1.0;
  refused(supported, "support");
  si::Scene skew = bounded_scene(1.0);
  skew.impactor.tangential_speed = 0.2;
  refused(skew, "skew");
  si::Scene semi = bounded_scene(1.0);
  semi.string.left_end.reset();
  refused(semi, "semi-infinite");
}

TEST(BoundedCentral, GridAgreesWithLaguerreClosedForm) {
  // β ∈ [0.1, 28] (the seed's figure), away from the jumps: the same root to 1e-9.
  int n_checked = 0;
  for (double beta = 0.1; beta <= 28.0; beta += 0.37) {
    const BoundedCentralEnd e = bounded_central_end(beta);
    const CfEnd c = cf_end(beta);
    if (std::abs(e.tau3 - double(c.tau3)) > 1e-6) continue;  // straddles a jump (not expected)
    EXPECT_NEAR(e.tau3, double(c.tau3), 1e-9) << beta;
    EXPECT_NEAR(e.K, double(c.K), 1e-9) << beta;
    ++n_checked;
  }
  EXPECT_GE(n_checked, 70);
}

// ---- 5. every contact on the bounded string (issue 5) -----------------------------------------

namespace {

// Seed 001's canonical scene from core's canonical_scene: ρ = 1, T = 1, ends ±1, position 0,
// speed 1, angle 0, mass 2β, no support (then t = τ, u0' = u0'/V).
si::Scene canonical_bounded(double beta, double t_max = 100) {
  si::Scene s = si::canonical_bounded_scene(beta, t_max);
  si::validate(s);
  return s;
}

// The string's energy per ρLV² from the wave alone: ∫½(ρu_t² + Tu_x²) over [−L, L] =
// 2 ∫_{τ−2}^{τ} g² (both halves; on 0 ≤ x ≤ L, u_t² + u_x² = 2(g(τ−x)² + g(τ+x−2)²)).
// Gauss–Kronrod between the breakpoints of g (its nodes are interior, so the pieces are smooth).
double string_energy_from_wave(const BoundedHistory& h, double tau) {
  std::vector<double> cuts{std::max(0.0, tau - 2)};
  for (double b : h.breakpoints())
    if (b > cuts.back() && b < tau) cuts.push_back(b);
  cuts.push_back(tau);
  double e = 0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    double err = 0;
    e += boost::math::quadrature::gauss_kronrod<double, 61>::integrate(
        [&](double x) {
          const double g = h.g(x);
          return g * g;
        },
        cuts[i], cuts[i + 1], 8, 1e-15, &err);
  }
  return 2 * e;
}

// The point's velocity u0'/V at any τ ≥ 0: the history up to where it stopped, then the
// free flight that follows (constant velocity). With `flight` (a separation), as if the point
// flew on freely from that separation (the string's free motion, continued past a contact).
double point_velocity(const BoundedHistory& h, double tau,
                      const BoundedContactEvent* flight = nullptr) {
  if (flight && tau >= flight->end) return flight->v_end;
  return tau <= h.tau_stop ? h.at(tau).w_dot : h.contacts.back().v_end;
}

// u(0, τ) c/(VL) summed directly over the image sources: the point's force −m u0'' on the
// string at x = 0 has images of sign (−1)^j at x = 2jL (fixed ends), each a step of height
// impulse/(2ρc) inside its light cone: u(0, τ) = −β Σ_j (−1)^j (1 + u0'(τ − 2|j|)/V).
// Independent of the wave g and of the flight equations.
double string_middle_by_images(const BoundedHistory& h, double tau,
                               const BoundedContactEvent* flight = nullptr) {
  double sum = 1 + point_velocity(h, tau, flight);
  for (int j = 1; 2.0 * j <= tau; ++j)
    sum += 2 * (j % 2 ? -1.0 : 1.0) * (1 + point_velocity(h, tau - 2.0 * j, flight));
  return -h.beta * sum;
}

// Its τ-derivative in flight: −2 Σ_{j≥1} (−1)^j force(τ − 2j) (u0'' = α·force, βα = 1).
double string_middle_velocity_by_images(const BoundedHistory& h, double tau) {
  double sum = 0;
  for (int j = 1; 2.0 * j <= tau; ++j) sum += -2 * (j % 2 ? -1.0 : 1.0) * h.at(tau - 2.0 * j).force;
  return sum;
}

// The contact count for τ ≤ 100 at β = 0.01 k, k = 1..2800, as runs of equal counts.
struct Window {
  double lo, hi;
  std::size_t count;
};
std::vector<Window> scan_contact_counts() {
  std::vector<Window> runs;
  for (int k = 1; k <= 2800; ++k) {
    const double beta = 0.01 * k;
    const std::size_t c = bounded_central_contacts(beta, 100).size();
    if (runs.empty() || runs.back().count != c) runs.push_back({beta, beta, c});
    runs.back().hi = beta;
  }
  return runs;
}

// β_n: where τ3 jumps from [2n, 2n + 2] to beyond 2n + 2 (bisection, as in FirstCriticalRatio).
double critical_beta(int n, double lo, double hi) {
  auto interval = [](double beta) { return int(std::floor(bounded_central_end(beta).tau3 / 2)); };
  EXPECT_EQ(interval(lo), n);
  EXPECT_GT(interval(hi), n);
  while (hi - lo > 1e-13 * hi) {
    const double mid = 0.5 * (lo + hi);
    (interval(mid) == n ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

const double repeated_betas[] = {1.0, 1.5, 1.7, 3.5, 6.5, 10.0, 15.0, 20.0, 26.0};
const double single_betas[] = {0.05, 0.5, 2.0, 5.0, 12.0};
// Both lists, repeated-contact values first.
std::vector<double> all_betas() {
  std::vector<double> v(std::begin(repeated_betas), std::end(repeated_betas));
  v.insert(v.end(), std::begin(single_betas), std::end(single_betas));
  return v;
}

}  // namespace

TEST(BoundedContacts, ScanOfBetaForRepeatedContacts) {
  const std::vector<Window> runs = scan_contact_counts();
  std::printf("  contacts for tau <= 100, beta = 0.01 k:\n");
  std::size_t windows = 0, max_count = 0;
  for (const Window& w : runs) {
    std::printf("    beta in [%5.2f, %5.2f]: %zu\n", w.lo, w.hi, w.count);
    max_count = std::max(max_count, w.count);
    if (w.count >= 2) ++windows;
  }
  // Alternating windows of one and two contacts, seven windows of two in (0, 28], none more.
  EXPECT_EQ(max_count, 2u);
  EXPECT_EQ(windows, 7u);
  ASSERT_EQ(runs.size(), 14u);
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].count, i % 2 ? 2u : 1u) << i;
  // The first window opens just below β = 0.99 and every window of two closes at a critical
  // β_n (the first contact then ends exactly when the reflection at τ = 2n + 2 arrives).
  EXPECT_NEAR(runs[1].lo, 0.99, 1e-9);
  const double beta_n[] = {critical_beta(1, 1.5, 2.0), critical_beta(2, 4.0, 4.3),
                           critical_beta(3, 7.2, 7.5), critical_beta(4, 11.2, 11.6)};
  for (int n = 1; n <= 4; ++n) {
    std::printf("    beta_%d = %.13f\n", n, beta_n[n - 1]);
    EXPECT_LE(runs[2 * n - 1].hi, beta_n[n - 1]);
    EXPECT_GT(runs[2 * n - 1].hi + 0.01, beta_n[n - 1]);
  }
  EXPECT_NEAR(beta_n[0], 1.7283321887616, 1e-11);
}

TEST(BoundedContacts, FirstContactIsBoundedCentralEnd) {
  for (double beta : {0.05, 0.5, 1.0, 1.7, 2.0, 3.5, 10.0, 26.0}) {
    const BoundedHistory h = bounded_central_history(beta, 100);
    const BoundedCentralEnd e = bounded_central_end(beta);
    ASSERT_FALSE(h.contacts.empty());
    EXPECT_EQ(h.contacts[0].start, 0.0);
    EXPECT_EQ(h.contacts[0].end, e.tau3) << beta;  // bit for bit
    EXPECT_EQ(h.contacts[0].v_end, e.K) << beta;
    EXPECT_TRUE(h.contacts[0].ended);
    EXPECT_EQ(h.contacts[0].v_start, -1.0);
    EXPECT_EQ(h.contacts[0].approach, 1.0);
    EXPECT_NEAR(h.contacts[0].w_end, bounded_central(beta, e.tau3).w, 1e-14 * (1 + beta));
    const std::vector<si::ContactRecord> r = bounded_central_contacts(beta, 100);
    ASSERT_EQ(r.size(), h.contacts.size());
    EXPECT_EQ(r[0].end, e.tau3);
    EXPECT_EQ(r[0].normal_velocity, e.K);
    EXPECT_EQ(r[0].restitution, e.K * e.K);
    EXPECT_EQ(r[0].tangential_velocity, 0.0);
    // During the first contact the history is bounded_central.
    for (double tau = 0.0173; tau < e.tau3; tau += 0.211) {
      const BoundedPointState p = h.at(tau);
      const BoundedCentralValue b = bounded_central(beta, tau);
      EXPECT_TRUE(p.contact);
      EXPECT_NEAR(p.w_dot, b.w_dot, 1e-14) << beta << " " << tau;
      EXPECT_NEAR(p.w, b.w, 1e-13 * (1 + beta)) << beta << " " << tau;
      EXPECT_NEAR(p.force, b.force, 1e-13) << beta << " " << tau;
    }
  }
}

TEST(BoundedContacts, ContinuityAtEveryEvent) {
  for (double beta : repeated_betas) {
    const BoundedHistory h = bounded_central_history(beta, 100);
    ASSERT_EQ(h.contacts.size(), 2u) << beta;
    for (std::size_t k = 0; k < h.contacts.size(); ++k) {
      const BoundedContactEvent& c = h.contacts[k];
      ASSERT_TRUE(c.ended);
      EXPECT_GT(c.end, c.start);
      if (k > 0) {
        // The string's middle has reached the point from below, the point's state is
        // continuous, and the force starts at the approach speed.
        const BoundedPointState a = h.at(c.start, true), b = h.at(c.start);
        EXPECT_FALSE(a.contact);
        EXPECT_TRUE(b.contact);
        EXPECT_NEAR(a.string_w, a.w, 1e-13) << beta;
        EXPECT_NEAR(b.w, a.w, 1e-13) << beta;
        EXPECT_NEAR(b.w_dot, a.w_dot, 1e-14) << beta;
        EXPECT_EQ(a.w_dot, c.v_start);
        EXPECT_GT(c.approach, 0.0);
        EXPECT_NEAR(b.force, c.approach, 1e-13) << beta;
        EXPECT_GT(c.start, h.contacts[k - 1].end);
      }
      const BoundedPointState a = h.at(c.end, true), b = h.at(c.end);
      EXPECT_TRUE(a.contact);
      EXPECT_FALSE(b.contact);
      EXPECT_NEAR(a.force, 0.0, 1e-13) << beta;  // separation: the force falls to zero
      EXPECT_NEAR(b.w, a.w, 1e-13) << beta;
      EXPECT_NEAR(b.w_dot, a.w_dot, 1e-14) << beta;
      EXPECT_NEAR(b.string_w, b.w, 1e-14);
      EXPECT_EQ(b.w_dot, c.v_end);
      EXPECT_GT(c.v_end, 0.0);  // every contact ends with the point moving away
    }
    // Contacts push, flights keep the point above the string.
    for (double tau = 0.0071; tau < h.tau_stop; tau += 0.0137) {
      const BoundedPointState p = h.at(tau);
      if (p.contact) {
        EXPECT_GE(p.force, -1e-13) << beta << " " << tau;
        EXPECT_EQ(p.string_w, p.w);
      } else {
        EXPECT_EQ(p.force, 0.0);
        EXPECT_GE(p.w - p.string_w, -1e-13) << beta << " " << tau;
      }
    }
  }
}

TEST(BoundedContacts, EnergyIsConservedThroughEveryContactAndSeparation) {
  double worst = 0;
  {
    for (const double beta : all_betas()) {
      const BoundedHistory h = bounded_central_history(beta, 100);
      std::vector<double> taus;
      for (double tau = 0.013; tau < h.tau_stop; tau += 0.0931) taus.push_back(tau);
      for (const BoundedContactEvent& c : h.contacts) {
        if (c.start > 0) taus.push_back(c.start);
        taus.push_back(c.end);
      }
      taus.push_back(h.tau_stop);
      for (double tau : taus) {
        const double v = h.at(tau).w_dot;
        const double E = beta * v * v + string_energy_from_wave(h, tau);  // initial: β
        worst = std::max(worst, std::abs(E - beta) / beta);
        EXPECT_NEAR(E, beta, 1e-12 * beta) << "beta = " << beta << " tau = " << tau;
      }
    }
  }
  std::printf("  max |E - E0|/E0 over the contacts, separations and a grid: %.2e\n", worst);
}

TEST(BoundedContacts, StringMiddleAgreesWithImageSources) {
  for (double beta : repeated_betas) {
    const BoundedHistory h = bounded_central_history(beta, 100);
    double worst = 0;
    for (double tau = 0.0093; tau < h.tau_stop; tau += 0.0117) {
      const double d = h.at(tau).string_w - string_middle_by_images(h, tau);
      worst = std::max(worst, std::abs(d));
      EXPECT_NEAR(d, 0.0, 1e-12 * (1 + beta)) << beta << " " << tau;
    }
    EXPECT_LT(worst, 1e-12 * (1 + beta));
    std::printf("  beta = %5.2f: max |u(0) - image sum| = %.1e over [0, %.3f]\n", beta, worst,
                h.tau_stop);
  }
}

// The re-contact time found independently: the first zero of the point's line minus the image
// sum, scanned in steps of 1e-3 after the separation and bisected; and the approach speed.
TEST(BoundedContacts, RecontactTimeFromImageSources) {
  for (double beta : repeated_betas) {
    const BoundedHistory h = bounded_central_history(beta, 100);
    ASSERT_EQ(h.contacts.size(), 2u);
    const BoundedContactEvent &c0 = h.contacts[0], &c1 = h.contacts[1];
    auto gap = [&](double tau) {  // the point's line minus the freely ringing string
      return c0.w_end + c0.v_end * (tau - c0.end) - string_middle_by_images(h, tau, &c0);
    };
    double lo = c0.end + 1e-3, hi = lo;
    ASSERT_GT(gap(lo), 0.0);
    while (gap(hi) > 0) {
      lo = hi;
      hi += 1e-3;
      ASSERT_LT(hi, 100.0) << beta;
    }
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      (gap(mid) > 0 ? lo : hi) = mid;
    }
    const double tc = 0.5 * (lo + hi);
    const double approach = string_middle_velocity_by_images(h, c1.start) - c0.v_end;
    std::printf("  beta = %5.2f: re-contact at %.15f (images %.15f, diff %.1e), approach %.12f "
                "(images, diff %.1e)\n",
                beta, c1.start, tc, tc - c1.start, c1.approach, approach - c1.approach);
    EXPECT_NEAR(tc, c1.start, 2e-12) << beta;
    EXPECT_NEAR(approach, c1.approach, 1e-12) << beta;
  }
}

// After the last separation the run stops where the point passes the energy bound. The image
// sum, continued with the point's free flight, confirms that nothing touches it up to τ = 100.
TEST(BoundedContacts, NoContactAfterTheStop) {
  {
    for (const double beta : all_betas()) {
      const BoundedHistory h = bounded_central_history(beta, 100);
      ASSERT_TRUE(h.escaped) << beta;
      EXPECT_LT(h.tau_stop, 100.0);
      const BoundedContactEvent& c = h.contacts.back();
      const double w_stop = c.w_end + c.v_end * (h.tau_stop - c.end);
      EXPECT_GT(c.v_end, 0.0);
      EXPECT_GT(w_stop * w_stop, beta * (1 - c.v_end * c.v_end));  // above the bound
      EXPECT_NEAR(h.at(h.tau_stop).w, w_stop, 1e-13 * (1 + beta));
      for (double tau = c.end + 1e-3; tau <= 100; tau += 7e-3) {
        const double w = c.w_end + c.v_end * (tau - c.end);
        ASSERT_GT(w - string_middle_by_images(h, tau), 0.0) << beta << " " << tau;
      }
    }
  }
}

// Just below β_n the first contact ends just before τ = 2n + 2 and the arriving reflection
// catches the point at once; just above, the first contact runs through. The two contacts
// together must then end where the single one does.
TEST(BoundedContacts, TwoContactsJoinIntoOneAtTheCriticalRatio) {
  const double betas[] = {critical_beta(1, 1.5, 2.0), critical_beta(2, 4.0, 4.3),
                          critical_beta(3, 7.2, 7.5)};
  for (int n = 1; n <= 3; ++n) {
    const double bn = betas[n - 1], d = 1e-9 * bn;
    const BoundedHistory below = bounded_central_history(bn - d, 100);
    const BoundedCentralEnd above = bounded_central_end(bn + d);
    ASSERT_EQ(below.contacts.size(), 2u) << n;
    EXPECT_EQ(bounded_central_contacts(bn + d, 100).size(), 1u) << n;
    const BoundedContactEvent &c0 = below.contacts[0], &c1 = below.contacts[1];
    std::printf("  n = %d: beta_n = %.13f  below: [0, %.9f] [%.9f, %.9f]  above: tau3 = %.9f\n",
                n, bn, c0.end, c1.start, c1.end, above.tau3);
    EXPECT_NEAR(c0.end, 2.0 * n + 2, 1e-6);
    EXPECT_NEAR(c1.start, 2.0 * n + 2, 1e-6);
    EXPECT_NEAR(c1.approach, 2.0, 1e-5);  // the jump of the arriving front: 2V
    EXPECT_NEAR(c1.end, above.tau3, 1e-6);
    EXPECT_NEAR(c1.v_end, above.K, 1e-6);
  }
}

TEST(BoundedContacts, LongDoubleAgrees) {
  double worst_t = 0, worst_v = 0;
  for (double beta = 0.05; beta <= 28.0; beta += 0.173) {
    const std::vector<si::ContactRecord> a = bounded_central_contacts(beta, 100),
                                         b = bounded_central_contacts_long_double(beta, 100);
    ASSERT_EQ(a.size(), b.size()) << beta;
    for (std::size_t k = 0; k < a.size(); ++k) {
      worst_t = std::max({worst_t, std::abs(a[k].start - b[k].start), std::abs(a[k].end - b[k].end)});
      worst_v = std::max(worst_v, std::abs(a[k].normal_velocity - b[k].normal_velocity));
    }
  }
  std::printf("  double vs long double: max |d tau| = %.2e, max |d u0'/V| = %.2e\n", worst_t,
              worst_v);
  EXPECT_LT(worst_t, 1e-12);
  EXPECT_LT(worst_v, 1e-13);
}

TEST(BoundedContacts, Limits) {
  EXPECT_THROW(bounded_central_history(1.0, -1.0), si::SolverError);
  EXPECT_THROW(bounded_central_history(0.0, 10.0), si::SolverError);
  EXPECT_THROW(bounded_central_history(1.0, std::numeric_limits<double>::infinity()),
               si::SolverError);
  // A first contact longer than the interval limit: a clear error, not a hang.
  try {
    bounded_central_history(1e4, 1e3, 20);
    ADD_FAILURE() << "no error";
  } catch (const si::SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("reflection intervals"), std::string::npos) << e.what();
  }
  const BoundedHistory h = bounded_central_history(1.0, 100);
  EXPECT_NO_THROW(h.at(h.tau_stop));
  EXPECT_THROW(h.at(h.tau_stop + 1e-9), si::SolverError);
  // τ_max inside the second contact, in the flight before it, and before the first end.
  {
    const BoundedHistory c = bounded_central_history(1.0, 4.3);
    ASSERT_EQ(c.contacts.size(), 2u);
    EXPECT_FALSE(c.escaped);
    EXPECT_EQ(c.tau_stop, 4.3);
    EXPECT_FALSE(c.contacts[1].ended);
    EXPECT_EQ(c.contacts[1].end, 4.3);
    EXPECT_EQ(c.contacts[1].start, h.contacts[1].start);
    EXPECT_NEAR(c.contacts[1].v_end, h.at(4.3).w_dot, 1e-15);
  }
  {
    const BoundedHistory c = bounded_central_history(1.0, 4.0);
    ASSERT_EQ(c.contacts.size(), 1u);
    EXPECT_FALSE(c.escaped);
    EXPECT_EQ(c.tau_stop, 4.0);
    EXPECT_TRUE(c.contacts[0].ended);
  }
  {
    const BoundedHistory c = bounded_central_history(1.0, 2.5);
    ASSERT_EQ(c.contacts.size(), 1u);
    EXPECT_FALSE(c.contacts[0].ended);
    EXPECT_EQ(c.contacts[0].end, 2.5);
    EXPECT_EQ(c.contacts[0].v_end, bounded_central(1.0, 2.5).w_dot);
  }
}

TEST(BoundedContacts, SolverListsEveryContact) {
  const AnalyticSolver solver;
  // The canonical scene at β = 1: two contacts.
  {
    const si::Outcome o = solver.solve(canonical_bounded(1.0), {});
    const BoundedCentralEnd e = bounded_central_end(1.0);
    EXPECT_TRUE(o.contacts_complete);
    ASSERT_EQ(o.contacts.size(), 2u);
    EXPECT_EQ(o.contacts[0].start, 0.0);
    EXPECT_EQ(o.contacts[0].end, o.contact.duration);
    EXPECT_EQ(o.contacts[0].end, e.tau3);
    EXPECT_EQ(o.contacts[0].normal_velocity, o.contact.normal_velocity);
    EXPECT_NEAR(o.contacts[0].restitution, o.contact.restitution, 1e-15);
    const si::ContactRecord& c = o.contacts[1];
    std::printf("  beta = 1: contact 1 [0, %.15f] u0' = %.15f; contact 2 [%.15f, %.15f] "
                "u0' = %.15f K = %.15f\n",
                o.contacts[0].end, o.contacts[0].normal_velocity, c.start, c.end,
                c.normal_velocity, c.restitution);
    EXPECT_TRUE(c.ended);
    EXPECT_EQ(c.tangential_velocity, 0.0);
    EXPECT_EQ(c.error_estimate, o.accuracy.error_estimate);
    EXPECT_NEAR(c.restitution, c.normal_velocity * c.normal_velocity, 1e-16);
    // Pinned (this code; the checks above are the independent ones).
    EXPECT_NEAR(c.start, 4.249246469884, 1e-11);
    EXPECT_NEAR(c.end, 4.325685511199, 1e-11);
    EXPECT_NEAR(c.normal_velocity, 0.698875581996, 1e-11);
    EXPECT_NEAR(o.contacts[0].normal_velocity, 0.687618939801, 1e-11);
  }
  // Other units: ρ = 2, T = 8 (c = 2), L = 1.5 about x = 3, V = 0.7, β = 3.5: t = τ L/c.
  {
    const double beta = 3.5, V = 0.7, L = 1.5, c = 2.0;
    si::Scene s = canonical_bounded(beta);
    s.string.density = 2;
    s.string.tension = 8;
    s.impactor.mass = 2 * 2 * L * beta;
    s.impactor.position = 3;
    s.string.left_end = 3 - L;
    s.string.right_end = 3 + L;
    s.impactor.normal_speed = V;
    s.run.t_max = 50;
    const si::Outcome o = solver.solve(s, {});
    const BoundedHistory h = bounded_central_history(beta, 50 * c / L);
    ASSERT_EQ(o.contacts.size(), 2u);
    EXPECT_TRUE(o.contacts_complete);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_NEAR(o.contacts[k].start, h.contacts[k].start * L / c, 1e-14);
      EXPECT_NEAR(o.contacts[k].end, h.contacts[k].end * L / c, 1e-14);
      EXPECT_NEAR(o.contacts[k].normal_velocity, V * h.contacts[k].v_end, 1e-15);
      EXPECT_NEAR(o.contacts[k].restitution, h.contacts[k].v_end * h.contacts[k].v_end, 1e-15);
    }
    EXPECT_EQ(o.contacts[0].end, o.contact.duration);
  }
  // t_max inside the second contact: listed as not ended, at t_max.
  {
    const si::Outcome o = solver.solve(canonical_bounded(1.0, 4.3), {});
    ASSERT_EQ(o.contacts.size(), 2u);
    EXPECT_TRUE(o.contacts_complete);
    EXPECT_FALSE(o.contacts[1].ended);
    EXPECT_EQ(o.contacts[1].end, 4.3);
    EXPECT_TRUE(o.contact.ended);
  }
  // t_max before the first end.
  {
    const si::Outcome o = solver.solve(canonical_bounded(5.0, 3.0), {});
    ASSERT_EQ(o.contacts.size(), 1u);
    EXPECT_FALSE(o.contacts[0].ended);
    EXPECT_EQ(o.contacts[0].end, 3.0);
    EXPECT_EQ(o.contacts[0].end, o.contact.duration);
    EXPECT_EQ(o.contacts[0].normal_velocity, o.contact.normal_velocity);
  }
  // One contact only.
  {
    const si::Outcome o = solver.solve(canonical_bounded(2.0), {});
    ASSERT_EQ(o.contacts.size(), 1u);
    EXPECT_TRUE(o.contacts_complete);
    EXPECT_EQ(o.contacts[0].end, o.contact.duration);
  }
  // The infinite string: only the first contact is simulated (contacts left empty).
  {
    const si::Outcome o = solver.solve(central_scene(1.0), {});
    EXPECT_TRUE(o.contacts.empty());
    EXPECT_FALSE(o.contacts_complete);
  }
}

// ---- the field ------------------------------------------------------------------------------

namespace {
// One snapshot per output.snapshot_times entry, output.snapshot_points points across the light
// cone (cut at the ends), at rest on the front; the values checked by `check(t, x, u)`.
template <class Check>
void expect_snapshots(si::Scene s, const std::vector<double>& times, Check&& check) {
  s.output.snapshot_times = times;
  s.output.snapshot_points = 41;
  si::SolverOptions opt;
  EXPECT_TRUE(AnalyticSolver{}.solve(s, opt).snapshots.empty());  // no trace: no field
  opt.record_trace = true;
  const si::Outcome o = AnalyticSolver{}.solve(s, opt);
  ASSERT_EQ(o.snapshots.size(), times.size());
  const double a = wave_speed(s), x0 = s.impactor.position;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const si::Snapshot& sn = o.snapshots[k];
    EXPECT_EQ(sn.t, times[k]);
    ASSERT_EQ(sn.x.size(), 41u);
    ASSERT_EQ(sn.u.size(), 41u);
    const double lo = std::max(x0 - a * sn.t, s.string.left_end.value_or(-1e300));
    const double hi = std::min(x0 + a * sn.t, s.string.right_end.value_or(1e300));
    EXPECT_NEAR(sn.x.front(), lo, 1e-14 * (1 + std::abs(lo)));
    EXPECT_NEAR(sn.x.back(), hi, 1e-14 * (1 + std::abs(hi)));
    // On the front (rounded to within an ulp of it), at rest.
    const double u_scale = s.impactor.normal_speed * mu_of(s);
    EXPECT_NEAR(sn.u.front(), 0.0, 1e-13 * u_scale);
    EXPECT_NEAR(sn.u.back(), 0.0, 1e-13 * u_scale);
    for (std::size_t q = 0; q < sn.x.size(); ++q) check(sn.t, sn.x[q], sn.u[q]);
  }
}
// u at the impact point from the point's own motion (a solve ending at t: its deflection).
double deflection_at(si::Scene s, double t) {
  s.run.t_max = t;
  return AnalyticSolver{}.solve(s, {}).contact.deflection;
}
}  // namespace

TEST(AnalyticField, H0CentralIsTheRetardedDeflection) {
  const si::Scene s = make_scene(1.5, 0, 0, 2.0, 8.0, 3.0);  // a = 2, μ = 3/8
  const double mu = mu_of(s), a = wave_speed(s);
  expect_snapshots(s, {0.0, 0.3, 1.7}, [&](double t, double x, double u) {
    const double sr = std::max(0.0, t - std::abs(x) / a);
    EXPECT_NEAR(u, mu * 1.5 * std::expm1(-sr / mu), 1e-15) << "t = " << t << ", x = " << x;
  });
}

TEST(AnalyticField, H0SkewSolvesTheRetardedTime) {
  si::Scene s = angled_scene(60, 2.0, 8.0, 3.0);
  s.run.t_max = 4.0;
  const double a = wave_speed(s);
  int checked = 0;
  expect_snapshots(s, {0.7, 2.5}, [&](double t, double x, double u) {
    if (std::abs(x) >= a * t) return;
    // s* by bisection on a (t − s) − |x − l(s)|, l from h0_state.
    double lo = 0, hi = t;
    for (int i = 0; i < 60; ++i) {
      const double m = 0.5 * (lo + hi);
      (a * (t - m) - std::abs(x - h0_state(s, m).l) > 0 ? lo : hi) = m;
    }
    EXPECT_NEAR(u, h0_state(s, 0.5 * (lo + hi)).u0, 1e-12) << "t = " << t << ", x = " << x;
    ++checked;
  });
  EXPECT_GT(checked, 50);
}

TEST(AnalyticField, CentralConvolutionGivesThePointAtItsPlace) {
  // ρ = 2, T = 8, m = 3, v1 = 1.5 (μ = 3/8); τ* ≈ 3.885 at β = 1, so the last is after it.
  for (double beta : {0.01, 1.0, 30.0}) {
    const si::Scene s = central_scene(beta, 1.5, 2.0, 8.0, 3.0);
    const double mu = mu_of(s), t_star = mu * central_impact_end(beta).tau_star;
    const std::vector<double> times = {0.2 * t_star, 0.7 * t_star, 1.6 * t_star};
    int at_point = 0;
    expect_snapshots(s, times, [&](double t, double x, double u) {
      EXPECT_TRUE(std::isfinite(u));
      if (std::abs(x) > 1e-12 || t >= t_star) return;
      EXPECT_NEAR(u, deflection_at(s, t), 1e-11 * mu * 1.5) << "beta " << beta << ", t " << t;
      ++at_point;
    });
    EXPECT_EQ(at_point, 2) << "beta " << beta;
  }
}

TEST(AnalyticField, BoundedWavesFromTheMethodOfSteps) {
  // ρ = 2, T = 8 (c = 2), L = 1, x0 = 0.3, β = 1: τ3 ≈ 2.47, t3 = τ3/2; times before and after
  // it, one after the reflections from both ends, one past t_max.
  si::Scene s = bounded_scene(1.0, 1, 2.0, 8.0, 1.0, 0.3, 5.0);
  const double t3 = 0.5 * bounded_central_end(1.0).tau3;
  int at_point = 0;
  expect_snapshots(s, {0.2, 0.9 * t3, 1.5 * t3, 4.0, 9.0}, [&](double t, double x, double u) {
    EXPECT_TRUE(std::isfinite(u));
    if (std::abs(x - 0.3) > 1e-12 || t >= t3) return;
    EXPECT_NEAR(u, deflection_at(s, t), 1e-14) << "t = " << t;
    ++at_point;
  });
  EXPECT_EQ(at_point, 2);
}

// ---- 5. a compliant head (physics.md, "Compliant contact"; analytic.hpp, 4.) -----------------

namespace {

// A compliant central impact without support: F = K δ₊^p (1 + αδ′)₊. Ends: none (infinite),
// or the given ones.
si::Scene compliant_scene(double K, double p, double alpha, double v1 = 1, double rho = 1,
                          double T = 1, double m = 2, double t_max = 100) {
  si::Scene s = make_scene(v1, 0, 0, rho, T, m, t_max);
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = K;
  s.contact.exponent = p;
  s.contact.damping = alpha;
  return s;
}
si::Scene with_ends(si::Scene s, std::optional<double> left, std::optional<double> right,
                    double x0 = 0) {
  s.string.left_end = left;
  s.string.right_end = right;
  s.impactor.position = x0;
  s.impactor.path = si::PathKind::Prescribed;  // the delay ODE's head stays at x0
  return s;
}
// The piano-like case of the issue: a hammer at 0.12 of the length of a C4-like string.
si::Scene piano_scene() {
  si::Scene s;
  s.string.density = 3.934e-3 / 0.62;  // kg/m
  s.string.tension = 670;              // N
  s.string.left_end = 0;
  s.string.right_end = 0.62;           // m
  s.impactor.mass = 2.97e-3;           // kg
  s.impactor.position = 0.12 * 0.62;
  s.impactor.normal_speed = 3;         // m/s
  s.impactor.tangential_speed = 0;
  s.impactor.path = si::PathKind::Prescribed;  // a hammer on its shank: held at x0
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = 4.5e9;         // N/m^2.5
  s.contact.exponent = 2.5;
  s.contact.damping = 0;
  s.run.t_max = 0.05;                  // s
  return s;
}
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
// ∫_0^t f: 61-point Gauss–Kronrod (not adaptive: the integrand may carry the integrator's
// ~1e-14 noise) on pieces halving towards 0, where F ~ t^p is not smooth, and 24 even ones.
template <class F>
double integrate_graded(F f, double t) {
  auto gk = [&](double a, double b) {
    return boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, a, b, 0);
  };
  double s = 0, b = t / 8;
  for (int k = 0; k < 30; ++k, b /= 2) s += gk(b / 2, b);
  for (int i = 0; i < 24; ++i) s += gk(t / 8 + (t - t / 8) * i / 24, t / 8 + (t - t / 8) * (i + 1) / 24);
  return s;
}

}  // namespace

TEST(Compliant, LinearSpringClosedFormIsTheDampedOscillator) {
  // ρ = 2, T = 8 (a = 2, 2ρa = 8), m = 3, v1 = 1.5: ζ = √(3K)/16 for K = 4, 20, 48.
  for (double K : {4.0, 20.0, 48.0}) {
    const si::Scene s = compliant_scene(K, 1, 0, 1.5, 2.0, 8.0, 3.0);
    const double m = 3, Z = 8, v1 = 1.5, w0 = std::sqrt(K / m), zeta = std::sqrt(K * m) / 16;
    EXPECT_NEAR(s.damping_ratio(), zeta, 1e-15);
    const double wd = w0 * std::sqrt(1 - zeta * zeta);
    const CompliantContact c = linear_spring_contact(s);
    ASSERT_TRUE(c.ended);
    EXPECT_EQ(c.end_cause, "compression");
    EXPECT_NEAR(c.end, pi / wd, 1e-14 * c.end);
    EXPECT_NEAR(c.at_end.v, v1 * std::exp(-pi * zeta / std::sqrt(1 - zeta * zeta)), 1e-14 * v1);
    // The ODE it solves, by central differences: m δ″ + (mK/2ρa) δ′ + K δ = 0, and δ′ = −F/2ρa − u0′.
    for (double f : {0.1, 0.37, 0.8}) {
      const double t = f * c.end, h = 1e-5 * c.end;
      const auto sm = linear_spring_state(s, t - h), s0 = linear_spring_state(s, t),
                 sp = linear_spring_state(s, t + h);
      const double dd = (sp.delta - sm.delta) / (2 * h), d2 = (sp.delta - 2 * s0.delta + sm.delta) / (h * h);
      EXPECT_NEAR(m * d2 + (m * K / Z) * dd + K * s0.delta, 0.0, 1e-4 * K * c.max_compression);
      EXPECT_NEAR(s0.delta_dot, -s0.force / Z - s0.v, 1e-14 * v1);
      EXPECT_NEAR((sp.v - sm.v) / (2 * h), s0.force / m, 1e-7 * s0.force / m + 1e-9);
      EXPECT_NEAR((sp.u0 - sm.u0) / (2 * h), s0.v, 1e-8 * v1);
    }
    // The largest compression: δ′ = 0 there.
    EXPECT_NEAR(linear_spring_state(s, c.t_max_compression).delta_dot, 0.0, 1e-14 * v1);
    EXPECT_NEAR(c.max_force, K * c.max_compression, 1e-15 * c.max_force);
  }
}

TEST(Compliant, LinearSpringOdeAgreesWithTheClosedForm) {
  // 4b (Odeint) against 4a for ζ = 0.25, 0.5, 0.79, 0.97, canonical and in other units.
  std::printf("  p = 1, alpha = 0: ODE (tol 1e-13) vs closed form, and the tol 1e-10 run\n");
  for (const bool other_units : {false, true})
    for (double K : {0.5, 2.0, 5.0, 7.5}) {
      si::Scene s = other_units ? compliant_scene(K * 4.5, 1, 0, 1.5, 2.0, 8.0, 3.0)
                                : compliant_scene(K, 1, 0);
      const CompliantContact cf = linear_spring_contact(s);
      const CompliantRun r = compliant_infinite_run(s, 1e-13), r10 = compliant_infinite_run(s, 1e-10);
      ASSERT_TRUE(cf.ended);
      ASSERT_TRUE(r.contact.ended);
      const double v1 = s.impactor.normal_speed;
      const double dt = std::abs(r.contact.end - cf.end) / cf.end;
      const double dv = std::abs(r.contact.at_end.v - cf.at_end.v) / v1;
      const double dt10 = std::abs(r10.contact.end - cf.end) / cf.end;
      const double dv10 = std::abs(r10.contact.at_end.v - cf.at_end.v) / v1;
      std::printf("    zeta %.3f%s: t* %.15g, |dt*|/t* %.1e, |du0'|/v1 %.1e; tol 1e-10: %.1e, %.1e\n",
                  s.damping_ratio(), other_units ? " (rho 2, T 8, m 3)" : "", cf.end, dt, dv, dt10, dv10);
      // t* is only as well conditioned as the end is steep: an error ε in δ moves it by
      // ε/|δ′(t*)| = ε/u0′(t*) (u0′(t*) = 5e-6 v1 at ζ = 0.968).
      EXPECT_LT(dt * cf.end * cf.at_end.v, 1e-12 * v1 * cf.end);
      EXPECT_LT(dt, 1e-12 * std::max(1.0, 0.05 * v1 / cf.at_end.v));
      EXPECT_LT(dv, 1e-12);
      EXPECT_NEAR(r.contact.max_force, cf.max_force, 1e-12 * cf.max_force);
      EXPECT_NEAR(r.contact.max_compression, cf.max_compression, 1e-12 * cf.max_compression);
      EXPECT_NEAR(r.contact.at_end.u0, cf.at_end.u0, 1e-12 * v1 * cf.end);
      EXPECT_EQ(r.contact.end_cause, "compression");
      // The estimate the solver would report (the difference of the two tolerances) is above
      // the real error of the 1e-13 run.
      EXPECT_GE(std::max(1e-12, std::abs(r10.contact.end - r.contact.end) / cf.end), dt);
      EXPECT_GE(std::max(1e-12, std::abs(r10.contact.at_end.v - r.contact.at_end.v) / v1), dv);
      for (int i = 1; i < 10; ++i) {
        const double t = cf.end * i / 10;
        const CompliantState a = linear_spring_state(s, t), b = r.state(t);
        EXPECT_NEAR(b.delta, a.delta, 1e-12 * cf.max_compression);
        EXPECT_NEAR(b.v, a.v, 1e-12 * v1);
        EXPECT_NEAR(b.string_energy, a.string_energy, 1e-12 * 0.5 * s.impactor.mass * v1 * v1);
      }
    }
}

TEST(Compliant, OverdampedLinearSpringNeverLetsGo) {
  // ζ = 1 (K = 8) and ζ = 1.5 (K = 18) in canonical units: the contact never ends.
  for (double K : {8.0, 18.0}) {
    si::Scene s = compliant_scene(K, 1, 0, 1, 1, 1, 2, 30);
    EXPECT_GE(s.damping_ratio(), 1.0);
    EXPECT_TRUE(s.contact_never_ends());
    const si::Outcome o = AnalyticSolver{}.solve(s, {});
    EXPECT_FALSE(o.contact.ended);
    EXPECT_EQ(o.contact.end_reason, "t_max");
    EXPECT_EQ(o.contact.duration, 30.0);
    EXPECT_EQ(o.cost.path, "compliant-spring-closed-form");
    const CompliantState e = linear_spring_state(s, 30);
    EXPECT_GT(e.delta, 0.0);  // still pressed
    EXPECT_LT(e.v, 0.0);      // the head still moving in, ever slower
    EXPECT_NEAR(o.contact.normal_velocity, e.v, 1e-15);
    EXPECT_NEAR(o.contact.deflection, e.u0, 1e-14);
    // The ODE path agrees, and does not end either, up to t_max = 10.
    s.run.t_max = 10;
    const CompliantRun r = compliant_infinite_run(s);
    EXPECT_FALSE(r.contact.ended);
    EXPECT_EQ(r.contact.end, 10.0);
    EXPECT_NEAR(r.contact.at_end.v, linear_spring_state(s, 10).v, 1e-12);
    EXPECT_NEAR(r.contact.at_end.delta, linear_spring_state(s, 10).delta, 1e-12 * r.contact.max_compression);
    // Run long enough, the ODE path's compression decays to its noise: refused, or not ended;
    // never an end reported.
    s.run.t_max = 200;
    try {
      EXPECT_FALSE(compliant_infinite_run(s).contact.ended);
    } catch (const si::SolverError& e) {
      EXPECT_NE(std::string(e.what()).find("overdamped"), std::string::npos) << e.what();
    }
  }
  // With damping (α > 0) too: the ODE path decays towards rest and never lets go (its
  // linearisation at rest is the same oscillator); the state at t_max, not ended.
  {
    const si::Scene d = compliant_scene(18, 1, 0.5, 1, 1, 1, 2, 60);
    const si::Outcome o = AnalyticSolver{}.solve(d, {});
    EXPECT_EQ(o.cost.path, "compliant-infinite-odeint");
    EXPECT_FALSE(o.contact.ended);
    EXPECT_EQ(o.contact.end_reason, "t_max");
    EXPECT_EQ(o.contact.duration, 60.0);
    EXPECT_LT(std::abs(o.contact.normal_velocity), 1e-12);  // at rest, to the noise
    EXPECT_LT(o.accuracy.error_estimate, 1e-9);
  }
  // Just below ζ = 1 the contact ends, late.
  const si::Scene s = compliant_scene(7.9, 1, 0, 1, 1, 1, 2, 1000);
  EXPECT_FALSE(s.contact_never_ends());
  EXPECT_TRUE(AnalyticSolver{}.solve(s, {}).contact.ended);
}

TEST(Compliant, ElasticEnergyBalance) {
  // α = 0: ½ m u0′² + K δ^(p+1)/(p+1) + ∫ F (−w′) dt = ½ m v1², the string's share computed here
  // by quadrature of F²/(2ρa) (infinite string) and of F (−w′) = −F (δ′ + u0′) (fixed ends).
  for (double p : {1.5, 2.5}) {
    {
      const si::Scene s = compliant_scene(5, p, 0, 1.5, 2.0, 8.0, 3.0);
      const CompliantRun r = compliant_infinite_run(s);
      const double E0 = 0.5 * 3 * 1.5 * 1.5, Z = 8;
      for (double f : {0.3, 0.7, 1.0}) {
        const double t = f * r.contact.end;
        const CompliantState st = r.state(t);
        const double Es = integrate_graded([&](double x) { const double F = r.state(x).force; return F * F / Z; }, t);
        const double E = 0.5 * 3 * st.v * st.v + compliant_potential(s.contact, st.delta) + Es;
        EXPECT_NEAR(E, E0, 1e-10 * E0) << "p " << p << " t " << t;
        EXPECT_NEAR(st.string_energy, Es, 1e-10 * E0);
        EXPECT_EQ(st.energy_lost, 0.0);
      }
    }
    {
      si::Scene s = with_ends(compliant_scene(50, p, 0, 1, 1, 1, 2, 30), -0.7, 1.9);
      const CompliantHistory h = compliant_history(s, 30);
      ASSERT_FALSE(h.panel_list.empty());
      const double E0 = 1;
      double Es = 0;
      for (const auto& pn : h.panel_list) {  // piecewise: the panels end at every breakpoint
        if (!pn.contact) continue;
        Es += boost::math::quadrature::gauss_kronrod<double, 61>::integrate(
            [&](double x) { const CompliantState st = h.at(x); return -st.force * (st.delta_dot + st.v); },
            pn.a, pn.b, 0);
      }
      const CompliantState e = h.at(h.t_stop);
      EXPECT_NEAR(0.5 * 2 * e.v * e.v + compliant_potential(s.contact, e.delta) + Es, E0, 1e-10)
          << "p " << p;
      EXPECT_NEAR(e.string_energy, Es, 1e-10);
    }
  }
}

TEST(Compliant, DampedEnergyBalance) {
  // α > 0: the head's loss ∫ K δ^p α δ′² dt closes the balance; computed here by quadrature.
  for (double alpha : {0.3, 2.0}) {
    const si::Scene s = compliant_scene(5, 1.5, alpha);
    const CompliantRun r = compliant_infinite_run(s);
    ASSERT_TRUE(r.contact.ended);
    const double te = r.contact.end, K = 5, Z = 2;
    const double lost = integrate_graded([&](double x) {
      const CompliantState st = r.state(x);
      return K * std::pow(std::max(st.delta, 0.0), 1.5) * alpha * st.delta_dot * st.delta_dot;
    }, te);
    const double Es = integrate_graded([&](double x) { const double F = r.state(x).force; return F * F / Z; }, te);
    EXPECT_GT(lost, 1e-3);
    EXPECT_NEAR(r.contact.energy_lost, lost, 1e-10);
    const CompliantState e = r.contact.at_end;
    EXPECT_NEAR(0.5 * 2 * e.v * e.v + Es + lost, 1.0, 1e-10) << "alpha " << alpha;
    // The law: F = K δ^p (1 + α δ′) at every point of the contact.
    for (double f : {0.2, 0.5, 0.9}) {
      const CompliantState st = r.state(f * te);
      EXPECT_NEAR(st.force, K * std::pow(st.delta, 1.5) * (1 + alpha * st.delta_dot), 1e-13);
    }
    // Through the solver: the summary's loss, and the trace's balance.
    si::SolverOptions opt;
    opt.record_trace = true;
    const si::Outcome o = AnalyticSolver{}.solve(s, opt);
    ASSERT_TRUE(o.contact.energy_lost);
    EXPECT_NEAR(*o.contact.energy_lost, lost, 1e-10);
    EXPECT_LT(o.contact.restitution, 1 - lost + 1e-10);
  }
}

TEST(Compliant, BoundedEqualsInfiniteUntilTheFirstReflection) {
  // Ends at −0.7 and 1.9: the reflections reach the point at 1.4 and 3.8; the contact lasts ~3.
  for (double p : {1.0, 2.5}) {
    const si::Scene inf = compliant_scene(5, p, 0.2);
    const si::Scene bnd = with_ends(inf, -0.7, 1.9);
    const CompliantRun r = compliant_infinite_run(inf);
    const CompliantHistory h = compliant_history(bnd, 50);
    ASSERT_EQ(h.images.front().delay, 1.4);
    EXPECT_NEAR(h.images[1].delay, 3.8, 1e-15);
    ASSERT_GT(r.contact.end, 1.8);
    double before = 0, after = 0;
    for (int i = 1; i <= 40; ++i) {
      const double t = 1.4 * i / 40;
      const CompliantState a = r.state(t), b = h.at(t);
      before = std::max({before, std::abs(a.delta - b.delta) / r.contact.max_compression,
                         std::abs(a.v - b.v), std::abs(a.force - b.force) / r.contact.max_force});
    }
    for (double t : {1.6, 1.8}) {
      const CompliantState a = r.state(t), b = h.at(t);
      after = std::max(after, std::abs(a.v - b.v));
    }
    std::printf("  p %g: bounded vs infinite, t < 1.4: %.1e; t = 1.6, 1.8: %.1e\n", p, before, after);
    EXPECT_LT(before, 1e-11);
    EXPECT_GT(after, 1e-3);
    EXPECT_GT(std::abs(h.contacts.front().end - r.contact.end), 1e-3);
    // A single end at −0.7: the same until 1.4, then only that reflection.
    const si::Scene half = with_ends(inf, -0.7, std::nullopt);
    const CompliantHistory hh = compliant_history(half, 50);
    ASSERT_EQ(hh.images.size(), 1u);
    EXPECT_EQ(hh.images.front().sign, -1.0);
    EXPECT_NEAR(hh.at(1.2).v, r.state(1.2).v, 1e-11);
    EXPECT_GT(std::abs(hh.at(1.8).v - r.state(1.8).v), 1e-3);
    for (double t : {1.8, 2.5, 3.7})  // the far end's reflection comes at 3.8
      EXPECT_NEAR(hh.at(t).v, h.at(t).v, 1e-11);
  }
}

TEST(Compliant, BoundedRigidLimit) {
  // The middle of a fixed–fixed string on [−1, 1] (β = m/(2ρL) = 1), p = 1, K → ∞: the contact
  // time and exit velocity approach the rigid method of steps (3.) like 1/K.
  si::Scene rigid = make_scene(1, 0, 0, 1, 1, 2, 40);
  rigid.string.left_end = -1;
  rigid.string.right_end = 1;
  const si::Outcome ro = AnalyticSolver{}.solve(rigid, {});
  ASSERT_TRUE(ro.contact.ended);
  ASSERT_EQ(ro.contacts.size(), 2u);
  std::printf("  rigid: t* = %.12f, u0'(t*) = %.12f; second contact [%.9f, %.9f]\n",
              ro.contact.duration, ro.contact.normal_velocity, ro.contacts[1].start, ro.contacts[1].end);
  std::printf("  %8s %16s %12s %16s %12s %12s\n", "K", "t*", "t*-t3", "u0'(t*)", "du0'", "estimate");
  double prev_dt = 0, prev_dv = 0;
  for (double K : {1e2, 1e3, 1e4, 1e5}) {
    si::Scene s = rigid;
    s.contact.law = si::ContactLaw::Hertz;
    s.contact.stiffness = K;
    s.contact.exponent = 1;
    const si::Outcome o = AnalyticSolver{}.solve(s, {});
    ASSERT_TRUE(o.contact.ended);
    const double dt = o.contact.duration - ro.contact.duration;
    const double dv = o.contact.normal_velocity - ro.contact.normal_velocity;
    std::printf("  %8.0e %16.12f %12.4e %16.12f %12.4e %12.1e\n", K, o.contact.duration, dt,
                o.contact.normal_velocity, dv, o.accuracy.error_estimate);
    EXPECT_GT(dt, 0.0);  // the spring lengthens the contact
    EXPECT_GT(dv, 0.0);
    EXPECT_LT(std::abs(dt), 2.0 / K);
    EXPECT_LT(std::abs(dv), 2.0 / K);
    if (prev_dt != 0) {  // 1/K: each decade a tenth
      EXPECT_NEAR(prev_dt / dt, 10.0, 1.0);
      EXPECT_NEAR(prev_dv / dv, 10.0, 1.0);
    }
    if (K >= 1e3) {  // the second contact too
      ASSERT_EQ(o.contacts.size(), 2u);
      EXPECT_LT(std::abs(o.contacts[1].start - ro.contacts[1].start), 30.0 / K);
      EXPECT_LT(std::abs(o.contacts[1].end - ro.contacts[1].end), 30.0 / K);
    }
    prev_dt = dt;
    prev_dv = dv;
  }
}

TEST(Compliant, PianoLikeCase) {
  // The case (SI units): the first contact's duration and force as the model gives
  // them (no string stiffness, no felt losses).
  const si::Scene s = piano_scene();
  EXPECT_TRUE(AnalyticSolver{}.supports(s));
  si::SolverOptions opt;
  opt.record_trace = true;
  const auto t0 = std::chrono::steady_clock::now();
  const si::Outcome o = AnalyticSolver{}.solve(s, opt);
  const double wall = seconds_since(t0);
  ASSERT_TRUE(o.contact.ended);
  ASSERT_TRUE(o.contact.max_force && o.contact.max_compression && o.contact.energy_lost);
  std::printf("  piano-like: contact %.6f ms, max force %.6f N, max compression %.6f mm, "
              "u0'(t*) %.6f m/s, restitution %.6f, %zu contact(s), estimate %.1e, %.3f s\n",
              1e3 * o.contact.duration, *o.contact.max_force, 1e3 * *o.contact.max_compression,
              o.contact.normal_velocity, o.contact.restitution, o.contacts.size(),
              o.accuracy.error_estimate, wall);
  EXPECT_GT(o.contact.duration, 0.5e-3);
  EXPECT_LT(o.contact.duration, 5e-3);
  EXPECT_NEAR(o.contact.duration, 2.003436e-3, 1e-8);  // this model's number
  EXPECT_NEAR(*o.contact.max_force, 14.2375, 1e-3);
  EXPECT_GT(*o.contact.max_compression, 0.0);
  EXPECT_EQ(*o.contact.energy_lost, 0.0);
  EXPECT_GT(o.contact.restitution, 0.0);
  EXPECT_LT(o.contact.restitution, 1.0);
  EXPECT_LT(o.accuracy.error_estimate, 1e-9);
  EXPECT_EQ(o.cost.path, "compliant-images-method-of-steps");
  EXPECT_TRUE(o.contacts_complete);
  ASSERT_FALSE(o.contacts.empty());
  EXPECT_EQ(o.contacts.front().end, o.contact.duration);
  // The reflection from the near end (2 × 0.0744 m at a = 325 m/s: 0.458 ms) arrives well
  // inside the contact, several times.
  const double a = std::sqrt(670 / s.string.density);
  EXPECT_GT(o.contact.duration, 4 * 2 * 0.0744 / a);
  // The trace: F from 0 to 0 through its maximum, δ alongside, the energy balance.
  const si::Trace& tr = o.trace;
  ASSERT_EQ(tr.compression.size(), tr.t.size());
  EXPECT_EQ(tr.contact_force.front(), 0.0);
  EXPECT_EQ(tr.contact_force.back(), 0.0);
  EXPECT_EQ(tr.compression.back(), 0.0);
  const double E0 = 0.5 * s.impactor.mass * 9;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    EXPECT_LE(tr.contact_force[i], *o.contact.max_force * (1 + 1e-12));
    EXPECT_LE(tr.compression[i], *o.contact.max_compression * (1 + 1e-12));
    EXPECT_GE(tr.contact_force[i], 0.0);
    EXPECT_NEAR(tr.contact_force[i], s.contact.stiffness * std::pow(std::max(tr.compression[i], 0.0), 2.5),
                1e-9 * *o.contact.max_force);
    EXPECT_GE(tr.string_energy[i], -1e-12 * E0);
  }
  // In canonical units (as the registry calls it), converted back: the same numbers.
  si::UnitScales u;
  si::Outcome oc = AnalyticSolver{}.solve(si::to_canonical(s, u), {});
  si::from_canonical(oc, u);
  EXPECT_NEAR(oc.contact.duration, o.contact.duration, 1e-11 * o.contact.duration);
  EXPECT_NEAR(*oc.contact.max_force, *o.contact.max_force, 1e-10 * *o.contact.max_force);
  EXPECT_NEAR(oc.contact.normal_velocity, o.contact.normal_velocity, 1e-10 * 3);
  EXPECT_LT(wall, 0.25);  // ~0.01 s measured
}

TEST(Compliant, ErrorEstimateCoversTheError) {
  // Against runs at tolerance 1e-15: the solver's estimate (its 1e-13 run against 1e-10) is
  // never below the difference.
  struct Case {
    const char* name;
    si::Scene scene;
  };
  const std::vector<Case> cases = {
      {"infinite p 1.5", compliant_scene(5, 1.5, 0)},
      {"infinite p 2.5 alpha 0.5", compliant_scene(50, 2.5, 0.5)},
      {"infinite p 1.5 rho 2 T 8 m 3", compliant_scene(20, 1.5, 0, 1.5, 2, 8, 3)},
      {"ends -0.7, 1.9, p 1", with_ends(compliant_scene(5, 1, 0.2), -0.7, 1.9)},
      {"ends -1, 1, p 1.5", with_ends(compliant_scene(50, 1.5, 0, 1, 1, 1, 2, 40), -1, 1)},
      {"piano", piano_scene()},
  };
  for (const Case& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome o = AnalyticSolver{}.solve(c.scene, {});
    const double wall = seconds_since(t0);
    const bool bounded = !c.scene.string.infinite();
    const CompliantContact ref = bounded ? compliant_history(c.scene, c.scene.run.t_max, 1e-15).contacts.front()
                                         : compliant_infinite_run(c.scene, 1e-15).contact;
    const double v1 = c.scene.impactor.normal_speed;
    const double err = std::max({std::abs(o.contact.duration - ref.end) / ref.end,
                                 std::abs(o.contact.normal_velocity - ref.at_end.v) / v1,
                                 std::abs(*o.contact.max_force - ref.max_force) / ref.max_force});
    std::printf("  %-30s t* %.15g error vs 1e-15 %.1e, estimate %.1e (%s), %.3f s\n", c.name,
                o.contact.duration, err, o.accuracy.error_estimate, o.accuracy.method.c_str(), wall);
    EXPECT_TRUE(o.contact.ended) << c.name;
    EXPECT_LE(err, o.accuracy.error_estimate) << c.name;
    EXPECT_LT(o.accuracy.error_estimate, 1e-8) << c.name;
    EXPECT_LT(wall, 0.25) << c.name;  // "well under 0.1 s": measured 0.001-0.03 s
  }
}

TEST(Compliant, EveryContactOnABoundedString) {
  // K = 1e3 on [−1, 1] (as the rigid case): the string catches the head again; the flight between.
  si::Scene s = with_ends(compliant_scene(1e3, 1, 0, 1, 1, 1, 2, 40), -1, 1);
  const CompliantHistory h = compliant_history(s, 40);
  ASSERT_EQ(h.contacts.size(), 2u);
  EXPECT_TRUE(h.escaped);
  EXPECT_LT(h.t_stop, 40.0);
  const CompliantContact &c1 = h.contacts[0], &c2 = h.contacts[1];
  EXPECT_TRUE(c1.ended && c2.ended);
  EXPECT_GT(c2.start, c1.end + 0.5);
  EXPECT_EQ(c2.at_start.delta, 0.0);
  EXPECT_GT(c2.at_start.delta_dot, 0.0);  // the string comes at the head
  // The flight: u0′ constant, F = 0, δ < 0.
  for (double f : {0.2, 0.5, 0.8}) {
    const CompliantState st = h.at(c1.end + f * (c2.start - c1.end));
    EXPECT_EQ(st.force, 0.0);
    EXPECT_FALSE(st.contact);
    EXPECT_LT(st.delta, 0.0);
    EXPECT_NEAR(st.v, c1.at_end.v, 1e-13);
  }
  // The energy is kept through the flight and the second contact (α = 0).
  for (double t : {c1.end, 0.5 * (c1.end + c2.start), 0.5 * (c2.start + c2.end), c2.end}) {
    const CompliantState st = h.at(t);
    EXPECT_NEAR(0.5 * 2 * st.v * st.v + compliant_potential(s.contact, st.delta) + st.string_energy, 1.0, 1e-12);
  }
  // The string's displacement at the point, from the image sum, is the head's w = u0 + δ.
  for (double t : {0.7, 2.5, 3.9, 4.3}) EXPECT_NEAR(h.displacement(0, t), h.at(t).w(), 1e-12);
  EXPECT_NEAR(h.displacement(-1, 3.3), 0.0, 1e-15);  // the fixed ends
  EXPECT_NEAR(h.displacement(1, 3.3), 0.0, 1e-15);
  // Through the solver: both listed, complete; the first is the summary.
  si::SolverOptions opt;
  const si::Outcome o = AnalyticSolver{}.solve(s, opt);
  ASSERT_EQ(o.contacts.size(), 2u);
  EXPECT_TRUE(o.contacts_complete);
  EXPECT_EQ(o.contacts[0].end, o.contact.duration);
  EXPECT_NEAR(o.contacts[1].start, c2.start, 1e-12);
  EXPECT_NEAR(o.contacts[1].end, c2.end, 1e-12);
  EXPECT_GT(o.contacts[1].error_estimate, 0.0);
  EXPECT_LT(o.contacts[1].error_estimate, 1e-8);
  opt.first_contact_only = true;
  const si::Outcome f = AnalyticSolver{}.solve(s, opt);
  EXPECT_TRUE(f.contacts.empty());
  EXPECT_EQ(f.contact.duration, o.contact.duration);
}

TEST(Compliant, SupportsCentralImpactsWithoutSupport) {
  const AnalyticSolver a;
  EXPECT_TRUE(AnalyticSolver::traits().compliant_contact);
  EXPECT_TRUE(a.supports(compliant_scene(5, 1.5, 0)));                             // infinite
  EXPECT_TRUE(a.supports(compliant_scene(5, 1, 0)));                               // 4a
  EXPECT_TRUE(a.supports(with_ends(compliant_scene(5, 2, 0.1), -0.2, 3.0, 0.0)));  // anywhere
  EXPECT_TRUE(a.supports(with_ends(compliant_scene(5, 2, 0.1), std::nullopt, 3.0)));  // one end
  si::Scene k = compliant_scene(5, 1.5, 0);
  k.string.support_stiffness = 1;
  const si::Support no_k = a.supports(k);
  EXPECT_FALSE(no_k);
  EXPECT_NE(no_k.reason.find("elastic support"), std::string::npos) << no_k.reason;
  EXPECT_THROW(a.solve(k, {}), si::SolverError);
  si::Scene skew = compliant_scene(5, 1.5, 0);
  skew.impactor.tangential_speed = 0.3;
  const si::Support no_s = a.supports(skew);
  EXPECT_FALSE(no_s);
  EXPECT_NE(no_s.reason.find("skew"), std::string::npos) << no_s.reason;
  si::Scene outside = with_ends(compliant_scene(5, 1.5, 0), 0.5, 3.0, 0.0);
  EXPECT_FALSE(a.supports(outside));
  // The paths and methods.
  EXPECT_EQ(a.settings(compliant_scene(5, 1, 0), {}).path, "compliant-spring-closed-form");
  EXPECT_EQ(a.settings(compliant_scene(5, 1.5, 0), {}).path, "compliant-infinite-odeint");
  EXPECT_EQ(a.settings(with_ends(compliant_scene(5, 1, 0), -1, 1), {}).path,
            "compliant-images-method-of-steps");
  // A rigid scene is untouched: the same answer as before (the central-impact contour).
  EXPECT_EQ(a.settings(central_scene(1.0), {}).path, "central-laplace-contour");
}

TEST(Compliant, SolverTraceSummaryAndField) {
  // 4b in other units (ρ = 2, T = 8, m = 3, v1 = 1.5): the summary, the trace, the snapshots.
  si::Scene s = compliant_scene(20, 1.5, 0.4, 1.5, 2.0, 8.0, 3.0);
  s.output.snapshot_times = {0.3, 1.0, 4.0};
  s.output.snapshot_points = 41;
  si::SolverOptions opt;
  opt.record_trace = true;
  const si::Outcome o = AnalyticSolver{}.solve(s, opt);
  const CompliantRun r = compliant_infinite_run(s);
  ASSERT_TRUE(o.contact.ended);
  EXPECT_EQ(o.contact.end_reason, "force_zero");
  EXPECT_EQ(o.contact.duration, r.contact.end);
  EXPECT_EQ(*o.contact.max_force, r.contact.max_force);
  EXPECT_EQ(*o.contact.max_compression, r.contact.max_compression);
  EXPECT_EQ(*o.contact.energy_lost, r.contact.energy_lost);
  EXPECT_GT(*o.contact.energy_lost, 0.0);
  EXPECT_NEAR(o.contact.restitution, std::pow(r.contact.at_end.v / 1.5, 2), 1e-15);
  EXPECT_EQ(o.cost.path, "compliant-infinite-odeint");
  EXPECT_NE(o.accuracy.method.find("1e-10"), std::string::npos);
  EXPECT_LT(o.diagnostics.energy_drift, 1e-11);
  const si::Trace& tr = o.trace;
  ASSERT_EQ(tr.t.size(), 201u);
  ASSERT_EQ(tr.compression.size(), 201u);
  EXPECT_EQ(tr.t.back(), o.contact.duration);
  const double E0 = 0.5 * 3 * 1.5 * 1.5;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    const CompliantState st = r.state(tr.t[i]);
    EXPECT_NEAR(tr.compression[i], st.delta, 1e-15 + 1e-13 * r.contact.max_compression);
    EXPECT_NEAR(tr.contact_force[i], st.force, 1e-13 * r.contact.max_force);
    EXPECT_NEAR(tr.point_energy[i], 0.5 * 3 * tr.u0_dot[i] * tr.u0_dot[i], 1e-15);
    // string_energy = E0 − ½ m u0′² − K δ^(p+1)/(p+1) − the energy lost so far = ∫ F²/(2ρa).
    EXPECT_NEAR(tr.string_energy[i], st.string_energy, 1e-10 * E0);
    EXPECT_EQ(tr.l_dot[i], 0.0);
  }
  // u(x, t) = w(t − |x − x0|/a) on the infinite string.
  ASSERT_EQ(o.snapshots.size(), 3u);
  for (const si::Snapshot& sn : o.snapshots)
    for (std::size_t q = 0; q < sn.x.size(); q += 5) {
      const double sr = sn.t - std::abs(sn.x[q]) / 2;
      EXPECT_NEAR(sn.u[q], sr > 0 ? r.state(sr).w() : 0.0, 1e-12) << sn.t << " " << sn.x[q];
    }
  // Bounded: u(x0, t) = w(t), u = 0 at the ends.
  si::Scene b = with_ends(compliant_scene(50, 2.5, 0), -0.7, 1.9);
  b.run.t_max = 20;
  b.output.snapshot_times = {0.5, 2.0, 25.0};
  b.output.snapshot_points = 27;  // x0 = 0 is a node: −0.7 + 26 × 0.1
  const si::Outcome ob = AnalyticSolver{}.solve(b, opt);
  const CompliantHistory hb = compliant_history(b, 20);
  ASSERT_EQ(ob.snapshots.size(), 3u);
  int at_point = 0, at_end = 0;
  for (const si::Snapshot& sn : ob.snapshots) {
    for (std::size_t q = 0; q < sn.x.size(); ++q) {
      if (std::abs(sn.x[q]) < 1e-12 && sn.t <= hb.t_stop) {
        EXPECT_NEAR(sn.u[q], hb.at(sn.t).w(), 1e-12);
        ++at_point;
      }
      if (std::abs(sn.x[q] + 0.7) < 1e-12 || std::abs(sn.x[q] - 1.9) < 1e-12) {
        EXPECT_NEAR(sn.u[q], 0.0, 1e-14);
        ++at_end;
      }
    }
  }
  EXPECT_GE(at_point, 2);  // x0 at 0.5 and 2.0 (25 is past the escape or t_max)
  EXPECT_EQ(at_end, 4);    // both ends at 2.0 and 25
}
