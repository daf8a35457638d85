// Tests of moc's moving loads on strings with fixed ends (moc.hpp, MOVING LOADS, "With fixed
// ends"; issue 28): the massless force against the image-source solution
// (validation/exact/moving_load.hpp) on ends ∓1 and on one end, h = 0 and 1, v/a = 0.2, 0.5,
// 0.9, with the reflections back at the load before t_max and the run that stops where the
// load reaches an end (end_reason "left_span"); the raw order; the guided mass (held, lifting
// off) and the held moving oscillator against moc's own tight solves, and their energy
// balance; the singular approach of a rigid mass to an end and the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "characteristics/moc.hpp"
#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_load.hpp"

namespace si = stringimpact;
using si::characteristics::moc_run;
using si::characteristics::MocSolver;

namespace {

// A massless force P = 1 at speed v from x0 (ρ = T = 1, a = 1, k = h²), ends L, R.
si::Scene load(double h, double v, double t_max, std::optional<double> L,
               std::optional<double> R, double x0) {
  si::Scene s;
  s.string.density = 1;
  s.string.tension = 1;
  s.string.support_stiffness = h * h;
  s.string.left_end = L;
  s.string.right_end = R;
  s.impactor.mass = 0;
  s.impactor.position = x0;
  s.impactor.form = si::VelocityForm::Components;
  s.impactor.path = si::PathKind::Prescribed;
  s.impactor.normal_speed = 0;
  s.impactor.tangential_speed = v;
  s.impactor.force = 1;
  s.run.t_max = t_max;
  return s;
}

// A guided mass m = 2 (μ = 1) with weight P = 1 on ends ∓1 from x0 = 0.2, h = 1: held (set
// down at rest), free to lift off (v1 = 1), or the held oscillator (K = 10, p = 1, v1 = 0.5).
enum class Kind { held, lift_off, oscillator };
si::Scene mass(Kind k, double v, double t_max) {
  si::Scene s = load(1, v, t_max, -1.0, 1.0, 0.2);
  s.impactor.mass = 2;
  s.contact.hold = k != Kind::lift_off;
  s.impactor.normal_speed = k == Kind::held ? 0.0 : k == Kind::lift_off ? 1.0 : 0.5;
  if (k == Kind::oscillator) {
    s.contact.law = si::ContactLaw::Hertz;
    s.contact.stiffness = 10;
    s.contact.exponent = 1;
  }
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

// The exact u(l(t), t) and its derivative along the load: the derivative of the exact
// deflection (moving_force_deflection_ends, to ~1e-13) on the 7 nodes t − kδ, one-sided within
// the smooth piece before t (error ~1e-12 here). Not the d_dt that moving_force_deflection_ends
// returns: that is off by P/(2ρa) close to an end and at t_end itself (e.g. h = 0, v = 0.5,
// ends ∓1, x0 = 0: 1.5 at t = 1.999 against the exact slope 1.0, −0.333 at t = 2).
std::pair<double, double> exact(const si::Scene& s, double t, double dl) {
  const si::validation::MovingForce mf = si::validation::moving_force_of(s);
  const si::validation::Ends ends{s.string.left_end, s.string.right_end};
  double xs[7], ys[7];
  for (int k = 0; k < 7; ++k) {
    xs[k] = t - k * dl;
    ys[k] = si::validation::moving_force_deflection_ends(mf, ends, xs[k]);
  }
  double der = 0;
  for (int k = 0; k < 7; ++k) {
    double w = 0;
    for (int j = 0; j < 7; ++j) {
      if (j == k) continue;
      double p = 1 / (xs[k] - xs[j]);
      for (int q = 0; q < 7; ++q)
        if (q != k && q != j) p *= (t - xs[q]) / (xs[k] - xs[q]);
      w += p;
    }
    der += w * ys[k];
  }
  return {ys[0], der};
}

struct Case {
  const char* name;
  std::optional<double> L, R;
  double x0, v, t_max;
  double t_kink;  // the last reflection reaching the load before t (the reference's piece)
};

// From x0 = 0.2 on ends ∓1 (or one of them): the near end's reflection reaches the load at
// t_r = 2D/(a + |v|), the load the end at t_e = D/|v| (D its distance); "left end only" moves
// away from the end and its reflection catches up at t = 2.4/(1 − v) (v < 1/2: before t = 6).
std::vector<Case> cases() {
  std::vector<Case> cs;
  for (double v : {0.2, 0.5, 0.9}) {
    const double tr = 1.6 / (1 + v), te = 0.8 / v;
    cs.push_back({"ends -1,1, to t_max", -1.0, 1.0, 0.2, v, 0.5 * (tr + te), tr});
    cs.push_back({"ends -1,1, to the end", -1.0, 1.0, 0.2, v, 100, tr});
    cs.push_back({"right end only, to it", std::nullopt, 1.0, 0.2, v, 100, tr});
    cs.push_back({"ends -1,1, to the left", -1.0, 1.0, 0.2, -v, 100, 2.4 / (1 + v)});
    cs.push_back({"left end only, away", -1.0, std::nullopt, 0.2, v, 6, 2.4 / (1 - v)});
  }
  return cs;
}

}  // namespace

// The massless force against the image sources at --tol 1e-6: u0 and u0' within the estimate
// (the driver's norm: |Δu0|/(V t), |Δu0'|/V, V = max(|v|, P/2ρa)); the run that reaches an end
// stops there with u0 = 0 and end_reason "left_span". For h = 0 the scheme is exact to
// rounding (u0 piecewise linear) and the comparison has a floor of 1e-11 (the reference's
// derivative).
TEST(MocMovingBoundedForce, MatchesTheImageSources) {
  for (double h : {0.0, 1.0}) {
    for (const Case& c : cases()) {
      const si::Scene s = load(h, c.v, c.t_max, c.L, c.R, c.x0);
      ASSERT_TRUE(MocSolver{}.supports(s).ok) << MocSolver{}.supports(s).reason;
      const auto t0 = std::chrono::steady_clock::now();
      const si::Outcome o = solve(s, 1e-6);
      const double secs = seconds_since(t0);
      const double t = o.contact.duration;
      const double D = c.v > 0 ? (c.R ? *c.R - c.x0 : 1e9) : c.x0 - *c.L;
      const double te = D / std::abs(c.v);
      const bool reaches = te <= c.t_max;
      const double dl = t > c.t_kink ? std::min(1e-2, (t - c.t_kink) / 8) : 1e-2;
      const auto [ref, dref] = exact(s, t, dl);
      const double V = std::max(std::abs(c.v), 0.5);
      const double err = std::max(std::abs(o.contact.deflection - ref) / (V * t),
                                  std::abs(o.contact.normal_velocity - dref) / V);
      std::printf("massless %-22s h %g v %+.1f: t %.6f %-9s u0 %+.10f u0' %+.10f exact %+.10f "
                  "err %.2e est %.2e energy %.1e %.3f s\n",
                  c.name, h, c.v, t, o.contact.end_reason.c_str(), o.contact.deflection,
                  o.contact.normal_velocity, dref, err, o.accuracy.error_estimate,
                  o.diagnostics.energy_drift, secs);
      EXPECT_LE(err, std::max(o.accuracy.error_estimate, 1e-11)) << c.name << " h " << h;
      EXPECT_LE(o.accuracy.error_estimate, 1e-6) << c.name << " h " << h;
      EXPECT_TRUE(std::isfinite(o.diagnostics.energy_drift));
      EXPECT_LT(o.diagnostics.energy_drift, 1e-5);
      if (reaches) {
        EXPECT_TRUE(o.contact.ended);
        EXPECT_EQ(o.contact.end_reason, "left_span");
        EXPECT_NEAR(t, te, 1e-13 * te);
        EXPECT_EQ(o.contact.deflection, 0.0);
        EXPECT_NEAR(o.contact.slide, c.v * te, 1e-13);
        EXPECT_NEAR(o.contact.tangential_velocity, c.v, 1e-14);
        ASSERT_FALSE(o.contacts.empty());
        EXPECT_EQ(o.contacts.front().end_reason, "left_span");
      } else {
        EXPECT_FALSE(o.contact.ended);
        EXPECT_EQ(o.contact.end_reason, "t_max");
        EXPECT_NEAR(t, c.t_max, 1e-13 * c.t_max);
      }
      ASSERT_TRUE(o.contact.max_force && o.contact.min_force && o.contact.max_deflection);
      EXPECT_NEAR(*o.contact.max_force, 1.0, 1e-12);
      EXPECT_NEAR(*o.contact.min_force, 1.0, 1e-12);
    }
  }
}

// The raw scheme's order with the reflections and the stop at the end (h = 1, v = 0.5, ends
// ∓1, x0 = 0.2: the reflection is back at t = 1.067, the load at the end at 1.6): the errors
// of u0 at t_max = 1.5 and of u0' at the end fall by 4 a halving.
TEST(MocMovingBoundedForce, ConvergesAtSecondOrder) {
  for (double t_max : {1.5, 100.0}) {
    const si::Scene s = load(1, 0.5, t_max, -1.0, 1.0, 0.2);
    double prev = 0;
    for (int n : {128, 256, 512, 1024}) {
      const auto r = moc_run(s, 1.0 / n);
      const auto [ref, dref] = exact(s, r.end.t, 1e-2);
      const double err = t_max < 100 ? std::abs(r.end.u0 - ref) : std::abs(r.end.v - dref);
      if (prev > 0) {
        std::printf("massless with ends, %s: n %d err %.3e order %.3f\n",
                    t_max < 100 ? "u0 at t_max" : "u0' at the end", n, err, std::log2(prev / err));
        EXPECT_NEAR(std::log2(prev / err), 2.0, 0.1) << n;
      }
      prev = err;
      EXPECT_EQ(r.left_span, t_max > 100 - 1);
    }
  }
}

// The guided mass (held; free to lift off) and the held moving oscillator with ends ∓1 and the
// reflections back before t_max: --tol 1e-6 against moc's own --tol 1e-8 within the estimate,
// and the energy balance (with the work of P and of the guide) small and falling at second
// order in the raw runs (order 1.8 … 2.7: the residual is the run's largest, pre-asymptotic at
// n = 128 for the oscillator).
TEST(MocMovingBoundedMass, ConvergesToItsOwnTightSolve) {
  struct M {
    const char* name;
    Kind k;
    double v, t_max;
  };
  // v = 0.2: the reflection is back at 1.33, the end at 4; v = 0.5: 1.07 and 1.6; the mass
  // free to lift off at v = 0.2 lifts off at t = 3.197.
  const std::vector<M> ms = {{"held mass", Kind::held, 0.5, 1.44},
                             {"held mass", Kind::held, 0.2, 3.6},
                             {"lift-off mass", Kind::lift_off, 0.2, 3.6},
                             {"lift-off mass", Kind::lift_off, 0.5, 1.44},
                             {"oscillator", Kind::oscillator, 0.2, 3.6},
                             {"oscillator", Kind::oscillator, 0.5, 1.44}};
  for (const M& c : ms) {
    const si::Scene s = mass(c.k, c.v, c.t_max);
    ASSERT_TRUE(MocSolver{}.supports(s).ok) << MocSolver{}.supports(s).reason;
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome lo = solve(s, 1e-6);
    const double secs = seconds_since(t0);
    const si::Outcome hi = solve(s, 1e-8);
    const double t = hi.contact.duration, V = s.speed_scale();
    const double err =
        std::max({std::abs(lo.contact.duration - t) / t,
                  std::abs(lo.contact.normal_velocity - hi.contact.normal_velocity) / V,
                  std::abs(lo.contact.deflection - hi.contact.deflection) / (V * t)});
    std::printf("%-14s v %.1f t_max %.2f: %-10s t %.8f u0 %+.10f u0' %+.10f err %.2e est %.2e "
                "(tight %.2e) energy %.1e %.3f s\n",
                c.name, c.v, c.t_max, lo.contact.end_reason.c_str(), t, hi.contact.deflection,
                hi.contact.normal_velocity, err, lo.accuracy.error_estimate,
                hi.accuracy.error_estimate, lo.diagnostics.energy_drift, secs);
    EXPECT_EQ(lo.contact.ended, hi.contact.ended);
    EXPECT_EQ(lo.contact.end_reason, c.k == Kind::lift_off && c.v == 0.2 ? "force_zero" : "t_max");
    EXPECT_LE(err, lo.accuracy.error_estimate) << c.name;
    EXPECT_LE(lo.accuracy.error_estimate, 1e-6) << c.name;
    EXPECT_LT(lo.diagnostics.energy_drift, 1e-4) << c.name;
    double prev = 0;
    for (int n : {128, 256, 512}) {
      const auto r = moc_run(s, 1.0 / n);
      if (prev > 0) {
        std::printf("  energy residual n %d: %.3e order %.2f\n", n, r.energy_drift,
                    std::log2(prev / r.energy_drift));
        EXPECT_GT(std::log2(prev / r.energy_drift), 1.8) << c.name << " n " << n;
        EXPECT_LT(std::log2(prev / r.energy_drift), 2.7) << c.name << " n " << n;
      }
      prev = r.energy_drift;
    }
  }
}

// Without a support (h = 0) analytic reduces the guided mass with ends to a delay ODE (its
// reduction 5d): the weighted held mass (P = 1, v1 = 0.5) and the mass free to lift off without a
// weight (v1 = 1), v = 0.5 from x0 = −0.6 on ends ∓1 (the left end's reflection back at 0.27, the
// right end's at 2.13), to t_max = 2.88 (0.9 of the time to the right end), --tol 1e-8.
TEST(MocMovingBoundedMass, MatchesAnalyticAtH0) {
  for (bool held : {true, false}) {
    si::Scene s = mass(held ? Kind::held : Kind::lift_off, 0.5, 2.88);
    s.string.support_stiffness = 0;
    s.impactor.position = -0.6;
    s.impactor.normal_speed = held ? 0.5 : 1.0;
    s.impactor.force = held ? 1.0 : 0.0;
    si::SolverOptions opt;
    opt.tol = 1e-8;
    ASSERT_TRUE(si::validation::AnalyticSolver{}.supports(s).ok);
    const si::Outcome o = MocSolver{}.solve(s, opt);
    const si::Outcome r = si::validation::AnalyticSolver{}.solve(s, opt);
    const double t = r.contact.duration, V = s.speed_scale();
    const double err = std::max({std::abs(o.contact.duration - t) / t,
                                 std::abs(o.contact.normal_velocity - r.contact.normal_velocity) / V,
                                 std::abs(o.contact.deflection - r.contact.deflection) / (V * t)});
    std::printf("%s, h = 0: %-10s t %.10f u0 %+.12f (analytic %+.12f) u0' %+.12f (%+.12f) err "
                "%.2e est %.2e\n",
                held ? "held weighted mass" : "mass free to lift off", o.contact.end_reason.c_str(),
                o.contact.duration, o.contact.deflection, r.contact.deflection,
                o.contact.normal_velocity, r.contact.normal_velocity, err,
                o.accuracy.error_estimate);
    EXPECT_EQ(o.contact.end_reason, r.contact.end_reason);
    EXPECT_LE(err, o.accuracy.error_estimate);
    EXPECT_LE(o.accuracy.error_estimate, 1e-8);
  }
}

// A rigid mass nearing the end it moves to (the singular case): u = 0 at the end, but the
// mass keeps its deflection, so the string's slope between them and its force on the mass
// grow like 1/ε (ε the time left) and u0' like ln(1/ε). Measured on the held weighted mass
// (v = 0.5 from x0 = 0.2 to the end at t_e = 1.6, h = 1, m = 2, P = 1) at t_max = t_e − ε,
// --tol 1e-6: u0 = −0.3126, −0.3076, −0.3001, −0.2954 at ε = 0.1, 0.03, 0.01, 0.003; the force
// at t_max times ε ≈ 0.5 throughout. A run to the end itself is refused.
TEST(MocMovingBoundedMass, TheSingularApproachToAnEnd) {
  double prev_f = 0, prev_u = 0;
  for (double eps : {0.1, 0.03, 0.01}) {
    si::Scene s = mass(Kind::held, 0.5, 1.6 - eps);
    const si::Outcome o = solve(s, 1e-6);
    ASSERT_TRUE(o.contact.max_force);
    std::printf("held mass eps %g: u0 %.6f u0' %.6f max F %.4e (x eps %.3f) est %.2e\n", eps,
                o.contact.deflection, o.contact.normal_velocity, *o.contact.max_force,
                *o.contact.max_force * eps, o.accuracy.error_estimate);
    EXPECT_LE(o.accuracy.error_estimate, 1e-6);
    EXPECT_LT(o.contact.deflection, -0.29);  // does not follow u = 0 at the end
    EXPECT_GT(*o.contact.max_force * eps, 0.4);
    EXPECT_LT(*o.contact.max_force * eps, 0.7);
    if (prev_f > 0) {
      EXPECT_GT(*o.contact.max_force, 2.5 * prev_f);
      EXPECT_GT(o.contact.normal_velocity, prev_u);
    }
    prev_f = *o.contact.max_force;
    prev_u = o.contact.normal_velocity;
  }
  si::Scene to_end = mass(Kind::held, 0.5, 2);
  const auto sup = MocSolver{}.supports(to_end);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("singular"), std::string::npos) << sup.reason;
}

// What moc does not do with an end, with the reason; what it now does.
TEST(MocMovingBoundedSupport, RefusesWhatItDoesNotSolve) {
  EXPECT_TRUE(MocSolver{}.supports(load(1, 0.5, 100, -1.0, 1.0, 0.2)).ok);
  EXPECT_TRUE(MocSolver{}.supports(mass(Kind::held, 0.5, 1.5)).ok);
  EXPECT_TRUE(MocSolver{}.supports(mass(Kind::oscillator, 0.5, 1.5)).ok);
  // The oscillator reaching the end: not handled (its levels converge irregularly there).
  auto sup = MocSolver{}.supports(mass(Kind::oscillator, 0.5, 2));
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("oscillator"), std::string::npos) << sup.reason;
  // A snapshot after the massless force reached the end.
  si::Scene snap = load(1, 0.5, 100, -1.0, 1.0, 0.2);
  snap.output.snapshot_times = {1.0, 2.0};
  sup = MocSolver{}.supports(snap);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("left_span"), std::string::npos) << sup.reason;
  // Above the wave speed, a free path with a weight, a compliant head free to lift off.
  sup = MocSolver{}.supports(load(1, 1.5, 10, -1.0, 5.0, 0.2));
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("wave speed"), std::string::npos) << sup.reason;
  si::Scene free_path = mass(Kind::lift_off, 0.0, 1.5);
  free_path.impactor.path = si::PathKind::Free;
  sup = MocSolver{}.supports(free_path);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("free path"), std::string::npos) << sup.reason;
  si::Scene head = mass(Kind::oscillator, 0.5, 1.5);
  head.contact.hold = false;
  sup = MocSolver{}.supports(head);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("held"), std::string::npos) << sup.reason;
}
