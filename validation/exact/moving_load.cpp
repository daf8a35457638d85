#include "validation/exact/moving_load.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/special_functions/bessel.hpp>

#include "core/scene.hpp"

namespace stringimpact::validation {

MovingForce moving_force_of(const Scene& s) {
  MovingForce m;
  m.rho = s.string.density;
  m.tension = s.string.tension;
  m.support = s.string.support_stiffness;
  m.force = s.impactor.force;
  m.speed = s.impactor.tangential_speed;
  m.x0 = s.impactor.position;
  return m;
}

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

// One image: start X, speed V, sign σ, acting on τ ∈ [0, t_end].
struct Image {
  double X, V, sigma;
};

// The interval of the image's past inside the backward light cone of (x, t), cut to t_end.
bool image_interval(double a, const Image& im, double x, double t, double t_end, double& lo,
                    double& hi) {
  lo = 0;
  hi = std::min(t, t_end);
  const double xi = x - im.X;
  const auto constrain = [&](double c, double d) {
    if (c > 0) hi = std::min(hi, d / c);
    else if (c < 0) lo = std::max(lo, d / c);
    else if (!(d > 0)) hi = lo;
  };
  constrain(a - im.V, a * t - xi);
  constrain(a + im.V, a * t + xi);
  return hi > lo;
}

std::vector<Image> images(const MovingForce& m, const Ends& e, double x, double t) {
  const double a = std::sqrt(m.tension / m.rho), v = m.speed, x0 = m.x0;
  std::vector<Image> out;
  if (e.left && e.right) {
    const double L = *e.right - *e.left, reach = (a + std::abs(v)) * t + 2 * L;
    const long long N = static_cast<long long>(std::ceil((std::abs(x - x0) + reach) / (2 * L))) + 1;
    for (long long n = -N; n <= N; ++n) {
      out.push_back({x0 + 2.0 * static_cast<double>(n) * L, v, 1});
      out.push_back({2 * *e.left - x0 + 2.0 * static_cast<double>(n) * L, -v, -1});
    }
  } else {
    out.push_back({x0, v, 1});
    if (e.left) out.push_back({2 * *e.left - x0, -v, -1});
    if (e.right) out.push_back({2 * *e.right - x0, -v, -1});
  }
  return out;
}

}  // namespace

double moving_force_end_time(const MovingForce& m, const Ends& e) {
  const double inf = std::numeric_limits<double>::infinity();
  if (m.speed > 0 && e.right) return (*e.right - m.x0) / m.speed;
  if (m.speed < 0 && e.left) return (*e.left - m.x0) / m.speed;
  return inf;
}

double moving_force_field_ends(const MovingForce& m, const Ends& e, double x, double t) {
  check(m);
  if (!(t > 0)) return 0.0;
  if ((e.left && x <= *e.left) || (e.right && x >= *e.right)) return 0.0;
  const double a = std::sqrt(m.tension / m.rho), h = std::sqrt(m.support / m.rho);
  const double t_end = moving_force_end_time(m, e), scale = -m.force / (2 * m.rho * a);
  double u = 0;
  for (const Image& im : images(m, e, x, t)) {
    double lo, hi;
    if (!image_interval(a, im, x, t, t_end, lo, hi)) continue;
    double I = hi - lo;
    if (h > 0) {
      const auto f = [&](double tau) {
        const double s = t - tau, r = (x - im.X - im.V * tau) / a;
        return boost::math::cyl_bessel_j(0, h * std::sqrt(std::max(0.0, s * s - r * r)));
      };
      double err = 0;
      I = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, lo, hi, 12, 1e-13, &err);
    }
    u += im.sigma * scale * I;
  }
  return u;
}

double moving_force_deflection_ends(const MovingForce& m, const Ends& e, double t, double* d_dt) {
  check(m);
  const double a = std::sqrt(m.tension / m.rho), h = std::sqrt(m.support / m.rho), v = m.speed;
  const double t_end = moving_force_end_time(m, e), scale = -m.force / (2 * m.rho * a);
  const double x = m.x0 + v * t;
  if (!(t > 0)) {
    if (d_dt) *d_dt = scale;
    return 0.0;
  }
  double u = 0, du = 0;
  for (const Image& im : images(m, e, x, t)) {
    double lo, hi;
    if (!image_interval(a, im, x, t, t_end, lo, hi)) continue;
    const double xi = x - im.X;
    // Along x = x0 + v t the constraint lines move: a τ limit set by (a ∓ V) τ = a t ∓ ξ moves at
    // (a ∓ v)/(a ∓ V) (dξ/dt = v); the integrand is J0(0) = 1 there. A limit at 0 or t_end is fixed.
    // Where both constraint lines pass through the limit (the load at an end, t = t_end: the
    // mirror's two lines meet there) the one that binds just before t counts: the left
    // derivative, the larger rate for an upper limit and the smaller for a lower one.
    const auto rate_of = [&](double lim, bool upper) {
      const double c1 = a - im.V, c2 = a + im.V;
      const bool on1 =
          c1 != 0 && std::abs(lim - (a * t - xi) / c1) <= 1e-12 * std::max(1.0, std::abs(lim));
      const bool on2 =
          c2 != 0 && std::abs(lim - (a * t + xi) / c2) <= 1e-12 * std::max(1.0, std::abs(lim));
      const double r1 = on1 ? (a - v) / c1 : 0.0, r2 = on2 ? (a + v) / c2 : 0.0;
      if (on1 && on2) return upper ? std::max(r1, r2) : std::min(r1, r2);
      return on1 ? r1 : r2;
    };
    const auto rate = [&](double lim) { return rate_of(lim, lim == hi); };
    const bool own = im.sigma > 0 && im.X == m.x0;  // the load itself: its limit is τ = t
    double I = hi - lo, dI = 0;
    if (own) {
      // Under the load q = γ²(t − τ)² and the upper limit is τ = t (J0(0) = 1 there, moving at 1).
      const double g = std::sqrt(std::max(0.0, (1 - v / a) * (1 + v / a)));
      // hi is t unless t_end cut it (the cone's constraints give t to rounding: compare so).
      const bool upper_is_t = std::abs(hi - t) <= 1e-12 * std::max(1.0, t);
      dI = (upper_is_t ? 1.0 : 0.0) - (lo > 0 ? rate(lo) : 0.0);
      if (h > 0) {
        const auto f = [&](double tau) { return boost::math::cyl_bessel_j(0, h * g * (t - tau)); };
        double err = 0;
        I = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, lo, hi, 12, 1e-13, &err);
        // d/dt of J0(hγ(t − τ)) integrated: −hγ ∫ J1(hγ(t − τ)) dτ.
        const auto df = [&](double tau) {
          return -h * g * boost::math::cyl_bessel_j(1, h * g * (t - tau));
        };
        dI += boost::math::quadrature::gauss_kronrod<double, 61>::integrate(df, lo, hi, 12, 1e-13, &err);
        // The limit τ = t carries J0(0) = 1 only if it is τ = t (not t_end).
      }
    } else {
      const double f_hi = 1.0, f_lo = 1.0;  // on a constraint line q = 0: J0(0) = 1
      dI = (rate(hi) != 0 ? f_hi * rate(hi) : 0.0) - (rate(lo) != 0 ? f_lo * rate(lo) : 0.0);
      if (h > 0) {
        const auto f = [&](double tau) {
          const double s = t - tau, r = (xi - im.V * tau) / a;
          return boost::math::cyl_bessel_j(0, h * std::sqrt(std::max(0.0, s * s - r * r)));
        };
        // d/dt along the load of J0(h √q), q = s² − r², s = t − τ, r = (x − X − Vτ)/a:
        // dq/dt = 2 s − 2 r v/a; dJ0(h√q)/dq = −h J1(h√q)/(2√q) (→ −h²/4 as q → 0).
        const auto df = [&](double tau) {
          const double s = t - tau, r = (xi - im.V * tau) / a;
          const double q = std::max(0.0, s * s - r * r), z = h * std::sqrt(q);
          const double dj = z > 1e-8 ? -h * boost::math::cyl_bessel_j(1, z) / (2 * std::sqrt(q))
                                     : -h * h / 4;
          return dj * (2 * s - 2 * r * v / a);
        };
        double err = 0;
        I = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, lo, hi, 12, 1e-13, &err);
        dI += boost::math::quadrature::gauss_kronrod<double, 61>::integrate(df, lo, hi, 12, 1e-13, &err);
      }
    }
    u += im.sigma * scale * I;
    du += im.sigma * scale * dI;
  }
  if (d_dt) *d_dt = du;
  return u;
}

std::vector<double> moving_force_kinks_ends(const MovingForce& m, const Ends& e, double t_stop) {
  check(m);
  const double a = std::sqrt(m.tension / m.rho), v = m.speed;
  std::vector<double> out;
  // Image (X, V): its emission at τ = 0 reaches the load x0 + v t when (a ∓ V)·0 = a t ∓ ξ, ξ =
  // x0 + v t − X: t = (X − x0)/(a + v) ahead of the load, (x0 − X)/(a − v) behind it.
  for (const Image& im : images(m, e, m.x0, t_stop)) {
    if (im.sigma > 0 && im.X == m.x0) continue;
    const double d = im.X - m.x0;
    const double t = d > 0 ? d / (a + v) : -d / (a - v);
    if (t > 0 && t < t_stop) out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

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
  check(m);
  const double a = std::sqrt(m.tension / m.rho), h = std::sqrt(m.support / m.rho);
  if (!(t > 0) || !(std::abs(m.speed) < a)) return 0.0;
  // Under the load q = γ² (t − τ)² exactly: formed as (t − τ)² − (v (t − τ)/a)² it would lose
  // the digits of 1 − v²/a² near the wave speed (5e-13 at v/a = 0.9999).
  const double g = std::sqrt((1 - m.speed / a) * (1 + m.speed / a));
  const double scale = -m.force / (2 * m.rho * a);
  if (h == 0) return scale * t;
  const auto f = [&](double s) { return boost::math::cyl_bessel_j(0, h * g * s); };
  double err = 0;
  return scale * boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, 0.0, t, 12, 1e-14,
                                                                             &err);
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
