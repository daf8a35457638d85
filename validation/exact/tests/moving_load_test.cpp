// The moving point force's exact field (validation/exact/moving_load.hpp) against what can be
// checked independently of its Duhamel quadrature: the Taylor series of ∫J0 under the load, the
// steady state's formula and the asymptotic envelope of the approach to it, and the string's
// total displacement ∫u dx, which obeys ρ U'' + k U = −P whatever the speed (below or above
// the wave speed): U = −(P/k)(1 − cos h t), or −P t²/(2ρ) without a support.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "validation/exact/moving_load.hpp"

namespace {

using stringimpact::validation::MovingForce;
using stringimpact::validation::moving_force_deflection;
using stringimpact::validation::moving_force_field;
using stringimpact::validation::moving_force_steady_deflection;

MovingForce load(double k, double v, double P = 1.5, double rho = 2, double T = 8) {
  MovingForce m;
  m.rho = rho;
  m.tension = T;
  m.support = k;
  m.force = P;
  m.speed = v;
  m.x0 = 0.25;
  return m;
}

// ∫_0^t J0(c s) ds = Σ (−1)^j c^{2j} t^{2j+1} / (4^j (j!)² (2j + 1)).
double j0_integral_series(double c, double t) {
  double term = t, sum = 0;  // term_j = (−1)^j c^{2j} t^{2j+1} / (4^j (j!)²)
  for (int j = 0; j < 80; ++j) {
    sum += term / (2 * j + 1);
    term *= -(c * t) * (c * t) / (4.0 * (j + 1) * (j + 1));
  }
  return sum;
}

TEST(MovingForce, UnderTheLoadIsTheIntegralOfJ0) {
  for (double v : {0.0, 0.2, 0.5, 0.9}) {
    const MovingForce m = load(3.0, v * 2.0);  // a = 2
    const double a = 2, h = std::sqrt(3.0 / 2), g = std::sqrt(1 - v * v);
    for (double t : {0.1, 1.0, 3.0, 5.0}) {
      const double want = -m.force / (2 * m.rho * a) * j0_integral_series(h * g, t);
      EXPECT_NEAR(moving_force_deflection(m, t), want, 1e-13 * std::abs(want) + 1e-15)
          << "v/a " << v << " t " << t;
    }
  }
}

TEST(MovingForce, ApproachesTheSteadyState) {
  for (double v : {0.0, 0.5, 0.9}) {
    const MovingForce m = load(3.0, v * 2.0);
    const double a = 2, h = std::sqrt(3.0 / 2), c = h * std::sqrt(1 - v * v);
    const double ss = moving_force_steady_deflection(m);
    EXPECT_NEAR(ss, -m.force / (2 * std::sqrt(3.0 * 8.0) * std::sqrt(1 - v * v)), 1e-15);
    for (double t : {200.0, 2000.0}) {
      // ∫_t^∞ J0(c s) ds ~ √(2/(π c t)) sin(c t − π/4)/c: within that envelope (×1.05).
      const double env = 1.05 * m.force / (2 * m.rho * a) * std::sqrt(2 / (std::numbers::pi * c * t)) / c;
      EXPECT_LE(std::abs(moving_force_deflection(m, t) - ss), env) << "v/a " << v << " t " << t;
    }
  }
}

// U(t) = ∫ u(x, t) dx by Gauss–Kronrod over the pieces between the fronts and the load.
double total_displacement(const MovingForce& m, double t) {
  const double a = std::sqrt(m.tension / m.rho);
  const double left = m.x0 - a * t, load_x = m.x0 + m.speed * t, front = m.x0 + a * t;
  const double right = std::max(front, load_x);
  const auto u = [&](double x) { return moving_force_field(m, x, t); };
  double sum = 0;
  const double mid = std::min(load_x, front);
  for (auto [lo, hi] : {std::pair{left, mid}, std::pair{mid, right}})
    if (hi > lo)
      sum += boost::math::quadrature::gauss_kronrod<double, 61>::integrate(u, lo, hi, 6, 1e-10);
  return sum;
}

TEST(MovingForce, TotalDisplacementObeysTheStringsBalanceBelowAndAboveTheWaveSpeed) {
  for (double k : {0.0, 3.0})
    for (double v : {0.0, 0.5, 0.9, 1.5, 3.0}) {
      const MovingForce m = load(k, v * 2.0);
      for (double t : {0.7, 2.5}) {
        const double h = std::sqrt(k / m.rho);
        const double want = k > 0 ? -m.force / k * (1 - std::cos(h * t))
                                  : -m.force * t * t / (2 * m.rho);
        EXPECT_NEAR(total_displacement(m, t), want, 1e-9 * std::abs(want))
            << "k " << k << " v/a " << v << " t " << t;
      }
    }
}

TEST(MovingForce, AboveTheWaveSpeedTheStringAheadAndUnderTheLoadIsAtRest) {
  const MovingForce m = load(3.0, 3.0);  // v/a = 1.5
  EXPECT_EQ(moving_force_deflection(m, 2.0), 0.0);
  EXPECT_EQ(moving_force_field(m, m.x0 + 3.0 * 2.0 + 0.1, 2.0), 0.0);
  EXPECT_LT(moving_force_field(m, m.x0 + 2.0, 2.0), 0.0);  // behind it: the wake
  EXPECT_THROW((void)moving_force_steady_deflection(m), std::invalid_argument);
}

TEST(MovingForce, TheWaveSpeedIsResonantAndRefused) {
  EXPECT_THROW((void)moving_force_deflection(load(3.0, 2.0), 1.0), std::invalid_argument);
  EXPECT_THROW((void)moving_force_steady_deflection(load(0.0, 1.0)), std::invalid_argument);
}

}  // namespace
