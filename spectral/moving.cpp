// spectral/moving.cpp — moving loads below the wave speed (spectral.hpp, MOVING LOADS): on the
// infinite string the massless force as a closed-form sum over the periodic box's modes and the
// guided mass by the Lorentz boost to the load's rest frame, where it is a central impact that
// the periodic runner solves (with the weight P and a held contact); with fixed ends the
// massless force as a sum over the sine modes, each mode's Duhamel integral in closed form.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "core/contact.hpp"
#include "spectral/detail.hpp"
#include "spectral/spectral.hpp"

namespace stringimpact::spectral {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double kMaxForceModes = 1 << 22;  // the massless force's finest level (modes per half)

double lorentz_gamma(const Scene& s) {
  const double v = s.impactor.tangential_speed / s.string.wave_speed();
  return std::sqrt(1 - v * v);
}

// The massless force P on l = x0 + v t: u(l(t), t) = −(P/(ρL)) Σ_n ∫₀ᵗ sin(ω_n s) cos(k_n v s)/ω_n
// ds on the box L = 2.2 a t_max (no image reaches the load before t_max), each mode in closed
// form; the h = 0 part of the sum (ω → a|k|), Σ_{n≠0} = L t/(2a) − t²/2 (and L/(2a) − t for
// the velocity), exactly, so only the modes' difference from it is truncated.
struct ForceSum {
  double P, rho, a, h, v, L;
  int N;  // modes 0 < n ≤ N each side
  // u0 and u0' at t.
  void at(double t, double& u, double& ud) const {
    const double dk = 2 * pi / L;
    double su, sv;
    if (h > 0) {
      su = (1 - std::cos(h * t)) / (h * h);
      sv = std::sin(h * t) / h;
    } else {
      su = 0.5 * t * t;
      sv = t;
    }
    su += L * t / (2 * a) - 0.5 * t * t;
    sv += L / (2 * a) - t;
    double du = 0, dv = 0;
    for (int n = N; n >= 1; --n) {  // small terms first
      const double k = dk * n, kap = k * v, om = std::sqrt(a * a * k * k + h * h), c = a * k;
      // ±n together: I(ω, κ) + I(ω, −κ), I = ∫₀ᵗ sin(ωs) cos(κs)/ω ds; the same with ω → ak.
      const double p = om + kap, m = om - kap, p0 = c + kap, m0 = c - kap;
      const double I = (1 - std::cos(p * t)) / (om * p) + (1 - std::cos(m * t)) / (om * m);
      const double I0 = (1 - std::cos(p0 * t)) / (c * p0) + (1 - std::cos(m0 * t)) / (c * m0);
      du += I - I0;
      // The velocity's next term in h²/(ak), ω ≈ ak + h²/(2ak), summed in closed form below.
      const double V1 = std::cos(kap * t) * h * h *
                        (t * std::cos(c * t) / (c * c) - std::sin(c * t) / (c * c * c));
      dv += 2 * std::cos(kap * t) * (std::sin(om * t) / om - std::sin(c * t) / c) - V1;
    }
    // Σ_{n≥1} cos(nθ)/n² and sin(nθ)/n³ on [0, 2π] (Bernoulli polynomials), θ± = (a ± v) dk t
    // ≤ 2π for t ≤ L/(a + |v|).
    {
      const auto C2 = [](double th) { return pi * pi / 6 - pi * th / 2 + th * th / 4; };
      const auto S3 = [](double th) {
        return pi * pi * th / 6 - pi * th * th / 4 + th * th * th / 12;
      };
      const double tp = (a + std::abs(v)) * dk * t, tm = (a - std::abs(v)) * dk * t;
      sv += h * h * (t / (2 * a * a * dk * dk) * (C2(tp) + C2(tm)) -
                     (S3(tp) + S3(tm)) / (2 * a * a * a * dk * dk * dk));
    }
    const double s = -P / (rho * L);
    u = s * (su + du);
    ud = s * (sv + dv);
  }
};

// The largest |u0| over [0, t_max] (signed): samples on a coarser sum (N/16 modes a side, at
// least 256: they only locate the largest), then golden section around it on the answer's.
double force_max_deflection(const ForceSum& f, double t_max, int samples) {
  double best = 0, tb = 0;
  ForceSum c = f;
  c.N = std::min(f.N, std::max(256, f.N / 16));
  for (int i = 1; i <= samples; ++i) {
    const double t = t_max * i / samples;
    double u, ud;
    c.at(t, u, ud);
    if (std::abs(u) > std::abs(best)) { best = u; tb = t; }
  }
  if (tb > 0) {
    double ud;
    f.at(tb, best, ud);
  }
  if (tb < t_max) {
    const double dt = t_max / samples;
    const double lo = std::max(0.0, tb - dt), hi = std::min(t_max, tb + dt);
    const double m = detail::golden_max(
        [&](double t) { double u, ud; f.at(t, u, ud); return std::abs(u); }, lo, hi);
    if (m > std::abs(best)) best = best < 0 ? -m : m;
  }
  return best;
}

Outcome massless_solve(const Scene& scene, const SolverOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const double rho = scene.string.density, a = scene.string.wave_speed();
  const double h = scene.string.support_frequency(), v = scene.impactor.tangential_speed;
  const double T = scene.run.t_max, P = scene.impactor.force;
  const double V = scene.speed_scale(), tu = scene.time_unit();
  ForceSum f{P, rho, a, h, v, 2.2 * a * T, 0};
  const double g = lorentz_gamma(scene);
  // Samples for the largest deflection: 16 a period of J0(hγ t), at least 64.
  const int samples = static_cast<int>(std::min(1e5, std::max(64.0, 16 * h * g * T / pi)));
  const double tol = opt.effective_tol();
  // The levels: N = 256, 512, … modes each side; the answer the finest (not extrapolated), its
  // estimate twice the change from the level before (order ≥ 2, oscillating in N: not divided).
  const bool fixed = opt.resolution.has_value();
  int N = fixed ? std::max(8, *opt.resolution / 2) : 256;
  double u = 0, ud = 0, pu = 0, pud = 0, est = 1, prev_est = 1;
  int levels = 0;
  long long work = 0;
  std::string stopped;
  for (; !fixed; N *= 2) {
    f.N = N;
    f.at(T, u, ud);
    work += N;
    if (levels > 0) {
      prev_est = est;
      // Twice the change: the remainder oscillates in N, and the finest level's error was
      // measured at 1.0× the change (h = 0.1, v/a = 0.2).
      est = 2 * std::max(std::abs(u - pu) / (V * tu), std::abs(ud - pud) / V);
    }
    pu = u;
    pud = ud;
    ++levels;
    if (levels >= 3 && std::max(est, prev_est / 4) <= tol) break;
    if (2.0 * N > kMaxForceModes) {
      stopped = "; stopped at the work limit (" + detail::g3(2.0 * N) + " modes)";
      break;
    }
  }
  if (fixed) {  // --resolution M: the answer at M/2 a side, its estimate against M/4
    f.N = N;
    levels = 2;
    work = N + N / 2;
    f.at(T, u, ud);
    double uc, udc;
    ForceSum c = f;
    c.N = std::max(4, f.N / 2);
    c.at(T, uc, udc);
    est = std::max(std::abs(u - uc) / (V * tu), std::abs(ud - udc) / V);
  } else {
    est = std::max(est, prev_est / 4);
  }
  Outcome o;
  o.solver = "spectral";
  PointState end;
  end.t = T;
  end.u0 = u;
  end.v = ud;
  end.l = scene.impactor.position + v * T;
  end.w = v;
  o.contact = summarize(scene, end, false);
  o.contact.max_force = P;
  o.contact.min_force = P;
  o.contact.max_deflection = force_max_deflection(f, T, samples);
  o.contact.steady_state_deflection = moving_load_steady_deflection(scene);
  o.accuracy.error_estimate = est;
  o.accuracy.method = std::string("fourier-mode-sum (twice the change from the level before; "
                                  "order 2 in M, not extrapolated)") + stopped;
  if (!fixed) {
    o.accuracy.requested_tol = tol;
    o.accuracy.tolerance_met = est <= tol;
  }
  o.diagnostics.balance_checked = false;  // the string's energy is not evaluated
  o.cost.path = "moving-force-mode-sum";
  o.cost.resolution = 2LL * f.N;
  o.cost.work = work * samples / std::max(1, levels);
  o.cost.levels = levels;
  if (opt.record_trace) {
    const int nt = std::min(samples, 4096);
    for (int i = 0; i <= nt; ++i) {
      const double t = T * i / nt;
      double ui, vi;
      f.at(t, ui, vi);
      o.trace.push(t, ui, vi, scene.impactor.position + v * t, v, P, 0, 0);
    }
    TraceLevel tl;
    tl.resolution = 2LL * f.N;
    tl.description = "the finest level, sampled (the string's energy is not evaluated: 0)";
    o.trace_level = tl;
  }
  if (!std::isfinite(u) || !std::isfinite(ud) || !std::isfinite(est))
    throw SolverError("spectral: the moving force's sum is not finite");
  o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

// The massless force P on a string with two fixed ends [x_L, x_L + L] (a semi-infinite string:
// a virtual far end no reflection from which reaches the load before the run stops). Frýba's
// modes: u = Σ q_n sin(k_n (x − x_L)), k_n = nπ/L, ω_n² = a²k_n² + h²,
//   q_n'' + ω_n² q_n = c sin(k_n ξ(t)),  c = −2P/(ρL),  ξ(t) = ξ0 + v t = l(t) − x_L,
// solved exactly (Duhamel): q_n = c [S/(ω² − Ω²) + (sin(ωt − θ)/(ω + Ω) − sin(ωt + θ)/(ω − Ω))/(2ω)],
// S = sin(kξ), θ = kξ0, Ω = kv (|Ω| < ω: no resonance below the wave speed). At the load
// u0 = Σ q_n S, u0' = Σ (q_n' S + q_n Ω cos kξ). Summed in closed form: the quasi-static
// part −P G(ξ, ξ) (the Green's function of ρ(a² − v²) and ρh² on the span), the free part at
// h = 0 (ω → ak: Σ cos(nφ)/n², sin(nφ)/n, Bernoulli polynomials) and its first term in
// h²t/(2ak) (Σ sin(nφ)/n³ for u0, two Σ cos(nφ)/n² for u0'). Only the remainder is summed over the
// modes: O(n⁻⁴) in u0, O(n⁻³) in u0' once ak ≫ h and h²t/(2ak) ≪ 1 (least_modes), with
// factors oscillating in n (the phases of the fronts and their echoes at the load).
struct EndsForceSum {
  double P, rho, a, h, v, L, xi0;
  struct Value {
    double u = 0, ud = 0, closed = 0, closed_d = 0;  // closed: the closed parts' sizes
  };
  static double reduce(double y, double L) {  // φ = π y / L in [0, 2π)
    double r = std::fmod(y, 2 * L);
    if (r < 0) r += 2 * L;
    if (r >= 2 * L) r = 0;
    return pi * r / L;
  }
  double C2(double y) const {
    const double f = reduce(y, L);
    return pi * pi / 6 - pi * f / 2 + f * f / 4;
  }
  double S1(double y) const {
    const double f = reduce(y, L);
    return f == 0 ? 0.0 : (pi - f) / 2;
  }
  double S3(double y) const {
    const double f = reduce(y, L);
    return pi * pi * f / 6 - pi * f * f / 4 + f * f * f / 12;
  }
  // The Green's function G(ξ, ξ) of −ρ(a² − v²) u'' + ρh² u = δ(x − ξ), u(0) = u(L) = 0, and
  // its derivative in ξ (along the diagonal).
  void green(double xi, double& G, double& dG) const {
    const double T = rho * (a - v) * (a + v);
    const double kap = h / std::sqrt((a - v) * (a + v));
    if (kap * L < 1e-6) {
      G = xi * (L - xi) / (T * L);
      dG = (L - 2 * xi) / (T * L);
      return;
    }
    const double e1 = std::exp(-2 * kap * xi), e2 = std::exp(-2 * kap * (L - xi));
    const double den = 2 * (1 - std::exp(-2 * kap * L)) * T * kap;
    G = (1 - e1) * (1 - e2) / den;
    dG = 2 * kap * (e1 * (1 - e2) - (1 - e1) * e2) / den;
  }
  Value at(double t, int N) const {
    Value r;
    const double c = -2 * P / (rho * L), Lp = L / pi;
    const double xi = std::clamp(xi0 + v * t, 0.0, L);
    const double A1 = a * t - xi0, A2 = a * t + xi0;
    double G, dG;
    green(xi, G, dG);
    const double us = -P * G, uds = -P * v * dG;
    const double ap = a + v, am = a - v;
    const double cu0 = c / (4 * a) * Lp * Lp *
                       ((C2(xi - A1) - C2(xi + A1)) / ap - (C2(xi - A2) - C2(xi + A2)) / am);
    const double cu1 = c * h * h * t / (8 * a * a) * Lp * Lp * Lp *
                       ((S3(xi + A1) + S3(xi - A1)) / ap - (S3(xi + A2) + S3(xi - A2)) / am);
    const double cv0 = c * Lp / 4 *
                       (((1 + v / a) * S1(xi + A1) + (1 - v / a) * S1(xi - A1)) / ap -
                        ((1 + v / a) * S1(xi + A2) + (1 - v / a) * S1(xi - A2)) / am);
    const double cv1 = -c * h * h * t / (8 * a) * Lp * Lp *
                       ((C2(xi - A1) - C2(xi + A1)) / ap - (C2(xi - A2) - C2(xi + A2)) / am);
    // u0' also carries Ω cos(kξ) q_n's first term: c v h² t/(4a²k²) cos kξ (cos kA1/(a+v) − …).
    const double cv2 = c * v * h * h * t / (8 * a * a) * Lp * Lp *
                       ((C2(xi - A1) + C2(xi + A1)) / ap - (C2(xi - A2) + C2(xi + A2)) / am);
    r.closed = std::abs(us) + std::abs(cu0) + std::abs(cu1);
    r.closed_d = std::abs(uds) + std::abs(cv0) + std::abs(cv1) + std::abs(cv2);
    double du = 0, dv = 0;
    if (h > 0) {
      for (int n = N; n >= 1; --n) {  // small terms first
        const double k = pi * n / L, w0 = a * k, w = std::sqrt(w0 * w0 + h * h);
        const double Om = k * v, S = std::sin(k * xi), C = std::cos(k * xi);
        const double sm0 = std::sin(k * A1), cm0 = std::cos(k * A1);
        const double sp0 = std::sin(k * A2), cp0 = std::cos(k * A2);
        const double d = h * h * t / (w + w0), sd = std::sin(d), cd1 = -2 * std::sin(d / 2) * std::sin(d / 2);
        const double sm = sm0 + (sm0 * cd1 + cm0 * sd), cm = cm0 + (cm0 * cd1 - sm0 * sd);
        const double sp = sp0 + (sp0 * cd1 + cp0 * sd), cp = cp0 + (cp0 * cd1 - sp0 * sd);
        const double e = h * h * t / (2 * w0);  // the first term's δ
        // u0: Uf − Uf0 − U1 (each ∝ c S/2).
        const double qf = (sm / (w + Om) - sp / (w - Om)) / w;
        const double qf0 = (sm0 / (w0 + Om) - sp0 / (w0 - Om)) / w0;
        const double q1 = e * (cm0 / (w0 + Om) - cp0 / (w0 - Om)) / w0;
        const double ru = 0.5 * c * S * (qf - qf0 - q1);
        // u0': ½ S (cm/(ω+Ω) − cp/(ω−Ω)) + (Ω C/2) qf, less its h = 0 value and first term.
        const double pf = cm / (w + Om) - cp / (w - Om), pf0 = cm0 / (w0 + Om) - cp0 / (w0 - Om);
        const double p1 = -e * (sm0 / (w0 + Om) - sp0 / (w0 - Om));
        const double rv = c * (0.5 * S * (pf - pf0 - p1) + 0.5 * Om * C * (qf - qf0 - q1));
        du += ru;
        dv += rv;
      }
    }
    r.u = us + cu0 + cu1 + du;
    r.ud = uds + cv0 + cv1 + cv2 + dv;
    return r;
  }
  // The first level: ak ≥ 4h and h²t/(2ak) ≤ 1/2 at n = N, at least 64 modes.
  int least_modes(double t) const {
    if (!(h > 0)) return 1;
    const double k = std::max(4 * h / a, h * h * t / a);
    return std::max(64, static_cast<int>(std::ceil(k * L / pi)));
  }
};

// The time the load reaches a fixed end (∞ if none is ahead of it).
double end_time(const Scene& scene) {
  const double v = scene.impactor.tangential_speed, x0 = scene.impactor.position;
  if (v > 0 && scene.string.right_end) return (*scene.string.right_end - x0) / v;
  if (v < 0 && scene.string.left_end) return (x0 - *scene.string.left_end) / -v;
  return std::numeric_limits<double>::infinity();
}

// The massless force's run with ends: where it stops, the span (a missing end made virtual),
// the first level and the samples of the largest deflection.
struct EndsSetup {
  EndsForceSum f;
  double T = 0, xl = 0, xr = 0;
  bool left_span = false;
  int N0 = 64, samples = 256;
};
EndsSetup ends_setup(const Scene& scene) {
  const double rho = scene.string.density, a = scene.string.wave_speed();
  const double h = scene.string.support_frequency(), v = scene.impactor.tangential_speed;
  const double P = scene.impactor.force, x0 = scene.impactor.position;
  EndsSetup e;
  const double t_end = end_time(scene);
  e.left_span = t_end <= scene.run.t_max;
  e.T = e.left_span ? t_end : scene.run.t_max;
  // The span; a missing end is put where nothing reflected from it reaches the load by T:
  // the earliest such echo needs 2|x_F − x0| = (a + |v|) t.
  const double reach = 0.55 * (a + std::abs(v)) * e.T + 1e-3 * a * scene.time_unit();
  e.xl = scene.string.left_end ? *scene.string.left_end : x0 - reach;
  e.xr = scene.string.right_end ? *scene.string.right_end : x0 + reach;
  e.f = EndsForceSum{P, rho, a, h, v, e.xr - e.xl, x0 - e.xl};
  e.N0 = e.f.least_modes(e.T);
  // Samples for the largest deflection: 16 a period of J0(hγt), 8 a crossing of the span by
  // the fronts, at least 256 (at most 4096).
  const double g = lorentz_gamma(scene);
  e.samples = static_cast<int>(std::min(
      4096.0, std::max({256.0, 16 * h * g * e.T / pi, 8 * (a + std::abs(v)) * e.T / (e.xr - e.xl)})));
  return e;
}

// The mode terms a --tol run needs at least (three levels from N0, the samples at N0, the
// golden section at 4 N0), and the limit (≈ 100 ns a term).
constexpr double kMaxEndsWork = 2e8;
double ends_work(const EndsSetup& e) { return (7.0 + e.samples + 640.0) * e.N0; }

Outcome massless_ends_solve(const Scene& scene, const SolverOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const double h = scene.string.support_frequency(), v = scene.impactor.tangential_speed;
  const double P = scene.impactor.force, x0 = scene.impactor.position;
  const double V = scene.speed_scale(), tu = scene.time_unit();
  const EndsSetup e = ends_setup(scene);
  const EndsForceSum& f = e.f;
  const double T = e.T;
  const bool left_span = e.left_span;
  const int samples = e.samples;
  const double tol = opt.effective_tol();
  const bool fixed = opt.resolution.has_value();
  // Levels N0, 2N0, … (N0 past the remainder's asymptotic range); the estimate the change
  // from the level before, or a quarter of the one before that (the remainder's tail falls at
  // least like N^−2 and oscillates in N: not divided, not extrapolated), with a rounding floor
  // of 64 ε times the closed parts' sizes, in the driver's scales (u0 per V tu, u0' per V).
  // --resolution N: the levels N/4, N/2, N. The answer: the finest level.
  const auto change = [&](const EndsForceSum::Value& x, const EndsForceSum::Value& y) {
    return std::max(std::abs(x.u - y.u) / (V * tu), std::abs(x.ud - y.ud) / V);
  };
  const int N0 = fixed ? std::max(1, *opt.resolution / 4) : e.N0;
  if (fixed && *opt.resolution > kMaxForceModes)
    throw SolverError("spectral: --resolution " + std::to_string(*opt.resolution) +
                      " is above the moving force's limit of " + detail::g3(kMaxForceModes) +
                      " sine modes");
  int N = N0;
  EndsForceSum::Value r, pr;
  double est = 0, d = 0, pd = 0;
  int levels = 0;
  long long work = 0;
  std::string stopped;
  for (;; N *= 2) {
    pr = r;
    r = f.at(T, N);
    work += N;
    ++levels;
    if (levels >= 2) {
      pd = d;
      d = change(r, pr);
    }
    const double eps = 64 * std::numeric_limits<double>::epsilon();
    est = std::max({d, pd / 4, eps * (r.closed / (V * tu) + r.closed_d / V)});
    if (!(h > 0)) break;  // h = 0: the closed parts are the whole sum
    if (fixed ? levels == 3 : levels >= 3 && est <= tol) break;
    if (!fixed && 2.0 * N > kMaxForceModes) {
      stopped = "; stopped at the work limit (" + detail::g3(2.0 * N) + " modes)";
      break;
    }
  }
  // The largest |u0| (signed): the samples located at the first level, golden section around
  // the largest at the answer's N.
  double best = 0, tb = 0;
  const int Ns = std::min(N, N0);
  for (int i = 1; i <= samples; ++i) {
    const double t = T * i / samples, u = f.at(t, Ns).u;
    if (std::abs(u) > std::abs(best)) { best = u; tb = t; }
  }
  if (best != 0) {
    const double dt = T / samples;
    const double lo = std::max(0.0, tb - dt), hi = std::min(T, tb + dt);
    best = f.at(tb, N).u;
    const double m = detail::golden_max([&](double t) { return std::abs(f.at(t, N).u); }, lo, hi);
    if (m > std::abs(best)) best = best < 0 ? -m : m;
  }
  work += static_cast<long long>(samples) * Ns + 161LL * N;
  Outcome o;
  o.solver = "spectral";
  PointState end;
  end.t = T;
  end.u0 = left_span ? 0.0 : r.u;  // u = 0 at the end
  end.v = r.ud;
  end.l = x0 + v * T;
  end.w = v;
  o.contact = summarize(scene, end, left_span);
  if (left_span) o.contact.end_reason = "left_span";
  o.contact.max_force = P;
  o.contact.min_force = P;
  o.contact.max_deflection = best;
  o.contact.steady_state_deflection = std::nullopt;  // with ends the steady state is another
  o.accuracy.error_estimate = est;
  o.accuracy.method = std::string("sine-mode-sum (closed-form Duhamel per mode; quasi-static, "
                                  "h = 0 and first h^2 terms summed exactly; the level before, "
                                  "not extrapolated; the remainder O(n^-4) in u0, O(n^-3) in "
                                  "u0')") +
                      stopped;
  if (!fixed) {
    o.accuracy.requested_tol = tol;
    o.accuracy.tolerance_met = est <= tol;
  }
  o.diagnostics.balance_checked = false;  // the string's energy is not evaluated
  o.cost.path = "moving-force-sine-modes";
  o.cost.resolution = N;
  o.cost.work = work;
  o.cost.levels = levels;
  if (opt.record_trace) {
    const int nt = std::min(samples, 4096);
    for (int i = 0; i <= nt; ++i) {
      const double t = T * i / nt;
      const EndsForceSum::Value ri = f.at(t, N);
      // At t = 0 the series gives 0; the load point starts at u0' = −P/(2ρa) (its right limit).
      const double ud = i == 0 ? -P / (2 * scene.string.density * scene.string.wave_speed()) : ri.ud;
      o.trace.push(t, i == nt && left_span ? 0.0 : ri.u, ud, x0 + v * t, v, P, 0, 0);
    }
    o.cost.work += static_cast<long long>(nt + 1) * N;
    TraceLevel tl;
    tl.resolution = N;
    tl.description = "the answer's modes, sampled (the string's energy is not evaluated: 0)";
    o.trace_level = tl;
  }
  if (!std::isfinite(r.u) || !std::isfinite(r.ud) || !std::isfinite(est))
    throw SolverError("spectral: the moving force's sine sum is not finite");
  o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

}  // namespace

// The load's rest frame (x' = (x − x0 − v t)/γ, t' = γ (t − v (x − x0)/a²)) with γ = √(1 − v²/a²):
// the Klein–Gordon operator is invariant, the load stands at x' = 0 (the light cone of its
// start too), its proper time is t' = γ t, and δ(x − l(t)) = δ(x')/γ, so the string carries
// F' = F/γ there; m d²u0/dt² = F − P is m γ d²u0/dt'² = F' − P/γ: a central impact of the mass
// γm with the weight P/γ at the speed V0/γ over γ t_max.
Scene boosted_scene(const Scene& scene) {
  const double g = lorentz_gamma(scene);
  Scene b = scene;
  b.impactor.tangential_speed = 0;
  b.impactor.mass *= g;
  b.impactor.normal_speed /= g;
  b.impactor.force /= g;
  b.contact.stiffness /= g;  // F' = F/γ = (K/γ) δ (the held linear spring; 0 when rigid)
  b.run.t_max *= g;
  b.output.snapshot_times.clear();
  return b;
}

// The massless force's sine sum (a force P > 0; its modes and mode terms within the limits),
// for every string moving_support sends to it.
static Support sine_sum_support(const Scene& scene) {
  if (!(scene.impactor.force > 0))
    return Support::no("spectral: a massless point needs a force P > 0");
  const EndsSetup e = ends_setup(scene);
  if (4.0 * e.N0 > kMaxForceModes || ends_work(e) > kMaxEndsWork)
    return Support::no("spectral: the moving force's sine sum needs at least " +
                       detail::g3(4.0 * e.N0) + " modes over the span " +
                       detail::g3(e.xr - e.xl) + " (ak >= 4h and h^2 t/(2ak) <= 1/2 from the "
                       "first level on), over the limit (" + detail::g3(kMaxForceModes) +
                       " modes, " + detail::g3(kMaxEndsWork) + " mode terms); a shorter "
                       "t_max or a softer support fits");
  return Support::yes();
}

Support moving_support(const Scene& scene, const SpectralDiscretisation& d) {
  const double a = scene.string.wave_speed(), v = scene.impactor.tangential_speed;
  if (!scene.string.infinite()) {
    const StringParams& st = scene.string;
    const double x0 = scene.impactor.position;
    if (scene.impactor.mass > 0 || scene.contact.compliant())
      return Support::no(
          "spectral: on a string with a fixed end a moving load is solved only as the massless "
          "force (impactor.mass = 0, rigid contact law, |v| < a: its sine modes in closed form); "
          "a guided mass (weighted, held or lifting off) and the moving oscillator are not "
          "solved there yet (their point is not coupled to the sine modes); use moc");
    if ((st.left_end && !(*st.left_end < x0)) || (st.right_end && !(x0 < *st.right_end)))
      return Support::no("spectral: the moving force must start strictly inside the span "
                         "(left_end < position < right_end)");
    if (v != 0 && !scene.impactor.prescribed())
      return Support::no("spectral: a moving force needs impactor.path = \"prescribed\"");
    if (!(std::abs(v) < a))
      return Support::no("spectral: a moving force at or above the wave speed (|tangential_speed| "
                         ">= a) on a string with a fixed end is not solved (the sine modes "
                         "resonate at |v| = a); use moc");
    return sine_sum_support(scene);
  }
  if (scene.contact.compliant()) {
    const ContactParams& c = scene.contact;
    if (!c.hold || c.exponent != 1 || c.damping != 0)
      return Support::no("spectral: a moving load with a compliant head is solved only as the "
                         "held linear spring (contact.hold, exponent 1, damping 0: the moving "
                         "oscillator); a head that may lift off is not solved yet; use integral");
    if (!(scene.impactor.normal_speed > 0))
      return Support::no("spectral: the moving oscillator set down at rest (normal_speed 0) is "
                         "not solved (the head's time scale is taken from V0); use integral");
  }
  if (v != 0 && !scene.impactor.prescribed())
    return Support::no("spectral: a moving-load key on a free skew path (tangential_speed != 0 "
                       "without impactor.path = \"prescribed\") is not solved; use moc");
  if (!(std::abs(v) < a))
    return Support::no("spectral: a moving load at or above the wave speed (|tangential_speed| "
                       ">= a) is not solved (only |v| < a, by the load's rest frame); use moc");
  if (!(scene.impactor.mass > 0)) {
    return sine_sum_support(scene);
  }
  if (!(scene.impactor.normal_speed > 0) && !(scene.impactor.force > 0))
    return Support::no("spectral: normal_speed must be positive (or a force P > 0 set down)");
  if (v == 0) return Support::yes();
  return d.supports(boosted_scene(scene));
}

Outcome SpectralSolver::solve(const Scene& scene, const SolverOptions& opt) const {
  if (!scene.moving_load()) return Driven<SpectralDiscretisation>::solve(scene, opt);
  if (const Support s = supports(scene); !s) throw SolverError(s.reason);
  if (!(scene.impactor.mass > 0))
    return scene.string.infinite() ? massless_solve(scene, opt) : massless_ends_solve(scene, opt);
  const double v = scene.impactor.tangential_speed;
  if (v == 0) return Driven<SpectralDiscretisation>::solve(scene, opt);
  const auto start = std::chrono::steady_clock::now();
  const double g = lorentz_gamma(scene), x0 = scene.impactor.position;
  Outcome o = Driven<SpectralDiscretisation>::solve(boosted_scene(scene), opt);
  PointState end;
  end.t = o.contact.duration / g;
  end.u0 = o.contact.deflection;
  end.v = o.contact.normal_velocity * g;
  end.l = x0 + v * end.t;
  end.w = v;
  const ContactSummary b = o.contact;
  o.contact = summarize(scene, end, b.ended);
  o.contact.end_reason = b.end_reason.empty() ? o.contact.end_reason : b.end_reason;
  if (b.max_force) o.contact.max_force = *b.max_force * g;
  if (b.min_force) o.contact.min_force = *b.min_force * g;
  o.contact.max_deflection = b.max_deflection;
  o.contact.max_compression = b.max_compression;  // δ: the same event in either frame
  o.contact.energy_lost = b.energy_lost;          // 0: the held spring has no damping
  o.contact.steady_state_deflection = moving_load_steady_deflection(scene);
  for (ContactRecord& c : o.contacts) {
    c.start /= g;
    c.end /= g;
    c.normal_velocity *= g;
    c.tangential_velocity = v;
  }
  if (!o.contacts.empty()) {
    o.contacts.front().restitution = o.contact.restitution;
    o.contacts.front().end = o.contact.duration;
  }
  Trace& tr = o.trace;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    tr.t[i] /= g;
    tr.u0_dot[i] *= g;
    tr.l[i] = x0 + v * tr.t[i];
    tr.l_dot[i] = v;
    tr.contact_force[i] *= g;
  }
  o.snapshots.clear();
  o.diagnostics = {};
  o.diagnostics.balance_checked = false;  // P and the guide do work the boosted run does not count
  o.cost.path += " (in the load's rest frame: Lorentz boost at v, gamma = " + detail::g3(g) + ")";
  o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

}  // namespace stringimpact::spectral
