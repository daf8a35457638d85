// validation/exact/analytic.cpp — exact references (physics.md, "Exact results" 2 and 3; 1 is
// h0.cpp) and the `analytic` discretisation built on them.
#include "validation/exact/analytic.hpp"

#include "core/numerics/budget.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <boost/math/quadrature/exp_sinh.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <boost/math/tools/roots.hpp>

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
  // Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n from the Chebyshev guesses).
  void legendre_nodes() {
    for (int i = 0; i < nodes; ++i) {
      double x = std::cos(pi * (i + 0.75) / (nodes + 0.5)), dp = 0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1, p1 = x;
        for (int k = 2; k <= nodes; ++k) {
          const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = nodes * (x * p1 - p0) / (x * x - 1);
        const double dx = p1 / dp;
        x -= dx;
        if (std::abs(dx) < 1e-16) break;
      }
      gl_x_[i] = x;
      gl_w_[i] = 2 / ((1 - x * x) * dp * dp);
    }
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
    std::vector<Snapshot> snaps = bounded_field(scene, g, hist, obs.field_times(), obs.field_points());
    for (const Snapshot& sn : snaps) out.work += static_cast<long long>(sn.x.size());
    obs.fields(std::move(snaps));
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
    std::vector<Snapshot> snaps = h0_field(scene, g, obs.field_times(), obs.field_points());
    for (const Snapshot& sn : snaps) out.work += static_cast<long long>(sn.x.size());
    obs.fields(std::move(snaps));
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
    std::vector<Snapshot> snaps;
    for (double t : times) {
      Snapshot sn;
      sn.t = t;
      sn.x = snapshot_x(scene, g.a, t, obs.field_points());
      for (double x : sn.x)
        sn.u.push_back(g.mu * g.v1 *
                       field.w(t / g.mu, std::abs(x - scene.impactor.position) / (g.a * g.mu)));
      out.work += static_cast<long long>(sn.x.size());
      snaps.push_back(std::move(sn));
    }
    obs.fields(std::move(snaps));
  }
  return out;
}

}  // namespace

AnalyticContext::AnalyticContext(const Scene& scene)
    : scene_(scene), red_(reduction_of(scene)) {}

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
  }
  // Exact: energy and wave momentum are conserved by construction (nothing is discretised),
  // so the drifts are 0.
  r.diagnostics.energy_drift = 0;
  r.diagnostics.wave_momentum_drift = 0;
  return r;
}

void AnalyticContext::finish(const LevelSummary*, Outcome& o) const {
  if (red_ != Reduction::bounded) return;
  o.contacts = contacts_;      // contacts[0] is the first contact itself, bit for bit
  o.contacts_complete = true;  // t_max reached, or no further contact possible
}

SolverTraits AnalyticDiscretisation::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary =
      "exact solutions: h = 0 at any angle, central impact on the Klein-Gordon string, and "
      "central impact on a fixed-fixed string without support (every contact)";
  t.description =
      "exact reductions (`validation/exact/analytic.hpp`): h = 0 at any angle (closed form + "
      "Boost.Odeint for l), central impact on the Klein–Gordon string (Laplace inversion on a "
      "contour folded onto the branch cuts, plus the trapped-mode residues), central impact in "
      "the middle of a fixed–fixed string without support (seed 001: the delay equation by the "
      "method of steps, every contact); the field u(x, t) from each (d'Alembert at the "
      "retarded time, the Green's function convolution of the force, the waves of the method "
      "of steps)";
  t.order_note = "exact (≈1e-12)";
  t.exact = true;  // --solver auto takes it wherever supports() says yes
  t.auto_rank = 0;
  t.finest_tol = 1e-12;  // its stated estimate (the Laplace contour, the closed forms)
  return t;
}

Support AnalyticDiscretisation::supports(const Scene& scene) const {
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
  }
  s.exact = std::move(e);
  return s;
}

WorkModel AnalyticDiscretisation::work_model(const Scene& scene) const {
  return AnalyticContext(scene).work_model();
}

AnalyticContext AnalyticDiscretisation::prepare(const Scene& scene, const SolverOptions&,
                                                DriverSettings&) const {
  return AnalyticContext(scene);
}

}  // namespace stringimpact::validation
