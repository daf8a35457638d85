#include "validation/exact/moving_load.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/special_functions/bessel.hpp>

namespace stringimpact::validation {
namespace {

void check(const MovingForce& m) {
  if (!(m.rho > 0 && m.tension > 0 && m.support >= 0 && std::isfinite(m.rho) &&
        std::isfinite(m.tension) && std::isfinite(m.support)))
    throw std::invalid_argument("moving force: rho, tension > 0 and support >= 0, finite");
  if (!std::isfinite(m.force) || !std::isfinite(m.speed) || !std::isfinite(m.x0))
    throw std::invalid_argument("moving force: force, speed and x0 must be finite");
  const double a = std::sqrt(m.tension / m.rho);
  if (std::abs(std::abs(m.speed) - a) <= 1e-12 * a)
    throw std::invalid_argument(
        "moving force: |v| = a is resonant (the load rides on its own front and the deflection "
        "under it grows without bound); got v/a = " + std::to_string(m.speed / a));
}

}  // namespace

double moving_force_field(const MovingForce& m, double x, double t) {
  check(m);
  if (!(t > 0)) return 0.0;
  const double a = std::sqrt(m.tension / m.rho), h = std::sqrt(m.support / m.rho);
  const double xi = x - m.x0, v = m.speed;
  // I = {τ ∈ [0, t] : (a − v) τ < a t − ξ and (a + v) τ < a t + ξ}.
  double lo = 0, hi = t;
  const auto constrain = [&](double c, double d) {
    if (c > 0) hi = std::min(hi, d / c);
    else if (c < 0) lo = std::max(lo, d / c);
    else if (!(d > 0)) hi = lo;  // 0 < d fails: empty
  };
  constrain(a - v, a * t - xi);
  constrain(a + v, a * t + xi);
  if (!(hi > lo)) return 0.0;
  const double scale = -m.force / (2 * m.rho * a);
  if (h == 0) return scale * (hi - lo);
  const auto f = [&](double tau) {
    const double s = t - tau, r = (xi - v * tau) / a;
    const double q = std::max(0.0, s * s - r * r);
    return boost::math::cyl_bessel_j(0, h * std::sqrt(q));
  };
  double err = 0;
  const double I = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(
      f, lo, hi, 12, 1e-13, &err);
  return scale * I;
}

double moving_force_deflection(const MovingForce& m, double t) {
  return moving_force_field(m, m.x0 + m.speed * t, t);
}

double moving_force_steady_deflection(const MovingForce& m) {
  check(m);
  const double a = std::sqrt(m.tension / m.rho);
  if (!(m.support > 0))
    throw std::invalid_argument("moving force: no steady state without a support (k = 0: "
                                "the deflection grows like t)");
  if (!(std::abs(m.speed) < a))
    throw std::invalid_argument("moving force: above the wave speed the string under the load "
                                "stays at rest (no steady deflection)");
  const double g = std::sqrt(1 - (m.speed / a) * (m.speed / a));
  return -m.force / (2 * std::sqrt(m.support * m.tension) * g);
}

}  // namespace stringimpact::validation
