// The guided mass on a string with fixed ends at h = 0 (validation/exact/moving_mass_ends.hpp)
// against what is known independently: the bounded central impact's method of steps (v = 0),
// the infinite string's closed form before the first reflection, the mass's own equation
// (its deflection integrated from its velocity against the image sum), and the singular
// approach to an end.
#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_mass_ends.hpp"

namespace si = stringimpact::validation;

namespace {

si::MovingMassEndsParams ends_params(double v, double x0, double P, double v1, bool hold) {
  si::MovingMassEndsParams p;
  p.mass = 2;  // rho = T = 1: Z = 2, mu = 1
  p.force = P;
  p.v1 = v1;
  p.speed = v;
  p.x0 = x0;
  p.left = -1.0;
  p.right = 1.0;
  p.hold = hold;
  return p;
}

}  // namespace

// v = 0 at the middle is seed 001's bounded central impact (tau = c t/L, L = 1, beta = m/2).
TEST(MovingMassEnds, AtRestInTheMiddleIsTheBoundedCentralImpact) {
  for (double m : {0.5, 2.0, 7.0}) {
    si::MovingMassEndsParams p = ends_params(0, 0, 0, 1, true);
    p.mass = m;
    const si::MovingMassEnds h(p, 7.5);
    for (double t : {0.3, 1.7, 2.5, 3.9, 5.2, 7.4}) {
      const si::BoundedCentralValue b = si::bounded_central(m / 2, t);
      const si::MovingMassEndsState s = h.at(t);
      EXPECT_NEAR(s.u0, b.w, 1e-13) << "m " << m << " t " << t;
      EXPECT_NEAR(s.v, b.w_dot, 1e-13) << "m " << m << " t " << t;
      EXPECT_NEAR(s.force, 2 * b.force, 1e-12) << "m " << m << " t " << t;
    }
    p.hold = false;
    const si::MovingMassEnds e(p, 40);
    const si::BoundedCentralEnd be = si::bounded_central_end(m / 2);
    ASSERT_TRUE(e.lifted_off()) << m;
    EXPECT_NEAR(e.t_stop(), be.tau3, 1e-12 * be.tau3) << m;
    EXPECT_NEAR(e.at(e.t_stop()).v, be.K, 1e-12) << m;
  }
}

// Before the first reflection reaches it, the load sees the infinite string: u0' = -c + (-v1 +
// c) e^{-t}, c = P mu/m (mu = 1, m = 2).
TEST(MovingMassEnds, BeforeTheFirstReflectionItIsTheInfiniteString) {
  const double v = 0.5, x0 = -0.6, P = 1, v1 = 0.5, c = P / 2;
  const si::MovingMassEnds h(ends_params(v, x0, P, v1, true), 2.8);
  // The left end's reflection: emitted at 0 from x0, back at the load when (t + 0.4) + 0.4 = ...
  // a t = 0.8 + v t, t = 0.8/(1 - v) = 1.6.
  for (double t : {0.1, 0.7, 1.5}) {
    const si::MovingMassEndsState s = h.at(t);
    EXPECT_NEAR(s.v, -c + (-v1 + c) * std::exp(-t), 1e-14) << t;
    EXPECT_NEAR(s.u0, -c * t + (-v1 + c) * (1 - std::exp(-t)), 1e-14) << t;
  }
  EXPECT_GT(std::abs(h.at(2.5).v - (-c + (-v1 + c) * std::exp(-2.5))), 1e-3);
}

// The image sum's u(l(t), t) against the mass's own deflection -v1 t + int (G - P s)/m: they
// agree only where F solves the retarded equation. Moving right and left, held and lifting off,
// both ends and one end.
TEST(MovingMassEnds, TheStringAndTheMassAgreeOnTheDeflection) {
  struct Case {
    double v, x0, P, v1;
    bool hold;
    double t_max;
    int ends;  // 2 both, -1 left only, 1 right only
  };
  for (const Case& k : {Case{0.5, -0.6, 1, 0.5, true, 2.88, 2}, Case{0.9, -0.6, 1, 0.5, true, 1.75, 2},
                        Case{-0.2, 0.3, 1, 0.5, true, 6, 2}, Case{0.5, -0.6, 1, 1, false, 2.88, 2},
                        Case{0.5, 0, 0.5, 1, true, 1.9, 1}, Case{0.5, 0, 1, 0.5, true, 6, -1}}) {
    si::MovingMassEndsParams p = ends_params(k.v, k.x0, k.P, k.v1, k.hold);
    if (k.ends == 1) p.left.reset();
    if (k.ends == -1) p.right.reset();
    const si::MovingMassEnds h(p, k.t_max);
    EXPECT_GE(h.breakpoints(), 2u) << "v " << k.v << " x0 " << k.x0 << " ends " << k.ends;
    EXPECT_LT(h.tail_error(), 1e-13);
    double worst = 0;
    for (int i = 1; i <= 40; ++i) {
      const double t = h.t_stop() * i / 40;
      worst = std::max(worst, std::abs(h.at(t).u0 - h.mass_deflection(t)));
    }
    EXPECT_LT(worst, 1e-12) << "v " << k.v << " x0 " << k.x0 << " ends " << k.ends;
  }
}

// Nearing the end it moves towards, the reflections bounce back shorter and stronger by c =
// (a + v)/(a - v) each time. Measured (v = 0.5 from 0.5 on ends -1/1, m = 2, v1 = 1, P = 0; t_e =
// 1): the deflection under the mass tends to a finite -0.47086 (not to the end's 0: the string's
// slope between the mass and the end grows without bound, outside the small-slope model), u0'
// grows like 0.96 per decade of t_e - t (log), and F (t_e - t) stays of order 1 (F ~ 1/(t_e - t)).
TEST(MovingMassEnds, TheMassNearingAnEndIsSingular) {
  const double v = 0.5, x0 = 0.5, t_e = (1 - x0) / v;
  std::vector<double> u0, du0;
  for (double eps : {1e-2, 1e-3, 1e-4, 1e-5}) {
    const si::MovingMassEnds h(ends_params(v, x0, 0, 1, true), t_e - eps);
    const si::MovingMassEndsState s = h.at(t_e - eps);
    EXPECT_GT(s.force * eps, 0.3) << eps;
    EXPECT_LT(s.force * eps, 3.0) << eps;
    EXPECT_LT(h.tail_error(), 1e-11) << eps;
    u0.push_back(s.u0);
    du0.push_back(s.v);
  }
  for (std::size_t i = 1; i < du0.size(); ++i) {
    EXPECT_GT(du0[i] - du0[i - 1], 0.4) << i;  // per decade
    EXPECT_LT(du0[i] - du0[i - 1], 1.5) << i;
  }
  EXPECT_LT(std::abs(u0[3] - u0[2]), 1e-3);
  EXPECT_LT(u0[3], -0.4);  // it does not tend to 0
  EXPECT_THROW(si::MovingMassEnds(ends_params(v, x0, 0, 1, true), t_e), std::invalid_argument);
}
