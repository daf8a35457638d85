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

// ---- a string with fixed ends: the image sources against Fryba's modal solution ----------------

namespace {

using stringimpact::validation::Ends;
using stringimpact::validation::moving_force_deflection_ends;
using stringimpact::validation::moving_force_end_time;
using stringimpact::validation::moving_force_field_ends;

// Fryba's modal solution of a moving force on a fixed-fixed string [xl, xr]: u = sum q_n(t)
// sin(n pi (x - xl)/L), q_n'' + w_n^2 q_n = -(2P/(rho L)) sin(Om_n t + phi_n), w_n^2 =
// (n pi a/L)^2 + h^2, Om_n = n pi v/L, phi_n = n pi (x0 - xl)/L, q_n(0) = q_n'(0) = 0, in closed
// form (Duhamel on each mode). The series at a point away from the load converges like 1/N.
double fryba(const MovingForce& m, double xl, double xr, double x, double t, int modes) {
  const double L = xr - xl, a = std::sqrt(m.tension / m.rho), h2 = m.support / m.rho;
  double u = 0;
  for (int n = 1; n <= modes; ++n) {
    const double k = n * std::numbers::pi / L, w = std::sqrt(k * k * a * a + h2), Om = k * m.speed,
                 phi = k * (m.x0 - xl);
    const double I = 0.5 * ((std::sin(w * t - phi) - std::sin(w * t - phi - (w + Om) * t)) / (w + Om) -
                            (std::sin(w * t + phi) - std::sin(w * t + phi - (w - Om) * t)) / (w - Om));
    u += -(2 * m.force / (m.rho * L * w)) * I * std::sin(k * (x - xl));
  }
  return u;
}

}  // namespace

TEST(MovingForceEnds, ImagesMatchFrybasModalSolution) {
  for (double k : {0.0, 1.0}) {
    MovingForce m = load(k, 0.6);  // rho = 2, T = 8 (a = 2), v/a = 0.3, x0 = 0.25
    const Ends e{-1.0, 2.0};
    for (double t : {1.3, 2.9}) {  // after the first reflections have met the load
      ASSERT_LT(t, moving_force_end_time(m, e));
      for (double x : {-0.6, 0.9, 1.7}) {
        const double img = moving_force_field_ends(m, e, x, t);
        const double modal = fryba(m, -1, 2, x, t, 40000);
        EXPECT_NEAR(img, modal, 1e-4 * std::abs(modal) + 1e-6) << "k=" << k << " t=" << t << " x=" << x;
      }
    }
  }
}

TEST(MovingForceEnds, FixedEndsHoldAndTheFreeFieldLastsUntilTheFirstReflection) {
  const MovingForce m = load(1.0, 0.8);
  const Ends e{-1.0, 2.0};
  for (double t : {0.5, 1.5, 3.0}) {
    EXPECT_NEAR(moving_force_field_ends(m, e, 2.0 - 1e-9, t), 0.0, 1e-8);
    EXPECT_NEAR(moving_force_field_ends(m, e, -1.0 + 1e-9, t), 0.0, 1e-8);
  }
  // Before the first reflection (from the left end, 1.25/a) reaches the load the field there is
  // the infinite string's.
  const double t = 0.3;
  EXPECT_NEAR(moving_force_deflection_ends(m, e, t), moving_force_deflection(m, t), 1e-15);
}

TEST(MovingForceEnds, DerivativeAlongTheLoadMatchesAFiniteDifference) {
  for (double k : {0.0, 1.0}) {
    const MovingForce m = load(k, -0.8);
    const Ends e{-1.0, 2.0};
    for (double t : {0.4, 1.7, 3.2}) {
      double d = 0;
      moving_force_deflection_ends(m, e, t, &d);
      const double eps = 1e-5;
      const double fd = (moving_force_deflection_ends(m, e, t + eps) -
                         moving_force_deflection_ends(m, e, t - eps)) / (2 * eps);
      EXPECT_NEAR(d, fd, 1e-7) << "k=" << k << " t=" << t;
    }
  }
  // The load reaches the right end at (2 - 0.25)/v.
  EXPECT_DOUBLE_EQ(moving_force_end_time(load(1, 0.5), Ends{-1.0, 2.0}), 1.75 / 0.5);
}
