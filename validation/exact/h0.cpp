// validation/exact/h0.cpp — the exact h = 0 reduction; see h0.hpp.
#include "validation/exact/h0.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <boost/numeric/odeint.hpp>

namespace stringimpact::validation {
namespace {

// The groups of physics.md from the raw fields (as analytic.cpp computes them).
struct H0Groups {
  double a, mu, v1, v2;
};
H0Groups h0_groups(const Scene& scene) {
  H0Groups g{};
  const double rho = scene.string.density;
  g.a = std::sqrt(scene.string.tension / rho);
  g.mu = scene.impactor.mass / (2 * rho * g.a);
  g.v1 = scene.impactor.normal_speed;
  g.v2 = scene.impactor.tangential_speed;
  return g;
}

// Solves  a² q − (v2²/2)(e^{2q} − 1) + C = 0  for q = ln(l'/v2) ≤ 0, where
// C = (v1²/2)(1 − e^{−2t/μ}) ∈ [0, v1²/2]. The left side is increasing
// (a² − v2² e^{2q} > 0 for q ≤ 0 since |v2| < a) and concave in q, so Newton from
// q = 0 lands left of the root after one step and then climbs to it monotonically:
// it cannot jump to the second, unphysical root (q > 0, |l'| > |v2|).
double solve_log_ratio(double a, double v2, double C) {
  if (C <= 0) return 0.0;
  const double a2 = a * a, b2 = v2 * v2;
  double q = 0.0;
  for (int it = 0; it < 200; ++it) {
    const double e = std::exp(2 * q);
    const double g = a2 * q - 0.5 * b2 * (e - 1) + C;
    const double dg = a2 - b2 * e;
    const double dq = -g / dg;
    q += dq;
    if (q > 0) q = 0;  // cannot happen in exact arithmetic (concavity); guard rounding
    if (std::abs(dq) <= 1e-16 * std::max(1.0, std::abs(q))) break;
  }
  return q;
}

// The reduced h = 0 law for (l, l'): l'' = −μ u0''² l'/(a² − l'²), u0'' = (v1/μ) e^{−t/μ}.
struct H0Rhs {
  double a2, mu, v1;
  void operator()(const std::array<double, 2>& x, std::array<double, 2>& dxdt, double t) const {
    const double f = (v1 / mu) * std::exp(-t / mu);
    dxdt[0] = x[1];
    dxdt[1] = -mu * f * f * x[1] / (a2 - x[1] * x[1]);
  }
};

}  // namespace

// Integrates (l, l') over the sorted times `ts` (ts[0] may be 0); fills l and l'.
void h0_integrate(const Scene& scene, const std::vector<double>& ts, std::vector<double>& l,
                  std::vector<double>& w) {
  namespace odeint = boost::numeric::odeint;
  const H0Groups g = h0_groups(scene);
  l.assign(ts.size(), scene.impactor.position);
  w.assign(ts.size(), g.v2);
  if (g.v2 == 0 || ts.empty()) {  // l' ≡ 0 exactly
    return;
  }
  std::array<double, 2> x{scene.impactor.position, g.v2};
  using stepper_t = odeint::runge_kutta_dopri5<std::array<double, 2>>;
  auto stepper = odeint::make_dense_output(1e-14, 1e-14, stepper_t());
  std::vector<double> times;
  times.reserve(ts.size() + 1);
  if (ts.front() > 0) times.push_back(0.0);
  times.insert(times.end(), ts.begin(), ts.end());
  const std::size_t offset = times.size() - ts.size();
  std::size_t k = 0;
  auto observer = [&](const std::array<double, 2>& s, double) {
    if (k >= offset) {
      l[k - offset] = s[0];
      w[k - offset] = s[1];
    }
    ++k;
  };
  const double dt0 = 1e-3 * g.mu;
  odeint::integrate_times(stepper, H0Rhs{g.a * g.a, g.mu, g.v1}, x, times.begin(), times.end(),
                          dt0, observer);
}

PointState h0_point(const Scene& scene, double t, double l, double w) {
  const H0Groups g = h0_groups(scene);
  PointState s;
  s.t = t;
  const double e = std::exp(-t / g.mu);
  s.u0 = g.mu * g.v1 * std::expm1(-t / g.mu);  // μ v1 (e^{−t/μ} − 1)
  s.v = -g.v1 * e;
  s.l = l;
  s.w = w;
  return s;
}

double h0_tangential_velocity(const Scene& scene, double t) {
  const H0Groups g = h0_groups(scene);
  if (g.v2 == 0) return 0.0;
  const double C = -0.5 * g.v1 * g.v1 * std::expm1(-2 * t / g.mu);
  return g.v2 * std::exp(solve_log_ratio(g.a, g.v2, C));
}

double h0_terminal_tangential_velocity(const Scene& scene) {
  const H0Groups g = h0_groups(scene);
  if (g.v2 == 0) return 0.0;
  return g.v2 * std::exp(solve_log_ratio(g.a, g.v2, 0.5 * g.v1 * g.v1));
}

PointState h0_state(const Scene& scene, double t) {
  std::vector<double> l, w;
  h0_integrate(scene, {t}, l, w);
  return h0_point(scene, t, l[0], w[0]);
}

}  // namespace stringimpact::validation
