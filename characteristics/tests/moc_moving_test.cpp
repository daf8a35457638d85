// Tests of moc's moving loads (moc.hpp, MOVING LOADS; issue 28): a massless force moving at
// v < a on the infinite Klein–Gordon string against the exact deflection under the load
// (validation/exact/moving_load.hpp); a guided rigid mass moving at v, which is exactly the
// central impact with β → βγ, γ = √(1 − v²/a²); a weighted mass on the unsupported string
// (closed form); the moving oscillator (a held linear spring) at h = 0 against Boost.Odeint;
// the measured order, the energy balance with the work of P and of the guide, the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <boost/numeric/odeint.hpp>

#include "characteristics/moc.hpp"
#include "core/units.hpp"
#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_load.hpp"

namespace si = stringimpact;
using si::characteristics::moc_run;
using si::characteristics::MocSolver;

namespace {

// A canonical string (ρ = T = 1, a = 1) with support k and a guided point at speed v.
si::Scene guided(double k, double v, double t_max) {
  si::Scene s;
  s.string.density = 1;
  s.string.tension = 1;
  s.string.support_stiffness = k;
  s.impactor.mass = 2;
  s.impactor.form = si::VelocityForm::Components;
  s.impactor.path = si::PathKind::Prescribed;
  s.impactor.normal_speed = 1;
  s.impactor.tangential_speed = v;
  s.run.t_max = t_max;
  return s;
}

// A massless force P = 1 at speed v on a string with h = √k (scene units: ρ = T = 1).
si::Scene massless(double h, double v, double t_max) {
  si::Scene s = guided(h * h, v, t_max);
  s.impactor.mass = 0;
  s.impactor.normal_speed = 0;
  s.impactor.force = 1;
  return s;
}

si::Outcome solve(const si::Scene& s, double tol) {
  si::SolverOptions o;
  o.tol = tol;
  return MocSolver{}.solve(s, o);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// A massless force moving at v on the infinite string: u(l(t), t) = −(P/2ρa) ∫_0^t J0(hγs) ds
// exactly. Scene units (h = 0.1, 1, 10, t_max = 10) go to the canonical ones (time 1/h) as the
// registry does; the driver's relative error of u0 is |Δu0|/(V t_max), V = max(|v|, P/2ρa).
TEST(MocMovingForce, MatchesTheExactDeflectionUnderTheLoad) {
  for (double v : {0.2, 0.5, 0.9}) {
    for (double h : {0.1, 1.0, 10.0}) {
      const si::Scene user = massless(h, v, 10);
      si::UnitScales u;
      const si::Scene c = si::to_canonical(user, u);
      ASSERT_TRUE(MocSolver{}.supports(c).ok) << MocSolver{}.supports(c).reason;
      const auto t0 = std::chrono::steady_clock::now();
      const si::Outcome o = solve(c, 1e-6);
      const double secs = seconds_since(t0);
      si::validation::MovingForce mf;
      mf.support = 1;  // canonical: k = 1 (time unit 1/h)
      mf.speed = v;
      const double tc = c.run.t_max;
      const double ref = si::validation::moving_force_deflection(mf, tc);
      const double V = std::max(v, 0.5);
      // u0' = −(P/2ρa) J0(hγ t): the driver's relative error of u0' is |Δu0'|/V.
      const double vref = -0.5 * std::cyl_bessel_j(0.0, std::sqrt(1 - v * v) * tc);
      const double err = std::max(std::abs(o.contact.deflection - ref) / (V * tc),
                                  std::abs(o.contact.normal_velocity - vref) / V);
      std::printf("massless v %.1f h %-4g (t = %g/h): u0 %.12f exact %.12f u0' %.3e exact %.3e "
                  "err %.2e est %.2e %.3f s\n",
                  v, h, tc, o.contact.deflection, ref, o.contact.normal_velocity, vref, err,
                  o.accuracy.error_estimate, secs);
      EXPECT_FALSE(o.contact.ended);
      EXPECT_EQ(o.contact.end_reason, "t_max");
      EXPECT_LE(err, o.accuracy.error_estimate);
      EXPECT_LE(o.accuracy.error_estimate, 1e-6);
      // K = (u0'² + l'²)/V0², V0 = |v| (v1 = 0): finite, never NaN.
      EXPECT_TRUE(std::isfinite(o.contact.restitution));
      ASSERT_TRUE(o.contact.max_force && o.contact.min_force && o.contact.max_deflection);
      EXPECT_NEAR(*o.contact.max_force, 1.0, 1e-12);
      EXPECT_NEAR(*o.contact.min_force, 1.0, 1e-12);
      // The largest deflection: at t_max while ∫J0 still rises (h t_max ≤ γ j0,1), else at
      // the first zero of J0(γ h t), where −∫J0 peaks (the answer's samples, refined on their
      // interpolant; not covered by the estimate: within 1e-6 here).
      const double j01 = 2.404825557695773, gam = std::sqrt(1 - v * v);
      const double t_peak = std::min(tc, j01 / gam);
      const double dref = si::validation::moving_force_deflection(mf, t_peak);
      EXPECT_NEAR(*o.contact.max_deflection, dref, 1e-6 * std::abs(dref));
      ASSERT_TRUE(o.contact.steady_state_deflection);
      EXPECT_NEAR(*o.contact.steady_state_deflection,
                  si::validation::moving_force_steady_deflection(mf), 1e-15);
      EXPECT_TRUE(std::isfinite(o.diagnostics.energy_drift));
      EXPECT_LT(o.diagnostics.energy_drift, 1e-3);
    }
  }
}

// The raw scheme's order on the massless force (h = 1, v = 0.5, t = 5): the errors against
// the exact deflection fall by 4 a halving (and the energy residual is second order too).
TEST(MocMovingForce, ConvergesAtSecondOrder) {
  const si::Scene c = massless(1, 0.5, 5);
  si::validation::MovingForce mf;
  mf.support = 1;
  mf.speed = 0.5;
  const double ref = si::validation::moving_force_deflection(mf, 5);
  double prev = 0, prev_e = 0;
  for (int n : {16, 32, 64, 128}) {
    const auto r = moc_run(c, 1.0 / n);
    const double err = std::abs(r.end.u0 - ref);
    if (prev > 0) {
      const double order = std::log2(prev / err), order_e = std::log2(prev_e / r.energy_drift);
      std::printf("massless order n %d: err %.3e order %.3f energy %.2e order %.3f\n", n, err,
                  order, r.energy_drift, order_e);
      EXPECT_NEAR(order, 2.0, 0.05);
      EXPECT_NEAR(order_e, 2.0, 0.2);
    }
    prev = err;
    prev_e = r.energy_drift;
  }
}

// h = 0: the string under the load moves with w' = −P/(2ρa) from the first instant: the field
// part is exact, so is the trapezoidal point (u0 linear): exact to rounding.
TEST(MocMovingForce, ExactWithoutASupport) {
  for (double v : {0.0, 0.5, -0.9}) {
    const si::Scene c = massless(0, v, 7);
    const si::Outcome o = solve(c, 1e-8);
    EXPECT_NEAR(o.contact.deflection, -0.5 * 7, 1e-12) << v;
    EXPECT_NEAR(o.contact.normal_velocity, -0.5, 1e-12) << v;
    EXPECT_NEAR(o.contact.slide, v * 7, 1e-12) << v;
  }
}

// A rigid mass guided at v (P = 0, lift-off) is the central impact with β → βγ: under the load
// the string's impulse response is J0(hγs)/(2ρa). moc against moc (the central scene with
// k γ²) and against analytic's central_impact_end(βγ).
TEST(MocMovingMass, IsTheCentralImpactWithBetaGamma) {
  for (double v : {0.3, 0.6, 0.9}) {
    const double beta = 1, gam = std::sqrt(1 - v * v);
    const si::Scene moving = guided(beta * beta, v, 1000);
    si::Scene central = guided(beta * beta * gam * gam, 0, 1000);
    central.impactor.path = si::PathKind::Free;
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome om = solve(moving, 1e-8);
    const double secs = seconds_since(t0);
    const si::Outcome oc = solve(central, 1e-8);
    const auto ref = si::validation::central_impact_end(beta * gam);
    const double et = std::abs(om.contact.duration - ref.tau_star) / ref.tau_star;
    const double ev = std::abs(om.contact.normal_velocity - ref.w_dot);
    std::printf("guided v %.1f: t* %.12f central %.12f exact %.12f | u0' %.12f exact %.12f | "
                "err %.2e %.2e est %.2e %.3f s | restitution %.10f\n",
                v, om.contact.duration, oc.contact.duration, ref.tau_star,
                om.contact.normal_velocity, ref.w_dot, et, ev, om.accuracy.error_estimate,
                secs, om.contact.restitution);
    ASSERT_TRUE(om.contact.ended);
    EXPECT_EQ(om.contact.end_reason, "force_zero");
    EXPECT_NEAR(om.contact.duration, oc.contact.duration, 1e-7 * oc.contact.duration);
    EXPECT_NEAR(om.contact.normal_velocity, oc.contact.normal_velocity, 1e-7);
    // The driver's scale for u0' is V0 = √(1 + v²).
    const double V0 = std::sqrt(1 + v * v);
    EXPECT_LE(std::max(et, ev / V0), om.accuracy.error_estimate);
    EXPECT_LE(om.accuracy.error_estimate, 1e-8);
    EXPECT_NEAR(om.contact.tangential_velocity, v, 1e-14);
    // K = (u0'² + v²)/(1 + v²): the guide keeps l' = v.
    EXPECT_NEAR(om.contact.restitution, (ref.w_dot * ref.w_dot + v * v) / (1 + v * v), 1e-7);
    ASSERT_TRUE(om.contact.min_force && om.contact.max_force);
    EXPECT_EQ(*om.contact.min_force, 0.0);
    EXPECT_NEAR(*om.contact.max_force, 2.0, 1e-12);  // F(0) = 2ρa v1
    EXPECT_FALSE(om.contact.steady_state_deflection.has_value());  // P = 0
    // The balance with the guide's work: second order, small at this tolerance.
    EXPECT_LT(om.diagnostics.energy_drift, 1e-6);
  }
}

// Without the guide's work the energy balance would be off by the work done: check that the
// guide's part is what closes it (β = 1, v = 0.6 at 64 steps per μ, a run to t_max = 3).
TEST(MocMovingMass, TheGuidesWorkClosesTheEnergyBalance) {
  double prev = 0;
  for (int n : {32, 64, 128}) {
    const auto r = moc_run(guided(1, 0.6, 3), 1.0 / n);
    std::printf("guided energy residual n %d: %.3e\n", n, r.energy_drift);
    if (prev > 0) {
      EXPECT_NEAR(std::log2(prev / r.energy_drift), 2.0, 0.2);
    }
    prev = r.energy_drift;
  }
  EXPECT_LT(prev, 1e-5);
}

// h = 0, a rigid mass with weight P at any subsonic v: u0'' = −u0'/μ − P/m, so
// u0' = −Pμ/m + (−v1 + Pμ/m) e^{−t/μ}; F = −2ρa u0' stays positive (no lift-off).
TEST(MocMovingMass, WeightedMassOnTheUnsupportedStringMatchesTheClosedForm) {
  for (double v1 : {1.0, 0.0}) {
    for (double v : {0.0, 0.5, 0.9}) {
      si::Scene s = guided(0, v, 6);
      s.impactor.normal_speed = v1;
      s.impactor.force = 0.7;
      const double P = 0.7, mu = 1, m = 2, t = 6;
      const double c = P * mu / m;
      const double ud = -c + (-v1 + c) * std::exp(-t / mu);
      const double u0 = -c * t + (-v1 + c) * mu * (1 - std::exp(-t / mu));
      const si::Outcome o = solve(s, 1e-8);
      const double V = std::max(std::hypot(v1, v), P / 2);
      const double err = std::max(std::abs(o.contact.normal_velocity - ud) / V,
                                  std::abs(o.contact.deflection - u0) / (V * t));
      std::printf("weighted v1 %.0f v %.1f: u0' %.12f exact %.12f u0 %.12f exact %.12f err %.2e "
                  "est %.2e energy %.1e\n",
                  v1, v, o.contact.normal_velocity, ud, o.contact.deflection, u0, err,
                  o.accuracy.error_estimate, o.diagnostics.energy_drift);
      EXPECT_FALSE(o.contact.ended);
      EXPECT_LE(err, std::max(o.accuracy.error_estimate, 1e-13));
      ASSERT_TRUE(o.contact.min_force && o.contact.max_force && o.contact.max_deflection);
      // F = −2ρa u0' = 2c + 2(v1 − c) e^{−t/μ}: monotone, its extremes at 0 and t_max.
      const double F0 = 2 * v1, Ft = -2 * ud;
      EXPECT_NEAR(*o.contact.min_force, std::min(F0, Ft), 1e-9);
      EXPECT_NEAR(*o.contact.max_force, std::max(F0, Ft), 1e-9);
      EXPECT_EQ(*o.contact.max_deflection, o.contact.deflection);
      if (v1 == 0 && v == 0) {
        EXPECT_EQ(o.contact.restitution, 0.0);
      }
      EXPECT_FALSE(std::isnan(o.contact.restitution));
      EXPECT_LT(o.diagnostics.energy_drift, 1e-6);
    }
  }
}

// The moving oscillator at h = 0 (a held linear spring, p = 1, α = 0, with weight P): under a
// subsonic load the string point moves with w' = −F/(2ρa) whatever v, so m u0'' = F − P,
// F = K (w − u0): an ODE, integrated by Boost.Odeint (Dormand–Prince at 1e-13).
TEST(MocMovingOscillator, MatchesTheOdeAtH0) {
  const double K = 3, P = 0.1, m = 2, v1 = 1;
  for (double v : {0.0, 0.5, 0.9}) {
    si::Scene s = guided(0, v, 12);
    s.impactor.normal_speed = v1;
    s.impactor.force = P;
    s.contact.law = si::ContactLaw::Hertz;
    s.contact.stiffness = K;
    s.contact.exponent = 1;
    s.contact.hold = true;
    using State = std::array<double, 3>;  // u0, u0', w
    State x{0, -v1, 0};
    const auto rhs = [&](const State& y, State& d, double) {
      const double F = K * (y[2] - y[0]);
      d[0] = y[1];
      d[1] = (F - P) / m;
      d[2] = -F / 2;
    };
    namespace ode = boost::numeric::odeint;
    ode::integrate_adaptive(ode::make_controlled(1e-14, 1e-14, ode::runge_kutta_dopri5<State>()),
                            rhs, x, 0.0, 12.0, 1e-3);
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome o = solve(s, 1e-7);
    const double secs = seconds_since(t0);
    const double V = std::hypot(v1, v);
    const double err = std::max(std::abs(o.contact.normal_velocity - x[1]) / V,
                                std::abs(o.contact.deflection - x[0]) / (V * 12));
    std::printf("oscillator v %.1f: u0 %.12f ode %.12f u0' %.12f ode %.12f err %.2e est %.2e "
                "energy %.1e min F %.4f %.3f s\n",
                v, o.contact.deflection, x[0], o.contact.normal_velocity, x[1], err,
                o.accuracy.error_estimate, o.diagnostics.energy_drift,
                o.contact.min_force.value_or(NAN), secs);
    EXPECT_FALSE(o.contact.ended);
    EXPECT_EQ(o.contact.end_reason, "t_max");
    EXPECT_LE(err, o.accuracy.error_estimate);
    EXPECT_LE(o.accuracy.error_estimate, 1e-7);
    ASSERT_TRUE(o.contact.min_force.has_value());
    EXPECT_LT(*o.contact.min_force, 0.0);  // held: the spring pulls at times
    EXPECT_LT(o.diagnostics.energy_drift, 1e-6);
  }
}

// What moc does not do, with the reason.
TEST(MocMovingSupport, RefusesWhatItDoesNotSolve) {
  si::Scene s = guided(1, 0.5, 10);
  EXPECT_TRUE(MocSolver{}.supports(s).ok);
  EXPECT_TRUE(MocSolver::traits().moving_load);
  // With a fixed end (moc_moving_bounded_test): the guided mass reaching the end before t_max
  // is the singular case, refused; held at rest next to one end it is solved.
  si::Scene ended = s;
  ended.string.right_end = 5;
  auto sup = MocSolver{}.supports(ended);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("singular"), std::string::npos) << sup.reason;
  si::Scene held = guided(1, 0, 10);
  held.contact.hold = true;
  held.string.left_end = -5;
  EXPECT_TRUE(MocSolver{}.supports(held).ok);
  // A point with mass above the wave speed stays refused; the massless force there is solved
  // (moc_supersonic_test).
  si::Scene fast = guided(1, 1.5, 10);
  sup = MocSolver{}.supports(fast);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("above the wave speed"), std::string::npos) << sup.reason;
  EXPECT_TRUE(MocSolver{}.supports(massless(1, 1.5, 10)).ok);
}

// No closed form on a support (h > 0): the weighted mass set down at rest and held, lifting
// off (v1 = 1, not held), and the moving oscillator, at --tol 1e-6 against moc's own 1e-10
// (the conformance suite's moving cross grid).
TEST(MocMovingSelf, EstimatesCoverTheErrorAgainstATightSolve) {
  struct Case {
    const char* name;
    si::Scene s;
  };
  std::vector<Case> cases;
  {
    si::Scene s = guided(1, 0.5, 20);
    s.impactor.normal_speed = 0;
    s.impactor.force = 1;
    s.contact.hold = true;
    cases.push_back({"weighted, held, set down", s});
    si::Scene lift = s;
    lift.contact.hold = false;
    lift.impactor.normal_speed = 1;
    cases.push_back({"weighted, free to lift off", lift});
    si::Scene osc = s;
    osc.impactor.normal_speed = 0.5;
    osc.contact.law = si::ContactLaw::Hertz;
    osc.contact.stiffness = 10;
    osc.contact.exponent = 1;
    cases.push_back({"oscillator", osc});
  }
  for (const Case& c : cases) {
    const si::Outcome lo = solve(c.s, 1e-6), hi = solve(c.s, 1e-10);
    const double t = hi.contact.duration, V = c.s.speed_scale();
    const double err = std::max({std::abs(lo.contact.duration - t) / t,
                                 std::abs(lo.contact.normal_velocity - hi.contact.normal_velocity) / V,
                                 std::abs(lo.contact.deflection - hi.contact.deflection) / (V * t)});
    std::printf("%-26s ended %d t %.10f u0 %.12f u0' %.12f | err %.2e est %.2e (tight est %.2e) "
                "energy %.1e\n",
                c.name, lo.contact.ended, t, hi.contact.deflection, hi.contact.normal_velocity,
                err, lo.accuracy.error_estimate, hi.accuracy.error_estimate,
                lo.diagnostics.energy_drift);
    EXPECT_LE(err, lo.accuracy.error_estimate) << c.name;
    EXPECT_LE(lo.accuracy.error_estimate, 1e-6) << c.name;
    EXPECT_TRUE(std::isfinite(lo.diagnostics.energy_drift));
    EXPECT_LT(lo.diagnostics.energy_drift, 1e-4);
  }
}
