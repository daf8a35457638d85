// spectral/tests/moving_ends_test.cpp — the massless moving force on strings with fixed ends
// (spectral.hpp, MOVING LOADS, "moving-force-sine-modes") against analytic's image sources
// (validation/exact/moving_load.hpp): within the solver's own estimate at --tol 1e-6, the load
// reaching an end ("left_span"), the order in the number of modes, a semi-infinite string.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "spectral/spectral.hpp"
#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_load.hpp"

namespace si = stringimpact;
using namespace si::spectral;

namespace {

si::Scene force_scene(double h, double v, double x0, std::optional<double> left,
                      std::optional<double> right, double t_max) {
  si::Scene s = si::canonical_scene(1, 0, t_max);
  s.impactor.path = si::PathKind::Prescribed;
  s.impactor.tangential_speed = v;
  s.impactor.normal_speed = 0;
  s.impactor.force = 1;
  s.impactor.mass = 0;
  s.impactor.position = x0;
  s.string.support_stiffness = h * h;
  s.string.left_end = left;
  s.string.right_end = right;
  return s;
}

// analytic's u0 and u0'. Its u0' (moving_force_deflection_ends's d_dt, from the images'
// moving limits) is wrong in places (e.g. x0 0.3, v 0.9, t 0.7544: 9.5 where its own u0's
// difference gives 9.0); it is checked against a 4th-order difference of its u0 (δ = 1e-4,
// one-sided at the end of the span) and replaced by that where the two disagree (then
// `differenced` and a floor of 1e-10 for the rounding of the difference).
struct Ref {
  double u, ud, t_end;
  bool differenced = false;
};
Ref reference(const si::Scene& s, double t) {
  const si::validation::MovingForce m = si::validation::moving_force_of(s);
  const si::validation::Ends e{s.string.left_end, s.string.right_end};
  Ref r;
  r.t_end = si::validation::moving_force_end_time(m, e);
  t = std::min(t, r.t_end);
  r.u = si::validation::moving_force_deflection_ends(m, e, t, &r.ud);
  const auto u = [&](double s) { return si::validation::moving_force_deflection_ends(m, e, s); };
  const double d = 1e-4;
  const double fd = t + 2 * d < r.t_end
                        ? (8 * (u(t + d) - u(t - d)) - (u(t + 2 * d) - u(t - 2 * d))) / (12 * d)
                        : (25 * r.u - 48 * u(t - d) + 36 * u(t - 2 * d) - 16 * u(t - 3 * d) +
                           3 * u(t - 4 * d)) / (12 * d);
  if (std::abs(fd - r.ud) > 1e-7 * (1 + std::abs(fd))) {
    std::printf("  analytic's d_dt %.12g, its u0 differenced %.12g: the difference used\n", r.ud,
                fd);
    r.ud = fd;
    r.differenced = true;
  }
  return r;
}

double reference_max_deflection(const si::Scene& s, double t) {
  si::validation::MovingForce m;
  m.support = s.string.support_stiffness;
  m.speed = s.impactor.tangential_speed;
  m.x0 = s.impactor.position;
  const si::validation::Ends e{s.string.left_end, s.string.right_end};
  const auto u = [&](double x) { return si::validation::moving_force_deflection_ends(m, e, x); };
  constexpr int n = 300;
  int k = 1;
  for (int i = 1; i <= n; ++i)
    if (std::abs(u(t * i / n)) > std::abs(u(t * k / n))) k = i;
  double lo = t * (k - 1) / n, hi = t * std::min(k + 1, n) / n;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 60; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (std::abs(u(a)) > std::abs(u(b))) hi = b; else lo = a;
  }
  const double best = u(0.5 * (lo + hi)), node = u(t * k / n);
  return std::abs(best) > std::abs(node) ? best : node;
}

// The error in the driver's scales (u0 per V tu, u0' per V), as the estimate is.
double scaled_error(const si::Scene& s, const si::Outcome& o, const Ref& r) {
  const double V = s.speed_scale(), tu = s.time_unit();
  return std::max(std::abs(o.contact.deflection - r.u) / (V * tu),
                  std::abs(o.contact.normal_velocity - r.ud) / V);
}

si::SolverOptions at_tol(double tol) {
  si::SolverOptions o;
  o.tol = tol;
  return o;
}

}  // namespace

// Ends ∓1, the load from x0 = 0 (and 0.3), stopped before it reaches an end but after the
// reflections have met it.
TEST(SpectralMovingEnds, MasslessForceMatchesImages) {
  for (double x0 : {0.0, 0.3})
    for (double h : {0.0, 1.0})
      for (double v : {0.2, 0.5, 0.9}) {
        const double t_end = (1 - x0) / v, t_max = v == 0.2 ? 0.9 * t_end : 0.97 * t_end;
        // The first echo (from the right end) meets the load at (2 − 2x0)/(a + v) < t_max.
        ASSERT_LT((2 - 2 * x0) / (1 + v), t_max);
        const si::Scene s = force_scene(h, v, x0, -1.0, 1.0, t_max);
        const si::Support sup = SpectralSolver{}.supports(s);
        ASSERT_TRUE(sup.ok) << sup.reason;
        const auto t0 = std::chrono::steady_clock::now();
        const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const Ref r = reference(s, t_max);
        const double e = scaled_error(s, o, r);
        std::printf("x0 %g h %g v %g t %g: u0 %.12g (%.12g) u0' %.12g (%.12g) err %.1e est %.1e "
                    "modes %lld  %.3f s\n",
                    x0, h, v, t_max, o.contact.deflection, r.u, o.contact.normal_velocity, r.ud, e,
                    o.accuracy.error_estimate, o.cost.resolution, wall);
        EXPECT_LE(e, std::max(o.accuracy.error_estimate, r.differenced ? 1e-10 : 1e-12));
        EXPECT_LE(o.accuracy.error_estimate, 1e-6);
        EXPECT_TRUE(o.accuracy.tolerance_met);
        EXPECT_FALSE(o.contact.ended);
        EXPECT_EQ(o.contact.end_reason, "t_max");
        EXPECT_LT(wall, 2.0);
        ASSERT_TRUE(o.contact.max_deflection.has_value());
        EXPECT_GE(std::abs(*o.contact.max_deflection), std::abs(o.contact.deflection) - 1e-12);
        // The largest |u0| of the image solution: 300 nodes, then golden section next to the
        // largest (analytic's own record, a parabola through 3 of 2000 nodes, is off by ~1e-4
        // where the largest is at a kink, an echo's arrival).
        const double umax = reference_max_deflection(s, t_max);
        std::printf("    max deflection %.12g, images %.12g\n", *o.contact.max_deflection, umax);
        EXPECT_NEAR(*o.contact.max_deflection, umax, 1e-8);
        EXPECT_FALSE(o.contact.steady_state_deflection.has_value());
      }
}

// The load reaches the right end before t_max: the run stops there ("left_span", ended),
// u0 = 0, u0' the limit along the load.
TEST(SpectralMovingEnds, StopsWhereTheLoadLeavesTheSpan) {
  for (double h : {0.0, 1.0})
    for (double v : {0.5, -0.9}) {
      const si::Scene s = force_scene(h, v, 0.2, -1.0, 1.0, 10);
      const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
      const Ref r = reference(s, 10);
      std::printf("h %g v %g: t* %.12g (%.12g) u0' %.12g (%.12g) est %.1e\n", h, v,
                  o.contact.duration, r.t_end, o.contact.normal_velocity, r.ud,
                  o.accuracy.error_estimate);
      EXPECT_TRUE(o.contact.ended);
      EXPECT_EQ(o.contact.end_reason, "left_span");
      EXPECT_NEAR(o.contact.duration, r.t_end, 1e-14 * r.t_end);
      EXPECT_EQ(o.contact.deflection, 0.0);
      EXPECT_LE(scaled_error(s, o, r), std::max(o.accuracy.error_estimate, r.differenced ? 1e-10 : 1e-12));
    }
}

// The raw resolution (--resolution N: N sine modes): the remainder converges at ≈ 4 in u0 and
// ≈ 3 in u0' (oscillating terms O(n^-4), O(n^-3)); the tail bound (the estimate) stays above
// the error.
TEST(SpectralMovingEnds, OrderInModes) {
  const si::Scene s = force_scene(1, 0.5, 0.1, -1.0, 1.0, 1.7);
  const Ref r = reference(s, 1.7);
  double pu = 0, pv = 0, ou = 0, ov = 0, u64 = 0, v64 = 0;
  for (int N : {64, 128, 256, 512, 1024}) {
    si::SolverOptions opt;
    opt.resolution = N;
    const si::Outcome o = SpectralSolver{}.solve(s, opt);
    const double eu = std::abs(o.contact.deflection - r.u);
    const double ev = std::abs(o.contact.normal_velocity - r.ud);
    if (pu > 0) {
      ou = std::log2(pu / eu);
      ov = std::log2(pv / ev);
    }
    std::printf("N %d: err u0 %.3e u0' %.3e (orders %.2f %.2f) est %.2e\n", N, eu, ev, ou, ov,
                o.accuracy.error_estimate);
    EXPECT_LE(scaled_error(s, o, r), o.accuracy.error_estimate);
    if (N == 64) u64 = eu, v64 = ev;
    pu = eu;
    pv = ev;
  }
  // The mean orders over 64 … 1024 (the steps oscillate: 7.0, 2.1, 2.9, 4.0 and 3.0, 2.5, 3.7,
  // 2.8 when recorded): 3.97 in u0, 3.0 in u0'.
  const double mu = std::log2(u64 / pu) / 4, mv = std::log2(v64 / pv) / 4;
  std::printf("mean orders 64..1024: u0 %.2f u0' %.2f\n", mu, mv);
  EXPECT_GT(mu, 3.5);
  EXPECT_GT(mv, 2.7);
}

// One fixed end: a virtual far end beyond the reach of the load's echoes by the end of the run.
TEST(SpectralMovingEnds, SemiInfinite) {
  for (double h : {0.0, 1.0})
    for (double v : {-0.5, 0.5}) {
      const si::Scene s = force_scene(h, v, 0.0, -1.0, std::nullopt, 5);
      ASSERT_TRUE(SpectralSolver{}.supports(s).ok) << SpectralSolver{}.supports(s).reason;
      const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
      const Ref r = reference(s, 5);
      const double e = scaled_error(s, o, r);
      std::printf("left end -1, h %g v %g: t %.6g u0 %.12g (%.12g) u0' %.12g (%.12g) err %.1e "
                  "est %.1e modes %lld\n",
                  h, v, o.contact.duration, o.contact.deflection, r.u, o.contact.normal_velocity,
                  r.ud, e, o.accuracy.error_estimate, o.cost.resolution);
      EXPECT_EQ(o.contact.ended, v < 0);
      EXPECT_LE(e, std::max(o.accuracy.error_estimate, r.differenced ? 1e-10 : 1e-12));
      EXPECT_LE(o.accuracy.error_estimate, 1e-6);
    }
  const si::Scene s = force_scene(1, 0.5, 0.0, std::nullopt, 2.0, 5);  // right end only
  const si::Outcome o = SpectralSolver{}.solve(s, at_tol(1e-6));
  const Ref r = reference(s, 5);
  EXPECT_EQ(o.contact.end_reason, "left_span");
  EXPECT_LE(scaled_error(s, o, r), std::max(o.accuracy.error_estimate, r.differenced ? 1e-10 : 1e-12));
}

TEST(SpectralMovingEnds, RefusesWhatItDoesNotSolve) {
  si::Scene m = force_scene(1, 0.5, 0, -1.0, 1.0, 1);
  m.impactor.mass = 2;
  EXPECT_FALSE(SpectralSolver{}.supports(m).ok);
  m.contact.hold = true;
  EXPECT_FALSE(SpectralSolver{}.supports(m).ok);
  si::Scene f = force_scene(1, 1.5, 0, -1.0, 1.0, 1);
  EXPECT_FALSE(SpectralSolver{}.supports(f).ok);
  si::Scene x = force_scene(1, 0.5, 1.0, -1.0, 1.0, 1);
  EXPECT_FALSE(SpectralSolver{}.supports(x).ok);
}
