// validation/exact/analytic.cpp — exact references (physics.md, "Exact results" 2 and 3; 1 is
// h0.cpp) and the `analytic` discretisation built on them.
#include "validation/exact/analytic.hpp"

#include "validation/exact/chebyshev.hpp"

#include "core/numerics/budget.hpp"
#include "validation/exact/moving_load.hpp"
#include "validation/exact/moving_mass_ends.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <boost/math/quadrature/exp_sinh.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
// Odeint's steppers keep uninitialised work arrays that its controller copies on construction
// (GCC: "may be used uninitialized" inside the headers): harmless, silenced for them only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/generation.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_fehlberg78.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>
#include <boost/numeric/odeint/stepper/dense_output_runge_kutta.hpp>
#include <boost/numeric/odeint/integrate/integrate_times.hpp>
#pragma GCC diagnostic pop

namespace stringimpact::validation {

// The range of β over which the central-impact Laplace inversion is checked (supports()).
constexpr double kMinCentralBeta = 1e-14, kMaxCentralBeta = 1e6;
constexpr double kMinBoundedBeta = 1e-20;  // seed 001's β = m/(2ρL), fixed–fixed string

namespace {

using cplx = std::complex<double>;
constexpr double pi = std::numbers::pi;

// The groups of physics.md computed here from the raw fields, so this file does not
// depend on the derived-group helpers of core/scene.cpp.
struct Groups {
  double rho, a, h, m, v1, v2, mu, beta;
};

Groups groups(const Scene& scene) {
  Groups g{};
  g.rho = scene.string.density;
  g.a = std::sqrt(scene.string.tension / g.rho);
  g.h = std::sqrt(scene.string.support_stiffness / g.rho);
  g.m = scene.impactor.mass;
  g.v1 = scene.impactor.normal_speed;
  g.v2 = scene.impactor.tangential_speed;
  g.mu = g.m / (2 * g.rho * g.a);
  g.beta = g.h * g.mu;
  return g;
}

double point_energy_of(const Groups& g, const PointState& s) {
  return 0.5 * g.m * (s.v * s.v + s.w * s.w);
}
double initial_energy_of(const Groups& g) { return 0.5 * g.m * (g.v1 * g.v1 + g.v2 * g.v2); }

// ---- 2. central impact -----------------------------------------------------------

// ω*² = (√(1+4β²) − 1)/2, written without cancellation for small β.
double trapped_omega(double beta) {
  const double b2 = beta * beta;
  return std::sqrt(2 * b2 / (std::sqrt(1 + 4 * b2) + 1));
}

// R(s) = √(s+iβ)·√(s−iβ): cuts are the rays Im s = ±β, Re s < 0.
cplx R_of(cplx s, double beta) {
  return std::sqrt(s + cplx(0, beta)) * std::sqrt(s - cplx(0, beta));
}

// The residue part of w, w', w'' (poles ±iω*; D' = s(2 + 1/R), R(iω*) = ω*²).
CentralValue pole_part(double beta, double tau) {
  const double om = trapped_omega(beta), om2 = om * om;
  const double c = 2 / (1 + 2 * om2), sn = std::sin(om * tau), cs = std::cos(om * tau);
  return {-c * om * sn, -c * om2 * cs, c * om2 * om * sn};
}

// The hairpin around the two cuts. On the upper cut s = iβ − y² (x = −y²), the two
// sides give R = ∓ i y q, q = √(s + iβ) = √(2iβ − y²) (lower side −, upper side +).
// With H_n = s^n H_w, H_w = −1/(s² + R): H(lower) − H(upper) = −2 i y q s^n / E,
// E = (s² + R_l)(s² + R_u) = s⁴ + y² q² = s⁴ − s² − β² = (s² + ω*²)(s² − Ω²),
// Ω² = (1 + √(1+4β²))/2. The upper cut contributes
// (1/2πi) ∫_{−∞}^{0} e^{sτ}[H(x+iβ−i0) − H(x+iβ+i0)] dx
//   = −(2/π) e^{iβτ} ∫_0^∞ e^{−y²τ} y² q s^n / E dy,
// the lower cut its complex conjugate. n = 0: w, 1: w', 2: w''.
// The integrand is smooth on y ≥ 0 but has two near-singularities (zeros of E off the
// real y axis): y_a = √(i(β − ω*)) (the trapped mode, very close to 0 for small β:
// β − ω* ≈ β³/2) and y_b = √(Ω + iβ) (the pole s = −Ω of the other sheet, the h = 0
// pole s = −1 in the limit; its distance from the axis is ≈ β/2 for small β).
struct CutIntegrand {
  double beta, tau;
  int n;
  cplx operator()(double y) const {
    const double y2 = y * y;
    if (!(y2 * tau < 745.0)) return 0.0;  // e^{−y²τ} underflows; avoid 0·∞
    const cplx s(-y2, beta);
    const cplx q = std::sqrt(cplx(-y2, 2 * beta));
    const cplx s2 = s * s;
    const cplx E = s2 * s2 + y2 * q * q;
    cplx num = y2 * q;
    if (n >= 1) num *= s;
    if (n >= 2) num *= s;
    return std::exp(-y2 * tau) * num / E;
  }
};

// Not const: Boost 1.74's exp_sinh/tanh_sinh::integrate are (unintentionally) non-const
// members. thread_local: the rules are shared state, and callers may run on threads.
boost::math::quadrature::exp_sinh<double>& exp_sinh_rule() {
  thread_local boost::math::quadrature::exp_sinh<double> rule(12);
  return rule;
}
boost::math::quadrature::tanh_sinh<double>& tanh_sinh_rule() {
  thread_local boost::math::quadrature::tanh_sinh<double> rule(12);
  return rule;
}

constexpr double quad_tol = 1e-13;

// The breakpoints of the cut integral: the real parts of y_a and y_b.
struct Breaks {
  double ya, yb;
};
Breaks cut_breaks(double beta) {
  const double om = trapped_omega(beta);
  const double b2 = beta * beta;
  const double Om2 = 0.5 * (1 + std::sqrt(1 + 4 * b2));
  // β − ω* without cancellation: (β² − ω*²)/(β + ω*), β² − ω*² = ω*⁴.
  const double d = std::pow(om, 4) / (beta + om);
  const double ya = std::real(std::sqrt(cplx(0, d)));
  const double yb = std::real(std::sqrt(cplx(Om2, beta)));
  return {ya, yb};
}

// ∫_0^∞ of the cut integrand, split at the breakpoints so that every near-singularity
// sits at an end of a piece, where the double-exponential rules cluster their nodes.
cplx cut_integral(double beta, double tau, int n) {
  const CutIntegrand f{beta, tau, n};
  const double inf = std::numeric_limits<double>::infinity();
  const Breaks br = cut_breaks(beta);
  double err = 0, L1 = 0;
  if (tau * br.ya * br.ya > 40) {
    // Gaussian width ≪ every feature: one exp-sinh in z = y√τ (unit width).
    const double st = std::sqrt(tau);
    auto g = [&](double z) { return f(z / st); };
    return exp_sinh_rule().integrate(g, 0.0, inf, quad_tol, &err, &L1) / st;
  }
  cplx I = tanh_sinh_rule().integrate(f, 0.0, br.ya, quad_tol, &err, &L1);
  if (tau * br.ya * br.ya < 745) {
    if (br.yb > br.ya) {
      I += tanh_sinh_rule().integrate(f, br.ya, br.yb, quad_tol, &err, &L1);
      if (tau * br.yb * br.yb < 745) I += exp_sinh_rule().integrate(f, br.yb, inf, quad_tol, &err, &L1);
    } else {
      I += exp_sinh_rule().integrate(f, br.ya, inf, quad_tol, &err, &L1);
    }
  }
  return I;
}

double cut_part(double beta, double tau, int n) {
  const cplx I = cut_integral(beta, tau, n);
  const cplx phase(std::cos(beta * tau), std::sin(beta * tau));
  return -(4 / pi) * std::real(phase * I);  // 2 Re of the upper-cut term
}

// Taylor series at τ = 0 from the large-s expansion: with u = 1/s,
// G(u) = u √(1 + β²u²), P(u) = 1/(1 + G) = Σ p_k u^k; the transform of w' is −u P,
// so w' = −Σ p_k τ^k/k!, w = −Σ p_k τ^{k+1}/(k+1)!, w'' = −Σ_{k≥1} p_k τ^{k−1}/(k−1)!.
CentralValue taylor(double beta, double tau) {
  constexpr int N = 80;
  std::array<double, N + 1> gco{}, p{};
  // √(1+x) = Σ c_j x^j, c_0 = 1, c_{j} = c_{j−1}(1/2 − (j−1))/j.
  double c = 1, b2j = 1;
  for (int j = 0; 2 * j + 1 <= N; ++j) {
    gco[2 * j + 1] = c * b2j;
    c *= (0.5 - j) / (j + 1);
    b2j *= beta * beta;
  }
  p[0] = 1;
  for (int k = 1; k <= N; ++k) {
    double sum = 0;
    for (int j = 1; j <= k; ++j) sum += gco[j] * p[k - j];
    p[k] = -sum;
  }
  CentralValue v{};
  // term_k = τ^k / k!
  double term = 1;
  for (int k = 0; k <= N; ++k) {
    // w'' uses p_{k+1} τ^k/k!, w' uses p_k τ^k/k!, w uses p_k τ^{k+1}/(k+1)!
    if (k + 1 <= N) v.force -= p[k + 1] * term;
    v.w_dot -= p[k] * term;
    v.w -= p[k] * term * tau / (k + 1);
    term *= tau / (k + 1);
    if (k > 10 && std::abs(term) * (std::abs(p[k]) + std::abs(k + 1 <= N ? p[k + 1] : 0.0)) <
                      1e-20)
      break;
  }
  return v;
}

// Where the Taylor series is used instead of the contour: the singularities of the
// transform lie within |s| ≲ max(1, β), so the series is well conditioned for
// τ max(1, β) small.
double taylor_limit(double beta) { return 0.25 / std::max(1.0, beta); }

}  // namespace

// ---- 2. central impact -------------------------------------------------------------

CentralValue central_impact(double beta, double tau) {
  if (tau <= 0) return {0.0, -1.0, 1.0};
  if (tau <= taylor_limit(beta)) return taylor(beta, tau);
  return central_impact_contour(beta, tau);
}

CentralValue central_impact_taylor(double beta, double tau) { return taylor(beta, tau); }

CentralValue central_impact_contour(double beta, double tau) {
  CentralValue v = pole_part(beta, tau);
  v.w += cut_part(beta, tau, 0);
  v.w_dot += cut_part(beta, tau, 1);
  v.force += cut_part(beta, tau, 2);
  return v;
}

double central_force(double beta, double tau) {
  if (tau <= 0) return 1.0;
  if (tau <= taylor_limit(beta)) return taylor(beta, tau).force;
  return pole_part(beta, tau).force + cut_part(beta, tau, 2);
}

CentralEnd central_impact_end(double beta) {
  // Scan for the first sign change of w''(τ) (w''(0) = 1) with a step 0.04 × the local
  // time scale: the smaller of the oscillation period of the trapped mode and of the
  // cut factor e^{iβτ} (2π/max(ω*, β)) and of the elapsed time τ (the cut part varies
  // algebraically, on the scale τ), but not below the early time scale
  // 1/max(1, √β) (decay e^{−τ} for small β, the √β oscillation for large β). The step
  // thus grows geometrically for small β (τ* ≈ 186 at β = 0.01 takes ~150 steps).
  // Then toms748 on the bracket, to 1e-14 relative.
  const double om = trapped_omega(beta);
  const double period = 2 * pi / std::max(om, beta);
  double t0 = 0, f0 = 1;
  const double tau_cap = std::max(1e4, 100 / beta);  // far beyond τ* (186 at β = 0.01)
  for (int it = 0; it < 100000; ++it) {
    const double dt = 0.04 * std::min(period, std::max(t0, 1.0 / std::max(1.0, std::sqrt(beta))));
    const double t1 = t0 + dt;
    const double f1 = central_force(beta, t1);
    if (f1 <= 0) {
      if (f1 == 0) return {t1, central_impact(beta, t1).w_dot};
      std::uintmax_t max_iter = 200;
      auto tol = [](double a, double b) { return std::abs(b - a) <= 1e-14 * std::abs(a); };
      const auto r = boost::math::tools::toms748_solve(
          [&](double t) { return central_force(beta, t); }, t0, t1, f0, f1, tol, max_iter);
      const double ts = 0.5 * (r.first + r.second);
      return {ts, central_impact(beta, ts).w_dot};
    }
    t0 = t1;
    f0 = f1;
    if (t0 > tau_cap) break;
  }
  throw SolverError("analytic: no end of contact found for beta = " + std::to_string(beta));
}

double central_force_talbot(double beta, double tau, int nodes) {
  // Fixed Talbot (Abate & Valkó 2004): r = 2M/(5τ), S(θ) = rθ(cot θ + i),
  // σ(θ) = θ + (θ cot θ − 1) cot θ.
  const int M = nodes;
  const double r = 2.0 * M / (5.0 * tau);
  auto F = [beta](cplx s) {
    const cplx R = R_of(s, beta);
    return R / (s * s + R);
  };
  double sum = 0.5 * std::real(F(cplx(r, 0))) * std::exp(r * tau);
  for (int k = 1; k < M; ++k) {
    const double th = k * pi / M;
    const double cot = std::cos(th) / std::sin(th);
    const cplx S = r * th * cplx(cot, 1.0);
    const double sigma = th + (th * cot - 1) * cot;
    sum += std::real(std::exp(tau * S) * F(S) * cplx(1.0, sigma));
  }
  return r / M * sum;
}

// ---- 3. central impact, bounded fixed–fixed string -------------------------------------
// Templates on the arithmetic type T: double for everything public, long double for the
// rounding check bounded_central_contacts_long_double. With T = double the operations are
// those of the original double code, so bounded_central_end is unchanged bit for bit.

namespace {

// p(s) = Σ c_k s^k by Horner.
template <class T>
T horner(const std::vector<T>& c, T s) {
  T r = 0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) r = r * s + *it;
  return r;
}

// The method of steps, per unit V. Interval n is [2n, 2n+2), s = τ − 2n; there
// g = e^{−αs} P_n(s) and u0'/V = g(τ) − g(τ−2) = e^{−αs} D_n(s), D_n = P_n − P_{n−1}
// (P_{−1} = 0). From the delay equation, e^{−αs}P_n' = e^{−αs}(P_{n−1}' − 2αP_{n−1}), so
// D_n[k] = −2α P_{n−1}[k−1]/k for k ≥ 1 (kept as such, not as a difference), and the jump
// −1 of g at τ = 2n gives D_n[0] = e^{−2α} P_{n−1}(2) − 1 − P_{n−1}[0].
// The force −(g(τ) + g(τ−2)) is e^{−αs} Q_n(s), Q_n = −(2P_{n−1} + D_n).
template <class T>
struct BoundedStepsT {
  T alpha;
  std::vector<std::vector<T>> P, D;

  explicit BoundedStepsT(T a) : alpha(a) {
    P.push_back({T(-1)});
    D.push_back({T(-1)});
  }
  void extend_to(std::size_t n) {
    using std::exp;
    while (P.size() <= n) {
      const std::vector<T>& p = P.back();
      std::vector<T> d(p.size() + 1);
      d[0] = exp(-2 * alpha) * horner(p, T(2)) - 1 - p[0];
      for (std::size_t k = 1; k <= p.size(); ++k) d[k] = -2 * alpha * p[k - 1] / T(k);
      std::vector<T> q(d);
      for (std::size_t k = 0; k < p.size(); ++k) q[k] += p[k];
      D.push_back(std::move(d));
      P.push_back(std::move(q));
    }
  }
  std::vector<T> force_poly(std::size_t n) const {
    std::vector<T> q(D[n].size());
    for (std::size_t k = 0; k < q.size(); ++k) q[k] = -D[n][k];
    if (n > 0)
      for (std::size_t k = 0; k < P[n - 1].size(); ++k) q[k] -= 2 * P[n - 1][k];
    return q;
  }
  // u0'/V on interval n at s.
  T w_dot(std::size_t n, T s) const {
    using std::exp;
    return exp(-alpha * s) * horner(D[n], s);
  }
  T force(std::size_t n, T s) const {
    using std::exp;
    return exp(-alpha * s) * horner(force_poly(n), s);
  }
  // w = ∫_0^τ u0'/V. Integrating the delay equation across the jumps (g' has −δ(τ−2n), and
  // the delayed term the same for n ≥ 1) gives u0'/V + α(G(τ) + G(τ−2)) = −1, G = ∫_0^τ g,
  // so G_k(s) = −(1 + u0'/V)/α − G_{k−1}(s), G_0(s) = expm1(−αs)/α, and w = G_n − G_{n−1}.
  T w(std::size_t n, T s) const {
    using std::expm1;
    T Gprev = 0, G = expm1(-alpha * s) / alpha;
    for (std::size_t k = 1; k <= n; ++k) {
      const T Gk = -(1 + w_dot(k, s)) / alpha - G;
      Gprev = G;
      G = Gk;
    }
    return G - Gprev;
  }
};
using BoundedSteps = BoundedStepsT<double>;

// All real roots of the polynomial c in [a, b], ascending: the roots of c' split [a, b]
// into monotone pieces, each with at most one root (found by bisection to adjacent values).
template <class T>
std::vector<T> poly_roots_in(const std::vector<T>& c, T a, T b) {
  using std::abs;
  std::vector<T> out;
  std::size_t deg = c.size();
  while (deg > 0 && c[deg - 1] == 0) --deg;
  if (deg <= 1) return out;  // constant (or zero): no isolated roots
  --deg;
  std::vector<T> dc(deg);
  for (std::size_t k = 1; k <= deg; ++k) dc[k - 1] = T(k) * c[k];
  std::vector<T> pts{a};
  for (T x : poly_roots_in(dc, a, b))
    if (x > pts.back() && x < b) pts.push_back(x);
  pts.push_back(b);
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    T x0 = pts[i], x1 = pts[i + 1];
    T f0 = horner(c, x0), f1 = horner(c, x1);
    if (f0 == 0) {
      if (out.empty() || out.back() != x0) out.push_back(x0);
      continue;
    }
    if (f1 == 0) {
      out.push_back(x1);
      continue;
    }
    if ((f0 < 0) == (f1 < 0)) continue;
    for (int it = 0; it < 400; ++it) {
      const T xm = T(0.5) * (x0 + x1);
      if (xm <= x0 || xm >= x1) break;
      const T fm = horner(c, xm);
      if (fm == 0) {
        x0 = x1 = xm;
        break;
      }
      if ((fm < 0) == (f0 < 0)) {
        x0 = xm;
        f0 = fm;
      } else {
        x1 = xm;
      }
    }
    // The endpoint with the smaller |c|.
    out.push_back(abs(horner(c, x0)) <= abs(horner(c, x1)) ? x0 : x1);
  }
  return out;
}

// Beyond this many reflections the search for τ3 gives up (τ3 ≈ π√β for large β, so this
// covers β up to ~10⁶).
constexpr std::size_t bounded_max_intervals = 4096;

// (interval, s) of τ ≥ 0.
std::pair<std::size_t, double> bounded_split(double tau) {
  const double nf = std::floor(tau / 2);
  if (!(nf < double(bounded_max_intervals)))
    throw SolverError("analytic: bounded string: tau = " + std::to_string(tau) +
                      " is beyond the " + std::to_string(bounded_max_intervals) +
                      " reflection intervals supported");
  const auto n = static_cast<std::size_t>(nf);
  return {n, std::max(0.0, tau - 2 * nf)};
}

}  // namespace

BoundedCentralValue bounded_central(double beta, double tau) {
  if (tau <= 0) return {0.0, -1.0, 1.0};
  const auto [n, s] = bounded_split(tau);
  BoundedSteps st(1 / beta);
  st.extend_to(n);
  return {st.w(n, s), st.w_dot(n, s), st.force(n, s)};
}

BoundedCentralEnd bounded_central_end(double beta) {
  if (!(beta > 0) || !std::isfinite(beta))
    throw SolverError("analytic: bounded string needs 0 < beta < inf, got " + std::to_string(beta));
  BoundedSteps st(1 / beta);
  for (std::size_t n = 0; n < bounded_max_intervals; ++n) {
    st.extend_to(n);
    // The force is > 0 at s = 0+ (1 at τ = 0; for n ≥ 1 it jumped up by 2 from a value
    // > 0), so its first root in (0, 2] is where it falls to zero.
    for (double s : poly_roots_in(st.force_poly(n), 0.0, 2.0)) {
      if (s > 0) return {2.0 * double(n) + s, st.w_dot(n, s)};
    }
  }
  throw SolverError("analytic: bounded string: no end of contact within " +
                    std::to_string(bounded_max_intervals) + " reflection intervals for beta = " +
                    std::to_string(beta));
}

// ---- 3b. every contact on the bounded string -----------------------------------------------

namespace {

constexpr std::size_t bounded_max_contacts = 100000;
constexpr std::size_t bounded_max_pieces = 200000;  // sub-intervals in one reflection interval
constexpr std::size_t bounded_max_degree = 1000;    // s^{k+1} stays finite for s ≤ 2
constexpr double bounded_max_rounding = 1e-6;

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// φ_k(z) = ∫_0^1 e^{−zt} t^k dt for k = 0..K, z ≥ 0. Upward, φ_k = (k φ_{k−1} − e^{−z})/z
// multiplies errors by k/z, so it is used for k ≤ z; above, φ_K from the positive series
// e^{−z} Σ_j z^j/((K+1)…(K+1+j)) (ratio z/(K+1+j) < 1) and downward φ_{k−1} = (zφ_k + e^{−z})/k.
template <class T>
void phi_table(std::size_t K, T z, std::vector<T>& ph) {
  using std::exp;
  using std::expm1;
  ph.assign(K + 1, T(0));
  if (z == 0) {
    for (std::size_t k = 0; k <= K; ++k) ph[k] = T(1) / T(k + 1);
    return;
  }
  const T ez = exp(-z);
  const std::size_t kup = z >= T(K) ? K : static_cast<std::size_t>(z);
  ph[0] = -expm1(-z) / z;
  for (std::size_t k = 1; k <= kup; ++k) ph[k] = (T(k) * ph[k - 1] - ez) / z;
  if (kup < K) {
    T term = T(1) / T(K + 1), sum = term;
    for (std::size_t j = 1; j < 100000; ++j) {
      term *= z / T(K + 1 + j);
      sum += term;
      if (term <= std::numeric_limits<T>::epsilon() * sum) break;
    }
    ph[K] = ez * sum;
    for (std::size_t k = K; k > kup + 1; --k) ph[k - 1] = (z * ph[k] + ez) / T(k);
  }
}

// ∫_0^s e^{−ασ} c(σ) dσ = Σ_k c_k s^{k+1} φ_k(αs).
template <class T>
T exp_poly_integral(const std::vector<T>& c, T alpha, T s) {
  if (s == 0 || c.empty()) return 0;
  thread_local std::vector<T> ph;
  phi_table(c.size() - 1, alpha * s, ph);
  T sum = 0, sp = s;
  for (std::size_t k = 0; k < c.size(); ++k) {
    sum += c[k] * sp * ph[k];
    sp *= s;
  }
  return sum;
}

// e^{−αs} Σ|c_k| s^k: the scale of the terms Horner adds up for e^{−αs} c(s).
template <class T>
T horner_scale(const std::vector<T>& c, T alpha, T s) {
  using std::abs;
  using std::exp;
  T r = 0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) r = r * s + abs(*it);
  return exp(-alpha * s) * r;
}

template <class T>
struct HPiece {
  T s0, s1;
  bool contact;
  std::vector<T> p, d;
  T w0, us0, v0;
};

template <class T>
struct HEvent {
  T start, end;
  bool ended;
  T v_start, approach, v_end, w_start, w_end;
};

template <class T>
struct HistoryT {
  T beta = 0, alpha = 0, tau_max = 0;
  std::vector<std::vector<HPiece<T>>> iv;
  std::vector<HEvent<T>> contacts;
  bool escaped = false;
  T tau_stop = 0;
  int grazes = 0;
  T rounding = 0;
};

// A root of f in [a, b] with f(a), f(b) of opposite signs, to full precision.
template <class T, class F>
T bracketed_root(F f, T a, T b, T fa, T fb) {
  std::uintmax_t max_iter = 200;
  const auto r = boost::math::tools::toms748_solve(f, a, b, fa, fb,
                                                   boost::math::tools::eps_tolerance<T>(),
                                                   max_iter);
  return T(0.5) * (r.first + r.second);
}

// What the history loop does after a piece: go on with the next one, or stop.
enum class Next { go_on, stop };

// A flight on interval n (t0 = 2n) from s: the point on the line w_f + v_f (τ − τ_f), the
// string's middle us + 2 ∫_s^x e^{−ασ} p (Is = ∫_0^s e^{−ασ} p), and the gap between them.
template <class T>
struct FlightT {
  T t0, alpha, vf, tf, wf, us, Is;
  const std::vector<T>& p;
  T wpt(T x) const { return wf + vf * ((t0 + x) - tf); }
  T gapd(T x) const {
    using std::exp;
    return vf - 2 * exp(-alpha * x) * horner(p, x);
  }
  T gap(T x) const { return wpt(x) - (us + 2 * (exp_poly_integral(p, alpha, x) - Is)); }
};

// The exact method-of-steps history of a central impact on a bounded string (seed 001): the
// first contact, then sub-interval by sub-interval a contact piece or a flight piece (escape
// test, re-contact root search). One builder per history: run() moves the result out.
template <class T>
class HistoryBuilder {
 public:
  HistoryBuilder(T beta_, T tau_max_, std::size_t max_iv_)
      : beta(validated(beta_, tau_max_)), tau_max(tau_max_), max_iv(max_iv_),
        alpha(T(1) / beta), st(T(1) / beta) {
    h.beta = beta;
    h.alpha = alpha;
    h.tau_max = tau_max;
  }
  HistoryT<T> run();

 private:
  static T validated(T beta, T tau_max);
  SolverError too_many_intervals() const;
  void note_piece(const HPiece<T>& pc);
  bool first_contact();
  Next contact_piece(T t0, const std::vector<T>& q, T s1, bool capped);
  Next flight_piece(T t0, const std::vector<T>& q, T s1, bool capped);
  T recontact(const FlightT<T>& f, T s1) const;

  const T beta, tau_max;
  const std::size_t max_iv;
  const T eps = std::numeric_limits<T>::epsilon();
  const T alpha;
  HistoryT<T> h;
  BoundedStepsT<T> st;
  std::size_t n = 0;  // the current reflection interval [2n, 2n+2)
  T s = 0;            // the position in it
  bool in_contact = false;
  T v = 0, w = 0, us = 0;      // point velocity and position, string middle
  T tau_f = 0, w_f = 0;        // the current flight's start
  bool at_separation = true;   // gap = gap' = 0 here
  std::size_t k_in = 0;        // the incoming piece (interval n − 1)
};

template <class T>
T HistoryBuilder<T>::validated(T beta, T tau_max) {
  if (!(beta > 0) || !(beta < std::numeric_limits<T>::infinity()))
    throw SolverError("analytic: bounded string needs 0 < beta < inf, got " +
                      num(double(beta)));
  if (!(tau_max > 0) || !(tau_max < std::numeric_limits<T>::infinity()))
    throw SolverError("analytic: bounded string needs 0 < tau_max < inf, got " +
                      num(double(tau_max)));
  return beta;
}

template <class T>
SolverError HistoryBuilder<T>::too_many_intervals() const {
  return SolverError("analytic: bounded string: more than " +
                     std::to_string(max_iv) +
                     " reflection intervals (tau > " + std::to_string(2 * max_iv) +
                     ") before t_max for beta = " + num(double(beta)) +
                     "; use a shorter t_max");
}

template <class T>
void HistoryBuilder<T>::note_piece(const HPiece<T>& pc) {
  const T r = eps * T(pc.p.size()) *
              std::max(horner_scale(pc.p, alpha, pc.s0), horner_scale(pc.p, alpha, pc.s1));
  h.rounding = std::max(h.rounding, r);
  if (pc.p.size() > bounded_max_degree + 1 || h.rounding > T(bounded_max_rounding))
    throw SolverError("analytic: bounded string: the exact polynomial pieces lose precision "
                      "beyond tau = " + num(double(2 * T(h.iv.size() - 1) + pc.s0)) +
                      " (degree " + std::to_string(pc.p.size() - 1) + ", rounding bound " +
                      num(double(h.rounding)) + ") for beta = " + num(double(beta)) +
                      "; use a shorter t_max");
  if (h.iv.back().size() >= bounded_max_pieces)
    throw SolverError("analytic: bounded string: more than " +
                      std::to_string(bounded_max_pieces) +
                      " sub-intervals in one reflection interval for beta = " +
                      num(double(beta)));
  h.iv.back().push_back(pc);
}

// 1. The first contact: the same steps and root search as bounded_central_end. True when it
// lasts to tau_max (the history is then complete); else the flight state starts at its end.
template <class T>
bool HistoryBuilder<T>::first_contact() {
  HEvent<T> ev{T(0), T(0), false, T(-1), T(1), T(0), T(0), T(0)};
  for (;; ++n) {
    if (n >= max_iv) throw too_many_intervals();
    st.extend_to(n);
    const T t0 = T(2) * T(n);
    T s_end = -1;
    for (T r : poly_roots_in(st.force_poly(n), T(0), T(2))) {
      if (r > 0) {
        s_end = r;
        break;
      }
    }
    h.iv.emplace_back();
    const T w0 = n == 0 ? T(0) : st.w(n, T(0));
    HPiece<T> pc{T(0), T(2), true, st.P[n], st.D[n], w0, w0, T(0)};
    if (s_end > 0 && t0 + s_end <= tau_max) {
      pc.s1 = s_end;
      note_piece(pc);
      ev.end = t0 + s_end;
      ev.ended = true;
      ev.v_end = st.w_dot(n, s_end);
      ev.w_end = st.w(n, s_end);
      s = s_end;
      break;
    }
    if (t0 + 2 >= tau_max) {
      pc.s1 = tau_max - t0;
      note_piece(pc);
      ev.end = tau_max;
      ev.v_end = st.w_dot(n, tau_max - t0);
      ev.w_end = st.w(n, tau_max - t0);
      h.contacts.push_back(ev);
      h.tau_stop = tau_max;
      return true;
    }
    note_piece(pc);
  }
  h.contacts.push_back(ev);
  v = ev.v_end;
  w = ev.w_end;
  us = w;
  tau_f = ev.end;
  w_f = w;
  return false;
}

// A contact piece on [s, s1] of interval n (t0 = 2n) against the incoming wave q.
template <class T>
Next HistoryBuilder<T>::contact_piece(T t0, const std::vector<T>& q, T s1, bool capped) {
  using std::exp;
  // d(σ) = e^{αs} v − 2α (Q(σ) − Q(s)), p = d + q, force ∝ d − 2p = −(d + 2q).
  std::vector<T> d(q.size() + 1, T(0));
  for (std::size_t k = 0; k < q.size(); ++k) d[k + 1] = -2 * alpha * q[k] / T(k + 1);
  d[0] = exp(alpha * s) * v - horner(d, s);
  std::vector<T> p(d), fp(d.size());
  for (std::size_t k = 0; k < q.size(); ++k) p[k] += q[k];
  for (std::size_t k = 0; k < d.size(); ++k) fp[k] = -d[k] - (k < q.size() ? 2 * q[k] : T(0));
  T se = -1;
  if (horner(fp, s) <= 0) {
    se = s;
  } else {
    for (T r : poly_roots_in(fp, s, s1)) {
      if (r > s) {
        se = r;
        break;
      }
    }
  }
  const T s_stop = se >= 0 ? se : s1;
  if (s_stop > s) {
    note_piece(HPiece<T>{s, s_stop, true, p, d, w, w, T(0)});
    w += exp_poly_integral(d, alpha, s_stop) - exp_poly_integral(d, alpha, s);
    v = exp(-alpha * s_stop) * horner(d, s_stop);
  }
  if (se >= 0) {
    HEvent<T>& c = h.contacts.back();
    if (se == s && c.start == t0 + s) {  // zero length: a graze, not a contact
      h.contacts.pop_back();
      ++h.grazes;
    } else {
      c.end = t0 + se;
      c.ended = true;
      c.v_end = v;
      c.w_end = w;
    }
    s = se;
    in_contact = false;
    tau_f = t0 + se;
    w_f = w;
    us = w;
    at_separation = true;
    return Next::go_on;
  }
  s = s1;
  if (capped) {
    HEvent<T>& c = h.contacts.back();
    c.end = tau_max;
    c.v_end = v;
    c.w_end = w;
    h.tau_stop = tau_max;
    return Next::stop;
  }
  return Next::go_on;
}

// The first root of the gap in (s, s1] of the flight f, −1 if none: monotone pieces of gap'
// (roots of gap'' ∝ p' − αp), then of gap (roots of gap').
template <class T>
T HistoryBuilder<T>::recontact(const FlightT<T>& f, T s1) const {
  using std::abs;
  const std::vector<T>& p = f.p;
  const T t0 = f.t0, vf = f.vf, tf = f.tf, wf = f.wf;
  auto gapd = [&f](T x) { return f.gapd(x); };
  auto gap = [&f](T x) { return f.gap(x); };
  T sc = -1;
  std::vector<T> r(p.size(), T(0));
  for (std::size_t k = 0; k < p.size(); ++k) {
    r[k] = -alpha * p[k];
    if (k + 1 < p.size()) r[k] += T(k + 1) * p[k + 1];
  }
  std::vector<T> pts{s};
  for (T x : poly_roots_in(r, s, s1))
    if (x > pts.back() && x < s1) pts.push_back(x);
  pts.push_back(s1);
  std::vector<T> mono{s};
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const T x0 = pts[i], x1 = pts[i + 1];
    const T f0 = gapd(x0), f1 = gapd(x1);
    if ((f0 < 0 && f1 > 0) || (f0 > 0 && f1 < 0)) {
      const T x = bracketed_root(gapd, x0, x1, f0, f1);
      if (x > mono.back() && x < x1) mono.push_back(x);
    }
    if (x1 > mono.back()) mono.push_back(x1);
  }
  T g0 = gap(mono[0]);
  const T slack = T(1e-9) * (1 + abs(wf) + abs(vf) * (t0 + s1 - tf));
  for (std::size_t j = 0; j + 1 < mono.size(); ++j) {
    const T g1 = gap(mono[j + 1]);
    if (g0 > 0 && g1 <= 0) {
      sc = g1 == 0 ? mono[j + 1] : bracketed_root(gap, mono[j], mono[j + 1], g0, g1);
      break;
    }
    if (g1 < -slack)
      throw SolverError("analytic: bounded string: the string passed the point unnoticed "
                        "at tau = " + num(double(t0 + mono[j + 1])) + " for beta = " +
                        num(double(beta)) + " (internal error)");
    g0 = g1;
  }
  return sc;
}

// A flight piece on [s, s1] of interval n (t0 = 2n) against the incoming wave q.
template <class T>
Next HistoryBuilder<T>::flight_piece(T t0, const std::vector<T>& q, T s1, bool capped) {
  using std::abs;
  using std::exp;
  using std::sqrt;
  // Flight: p = −q, the point on a line, the string's middle by u_s' = 2 e^{−αs} p.
  std::vector<T> p(q.size());
  for (std::size_t k = 0; k < q.size(); ++k) p[k] = -q[k];
  const T vf = v, tf = tau_f, wf = w_f;
  // Escape: moving away and above every displacement the string's energy allows.
  bool escape_here = false;
  T tau_esc = 0;
  if (vf > 0) {
    const T bound = sqrt(std::max(T(0), beta * (1 - vf * vf))) * (1 + T(1e-9)) + T(1e-12);
    tau_esc = tf + (bound - wf) / vf;
    if (tau_esc <= t0 + s) {
      h.escaped = true;
      h.tau_stop = std::max(tau_esc, tf);
      return Next::stop;
    }
    if (tau_esc < t0 + s1) {
      s1 = tau_esc - t0;
      escape_here = true;
    }
  }
  const T Is = exp_poly_integral(p, alpha, s);
  const FlightT<T> f{t0, alpha, vf, tf, wf, us, Is, p};
  T sc = -1;
  {
    // gap' jumps only at sub-interval starts. A gap at rounding level there (0 right after a
    // separation; ~1e-16 after a flight too short to open it, just below a critical β) with
    // gap' < 0 means the string takes the point at once, at s (the true root lies within
    // gap/|gap'| of it).
    const T gd = f.gapd(s);
    const T tol_d = 64 * eps * (1 + abs(vf) + 2 * abs(exp(-alpha * s) * horner(p, s)));
    const T tol_g = 64 * eps * (1 + abs(wf) + abs(us) + abs(vf * ((t0 + s) - tf)));
    const T g_s = at_separation ? T(0) : f.gap(s);
    if (g_s <= tol_g && gd < -tol_d) sc = s;
  }
  if (sc < 0) sc = recontact(f, s1);
  const T s_stop = sc >= 0 ? sc : s1;
  if (s_stop > s) {
    note_piece(HPiece<T>{s, s_stop, false, p, {}, f.wpt(s), us, vf});
    us += 2 * (exp_poly_integral(p, alpha, s_stop) - Is);
  }
  w = f.wpt(s_stop);
  s = s_stop;
  at_separation = false;
  if (sc >= 0) {
    if (h.contacts.size() >= bounded_max_contacts)
      throw SolverError("analytic: bounded string: more than " +
                        std::to_string(bounded_max_contacts) + " contacts before t_max for "
                        "beta = " + num(double(beta)) + "; use a shorter t_max");
    h.contacts.push_back(HEvent<T>{t0 + sc, t0 + sc, false, vf, -f.gapd(sc), vf, w, w});
    in_contact = true;
    us = w;
    return Next::go_on;
  }
  if (escape_here) {
    h.escaped = true;
    h.tau_stop = tau_esc;
    return Next::stop;
  }
  if (capped) {
    h.tau_stop = tau_max;
    return Next::stop;
  }
  return Next::go_on;
}

// 2. Flight and later contacts, sub-interval by sub-interval.
template <class T>
HistoryT<T> HistoryBuilder<T>::run() {
  if (first_contact()) return std::move(h);
  while (true) {
    if (s >= 2) {
      ++n;
      if (n >= max_iv) throw too_many_intervals();
      h.iv.emplace_back();
      s = 0;
      k_in = 0;
    }
    const T t0 = T(2) * T(n);
    if (t0 + s >= tau_max) {  // (only reached exactly at an interval end)
      h.tau_stop = tau_max;
      break;
    }
    const std::vector<HPiece<T>>& inc = h.iv[n - 1];
    while (k_in + 1 < inc.size() && inc[k_in].s1 <= s) ++k_in;
    const std::vector<T>& q = inc[k_in].p;
    T s1 = std::min(inc[k_in].s1, T(2));
    const bool capped = tau_max - t0 <= s1;
    if (capped) s1 = tau_max - t0;
    const Next next = in_contact ? contact_piece(t0, q, s1, capped)
                                 : flight_piece(t0, q, s1, capped);
    if (next == Next::stop) break;
  }
  while (!h.iv.empty() && h.iv.back().empty()) h.iv.pop_back();  // stopped at an interval start
  return std::move(h);
}

template <class T>
HistoryT<T> run_history(T beta, T tau_max, std::size_t max_iv) {
  return HistoryBuilder<T>(beta, tau_max, max_iv).run();
}

template <class T>
std::vector<ContactRecord> records_of(const HistoryT<T>& h) {
  std::vector<ContactRecord> out;
  out.reserve(h.contacts.size());
  for (const HEvent<T>& c : h.contacts) {
    ContactRecord r;
    r.start = double(c.start);
    r.end = double(c.end);
    r.ended = c.ended;
    r.normal_velocity = double(c.v_end);
    r.tangential_velocity = 0;
    r.restitution = double(c.v_end * c.v_end);
    out.push_back(r);
  }
  return out;
}

}  // namespace

BoundedHistory bounded_central_history(double beta, double tau_max, std::size_t max_intervals) {
  const HistoryT<double> h =
      run_history<double>(beta, tau_max, std::min(max_intervals, bounded_max_intervals));
  BoundedHistory out;
  out.beta = beta;
  out.tau_max = tau_max;
  out.alpha = h.alpha;
  out.escaped = h.escaped;
  out.tau_stop = h.tau_stop;
  out.grazes = h.grazes;
  out.rounding_bound = h.rounding;
  for (const HEvent<double>& c : h.contacts)
    out.contacts.push_back({c.start, c.end, c.ended, c.v_start, c.approach, c.v_end, c.w_start,
                            c.w_end});
  out.intervals.reserve(h.iv.size());
  for (const auto& iv : h.iv) {
    std::vector<BoundedHistory::Piece> ps;
    ps.reserve(iv.size());
    for (const HPiece<double>& pc : iv)
      ps.push_back({pc.s0, pc.s1, pc.contact, pc.p, pc.d, pc.w0, pc.us0, pc.v0,
                    2 * double(out.intervals.size()) + pc.s0});
    out.intervals.push_back(std::move(ps));
  }
  return out;
}

std::vector<ContactRecord> bounded_central_contacts(double beta, double tau_max) {
  return records_of(run_history<double>(beta, tau_max, bounded_max_intervals));
}

std::vector<ContactRecord> bounded_central_contacts_long_double(double beta, double tau_max) {
  return records_of(run_history<long double>(beta, tau_max, bounded_max_intervals));
}

std::size_t BoundedHistory::pieces() const {
  std::size_t k = 0;
  for (const auto& iv : intervals) k += iv.size();
  return k;
}

namespace {

// The piece of `h` holding τ (right-continuous, or from below with `left`), and its s.
// Pieces are found by their start times 2n + s0, computed as the engine computed the event
// times, so that an event time selects the piece on the intended side.
std::pair<const BoundedHistory::Piece*, double> locate(const BoundedHistory& h, double tau,
                                                       bool left) {
  if (!(tau <= h.tau_stop) || h.intervals.empty())
    throw SolverError("analytic: bounded history: tau = " + num(tau) +
                      " is beyond the end of the computed history (" + num(h.tau_stop) + ")");
  auto before = [&](const BoundedHistory::Piece& pc) { return left ? pc.tau0 < tau : pc.tau0 <= tau; };
  // The last interval whose first piece starts before τ, then its last such piece.
  std::size_t lo = 0, hi = h.intervals.size();
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    if (before(h.intervals[mid].front())) lo = mid; else hi = mid;
  }
  const auto& iv = h.intervals[lo];
  std::size_t a = 0, b = iv.size();
  while (b - a > 1) {
    const std::size_t mid = (a + b) / 2;
    if (before(iv[mid])) a = mid; else b = mid;
  }
  return {&iv[a], tau - 2 * double(lo)};
}

}  // namespace

double BoundedHistory::g(double tau, bool left) const {
  if (tau < 0 || (left && tau == 0)) return 0;
  const auto [pc, s] = locate(*this, tau, left);
  return std::exp(-alpha * s) * horner(pc->p, s);
}

BoundedPointState BoundedHistory::at(double tau, bool left) const {
  BoundedPointState r;
  if (tau < 0 || (left && tau == 0)) return r;  // at rest before the impact
  const auto [pc, s] = locate(*this, tau, left);
  const double e = std::exp(-alpha * s);
  r.contact = pc->contact;
  if (pc->contact) {
    r.w_dot = e * horner(pc->d, s);
    r.w = pc->w0 + exp_poly_integral(pc->d, alpha, s) - exp_poly_integral(pc->d, alpha, pc->s0);
    r.string_w = r.w;
    r.force = e * (horner(pc->d, s) - 2 * horner(pc->p, s));
  } else {
    r.w_dot = pc->v0;
    r.w = pc->w0 + pc->v0 * (s - pc->s0);
    r.string_w =
        pc->us0 + 2 * (exp_poly_integral(pc->p, alpha, s) - exp_poly_integral(pc->p, alpha, pc->s0));
    r.force = 0;
  }
  return r;
}

std::vector<double> BoundedHistory::breakpoints() const {
  std::vector<double> out;
  for (std::size_t n = 0; n < intervals.size(); ++n) {
    const double t0 = 2 * double(n);
    for (const Piece& pc : intervals[n]) {
      const double t = t0 + pc.s0;
      if (t > 0 && t < tau_stop && (out.empty() || t > out.back())) out.push_back(t);
    }
    if (t0 + 2 < tau_stop && (out.empty() || t0 + 2 > out.back())) out.push_back(t0 + 2);
  }
  return out;
}

// ---- 4. a compliant head (central impact, h = 0) --------------------------------------------

namespace {

namespace odeint = boost::numeric::odeint;

// The scaled state: δ/δr, u0′/v1, u0/δr, E_string/E0, E_lost/E0 (δr the compression scale).
using CY = std::array<double, 5>;
using CStepper = odeint::runge_kutta_fehlberg78<CY>;
using CControlled = odeint::controlled_runge_kutta<CStepper>;

constexpr long long kMaxOdeSteps = 4000000;  // a stiff head (K ≫ (2ρa)²/m) costs steps

std::string cnum(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

// The head's law and the scales of a compliant scene.
struct CModel {
  double rho = 0, a = 0, m = 0, Z = 0, K = 0, p = 1, alpha = 0, v1 = 0;
  // Scales: the force Fr = min(K δw^p, 2ρa v1) (δw: the compression against a wall, the largest
  // possible; 2ρa v1: the largest force the string takes), δr = (Fr/K)^(1/p), T = δr/v1, E0.
  double Fr = 0, dr = 0, T = 0, E0 = 0;
  double kpow(double d) const {  // K |d|^p
    const double ad = std::abs(d);
    if (p == 1) return K * ad;
    if (p == 2) return K * ad * ad;
    return K * std::pow(ad, p);
  }
  // F, and num = 1 − α(u0′ + G/2ρa), of the sign of 1 + αδ′. `continued`: the analytic
  // continuation through δ = 0 and num = 0 (for the root searches), else the law (≥ 0).
  double force(double d, double v, double G, bool continued, double& num) const {
    num = alpha == 0 ? 1.0 : 1 - alpha * (v + G / Z);
    if (!continued && (d <= 0 || num <= 0)) return 0;
    const double kd = kpow(d);
    const double s = d >= 0 ? kd : -kd;
    return alpha == 0 ? s : s * num / (1 + alpha * kd / Z);
  }
  // The state in the scene's units from the scaled one (F, δ′ need G).
  CompliantState state(double t, const CY& y, double G, bool contact) const {
    CompliantState s;
    s.t = t;
    s.delta = dr * y[0];
    s.v = v1 * y[1];
    s.u0 = dr * y[2];
    s.string_energy = E0 * y[3];
    s.energy_lost = E0 * y[4];
    double num = 0;
    s.force = contact ? force(s.delta, s.v, G, false, num) : 0.0;
    s.delta_dot = -(s.force + G) / Z - s.v;
    s.contact = contact;
    return s;
  }
  // min(δ/δr, num): > 0 exactly where the law gives F > 0.
  double indicator(const CY& y, double G) const {
    const double num = alpha == 0 ? 1.0 : 1 - alpha * (v1 * y[1] + G / Z);
    return std::min(y[0], num);
  }
};

CModel cmodel(const Scene& sc) {
  CModel c;
  c.rho = sc.string.density;
  c.a = std::sqrt(sc.string.tension / c.rho);
  c.m = sc.impactor.mass;
  c.Z = 2 * c.rho * c.a;
  c.K = sc.contact.stiffness;
  c.p = sc.contact.exponent;
  c.alpha = sc.contact.damping;
  c.v1 = sc.impactor.normal_speed;
  c.E0 = 0.5 * c.m * c.v1 * c.v1;
  // K δw^(p+1)/(p+1) = E0, in logarithms (no overflow for extreme K).
  const double log_dw = (std::log(c.p + 1) + std::log(c.E0) - std::log(c.K)) / (c.p + 1);
  const double log_fw = std::log(c.K) + c.p * log_dw;
  const double log_fr = std::min(log_fw, std::log(c.Z * c.v1));
  c.Fr = std::exp(log_fr);
  c.dr = std::exp((log_fr - std::log(c.K)) / c.p);
  c.T = c.dr / c.v1;
  if (!(c.Fr > 0 && std::isfinite(c.Fr) && c.dr > 0 && std::isfinite(c.dr) && c.T > 0 &&
        std::isfinite(c.T)))
    throw SolverError("analytic: the compliant head's scales leave double range (K = " +
                      cnum(c.K) + ", p = " + cnum(c.p) + ")");
  return c;
}

std::string compliant_refusal_impl(const Scene& sc) {
  if (!sc.contact.compliant()) return "analytic: not a compliant contact";
  if (sc.string.support_stiffness != 0)
    return "analytic: no exact reduction for a compliant head on an elastic support "
           "(support_stiffness > 0): the string under the point is no longer a pure "
           "impedance 2 rho a";
  if (sc.impactor.tangential_speed != 0)
    return "analytic: no exact reduction for a skew impact with a compliant head "
           "(tangential_speed != 0: the point slides along the string)";
  if (!(sc.impactor.normal_speed > 0))
    return "analytic: a compliant impact needs normal_speed > 0";
  const auto& s = sc.string;
  const double x0 = sc.impactor.position;
  if ((s.left_end && !(*s.left_end < x0)) || (s.right_end && !(x0 < *s.right_end)))
    return "analytic: the impact point must lie strictly between the fixed ends";
  // The delay ODE holds the head at x0. A free head slides (m l'' = -F ū_x) as soon as a
  // reflection reaches it from one side only: exact only where the ends are symmetric about
  // x0 (or absent), or where a guide holds it there (impactor.path = "prescribed").
  if (!sc.impactor.prescribed() && !sc.path_fixed_by_symmetry())
    return "analytic: with a free path (impactor.path = \"free\", the default) the head slides "
           "once a reflection reaches it from the nearer end (m l'' = -F ux_mean), which the "
           "delay ODE does not follow; exact only for an impact at the middle of a fixed-fixed "
           "string, or with impactor.path = \"prescribed\" (a guided head held at x0)";
  return {};
}

void require_compliant(const Scene& sc) {
  const std::string why = compliant_refusal_impl(sc);
  if (!why.empty()) throw SolverError(why);
}

// The contact ends (or starts) where the indicator crosses zero inside the accepted step from
// (t0, y0) to t1: TOMS 748 on states re-integrated from (t0, y0) to full precision.
template <class Eval>
double crossing(Eval indicator_at, double t0, double t1, double f0, double f1) {
  if (f1 == 0) return t1;
  std::uintmax_t max_iter = 200;
  const auto r = boost::math::tools::toms748_solve(indicator_at, t0, t1, f0, f1,
                                                   boost::math::tools::eps_tolerance<double>(),
                                                   max_iter);
  // The end of the bracket on the side where the contact still holds (before the crossing).
  return r.first;
}

// After a contact starts at ts the force grows like (t − ts)^p, not smooth at ts for a
// non-integer p, and the embedded error estimate of the Runge–Kutta pair then understates the
// error (measured for p = 1.5 on the infinite string: 5e-11 in δ at tolerance 1e-13). On
// [ts, tw) the state is integrated in σ = √(t − ts) instead, where F ~ σ^(2p) (measured: 1e-14
// for p = 1.2 … 4.1, for tw − ts from 0.01 to 0.3 of the time scale δr/v1).
struct Warp {
  double ts = 0, tw = -std::numeric_limits<double>::infinity();
  bool on(double t) const { return t < tw; }
  double sigma(double t) const { return std::sqrt(std::max(0.0, t - ts)); }
};
// The window after a start at ts with the compression rate s0 > 0: 1/20 of the time δr/s0
// (none for an integer p: (t − ts)^p is smooth).
Warp warp_after(const CModel& c, double ts, double s0) {
  if (c.p == std::floor(c.p)) return {};
  const double w = 0.05 * c.dr / std::max(s0, 0.1 * c.v1);
  return {ts, ts + w};
}

template <class Sys>
struct Warped {
  const Sys* sys;
  double ts;
  void operator()(const CY& y, CY& dy, double s) const {
    (*sys)(y, dy, ts + s * s);
    for (double& x : dy) x *= 2 * s;
  }
};

// The controller and its step sizes in t and in σ.
struct Stepping {
  CControlled ctl;
  double dt, ds;
  Stepping(double tol, double dt0, double ds0)
      : ctl(odeint::make_controlled(tol, tol, CStepper())), dt(dt0), ds(ds0) {}
  // One attempt from (t, y) towards `target`: true when accepted (t and y then updated; t lands
  // exactly on the target, or on the window's end, when the step reaches it).
  template <class Sys>
  bool step(const Sys& sys, const Warp& w, CY& y, double& t, double target) {
    CY out;
    if (w.on(t)) {
      const double tgt = std::min(target, w.tw);
      const double s = w.sigma(t), s1 = w.sigma(tgt);
      if (!(s1 > s)) {
        t = tgt;
        return true;
      }
      double h = std::min(ds, s1 - s);
      const bool last = h >= s1 - s;
      double sn = s;
      if (ctl.try_step(Warped<Sys>{&sys, w.ts}, y, sn, out, h) != odeint::success) {
        ds = h;
        if (!(ds > 0)) throw SolverError("analytic: the compliant contact's step size underflowed");
        return false;
      }
      ds = last ? std::max(ds, h) : h;
      y = out;
      t = last ? tgt : std::min(tgt, w.ts + sn * sn);
      return true;
    }
    double h = std::min(dt, target - t);
    const bool last = h >= target - t;
    double tn = t;
    if (ctl.try_step(sys, y, tn, out, h) != odeint::success) {
      dt = h;
      if (!(dt > 1e-300 * std::max(1.0, std::abs(t))))
        throw SolverError("analytic: the compliant contact's step size underflowed");
      return false;
    }
    dt = last ? std::max(dt, h) : h;  // a step cut short to land says little
    y = out;
    t = last ? target : tn;
    return true;
  }
};

// y advanced from t0 to t1 (exactly) by the controlled stepper (in σ inside the window).
template <class Sys>
CY advance(const Sys& sys, const Warp& w, CY y, double t0, double t1, double tol, double dt,
           double ds) {
  Stepping st(tol, dt, ds);
  double t = t0;
  for (long it = 0; t < t1; ++it) {
    if (it > 1000000)
      throw SolverError("analytic: the compliant contact's re-integration did not converge");
    st.step(sys, w, y, t, t1);
  }
  return y;
}

// The ODE of 4b/4c. G(t) from the history (none: the infinite string); in flight F = 0.
template <class GFun>
struct CRhs {
  const CModel* c;
  const GFun* g;
  bool flight;
  void operator()(const CY& y, CY& dy, double t) const {
    const double d = c->dr * y[0], v = c->v1 * y[1];
    const double G = (*g)(t);
    double num = 0;
    const double F = flight ? 0.0 : c->force(d, v, G, true, num);
    const double dd = -(F + G) / c->Z - v;
    dy[0] = dd / c->dr;
    dy[1] = F / (c->m * c->v1);
    dy[2] = v / c->dr;
    dy[3] = F * (F + G) / (c->Z * c->E0);
    double lost = 0;
    if (d > 0 && (flight || c->alpha > 0)) {
      const double kd = c->kpow(d);
      lost = flight ? -dd * kd : c->alpha * kd * dd * dd;
    }
    dy[4] = lost / c->E0;
  }
};

struct NoHistory {
  double operator()(double) const { return 0.0; }
};

}  // namespace

double compliant_potential(const ContactParams& c, double delta) { return head_potential(c, delta); }

std::string compliant_refusal(const Scene& scene) { return compliant_refusal_impl(scene); }

// ---- 4a. the linear spring on the infinite string: a damped oscillator ------------------------

namespace {

struct SpringForm {
  double m, K, Z, v1, w0, sigma, zeta;
  explicit SpringForm(const Scene& sc) {
    const CModel c = cmodel(sc);
    if (c.p != 1 || c.alpha != 0)
      throw SolverError("analytic: linear_spring_*: needs exponent 1 and damping 0");
    if (!sc.string.infinite())
      throw SolverError("analytic: linear_spring_*: needs the infinite string");
    m = c.m;
    K = c.K;
    Z = c.Z;
    v1 = c.v1;
    w0 = std::sqrt(K / m);
    sigma = K / (2 * Z);  // ζ ω0
    zeta = sigma / w0;
  }
  // δ/v1, δ′/v1, u0′/v1 at t: under-, critically and over-damped.
  void at(double t, double& d, double& dd, double& v) const {
    if (zeta < 1) {
      const double wd = w0 * std::sqrt((1 - zeta) * (1 + zeta));
      const double e = std::exp(-sigma * t), sn = std::sin(wd * t), cs = std::cos(wd * t);
      d = e * sn / wd;
      dd = e * (cs - sigma * sn / wd);
      v = -e * (cs + sigma * sn / wd);
    } else if (zeta == 1) {
      const double e = std::exp(-w0 * t);
      d = t * e;
      dd = e * (1 - w0 * t);
      v = -e * (1 + w0 * t);
    } else {
      const double wo = w0 * std::sqrt((zeta - 1) * (zeta + 1));
      const double ep = std::exp((wo - sigma) * t), em = std::exp(-(wo + sigma) * t);
      const double ch = 0.5 * (ep + em), sh = 0.5 * (ep - em);
      d = sh / wo;
      dd = ch - sigma * sh / wo;
      v = -(ch + sigma * sh / wo);
    }
  }
  // The contact's end π/ω_d (infinite for ζ ≥ 1), and the time of the largest compression.
  double t_end() const {
    if (zeta >= 1) return std::numeric_limits<double>::infinity();
    return pi / (w0 * std::sqrt((1 - zeta) * (1 + zeta)));
  }
  double t_peak() const {
    if (zeta < 1) {
      const double wd = w0 * std::sqrt((1 - zeta) * (1 + zeta));
      return std::atan2(wd, sigma) / wd;
    }
    if (zeta == 1) return 1 / w0;
    const double wo = w0 * std::sqrt((zeta - 1) * (zeta + 1));
    return std::atanh(wo / sigma) / wo;
  }
  CompliantState state(double t) const {
    double d = 0, dd = 0, v = 0;
    at(t, d, dd, v);
    CompliantState s;
    s.t = t;
    s.delta = v1 * d;
    s.delta_dot = v1 * dd;
    s.v = v1 * v;
    s.force = K * s.delta;
    // w = −I/Z with I = m (u0′ + v1) (the head's momentum), u0 = w − δ.
    s.u0 = -m * (s.v + v1) / Z - s.delta;
    s.string_energy = 0.5 * m * v1 * v1 - 0.5 * m * s.v * s.v - 0.5 * K * s.delta * s.delta;
    s.energy_lost = 0;
    s.contact = true;
    return s;
  }
};

}  // namespace

CompliantState linear_spring_state(const Scene& scene, double t) {
  const SpringForm f(scene);
  const double te = f.t_end();
  if (!(t < te)) {  // at (or past) the end: δ = 0, F = 0, u0′ = v1 e^{−σ t*}
    CompliantState s;
    s.t = te;
    s.v = f.v1 * std::exp(-f.sigma * te);
    s.delta = 0;
    s.force = 0;
    s.delta_dot = -s.v;
    s.u0 = -f.m * (s.v + f.v1) / f.Z;
    s.string_energy = 0.5 * f.m * (f.v1 * f.v1 - s.v * s.v);
    s.contact = false;
    return s;
  }
  return f.state(std::max(t, 0.0));
}

CompliantContact linear_spring_contact(const Scene& scene) {
  const SpringForm f(scene);
  const double te = f.t_end(), t_max = scene.run.t_max;
  CompliantContact c;
  c.start = 0;
  c.at_start = f.state(0);
  c.ended = te <= t_max;
  c.end = c.ended ? te : t_max;
  c.end_cause = c.ended ? "compression" : "";
  c.at_end = c.ended ? linear_spring_state(scene, te) : f.state(t_max);
  const double tp = std::min(f.t_peak(), c.end);
  const CompliantState pk = f.state(tp);
  c.max_compression = pk.delta;
  c.t_max_compression = tp;
  c.max_force = pk.force;  // F = K δ
  c.t_max_force = tp;
  c.energy_lost = 0;
  return c;
}

// ---- 4b. any p, α on the infinite string: Boost.Odeint -----------------------------------------

namespace {

// A compression end at δ = 0 must have δ′ < 0 there. With δ′ ≥ −floor the crossing is the
// integration's noise: the compression decayed to it while the head still pressed in (an
// overdamped head), and the true end (if any) cannot be resolved. On the infinite string the
// floor is 1e-8 v1 (the head's u0′ = −δ′ there is then at the level of the integration's
// absolute error: measured, the overdamped spring "ends" at t ≈ 30 with u0′ ~ ±1e-14 v1); on
// a string with ends 0 (a graze there is a real, if ill-conditioned, end).
void check_compression_end(const CModel& c, double delta_dot, double t, double floor) {
  if (delta_dot >= -floor)
    throw SolverError(
        "analytic: the compression fell to the integration's resolution at t = " + cnum(t) +
        " with the head still pressing in, or all but at rest (delta' = " + cnum(delta_dot) +
        ": an overdamped head, K = " + cnum(c.K) + ", p = " + cnum(c.p) +
        "); its end of contact is not resolved; use a shorter run.t_max");
}

// The end of a compression after (t0, y0), δ falling to 0 with δ′ < 0. F ~ K δ^p is not smooth
// at the end either (for a non-integer p), and a root search on states integrated in t inherits
// the stepper's understated error there (measured for p = 1.5, 2.5: 1e-10 in t*). Integrated
// instead in ξ = √(δ/δr) from ξ0 down to 0, with t a component of the state: F ~ ξ^(2p), and
// the end is ξ = 0 exactly. False where δ′ ≥ 0 on the way (no monotone approach: a graze), or
// where 1 + αδ′ reaches 0 first (a damping end): the caller then goes on in t. It is started
// from an accepted state once the end is predicted within the next step (δ/|δ′| < 2 dt), so
// that no step in t ever straddles the end (a step across it, with its stages on both sides,
// passes the error test with its error understated: measured 1e-9 in t* at tolerance 1e-15).
using CYT = std::array<double, 6>;  // CY and (t − t0)/T
template <class Sys, class Num>
bool compression_end(const Sys& sys, Num num, const CModel& c, const CY& y0, double t0,
                     double t_limit, double tol, double& te, CY& ye) {
  if (!(y0[0] > 0)) return false;
  bool ok = true;
  auto rhs = [&](const CYT& z, CYT& dz, double xi) {
    CY y{xi * xi, z[1], z[2], z[3], z[4]}, dy{};
    const double t = t0 + c.T * z[5];
    sys(y, dy, t);
    if (!(dy[0] < 0) || !(num(y, t) > 0)) {  // not monotone, or the damping ends it first
      ok = false;
      dz.fill(0.0);
      return;
    }
    const double dt_dxi = 2 * xi / dy[0];  // dt/dξ (dδ/dξ = 2ξ δr)
    dz[0] = 2 * xi;
    for (int i = 1; i < 5; ++i) dz[i] = dy[i] * dt_dxi;
    dz[5] = dt_dxi / c.T;
  };
  auto ctl = odeint::make_controlled(tol, tol, odeint::runge_kutta_fehlberg78<CYT>());
  CYT z{y0[0], y0[1], y0[2], y0[3], y0[4], 0.0};
  const double xi0 = std::sqrt(y0[0]);
  double xi = xi0, h = -0.05 * xi0;
  for (int it = 0; xi > 0; ++it) {
    // Not there by t_limit (a decay towards δ = 0 that never gets there, an overdamped head):
    // no end in reach.
    if (it > 20000 || !ok || t0 + c.T * z[5] > t_limit) return false;
    double hs = std::max(h, -xi);  // h < 0: towards ξ = 0
    const bool last = hs <= -xi;
    CYT out;
    double xn = xi;
    if (ctl.try_step(rhs, z, xn, out, hs) != odeint::success) {
      h = hs;
      continue;
    }
    if (!ok) return false;
    z = out;
    xi = last ? 0.0 : xn;
    h = last ? h : hs;
  }
  te = t0 + c.T * z[5];
  ye = {0.0, z[1], z[2], z[3], z[4]};
  return ok && te >= t0;
}

// The march of 4b: accepted steps stored, the end found between two of them.
class InfiniteMarch {
 public:
  InfiniteMarch(const Scene& sc, double tol) : c_(cmodel(sc)), tol_(tol), t_max_(sc.run.t_max) {
    require_compliant(sc);
    if (!sc.string.infinite())
      throw SolverError("analytic: compliant_infinite_run needs the infinite string");
    warp_ = warp_after(c_, 0.0, c_.v1);
  }
  CompliantRun run(std::shared_ptr<const InfiniteMarch> self);

 private:
  using Rhs = CRhs<NoHistory>;
  Rhs rhs() const { return Rhs{&c_, &none_, false}; }
  // The state at t: re-integrated from the stored step at or before it; after the end the
  // head's free flight.
  CompliantState state_at(double t) const {
    if (ended_ && t >= t_end_) {  // the head flies away; the string under it stays (G = 0)
      CompliantState e = end_;
      e.t = t;
      e.u0 += e.v * (t - t_end_);
      e.delta -= e.v * (t - t_end_);
      e.delta_dot = -e.v;
      e.contact = false;
      return e;
    }
    if (t <= 0) return state(0, ys_.front());
    return state(t, at(std::min(t, t_end_)));
  }
  // The state at t from the stored step at or before it.
  CY at(double t) const {
    const std::size_t k =
        std::max<std::ptrdiff_t>(0, std::upper_bound(ts_.begin(), ts_.end(), t) - ts_.begin() - 1);
    return advance(rhs(), warp_, ys_[k], ts_[k], t, tol_, dts_[k], dss_[k]);
  }
  CompliantState state(double t, const CY& y) const { return c_.state(t, y, 0.0, true); }

  CModel c_;
  double tol_, t_max_;
  Warp warp_;
  bool ended_ = false;
  double t_end_ = 0;
  CompliantState end_;
  NoHistory none_;
  double dummy_ = 0;
  std::vector<double> ts_, dts_, dss_;
  std::vector<CY> ys_;
};

CompliantRun InfiniteMarch::run(std::shared_ptr<const InfiniteMarch> self) {
  CompliantRun out;
  const Rhs sys = rhs();
  Stepping st(tol_, 1e-3 * c_.T, std::sqrt(1e-4 * c_.T));
  double t = 0;
  CY y{0.0, -1.0, 0.0, 0.0, 0.0};
  ts_.push_back(t);
  ys_.push_back(y);
  dts_.push_back(st.dt);
  dss_.push_back(st.ds);
  std::size_t kF = 0, kD = 0;  // the stored steps with the largest F and δ
  double bestF = 0, bestD = 0;
  bool ended = false;
  double t_end = t_max_;
  // A crossing with δ′ ≥ −1e-8 v1 is the integration's noise (check_compression_end). A linear
  // spring (p = 1) with ζ = √(Km)/(4ρa) ≥ 1 gets there by its overdamped decay, never to end (its
  // linearisation at δ = u0′ = 0 is the oscillator of 4a for any α): the march then goes on to
  // t_max in contact (the law continued through δ = 0 is smooth for p = 1). Otherwise such a
  // crossing is refused (SolverError).
  const double floor = 1e-8 * c_.v1;
  const bool overdamped_spring = c_.p == 1 && std::sqrt(c_.K * c_.m) / (2 * c_.Z) >= 1;
  bool decayed = false;
  auto noise_crossing = [&](double delta_dot) { return overdamped_spring && delta_dot >= -floor; };
  CY y_end{};
  std::string cause;
  while (true) {
    if (out.steps > kMaxOdeSteps)
      throw SolverError("analytic: the compliant contact took more than " +
                        std::to_string(kMaxOdeSteps) + " Odeint steps (a very stiff head: K = " +
                        cnum(c_.K) + ", p = " + cnum(c_.p) + "); use a shorter run.t_max");
    const CY y0 = y;
    const double t0 = t, dt0 = st.dt, ds0 = st.ds;
    if (!st.step(sys, warp_, y, t, t_max_)) continue;
    ++out.steps;
    const double ind = c_.indicator(y, 0.0);
    if (ind <= 0 && !decayed) {
      if (ts_.size() == 1)
        throw SolverError("analytic: the compliant contact ended within its first step");
      // The end lies in (t0, t]: the first zero of the indicator there (a compression end in
      // ξ, compression_end; a damping end, F ∝ 1 + αδ′ smooth there, by TOMS 748 in t).
      auto f = [&](double s) {
        return c_.indicator(advance(sys, warp_, y0, t0, s, tol_, dt0, ds0), 0.0);
      };
      t_end = crossing(f, t0, t, c_.indicator(y0, 0.0), ind);
      y_end = advance(sys, warp_, y0, t0, t_end, tol_, dt0, ds0);
      const double num = c_.alpha == 0 ? 1.0 : 1 - c_.alpha * c_.v1 * y_end[1];
      cause = y_end[0] <= num ? "compression" : "damping";
      if (cause == "compression") {
        if (noise_crossing(-c_.v1 * y_end[1])) {  // decayed, never to end: go on to t_max
          decayed = true;
          cause.clear();
        } else {
          check_compression_end(c_, -c_.v1 * y_end[1], t_end, floor);  // δ′ = −u0′ at F = 0
          y_end[0] = 0;
        }
      }
      if (!decayed) {
        ended = true;
        break;
      }
    }
    // A compression end predicted within the next step: integrated to it in ξ from here.
    if (!decayed) {
      const double dd = -c_.v1 * y[1] - c_.force(c_.dr * y[0], c_.v1 * y[1], 0.0, true, dummy_) / c_.Z;
      if (dd < 0 && c_.dr * y[0] < -2 * st.dt * dd && !warp_.on(t)) {
        double tc = 0;
        CY yc{};
        auto numf = [this](const CY& yy, double) {
          return c_.alpha == 0 ? 1.0 : 1 - c_.alpha * c_.v1 * yy[1];
        };
        const double t_lim = std::min(t_max_, t + 4 * c_.dr * y[0] / -dd);
        if (compression_end(sys, numf, c_, y, t, t_lim, tol_, tc, yc) && tc <= t_max_ &&
            !noise_crossing(-c_.v1 * yc[1])) {
          t_end = tc;
          y_end = yc;
          cause = "compression";
          check_compression_end(c_, -c_.v1 * y_end[1], t_end, floor);
          ended = true;
          ts_.push_back(t);
          ys_.push_back(y);
          dts_.push_back(st.dt);
          dss_.push_back(st.ds);
          break;
        }
      }
    }
    ts_.push_back(t);
    ys_.push_back(y);
    dts_.push_back(st.dt);
    dss_.push_back(st.ds);
    const CompliantState s = state(t, y);
    if (s.force > bestF) bestF = s.force, kF = ts_.size() - 1;
    if (s.delta > bestD) bestD = s.delta, kD = ts_.size() - 1;
    if (t >= t_max_) {
      y_end = y;
      t_end = t_max_;
      break;
    }
  }
  CompliantContact& c = out.contact;
  c.start = 0;
  c.at_start = state(0, ys_.front());
  c.ended = ended;
  c.end = t_end;
  c.end_cause = cause;
  c.at_end = c_.state(t_end, y_end, 0.0, !ended);
  if (ended) c.at_end.force = 0;
  c.energy_lost = c.at_end.energy_lost;
  ended_ = ended;
  t_end_ = t_end;
  end_ = c.at_end;
  // The maxima: where δ′ and F′ change sign next to the largest sampled value (TOMS 748 on
  // re-integrated states; F′ = F_δ δ′ + F_u0′ u0″ from the law), else the sample itself.
  auto dF = [this](const CompliantState& st) {
    const double d = st.delta;
    if (!(d > 0)) return 0.0;
    const double kd = c_.kpow(d), kd1 = c_.p * kd / d * st.delta_dot;  // (K δ^p)′
    const double num = 1 - c_.alpha * st.v, D = 1 + c_.alpha * kd / c_.Z;
    const double vdot = st.force / c_.m;
    return (kd1 * num - kd * c_.alpha * vdot) / D - kd * num * (c_.alpha * kd1 / c_.Z) / (D * D);
  };
  auto around = [&](std::size_t k, auto deriv, auto value, double& best, double& tb) {
    const double lo = ts_[k > 0 ? k - 1 : 0];
    const double hi = std::min(k + 1 < ts_.size() ? ts_[k + 1] : t_end, t_end);
    auto g = [&](double s) { return deriv(state(s, at(s))); };
    const double glo = g(lo), ghi = g(hi);
    if (!(glo > 0 && ghi < 0)) return;
    const double tm = crossing(g, lo, hi, glo, ghi);
    const double v = value(state(tm, at(tm)));
    if (v > best) best = v, tb = tm;
  };
  c.max_force = bestF;
  c.t_max_force = ts_[kF];
  c.max_compression = bestD;
  c.t_max_compression = ts_[kD];
  around(kF, dF, [](const CompliantState& st) { return st.force; }, c.max_force, c.t_max_force);
  around(kD, [](const CompliantState& st) { return st.delta_dot; },
         [](const CompliantState& st) { return st.delta; }, c.max_compression, c.t_max_compression);
  out.state = [self](double t) { return self->state_at(t); };
  return out;
}

}  // namespace

CompliantRun compliant_infinite_run(const Scene& scene, double tol) {
  auto m = std::make_shared<InfiniteMarch>(scene, tol);
  return m->run(m);
}

// ---- 4c. the method of steps with the image sources of the fixed ends ---------------------------

namespace {

constexpr int kNodes = 24;                     // Chebyshev points per panel
constexpr int kMaxGeneration = 16;             // breakpoints: events shifted by ≤ 16 delays
constexpr std::size_t kMaxBreakpoints = 200000;
constexpr std::size_t kMaxPanels = 400000;
constexpr std::size_t kMaxDelays = 20000;
constexpr std::size_t kMaxContacts = 10000;

// The Chebyshev points of the second kind on [−1, 1] (ascending) and the map from values there
// to the coefficients of the interpolant (DCT-I).
struct Cheb {
  std::array<double, kNodes> x{};
  std::array<std::array<double, kNodes>, kNodes> M{};
  Cheb() {
    const int n = kNodes - 1;
    for (int j = 0; j <= n; ++j) x[j] = -std::cos(pi * j / n);
    x[0] = -1;
    x[n] = 1;
    for (int k = 0; k <= n; ++k)
      for (int j = 0; j <= n; ++j) {
        const double wj = (j == 0 || j == n) ? 0.5 : 1.0;
        double v = (2.0 / n) * wj * std::cos(pi * double(k) * double(j) / n) * ((k % 2) ? -1.0 : 1.0);
        if (k == 0 || k == n) v *= 0.5;
        M[k][j] = v;
      }
  }
  std::vector<double> coefficients(const std::array<double, kNodes>& f) const {
    std::vector<double> c(kNodes, 0.0);
    for (int k = 0; k < kNodes; ++k) {
      double s = 0;
      for (int j = 0; j < kNodes; ++j) s += M[k][j] * f[j];
      c[k] = s;
    }
    return c;
  }
};
const Cheb& cheb() {
  static const Cheb c;
  return c;
}

double cheb_tail(const std::vector<double>& c) {
  return std::abs(c[kNodes - 1]) + std::abs(c[kNodes - 2]);
}

using CPanel = CompliantHistory::Panel;
using CModelData = CompliantHistory::Model;

double panel_x(const CPanel& p, double t) {
  if (!(p.b > p.a)) return 0;
  return std::clamp((2 * t - p.a - p.b) / (p.b - p.a), -1.0, 1.0);
}

CModelData model_data(const Scene& sc) {
  CModelData d;
  d.rho = sc.string.density;
  d.a = std::sqrt(sc.string.tension / d.rho);
  d.m = sc.impactor.mass;
  d.K = sc.contact.stiffness;
  d.p = sc.contact.exponent;
  d.alpha = sc.contact.damping;
  d.v1 = sc.impactor.normal_speed;
  d.x0 = sc.impactor.position;
  d.left = sc.string.left_end.has_value();
  d.right = sc.string.right_end.has_value();
  if (d.left) d.x_left = *sc.string.left_end;
  if (d.right) d.x_right = *sc.string.right_end;
  return d;
}

// The distances |x − X| from x to x0 and to each image X of it within `reach`, with σ (the
// direct source first). Measured from the left end (or the right one) so that they keep their
// digits wherever the string lies.
template <class F>
void for_each_source(const CModelData& md, double x, double reach, F&& f) {
  if (!md.left && !md.right) {
    const double d = std::abs(x - md.x0);
    if (d <= reach) f(d, 1.0);
    return;
  }
  if (md.left != md.right) {  // one end: the source and its single (negative) image
    const double xi = md.left ? x - md.x_left : md.x_right - x;
    const double xi0 = md.left ? md.x0 - md.x_left : md.x_right - md.x0;
    const double d0 = std::abs(xi - xi0), d1 = std::abs(xi + xi0);
    if (d0 <= reach) f(d0, 1.0);
    if (d1 <= reach) f(d1, -1.0);
    return;
  }
  // Two ends, L = x_R − x_L: X = x0 + 2nL (σ = +1), X = 2x_L − x0 + 2nL (σ = −1).
  const double L = md.x_right - md.x_left;
  const double xi = x - md.x_left, xi0 = md.x0 - md.x_left;
  auto family = [&](double off, double sign) {  // |off − 2nL| ≤ reach
    const double lo = std::ceil((off - reach) / (2 * L)), hi = std::floor((off + reach) / (2 * L));
    if (!(hi - lo < 1e7))
      throw SolverError("analytic: compliant contact: too many image sources (reach " +
                        cnum(reach) + " over a string of length " + cnum(L) + ")");
    for (double n = lo; n <= hi; n += 1) {
      const double d = std::abs(off - 2 * n * L);
      if (d <= reach) f(d, sign);
    }
  };
  family(xi - xi0, 1.0);
  family(xi + xi0, -1.0);
}

std::vector<StringImage> images_of(const CModelData& md, double t_last) {
  std::vector<std::pair<double, double>> raw;
  for_each_source(md, md.x0, md.a * t_last, [&](double d, double s) {
    if (d > 0) raw.emplace_back(d / md.a, s);
  });
  std::sort(raw.begin(), raw.end());
  std::vector<StringImage> out;
  for (const auto& [d, s] : raw) {
    if (!out.empty() && d - out.back().delay <= 1e-13 * d)
      out.back().sign += s;
    else
      out.push_back({d, s});
  }
  std::erase_if(out, [](const StringImage& im) { return im.sign == 0; });
  if (out.size() > kMaxDelays)
    throw SolverError("analytic: compliant contact: more than " + std::to_string(kMaxDelays) +
                      " reflections reach the point before the end of the run (the impact is "
                      "very close to an end, or run.t_max is long); use a shorter run.t_max");
  return out;
}

// The march of 4c.
class CompliantMarch {
 public:
  CompliantMarch(const Scene& sc, double t_end, double tol, bool first_only,
                 std::vector<double> extra)
      : c_(cmodel(sc)), t_end_(t_end), tol_(tol), first_only_(first_only),
        tension_(sc.string.tension), st_(tol, 1e-3 * c_.T, std::sqrt(1e-4 * c_.T)) {
    require_compliant(sc);
    if (!(t_end > 0) || !std::isfinite(t_end))
      throw SolverError("analytic: compliant_history needs 0 < t_end < inf");
    h_.model = model_data(sc);
    h_.images = images_of(h_.model, t_end);
    d_min_ = h_.images.empty() ? std::numeric_limits<double>::infinity() : h_.images.front().delay;
    add_breakpoint(t_end, kMaxGeneration);
    for (double x : extra)
      if (x > 0 && x < t_end) add_breakpoint(x, kMaxGeneration);
    const auto& md = h_.model;
    if (md.left || md.right) {
      inv_d_ = (md.left ? 1 / (md.x0 - md.x_left) : 0.0) + (md.right ? 1 / (md.x_right - md.x0) : 0.0);
    }
  }
  CompliantHistory run();

 private:
  struct GView {
    const CompliantMarch* m;
    double operator()(double t) const { return m->G(t); }
  };
  using Rhs = CRhs<GView>;
  struct Attempt {
    bool event = false;
    double t_event = 0;
    CY y_event{};
    std::array<std::array<double, kNodes>, 6> f{};
    CY y_end{};
    double tail = 0;
  };

  double F_hist(double s) const {
    const auto& P = h_.panel_list;
    const std::size_t k =
        std::max<std::ptrdiff_t>(0, std::upper_bound(starts_.begin(), starts_.end(), s) - starts_.begin() - 1);
    const CPanel& p = P[k];
    if (!p.contact) return 0;
    return clenshaw(p.F, panel_x(p, s));
  }
  double G(double t) const {
    double g = 0;
    for (const StringImage& im : h_.images) {
      const double s = t - im.delay;
      if (s <= 0) break;
      g += im.sign * F_hist(s);
    }
    return g;
  }
  void add_breakpoint(double x, int gen) {
    if (!(x > t_) || !(x <= t_end_)) return;
    const double tol = 16 * std::numeric_limits<double>::epsilon() * std::max(x, c_.T);
    auto it = bp_.lower_bound(x - tol);
    if (it != bp_.end() && it->first <= x + tol) {
      it->second = std::min(it->second, gen);
      return;
    }
    if (bp_.size() >= kMaxBreakpoints)
      throw SolverError("analytic: compliant contact: more than " +
                        std::to_string(kMaxBreakpoints) +
                        " breakpoints (contact events shifted by reflections) before the end of "
                        "the run; use a shorter run.t_max");
    bp_.emplace(x, gen);
  }
  void propagate(double b, int gen) {
    if (gen >= kMaxGeneration) return;
    for (const StringImage& im : h_.images) {
      const double x = b + im.delay;
      if (x >= t_end_) break;
      add_breakpoint(x, gen + 1);
    }
  }
  Attempt attempt(double a, double b, const CY& ya, bool detect);
  void accept(double a, double b, const Attempt& A);
  void event(double te, CY& y);
  void finish_contacts();

  CModel c_;
  double t_end_, tol_;
  bool first_only_;
  double tension_;
  double inv_d_ = 0;  // 1/d_L + 1/d_R (0: no end)
  double d_min_ = 0;
  CompliantHistory h_;
  std::vector<double> starts_;
  std::map<double, int> bp_;
  double t_ = 0;
  CY y_{0.0, -1.0, 0.0, 0.0, 0.0};
  bool contact_ = true;
  Stepping st_;
  Warp warp_;
};

CompliantMarch::Attempt CompliantMarch::attempt(double a, double b, const CY& ya, bool detect) {
  const Cheb& ch = cheb();
  Attempt A;
  std::array<double, kNodes> tn{};
  for (int j = 0; j < kNodes; ++j) tn[j] = 0.5 * (a + b) + 0.5 * (b - a) * ch.x[j];
  tn[0] = a;
  tn[kNodes - 1] = b;
  const GView gv{this};
  const Rhs sys{&c_, &gv, !contact_};
  CY y = ya;
  double t = a;
  auto sample = [&](int j, double tj, const CY& yj) {
    const double G = gv(tj);
    double num = 0;
    const double d = c_.dr * yj[0], v = c_.v1 * yj[1];
    A.f[0][j] = contact_ ? c_.force(d, v, G, false, num) : 0.0;
    A.f[1][j] = d;
    A.f[2][j] = v;
    A.f[3][j] = c_.dr * yj[2];
    A.f[4][j] = c_.E0 * yj[3];
    A.f[5][j] = c_.E0 * yj[4];
  };
  sample(0, a, y);
  for (int j = 1; j < kNodes; ++j) {
    while (t < tn[j]) {
      if (h_.steps > kMaxOdeSteps)
        throw SolverError("analytic: the compliant contact took more than " +
                          std::to_string(kMaxOdeSteps) + " Odeint steps (a very stiff head: K = " +
                          cnum(c_.K) + ", p = " + cnum(c_.p) + "); use a shorter run.t_max");
      const CY y0 = y;
      const double t0 = t, dt0 = st_.dt, ds0 = st_.ds;
      if (!st_.step(sys, warp_, y, t, tn[j])) continue;
      ++h_.steps;
      if (detect) {
        const double i0 = c_.indicator(y0, gv(t0)), i1 = c_.indicator(y, gv(t));
        const bool hit = contact_ ? (i1 <= 0) : (i1 > 0 && i0 <= 0);
        if (hit) {
          A.event = true;
          if (contact_ && i0 <= 0) {  // not pressing at the step's start (a graze): end there
            A.t_event = t0;
            A.y_event = y0;
            return A;
          }
          const Warp w = warp_;
          const double tol = tol_;
          auto f = [&](double s) {
            return c_.indicator(advance(sys, w, y0, t0, s, tol, dt0, ds0), gv(s));
          };
          A.t_event = crossing(f, t0, t, i0, i1);
          A.y_event = advance(sys, w, y0, t0, A.t_event, tol, dt0, ds0);
          return A;
        }
        // A compression end predicted within the next step: integrated to it in ξ from here
        // (compression_end), an event if it falls within the panel.
        if (contact_ && !warp_.on(t)) {
          const double G = gv(t), d = c_.dr * y[0], v = c_.v1 * y[1];
          double num = 0;
          const double dd = -(c_.force(d, v, G, true, num) + G) / c_.Z - v;
          if (dd < 0 && d < -2 * st_.dt * dd) {
            auto numf = [this, &gv](const CY& yy, double tt) {
              return c_.alpha == 0 ? 1.0 : 1 - c_.alpha * (c_.v1 * yy[1] + gv(tt) / c_.Z);
            };
            double tc = 0;
            CY yc{};
            if (compression_end(sys, numf, c_, y, t, std::min(b, t + 4 * d / -dd), tol_, tc, yc) &&
                tc <= b) {
              A.event = true;
              A.t_event = tc;
              A.y_event = yc;
              return A;
            }
          }
        }
      }
    }
    sample(j, tn[j], y);
  }
  A.y_end = y;
  // The samples are at the rounded times tn[j], off the Chebyshev points by up to ulp(t)/(b − a)
  // of the panel (3e-8 for a panel of 1e-8 at t = 2, which put ~1e-12 of F′ into the tail:
  // measured). Each is moved to its point to first order: f_j += f′(x_j)(x_j − x̂_j).
  {
    std::array<double, kNodes> dx{};
    bool any = false;
    for (int j = 1; j + 1 < kNodes; ++j) {
      const double xh = ((tn[j] - a) - (b - tn[j])) / (b - a);
      dx[j] = ch.x[j] - xh;
      any = any || dx[j] != 0;
    }
    if (any) {
      for (auto& f : A.f) {
        const std::vector<double> c = ch.coefficients(f);
        std::vector<double> cd(kNodes, 0.0);  // d/dx of the series
        for (int k = kNodes - 1; k >= 1; --k)
          cd[k - 1] = (k + 1 < kNodes ? cd[k + 1] : 0.0) + 2 * k * c[k];
        cd[0] *= 0.5;
        for (int j = 1; j + 1 < kNodes; ++j)
          if (dx[j] != 0) f[j] += dx[j] * clenshaw(cd, ch.x[j]);
      }
    }
  }
  const double fscale = c_.Fr;
  double dscale = c_.dr;
  for (double d : A.f[1]) dscale = std::max(dscale, std::abs(d));
  A.tail = std::max(cheb_tail(ch.coefficients(A.f[0])) / fscale,
                    cheb_tail(ch.coefficients(A.f[1])) / dscale);
  return A;
}

void CompliantMarch::accept(double a, double b, const Attempt& A) {
  if (h_.panel_list.size() >= kMaxPanels)
    throw SolverError("analytic: compliant contact: more than " + std::to_string(kMaxPanels) +
                      " panels before the end of the run; use a shorter run.t_max");
  const Cheb& ch = cheb();
  CPanel p;
  p.a = a;
  p.b = b;
  p.contact = contact_;
  p.F = ch.coefficients(A.f[0]);
  p.delta = ch.coefficients(A.f[1]);
  p.v = ch.coefficients(A.f[2]);
  p.u0 = ch.coefficients(A.f[3]);
  p.Es = ch.coefficients(A.f[4]);
  p.El = ch.coefficients(A.f[5]);
  h_.max_tail = std::max(h_.max_tail, A.tail);
  h_.panel_list.push_back(std::move(p));
  starts_.push_back(a);
}

// A contact ends (contact_) or starts (flight) at te with the state y there.
void CompliantMarch::event(double te, CY& y) {
  const double g = G(te);
  const double num = c_.alpha == 0 ? 1.0 : 1 - c_.alpha * (c_.v1 * y[1] + g / c_.Z);
  if (contact_) {
    CompliantContact& c = h_.contacts.back();
    const bool by_delta = y[0] <= num;
    if (by_delta) {
      check_compression_end(c_, -g / c_.Z - c_.v1 * y[1], te, 0.0);  // δ′ at F = 0
      y[0] = 0;
    }
    contact_ = false;
    warp_ = {};
    if (te == c.start && h_.contacts.size() > 1) {  // a touch of zero length: not a contact
      h_.contacts.pop_back();
      ++h_.grazes;
      propagate(te, 0);
      return;
    }
    c.end = te;
    c.ended = true;
    c.end_cause = by_delta ? "compression" : "damping";
    c.at_end = c_.state(te, y, g, false);
    contact_ = false;
  } else {
    if (h_.contacts.size() >= kMaxContacts)
      throw SolverError("analytic: compliant contact: more than " + std::to_string(kMaxContacts) +
                        " contacts before the end of the run; use a shorter run.t_max");
    const bool by_delta = y[0] <= num;
    if (by_delta) y[0] = 0;  // started by δ rising through 0: F ~ (t − te)^p
    warp_ = by_delta ? warp_after(c_, te, -g / c_.Z - c_.v1 * y[1]) : Warp{};
    CompliantContact c;
    c.start = te;
    c.at_start = c_.state(te, y, g, true);
    h_.contacts.push_back(c);
    contact_ = true;
  }
  propagate(te, 0);
}

CompliantHistory CompliantMarch::run() {
  CompliantContact first;
  first.start = 0;
  first.at_start = c_.state(0, y_, 0.0, true);
  h_.contacts.push_back(first);
  propagate(0, 0);
  warp_ = warp_after(c_, 0.0, c_.v1);
  // Panels of at most a quarter of the head's time scale to start with; each accepted one
  // lets the next grow by what its tail allows, a rejected one is halved.
  double h_pref = std::min(0.25 * c_.T, d_min_);
  // The tail accepted, per the force and compression scales: the tolerance, but not below the
  // rounding of the samples (tails of ~3e-16 where the series has converged).
  const double thr = std::max(tol_, 2e-14), noise = 4e-15;
  int stalls = 0;
  while (t_ < t_end_) {
    while (!bp_.empty() && bp_.begin()->first <= t_) bp_.erase(bp_.begin());
    const double next = bp_.empty() ? t_end_ : bp_.begin()->first;
    const int gen = bp_.empty() ? kMaxGeneration : bp_.begin()->second;
    const double room = next - t_;
    const double h_max = std::min(d_min_, room);
    const double h = h_max < 1.5 * h_pref ? h_max : h_pref;
    const bool to_next = h == room;
    double b = to_next ? next : t_ + h;
    // The smallest panel that is still halved: the node spacing stays above rounding.
    const double h_floor = 1e-9 * std::max(c_.T, t_);
    Attempt A = attempt(t_, b, y_, true);
    bool is_event = false;
    if (A.event) {
      const double te = A.t_event;
      if (!(te > t_)) {  // the event at the panel's start (a graze, or a start right after an end)
        if (++stalls > 4)
          throw SolverError("analytic: compliant contact: the contact chatters at t = " +
                            cnum(t_) + " (the damping ends and restarts it at once)");
        event(t_, y_);
        continue;
      }
      b = te;
      Attempt B = attempt(t_, b, y_, false);
      if (B.tail > thr && b - t_ > h_floor) {
        ++h_.rejected;
        h_pref = 0.5 * (b - t_);
        continue;
      }
      B.y_end = A.y_event;
      A = B;
      is_event = true;
    } else if (A.tail > thr && b - t_ > h_floor) {
      ++h_.rejected;
      h_pref = 0.5 * (b - t_);
      continue;
    }
    stalls = 0;
    accept(t_, b, A);
    const double used = b - t_;
    t_ = b;
    y_ = A.y_end;
    if (is_event) {
      event(t_, y_);
    } else if (to_next) {
      ++h_.breakpoints;
      propagate(t_, gen);
    }
    // The next panel: longer where the tail was far below the threshold.
    const double grow = A.tail < std::max(1e-4 * thr, noise) ? 2.0
                        : A.tail < 1e-2 * thr                    ? 1.5
                        : A.tail < 0.3 * thr                     ? 1.1
                                                                 : 0.8;
    h_pref = std::min(grow * std::max(used, h_pref), d_min_);
    if (first_only_ && h_.contacts.front().ended) break;
    if (!contact_) {
      const double v = c_.v1 * y_[1], u0 = c_.dr * y_[2], Es = c_.E0 * y_[3];
      if (inv_d_ == 0) {
        if (v >= 0) {  // infinite string: w stays, the head moves away
          h_.escaped = true;
          break;
        }
      } else if (v > 0) {
        // |w| ≤ √(2 E_string/(T (1/d_L + 1/d_R))): the string cannot reach the head any more.
        const double bound = std::sqrt(std::max(0.0, 2 * Es / (tension_ * inv_d_)));
        if (u0 > bound * (1 + 1e-9) + 1e-12 * c_.dr) {
          h_.escaped = true;
          break;
        }
      }
    }
  }
  h_.t_stop = t_;
  CompliantContact& last = h_.contacts.back();
  if (!last.ended) {
    last.end = t_;
    last.at_end = c_.state(t_, y_, G(t_), true);
  }
  finish_contacts();
  return std::move(h_);
}

// The largest value of the Chebyshev series c on [−1, 1] and where: the ends and every zero of
// its derivative (bracketed on 64 subintervals, TOMS 748 to full precision).
std::pair<double, double> series_max(const std::vector<double>& c) {
  std::vector<double> cd(c.size(), 0.0);
  for (std::size_t k = c.size() - 1; k >= 1; --k)
    cd[k - 1] = (k + 1 < c.size() ? cd[k + 1] : 0.0) + 2 * double(k) * c[k];
  cd[0] *= 0.5;
  double xb = -1, vb = clenshaw(c, -1);
  if (const double v = clenshaw(c, 1); v > vb) xb = 1, vb = v;
  constexpr int n = 64;
  double x0 = -1, d0 = clenshaw(cd, -1);
  for (int i = 1; i <= n; ++i) {
    const double x1 = -std::cos(pi * i / n), d1 = clenshaw(cd, x1);
    if (d0 > 0 && d1 <= 0) {
      const double x = crossing([&](double x) { return clenshaw(cd, x); }, x0, x1, d0, d1);
      if (const double v = clenshaw(c, x); v > vb) xb = x, vb = v;
    }
    x0 = x1;
    d0 = d1;
  }
  return {xb, vb};
}

// The largest F and δ of each contact (the maxima of the panels' series), and the energy its
// damping took.
void CompliantMarch::finish_contacts() {
  const auto& P = h_.panel_list;
  for (CompliantContact& c : h_.contacts) {
    c.energy_lost = c.at_end.energy_lost - c.at_start.energy_lost;
    c.max_force = c.max_compression = 0;
    c.t_max_force = c.t_max_compression = c.start;
    for (const CPanel& p : P) {
      if (!p.contact || p.a < c.start || p.b > c.end) continue;
      auto at = [&p](double x) { return 0.5 * (p.a + p.b) + 0.5 * (p.b - p.a) * x; };
      const auto [xf, f] = series_max(p.F);
      if (f > c.max_force) c.max_force = f, c.t_max_force = at(xf);
      const auto [xd, d] = series_max(p.delta);
      if (d > c.max_compression) c.max_compression = d, c.t_max_compression = at(xd);
    }
  }
}

}  // namespace

std::vector<StringImage> compliant_images(const Scene& scene, double t_last) {
  return images_of(model_data(scene), t_last);
}

CompliantHistory compliant_history(const Scene& scene, double t_end, double tol,
                                   bool first_contact_only, std::vector<double> extra) {
  CompliantMarch m(scene, t_end, tol, first_contact_only, std::move(extra));
  return m.run();
}

namespace {

// The panel of h holding t (0 ≤ t ≤ t_stop).
const CPanel& panel_at(const CompliantHistory& h, double t) {
  const auto& P = h.panel_list;
  if (P.empty()) throw SolverError("analytic: empty compliant history");
  const auto it = std::upper_bound(P.begin(), P.end(), t,
                                   [](double x, const CPanel& p) { return x < p.a; });
  return it == P.begin() ? P.front() : *(it - 1);
}

double model_Z(const CModelData& md) { return 2 * md.rho * md.a; }

}  // namespace

double CompliantHistory::force(double t) const {
  if (t <= 0) return 0;
  if (t > t_stop) {
    if (escaped) return 0;
    throw SolverError("analytic: compliant history: t = " + cnum(t) +
                      " is beyond the march (" + cnum(t_stop) + ")");
  }
  const CPanel& p = panel_at(*this, t);
  return p.contact ? clenshaw(p.F, panel_x(p, t)) : 0.0;
}

double CompliantHistory::impulse(double t) const {
  if (t <= 0) return 0;
  if (t > t_stop) {
    if (!escaped)
      throw SolverError("analytic: compliant history: t = " + cnum(t) +
                        " is beyond the march (" + cnum(t_stop) + ")");
    t = t_stop;
  }
  const CPanel& p = panel_at(*this, t);
  return model.m * (clenshaw(p.v, panel_x(p, t)) + model.v1);
}

double CompliantHistory::displacement(double x, double t) const {
  if (t <= 0) return 0;
  double u = 0;
  for_each_source(model, x, model.a * t, [&](double d, double s) { u += s * impulse(t - d / model.a); });
  return -u / model_Z(model);
}

CompliantState CompliantHistory::at(double t) const {
  CompliantState s;
  const double Z = model_Z(model);
  if (t <= 0) {
    s.v = -model.v1;
    s.delta_dot = model.v1;
    s.contact = true;
    return s;
  }
  double G = 0;
  for (const StringImage& im : images) {
    if (t - im.delay <= 0) break;
    G += im.sign * force(t - im.delay);
  }
  if (t > t_stop) {
    if (!escaped)
      throw SolverError("analytic: compliant history: t = " + cnum(t) +
                        " is beyond the march (" + cnum(t_stop) + ")");
    const CompliantState e = at(t_stop);
    s = e;
    s.t = t;
    s.u0 = e.u0 + e.v * (t - t_stop);
    s.delta = displacement(model.x0, t) - s.u0;
    s.force = 0;
    s.delta_dot = -G / Z - s.v;
    s.contact = false;
    return s;
  }
  const CPanel& p = panel_at(*this, t);
  const double x = panel_x(p, t);
  s.t = t;
  s.delta = clenshaw(p.delta, x);
  s.v = clenshaw(p.v, x);
  s.u0 = clenshaw(p.u0, x);
  s.string_energy = clenshaw(p.Es, x);
  s.energy_lost = clenshaw(p.El, x);
  s.force = p.contact ? std::max(0.0, clenshaw(p.F, x)) : 0.0;
  s.delta_dot = -(s.force + G) / Z - s.v;
  s.contact = p.contact;
  return s;
}

// ---- the solver ------------------------------------------------------------------------

namespace {

// The bounded scene the analytic solver covers: both ends fixed, the point at the middle,
// no support, central impact. Empty if covered, otherwise the reason.
std::string bounded_refusal(const Scene& scene) {
  const auto& str = scene.string;
  if (!str.left_end || !str.right_end)
    return "analytic: no exact reduction for a semi-infinite string (only one fixed end)";
  const double lft = *str.left_end, rgt = *str.right_end, x0 = scene.impactor.position;
  if (!(lft < x0 && x0 < rgt))
    return "analytic: the impact point must lie strictly between the fixed ends";
  if (std::abs((x0 - lft) - (rgt - x0)) > 1e-12 * (rgt - lft))
    return "analytic: on a bounded string only an impact at the middle (left_end and "
           "right_end symmetric about impactor.position) has an exact reduction";
  if (str.support_stiffness != 0)
    return "analytic: no exact reduction for a bounded string on an elastic support "
           "(support_stiffness > 0)";
  if (scene.impactor.tangential_speed != 0)
    return "analytic: no exact reduction for skew impact on a bounded string "
           "(tangential_speed != 0)";
  // The method of steps is checked down to β = 1e-20 (τ3 → 2); far below it the decay
  // e^{−τ/β} of each piece recurses without end (β = 1e-200).
  const double beta = scene.impactor.mass / (2 * str.density * 0.5 * (rgt - lft));
  if (!(beta >= kMinBoundedBeta))
    return "analytic: on a bounded string beta = m/(2 rho L) = " + detail::sci(beta) +
           " is below the smallest checked, " + detail::sci(kMinBoundedBeta);
  return {};
}

}  // namespace

namespace {

using Reduction = AnalyticContext::Reduction;

// Which of the three reductions a supported scene is.
Reduction reduction_of(const Scene& scene) {
  if (scene.moving_load() && scene.contact.compliant()) return Reduction::moving_oscillator;
  if (scene.moving_load()) {
    // Above the wave speed a rigid mass rides on string at rest (u0 = u(l, t) = 0 throughout,
    // so u0'' = 0 and F = P): the massless force's reduction, with the mass's kinetic energy.
    const bool supersonic =
        !(std::abs(scene.impactor.tangential_speed) < scene.string.wave_speed());
    if (scene.impactor.massless() || supersonic) return Reduction::moving_force;
    return scene.string.infinite() ? Reduction::moving_mass : Reduction::moving_mass_ends;
  }
  if (scene.contact.compliant()) {
    if (!scene.string.infinite()) return Reduction::compliant_bounded;
    return scene.contact.exponent == 1 && scene.contact.damping == 0 ? Reduction::compliant_spring
                                                                     : Reduction::compliant_infinite;
  }
  if (!scene.string.infinite()) return Reduction::bounded;
  return scene.string.support_stiffness == 0 ? Reduction::h0 : Reduction::central;
}

constexpr int kTracePoints = 200;  // trace nodes over the first contact (or up to t_max)
// Every reduction: quadrature and root tolerances, see each branch in AnalyticContext::run.
constexpr double kExactError = 1e-12;

// The snapshot abscissae (as moc): `points` across the light cone |x − x0| ≤ a t, cut at the
// fixed ends; the last one is the front (or the end) itself.
std::vector<double> snapshot_x(const Scene& scene, double a, double ts, int points) {
  const double x0 = scene.impactor.position;
  const double inf = std::numeric_limits<double>::infinity();
  const double xa = std::max(-a * ts, scene.string.left_end ? *scene.string.left_end - x0 : -inf);
  const double xb = std::min(a * ts, scene.string.right_end ? *scene.string.right_end - x0 : inf);
  std::vector<double> x(static_cast<std::size_t>(points));
  for (int q = 0; q < points; ++q)
    x[q] = x0 + std::min(xb, xa + (xb - xa) * q / (points - 1));
  return x;
}

// Hands `snaps` to the observer; each sample is a unit of `work`.
void hand_snapshots(RunObserver& obs, std::vector<Snapshot> snaps, long long& work) {
  for (const Snapshot& sn : snaps) work += static_cast<long long>(sn.x.size());
  obs.fields(std::move(snaps));
}

// The snapshots of u(x, t) = field(x, t) at the observer's times, across the light cone
// (snapshot_x), handed to it; each sample is a unit of `work`.
template <class Field>
void hand_field(const Scene& scene, double a, RunObserver& obs, long long& work, Field&& field) {
  std::vector<Snapshot> snaps;
  for (double t : obs.field_times()) {
    Snapshot sn;
    sn.t = t;
    sn.x = snapshot_x(scene, a, t, obs.field_points());
    for (double x : sn.x) sn.u.push_back(field(x, t));
    snaps.push_back(std::move(sn));
  }
  hand_snapshots(obs, std::move(snaps), work);
}

// ---- the field u(x, t) of each reduction ----------------------------------------------------

// 1. h = 0. With the force −m u0'' on the string at x = l(s) and the free string's Green's
// function H(a(t − s) − |x − ξ|)/(2ρa),
//   u(x, t) = −μ ∫_0^{s*} u0''(s) ds = u0(s*),   a (t − s*) = |x − l(s*)|,
// s* the retarded time (unique: a(t − s) − |x − l(s)| falls in s, as |l'| < a); u = 0 outside
// the light cone |x − x0| ≥ a t. s* by safeguarded Newton, every point at once, with l and l'
// from h0_integrate at each round's iterates.
std::vector<Snapshot> h0_field(const Scene& scene, const Groups& g,
                               const std::vector<double>& times, int points) {
  std::vector<Snapshot> snaps(times.size());
  struct Root {
    std::size_t k, q;
    double x, t, s, lo, hi;
    bool done = false;
  };
  std::vector<Root> roots;
  const double x0 = scene.impactor.position;
  for (std::size_t k = 0; k < times.size(); ++k) {
    Snapshot& sn = snaps[k];
    sn.t = times[k];
    sn.x = snapshot_x(scene, g.a, times[k], points);
    sn.u.assign(sn.x.size(), 0.0);
    for (std::size_t q = 0; q < sn.x.size(); ++q) {
      const double d = std::abs(sn.x[q] - x0);
      if (!(d < g.a * sn.t)) continue;  // on or outside the front: at rest
      const double s0 = sn.t - d / g.a;  // exact for v2 = 0 (l ≡ x0)
      roots.push_back({k, q, sn.x[q], sn.t, s0, 0.0, sn.t});
    }
  }
  auto phi = [&](const Root& r, double l, double w, double& dphi) {
    const double dx = r.x - l;
    dphi = -g.a + (dx > 0 ? w : dx < 0 ? -w : 0.0);
    return g.a * (r.t - r.s) - std::abs(dx);
  };
  for (int round = 0; round < 100 && g.v2 != 0; ++round) {
    std::vector<double> ts;
    for (const Root& r : roots)
      if (!r.done) ts.push_back(r.s);
    if (ts.empty()) break;
    std::sort(ts.begin(), ts.end());
    ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
    std::vector<double> l, w;
    h0_integrate(scene, ts, l, w);
    for (Root& r : roots) {
      if (r.done) continue;
      const std::size_t i = std::lower_bound(ts.begin(), ts.end(), r.s) - ts.begin();
      double dphi = 0;
      const double f = phi(r, l[i], w[i], dphi);
      if (f > 0) r.lo = r.s;
      else r.hi = r.s;
      double next = r.s - f / dphi;
      if (!(next > r.lo && next < r.hi)) next = 0.5 * (r.lo + r.hi);
      if (f == 0 || std::abs(next - r.s) <= 4 * std::numeric_limits<double>::epsilon() * r.t ||
          r.hi - r.lo <= 4 * std::numeric_limits<double>::epsilon() * r.t)
        r.done = true;
      else
        r.s = next;
    }
  }
  for (const Root& r : roots) snaps[r.k].u[r.q] = g.mu * g.v1 * std::expm1(-r.s / g.mu);
  return snaps;
}

// 2. Central impact on the Klein–Gordon string (eq. (4) of the first paper): with the
// Green's function J0(h √((t − s)² − (x − x0)²/a²)) H(a(t − s) − |x − x0|)/(2ρa) and the force
// −m u0'' on the string, dimensionless (τ = t/μ, ξ = |x − x0|/(aμ), w'' = central_force)
//   u(x, t) = −μ v1 ∫_0^{min(τ − ξ, τ*)} w''(σ) J0(β √((τ − σ)² − ξ²)) dσ,
// the force 0 after the contact's end τ* (the string rings freely; no later contact is
// followed). w'' is sampled once on panels no wider than the trapped mode's and the support's
// period 2π/max(ω*, β) and than max(σ/2, 1/(2 max(1, β))) (the scales of central_impact_end),
// at 32 Chebyshev points each, and interpolated (barycentric); each point's integral is
// Gauss–Legendre on every panel (or its part) inside [0, τ − ξ].
class CentralField {
 public:
  static constexpr int nodes = 32;
  CentralField(double beta, double tau_end) : beta_(beta) {
    const double om = trapped_omega(beta);
    const double period = 2 * pi / std::max({om, beta, 1e-300});
    const double early = 0.5 / std::max(1.0, beta);
    for (int i = 0; i < nodes; ++i) cheb_[i] = -std::cos(pi * i / (nodes - 1));
    legendre_nodes();
    double a = 0;
    while (a < tau_end) {
      const double width = std::min(period, std::max(0.5 * a, early));
      const double b = std::min(tau_end, a + width);
      Panel p{a, b, {}};
      for (int i = 0; i < nodes; ++i)
        p.f[i] = central_force(beta, 0.5 * (a + b) + 0.5 * (b - a) * cheb_[i]);
      panels_.push_back(p);
      a = b;
      if (panels_.size() > 1000000) throw SolverError("analytic: the field's force table is too long");
    }
  }
  std::size_t evaluations() const { return panels_.size() * nodes; }
  // −∫_0^{min(τ − ξ, τ_end)} w''(σ) J0(β √((τ − σ)² − ξ²)) dσ (w per μ v1).
  double w(double tau, double xi) const {
    const double top = tau - xi;
    double sum = 0;
    for (const Panel& p : panels_) {
      if (p.a >= top) break;
      const double b = std::min(p.b, top);
      const double c = 0.5 * (p.a + b), h = 0.5 * (b - p.a);
      for (int i = 0; i < nodes; ++i) {
        const double s = c + h * gl_x_[i];
        const double r = tau - s;
        const double arg = beta_ * std::sqrt(std::max(0.0, (r - xi) * (r + xi)));
        sum += h * gl_w_[i] * interpolate(p, s) * ::j0(arg);
      }
    }
    return 0.0 - sum;  // +0 on and outside the front
  }

 private:
  struct Panel {
    double a, b;
    std::array<double, nodes> f;
  };
  // Barycentric interpolation at the Chebyshev points of the second kind (weights ±1, ½ at
  // the ends).
  double interpolate(const Panel& p, double s) const {
    const double x = (2 * s - p.a - p.b) / (p.b - p.a);
    double num = 0, den = 0;
    for (int i = 0; i < nodes; ++i) {
      const double d = x - cheb_[i];
      if (d == 0) return p.f[i];
      const double wt = ((i % 2) ? -1.0 : 1.0) * ((i == 0 || i == nodes - 1) ? 0.5 : 1.0) / d;
      num += wt * p.f[i];
      den += wt;
    }
    return num / den;
  }
  // Gauss–Legendre nodes and weights on [−1, 1] (chebyshev.hpp).
  void legendre_nodes() {
    std::vector<double> x, w;
    gauss_legendre(nodes, x, w);
    std::copy(x.begin(), x.end(), gl_x_.begin());
    std::copy(w.begin(), w.end(), gl_w_.begin());
  }
  double beta_;
  std::array<double, nodes> cheb_{}, gl_x_{}, gl_w_{};
  std::vector<Panel> panels_;
};

// 3. The bounded string (3b.): on 0 ≤ |x − x0| ≤ L, u = f(t − |x − x0|/c) − f(t + |x − x0|/c −
// 2L/c) with g = df/dτ, and u(x0, τ) = f(τ) − f(τ − 2), so f(τ) = Σ_{k ≥ 0} u(x0, τ − 2k)
// (BoundedHistory::at(·).string_w, every contact included). Past tau_stop (no further
// contact) g(τ) = −g(τ − 2): f(τ) = f(τ_s) + f(τ_s − 2) − f(τ − 2).
double bounded_f(const BoundedHistory& h, double tau) {
  auto inside = [&h](double t) {
    double f = 0;
    for (; t >= 0; t -= 2) f += h.at(t).string_w;
    return f;
  };
  const double ts = h.tau_stop, tail = inside(ts) + inside(ts - 2);
  double acc = 0, sign = 1;
  for (; tau > ts; tau -= 2, sign = -sign) acc += sign * tail;
  return acc + sign * inside(tau);
}

// The snapshots of the bounded string, u = (V L/c)(f(τ − ξ) − f(τ + ξ − 2)), from `hist` (the
// run's history up to t_max) or, where a snapshot lies past it, a history up to the last.
std::vector<Snapshot> bounded_field(const Scene& scene, const Groups& g, const BoundedHistory& hist,
                                    const std::vector<double>& times, int points) {
  const double L = 0.5 * (*scene.string.right_end - *scene.string.left_end);
  const double tscale = L / g.a, V = g.v1;
  double tau_last = 0;
  for (double t : times) tau_last = std::max(tau_last, t / tscale);
  const BoundedHistory fh =
      tau_last > hist.tau_max ? bounded_central_history(hist.beta, tau_last) : hist;
  std::vector<Snapshot> snaps;
  for (double t : times) {
    Snapshot sn;
    sn.t = t;
    sn.x = snapshot_x(scene, g.a, t, points);
    const double tau = t / tscale;
    for (double x : sn.x) {
      const double xi = std::min(1.0, std::abs(x - scene.impactor.position) / L);
      sn.u.push_back(tscale * V * (bounded_f(fh, tau - xi) - bounded_f(fh, tau + xi - 2)));
    }
    snaps.push_back(std::move(sn));
  }
  return snaps;
}

// ---- one exact run -------------------------------------------------------------------------

// 3. Central impact at the middle of a fixed–fixed string, no support: the method of steps
// on the delay equation (physics.md, "Exact results" 3), every contact.
RunResult run_bounded(const Scene& scene, RunObserver& obs, std::vector<ContactRecord>& contacts) {
  const Groups g = groups(scene);
  const double t_max = scene.run.t_max, E0 = initial_energy_of(g);
  const double L = 0.5 * (*scene.string.right_end - *scene.string.left_end);
  const double tscale = L / g.a;              // t = τ L/c
  const double beta = g.m / (2 * g.rho * L);  // 1/α
  const double V = g.v1;
  const BoundedCentralEnd e = bounded_central_end(beta);
  const double t3 = tscale * e.tau3;
  const bool ended = t3 <= t_max;
  const double t_end = ended ? t3 : t_max;
  auto state = [&](double t, const BoundedCentralValue& c) {
    PointState s;
    s.t = t;
    s.u0 = tscale * V * c.w;
    s.v = V * c.w_dot;
    s.l = scene.impactor.position;
    s.w = 0;
    return s;
  };
  BoundedCentralValue cv = bounded_central(beta, t_end / tscale);
  if (ended) {
    cv.w_dot = e.K;
    cv.force = 0;
  }
  RunResult out;
  out.ended = ended;
  out.end = state(t_end, cv);
  out.work = static_cast<long long>(std::floor(e.tau3 / 2)) + 1;
  // Every contact in [0, t_max] (3b.): contacts[0] is the contact above, bit for bit.
  const BoundedHistory hist = bounded_central_history(beta, t_max / tscale);
  contacts.clear();
  for (const BoundedContactEvent& c : hist.contacts) {
    ContactRecord r;
    r.start = tscale * c.start;
    r.end = c.ended ? tscale * c.end : t_max;
    r.ended = c.ended;
    r.normal_velocity = V * c.v_end;
    r.tangential_velocity = 0;
    r.restitution = c.v_end * c.v_end;
    // As for the first contact: exact pieces, roots to full precision (long double agrees
    // to ~1e-14 in τ over β in (0, 28]).
    r.error_estimate = kExactError;
    contacts.push_back(r);
  }
  contacts.front().end = t_end;  // the same number as contact.duration
  out.work += static_cast<long long>(hist.pieces());
  if (obs.wants_trace()) {
    Trace trace;
    const double fscale = 2 * g.rho * g.a * V;  // m u0'' = 2ρcV · force
    for (int i = 0; i <= kTracePoints; ++i) {
      const double t = t_end * i / kTracePoints;
      const BoundedCentralValue c = i == kTracePoints ? cv : bounded_central(beta, t / tscale);
      const PointState s = state(t, c);
      const double ep = point_energy_of(g, s);
      trace.push(s.t, s.u0, s.v, s.l, s.w, fscale * c.force, E0 - ep, ep);
    }
    out.work += kTracePoints;
    obs.points(std::move(trace));
  }
  if (!obs.field_times().empty()) {
    hand_snapshots(obs, bounded_field(scene, g, hist, obs.field_times(), obs.field_points()),
                   out.work);
  }
  return out;
}

// 1. h = 0, any angle: the contact never ends; the exact state at t_max. u0, u0' closed
// form; l' by Newton to rounding; l by Odeint at tolerance 1e-14, which the tests check
// against the closed-form l' to 1e-12.
RunResult run_h0(const Scene& scene, RunObserver& obs) {
  const Groups g = groups(scene);
  const double t_max = scene.run.t_max, E0 = initial_energy_of(g);
  const bool trace = obs.wants_trace();
  std::vector<double> ts;
  if (trace) {
    for (int i = 0; i <= kTracePoints; ++i) ts.push_back(t_max * i / kTracePoints);
  } else {
    ts.push_back(t_max);
  }
  std::vector<double> l, w;
  h0_integrate(scene, ts, l, w);
  RunResult out;
  if (trace) {
    Trace tr;
    for (std::size_t i = 0; i < ts.size(); ++i) {
      const PointState s = h0_point(scene, ts[i], l[i], w[i]);
      const double f = g.m * (g.v1 / g.mu) * std::exp(-ts[i] / g.mu);
      const double ep = point_energy_of(g, s);
      tr.push(s.t, s.u0, s.v, s.l, s.w, f, E0 - ep, ep);
    }
    obs.points(std::move(tr));
  }
  out.ended = false;
  out.end = h0_point(scene, t_max, l.back(), w.back());
  out.work = static_cast<long long>(ts.size());
  if (!obs.field_times().empty()) {
    hand_snapshots(obs, h0_field(scene, g, obs.field_times(), obs.field_points()), out.work);
  }
  return out;
}

// 2. Central impact on the infinite Klein–Gordon string: the contour inversion. Quadrature
// tolerance 1e-13 relative to the L1 norm of the cut integrand plus the root tolerance 1e-14
// on τ*: ~1e-12 on K is an honest bound.
RunResult run_central(const Scene& scene, RunObserver& obs) {
  const Groups g = groups(scene);
  const double t_max = scene.run.t_max, E0 = initial_energy_of(g);
  const CentralEnd e = central_impact_end(g.beta);
  const double t_star = g.mu * e.tau_star;
  const bool ended = t_star <= t_max;
  const double t_end = ended ? t_star : t_max;
  const double tau_end = t_end / g.mu;
  const CentralValue cv = ended ? CentralValue{central_impact(g.beta, tau_end).w, e.w_dot, 0.0}
                                : central_impact(g.beta, tau_end);
  auto state = [&](double t, const CentralValue& c) {
    PointState s;
    s.t = t;
    s.u0 = g.mu * g.v1 * c.w;
    s.v = g.v1 * c.w_dot;
    s.l = scene.impactor.position;
    s.w = 0;
    return s;
  };
  RunResult out;
  out.ended = ended;
  out.end = state(t_end, cv);
  out.work = 1;
  if (obs.wants_trace()) {
    Trace trace;
    for (int i = 0; i <= kTracePoints; ++i) {
      const double t = t_end * i / kTracePoints;
      const CentralValue c = i == kTracePoints ? cv : central_impact(g.beta, t / g.mu);
      const PointState s = state(t, c);
      const double f = g.m * (g.v1 / g.mu) * c.force;
      const double ep = point_energy_of(g, s);
      trace.push(s.t, s.u0, s.v, s.l, s.w, f, E0 - ep, ep);
    }
    out.work += kTracePoints;
    obs.points(std::move(trace));
  }
  const std::vector<double>& times = obs.field_times();
  if (!times.empty()) {
    // The force acts until τ* (the exact end, also past t_max) and on no wider a span than
    // the latest snapshot needs.
    double tau_last = 0;
    for (double t : times) tau_last = std::max(tau_last, t / g.mu);
    const CentralField field(g.beta, std::min(tau_last, e.tau_star));
    out.work += static_cast<long long>(field.evaluations());
    hand_field(scene, g.a, obs, out.work, [&](double x, double t) {
      return g.mu * g.v1 *
             field.w(t / g.mu, std::abs(x - scene.impactor.position) / (g.a * g.mu));
    });
  }
  return out;
}


// ---- 4. the compliant head ------------------------------------------------------------------

// The integration tolerance of 4b and 4c, and the looser one of the check run whose difference
// is the error estimate (never below kCompliantFloor: rounding in the roots and the energies).
constexpr double kCompliantTol = 1e-13, kCompliantCheckTol = 1e-10, kCompliantFloor = 1e-12;

PointState compliant_point(const Scene& scene, const CompliantState& c) {
  PointState s;
  s.t = c.t;
  s.u0 = c.u0;
  s.v = c.v;
  s.l = scene.impactor.position;
  s.w = 0;
  return s;
}

// The relative difference of two runs' first contacts, scaled as the driver compares summaries
// (t* per t*, u0′ per v1, u0 per v1 μ), and the maxima per themselves, the loss per E0.
double compliant_difference(const Scene& scene, const CompliantContact& a,
                            const CompliantContact& b) {
  if (a.ended != b.ended) return 1;
  const Groups g = groups(scene);
  const double ts = std::max(a.end, 1e-3 * g.mu);
  double d = std::abs(a.end - b.end) / ts;
  d = std::max(d, std::abs(a.at_end.v - b.at_end.v) / g.v1);
  d = std::max(d, std::abs(a.at_end.u0 - b.at_end.u0) / (g.v1 * g.mu));
  d = std::max(d, std::abs(a.max_force - b.max_force) / std::max(a.max_force, 1e-300));
  d = std::max(d, std::abs(a.max_compression - b.max_compression) /
                      std::max(a.max_compression, 1e-300));
  d = std::max(d, std::abs(a.energy_lost - b.energy_lost) / initial_energy_of(g));
  return d;
}

// The trace over the first contact: t, u0, u0′, l = x0, l′ = 0, F, the string's energy
// E0 − ½ m u0′² − K δ₊^(p+1)/(p+1) − the energy lost so far, ½ m u0′², and δ.
template <class StateAt>
void compliant_trace(const Scene& scene, const CompliantContact& c, StateAt state_at,
                     RunObserver& obs, long long& work) {
  if (!obs.wants_trace()) return;
  const Groups g = groups(scene);
  const double E0 = initial_energy_of(g);
  Trace trace;
  for (int i = 0; i <= kTracePoints; ++i) {
    const double t = c.end * i / kTracePoints;
    const CompliantState st = i == kTracePoints ? c.at_end : i == 0 ? c.at_start : state_at(t);
    const PointState s = compliant_point(scene, st);
    const double ep = point_energy_of(g, s);
    trace.push(s.t, s.u0, s.v, s.l, s.w, st.force,
               E0 - ep - compliant_potential(scene.contact, st.delta) - st.energy_lost, ep);
    trace.compression.push_back(st.delta);
  }
  work += kTracePoints;
  obs.points(std::move(trace));
}

// The energy balance at the end of the first contact, relative to E0 (what the integration
// missed: ½ m u0′² + K δ^(p+1)/(p+1) + E_string + E_lost = E0).
double compliant_energy_drift(const Scene& scene, const CompliantState& s) {
  const Groups g = groups(scene);
  const double E0 = initial_energy_of(g);
  return std::abs(0.5 * g.m * s.v * s.v + compliant_potential(scene.contact, s.delta) +
                  s.string_energy + s.energy_lost - E0) / E0;
}

// The snapshots u(x, t) from w_at(s), the string under the point at the retarded time s = t −
// |x − x0|/a (an infinite string: d'Alembert).
template <class WAt>
void compliant_infinite_field(const Scene& scene, RunObserver& obs, WAt w_at, long long& work) {
  if (obs.field_times().empty()) return;
  const Groups g = groups(scene);
  hand_field(scene, g.a, obs, work, [&](double x, double t) {
    const double s = t - std::abs(x - scene.impactor.position) / g.a;
    return s > 0 ? w_at(s) : 0.0;
  });
}

void compliant_summary_of(const CompliantContact& c, double error,
                          AnalyticContext::CompliantSummary& out) {
  out.max_force = c.max_force;
  out.max_compression = c.max_compression;
  out.energy_lost = c.energy_lost;
  out.error = error;
}

// 4a. The linear spring on the infinite string: closed form.
RunResult run_compliant_spring(const Scene& scene, RunObserver& obs,
                               AnalyticContext::CompliantSummary& sum) {
  const CompliantContact c = linear_spring_contact(scene);
  RunResult out;
  out.ended = c.ended;
  out.end = compliant_point(scene, c.at_end);
  out.work = 1;
  compliant_summary_of(c, kExactError, sum);
  sum.contacts.clear();
  compliant_trace(scene, c, [&](double t) { return linear_spring_state(scene, t); }, obs, out.work);
  compliant_infinite_field(scene, obs, [&](double s) { return linear_spring_state(scene, s).w(); },
                           out.work);
  return out;
}

// 4b. Any p, α on the infinite string: Odeint, and the check run at the looser tolerance.
RunResult run_compliant_infinite(const Scene& scene, RunObserver& obs,
                                 AnalyticContext::CompliantSummary& sum) {
  const CompliantRun r = compliant_infinite_run(scene, kCompliantTol);
  const CompliantRun chk = compliant_infinite_run(scene, kCompliantCheckTol);
  const CompliantContact& c = r.contact;
  RunResult out;
  out.ended = c.ended;
  out.end = compliant_point(scene, c.at_end);
  out.work = r.steps + chk.steps;
  compliant_summary_of(c, std::max(kCompliantFloor, compliant_difference(scene, c, chk.contact)),
                       sum);
  sum.contacts.clear();
  out.diagnostics.energy_drift = compliant_energy_drift(scene, c.at_end);
  compliant_trace(scene, c, r.state, obs, out.work);
  compliant_infinite_field(scene, obs, [&](double s) { return r.state(s).w(); }, out.work);
  return out;
}

// The contacts of a history up to t_max, as records (the first one is the summary's).
std::vector<ContactRecord> compliant_records(const Scene& scene, const CompliantHistory& h,
                                             const CompliantHistory& chk) {
  const double v1 = scene.impactor.normal_speed;
  std::vector<ContactRecord> out;
  for (std::size_t k = 0; k < h.contacts.size(); ++k) {
    const CompliantContact& c = h.contacts[k];
    ContactRecord r;
    r.start = c.start;
    r.end = c.end;
    r.ended = c.ended;
    r.end_reason = c.ended ? "force_zero" : "t_max";
    r.normal_velocity = c.at_end.v;
    r.tangential_velocity = 0;
    r.restitution = (c.at_end.v / v1) * (c.at_end.v / v1);
    // The difference from the check run's same contact (start and end per the first contact's
    // duration, velocities per v1); 1 where the check run has no such contact.
    double e = 1;
    if (k < chk.contacts.size() && chk.contacts[k].ended == c.ended) {
      const CompliantContact& q = chk.contacts[k];
      const double ts = std::max(h.contacts.front().end, 1e-3 * scene.mass_ratio_time());
      e = std::max({std::abs(q.start - c.start) / ts, std::abs(q.end - c.end) / ts,
                    std::abs(q.at_end.v - c.at_end.v) / v1, kCompliantFloor});
    }
    r.error_estimate = e;
    out.push_back(r);
  }
  return out;
}

// 4c. A string with fixed ends: the method of steps up to t_max (every contact), the check run,
// and the field from the image sources.
RunResult run_compliant_bounded(const Scene& scene, RunObserver& obs, bool first_only,
                                AnalyticContext::CompliantSummary& sum) {
  const double t_max = scene.run.t_max;
  const CompliantHistory h = compliant_history(scene, t_max, kCompliantTol, first_only);
  const CompliantHistory chk = compliant_history(scene, t_max, kCompliantCheckTol, first_only);
  const CompliantContact& c = h.contacts.front();
  RunResult out;
  out.ended = c.ended;
  out.end = compliant_point(scene, c.at_end);
  out.work = h.steps + chk.steps;
  compliant_summary_of(
      c, std::max({kCompliantFloor, compliant_difference(scene, c, chk.contacts.front()),
                   h.max_tail}),
      sum);
  sum.contacts = first_only ? std::vector<ContactRecord>{} : compliant_records(scene, h, chk);
  out.diagnostics.energy_drift = compliant_energy_drift(scene, c.at_end);
  compliant_trace(scene, c, [&](double t) { return h.at(t); }, obs, out.work);
  const std::vector<double>& times = obs.field_times();
  if (!times.empty()) {
    // Past the end of the march (t_max, not escaped), the history is marched on to the last
    // snapshot (contacts after t_max act on the string there).
    double t_last = 0;
    for (double t : times) t_last = std::max(t_last, t);
    const bool longer = t_last > h.t_stop && !h.escaped;
    const CompliantHistory fh = longer ? compliant_history(scene, t_last, kCompliantTol) : CompliantHistory{};
    const CompliantHistory& f = longer ? fh : h;
    const Groups g = groups(scene);
    hand_field(scene, g.a, obs, out.work, [&](double x, double t) { return f.displacement(x, t); });
  }
  return out;
}


// ---- 5. moving loads on the infinite string (issue 28; physics.md, "Moving loads") ----------

// The first zero of J0: the largest of ∫_0^x J0 over x ≥ 0 is at x = j_{0,1} (∫ J0 oscillates
// about 1 with decreasing swings after it).
constexpr double kJ0FirstZero = 2.404825557695773;

// 5a. A massless moving force P on l(t) = x0 + v t (|v| ≠ a), any h ≥ 0: the Duhamel integral
// (validation/exact/moving_load.hpp). Under a subsonic load W(t) = −(P/2ρa) ∫_0^t J0(hγs) ds
// and W′ = −(P/2ρa) J0(hγt), γ = √(1 − v²/a²); a supersonic one rides on undisturbed string
// (W ≡ 0). The string's energy is the work of the force, ∫ −P ū_t dt at the load, ū_t the mean of
// the two one-sided velocities there: −P W/γ² below the wave speed (ū_t = W′/γ²), and
// P²|v| t/(2ρ(v² − a²)) above it (the wake's slope P/(ρ(v² − a²)) behind, rest ahead).
struct MovingForceRun {
  MovingForce mf;
  double a = 1, h = 0, gamma = 0;
  bool subsonic = true;
  explicit MovingForceRun(const Scene& s) : mf(moving_force_of(s)) {
    a = s.string.wave_speed();
    h = s.string.support_frequency();
    subsonic = std::abs(mf.speed) < a;
    gamma = subsonic ? std::sqrt((1 - mf.speed / a) * (1 + mf.speed / a)) : 0;
  }
  double w(double t) const { return subsonic ? moving_force_deflection(mf, t) : 0.0; }
  double w_dot(double t) const {
    return subsonic ? -mf.force / (2 * mf.rho * a) * std::cyl_bessel_j(0.0, h * gamma * t) : 0.0;
  }
  double string_energy(double t, double w_t) const {
    if (subsonic) return -mf.force * w_t / (gamma * gamma);
    const double v = std::abs(mf.speed);
    return mf.force * mf.force * v * t / (2 * mf.rho * (v - a) * (v + a));
  }
  PointState state(double t) const {
    PointState s;
    s.t = t;
    s.u0 = w(t);
    s.v = w_dot(t);
    s.l = mf.x0 + mf.speed * t;
    s.w = mf.speed;
    return s;
  }
};

using MovingSummary = AnalyticContext::MovingSummary;

RunResult run_moving_force(const Scene& scene, RunObserver& obs, MovingSummary& sum) {
  const MovingForceRun r(scene);
  // A supersonic rigid mass rides along at v with u0 ≡ 0: its kinetic energy ½ m v² is constant.
  const double ep = 0.5 * scene.impactor.mass * r.mf.speed * r.mf.speed;
  const double t_max = scene.run.t_max;
  RunResult out;
  out.ended = false;  // F = P > 0 throughout
  out.end = r.state(t_max);
  out.work = 1;
  sum.max_force = sum.min_force = r.mf.force;
  // |W| grows to its largest at hγt = j_{0,1} (h > 0), or at t_max (h = 0: W = −P t/(2ρa)).
  const double t_pk = r.h > 0 && r.subsonic ? kJ0FirstZero / (r.h * r.gamma) : t_max;
  sum.max_deflection = t_pk < t_max ? r.w(t_pk) : out.end.u0;
  sum.steady = moving_load_steady_deflection(scene);
  if (obs.wants_trace()) {
    Trace tr;
    for (int i = 0; i <= kTracePoints; ++i) {
      const double t = t_max * i / kTracePoints;
      const PointState s = i == kTracePoints ? out.end : r.state(t);
      tr.push(s.t, s.u0, s.v, s.l, s.w, r.mf.force, r.string_energy(t, s.u0), ep);
    }
    out.work += kTracePoints;
    obs.points(std::move(tr));
  }
  if (!obs.field_times().empty()) {
    hand_field(scene, r.a, obs, out.work,
               [&](double x, double t) { return moving_force_field(r.mf, x, t); });
  }
  return out;
}


// 5a on a string with fixed ends (a massless force below the wave speed): the image sources
// (moving_force_deflection_ends). The run stops at t_max, or where the load reaches an end
// (end_reason "left_span": u = 0 there, so the deflection under the load tends to 0 as it
// nears the end). W′ from each image's moving limits and interior. The extremes on 2000 nodes,
// refined by a parabola. The trace's string energy is the force's work −P ∫ ū_t dt by the
// trapezoid on its nodes (ū_t = W′ − v ū_x, ū_x by a centred difference of the field across
// the load): a diagnostic of the trace only.
RunResult run_moving_force_ends(const Scene& scene, RunObserver& obs, MovingSummary& sum,
                                bool& left_span) {
  const MovingForceRun r(scene);
  const Ends ends{scene.string.left_end, scene.string.right_end};
  const double t_end = moving_force_end_time(r.mf, ends);
  left_span = t_end <= scene.run.t_max;
  const double t_stop = left_span ? t_end : scene.run.t_max;
  constexpr int kScan = 2000;
  std::vector<double> ts(kScan + 1), ws(kScan + 1), dws(kScan + 1);
  for (int i = 0; i <= kScan; ++i) {
    ts[i] = t_stop * i / kScan;
    ws[i] = moving_force_deflection_ends(r.mf, ends, ts[i], &dws[i]);
  }
  RunResult out;
  out.ended = left_span;
  out.end.t = t_stop;
  out.end.u0 = ws.back();
  out.end.v = dws.back();
  out.end.l = r.mf.x0 + r.mf.speed * t_stop;
  out.end.w = r.mf.speed;
  out.work = kScan + 1;
  sum.max_force = sum.min_force = r.mf.force;
  std::size_t k = 0;
  for (std::size_t i = 1; i < ws.size(); ++i)
    if (std::abs(ws[i]) > std::abs(ws[k])) k = i;
  double best = ws[k];
  // The parabola only between kinks (where a reflection's first front reaches the load the
  // deflection has a corner, and its largest magnitude is often there): the kinks themselves
  // are candidates, evaluated exactly.
  const std::vector<double> kinks = moving_force_kinks_ends(r.mf, ends, t_stop);
  const auto kink_between = [&](double lo, double hi) {
    return std::any_of(kinks.begin(), kinks.end(), [&](double c) { return c > lo && c < hi; });
  };
  if (k > 0 && k + 1 < ws.size() && !kink_between(ts[k - 1], ts[k + 1])) {
    const double den = ws[k - 1] - 2 * ws[k] + ws[k + 1];
    if (den != 0) best = ws[k] - 0.125 * (ws[k + 1] - ws[k - 1]) * (ws[k + 1] - ws[k - 1]) / den;
  }
  for (double c : kinks) {
    const double w = moving_force_deflection_ends(r.mf, ends, c);
    if (std::abs(w) > std::abs(best)) best = w;
  }
  sum.max_deflection = best;
  sum.steady = std::nullopt;  // with ends the steady state is another (not reported)
  if (obs.wants_trace()) {
    Trace tr;
    double work = 0, prev_ut = 0;
    const double L = (ends.left && ends.right) ? *ends.right - *ends.left : r.a * t_stop + 1;
    for (int i = 0; i <= kScan; i += kScan / kTracePoints) {
      const double t = ts[i], x = r.mf.x0 + r.mf.speed * t, eps = 1e-6 * L;
      const double ux = t > 0 ? (moving_force_field_ends(r.mf, ends, x + eps, t) -
                                 moving_force_field_ends(r.mf, ends, x - eps, t)) / (2 * eps)
                              : 0.0;
      const double ut = dws[i] - r.mf.speed * ux;
      if (i > 0) work += -r.mf.force * 0.5 * (ut + prev_ut) * (t_stop / kTracePoints);
      prev_ut = ut;
      tr.push(t, ws[i], dws[i], x, r.mf.speed, r.mf.force, work, 0.0);
    }
    obs.points(std::move(tr));
  }
  if (!obs.field_times().empty()) {
    hand_field(scene, r.a, obs, out.work,
               [&](double x, double t) { return moving_force_field_ends(r.mf, ends, x, t); });
  }
  return out;
}

// 5b. A rigid mass m on l(t) = x0 + v t (|v| < a), with the force P and the initial normal
// speed v1 ≥ 0, any h ≥ 0. Under the load the string's impulse response is J0(hγ s)/(2ρa), so
// the held mass is the central impact (2.) with β' = βγ driven by v1 and by P: in τ = t/μ,
// with w(τ) that central impact's u0/(μ v1) (h = 0: w = e^{−τ} − 1),
//   u0 = μ v1 w + (P μ²/m) ∫_0^τ w,  u0′ = v1 w′ + (P μ/m) w,  F = m u0″ + P = (m v1/μ) w″ + P (1 + w′)
// (the transform of the weight's response is that of v1's over s). hold = false: the contact
// ends at the first zero of F (with P = 0 the central impact's τ*(βγ)); ∫ w by 4-point
// Gauss–Legendre on the scan's intervals (Δτ ≤ 0.1 min(1, 1/β')), the zero by TOMS 748. The
// trace's string energy is E0 − P u0 − ½ m (u0′² + v²): it leaves out the guide's work for
// v ≠ 0 (the power F ū_x v, which this reduction does not compute); no snapshots.
struct MovingMassRun {
  const Scene& sc;
  double mu, m, v1, P, beta_eff, v, x0;
  explicit MovingMassRun(const Scene& s)
      : sc(s),
        mu(s.mass_ratio_time()),
        m(s.impactor.mass),
        v1(s.impactor.normal_speed),
        P(s.impactor.force),
        v(s.impactor.tangential_speed),
        x0(s.impactor.position) {
    const double a = s.string.wave_speed();
    beta_eff = s.beta() * std::sqrt((1 - v / a) * (1 + v / a));
  }
  CentralValue w(double tau) const {
    if (beta_eff == 0) {
      const double e = std::exp(-tau);
      return {std::expm1(-tau), -e, e};
    }
    return central_impact(beta_eff, tau);
  }
  double force(const CentralValue& c) const { return (m * v1 / mu) * c.force + P * (1 + c.w_dot); }
  // ∫_a^b w by 4-point Gauss–Legendre (order 8; on the scan's Δτ ≤ 0.1 min(1, 1/β') below
  // rounding for w's scales, 1 and 1/β').
  double integral(double a, double b) const {
    static const double x[2] = {0.3399810435848563, 0.8611363115940526};
    static const double wt[2] = {0.6521451548625461, 0.3478548451374538};
    const double c = 0.5 * (a + b), r = 0.5 * (b - a);
    double s = 0;
    for (int k = 0; k < 2; ++k) s += wt[k] * (w(c - r * x[k]).w + w(c + r * x[k]).w);
    return r * s;
  }
  PointState state(double tau, const CentralValue& c, double int_w) const {
    PointState s;
    s.t = mu * tau;
    s.u0 = mu * v1 * c.w + (P * mu * mu / m) * int_w;
    s.v = v1 * c.w_dot + (P * mu / m) * c.w;
    s.l = x0 + v * s.t;
    s.w = v;
    return s;
  }
};

RunResult run_moving_mass(const Scene& scene, RunObserver& obs, MovingSummary& sum) {
  const MovingMassRun r(scene);
  const double tau_max = scene.run.t_max / r.mu;
  const double dtau = 0.1 * std::min(1.0, r.beta_eff > 0 ? 1 / r.beta_eff : 1.0);
  const long long n = std::max<long long>(kTracePoints, static_cast<long long>(std::ceil(tau_max / dtau)));
  if (n > 2000000)
    throw SolverError("analytic: the moving mass needs " + std::to_string(n) +
                      " scan intervals over run.t_max (at most 2e6): shorten run.t_max");
  const bool hold = scene.contact.hold;
  // The scan: nodes τ_i, the force there, the cumulative ∫ w; stop at the first sign change of F.
  std::vector<double> tau{0.0}, iw{0.0};
  std::vector<CentralValue> cv{r.w(0.0)};
  double tau_end = tau_max;
  bool ended = false;
  long long work = 1;
  for (long long i = 1; i <= n; ++i) {
    const double t1 = tau_max * static_cast<double>(i) / static_cast<double>(n);
    const CentralValue c = r.w(t1);
    const double I = iw.back() + r.integral(tau.back(), t1);
    work += 5;
    if (!hold && r.force(c) <= 0) {
      // The first zero of F in (τ_{i−1}, τ_i].
      const double t0 = tau.back();
      if (r.P == 0 && r.beta_eff > 0) {
        tau_end = central_impact_end(r.beta_eff).tau_star;
      } else {
        std::uintmax_t it = 100;
        const auto fz = [&](double t) { return r.force(r.w(t)); };
        const auto br = boost::math::tools::toms748_solve(
            fz, t0, t1, r.force(cv.back()), r.force(c),
            boost::math::tools::eps_tolerance<double>(50), it);
        tau_end = 0.5 * (br.first + br.second);
        work += static_cast<long long>(it);
      }
      ended = true;
      const CentralValue ce = r.w(tau_end);
      tau.push_back(tau_end);
      iw.push_back(iw.back() + r.integral(t0, tau_end));
      cv.push_back(ce);
      break;
    }
    tau.push_back(t1);
    iw.push_back(I);
    cv.push_back(c);
  }
  RunResult out;
  out.ended = ended;
  out.end = r.state(tau.back(), cv.back(), iw.back());
  // The extremes over the contact: the scan's nodes, refined by a parabola through the
  // extreme node and its neighbours (not covered by the error estimate).
  // The extremes: the scan's extreme node, then Brent's method on the exact functions over the
  // two intervals beside it (the deflection with ∫ w from the node before, Gauss–Legendre).
  const auto refine = [&](auto value, auto exact, bool largest) {
    std::size_t k = 0;
    for (std::size_t i = 1; i < tau.size(); ++i)
      if (largest ? value(i) > value(k) : value(i) < value(k)) k = i;
    double best = value(k);
    if (k > 0 && k + 1 < tau.size()) {
      const auto f = [&](double t) { return largest ? -exact(k - 1, t) : exact(k - 1, t); };
      const auto m = boost::math::tools::brent_find_minima(f, tau[k - 1], tau[k + 1], 40);
      const double v = largest ? -m.second : m.second;
      if (largest ? v > best : v < best) best = v;
    }
    return best;
  };
  const auto f_at = [&](std::size_t i) { return r.force(cv[i]); };
  const auto u_at = [&](std::size_t i) { return r.state(tau[i], cv[i], iw[i]).u0; };
  const auto f_exact = [&](std::size_t, double t) { return r.force(r.w(t)); };
  const auto u_exact = [&](std::size_t j, double t) {
    return r.state(t, r.w(t), iw[j] + r.integral(tau[j], t)).u0;
  };
  sum.max_force = refine(f_at, f_exact, true);
  sum.min_force = refine(f_at, f_exact, false);
  const double umax = refine(u_at, u_exact, true), umin = refine(u_at, u_exact, false);
  sum.max_deflection = std::abs(umin) >= std::abs(umax) ? umin : umax;
  sum.steady = moving_load_steady_deflection(scene);
  out.work = work;
  if (obs.wants_trace()) {
    const Groups g = groups(scene);
    const double E0 = initial_energy_of(g);
    Trace tr;
    const std::size_t stride = std::max<std::size_t>(1, (tau.size() - 1) / kTracePoints);
    for (std::size_t i = 0; i < tau.size(); i += stride) {
      const std::size_t k = i + stride >= tau.size() ? tau.size() - 1 : i;
      const PointState s = r.state(tau[k], cv[k], iw[k]);
      const double ep = point_energy_of(g, s);
      tr.push(s.t, s.u0, s.v, s.l, s.w, r.force(cv[k]), E0 - r.P * s.u0 - ep, ep);
      if (k == tau.size() - 1) break;
    }
    obs.points(std::move(tr));
  }
  return out;
}


// 5d. A rigid mass guided below the wave speed on a string with fixed ends and no support, with
// the weight P and v1 ≥ 0, held or lifting off: the image sources and the method of steps
// (validation/exact/moving_mass_ends.hpp). Refused where the load reaches an end by t_max (the
// singular case: moving_load_refusal). The extremes over 96 points a panel; the error estimate
// the reduction's floor, or 100 times the history's largest Chebyshev tail per the force's
// scale where that is larger. The trace's string energy as 5b's (the guide's work left out).
RunResult run_moving_mass_ends(const Scene& scene, RunObserver& obs, MovingSummary& sum,
                               double& error) {
  MovingMassEndsParams p;
  p.rho = scene.string.density;
  p.tension = scene.string.tension;
  p.mass = scene.impactor.mass;
  p.force = scene.impactor.force;
  p.v1 = scene.impactor.normal_speed;
  p.speed = scene.impactor.tangential_speed;
  p.x0 = scene.impactor.position;
  p.left = scene.string.left_end;
  p.right = scene.string.right_end;
  p.hold = scene.contact.hold;
  std::optional<MovingMassEnds> h;
  try {
    h.emplace(p, scene.run.t_max);
  } catch (const std::exception& e) {
    throw SolverError(std::string("analytic: ") + e.what());
  }
  RunResult out;
  out.ended = h->lifted_off();
  const MovingMassEndsState e = h->at(h->t_stop());
  out.end.t = e.t;
  out.end.u0 = e.u0;
  out.end.v = e.v;
  out.end.l = p.x0 + p.speed * e.t;
  out.end.w = p.speed;
  out.work = static_cast<long long>(h->panels() * 24);
  sum.max_force = h->max_force();
  sum.min_force = h->min_force();
  sum.max_deflection = h->max_deflection();
  sum.steady = std::nullopt;  // no support: no steady state
  error = std::max(kExactError, 100 * h->tail_error());
  if (obs.wants_trace()) {
    const Groups g = groups(scene);
    const double E0 = initial_energy_of(g);
    Trace tr;
    for (int i = 0; i <= kTracePoints; ++i) {
      const MovingMassEndsState st = h->at(h->t_stop() * i / kTracePoints);
      PointState ps;
      ps.t = st.t;
      ps.u0 = st.u0;
      ps.v = st.v;
      ps.l = p.x0 + p.speed * st.t;
      ps.w = p.speed;
      const double ep = point_energy_of(g, ps);
      tr.push(ps.t, ps.u0, ps.v, ps.l, ps.w, st.force, E0 - p.force * ps.u0 - ep, ep);
    }
    obs.points(std::move(tr));
  }
  return out;
}

// 5c. The moving oscillator at h = 0: a bilateral linear spring (law "hertz", p = 1, α = 0,
// hold = true) between the mass and the string, guided at v (|v| < a), with the weight P. Under
// a subsonic point force on the h = 0 string w′ = −F/(2ρa) whatever v is, so with δ = w − u0:
//   m u0″ = K δ − P,   w′ = −K δ/(2ρa),   u0(0) = w(0) = 0, u0′(0) = −v1
// (linear: Boost.Odeint's Runge–Kutta–Fehlberg 7(8), dense output, at 1e-14; the check run at
// 1e-10, their difference the estimate). The deflection under the load is w; the state u0, u0′
// is the head's, as for every compliant contact.
struct OscillatorRun {
  std::vector<double> t;
  std::vector<std::array<double, 3>> y;  // u0, u0′, w
};
OscillatorRun oscillator_run(const Scene& s, double tol, int nodes) {
  const double rho = s.string.density, a = s.string.wave_speed(), m = s.impactor.mass,
               K = s.contact.stiffness, P = s.impactor.force;
  using Y = std::array<double, 3>;
  const auto rhs = [&](const Y& y, Y& dy, double) {
    const double F = K * (y[2] - y[0]);
    dy[0] = y[1];
    dy[1] = (F - P) / m;
    dy[2] = -F / (2 * rho * a);
  };
  OscillatorRun r;
  for (int i = 0; i <= nodes; ++i) r.t.push_back(s.run.t_max * i / nodes);
  Y y{0.0, -s.impactor.normal_speed, 0.0};
  auto stepper = odeint::make_dense_output(tol, tol, odeint::runge_kutta_dopri5<Y>());
  odeint::integrate_times(stepper, rhs, y, r.t.begin(), r.t.end(), s.run.t_max / (100.0 * nodes),
                          [&](const Y& x, double) { r.y.push_back(x); });
  if (r.y.size() != r.t.size()) throw SolverError("analytic: the moving oscillator's march failed");
  return r;
}

RunResult run_moving_oscillator(const Scene& scene, RunObserver& obs, MovingSummary& sum,
                                double& error) {
  constexpr int kNodes = 4000;
  const OscillatorRun r = oscillator_run(scene, 1e-14, kNodes);
  const OscillatorRun chk = oscillator_run(scene, 1e-10, kNodes);
  const double K = scene.contact.stiffness, v = scene.impactor.tangential_speed,
               x0 = scene.impactor.position, mu = scene.mass_ratio_time(),
               V = scene.speed_scale();
  const auto state = [&](const OscillatorRun& o, std::size_t i) {
    PointState s;
    s.t = o.t[i];
    s.u0 = o.y[i][0];
    s.v = o.y[i][1];
    s.l = x0 + v * s.t;
    s.w = v;
    return s;
  };
  RunResult out;
  out.ended = false;  // held
  out.end = state(r, kNodes);
  out.work = 2 * kNodes;
  const auto& e = r.y.back();
  const auto& c = chk.y.back();
  error = std::max({1e-12, std::abs(e[1] - c[1]) / V, std::abs(e[0] - c[0]) / (V * mu)});
  // The extremes on the nodes, refined by a parabola through the extreme node and its neighbours.
  const auto extreme = [&](auto f, bool largest) {
    std::size_t k = 0;
    for (std::size_t i = 1; i < r.t.size(); ++i)
      if (largest ? f(i) > f(k) : f(i) < f(k)) k = i;
    double best = f(k);
    if (k > 0 && k + 1 < r.t.size()) {
      const double y0 = f(k - 1), y1 = f(k), y2 = f(k + 1), den = y0 - 2 * y1 + y2;
      if (den != 0) best = y1 - 0.125 * (y2 - y0) * (y2 - y0) / den;
    }
    return best;
  };
  const auto force = [&](std::size_t i) { return K * (r.y[i][2] - r.y[i][0]); };
  const auto w = [&](std::size_t i) { return r.y[i][2]; };
  sum.max_force = extreme(force, true);
  sum.min_force = extreme(force, false);
  const double wmax = extreme(w, true), wmin = extreme(w, false);
  sum.max_deflection = std::abs(wmin) >= std::abs(wmax) ? wmin : wmax;
  sum.steady = std::nullopt;  // h = 0: the deflection grows like P t/(2 rho a)
  if (obs.wants_trace()) {
    const Groups g = groups(scene);
    const double E0 = initial_energy_of(g);
    Trace tr;
    for (std::size_t i = 0; i < r.t.size(); i += kNodes / kTracePoints) {
      const PointState s = state(r, i);
      const double ep = point_energy_of(g, s), d = r.y[i][2] - r.y[i][0];
      // The string's energy: E0 + the weight's work − the head's kinetic and spring energies
      // (at v ≠ 0 less the guide's work, not computed here).
      tr.push(s.t, s.u0, s.v, s.l, s.w, force(i),
              E0 - scene.impactor.force * s.u0 - ep - 0.5 * K * d * d, ep);
      tr.compression.push_back(d);
    }
    obs.points(std::move(tr));
  }
  return out;
}

}  // namespace

AnalyticContext::AnalyticContext(const Scene& scene, bool first_contact_only)
    : scene_(scene), red_(reduction_of(scene)), first_contact_only_(first_contact_only) {}

WorkModel AnalyticContext::work_model() const {
  WorkModel m;
  m.solver = "analytic";
  m.unit = "function evaluations";
  m.limit = std::numeric_limits<double>::infinity();
  m.work = [](double, double) { return 1.0; };
  return m;
}

RunResult AnalyticContext::run(const RunRequest& req) {
  RunResult r;
  switch (red_) {
    case Reduction::bounded: r = run_bounded(scene_, req.observer, contacts_); break;
    case Reduction::h0: r = run_h0(scene_, req.observer); break;
    case Reduction::central: r = run_central(scene_, req.observer); break;
    case Reduction::compliant_spring:
      r = run_compliant_spring(scene_, req.observer, compliant_);
      break;
    case Reduction::compliant_infinite:
      r = run_compliant_infinite(scene_, req.observer, compliant_);
      break;
    case Reduction::compliant_bounded:
      r = run_compliant_bounded(scene_, req.observer, first_contact_only_, compliant_);
      break;
    case Reduction::moving_force:
      r = scene_.string.infinite()
              ? run_moving_force(scene_, req.observer, moving_)
              : run_moving_force_ends(scene_, req.observer, moving_, moving_left_span_);
      break;
    case Reduction::moving_mass: r = run_moving_mass(scene_, req.observer, moving_); break;
    case Reduction::moving_mass_ends:
      r = run_moving_mass_ends(scene_, req.observer, moving_, moving_error_);
      break;
    case Reduction::moving_oscillator:
      r = run_moving_oscillator(scene_, req.observer, moving_, moving_error_);
      break;
  }
  if (scene_.contact.compliant()) {
    // The compliant reductions integrate: energy_drift is their energy balance at the end
    // (run_compliant_*); the wave momentum along the string is 0 throughout (v2 = 0).
    r.diagnostics.wave_momentum_drift = 0;
    return r;
  }
  // Exact: energy and wave momentum are conserved by construction (nothing is discretised),
  // so the drifts are 0.
  r.diagnostics.energy_drift = 0;
  r.diagnostics.wave_momentum_drift = 0;
  return r;
}

void AnalyticContext::finish(const LevelSummary*, Outcome& o) const {
  if (red_ == Reduction::moving_force || red_ == Reduction::moving_mass ||
      red_ == Reduction::moving_oscillator || red_ == Reduction::moving_mass_ends) {
    if (red_ == Reduction::moving_oscillator || red_ == Reduction::moving_mass_ends)
      o.accuracy.error_estimate = moving_error_;
    if (moving_left_span_) o.contact.end_reason = "left_span";
    o.contact.max_force = moving_.max_force;
    o.contact.min_force = moving_.min_force;
    o.contact.max_deflection = moving_.max_deflection;
    o.contact.steady_state_deflection = moving_.steady;
    return;
  }
  if (scene_.contact.compliant()) {
    o.contact.max_force = compliant_.max_force;
    o.contact.max_compression = compliant_.max_compression;
    o.contact.energy_lost = compliant_.energy_lost;
    o.accuracy.error_estimate = compliant_.error;
    if (red_ == Reduction::compliant_bounded && !compliant_.contacts.empty()) {
      o.contacts = compliant_.contacts;
      ContactRecord& first = o.contacts.front();  // the summary itself
      first.end = o.contact.duration;
      first.ended = o.contact.ended;
      first.end_reason = o.contact.end_reason;
      first.normal_velocity = o.contact.normal_velocity;
      first.restitution = o.contact.restitution;
      first.error_estimate = o.accuracy.error_estimate;
      o.contacts_complete = true;  // t_max reached, or no further contact possible
    }
    return;
  }
  if (red_ != Reduction::bounded) return;
  o.contacts = contacts_;      // contacts[0] is the first contact itself, bit for bit
  o.contacts_complete = true;  // t_max reached, or no further contact possible
}

namespace {
// Empty when analytic covers this moving-load scene (5.), else why not.
std::string moving_load_refusal(const Scene& scene) {
  const ImpactorParams& p = scene.impactor;
  if (!scene.string.infinite()) {
    const double a = scene.string.wave_speed(), v = p.tangential_speed;
    // 5a with ends: the massless force below the wave speed, by the image sources.
    if (p.massless() && std::abs(v) < a) return "";
    // 5d: a rigid mass guided below the wave speed on a string without support.
    if (!p.massless() && !scene.contact.compliant() && std::abs(v) < a &&
        scene.string.support_stiffness == 0 && (p.prescribed() || v == 0) &&
        scene.output.snapshot_times.empty()) {
      const std::optional<double> &L = scene.string.left_end, &R = scene.string.right_end;
      const double x0 = p.position;
      if ((L && !(*L < x0)) || (R && !(x0 < *R)))
        return "analytic: the load must start strictly between the fixed ends";
      double t_e = std::numeric_limits<double>::infinity();
      if (v > 0 && R) t_e = (*R - x0) / v;
      if (v < 0 && L) t_e = (*L - x0) / v;
      if (!(scene.run.t_max < t_e))
        return "analytic: the guided mass reaches a fixed end at t = " + detail::sci(t_e) +
               " <= run.t_max = " + detail::sci(scene.run.t_max) +
               ": the singular case (the reflections between the mass and the end bounce back "
               "shorter and stronger by (a + |v|)/(a - |v|) each time; the deflection under the "
               "mass tends to a nonzero limit while u0' grows like log(t_e - t) and the force "
               "like 1/(t_e - t): the string's slope at the end grows without bound, outside "
               "the small-slope model); set run.t_max below t_e";
      return "";
    }
    return "analytic: a moving load on a string with ends has an exact reduction here only as "
           "the massless force below the wave speed (any support) or a rigid mass guided below "
           "the wave speed on a string without support (the image sources); a compliant head, "
           "a mass on a support, or a load above the wave speed there is not reduced";
  }
  const double a0 = scene.string.wave_speed();
  if (scene.contact.compliant()) {
    const ContactParams& c = scene.contact;
    if (scene.string.support_stiffness == 0 && c.hold && c.exponent == 1 && c.damping == 0 &&
        std::abs(p.tangential_speed) < a0 && (p.prescribed() || p.tangential_speed == 0) &&
        scene.output.snapshot_times.empty())
      return "";  // 5c
    return "analytic: a compliant head under a moving load has an exact reduction here only as "
           "the moving oscillator on a string without support (h = 0): a held linear spring "
           "(contact.hold = true, exponent 1, no damping), guided below the wave speed, without "
           "snapshots; use moc or integral";
  }
  if (p.massless()) return "";  // 5a: any h, below or above the wave speed
  if (!p.prescribed() && p.tangential_speed != 0)
    return "analytic: a mass with a force or a held contact on a free path (skew, "
           "impactor.path = \"free\") has no exact reduction; use impactor.path = "
           "\"prescribed\" or moc";
  const double a = scene.string.wave_speed();
  if (!(std::abs(p.tangential_speed) < a)) {
    // Above the wave speed the string ahead of the load is at rest, and continuity pins the
    // attached mass to it: u0 = 0, so u0'' = 0 and F = P (the massless force's field). An
    // initial normal speed would have to vanish at once: an impulse the model has no law for.
    if (p.normal_speed == 0) return "";
    return "analytic: a rigid mass guided above the wave speed rides on string at rest (u0 = "
           "u(l, t) = 0: it is the moving force P, its inertia idle), so an initial normal "
           "speed v1 = " + detail::sci(p.normal_speed) + " would have to vanish at t = 0 (an "
           "impulse the attached contact has no law for); set impactor.normal_speed = 0";
  }
  if (!scene.output.snapshot_times.empty())
    return "analytic: the field u(x, t) of a moving mass (output.snapshot_times) is not computed "
           "by this reduction; drop the snapshot times, or use moc";
  const double beta = scene.beta() * std::sqrt((1 - p.tangential_speed / a) *
                                               (1 + p.tangential_speed / a));
  if (scene.string.support_stiffness > 0 && !(beta >= kMinCentralBeta && beta <= kMaxCentralBeta))
    return "analytic: the moving mass is the central impact with beta gamma = " +
           detail::sci(beta) + ", outside the inversion's checked range [" +
           detail::sci(kMinCentralBeta) + ", " + detail::sci(kMaxCentralBeta) + "]";
  return "";
}
}  // namespace

SolverTraits AnalyticDiscretisation::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary =
      "exact solutions: h = 0 at any angle, central impact on the Klein-Gordon string, and "
      "central impact on a fixed-fixed string without support (every contact); a compliant "
      "head in a central impact without support";
  t.description =
      "exact reductions (`validation/exact/analytic.hpp`): h = 0 at any angle (closed form + "
      "Boost.Odeint for l), central impact on the Klein–Gordon string (Laplace inversion on a "
      "contour folded onto the branch cuts, plus the trapped-mode residues), central impact in "
      "the middle of a fixed–fixed string without support (seed 001: the delay equation by the "
      "method of steps, every contact); the field u(x, t) from each (d'Alembert at the "
      "retarded time, the Green's function convolution of the force, the waves of the method "
      "of steps); a compliant head ([contact] law = \"hertz\") in a central impact on a string "
      "without support, infinite (p = 1, alpha = 0: the damped oscillator in closed form; "
      "else Boost.Odeint) or with fixed ends (the image sources' delay equation by the method "
      "of steps, every contact), at the middle of a fixed-fixed string or anywhere with "
      "impactor.path = \"prescribed\" (the head held at x0)";
  t.order_note =
      "exact (≈1e-12); a compliant head: the ODE / delay ODE integrated at tolerance 1e-13, "
      "its error estimate the difference from a 1e-10 run";
  t.compliant_contact = true;  // 4.: central, h = 0 (supports() refuses the rest)
  t.prescribed_path = true;    // 4. with the head held at x0 (v2 = 0); supports() says the rest
  t.moving_load = true;        // 5.: the infinite string (supports() says the rest)
  t.exact = true;  // --solver auto takes it wherever supports() says yes
  t.auto_rank = 0;
  t.finest_tol = 1e-12;  // its stated estimate (the Laplace contour, the closed forms)
  return t;
}

Support AnalyticDiscretisation::supports(const Scene& scene) const {
  if (scene.moving_load()) {
    std::string why = moving_load_refusal(scene);
    return why.empty() ? Support::yes() : Support::no(std::move(why));
  }
  if (scene.contact.compliant()) {
    std::string why = compliant_refusal(scene);
    return why.empty() ? Support::yes() : Support::no(std::move(why));
  }
  if (scene.impactor.prescribed() && !scene.path_fixed_by_symmetry())
    return Support::no("analytic: a prescribed path (impactor.path = \"prescribed\") has an "
                       "exact reduction here only with a compliant head ([contact] law = "
                       "\"hertz\") in a normal impact; a rigid point's is the free one's only "
                       "where symmetry fixes it");
  if (!scene.string.infinite()) {
    std::string why = bounded_refusal(scene);
    return why.empty() ? Support::yes() : Support::no(std::move(why));
  }
  if (scene.string.support_stiffness == 0) return Support::yes();
  if (scene.impactor.tangential_speed == 0) {
    // The contour inversion is checked over this range (τ*β → 1.8411837813 as β → 0, and
    // against `integral` up to 1e6); below 1e-15 it returns a wrong τ*, above 1e7 it fails.
    const double beta = scene.beta();
    if (!(beta >= kMinCentralBeta && beta <= kMaxCentralBeta))
      return Support::no("analytic: the central-impact inversion is exact for beta = h m/(2 rho "
                         "a) in [" + detail::sci(kMinCentralBeta) + ", " +
                         detail::sci(kMaxCentralBeta) + "], got " + detail::sci(beta));
    return Support::yes();
  }
  return Support::no(
      "analytic: no exact reduction for skew impact on a supported string (h > 0 and v2 ≠ 0); "
      "use moc");
}

DriverSettings AnalyticDiscretisation::settings(const Scene& scene, const SolverOptions&) const {
  DriverSettings s;
  DriverSettings::Exact e;
  e.error = kExactError;
  e.resolution = 0;  // nothing is discretised
  switch (reduction_of(scene)) {
    case Reduction::bounded:
      s.path = "bounded-method-of-steps";
      e.method = "exact";
      break;
    case Reduction::h0:
      s.path = "h0-closed-form";
      e.method = "exact";
      break;
    case Reduction::central:
      s.path = "central-laplace-contour";
      e.method = "laplace-contour";
      break;
    case Reduction::compliant_spring:
      s.path = "compliant-spring-closed-form";
      e.method = "exact";
      break;
    case Reduction::compliant_infinite:
      s.path = "compliant-infinite-odeint";
      e.method = "odeint-rkf78 (tolerance 1e-13; estimate: the difference from a 1e-10 run)";
      e.error = kCompliantFloor;  // the run reports its measured estimate (finish)
      break;
    case Reduction::moving_force:
      s.path = "moving-force-duhamel";
      e.method = "exact";
      break;
    case Reduction::moving_mass:
      s.path = "moving-mass-central-contour";
      e.method = "laplace-contour";
      break;
    case Reduction::moving_mass_ends:
      s.path = "moving-mass-ends-method-of-steps";
      e.method = "method-of-steps (image sources, Chebyshev panels; estimate: the floor, or 100x "
                 "the largest panel tail)";
      break;
    case Reduction::moving_oscillator:
      s.path = "moving-oscillator-h0-odeint";
      e.method = "odeint-dopri5 (tolerance 1e-14; estimate: the difference from a 1e-10 run)";
      e.error = kCompliantFloor;
      break;
    case Reduction::compliant_bounded:
      s.path = "compliant-images-method-of-steps";
      e.method =
          "method-of-steps odeint-rkf78 (tolerance 1e-13, Chebyshev force history; estimate: "
          "the difference from a 1e-10 run)";
      e.error = kCompliantFloor;
      break;
  }
  s.exact = std::move(e);
  return s;
}

WorkModel AnalyticDiscretisation::work_model(const Scene& scene) const {
  return AnalyticContext(scene).work_model();
}

AnalyticContext AnalyticDiscretisation::prepare(const Scene& scene, const SolverOptions& opt,
                                                DriverSettings&) const {
  // first_contact_only: only the compliant march uses it (the rigid bounded history is cheap).
  return AnalyticContext(scene, opt.first_contact_only && scene.contact.compliant());
}

}  // namespace stringimpact::validation
