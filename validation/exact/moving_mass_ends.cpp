#include "validation/exact/moving_mass_ends.hpp"

#include "validation/exact/chebyshev.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/tools/toms748_solve.hpp>

namespace stringimpact::validation {
namespace {

constexpr int kN = 24;                        // Chebyshev points (first kind) per panel
constexpr std::size_t kMaxBreakpoints = 200000;
constexpr std::size_t kMaxPanels = 400000;
constexpr double kTail = 2e-15;               // the panel's Chebyshev tail per its scale
constexpr int kMaxDepth = 24;                 // halvings of an interval's panel
constexpr int kSamples = 96;                  // per panel, for the extremes and the lift-off

const ChebyshevNodes& cheb1() {
  static const ChebyshevNodes c(kN);
  return c;
}

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

}  // namespace

MovingMassEnds::MovingMassEnds(const MovingMassEndsParams& p, double t_max) : p_(p) {
  if (!(p.rho > 0 && p.tension > 0 && p.mass > 0 && p.force >= 0 && p.v1 >= 0 &&
        std::isfinite(p.rho) && std::isfinite(p.tension) && std::isfinite(p.mass) &&
        std::isfinite(p.force) && std::isfinite(p.v1) && std::isfinite(p.speed) &&
        std::isfinite(p.x0)))
    throw std::invalid_argument("moving mass on ends: rho, tension, mass > 0; force, v1 >= 0");
  if (!p.left && !p.right) throw std::invalid_argument("moving mass on ends: no end");
  if ((p.left && !(*p.left < p.x0)) || (p.right && !(p.x0 < *p.right)))
    throw std::invalid_argument("moving mass on ends: x0 must lie between the ends");
  if (!(t_max > 0 && std::isfinite(t_max)))
    throw std::invalid_argument("moving mass on ends: t_max must be positive and finite");
  a_ = std::sqrt(p.tension / p.rho);
  if (!(std::abs(p.speed) < a_)) throw std::invalid_argument("moving mass on ends: |v| >= a");
  Z_ = 2 * p.rho * a_;
  mu_ = p.mass / Z_;
  const double v = p.speed, a = a_;
  // The time the load reaches an end: the history must stop before it.
  double t_e = std::numeric_limits<double>::infinity();
  if (v > 0 && p.right) t_e = (*p.right - p.x0) / v;
  if (v < 0 && p.left) t_e = (*p.left - p.x0) / v;
  if (!(t_max < t_e))
    throw std::invalid_argument("moving mass on ends: t_max = " + num(t_max) +
                                " reaches the end at t = " + num(t_e));

  // The images and the breakpoints: 0, each image's kink, closed under every s⁻¹ up to t_max
  // (validation/exact/images.hpp).
  std::vector<double> br;
  try {
    images_ = path_images(a, v, p.x0, p.left, p.right, t_max, 1000000);
  } catch (const std::length_error&) {
    throw std::runtime_error("moving mass on ends: more than 2e6 images before t_max");
  }
  try {
    br = front_arrivals(images_, t_max, 1e-13 * std::max(t_max, mu_), kMaxBreakpoints);
  } catch (const std::length_error&) {
    throw std::runtime_error(
        "moving mass on ends: more than " + std::to_string(kMaxBreakpoints) +
        " breakpoints (front arrivals at the load) before t_max = " + num(t_max) +
        ": the reflections between the load and the end it approaches accumulate at the "
        "time it reaches it (each bounce shorter by (a + |v|)/(a - |v|)); shorten run.t_max");
  }
  n_breaks_ = br.size();
  br.push_back(t_max);

  // The march, panel by panel in time order.
  t_stop_ = t_max;
  double Fscale = Z_ * p.v1 + p.force;
  max_force_ = min_force_ = Z_ * p.v1;
  max_deflection_ = 0;
  for (std::size_t k = 0; k + 1 < br.size() && !lifted_; ++k) {
    const double lo = br[k], hi = br[k + 1];
    if (!(hi > lo)) continue;
    const int pieces = static_cast<int>(std::ceil((hi - lo) / (0.5 * mu_)));
    struct Item {
      double a, b;
      int depth;
      double parent;  // the tail ratio of the panel it halves (inf: none)
    };
    std::vector<Item> work;  // a stack, latest last
    for (int i = pieces - 1; i >= 0; --i)
      work.push_back({lo + (hi - lo) * i / pieces,
                      i + 1 == pieces ? hi : lo + (hi - lo) * (i + 1) / pieces, 0,
                      std::numeric_limits<double>::infinity()});
    while (!work.empty() && !lifted_) {
      const auto [pa, pb, depth, parent] = work.back();
      work.pop_back();
      Panel pn;
      const double ratio = build_panel(pa, pb, pn, Fscale);
      // Halved until the tail is below kTail of the scale, or until halving stops shrinking it
      // (the rounding floor of the values, ~1e-14 where F is large): the tail is kept as the
      // history's error (tail_error()).
      if (ratio > kTail && depth < kMaxDepth && ratio < 0.5 * parent) {
        const double mid = 0.5 * (pa + pb);
        work.push_back({mid, pb, depth + 1, ratio});
        work.push_back({pa, mid, depth + 1, ratio});
        continue;
      }
      tail_ = std::max(tail_, ratio);
      if (panels_.size() >= kMaxPanels)
        throw std::runtime_error("moving mass on ends: more than " + std::to_string(kMaxPanels) +
                                 " panels before t_max = " + num(t_max) + "; shorten run.t_max");
      // Lift-off: a front that drives F below zero at the panel's start, or its first zero inside.
      if (!p.hold) {
        const double f0 = clenshaw(pn.F, -1.0);
        if (pa > 0 && f0 < 0) {
          lifted_ = true;
          t_stop_ = pa;
          break;
        }
        double prev = f0;
        for (int i = 1; i <= kSamples; ++i) {
          const double x = -1 + 2.0 * i / kSamples, f = clenshaw(pn.F, x);
          if (f < 0 && (prev > 0 || (prev == 0 && pa > 0))) {
            std::uintmax_t it = 100;
            const auto fz = [&](double y) { return clenshaw(pn.F, y); };
            const double x0 = -1 + 2.0 * (i - 1) / kSamples;
            const auto r = boost::math::tools::toms748_solve(
                fz, x0, x, prev, f, boost::math::tools::eps_tolerance<double>(52), it);
            const double xr = 0.5 * (r.first + r.second);
            t_stop_ = 0.5 * (pa + pb) + 0.5 * (pb - pa) * xr;
            lifted_ = true;
            break;
          }
          prev = f;
        }
      }
      panels_.push_back(std::move(pn));
      const Panel& q = panels_.back();
      const double end = std::min(q.b, t_stop_);
      for (int i = 0; i <= kSamples; ++i) {
        const double t = q.a + (end - q.a) * i / kSamples;
        const MovingMassEndsState s = at(t);
        max_force_ = std::max(max_force_, s.force);
        min_force_ = std::min(min_force_, s.force);
        if (std::abs(s.u0) > std::abs(max_deflection_)) max_deflection_ = s.u0;
        Fscale = std::max(Fscale, std::abs(s.force));
      }
    }
  }
}

const MovingMassEnds::Panel& MovingMassEnds::panel_of(double t) const {
  auto it = std::upper_bound(panels_.begin(), panels_.end(), t,
                             [](double x, const Panel& p) { return x < p.a; });
  if (it != panels_.begin()) --it;
  return *it;
}

double MovingMassEnds::F_at(double t) const {
  const Panel& p = panel_of(t);
  return clenshaw(p.F, std::clamp((2 * t - p.a - p.b) / (p.b - p.a), -1.0, 1.0));
}

double MovingMassEnds::G_at(double t) const {
  if (!(t > 0)) return 0.0;
  const Panel& p = panel_of(t);
  return clenshaw(p.G, std::clamp((2 * t - p.a - p.b) / (p.b - p.a), -1.0, 1.0));
}

double MovingMassEnds::q_at(double t) const {
  double q = Z_ * p_.v1 + p_.force * t / mu_;
  for (const PathImage& im : images_) {
    double c = 0;
    const double s = im.s(t, &c);
    if (s > 0) q -= im.sign * c * F_at(s);
  }
  return q;
}

double MovingMassEnds::build_panel(double a, double b, Panel& out, double scale) const {
  const ChebyshevNodes& ch = cheb1();
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  std::vector<double> qv(kN), Gv(kN), Fv(kN);
  for (int j = 0; j < kN; ++j) qv[j] = q_at(mid + half * ch.x[j]);
  const std::vector<double> qc = ch.coefficients(qv);
  double qs = 0;
  for (double x : qv) qs = std::max(qs, std::abs(x));
  const double sc = std::max({scale, qs, 1e-300});
  const double Ga = panels_.empty() ? 0.0 : clenshaw(panels_.back().G, 1.0);
  // G(t) = e^{−(t−a)/μ} G(a) + ∫_a^t e^{−(t−s)/μ} q(s) ds, q from its interpolant.
  const auto G_of = [&](double t) {
    const auto f = [&](double s) {
      return std::exp(-(t - s) / mu_) * clenshaw(qc, (s - mid) / half);
    };
    return std::exp(-(t - a) / mu_) * Ga + boost::math::quadrature::gauss<double, 30>::integrate(f, a, t);
  };
  for (int j = 0; j < kN; ++j) {
    const double t = mid + half * ch.x[j];
    Gv[j] = G_of(t);
    Fv[j] = qv[j] - Gv[j] / mu_;
  }
  out.a = a;
  out.b = b;
  out.F = ch.coefficients(Fv);
  out.G = ch.coefficients(Gv);
  return std::max(chebyshev_tail(qc), chebyshev_tail(out.F)) / sc;
}

MovingMassEndsState MovingMassEnds::at(double t) const {
  MovingMassEndsState s;
  s.t = t;
  const double G = G_at(t);
  double u = G;
  for (const PathImage& im : images_) {
    const double si = im.s(t);
    if (si > 0) u += im.sign * G_at(si);
  }
  s.u0 = -u / Z_;
  s.v = -p_.v1 + (G - p_.force * t) / p_.mass;
  s.force = t > 0 ? F_at(t) : Z_ * p_.v1;
  return s;
}

double MovingMassEnds::mass_deflection(double t) const {
  double I = 0;
  for (const Panel& p : panels_) {
    if (!(p.a < t)) break;
    const double b = std::min(p.b, t), mid = 0.5 * (p.a + p.b), half = 0.5 * (p.b - p.a);
    I += boost::math::quadrature::gauss<double, 30>::integrate(
        [&](double s) { return clenshaw(p.G, (s - mid) / half); }, p.a, b);
  }
  return -p_.v1 * t + (I - 0.5 * p_.force * t * t) / p_.mass;
}

}  // namespace stringimpact::validation
