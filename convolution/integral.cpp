// convolution/integral.cpp — system (8) as a second-kind Volterra system; see integral.hpp.
#include "convolution/integral.hpp"

#include "core/numerics/budget.hpp"
#include "core/numerics/fftw_mutex.hpp"

#include "core/numerics/levels.hpp"
#include "core/numerics/roots.hpp"

#include <fftw3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>
#include <string>


#include "core/numerics/richardson.hpp"
#include "validation/exact/h0.hpp"
#include "convolution/mass_ends.hpp"

namespace stringimpact::convolution {
namespace {

constexpr int kInterp = 8;  // points of the history interpolation (degree 7)
// The stiffest support resolved (β = 1e6: 3.8 s at --tol 1e-6, τ* and K within 1e-11 of
// `analytic`); beyond it the first level alone exceeds the work limit.
constexpr double kMaxBeta = 1e6;
// The largest estimate a --tol answer that missed its tolerance is given with (solve).
constexpr double kMaxStoppedEstimate = 1e-3;
// θ·N at which integral's step-halving differences fall below 2e-2 on a nearly grazing start
// (θ = arccos(|v2|/a), N steps per μ; probe_required_levels).
constexpr double kGrazingResolution = 3.0;

struct Params {
  double rho, a, a2, h, m, mu, v1, v2, V0, x0, t_max;
  // A moving load (Scene::moving_load; MOVING LOADS in integral.hpp): the force P on the point,
  // a held (bilateral) contact, γ = √(1 − v2²/a²) (the kernel under a load at constant v2 is
  // J0(hγ(t − s))).
  double P = 0, gamma = 1;
  bool moving = false, hold = false;
};
Params params(const Scene& sc) {
  Params p{};
  p.rho = sc.string.density;
  p.a = sc.string.wave_speed();
  p.a2 = p.a * p.a;
  p.h = sc.string.support_frequency();
  p.m = sc.impactor.mass;
  p.mu = sc.mass_ratio_time();
  p.v1 = sc.impactor.normal_speed;
  p.v2 = sc.impactor.tangential_speed;
  p.V0 = sc.impactor.speed();
  p.x0 = sc.impactor.position;
  p.t_max = sc.run.t_max;
  if (sc.moving_load()) {
    p.moving = true;
    p.P = sc.impactor.force;
    p.hold = sc.contact.hold;
    const double r = p.v2 / p.a;
    p.gamma = std::sqrt((1 - r) * (1 + r));
  }
  return p;
}

// G(y) = J1(hy)/y, entire in y²; the series near 0 avoids 0/0.
inline double kernel_G(double h, double y) {
  const double z = h * y;
  if (z < 1e-3) {
    const double z2 = z * z;
    return 0.5 * h * (1 - z2 / 8 * (1 - z2 / 24));
  }
  return ::j1(z) / y;
}

// Lagrange weights on the uniform history grid: degree 7 around s.
struct Interp {
  int start = 0, n = 0;
  double wt[kInterp] = {};
  Interp(double s, double dt, int size) {
    n = std::min(kInterp, size);
    const double u = s / dt;
    const int i = static_cast<int>(std::floor(u));
    start = std::clamp(i - (n / 2 - 1), 0, std::max(0, size - n));
    const double x = u - start;
    // w_k = c_k Π_{j≠k} (x − j), c_k = 1/Π_{j≠k}(k − j): prefix and suffix products,
    // no division in the loop (this is evaluated ~10⁶ times per field reconstruction).
    double pre[kInterp + 1], suf[kInterp + 1];
    pre[0] = 1;
    for (int j = 0; j < n; ++j) pre[j + 1] = pre[j] * (x - j);
    suf[n] = 1;
    for (int j = n - 1; j >= 0; --j) suf[j] = suf[j + 1] * (x - j);
    const double* c = n == kInterp ? kBary8 : nullptr;
    for (int k = 0; k < n; ++k) {
      double ck;
      if (c) {
        ck = c[k];
      } else {
        ck = 1;
        for (int j = 0; j < n; ++j)
          if (j != k) ck /= (k - j);
      }
      wt[k] = ck * pre[k] * suf[k + 1];
    }
  }
  // c_k = (−1)^{7−k} / (k! (7−k)!)
  static constexpr double kBary8[kInterp] = {-1.0 / 5040, 1.0 / 720,  -1.0 / 240, 1.0 / 144,
                                             -1.0 / 144,  1.0 / 240,  -1.0 / 720, 1.0 / 5040};
  double operator()(const std::vector<double>& y) const {
    double s = 0;
    for (int k = 0; k < n; ++k) s += wt[k] * y[start + k];
    return s;
  }
};

PointState state_at(const IntegralRun& r, double t) {
  const Interp I(t, r.dt, static_cast<int>(r.f.size()));
  PointState p;
  p.t = t;
  p.u0 = I(r.u0);
  p.v = I(r.v);
  p.l = I(r.l);
  p.w = I(r.w);
  return p;
}

// Zero of the interpolated nodal force y (r.f, or a moving load's F) between nodes k−1
// (y > 0) and k (y ≤ 0).
double force_zero(const IntegralRun& r, int k, const std::vector<double>& y) {
  const int size = static_cast<int>(y.size());
  auto F = [&](double s) { return Interp(s, r.dt, size)(y); };
  double lo = (k - 1) * r.dt, hi = k * r.dt;
  double flo = F(lo), fhi = F(hi);
  if (!(flo > 0) || fhi > 0) return lo + (hi - lo) * y[k - 1] / (y[k - 1] - y[k]);
  return falling_root(F, lo, hi, flo, fhi);
}

// Stop rule shared by the marching paths: a few nodes past the first force zero (for
// the interpolation), or past t_max. Returns true when the march may stop. A moving load
// watches its contact force F (`force`; r.f is u0'' = (F − P)/m there), and a held contact
// (`hold`) runs to t_max.
struct EndWatch {
  int end_idx = -1;
  const std::vector<double>* force = nullptr;
  bool hold = false;
  bool done(const IntegralRun& r, int n, double t_max) {
    const std::vector<double>& y = force ? *force : r.f;
    if (!hold && end_idx < 0 && n > 0 && y[n] <= 0 && y[n - 1] > 0) end_idx = n;
    if (end_idx >= 0) return n >= end_idx + kInterp / 2;
    return n * r.dt >= t_max + (kInterp / 2) * r.dt;
  }
};

void finish(IntegralRun& r, const EndWatch& ew, const Params& p) {
  if (ew.end_idx >= 0) {
    const double ts = force_zero(r, ew.end_idx, ew.force ? *ew.force : r.f);
    if (ts <= p.t_max) {
      r.ended = true;
      r.end = state_at(r, ts);
    }
  }
  if (!r.ended) r.end = state_at(r, p.t_max);
  r.end.l += p.x0;
  const PointState& e = r.end;
  if (!std::isfinite(e.t) || !std::isfinite(e.u0) || !std::isfinite(e.v) ||
      !std::isfinite(e.l) || !std::isfinite(e.w))
    throw SolverError("integral: non-finite state; the scene is outside the scheme's reach");
}

void check_work(long long work, long long max_work) {
  if (work > max_work)
    throw SolverError("integral: work limit reached (" + std::to_string(work) +
                      " kernel evaluations > " + std::to_string(max_work) +
                      "); loosen --tol, lower --resolution or t_max");
}

void push_node(IntegralRun& r, double f, double v, double u0, double l, double w) {
  r.f.push_back(f); r.v.push_back(v); r.u0.push_back(u0); r.l.push_back(l); r.w.push_back(w);
}

// ---- direct quadrature: l coupled, O(N²) kernel evaluations ----------------------------

// The step's l'_n for fixed history sums, as the root of
//   g(w) = w_{n−1} + (Δt/2)(l''_{n−1} + l''(w)) − w,  l''(w) = −μ f(w) (f(w) w/(a² − w²) − h Q2/a²),
// inside |w| < a. g → +∞ as w → −a and −∞ as w → a wherever f ≠ 0 (the factor 1/(a² − w²):
// the discrete form of the bound |l'| < a of eq. 2), so a root lies inside; it is bracketed
// by steps from the start growing ×2 towards the sign of g, then found by Illinois regula
// falsi (core/numerics/roots.hpp, root_towards). For a grazing point, where the fixed-point iteration
// diverges (seed 000's matrix at (v1, v2) = (2a, 0.999999a): "the point reached the wave
// speed").
double inner_root(const Params& p, double base, double den, double Q1, double Q2, double wp,
                  double ldd_prev, double dt, double w_start) {
  const auto g = [&](double w) {
    const double f = (base + p.h * (Q1 - w * Q2 / p.a2)) / den;
    const double l2 = -p.mu * f * (f * w / (p.a2 - w * w) - p.h / p.a2 * Q2);
    return wp + 0.5 * dt * (ldd_prev + l2) - w;
  };
  const double w_max = p.a * (1 - 1e-15);
  const double lo = std::clamp(w_start, -w_max, w_max), glo = g(lo);
  if (glo == 0) return lo;
  if (!std::isfinite(glo))
    throw SolverError("integral: the implicit step (f, l') has no finite value at its start");
  const double edge = glo > 0 ? w_max : -w_max;
  const auto root = root_towards(g, lo, glo, edge, 1e-9 * p.a + 1e-6 * std::abs(edge - lo));
  if (!root) throw SolverError("integral: the implicit step (f, l') has no root inside |l'| < a");
  return *root;
}

// The two history sums at the trial l_n (trapezoid; the j = n term vanishes).
void history_sums(const Params& p, IntegralRun& r, int n, double ln, double dt, double& Q1,
                  double& Q2) {
  Q1 = 0;
  Q2 = 0;
  if (p.h > 0) {
    for (int j = 0; j < n; ++j) {
      const double ds = (n - j) * dt, dl = ln - r.l[j];
      const double y2 = (ds - dl / p.a) * (ds + dl / p.a);  // no cancellation near l' = ±a
      if (!(y2 > 0)) throw SolverError("integral: the point reached the wave speed (|l'| ≥ a)");
      const double c = (j == 0 ? 0.5 : 1.0) * r.f[j] * kernel_G(p.h, std::sqrt(y2));
      Q1 += c * ds;
      Q2 += c * dl;
    }
    Q1 *= dt;
    Q2 *= dt;
    r.kernel_evals += n;
  }
}

// (f_n, l'_n) for this l_n: scalar fixed point (contraction ~ Δt), or where it does
// not contract (grazing: l'' has the factor 1/(a² − l'²)) the bracketed root (inner_root).
// Returns l'_n from the start wn.
double slide_rate(const Params& p, double base, double den, double Q1, double Q2, double wp,
                  double ldd_prev, double dt, double wn) {
  double last = std::numeric_limits<double>::infinity();
  bool inner_ok = false;
  const double w_start = wn;
  for (int it = 0; it < 200; ++it) {
    const double c2 = p.a2 - wn * wn;
    if (!(c2 > 0)) break;
    const double fn = (base + p.h * (Q1 - wn * Q2 / p.a2)) / den;
    const double lddn = -p.mu * fn * (fn * wn / c2 - p.h / p.a2 * Q2);
    const double wnew = wp + 0.5 * dt * (ldd_prev + lddn);
    const double change = std::abs(wnew - wn);
    wn = wnew;
    if (!std::isfinite(change)) break;
    if (change <= 1e-16 * p.V0 || (it > 0 && change >= last && change < 1e-12 * p.V0)) {
      inner_ok = true;
      break;
    }
    last = change;
  }
  if (!inner_ok || !(std::abs(wn) < p.a))
    wn = inner_root(p, base, den, Q1, Q2, wp, ldd_prev, dt, w_start);
  return wn;
}

// The implicit step in l_n of the direct and the compliant paths: from the predictor (kept
// inside the light cone: a grazing point's l'' is large), the history sums at the trial l_n,
// then `rates(Q1, Q2)` (the path's l'_n for them, and whatever it solves with it), then l_n by
// the trapezoid, until l_n is settled. Returns l_n.
template <class Rates>
double settle_slide(const Params& p, IntegralRun& r, int n, double dt, double ldd_prev,
                    Rates&& rates) {
  const double lp = r.l[n - 1], wp = r.w[n - 1];
  double ln = lp + std::clamp(dt * wp + 0.5 * dt * dt * ldd_prev, -(1 - 1e-13) * p.a * dt,
                              (1 - 1e-13) * p.a * dt);
  double last_dl = std::numeric_limits<double>::infinity();
  for (int outer = 0; outer < 50; ++outer) {
    double Q1, Q2;
    history_sums(p, r, n, ln, dt, Q1, Q2);
    const double wn = rates(Q1, Q2);
    const double lnew = lp + 0.5 * dt * (wp + wn);
    const double dl = std::abs(lnew - ln);
    ln = lnew;
    const double lscale = std::max(std::abs(ln), p.a * dt);
    // The sums were formed at the previous l_n; it differs from the new one by rounding.
    if (dl <= 2e-16 * lscale || (dl >= last_dl && dl < 1e-13 * lscale)) return ln;
    last_dl = dl;
  }
  throw SolverError("integral: the implicit step in l did not converge");
}

// One step of the direct quadrature, node n − 1 → n: the implicit step in l (settle_slide)
// with (f_n, l'_n) from slide_rate. Appends node n.
void direct_step(const Params& p, IntegralRun& r, std::vector<double>& ldd, int n, double dt,
                 double den, long long max_work) {
  const double fp = r.f[n - 1], vp = r.v[n - 1], wp = r.w[n - 1];
  const double base = -(vp + 0.5 * dt * fp) / p.mu;
  double wn = wp + dt * ldd[n - 1], fn = fp, lddn = ldd[n - 1];
  const double ln = settle_slide(p, r, n, dt, ldd[n - 1], [&](double Q1, double Q2) {
    wn = slide_rate(p, base, den, Q1, Q2, wp, ldd[n - 1], dt, wn);
    fn = (base + p.h * (Q1 - wn * Q2 / p.a2)) / den;
    lddn = -p.mu * fn * (fn * wn / (p.a2 - wn * wn) - p.h / p.a2 * Q2);
    return wn;
  });
  check_work(r.kernel_evals, max_work);
  const double vn = vp + 0.5 * dt * (fp + fn);
  push_node(r, fn, vn, r.u0[n - 1] + 0.5 * dt * (vp + vn), ln, wn);
  ldd.push_back(lddn);
}

// The direct quadrature's march: the 0+ state, then steps until the stop rule (EndWatch).
IntegralRun run_direct(const Scene& scene, double dt, long long max_work) {
  const Params p = params(scene);
  IntegralRun r;
  r.path = IntegralPath::DirectQuadrature;
  r.dt = dt;
  std::vector<double> ldd;  // l''
  const double f0 = p.v1 / p.mu;
  push_node(r, f0, -p.v1, 0.0, 0.0, p.v2);
  ldd.push_back(-p.mu * f0 * f0 * p.v2 / (p.a2 - p.v2 * p.v2));
  const double den = 1 + 0.5 * dt / p.mu;
  const long long max_nodes = 50'000'000;
  EndWatch ew;
  for (int n = 1;; ++n) {
    if (n >= max_nodes) throw SolverError("integral: too many time steps");
    const double tn = n * dt;  // direct computation avoids the drift of t += dt
    direct_step(p, r, ldd, n, dt, den, max_work);
    if (ew.done(r, n, p.t_max)) break;
    (void)tn;
  }
  finish(r, ew, p);
  return r;
}

// ---- the compliant head: F from the force law, the string under the point its own unknown --

struct HeadLaw {
  double K, p, alpha;
  // F for the compression and its rate (≥ 0).
  double force(double d, double dd) const {
    if (!(d > 0)) return 0;
    const double damp = 1 + alpha * dd;
    return damp > 0 ? K * std::pow(d, p) * damp : 0.0;
  }
};

// m f = F(A − B f, C − D f): the step's force. g(f) = m f − F(…) rises from g(0) ≤ 0 to
// g(f_hi) = m f_hi > 0 at the first f where F vanishes; bracketed Newton (bisection when a
// Newton step leaves the bracket).
double step_force(const HeadLaw& law, double m, double A, double B, double C, double D) {
  const double F0 = law.force(A, C);
  if (F0 <= 0) return 0;
  double hi = A / B;
  if (law.alpha > 0) hi = std::min(hi, (1 + law.alpha * C) / (law.alpha * D));
  double lo = 0;
  const auto g = [&](double f) { return m * f - law.force(A - B * f, C - D * f); };
  double f = std::min(F0 / m, 0.5 * (lo + hi));
  for (int it = 0; it < 200; ++it) {
    const double gf = g(f);
    if (gf == 0) return f;
    (gf < 0 ? lo : hi) = f;
    // g'(f) = m + K p δ^(p−1) B (1 + αδ′) + K δ^p α D (where F > 0)
    const double d = A - B * f, dd = C - D * f;
    double dg = m;
    if (d > 0 && 1 + law.alpha * dd > 0)
      dg += law.K * (law.p * std::pow(d, law.p - 1) * B * (1 + law.alpha * dd) +
                     std::pow(d, law.p) * law.alpha * D);
    double next = f - gf / dg;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - f) <= 1e-16 * std::max(std::abs(f), 1e-300) || hi - lo <= 4e-16 * hi) {
      f = next;
      break;
    }
    f = next;
  }
  return f;
}

// The compliant march (COMPLIANT HEAD in integral.hpp): the 0+ state, then steps until the
// first zero of F (or t_max); the end on the extrapolant of the nodes before it.
IntegralRun run_compliant(const Scene& scene, double dt, long long max_work) {
  const Params p = params(scene);
  const HeadLaw law{scene.contact.stiffness, scene.contact.exponent, scene.contact.damping};
  IntegralRun r;
  r.path = IntegralPath::Compliant;
  r.dt = dt;
  std::vector<double> ldd, W, Wd;  // l'', W = u(l, t), W'
  push_node(r, 0.0, -p.v1, 0.0, 0.0, p.v2);
  ldd.push_back(0.0);
  W.push_back(0.0);
  Wd.push_back(0.0);
  r.delta.push_back(0.0);
  r.delta_dot.push_back(p.v1);
  r.lost.push_back(0.0);
  const double B = 0.5 * dt * p.mu + 0.25 * dt * dt, D = p.mu + 0.5 * dt;
  const long long max_nodes = 50'000'000;
  int end_idx = -1;  // the first node with F = 0
  for (int n = 1;; ++n) {
    if (n >= max_nodes) throw SolverError("integral: too many time steps");
    const double fp = r.f[n - 1], vp = r.v[n - 1], u0p = r.u0[n - 1], wp = r.w[n - 1];
    double wn = wp + dt * ldd[n - 1], fn = fp, lddn = ldd[n - 1], Sn = 0;
    // (f_n, l'_n) for this l_n: the fixed point in l'_n around the force law.
    const double ln = settle_slide(p, r, n, dt, ldd[n - 1], [&](double Q1, double Q2) {
      double last = std::numeric_limits<double>::infinity();
      bool inner_ok = false;
      for (int it = 0; it < 200; ++it) {
        Sn = p.mu * p.h * (Q1 - wn * Q2 / p.a2);
        const double A = W[n - 1] + 0.5 * dt * (Wd[n - 1] + Sn) - u0p - dt * vp - 0.25 * dt * dt * fp;
        const double C = Sn - vp - 0.5 * dt * fp;
        fn = step_force(law, p.m, A, B, C, D);
        const double c2 = p.a2 - wn * wn;
        if (!(c2 > 0)) break;
        lddn = -p.mu * fn * (fn * wn / c2 - p.h / p.a2 * Q2);
        const double wnew = wp + 0.5 * dt * (ldd[n - 1] + lddn);
        const double change = std::abs(wnew - wn);
        wn = wnew;
        if (!std::isfinite(change)) break;
        if (change <= 1e-16 * p.V0 || (it > 0 && change >= last && change < 1e-12 * p.V0)) {
          inner_ok = true;
          break;
        }
        last = change;
      }
      if (!inner_ok || !(std::abs(wn) < p.a))
        throw SolverError("integral: the compliant step in l' did not converge (a grazing "
                          "head: |l'| near the wave speed)");
      return wn;
    });
    if (p.h == 0) ++r.kernel_evals;  // no kernel: the work is the steps
    check_work(r.kernel_evals, max_work);
    const double vn = vp + 0.5 * dt * (fp + fn);
    const double u0n = u0p + 0.5 * dt * (vp + vn);
    const double Wdn = -p.mu * fn + Sn;
    const double Wn = W[n - 1] + 0.5 * dt * (Wd[n - 1] + Wdn);
    push_node(r, fn, vn, u0n, ln, wn);
    ldd.push_back(lddn);
    W.push_back(Wn);
    Wd.push_back(Wdn);
    const double d = Wn - u0n, dd = Wdn - vn;
    r.delta.push_back(d);
    r.delta_dot.push_back(dd);
    const auto loss_rate = [&](std::size_t j) {
      const double dj = r.delta[j], ddj = r.delta_dot[j];
      return dj > 0 ? law.K * std::pow(dj, law.p) * law.alpha * ddj * ddj : 0.0;
    };
    r.lost.push_back(r.lost.back() + 0.5 * dt * (loss_rate(n - 1) + loss_rate(n)));
    if (fn <= 0) {
      end_idx = n;
      break;
    }
    if (n * dt >= p.t_max + (kInterp / 2) * dt) break;
  }
  // The end: the first zero of δ (or of 1 + αδ') after the last node with F > 0, on the
  // degree-7 extrapolant of the nodes up to it (state likewise).
  const auto one_sided = [&](const std::vector<double>& y, int last, double t) {
    const int n = std::min(kInterp, last + 1), s = last + 1 - n;
    double out = 0;
    for (int k = 0; k < n; ++k) {
      double wk = 1;
      for (int j = 0; j < n; ++j)
        if (j != k) wk *= (t / dt - (s + j)) / static_cast<double>(k - j);
      out += wk * y[s + k];
    }
    return out;
  };
  if (end_idx > 0) {
    const int last = end_idx - 1;
    const bool by_delta = !(r.delta[end_idx] > 0) || law.alpha == 0;
    std::vector<double> ind(r.delta.begin(), r.delta.begin() + end_idx);
    if (!by_delta)
      for (int j = 0; j < end_idx; ++j) ind[j] = 1 + law.alpha * r.delta_dot[j];
    const double lo = last * dt, hi = end_idx * dt;
    const auto Y = [&](double t) { return one_sided(ind, last, t); };
    double ts;
    const double ylo = ind[last], yhi = Y(hi);
    if (ylo > 0 && yhi <= 0)
      ts = falling_root(Y, lo, hi, ylo, yhi);
    else {  // the extrapolant does not cross inside the step: linear in the end node's value
      const double yend = by_delta ? r.delta[end_idx] : 1 + law.alpha * r.delta_dot[end_idx];
      ts = lo + dt * ylo / std::max(ylo - yend, 1e-300);
      ts = std::clamp(ts, lo, hi);
    }
    if (ts <= p.t_max) {
      r.ended = true;
      PointState e;
      e.t = ts;
      e.u0 = one_sided(r.u0, last, ts);
      e.v = one_sided(r.v, last, ts);
      e.l = one_sided(r.l, last, ts);
      e.w = one_sided(r.w, last, ts);
      r.end = e;
      r.energy_lost = r.lost[last] + 0.5 * (ts - lo) *
                                         (r.delta[last] > 0 ? law.K * std::pow(r.delta[last], law.p) *
                                                                  law.alpha * r.delta_dot[last] *
                                                                  r.delta_dot[last]
                                                            : 0.0);
    }
  }
  if (!r.ended) {
    // The contact lasts past t_max: the state there, centred as on the other paths.
    if (static_cast<double>(r.f.size() - 1) * dt < p.t_max)
      throw SolverError("integral: the compliant march stopped before t_max");
    r.end = state_at(r, p.t_max);
    r.energy_lost = Interp(p.t_max, dt, static_cast<int>(r.lost.size()))(r.lost);
  }
  // The largest force and compression: the nodes' largest, refined on the degree-7 interpolant
  // around it (golden section over the neighbouring steps) where it is inside the contact.
  const int size = static_cast<int>(r.f.size());
  const double t_end = r.end.t;
  const auto peak = [&](const std::vector<double>& y) {
    int i = 0;
    for (int j = 1; j < size && j * dt <= t_end; ++j)
      if (y[j] > y[i]) i = j;
    double best = y[i];
    if (i > 0 && i + 1 < size && (i + 1) * dt <= t_end) {
      const auto Y = [&](double t) { return Interp(t, dt, size)(y); };
      double a = (i - 1) * dt, b = (i + 1) * dt;
      const double g = 0.5 * (std::sqrt(5.0) - 1);
      for (int it = 0; it < 80 && b - a > 1e-15 * b; ++it) {
        const double c = b - g * (b - a), d = a + g * (b - a);
        (Y(c) > Y(d) ? b : a) = (Y(c) > Y(d) ? d : c);
      }
      best = std::max(best, Y(0.5 * (a + b)));
    }
    return best;
  };
  r.max_force = p.m * peak(r.f);
  r.max_compression = peak(r.delta);
  r.end.l += p.x0;
  const PointState& e = r.end;
  if (!std::isfinite(e.t) || !std::isfinite(e.u0) || !std::isfinite(e.v) ||
      !std::isfinite(e.l) || !std::isfinite(e.w) || !std::isfinite(r.max_force) ||
      !std::isfinite(r.energy_lost))
    throw SolverError("integral: non-finite state; the scene is outside the scheme's reach");
  return r;
}

// ---- moving loads: the extremes of a run, the massless force ------------------------

// The extreme of sign·y over [0, t_end] (sign = +1: the largest y, −1: the smallest): the
// nodes' and y_end (the value at t_end), refined on the degree-7 interpolant (golden section
// over the neighbouring steps) where the nodes' extreme is inside. Returns y there.
double refined_extreme(const std::vector<double>& y, double dt, double t_end, double y_end,
                       double sign) {
  const int size = static_cast<int>(y.size());
  int i = 0;
  for (int j = 1; j < size && j * dt <= t_end; ++j)
    if (sign * y[j] > sign * y[i]) i = j;
  double best = y[i];
  if (i > 0 && i + 1 < size && (i + 1) * dt <= t_end) {
    const auto Y = [&](double t) { return sign * Interp(t, dt, size)(y); };
    double a = (i - 1) * dt, b = (i + 1) * dt;
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    for (int it = 0; it < 80 && b - a > 1e-15 * b; ++it) {
      const double c = b - g * (b - a), d = a + g * (b - a);
      (Y(c) > Y(d) ? b : a) = (Y(c) > Y(d) ? d : c);
    }
    const double yc = sign * Y(0.5 * (a + b));
    if (sign * yc > sign * best) best = yc;
  }
  return sign * y_end > sign * best ? y_end : best;
}

// A moving load's run: the largest and smallest contact force F over the contact and the
// deflection under the load u(l(t), t) = u0 of largest magnitude (signed), up to r.end.t.
// The string under the load is u0 for a rigid mass, `under` (W) for the moving oscillator.
void moving_extremes(IntegralRun& r, const std::vector<double>* under = nullptr) {
  const double t_end = r.end.t;
  const int size = static_cast<int>(r.force.size());
  const double F_end = r.ended ? 0.0 : Interp(t_end, r.dt, size)(r.force);
  r.max_force = refined_extreme(r.force, r.dt, t_end, F_end, +1);
  r.min_force = refined_extreme(r.force, r.dt, t_end, F_end, -1);
  const std::vector<double>& W = under ? *under : r.u0;
  const double W_end = under ? Interp(t_end, r.dt, size)(W) : r.end.u0;
  const double hi = refined_extreme(W, r.dt, t_end, W_end, +1);
  const double lo = refined_extreme(W, r.dt, t_end, W_end, -1);
  r.max_deflection = std::abs(lo) >= std::abs(hi) ? lo : hi;
  if (!std::isfinite(r.max_force) || !std::isfinite(r.min_force) ||
      !std::isfinite(r.max_deflection))
    throw SolverError("integral: non-finite moving-load extremes");
}

// A massless moving force (impactor.mass = 0): the string carries F = P at l = v2 t, and
// u0(t) := u(l(t), t) = W(t) = −(P/(2ρa)) ∫₀ᵗ J0(hγ s) ds: W' = −(P/(2ρa)) J0(hγ t) at the
// nodes (exact), W by the trapezoid (even powers of Δt, the integrand smooth), the state at
// t_max by the degree-7 interpolant. The contact never ends (ended = false).
IntegralRun run_moving_force(const Scene& scene, double dt, long long max_work) {
  const Params p = params(scene);
  IntegralRun r;
  r.path = IntegralPath::MovingForce;
  r.dt = dt;
  const double hk = p.h * p.gamma, c = p.P / (2 * p.rho * p.a);
  const double last = std::ceil(p.t_max / dt) + kInterp / 2;
  if (!(last < 5e7)) throw SolverError("integral: too many time steps");
  const long long nodes = static_cast<long long>(last) + 1;
  check_work(nodes, max_work);
  r.kernel_evals = nodes;
  double W = 0, Wd = -c;
  for (long long n = 0; n < nodes; ++n) {
    const double t = n * dt;
    const double Wdn = n == 0 ? -c : -c * ::j0(hk * t);
    if (n > 0) W += 0.5 * dt * (Wd + Wdn);
    Wd = Wdn;
    const double fn = hk > 0 ? c * hk * ::j1(hk * t) : 0.0;  // W''
    push_node(r, fn, Wdn, W, p.v2 * t, p.v2);
    r.force.push_back(p.P);
  }
  r.ended = false;
  r.end = state_at(r, p.t_max);
  moving_extremes(r);
  r.end.w = p.v2;  // the prescribed path exactly, not its interpolant
  r.end.l = p.x0 + p.v2 * p.t_max;
  const PointState& e = r.end;
  if (!std::isfinite(e.t) || !std::isfinite(e.u0) || !std::isfinite(e.v) ||
      !std::isfinite(e.l) || !std::isfinite(e.w))
    throw SolverError("integral: non-finite state; the scene is outside the scheme's reach");
  return r;
}

// ---- a massless moving force on a string with fixed ends: the image sources ------------

// One image of the load's path (MOVING LOADS in integral.hpp, "fixed ends"): it starts at X
// (absolute) and moves at V, with the sign σ; `direct` is the load itself.
struct PathImage {
  double X = 0, V = 0, sigma = 1;
  bool direct = false;
};

// The time the load on l = x0 + v t reaches a fixed end (∞ if never).
double load_end_time(const Scene& sc) {
  const double v = sc.impactor.tangential_speed, x0 = sc.impactor.position;
  if (v > 0 && sc.string.right_end) return (*sc.string.right_end - x0) / v;
  if (v < 0 && sc.string.left_end) return (*sc.string.left_end - x0) / v;
  return std::numeric_limits<double>::infinity();
}

// The time the front of image `im` (emitted at s = 0) reaches the load: |l(t) − X| = a t.
double image_arrival(const Params& p, const PathImage& im) {
  if (im.direct) return 0;
  return im.X > p.x0 ? (im.X - p.x0) / (p.a + p.v2) : (p.x0 - im.X) / (p.a - p.v2);
}

// The images whose fronts reach the load by t_stop (the load itself first): u = 0 at the ends
// by the reflections x → 2 x_end − x. Two ends: x0 + 2nL + v s (σ = +1) and
// 2 x_L − x0 + 2nL − v s (σ = −1) for every integer n; one end: the load and its mirror.
std::vector<PathImage> path_images(const Scene& sc, const Params& p, double t_stop,
                                   bool every = false) {
  std::vector<PathImage> all, out;
  all.push_back({p.x0, p.v2, 1, true});
  const auto& e = sc.string;
  if (e.left_end && e.right_end) {
    const double L = *e.right_end - *e.left_end;
    const double reach = (p.a + std::abs(p.v2)) * t_stop + 2 * L;
    const long long N = static_cast<long long>(std::ceil(reach / (2 * L))) + 1;
    for (long long n = -N; n <= N; ++n) {
      const double s = 2.0 * static_cast<double>(n) * L;
      if (n != 0) all.push_back({p.x0 + s, p.v2, 1, false});
      all.push_back({2 * *e.left_end - p.x0 + s, -p.v2, -1, false});
    }
  } else {
    if (e.left_end) all.push_back({2 * *e.left_end - p.x0, -p.v2, -1, false});
    if (e.right_end) all.push_back({2 * *e.right_end - p.x0, -p.v2, -1, false});
  }
  for (const PathImage& im : all)
    if (every || im.direct || image_arrival(p, im) < t_stop) out.push_back(im);
  return out;
}

// The part of image `im`'s past inside the backward light cone of (x, t): s ∈ [0, sc] (a
// subsonic image's cone is an interval from 0), and dsc/dt along x = l(t) (`rate`).
// Returns false where it is empty.
bool image_cut(const Params& p, const PathImage& im, double x, double t, double& sc,
               double* rate = nullptr) {
  const double D = x - im.X;  // x − ξ(s) = D − V s
  const double s1 = (p.a * t - D) / (p.a - im.V), s2 = (p.a * t + D) / (p.a + im.V);
  sc = std::min({t, s1, s2});
  // The rate from the left (t ↑): of the binding cone line; where both bind (an image meeting
  // the load: the mirror at the end it reaches) the steeper is the lower just before. s = t
  // binds an image only there (x = ξ(t)), never from the left.
  if (rate) {
    const double r1 = (p.a - p.v2) / (p.a - im.V), r2 = (p.a + p.v2) / (p.a + im.V);
    const bool tie = std::abs(s1 - s2) <= 1e-12 * std::max(1.0, std::abs(t));
    *rate = tie ? std::max(r1, r2) : s1 < s2 ? r1 : r2;
  }
  return sc > 0;
}

// ∫_0^sc J0(h √q) ds (and ∂/∂t of the integrand along the load, `dI`), q = (t − s)² −
// (x − X − V s)²/a², by the trapezoid with M panels: J0(h √q) is entire in q, so on [0, sc]
// the error is a series in even powers of sc/M. `evals` counts the integrand's evaluations.
double image_integral(const Params& p, const PathImage& im, double x, double t, double sc,
                      long long M, double* dI, long long& evals) {
  const double D = x - im.X;
  double I = 0, J = 0;
  const double ds = sc / static_cast<double>(M);
  for (long long j = 0; j <= M; ++j) {
    const double s = j == M ? sc : static_cast<double>(j) * ds;
    const double w = (j == 0 || j == M) ? 0.5 : 1.0;
    const double r = std::abs(D - im.V * s) / p.a, tau = t - s;
    const double y = std::sqrt(std::max(0.0, (tau - r) * (tau + r)));
    if (p.h > 0) {
      I += w * (j == M ? 1.0 : ::j0(p.h * y));
      if (dI) J += w * kernel_G(p.h, y) * (tau - (D - im.V * s) * p.v2 / p.a2);
    } else {
      I += w;
    }
  }
  evals += M + 1;
  if (dI) *dI = -p.h * J * ds;
  return I * ds;
}

// The string under the load, W = u(l(t), t), and W' = dW/dt at t ≤ t_stop, summed over the
// images: W = −(P/(2ρa)) Σ σ ∫_0^{sc} J0(h √q) ds (the load itself: q = γ²(t − s)², W' exact,
// −(P/(2ρa)) J0(hγ t)); W' = −(P/(2ρa)) Σ σ (sc' + ∫_0^{sc} ∂_t J0) (J0 = 1 on the cone).
struct EndsDeflection {
  double W = 0, Wd = 0;
};
// `panel` > 0 (the history's nodes): each interval in ⌈sc/panel⌉ panels instead of M, and W'
// not computed (0).
EndsDeflection ends_deflection(const Params& p, const std::vector<PathImage>& ims, double t,
                               long long M, long long& evals, double panel = 0) {
  const auto panels = [&](double sc) {
    return panel > 0 ? std::max(1LL, static_cast<long long>(std::ceil(sc / panel * (1 - 1e-12))))
                     : M;
  };
  const double c = p.P / (2 * p.rho * p.a), x = p.x0 + p.v2 * t;
  EndsDeflection out;
  if (!(t > 0)) {
    out.Wd = -c;
    return out;
  }
  for (const PathImage& im : ims) {
    if (im.direct) {
      const long long Md = panels(t);
      const double hk = p.h * p.gamma, ds = t / static_cast<double>(Md);
      double I = 0;
      for (long long j = 0; j <= Md; ++j) {
        const double w = (j == 0 || j == Md) ? 0.5 : 1.0;
        I += w * (hk > 0 && j < Md ? ::j0(hk * (t - static_cast<double>(j) * ds)) : 1.0);
      }
      evals += Md + 1;
      out.W -= c * I * ds;
      out.Wd -= c * (hk > 0 ? ::j0(hk * t) : 1.0);
      continue;
    }
    double sc, rate;
    if (!image_cut(p, im, x, t, sc, &rate)) continue;
    double dI = 0;
    const double I = image_integral(p, im, x, t, sc, panels(sc), panel > 0 ? nullptr : &dI, evals);
    out.W -= im.sigma * c * I;
    out.Wd -= im.sigma * c * (rate + dI);
  }
  return out;
}

// The trapezoid's panels on every image's interval: M = C·(unit/Δt), C = ⌈t_stop/unit⌉, so
// M doubles exactly with the levels' resolution and a panel is at most Δt wide.
long long ends_panels(const Scene& sc, double t_stop, double dt) {
  const double unit = sc.time_unit();
  const double C = std::max(1.0, std::ceil(t_stop / unit * (1 - 1e-12)));
  const double M = std::round(C * unit / dt);
  if (!(M >= 1 && M < 1e9)) throw SolverError("integral: too many quadrature panels");
  return static_cast<long long>(M);
}

// The kernel evaluations of one run on a string with ends (counted before any is made).
double ends_work(const Params& p, const std::vector<PathImage>& ims,
                 double t_stop, double dt, long long M, long long stride) {
  // The history (every stride-th node): image k from its arrival t_k, ⌈sc/Δt⌉ + 1 points at a
  // node, sc ≤ t (the load itself: sc = t, ½ (t_stop/Δt)² over the nodes; an image at most
  // (t_stop − t_k) t_stop/Δt², from above); the end state, the kinks and the golden section
  // (≤ 3 + 81 + #images sums of M + 1 points each).
  double w = 0;
  for (const PathImage& im : ims) {
    const double span = std::max(0.0, t_stop - image_arrival(p, im)) / dt;
    w += ((im.direct ? 0.5 * span : t_stop / dt) * span + 2 * span) / static_cast<double>(stride);
  }
  const double sums = 84.0 + static_cast<double>(ims.size());
  return w + sums * static_cast<double>(ims.size()) * static_cast<double>(M + 1);
}

// The history's stride on a string with ends: 16 nodes per time unit once Δt is finer.
long long ends_stride(const Scene& sc, double dt) {
  return std::max(1LL, static_cast<long long>(std::floor(sc.time_unit() / (16 * dt))));
}

// A massless moving force on a string with fixed ends (|v| < a): W at t_stop (the end state:
// t_max, or the time the load reaches an end, "left_span") by the images' trapezoid sums of M
// panels (ends_deflection), and at the history's nodes t_j = j k Δt (k = ends_stride) with
// panels at most Δt wide. The largest deflection: the nodes' and the images' arrival times'
// (W has a kink at each), refined by golden section on W itself between the kinks.
IntegralRun run_moving_force_ends(const Scene& scene, double dt, long long max_work) {
  const Params p = params(scene);
  IntegralRun r;
  r.path = IntegralPath::MovingForce;
  const long long stride = ends_stride(scene, dt);
  const double hs = static_cast<double>(stride) * dt;
  r.dt = hs;
  const double t_end = load_end_time(scene);
  const bool left = t_end <= p.t_max;
  const double t_stop = left ? t_end : p.t_max;
  if (!(t_stop > 0)) throw SolverError("integral: the load starts on a fixed end");
  const std::vector<PathImage> ims = path_images(scene, p, t_stop);
  const long long M = ends_panels(scene, t_stop, dt);
  const double predicted = ends_work(p, ims, t_stop, dt, M, stride);
  if (!(predicted < 9e18)) throw SolverError("integral: too many time steps");
  check_work(static_cast<long long>(predicted), max_work);
  const long long J = static_cast<long long>(std::floor(t_stop / hs * (1 + 1e-14)));
  long long evals = 0;
  // The history (trace, the scan for the largest deflection): panels at most Δt wide, W' the
  // nodes' differences (a trace column only).
  for (long long j = 0; j <= J; ++j) {
    const double t = std::min(t_stop, static_cast<double>(j) * hs);
    const EndsDeflection d = ends_deflection(p, ims, t, M, evals, dt);
    push_node(r, 0.0, 0.0, d.W, p.v2 * t, p.v2);
    r.force.push_back(p.P);
  }
  for (long long j = 0; j <= J && J > 0; ++j) {
    const long long a = std::max(0LL, j - 1), b = std::min(J, j + 1);
    r.v[j] = (r.u0[b] - r.u0[a]) / (static_cast<double>(b - a) * hs);
  }
  const EndsDeflection e = ends_deflection(p, ims, t_stop, M, evals);
  r.ended = left;
  r.end.t = t_stop;
  r.end.u0 = e.W;
  r.end.v = e.Wd;
  r.end.l = p.x0 + p.v2 * t_stop;
  r.end.w = p.v2;
  r.max_force = r.min_force = p.P;
  // The extreme of |W|: candidates the nodes, the kinks (arrival times) and t_stop.
  std::vector<double> kinks;
  for (const PathImage& im : ims)
    if (!im.direct) kinks.push_back(image_arrival(p, im));
  std::sort(kinks.begin(), kinks.end());
  double best_t = t_stop, best = e.W;
  const auto consider = [&](double t, double W) {
    if (std::abs(W) > std::abs(best)) { best = W; best_t = t; }
  };
  for (long long j = 0; j <= J; ++j) consider(static_cast<double>(j) * hs, r.u0[j]);
  for (double tk : kinks) consider(tk, ends_deflection(p, ims, tk, M, evals).W);
  {  // golden section on |W| between the kinks around the best candidate
    const auto it = std::upper_bound(kinks.begin(), kinks.end(), best_t * (1 + 1e-14));
    const double k_hi = it == kinks.end() ? t_stop : std::min(t_stop, *it);
    const double k_lo = it == kinks.begin() ? 0.0 : *(it - 1);
    double lo = std::max(k_lo, best_t - hs), hi = std::min(k_hi, best_t + hs);
    const auto A = [&](double t) { return std::abs(ends_deflection(p, ims, t, M, evals).W); };
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    for (int it2 = 0; it2 < 40 && hi - lo > 1e-13 * std::max(1.0, hi); ++it2) {
      const double c1 = hi - g * (hi - lo), c2 = lo + g * (hi - lo);
      if (A(c1) > A(c2)) hi = c2; else lo = c1;
    }
    const double tm = 0.5 * (lo + hi);
    consider(tm, ends_deflection(p, ims, tm, M, evals).W);
  }
  r.max_deflection = best;
  r.kernel_evals = evals;
  const PointState& s = r.end;
  if (!std::isfinite(s.u0) || !std::isfinite(s.v) || !std::isfinite(r.max_deflection))
    throw SolverError("integral: non-finite state; the scene is outside the scheme's reach");
  return r;
}

// ---- fast convolution: central impact, kernel J1(h(t−s)) -----------------------------

// fftw_planner_mutex (core/numerics/fftw_mutex.hpp): the FFTW planner is not thread-safe.

// Cyclic products of size 2L with the fixed kernel segment k[0, 2L): plans, buffers and
// the kernel's spectrum, one per power-of-two L.
struct FftBlock {
  int n = 0;  // 2L
  double* re = nullptr;
  fftw_complex* sp = nullptr;
  std::vector<std::array<double, 2>> kspec;
  fftw_plan fwd = nullptr, bwd = nullptr;
  explicit FftBlock(int size) : n(size) {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    re = fftw_alloc_real(n);
    sp = fftw_alloc_complex(n / 2 + 1);
    fwd = fftw_plan_dft_r2c_1d(n, re, sp, FFTW_ESTIMATE);
    bwd = fftw_plan_dft_c2r_1d(n, sp, re, FFTW_ESTIMATE);
  }
  ~FftBlock() {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fftw_destroy_plan(fwd);
    fftw_destroy_plan(bwd);
    fftw_free(re);
    fftw_free(sp);
  }
  FftBlock(const FftBlock&) = delete;
  FftBlock& operator=(const FftBlock&) = delete;
};

class FastConvolution {
 public:
  FastConvolution(const Scene& scene, double dt, long long max_work)
      : p_(params(scene)), dt_(dt), max_work_(max_work) {
    r_.path = IntegralPath::FastConvolution;
    r_.dt = dt;
    den_ = 1 + 0.5 * dt / p_.mu;
    hk_ = p_.h;
    if (p_.moving) {  // MOVING LOADS (integral.hpp): kernel J1(hγ(t − s)), the forcing −(P/m) J0(hγ t)
      r_.path = IntegralPath::MovingLoad;
      hk_ = p_.h * p_.gamma;
      ew_.force = &r_.force;
      ew_.hold = p_.hold;
      // The moving oscillator: a held linear spring F = K (W − u0) (either sign), or a head
      // F = K δ₊^p (1 + α δ′)₊ that lifts off.
      if (scene.contact.compliant()) {
        osc_ = true;
        K_ = scene.contact.stiffness;
        law_ = HeadLaw{scene.contact.stiffness, scene.contact.exponent, scene.contact.damping};
      }
    }
  }

  IntegralRun run() {
    const double n_guess = std::min(p_.t_max / dt_ + 2 * kInterp, 4096.0);
    long long P = kLeaf;
    while (P < n_guess) P *= 2;
    grow(P);
    solve(0, P);
    while (!stop_) {
      if (P > (1LL << 28)) throw SolverError("integral: too many time steps");
      grow(2 * P);
      add_block(0, P, 2 * P);
      solve(P, 2 * P);
      P *= 2;
    }
    const long long nodes = last_ + 1;
    r_.f.resize(nodes); r_.v.resize(nodes); r_.u0.resize(nodes);
    r_.l.assign(nodes, 0.0);
    r_.w.assign(nodes, 0.0);
    if (p_.moving) {  // the prescribed path l = v2 t (from x0), l' = v2
      r_.force.resize(nodes);
      if (osc_) {
        W_.resize(nodes);
        r_.delta.resize(nodes);
        r_.delta_dot.resize(nodes);
        // The damping's loss ∫ K δ^p α δ′² dt, by the trapezoid (0 for the held spring).
        r_.lost.assign(nodes, 0.0);
        for (long long j = 1; j < nodes; ++j)
          r_.lost[j] = r_.lost[j - 1] + 0.5 * dt_ * (loss_rate(j - 1) + loss_rate(j));
      }
      for (long long j = 0; j < nodes; ++j) r_.l[j] = p_.v2 * (j * dt_);
      r_.w.assign(nodes, p_.v2);
    }
    if (osc_ && ew_.end_idx >= 0) oscillator_end(ew_.end_idx);
    else finish(r_, ew_, p_);
    if (p_.moving) {  // the prescribed path exactly, not its interpolant
      r_.end.w = p_.v2;
      r_.end.l = p_.x0 + p_.v2 * r_.end.t;
    }
    if (p_.moving) moving_extremes(r_, osc_ ? &W_ : nullptr);
    if (osc_) {  // the largest compression and the damping's loss
      const int size = static_cast<int>(nodes);
      const double d_end = r_.ended ? 0.0 : Interp(r_.end.t, dt_, size)(r_.delta);
      r_.max_compression = refined_extreme(r_.delta, dt_, r_.end.t, d_end, +1);
      if (r_.ended) {
        const int last = ew_.end_idx - 1;
        r_.energy_lost = r_.lost[last] + 0.5 * (r_.end.t - last * dt_) * loss_rate(last);
      } else {
        r_.energy_lost = Interp(r_.end.t, dt_, size)(r_.lost);
      }
      if (!std::isfinite(r_.max_compression) || !std::isfinite(r_.energy_lost))
        throw SolverError("integral: non-finite state; the scene is outside the scheme's reach");
    }
    return std::move(r_);
  }

 private:
  static constexpr long long kLeaf = 64;

  void grow(long long P) {
    const long long k_old = static_cast<long long>(k_.size());
    k_.resize(2 * P);
    for (long long d = k_old; d < 2 * P; ++d) k_[d] = d == 0 ? 0.0 : ::j1(hk_ * d * dt_);
    r_.kernel_evals += 2 * P - k_old;
    a_.resize(P, 0.0); c_.resize(P, 0.0);
    r_.f.resize(P); r_.v.resize(P); r_.u0.resize(P);
    if (p_.moving) r_.force.resize(P);
    if (osc_) {
      W_.resize(P);
      Wd_.resize(P);
      r_.delta.resize(P);
      r_.delta_dot.resize(P);
    }
    check_work(r_.kernel_evals + r_.fft_work, max_work_);
  }

  // Precondition: c[m], m ∈ [lo, hi), holds the contributions of every j < lo.
  void solve(long long lo, long long hi) {
    if (stop_) return;
    if (hi - lo <= kLeaf) {
      for (long long m = lo; m < hi && !stop_; ++m) {
        double s = 0;
        for (long long j = lo; j < m; ++j) s += a_[j] * k_[m - j];
        c_[m] += s;
        step(m);
      }
      return;
    }
    const long long mid = lo + (hi - lo) / 2;
    solve(lo, mid);
    if (stop_) return;
    add_block(lo, mid, hi);
    solve(mid, hi);
  }

  // c[m] += Σ_{j∈[lo,mid)} a[j] k[m−j] for m ∈ [mid, hi), hi − mid = mid − lo = L: one
  // cyclic product of size 2L (outputs L … 2L−1 are free of wrap-around).
  void add_block(long long lo, long long mid, long long hi) {
    const int L = static_cast<int>(mid - lo);
    FftBlock& b = block(L);
    for (int i = 0; i < L; ++i) b.re[i] = a_[lo + i];
    std::fill(b.re + L, b.re + 2 * L, 0.0);
    fftw_execute(b.fwd);
    for (int i = 0; i <= L; ++i) {
      const double xr = b.sp[i][0], xi = b.sp[i][1];
      const double kr = b.kspec[i][0], ki = b.kspec[i][1];
      b.sp[i][0] = xr * kr - xi * ki;
      b.sp[i][1] = xr * ki + xi * kr;
    }
    fftw_execute(b.bwd);
    const double scale = 1.0 / (2 * L);
    for (int q = L; q < 2 * L && lo + q < hi; ++q) c_[lo + q] += b.re[q] * scale;
    r_.fft_work += 2LL * (2 * L) * static_cast<long long>(std::log2(2.0 * L) + 1);
    check_work(r_.kernel_evals + r_.fft_work, max_work_);
  }

  FftBlock& block(int L) {
    const int e = static_cast<int>(std::lround(std::log2(L)));
    if (static_cast<int>(blocks_.size()) <= e) blocks_.resize(e + 1);
    if (!blocks_[e]) {
      auto b = std::make_unique<FftBlock>(2 * L);
      for (int i = 0; i < 2 * L; ++i) b->re[i] = k_[i];
      fftw_execute(b->fwd);
      b->kspec.resize(L + 1);
      for (int i = 0; i <= L; ++i) b->kspec[i] = {b->sp[i][0], b->sp[i][1]};
      blocks_[e] = std::move(b);
    }
    return *blocks_[e];
  }

  void step(long long m) {
    if (p_.moving) {
      moving_step(m);
    } else if (m == 0) {
      r_.f[0] = p_.v1 / p_.mu; r_.v[0] = -p_.v1; r_.u0[0] = 0;
      a_[0] = 0.5 * dt_ * r_.f[0];
    } else {
      const double fp = r_.f[m - 1], vp = r_.v[m - 1];
      const double fn = (-(vp + 0.5 * dt_ * fp) / p_.mu + p_.h * c_[m]) / den_;
      const double vn = vp + 0.5 * dt_ * (fp + fn);
      r_.f[m] = fn; r_.v[m] = vn; r_.u0[m] = r_.u0[m - 1] + 0.5 * dt_ * (vp + vn);
      a_[m] = dt_ * fn;
      if (!std::isfinite(fn)) throw SolverError("integral: non-finite force");
    }
    last_ = m;
    // EndWatch reads r_.f[m], r_.f[m−1] only (a moving load's r_.force likewise).
    if (ew_.done(r_, static_cast<int>(m), p_.t_max)) stop_ = true;
  }

  // A moving load's node m: u0'' = f = −u0'/μ + hγ ∫ J1(hγ(t − s)) f(s) ds − (P/m) J0(hγ t),
  // f(0) = v1/μ − P/m (F(0) = 2ρa v1), the contact force F = m f + P.
  void moving_step(long long m) {
    const double load = p_.P / p_.m;
    if (osc_) {
      oscillator_step(m, load);
      return;
    }
    if (m == 0) {
      r_.f[0] = p_.v1 / p_.mu - load; r_.v[0] = -p_.v1; r_.u0[0] = 0;
      r_.force[0] = 2 * p_.rho * p_.a * p_.v1;
      a_[0] = 0.5 * dt_ * r_.f[0];
      return;
    }
    const double fp = r_.f[m - 1], vp = r_.v[m - 1];
    const double drive = load > 0 ? load * ::j0(hk_ * (m * dt_)) : 0.0;
    if (load > 0) ++r_.kernel_evals;
    const double fn = (-(vp + 0.5 * dt_ * fp) / p_.mu + hk_ * c_[m] - drive) / den_;
    const double vn = vp + 0.5 * dt_ * (fp + fn);
    r_.f[m] = fn; r_.v[m] = vn; r_.u0[m] = r_.u0[m - 1] + 0.5 * dt_ * (vp + vn);
    r_.force[m] = p_.m * fn + p_.P;
    a_[m] = dt_ * fn;
    if (!std::isfinite(fn)) throw SolverError("integral: non-finite force");
  }

  // The moving oscillator's node m (the head on a held linear spring K, integral.hpp): with the
  // string's force F under the load, W' = −F/(2ρa) + (hγ/(2ρa)) ∫₀ᵗ J1(hγ(t − s)) F(s) ds,
  // m u0'' = F − P, F = K (W − u0); W, u0', u0 by the trapezoid, so δ = W − u0 is affine in F_m
  // (δ = A − B F_m) and F_m = K A/(1 + K B). δ(0) = 0, F(0) = 0.
  void oscillator_step(long long m, double load) {
    const double z = 1 / (2 * p_.rho * p_.a);
    if (m == 0) {
      r_.force[0] = 0; r_.f[0] = -load; r_.v[0] = -p_.v1; r_.u0[0] = 0;
      W_[0] = 0; Wd_[0] = 0; r_.delta[0] = 0; r_.delta_dot[0] = p_.v1;
      a_[0] = 0;
      return;
    }
    const double fp = r_.f[m - 1], vp = r_.v[m - 1];
    const double S = hk_ * z * c_[m];
    const double A = W_[m - 1] + 0.5 * dt_ * (Wd_[m - 1] + S) - r_.u0[m - 1] - dt_ * vp -
                     0.25 * dt_ * dt_ * (fp - load);
    const double B = 0.5 * dt_ * z + 0.25 * dt_ * dt_ / p_.m;
    // δ′ = C − D F likewise; a head that lifts off: F from its law (step_force: F = law(δ, δ′)).
    const double C = S - vp - 0.5 * dt_ * (fp - load), D = z + 0.5 * dt_ / p_.m;
    const double F = p_.hold ? K_ * A / (1 + K_ * B) : step_force(law_, 1.0, A, B, C, D);
    const double fn = (F - p_.P) / p_.m;
    const double vn = vp + 0.5 * dt_ * (fp + fn);
    r_.force[m] = F; r_.f[m] = fn; r_.v[m] = vn; r_.u0[m] = r_.u0[m - 1] + 0.5 * dt_ * (vp + vn);
    Wd_[m] = S - z * F;
    W_[m] = W_[m - 1] + 0.5 * dt_ * (Wd_[m - 1] + Wd_[m]);
    r_.delta[m] = W_[m] - r_.u0[m];
    r_.delta_dot[m] = Wd_[m] - vn;
    a_[m] = dt_ * F;
    if (!std::isfinite(F)) throw SolverError("integral: non-finite force");
  }

  double loss_rate(long long j) const {
    const double d = r_.delta[j], dd = r_.delta_dot[j];
    return d > 0 && law_.alpha > 0 ? law_.K * std::pow(d, law_.p) * law_.alpha * dd * dd : 0.0;
  }

  // A head that lifted off at node k (F_k = 0 < F_{k−1}): the first zero of δ (or of 1 + αδ′)
  // after node k − 1 on the degree-7 extrapolant of the nodes up to it (F is smooth up to the
  // end from the left, not across it), the state there likewise (as run_compliant).
  void oscillator_end(int k) {
    const int last = k - 1;
    const auto one_sided = [&](const std::vector<double>& y, double t) {
      const int n = std::min(kInterp, last + 1), s = last + 1 - n;
      double out = 0;
      for (int i = 0; i < n; ++i) {
        double wi = 1;
        for (int j = 0; j < n; ++j)
          if (j != i) wi *= (t / dt_ - (s + j)) / static_cast<double>(i - j);
        out += wi * y[s + i];
      }
      return out;
    };
    const bool by_delta = !(r_.delta[k] > 0) || law_.alpha == 0;
    std::vector<double> ind(r_.delta.begin(), r_.delta.begin() + k);
    if (!by_delta)
      for (int j = 0; j < k; ++j) ind[j] = 1 + law_.alpha * r_.delta_dot[j];
    const double lo = last * dt_, hi = k * dt_;
    const auto Y = [&](double t) { return one_sided(ind, t); };
    const double ylo = ind[last], yhi = Y(hi);
    double ts;
    if (ylo > 0 && yhi <= 0) {
      ts = falling_root(Y, lo, hi, ylo, yhi);
    } else {  // the extrapolant does not cross inside the step: linear in the end node's value
      const double yend = by_delta ? r_.delta[k] : 1 + law_.alpha * r_.delta_dot[k];
      ts = std::clamp(lo + dt_ * ylo / std::max(ylo - yend, 1e-300), lo, hi);
    }
    if (ts <= p_.t_max) {
      r_.ended = true;
      PointState e;
      e.t = ts;
      e.u0 = one_sided(r_.u0, ts);
      e.v = one_sided(r_.v, ts);
      e.l = one_sided(r_.l, ts);
      e.w = one_sided(r_.w, ts);
      r_.end = e;
    } else {
      r_.end = state_at(r_, p_.t_max);
    }
    r_.end.l += p_.x0;
    const PointState& e = r_.end;
    if (!std::isfinite(e.t) || !std::isfinite(e.u0) || !std::isfinite(e.v) ||
        !std::isfinite(e.l) || !std::isfinite(e.w))
      throw SolverError("integral: non-finite state; the scene is outside the scheme's reach");
  }

  Params p_;
  bool osc_ = false;
  double K_ = 0;
  HeadLaw law_{0, 1, 0};
  std::vector<double> W_, Wd_;  // the moving oscillator's string under the load, W and W'
  double dt_, den_ = 1, hk_ = 0;
  long long max_work_;
  IntegralRun r_;
  EndWatch ew_;
  std::vector<double> k_, a_, c_;
  std::vector<std::unique_ptr<FftBlock>> blocks_;
  long long last_ = -1;
  bool stop_ = false;
};

// ---- h = 0: the ODE --------------------------------------------------------------------

IntegralRun run_h0(const Scene& scene, double dt) {
  const Params p = params(scene);
  IntegralRun r;
  r.path = IntegralPath::H0Ode;
  r.dt = dt;
  const long long nodes = static_cast<long long>(std::ceil(p.t_max / dt)) + kInterp / 2 + 1;
  if (nodes > 20'000'000) throw SolverError("integral: h0 history too long; raise the step");
  std::vector<double> ts(nodes), L, W;
  for (long long j = 0; j < nodes; ++j) ts[j] = j * dt;
  validation::h0_integrate(scene, ts, L, W);
  for (long long j = 0; j < nodes; ++j) {
    const double e = std::exp(-ts[j] / p.mu);
    push_node(r, p.v1 / p.mu * e, -p.v1 * e, p.mu * p.v1 * std::expm1(-ts[j] / p.mu),
              L[j] - p.x0, W[j]);
  }
  r.kernel_evals = 0;
  r.ended = false;  // perfectly inelastic: the contact never ends
  r.end = validation::h0_state(scene, p.t_max);
  return r;
}

// ---- a rigid mass guided on a string with ends: Chebyshev panels (convolution/mass_ends.hpp) ----


// The answer's march (24 points a panel, Gauss–Legendre 30) and a check march (20, 26): the
// estimate is the larger of their difference, 100 × the answer's largest Chebyshev tail, the
// gap between u0 (the mass) and the image sum u(l, t) at the end, and 1e-13 (all relative,
// u0' per V, u0 per V μ, t* per itself: the levels' summary scales). The history for the
// trace at ≥ 16 points per μ.
IntegralRun run_mass_ends(const Scene& scene, long long max_work) {
  MassEndsParams q = mass_ends_params(scene);
  q.max_evals = 0.1 * static_cast<double>(max_work);  // each march (1e8: ~10 s)
  const double t_max = scene.run.t_max;
  const MassEndsMarch fine(q, t_max);
  q.nodes = 20;
  q.quad = 26;
  const MassEndsMarch check(q, t_max);
  const double mu = scene.time_unit(), V = scene.speed_scale();
  IntegralRun r;
  r.path = IntegralPath::MovingMassEnds;
  r.ended = fine.lifted_off();
  const double ts = fine.t_stop();
  const MassEndsState e = fine.at(ts);
  r.end = PointState{ts, e.u0, e.v, q.x0 + q.speed * ts, q.speed};
  r.end_force = r.ended ? 0.0 : e.force;
  const double tc = std::min(check.t_stop(), ts);
  const MassEndsState c = check.at(tc);
  double est = 1e-13;
  if (fine.lifted_off() != check.lifted_off()) est = std::numeric_limits<double>::infinity();
  est = std::max({est, std::abs(ts - check.t_stop()) / std::max(ts, 1e-3 * mu),
                  std::abs(e.v - c.v) / V, std::abs(e.u0 - c.u0) / (V * mu), 100 * fine.tail_error(),
                  std::abs(fine.image_deflection(ts) - e.u0) / (V * mu)});
  r.estimate = est;
  r.kernel_evals = fine.evals() + check.evals();
  r.panels = static_cast<long long>(fine.panels());
  r.images = static_cast<long long>(fine.images());
  r.max_force = fine.max_force();
  r.min_force = fine.min_force();
  r.max_deflection = fine.max_deflection();
  const long long K = std::clamp(static_cast<long long>(std::ceil(16 * ts / mu)), 64LL, 20000LL);
  r.dt = ts / static_cast<double>(K);
  for (long long n = 0; n < K; ++n) {
    const MassEndsState st = fine.at(static_cast<double>(n) * r.dt);
    r.f.push_back((st.force - q.force) / q.mass);
    r.v.push_back(st.v);
    r.u0.push_back(st.u0);
    r.l.push_back(q.speed * st.t);
    r.w.push_back(q.speed);
    r.force.push_back(st.force);
  }
  return r;
}

// What the moving-load paths model (MOVING LOADS in integral.hpp); yes for any other scene.
Support moving_load_support(const Scene& scene) {
  if (!scene.moving_load()) return Support::yes();
  const ImpactorParams& p = scene.impactor;
  const ContactParams& c = scene.contact;
  if (!scene.string.infinite() && !p.massless()) {
    if (c.compliant())
      return Support::no("integral: a compliant head under a moving load on a string with ends "
                         "is not supported (a rigid mass or a massless force is)");
    if (!p.prescribed() && p.tangential_speed != 0)
      return Support::no("integral: a mass on a free skew path (impactor.path = \"free\", "
                         "tangential_speed != 0) is not modelled; use impactor.path = "
                         "\"prescribed\"");
    if (!(std::abs(p.tangential_speed) < scene.string.wave_speed()))
      return Support::no("integral: a guided mass at or above the wave speed on a string with "
                         "ends is not modelled (|tangential_speed| must be below a)");
    if (!scene.output.snapshot_times.empty())
      return Support::no("integral: snapshots of a mass on a string with ends are not "
                         "implemented (the field's image sums are the massless force's only); "
                         "drop output.snapshot_times");
    const std::optional<double> &L = scene.string.left_end, &R = scene.string.right_end;
    if ((L && !(*L < p.position)) || (R && !(p.position < *R)))
      return Support::no("integral: the load must start strictly between the fixed ends");
    const double t_e = load_end_time(scene);
    if (!(scene.run.t_max < t_e))
      return Support::no(
          "integral: the guided mass reaches a fixed end at t = " + detail::sci(t_e) +
          " <= run.t_max = " + detail::sci(scene.run.t_max) +
          ": the singular case (the reflections between the mass and the end bounce back "
          "shorter and stronger by (a + |v|)/(a - |v|) each time; the deflection under the "
          "mass tends to a nonzero limit while u0' grows like log(t_e - t) and the force "
          "like 1/(t_e - t): the string's slope at the end grows without bound, outside "
          "the small-slope model); set run.t_max below t_e");
    return Support::yes();
  }
  if (c.compliant() && c.hold && !(c.exponent == 1 && c.damping == 0))
    return Support::no("integral: a held compliant head needs the linear spring (exponent = 1, "
                       "damping = 0)");
  if (c.compliant() && !c.hold && std::abs(c.exponent - std::round(c.exponent)) > 1e-12)
    return Support::no("integral: a compliant head with a non-integer exponent under a moving "
                       "load that may lift off is not implemented (its end needs the fitted "
                       "steps of the compliant path); an integer exponent, or contact.hold with "
                       "the linear spring, is");
  if (!p.prescribed() && p.tangential_speed != 0)
    return Support::no("integral: a force or a held contact on a free skew path (impactor.path = "
                       "\"free\", tangential_speed != 0) is not modelled (the slide under a "
                       "load); use impactor.path = \"prescribed\"");
  if (!(std::abs(p.tangential_speed) < scene.string.wave_speed()))
    return Support::no("integral: a moving load at or above the wave speed (|tangential_speed| "
                       ">= a) is not modelled: its kernel J0(h gamma (t - s)) needs gamma = "
                       "sqrt(1 - v^2/a^2) real; a massless one rides on undisturbed string there "
                       "(analytic answers it)");
  return Support::yes();
}

}  // namespace

std::string_view path_name(IntegralPath p) {
  switch (p) {
    case IntegralPath::MovingLoad: return "moving-load-convolution";
    case IntegralPath::MovingForce: return "moving-force-quadrature";
    case IntegralPath::MovingMassEnds: return "moving-mass-panels";
    case IntegralPath::FastConvolution: return "fast-convolution";
    case IntegralPath::DirectQuadrature: return "direct-quadrature";
    case IntegralPath::H0Ode: return "h0-ode";
    case IntegralPath::Compliant: return "compliant-quadrature";
    default: return "auto";
  }
}

IntegralPath choose_path(const Scene& scene) {
  if (scene.moving_load())
    return scene.impactor.massless()     ? IntegralPath::MovingForce
           : scene.string.infinite() ? IntegralPath::MovingLoad
                                     : IntegralPath::MovingMassEnds;
  if (scene.contact.compliant()) return IntegralPath::Compliant;
  if (scene.string.support_stiffness == 0) return IntegralPath::H0Ode;
  if (scene.impactor.tangential_speed == 0) return IntegralPath::FastConvolution;
  return IntegralPath::DirectQuadrature;
}

IntegralRun integral_run(const Scene& scene, double dt, IntegralPath path, long long max_work) {
  if (!(dt > 0) || !std::isfinite(dt)) throw SolverError("integral: time step must be positive");
  if (path == IntegralPath::Auto) path = choose_path(scene);
  const bool moving_path = path == IntegralPath::MovingLoad || path == IntegralPath::MovingForce ||
                           path == IntegralPath::MovingMassEnds;
  if (scene.moving_load() != moving_path)
    throw SolverError(std::string("integral: the ") + std::string(path_name(path)) + " path " +
                      (moving_path ? "needs" : "does not model") +
                      " a moving load (impactor.force, contact.hold, impactor.mass = 0 or a "
                      "prescribed path with tangential_speed != 0)");
  if (moving_path) {
    if (const Support s = moving_load_support(scene); !s) throw SolverError(s.reason);
    if (path == IntegralPath::MovingForce) {
      if (!scene.impactor.massless())
        throw SolverError("integral: the moving-force-quadrature path needs impactor.mass = 0");
      return scene.string.infinite() ? run_moving_force(scene, dt, max_work)
                                     : run_moving_force_ends(scene, dt, max_work);
    }
    if (scene.impactor.massless())
      throw SolverError("integral: a massless moving force runs on the moving-force-quadrature path");
    if (path == IntegralPath::MovingMassEnds) {
      if (scene.string.infinite())
        throw SolverError("integral: the moving-mass-panels path needs a string with ends");
      return run_mass_ends(scene, max_work);
    }
    if (!scene.string.infinite())
      throw SolverError("integral: a mass on a string with ends runs on the moving-mass-panels path");
    return FastConvolution(scene, dt, max_work).run();
  }
  switch (path) {
    case IntegralPath::FastConvolution:
      if (scene.impactor.tangential_speed != 0)
        throw SolverError("integral: the fast convolution path needs central impact (v2 = 0)");
      return FastConvolution(scene, dt, max_work).run();
    case IntegralPath::H0Ode:
      if (scene.string.support_stiffness != 0)
        throw SolverError("integral: the h0-ode path needs support_stiffness = 0");
      return run_h0(scene, dt);
    case IntegralPath::Compliant:
      if (!scene.contact.compliant())
        throw SolverError("integral: the compliant path needs [contact] law = \"hertz\"");
      return run_compliant(scene, dt, max_work);
    default:
      if (scene.contact.compliant())
        throw SolverError("integral: a compliant head runs on the compliant path only");
      return run_direct(scene, dt, max_work);
  }
}

// ---- field reconstruction from eq. (4) -------------------------------------------------

namespace {

// Adaptive Gauss–Kronrod (G7/K15, QUADPACK's qk15) of a K-vector integrand: the initial
// cuts are bisected, the worst interval first, until in every component (the first
// `controlled`; the others are only integrated along) the summed error
// estimate is ≤ rel × Σ∫|f| (or `max_intervals`). An interval's estimate is QUADPACK's:
// ∫|f| · min(1, (200 |K15 − G7| / ∫|f|)^1.5). The cuts carry what the rule cannot find by
// itself: a feature narrower than the gaps between its nodes.
constexpr std::array<double, 8> kXgk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr std::array<double, 8> kWgk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
// G7 weights of the nodes kXgk[1], [3], [5], [7] (= 0).
constexpr std::array<double, 4> kWg = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

template <std::size_t K>
using Vec = std::array<double, K>;

template <std::size_t K>
struct Quad {
  Vec<K> value{}, error{}, absval{};
  long long evals = 0;
  bool converged = true;
};

template <std::size_t K>
struct QuadPiece {
  double lo, hi;
  Vec<K> value, error, absval;
};

template <std::size_t K, class F>
QuadPiece<K> gk15(F& f, double lo, double hi) {
  const double c = 0.5 * (lo + hi), hw = 0.5 * (hi - lo);
  QuadPiece<K> q{lo, hi, {}, {}, {}};
  Vec<K> gauss{};
  const Vec<K> fc = f(c);
  for (std::size_t k = 0; k < K; ++k) {
    q.value[k] = kWgk[7] * fc[k];
    q.absval[k] = kWgk[7] * std::abs(fc[k]);
    gauss[k] = kWg[3] * fc[k];
  }
  for (int i = 0; i < 7; ++i) {
    const Vec<K> fp = f(c + hw * kXgk[i]), fm = f(c - hw * kXgk[i]);
    for (std::size_t k = 0; k < K; ++k) {
      q.value[k] += kWgk[i] * (fp[k] + fm[k]);
      q.absval[k] += kWgk[i] * (std::abs(fp[k]) + std::abs(fm[k]));
      if (i % 2 == 1) gauss[k] += kWg[i / 2] * (fp[k] + fm[k]);
    }
  }
  for (std::size_t k = 0; k < K; ++k) {
    q.value[k] *= hw;
    q.absval[k] *= std::abs(hw);
    // QUADPACK's scaling of |K15 − G7| (the error of G7) to an estimate of K15's own.
    const double diff = std::abs(q.value[k] - gauss[k] * hw);
    q.error[k] = q.absval[k] > 0 ? q.absval[k] * std::min(1.0, std::pow(200 * diff / q.absval[k], 1.5))
                                 : diff;
  }
  return q;
}

template <std::size_t K, class F>
Quad<K> adaptive_gk(F&& f, const std::vector<double>& cuts, double rel, int max_intervals,
                    std::size_t controlled = K) {
  std::vector<QuadPiece<K>> pieces;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
    if (cuts[i + 1] > cuts[i]) pieces.push_back(gk15<K>(f, cuts[i], cuts[i + 1]));
  Quad<K> out;
  out.evals = 15 * static_cast<long long>(pieces.size());
  const auto totals = [&] {
    out.value = {}; out.error = {}; out.absval = {};
    for (const auto& q : pieces)
      for (std::size_t k = 0; k < K; ++k) {
        out.value[k] += q.value[k];
        out.error[k] += q.error[k];
        out.absval[k] += q.absval[k];
      }
  };
  totals();
  const auto done = [&] {
    for (std::size_t k = 0; k < controlled; ++k)
      if (out.error[k] > rel * out.absval[k]) return false;
    return true;
  };
  // The worst interval: its error relative to the totals (a linear scan; the pieces are
  // few, a few hundred at most on the scenes measured).
  while (!done()) {
    if (static_cast<int>(pieces.size()) >= max_intervals) {
      out.converged = false;
      break;
    }
    std::size_t worst = 0;
    double wmax = -1;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      double w = 0;
      for (std::size_t k = 0; k < controlled; ++k)
        if (out.absval[k] > 0) w += pieces[i].error[k] / out.absval[k];
      if (w > wmax) { wmax = w; worst = i; }
    }
    const double lo = pieces[worst].lo, hi = pieces[worst].hi, mid = 0.5 * (lo + hi);
    if (!(mid > lo && mid < hi)) {  // at rounding: nothing left to split
      out.converged = false;
      break;
    }
    const QuadPiece<K> left = gk15<K>(f, lo, mid), right = gk15<K>(f, mid, hi);
    out.evals += 30;
    for (std::size_t k = 0; k < K; ++k) {
      out.value[k] += left.value[k] + right.value[k] - pieces[worst].value[k];
      out.error[k] += left.error[k] + right.error[k] - pieces[worst].error[k];
      out.absval[k] += left.absval[k] + right.absval[k] - pieces[worst].absval[k];
    }
    pieces[worst] = left;
    pieces.push_back(right);
  }
  totals();  // exact sums, free of the running updates' rounding
  return out;
}

// Time scale on which the force varies: μ, or 1/h for a stiff support.
double variation_scale(const Params& p) {
  if (!(p.mu > 0)) return p.h > 0 ? 1 / p.h : 1.0;  // a massless moving force: its time unit
  return p.h > 0 ? std::min(p.mu, 1 / p.h) : p.mu;
}

// Initial cuts of [0, T] in retarded time: geometric from 0 (the force's transient on
// min(μ, 1/h), and the Klein–Gordon waves' chirp at the front), then at most T/16 apart.
std::vector<double> graded_cuts(const Params& p, double T) {
  const double scale = variation_scale(p), widest = std::max(T / 16, scale);
  std::vector<double> c{0.0};
  for (double w = scale / 8; c.back() < T; w *= 2) c.push_back(std::min(T, c.back() + std::min(w, widest)));
  return c;
}

// The cuts below tau, and tau.
std::vector<double> cuts_below(const std::vector<double>& cuts, double tau) {
  std::vector<double> c;
  for (double x : cuts) {
    if (x >= tau) break;
    c.push_back(x);
  }
  c.push_back(tau);
  return c;
}

// Caps on the adaptive rules' intervals: they bound the balance's cost (≲ 2e6 evaluations a
// side and level) where the Klein–Gordon waves oscillate many times over the contact (β ≳ 1e4); past
// them the quadrature's error estimate says how far it got, and the drift includes it.
constexpr int kMaxInner = 100, kMaxOuter = 100;
constexpr double kFieldRel = 1e-12;  // reconstruct_field's relative tolerance

struct FieldQuad {
  FieldValue f;
  double error = 0;   // the quadrature's estimate, in the units of u_t (a u_x, h u alike)
  bool converged = true;
  long long evals = 0;
};

// The field at (xr, t), xr from x0, from the history over retarded times [0, tau]: u, u_x,
// u_t by eq. (4) and its derivatives. `edge`: tau is the retarded time of (xr, t) itself (the
// limit moves with (x, t)), so the boundary term enters.
FieldQuad field_at(const Params& p, const IntegralRun& r, double xr, double t, double tau,
                   bool edge, const std::vector<double>& cuts, double rel) {
  const int size = static_cast<int>(r.f.size());
  // The string carries m u0'' (μ = m/(2ρa) times it over 2ρa); a moving load its force F.
  const bool moving = !r.force.empty();
  const std::vector<double>& fv = moving ? r.force : r.f;
  const double mu = moving ? 1 / (2 * p.rho * p.a) : p.mu;
  FieldQuad out;
  if (tau > 0) {
    auto integrand = [&](double s) -> Vec<3> {
      const Interp I(s, r.dt, size);
      const double fs = I(fv), ls = I(r.l), dx = xr - ls;
      const double Y = std::sqrt(std::max(0.0, (t - s - dx / p.a) * (t - s + dx / p.a)));
      if (p.h > 0) {
        const double G = kernel_G(p.h, Y);
        return {fs * ::j0(p.h * Y), fs * G * dx, fs * G * (t - s)};
      }
      return {fs, 0.0, 0.0};
    };
    const Quad<3> q = adaptive_gk<3>(integrand, cuts_below(cuts, tau), rel, kMaxInner);
    out.f.u = -mu * q.value[0];
    out.f.u_x = -mu * (p.h / p.a2) * q.value[1];
    out.f.u_t = mu * p.h * q.value[2];
    out.error = mu * (p.h * q.error[0] + (p.h / p.a) * q.error[1] + p.h * q.error[2]);
    out.converged = q.converged;
    out.evals = q.evals;
  }
  if (edge) {
    const Interp I(tau, r.dt, size);
    const double ft = I(fv), wt = I(r.w), lt = I(r.l);
    const double sx = xr >= lt ? 1.0 : -1.0;
    const double c = p.a - sx * wt;
    out.f.u_x += mu * sx * ft / c;
    out.f.u_t -= mu * ft * p.a / c;
  }
  return out;
}

// The end of the forcing: the contact end, or the last time the history covers.
double forcing_end(const Params& p, const IntegralRun& r) {
  const double t_last = (static_cast<int>(r.f.size()) - 1) * r.dt;
  return r.ended ? r.end.t : std::min(p.t_max, t_last);
}

// The string's balance over the two sides of the point at time t (string_balance): the
// string left of and right of the point, parametrised by the retarded time s of its
// points: x±(s) = l(s) ± a(t − s), |dx±/ds| = a ∓ l'(s). The field's kinks (the front, the
// point, the characteristics from the end of contact) are the ends of these pieces, and
// the force's structure in time is the integrand's structure in s. The inner rules'
// evaluations are added to inner_evals, their convergence and-ed into inner_ok.
Quad<8> balance_sides(const Params& p, const IntegralRun& r, double t, double rel,
                      const std::vector<double>& cuts, long long& inner_evals, bool& inner_ok) {
  const int size = static_cast<int>(r.f.size());
  // Central impact (l ≡ 0): the two sides are mirror images; the left is the right's.
  const bool mirror = std::all_of(r.l.begin(), r.l.end(), [](double x) { return x == 0; }) &&
                      std::all_of(r.w.begin(), r.w.end(), [](double x) { return x == 0; });
  // Components: energy and momentum densities × |dx/ds| right, left, then the first-order
  // effect of the inner rules' errors on them (integrated along, not controlled).
  auto sides = [&](double s) -> Vec<8> {
    const Interp I(s, r.dt, size);
    const double ls = I(r.l), ws = I(r.w);
    Vec<8> out{};
    for (int k = 0; k < (mirror ? 1 : 2); ++k) {
      const double sx = k == 0 ? 1.0 : -1.0;
      const double xr = ls + sx * p.a * (t - s), jac = p.a - sx * ws;
      const FieldQuad F = field_at(p, r, xr, t, s, true, cuts, rel);
      const FieldValue& v = F.f;
      inner_evals += F.evals;
      inner_ok = inner_ok && F.converged;
      out[2 * k] = 0.5 * p.rho * (v.u_t * v.u_t + p.a2 * v.u_x * v.u_x + p.h * p.h * v.u * v.u) * jac;
      out[2 * k + 1] = -p.rho * v.u_t * v.u_x * jac;
      const double mag = std::abs(v.u_t) + p.a * std::abs(v.u_x) + p.h * std::abs(v.u);
      out[4 + 2 * k] = p.rho * mag * F.error * jac;
      out[5 + 2 * k] = p.rho * mag / p.a * F.error * jac;
    }
    if (mirror) {
      out[2] = out[0];
      out[3] = -out[1];
      out[6] = out[4];
      out[7] = out[5];
    }
    return out;
  };
  return adaptive_gk<8>(sides, cuts, rel, kMaxOuter, 4);
}

// The string's balance after the contact's end tc (t > tc), in x: between the characteristics
// from the end point the string rings freely: the whole history is inside the cone of every x
// there. Energy and momentum densities; inner rules counted as in balance_sides.
Quad<2> balance_free_middle(const Params& p, const IntegralRun& r, double t, double tc,
                            double rel, long long& inner_evals, bool& inner_ok) {
  const double lc = r.end.l - p.x0, half = p.a * (t - tc);
  const std::vector<double> full = graded_cuts(p, tc);
  auto middle = [&](double xr) -> Vec<2> {
    const FieldQuad F = field_at(p, r, xr, t, tc, false, full, rel);
    const FieldValue& v = F.f;
    inner_evals += F.evals;
    inner_ok = inner_ok && F.converged;
    return {0.5 * p.rho * (v.u_t * v.u_t + p.a2 * v.u_x * v.u_x + p.h * p.h * v.u * v.u),
            -p.rho * v.u_t * v.u_x};
  };
  std::vector<double> xc;
  for (int k = 0; k <= 16; ++k) xc.push_back(lc - half + 2 * half * k / 16);
  return adaptive_gk<2>(middle, xc, rel, kMaxOuter);
}

}  // namespace

// A massless force on a string with ends: u(x, t) = −(P/(2ρa)) Σ σ ∫ J0(h √q) ds over each
// image's past inside the cone of (x, t), cut where the load reached an end (adaptive
// Gauss–Kronrod); u = 0 outside the span. u only (u_x, u_t: NaN).
FieldValue ends_field(const Scene& scene, const IntegralRun& r, double x, double t) {
  if (!scene.impactor.massless())
    throw SolverError("integral: the field on a string with ends is the massless force's only");
  const Params p = params(scene);
  FieldValue out;
  out.u_x = out.u_t = std::numeric_limits<double>::quiet_NaN();
  out.u = 0;
  const auto& e = scene.string;
  if ((e.left_end && x <= *e.left_end) || (e.right_end && x >= *e.right_end) || !(t > 0))
    return out;
  const double t_cut = r.ended ? r.end.t : p.t_max;
  if (!r.ended && t > t_cut * (1 + 1e-14))
    throw SolverError("integral: field asked at t beyond the computed history");
  const double c = p.P / (2 * p.rho * p.a);
  for (const PathImage& im : path_images(scene, p, t, true)) {
    double sc;
    if (!image_cut(p, im, x, t, sc)) continue;
    sc = std::min(sc, t_cut);
    if (!(sc > 0)) continue;
    const double D = x - im.X;
    double I = sc;
    if (p.h > 0) {
      auto f = [&](double s) -> Vec<1> {
        const double rr = std::abs(D - im.V * s) / p.a, tau = t - s;
        return {::j0(p.h * std::sqrt(std::max(0.0, (tau - rr) * (tau + rr))))};
      };
      I = adaptive_gk<1>(f, cuts_below(graded_cuts(p, sc), sc), kFieldRel, kMaxInner).value[0];
    }
    out.u -= im.sigma * c * I;
  }
  return out;
}

FieldValue reconstruct_field(const Scene& scene, const IntegralRun& r, double x, double t) {
  if (!scene.string.infinite()) return ends_field(scene, r, x, t);
  const Params p = params(scene);
  const int size = static_cast<int>(r.f.size());
  if (size < 2) throw SolverError("integral: empty history");
  const double tc = forcing_end(p, r);  // forcing stops here
  if (!r.ended && t > tc * (1 + 1e-14))
    throw SolverError("integral: field asked at t beyond the computed contact history");
  const double xr = x - p.x0;
  const double sigma = std::min(t, tc);
  auto L = [&](double s) { return Interp(s, r.dt, size)(r.l); };
  auto g = [&](double s) { return p.a * (t - s) - std::abs(xr - L(s)); };  // decreasing
  if (!(g(0) > 0)) return {};  // outside the light cone
  double tau = sigma;
  bool moving_limit = true;  // τ depends on (x, t): the boundary term appears
  if (g(sigma) >= 0) {
    moving_limit = sigma == t;  // the whole forcing is inside the cone if sigma = tc < t
  } else {
    // g decreases strictly (|l'| < a): Illinois regula falsi on the bracket [0, σ].
    double lo = 0, hi = sigma, glo = g(lo), ghi = g(hi);
    int side = 0;
    tau = 0.5 * (lo + hi);
    for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, hi); ++it) {
      tau = (lo * ghi - hi * glo) / (ghi - glo);
      if (!(tau > lo && tau < hi)) tau = 0.5 * (lo + hi);
      const double gt = g(tau);
      if (gt == 0) break;
      if (gt > 0) {
        lo = tau; glo = gt;
        if (side == -1) ghi *= 0.5;
        side = -1;
      } else {
        hi = tau; ghi = gt;
        if (side == +1) glo *= 0.5;
        side = +1;
      }
      if (std::abs(gt) <= 1e-16 * p.a * std::max(1.0, t)) break;
    }
  }
  return field_at(p, r, xr, t, tau, moving_limit, graded_cuts(p, tc), kFieldRel).f;
}

StringBalance string_balance(const Scene& scene, const IntegralRun& r, double t, double rel) {
  const Params p = params(scene);
  if (r.f.size() < 2) throw SolverError("integral: empty history");
  const double tc = forcing_end(p, r);
  if (!r.ended && t > tc * (1 + 1e-14))
    throw SolverError("integral: balance asked at t beyond the computed contact history");
  const double sigma = std::min(t, tc);
  const std::vector<double> cuts = graded_cuts(p, sigma);
  StringBalance b;
  long long inner_evals = 0;
  bool inner_ok = true;
  const Quad<8> q = balance_sides(p, r, t, rel, cuts, inner_evals, inner_ok);
  b.energy = q.value[0] + q.value[2];
  b.momentum = q.value[1] + q.value[3];
  b.energy_error = q.error[0] + q.error[2] + q.value[4] + q.value[6];
  b.momentum_error = q.error[1] + q.error[3] + q.value[5] + q.value[7];
  bool ok = q.converged;
  long long evals = q.evals + inner_evals;
  if (t > tc) {
    inner_evals = 0;
    const Quad<2> m = balance_free_middle(p, r, t, tc, rel, inner_evals, inner_ok);
    b.energy += m.value[0];
    b.momentum += m.value[1];
    b.energy_error += m.error[0];
    b.momentum_error += m.error[1];
    ok = ok && m.converged;
    evals += m.evals + inner_evals;
  }
  b.converged = ok && inner_ok;
  b.evaluations = evals;
  return b;
}

SolverTraits IntegralDiscretisation::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary = "the convolution integral (seed 000 eqs. 4/8) as a second-kind Volterra system";
  t.description =
      "the convolution integral, seed 000 eqs. (4)/(8), as a second-kind Volterra system "
      "(`convolution/integral.hpp`); central impact switches to an FFT convolution "
      "(O(N log² N)), h = 0 to the ODE";
  t.order = 2;
  t.error_exponents = {2, 4, 6, 8, 10, 12, 14};  // trapezoid on a smooth kernel: even powers
  t.resolution_unit = "time steps per μ";
  t.order_note = "2 (trapezoid), Richardson in even powers";
  t.auto_rank = 20;  // --solver auto: after moc (2-15x its time), before spectral (moc.cpp)
  t.compliant_contact = true;  // the compliant-quadrature path (integral.hpp, COMPLIANT HEAD)
  // Moving loads below the wave speed on a prescribed path (integral.hpp, MOVING LOADS; on a
  // string with ends the massless force and a guided rigid mass); every other prescribed path
  // the solver sees has v2 = 0 (fixed by symmetry: other scenes on bounded strings are
  // refused), so it is the free one.
  t.prescribed_path = true;
  t.moving_load = true;
  // The default scene: --tol 1e-14 is met (estimate 8.8e-15, 0.19 s; 1e-12: 6.5e-14, 0.04 s).
  t.finest_tol = 1e-14;
  // The balance case runs: the drift is the levels' residuals extrapolated like the answer
  // (default scene, --tol 1e-6: energy 2.3e-8, wave momentum 1.2e-8, estimate 1.1e-8).
  return t;
}

Support IntegralDiscretisation::supports(const Scene& scene) const {
  // A moving load's refusals first (they name what it lacks; yes for any other scene).
  if (const Support s = moving_load_support(scene); !s) return s;
  if (!scene.string.infinite() && !scene.moving_load())
    return Support::no("integral: bounded strings (left_end/right_end) are not supported: image "
                       "sources not implemented");
  if (std::abs(scene.impactor.tangential_speed) >= scene.string.wave_speed())
    return Support::no("integral: |tangential_speed| must be below the wave speed");
  if (!(scene.beta() <= kMaxBeta))
    return Support::no("integral: beta = h m/(2 rho a) = " + detail::sci(scene.beta()) +
                       " is above the largest it resolves, " + detail::sci(kMaxBeta) +
                       " (the step must resolve 1/h = mu/beta over a contact of ~pi/sqrt(beta) "
                       "mu)");
  return Support::yes();
}

namespace {

// The work (kernel evaluations + FFT work) of `runs` runs at n steps per μ over [0, t_run],
// from below: the direct quadrature evaluates the kernel at least once per pair of nodes
// (measured: 1.2–1.6 N² with the rounds in l), the fast convolution at least N log₂² N / 2
// (measured 0.8–1.3 N log₂² N); the h = 0 path keeps at most 2e5 nodes whatever n.
WorkModel integral_work_model(const Scene& scene, IntegralPath path, double limit, double runs) {
  WorkModel m;
  m.solver = "integral";
  m.unit = "kernel evaluations";
  m.limit = limit;
  m.limit_note = "a level";
  const double mu = scene.time_unit();  // μ (m > 0); a massless moving force's own unit
  const bool h0 = scene.string.support_stiffness == 0;
  if (path == IntegralPath::MovingForce && !scene.string.infinite()) {
    // The images' trapezoid sums (run_moving_force_ends), counted as the run counts them:
    // ~ nodes × panels × images, ×4 a level.
    const Params p = params(scene);
    const double t_stop = std::min(load_end_time(scene), p.t_max);
    const std::vector<PathImage> ims = path_images(scene, p, t_stop);
    m.work = [p, ims, t_stop, mu, runs](double n, double) {
      const double dt = mu / n;
      const double C = std::max(1.0, std::ceil(t_stop / mu * (1 - 1e-12)));
      const long long stride = std::max(1LL, static_cast<long long>(std::floor(n / 16)));
      return runs * ends_work(p, ims, t_stop, dt, static_cast<long long>(std::round(C * n)), stride);
    };
    return m;
  }
  m.work = [path, mu, runs, h0](double n, double t_run) {
    const double N = std::max(2.0, t_run / mu * n);
    switch (path) {
      case IntegralPath::H0Ode: return 0.0;
      case IntegralPath::MovingMassEnds: return 0.0;  // guarded inside (MassEndsParams::max_evals)
      case IntegralPath::MovingForce: return runs * N;
      case IntegralPath::MovingLoad: return runs * 0.5 * N * std::log2(N) * std::log2(N);
      case IntegralPath::Compliant: return h0 ? runs * N : runs * 0.5 * N * N;
      case IntegralPath::FastConvolution: return runs * 0.5 * N * std::log2(N) * std::log2(N);
      default: return runs * 0.5 * N * N;
    }
  };
  return m;
}

// The balance residuals of one run at its end, signed: (E_string + E_point − E0)/E0 and
// (m l' − ρ∫u_t u_x − m v2)/(m V0), the string's share from the field (string_balance).
struct BalanceResidual {
  double energy = 0, momentum = 0;
  double energy_quad = 0, momentum_quad = 0;  // the quadrature's error estimates, same scales
};
BalanceResidual balance_residual(const Scene& scene, const IntegralRun& r, double rel) {
  const Params p = params(scene);
  const StringBalance b = string_balance(scene, r, r.end.t, rel);
  const double E0 = initial_energy(scene), P = momentum_scale(scene);
  // A compliant head: its potential K δ^(p+1)/(p+1) at the end, and what the damping took.
  double head = 0;
  if (r.path == IntegralPath::Compliant) {
    const double d = r.ended ? 0.0 : Interp(r.end.t, r.dt, static_cast<int>(r.delta.size()))(r.delta);
    const ContactParams& c = scene.contact;
    head = head_potential(c, d) + r.energy_lost;
  }
  return {(b.energy + point_energy(scene, r.end) + head - E0) / E0,
          (p.m * r.end.w + b.momentum - p.m * p.v2) / P, b.energy_error / E0,
          b.momentum_error / P};
}

// The quadrature of the balance: well below the run's accuracy (its estimate is a bound of
// the G7 error; the K15 value used is far better), and not below rounding. With the levels'
// estimate known it is held below that as well (a rate estimate can sit far below --tol).
double balance_rel(const SolverOptions& opt, const LevelSummary* sum) {
  if (opt.resolution) return 1e-10;
  const double tol = 1e-3 * opt.effective_tol();
  const double est = sum && std::isfinite(sum->error) ? 1e-2 * sum->error : tol;
  return std::clamp(std::min(tol, est), 1e-13, 1e-8);
}

// Each level's residual is O(Δt²) (the level's own history and end state) with the same
// even-power expansion as its answer: extrapolated over the levels the answer was
// extrapolated over (at most kBalanceLevels, the finest being the answer's), it is the
// balance of the answer, to about the answer's accuracy.
constexpr int kBalanceLevels = 3;
// h = 0: the balance is checked at most this many μ after the start (IntegralState::finish).
constexpr double kH0BalanceSpan = 40;
constexpr double kMaxBalanceOscillation = 2000;  // h t*
BalanceResidual extrapolated_balance(const Scene& scene,
                                     const std::vector<std::pair<int, IntegralRun>>& runs,
                                     const LevelSummary& sum, const std::vector<double>& exps,
                                     double rel) {
  std::vector<int> ns;
  for (const auto& r : runs) ns.push_back(r.first);
  // Where the waves oscillate thousands of times over the contact (β ≳ 1e5) the rules stop
  // at their caps and the bound is loose whatever the levels: the finest level alone.
  const Params p = params(scene);
  const bool oscillating = p.h * sum.best.t > kMaxBalanceOscillation;
  double qe = 0, qm = 0;
  const auto best = extrapolate_residuals(
      ns, sum.n, std::min(sum.levels, oscillating ? 1 : kBalanceLevels), exps,
      [&](int k, int) -> std::optional<std::array<double, 2>> {
        const BalanceResidual b = balance_residual(scene, runs[k].second, rel);
        qe = std::max(qe, b.energy_quad);
        qm = std::max(qm, b.momentum_quad);
        return std::array<double, 2>{b.energy, b.momentum};
      });
  if (!best) return balance_residual(scene, runs.back().second, rel);
  return {(*best)[0], (*best)[1], qe, qm};
}

// The skew (direct, O(N²)) path: a skew contact can last several times the lower bound
// (β = 1e-3: ≥ 1843 μ central, longer skew), so the lower bound alone lets through solves
// whose second or third level is over the limit, found only after seconds of the levels
// below it. A probe at a quarter of the first level's resolution, on 1/64 of the limit,
// measures the contact and its work; the work scales as N², so the levels every --tol solve
// must run are predicted from it before any of them starts:
//   level 1 (2 n_start): always (an error estimate needs two levels);
//   level 2 (4 n_start): for --tol ≤ 1e-5 (the driver stops at two levels only when their
//     estimate is below tol/10; measured on skew scenes, β = 1e-2…1e2, φ0 = 45…89°: the
//     two-level estimate is ≥ 3.6e-5, and every --tol ≤ 1e-4 solve ran ≥ 3 levels).
//   a nearly grazing start (θ = arccos(|v2|/a) small): the level at or above 2·3/θ steps
//     per μ, compared with the driver's limit a level (0.4 of the whole). The levels'
//     differences stay large (pre-asymptotic) until the step resolves the grazing start:
//     the step-halving difference of τ* etc. (`--resolution N`) falls below 2e-2 near
//     N = 3/θ steps per μ and by 4× per doubling beyond it (measured at β = 1: φ0 = 80°,
//     85°, 89° reach 2e-2 near 17, 32, 171 steps per μ, θ·N = 3.0, 2.8, 3.0; at β = 0.01 the
//     coarse differences are the same). A solve whose levels stop below 2·3/θ ends with
//     levels too far apart, which the driver refuses (kMaxStoppedEstimate) after their
//     work: β = 0.01 at φ0 = 85° … 89.99° after 1.8-6.1 s. φ0 = 80° (3/θ = 17) reaches 64
//     and answers (tolerance not met).
// Past the limit (with a margin of 0.8 for the probe's coarse step) the solve is refused
// with the prediction. Levels beyond these depend on the error constants, which vary too
// much between scenes to be predicted from a probe this coarse; the driver refuses those
// before each level (core/numerics/levels.hpp, throw_over_work).
void probe_required_levels(const Scene& scene, IntegralPath path, int n_start, double tol,
                           long long max_work) {
  const double mu = scene.mass_ratio_time();
  const int n_probe = std::max(1, n_start / 4);
  const long long budget = max_work / 64;
  const int n_req = tol <= 1e-5 ? 4 * n_start : 2 * n_start;
  const double scale = static_cast<double>(n_req) / n_probe;
  const auto refuse = [&](const std::string& measured, double predicted) {
    throw SolverError("integral: refused before starting: " + measured + ", so the level at " +
                      std::to_string(n_req) + " steps per mu that --tol " + detail::sci(tol) +
                      " needs at least (" + (n_req == 4 * n_start ? "three" : "two") +
                      " levels) is predicted at ~" + detail::sci(predicted) +
                      " kernel evaluations; the limit is " +
                      detail::sci(static_cast<double>(max_work)) +
                      " a level; lower run.t_max" +
                      (n_req == 4 * n_start ? " or loosen --tol above 1e-5" : ""));
  };
  IntegralRun probe;
  try {
    probe = integral_run(scene, mu / n_probe, path, budget);
  } catch (const SolverError& e) {
    if (std::string(e.what()).find("work limit") == std::string::npos) return;  // let the levels say
    refuse("a probe at " + std::to_string(n_probe) + " steps per mu ran past its budget of " +
               detail::sci(static_cast<double>(budget)) + " kernel evaluations",
           static_cast<double>(budget) * scale * scale);
  }
  const double predicted = static_cast<double>(probe.kernel_evals) * scale * scale;
  if (0.8 * predicted > static_cast<double>(max_work))
    refuse("a probe at " + std::to_string(n_probe) + " steps per mu " +
               (probe.ended ? "ended the contact at t = " + detail::sci(probe.end.t / mu) + " mu"
                            : "reached run.t_max") +
               " with " + detail::sci(static_cast<double>(probe.kernel_evals)) +
               " kernel evaluations (the work grows as the steps squared)",
           predicted);
  // The grazing start (see above): the level the levels must reach to be trusted.
  const double theta = std::acos(std::min(
      1.0, std::abs(scene.impactor.tangential_speed) / scene.string.wave_speed()));
  if (theta > 0) {
    const double n_asym = kGrazingResolution / theta;
    double n_graze = n_start;
    while (n_graze < 2 * n_asym && n_graze < 1e12) n_graze *= 2;
    const double per_level = 0.4 * static_cast<double>(max_work);
    const double graze_pred = static_cast<double>(probe.kernel_evals) *
                              std::pow(n_graze / n_probe, 2);
    if (n_graze > n_req && 0.8 * graze_pred > per_level) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "the point starts nearly grazing (|v2|/a = %.9g, arccos = %.3g rad): the "
                    "levels come within reach of each other only near %.3g steps per mu, so "
                    "the level at %.0f ",
                    std::abs(scene.impactor.tangential_speed) / scene.string.wave_speed(), theta,
                    n_asym, n_graze);
      throw SolverError(std::string("integral: refused before starting: ") + buf +
                        "is predicted at ~" + detail::sci(graze_pred) +
                        " kernel evaluations (from a probe at " + std::to_string(n_probe) +
                        " steps per mu), over the " + detail::sci(per_level) +
                        " a level the levels may use; use moc");
    }
  }
}

}  // namespace

namespace {

// A rigid impact on the infinite string, no moving load (settings): sliding, its rate estimate
// has a floor; central, its levels start 2x coarser at --tol >= kCoarseStartTol.
bool rigid_impact_infinite(const Scene& scene) {
  return !scene.contact.compliant() && scene.string.infinite() && !scene.moving_load();
}
constexpr double kCoarseStartTol = 1e-7;

// A compliant head with a non-integer p: its levels' steps are fitted to the end
// (IntegralState::fitted) and its estimate is the rate estimate × 4 (settings).
bool fitted_end(const Scene& scene) {
  const double p = scene.contact.exponent;
  return scene.contact.compliant() && std::abs(p - std::round(p)) > 1e-12;
}

// The rounding floor of a moving load's run on the infinite string (relative, as the levels'
// estimate): u0 is a running sum over the nodes (the massless force's trapezoid, the mass's
// and the oscillator's march), each add rounding by an ulp of the sum, so 2 √N ulps of its
// largest |u0| / (V0 μ) (and of |u0'| / V0). The levels' differences do not see it: they
// round alike (the massless force at v/a = 0.9999: error 2.8e-14 against a table estimate of
// 3.6e-15 before this floor).
double moving_rounding_floor(const Scene& scene, const IntegralRun& r) {
  if (!scene.moving_load() || !scene.string.infinite() || r.u0.empty()) return 0;
  const double mu = scene.time_unit(), V0 = scene.speed_scale();
  double big = 0;
  for (std::size_t n = 0; n < r.u0.size(); ++n)
    big = std::max({big, std::abs(r.u0[n]) / (V0 * mu), std::abs(r.v[n]) / V0});
  return 2 * std::sqrt(static_cast<double>(r.u0.size())) *
         std::numeric_limits<double>::epsilon() * big;
}

RunResult as_result(const Scene& scene, const IntegralRun& r) {
  RunResult out;
  out.ended = r.ended;
  out.end = r.end;
  out.work = r.kernel_evals + r.fft_work;
  out.steps = r.end.t / r.dt;
  out.floor = moving_rounding_floor(scene, r);
  return out;
}

}  // namespace

// The solve's state between the driver's runs: every --tol level's history (they add up to
// less than twice the finest's) for the balance residuals extrapolated over the levels of the
// answer, and the run whose history gives the trace and the snapshots.
class IntegralState {
 public:
  IntegralState(const Scene& scene, const SolverOptions& opt, const LevelSettings& set,
                IntegralPath path, long long max_work)
      : scene(scene), opt(opt), set(set), path(path), max_work(max_work) {}

  RunResult run(const RunRequest& req) {
    const double mu = scene.time_unit();  // μ; a massless moving force's own unit
    switch (req.role) {
      case RunRole::level: {
        IntegralRun r = integral_run(scene, step(req.n), path, max_work);
        // Fitted steps: the level is known by the resolution it used (the summary's n).
        // (truncated as the levels truncate a run's resolution: core/numerics/levels.hpp)
        const int key = t_fit > 0 ? static_cast<int>(mu / r.dt) : req.n;
        runs.emplace_back(key, std::move(r));
        RunResult out = as_result(scene, runs.back().second);
        if (t_fit > 0) out.resolution = mu / runs.back().second.dt;
        return out;
      }
      case RunRole::check: {  // twice the answer's step
        RunResult out = as_result(scene, integral_run(scene, 2 * (mu / req.fine_n), path, max_work));
        out.resolution = req.fine_n / 2.0;
        return out;
      }
      case RunRole::output: {  // the level's history is kept: no new run
        bool found = false;
        for (auto& [n, r] : runs)
          if (n == req.n) {
            fin = r;
            found = true;
          }
        if (!found)
          throw SolverError("integral: internal: no level of resolution " +
                            std::to_string(req.n) + " kept for the output");
        emit(req.observer);
        RunResult out = as_result(scene, fin);
        out.work = 0;
        return out;
      }
      default: break;
    }
    if (path == IntegralPath::H0Ode) {
      // Nothing is discretised but the history kept for the trace, snapshots and the
      // balance check (closed-form force, Odeint l on a grid of μ/n).
      fin = integral_run(scene, std::max(mu / req.n, scene.run.t_max / 2e5), path, max_work);
      if (scene.run.t_max > kH0BalanceSpan * mu) {
        // The history above has t_max/2e5 a node, which stops resolving μ once t_max passes
        // 2e5/n μ: the snapshots and the balance take the first kH0BalanceSpan μ at the step a
        // run to kH0BalanceSpan μ would take, ended there (the force is below e^(−40) of its
        // start after; for the balance at kH0BalanceSpan μ the end changes nothing).
        const Scene s = span_scene();
        span = integral_run(s, std::max(mu / req.n, s.run.t_max / 2e5), path, max_work);
        span->ended = true;
        span->end.t = s.run.t_max;
      }
      emit(req.observer);
      RunResult out;
      out.end = fin.end;  // the contact does not end at h = 0
      out.work = static_cast<long long>(fin.f.size());
      return out;
    }
    fin = integral_run(scene, step(req.n), path, max_work);
    emit(req.observer);
    RunResult out = as_result(scene, fin);
    if (t_fit > 0) out.resolution = mu / fin.dt;
    return out;
  }
  // A compliant head with a non-integer p: F ~ (t* − t)^p at the end, so on a uniform grid the
  // error depends irregularly on where t* falls between nodes (Richardson then understates:
  // φ0 = 85°, K = 100, p = 1.5 at --tol 1e-6: 3e-9 estimated, 2.7e-8 measured). The levels'
  // steps are fitted so that a node falls on t*: Δt = t_fit/N, N = N0·n/n_start, with t_fit
  // the end of a probe at n_start, then (revise) the answer's, until the answer lands within
  // 1e-3 of the finest step of t_fit (as moc, characteristics/moc.hpp COMPLIANT HEAD).
  bool fitted() const { return path == IntegralPath::Compliant && fitted_end(scene); }
  // The level's step: uniform μ/n, or fitted, t_fit/(N0 2^k) for the k-th level, k from n
  // (the levels double the resolution the last run used, truncated: n ≈ r0 2^k within 1).
  double step(int n) const {
    const double mu = scene.time_unit();
    if (!(t_fit > 0)) return mu / n;
    const double N0 = std::max(1.0, std::round(t_fit * set.n_start / mu));
    const double r0 = mu * N0 / t_fit;
    const double k = std::max(0.0, std::round(std::log2(n / r0)));
    return t_fit / (N0 * std::exp2(k));
  }
  bool revise(const LevelSummary& sum) {
    if (!fitted() || !sum.ended || refits >= kMaxRefits || runs.empty()) return false;
    const double dt = runs.back().second.dt;
    if (t_fit > 0 && std::abs(sum.best.t - t_fit) <= 1e-3 * dt) return false;
    t_fit = sum.best.t;
    ++refits;
    runs.clear();
    return true;
  }
  static constexpr int kMaxRefits = 3;
  WorkModel work_model() const {
    return integral_work_model(scene, path, static_cast<double>(max_work), 1);
  }
  void preflight() {
    // A force on a string with ends: every --tol solve runs two levels at least, and the
    // second costs ~4× the first (nodes × panels × images): predicted exactly, refused here.
    if (path == IntegralPath::MovingForce && !scene.string.infinite() && !opt.resolution) {
      const double w2 = work_model().work(2.0 * set.n_start, scene.run.t_max);
      if (w2 > set.max_work)
        throw SolverError("integral: refused before starting: the second level (" +
                          std::to_string(2 * set.n_start) + " steps per time unit) of a load "
                          "on a string with ends is predicted at ~" + detail::sci(w2) +
                          " kernel evaluations (the images' sums over the history), over the " +
                          detail::sci(set.max_work) + " a level the levels may use; lower "
                          "run.t_max");
    }
    if (path == IntegralPath::DirectQuadrature ||
        (path == IntegralPath::Compliant && scene.string.support_stiffness > 0))
      probe_required_levels(scene, path, set.n_start, opt.effective_tol(), max_work);
    if (fitted()) {  // the first t_fit: the end of the contact at the first level's resolution
      const IntegralRun probe =
          integral_run(scene, scene.time_unit() / set.n_start, path, max_work);
      if (probe.ended) t_fit = probe.end.t;
    }
  }
  // Balance laws at the end time (see FIELD AND DIAGNOSTICS): --tol extrapolates each
  // level's residual like the answer; one run (--resolution, h = 0) reports its own. The
  // quadrature's own error is added: the drift is a bound, never flattered by it.
  void finish(const LevelSummary* sum, Outcome& o) {
    if (path == IntegralPath::MovingLoad || path == IntegralPath::MovingForce ||
        path == IntegralPath::MovingMassEnds) {
      finish_moving(sum, o);
      return;
    }
    const double rel = balance_rel(opt, sum);
    BalanceResidual drift;
    if (span) {
      // h = 0 past kH0BalanceSpan μ: the force is e^{−t/μ}, below 1e-17 of its start there,
      // and the free string conserves energy and momentum to that, so the balance at t_max is
      // the one at kH0BalanceSpan μ, on `span` (the history of a run to kH0BalanceSpan μ; the
      // one kept for the trace has t_max/2e5 a node, which does not resolve μ).
      drift = balance_residual(span_scene(), *span, rel);
    } else {
      drift = sum ? extrapolated_balance(scene, runs, *sum, set.exponents, rel)
                  : balance_residual(scene, fin, rel);
    }
    o.diagnostics.energy_drift = std::abs(drift.energy) + drift.energy_quad;
    o.diagnostics.wave_momentum_drift = std::abs(drift.momentum) + drift.momentum_quad;
    if (path == IntegralPath::Compliant) {
      // The extremes and the loss: the answer's level, extrapolated over (at most four of) the
      // levels of the answer like the answer itself where --tol ran levels.
      const IntegralRun* best = answer_run(sum);
      double fmax = best->max_force, dmax = best->max_compression, lost = best->energy_lost;
      const auto peaks = extrapolated(sum, [](const IntegralRun& r) {
        return std::array<double, 2>{r.max_force, r.max_compression};
      });
      const auto loss = extrapolated(sum, [](const IntegralRun& r) {
        return std::array<double, 2>{r.energy_lost, 0.0};
      });
      if (peaks && std::isfinite((*peaks)[0]) && std::isfinite((*peaks)[1])) {
        fmax = (*peaks)[0];
        dmax = (*peaks)[1];
      }
      if (loss && std::isfinite((*loss)[0]) && scene.contact.damping > 0) lost = std::max(0.0, (*loss)[0]);
      o.contact.max_force = fmax;
      o.contact.max_compression = dmax;
      o.contact.energy_lost = lost;
    }
  }

  // h = 0: the scene cut at kH0BalanceSpan μ, the span of `span`.
  Scene span_scene() const {
    Scene s = scene;
    s.run.t_max = kH0BalanceSpan * scene.time_unit();
    return s;
  }

  // The answer's level: the run of the summary's n where --tol ran levels, else fin.
  const IntegralRun* answer_run(const LevelSummary* sum) const {
    const IntegralRun* best = &fin;
    if (sum)
      for (const auto& [n, r] : runs)
        if (n == sum->n) best = &r;
    return best;
  }

  // Two quantities of a run, q(run), extrapolated over (at most four of) the levels of the
  // answer like the answer itself; nullopt with fewer than two levels.
  template <class Q>
  std::optional<std::array<double, 2>> extrapolated(const LevelSummary* sum, Q q) const {
    if (!sum || sum->levels < 2) return std::nullopt;
    std::vector<int> ns;
    for (const auto& r : runs) ns.push_back(r.first);
    return extrapolate_residuals(ns, sum->n, std::min(sum->levels, 4), set.exponents,
                                 [&](int k, int) -> std::optional<std::array<double, 2>> {
                                   return q(runs[k].second);
                                 });
  }

  // A moving load (MOVING LOADS in integral.hpp): the extremes of the answer's level,
  // extrapolated over (at most four of) the levels of the answer like the answer itself; the
  // steady state. The balance laws are not checked (the force P and the guide do work on the
  // system): the drifts are left at 0.
  void finish_moving(const LevelSummary* sum, Outcome& o) {
    const IntegralRun* best = answer_run(sum);
    double fmax = best->max_force, fmin = best->min_force, dmax = best->max_deflection;
    const auto forces = extrapolated(sum, [](const IntegralRun& r) {
      return std::array<double, 2>{r.max_force, r.min_force};
    });
    const auto defl = extrapolated(sum, [](const IntegralRun& r) {
      return std::array<double, 2>{r.max_deflection, 0.0};
    });
    if (forces && std::isfinite((*forces)[0]) && std::isfinite((*forces)[1])) {
      fmax = (*forces)[0];
      fmin = (*forces)[1];
    }
    if (defl && std::isfinite((*defl)[0])) dmax = (*defl)[0];
    o.contact.max_force = fmax;
    o.contact.min_force = fmin;
    o.contact.max_deflection = dmax;
    if (scene.contact.compliant()) {  // the moving oscillator: its largest compression, no loss
      double cmax = best->max_compression;
      const auto c = extrapolated(sum, [](const IntegralRun& r) {
        return std::array<double, 2>{r.max_compression, 0.0};
      });
      if (c && std::isfinite((*c)[0])) cmax = (*c)[0];
      o.contact.max_compression = cmax;
      double lost = best->energy_lost;
      if (scene.contact.damping > 0) {
        const auto l = extrapolated(sum, [](const IntegralRun& r) {
          return std::array<double, 2>{r.energy_lost, 0.0};
        });
        if (l && std::isfinite((*l)[0])) lost = std::max(0.0, (*l)[0]);
      }
      o.contact.energy_lost = scene.contact.damping > 0 ? lost : 0.0;
    }
    o.contact.steady_state_deflection = moving_load_steady_deflection(scene);
    // On a string with ends the run stops where the load reaches one (analytic's "left_span").
    if (!scene.string.infinite() && o.contact.ended && path != IntegralPath::MovingMassEnds)
      o.contact.end_reason = "left_span";
    // A mass on a string with ends: one exact-style run whose estimate it computed itself
    // (run_mass_ends: the check march, the tails, the image sum against the mass's u0).
    if (path == IntegralPath::MovingMassEnds)
      o.accuracy.error_estimate = std::max(o.accuracy.error_estimate, fin.estimate);
    if (!scene.string.infinite()) {
      // The rounding of the images' sums (h = 0: the rule is exact, the levels agree to the
      // last bit and their estimate is 0): 1e-15 an image, from below never.
      const Params p = params(scene);
      const double t_stop = std::min(load_end_time(scene), p.t_max);
      const double floor = 1e-15 * static_cast<double>(path_images(scene, p, t_stop).size());
      o.accuracy.error_estimate = std::max(o.accuracy.error_estimate, floor);
    }
    o.diagnostics.energy_drift = 0;
    o.diagnostics.wave_momentum_drift = 0;
    o.diagnostics.balance_checked = false;
  }

 private:
  // The trace (the history up to the end, closed with the end state) and the snapshots
  // (u on the light cone, eq. 4) from `fin`, to the observer.
  void emit(RunObserver& obs) const {
    const Params p = params(scene);
    if (!obs.field_times().empty()) {
      std::vector<Snapshot> snaps;
      // h = 0 past kH0BalanceSpan μ: u from `span` (see run).
      const Scene field_scene = span ? span_scene() : scene;
      const IntegralRun& history = span ? *span : fin;
      for (double ts : obs.field_times()) {
        Snapshot snap;
        snap.t = ts;
        const int P = obs.field_points();
        for (int i = 0; i < P; ++i) {
          // The light cone |x − x0| ≤ a t, within the span on a string with ends.
          const double lo = std::max(p.x0 - p.a * ts, scene.string.left_end.value_or(-HUGE_VAL));
          const double hi = std::min(p.x0 + p.a * ts, scene.string.right_end.value_or(HUGE_VAL));
          const double x = scene.string.infinite() ? p.x0 - p.a * ts + 2 * p.a * ts * i / (P - 1)
                                                   : lo + (hi - lo) * i / (P - 1);
          snap.x.push_back(x);
          snap.u.push_back(reconstruct_field(field_scene, history, x, ts).u);
        }
        snaps.push_back(std::move(snap));
      }
      obs.fields(std::move(snaps));
    }
    if (!obs.wants_trace()) return;
    Trace tr;
    const double E0 = initial_energy(scene);
    const std::size_t size = fin.f.size();
    const bool moving = !fin.force.empty();  // a moving load: F, not m u0''
    // A compliant head: the compliant path, or the moving oscillator (its δ kept likewise).
    const bool compliant = fin.path == IntegralPath::Compliant || (moving && !fin.delta.empty());
    const ContactParams& c = scene.contact;
    const auto head = [&](double d, double lost) {  // K δ^(p+1)/(p+1) + the damping's loss
      return compliant ? head_potential(c, d) + lost : 0.0;
    };
    for (std::size_t n = 0; n < size && n * fin.dt < fin.end.t; ++n) {
      const PointState s{n * fin.dt, fin.u0[n], fin.v[n], fin.l[n] + p.x0, fin.w[n]};
      const double ep = point_energy(scene, s);
      const double d = compliant ? fin.delta[n] : 0.0;
      tr.push(s.t, s.u0, s.v, s.l, s.w, moving ? fin.force[n] : p.m * fin.f[n],
              E0 - ep - head(d, compliant ? fin.lost[n] : 0.0), ep);
      if (compliant) tr.compression.push_back(d);
    }
    const double ep = point_energy(scene, fin.end);
    // A force that reached an end of the span ("left_span") still presses there.
    const bool mass_ends = fin.path == IntegralPath::MovingMassEnds;
    const bool span_end = moving && fin.ended && !scene.string.infinite() && !mass_ends;
    const double f_end =
        mass_ends  ? fin.end_force
        : span_end ? scene.impactor.force
        : fin.ended  ? 0.0
        : moving ? Interp(fin.end.t, fin.dt, static_cast<int>(size))(fin.force)
                 : p.m * Interp(fin.end.t, fin.dt, static_cast<int>(size))(fin.f);
    const double d_end =
        !compliant || fin.ended ? 0.0
                                : Interp(fin.end.t, fin.dt, static_cast<int>(size))(fin.delta);
    tr.push(fin.end.t, fin.end.u0, fin.end.v, fin.end.l, fin.end.w, f_end,
            E0 - ep - head(d_end, fin.energy_lost), ep);
    if (compliant) tr.compression.push_back(d_end);
    obs.points(std::move(tr));
  }

  const Scene& scene;
  const SolverOptions& opt;
  const LevelSettings& set;
  const IntegralPath path;
  const long long max_work;
  std::vector<std::pair<int, IntegralRun>> runs;
  IntegralRun fin;
  std::optional<IntegralRun> span;  // h = 0, t_max past kH0BalanceSpan μ: the first 40 μ (run)
  double t_fit = 0;  // the time the levels' steps are fitted to (fitted()); 0: uniform in μ
  int refits = 0;
};

IntegralContext::IntegralContext(const Scene& scene, const SolverOptions& opt,
                                 const LevelSettings& set, IntegralPath path, long long max_work)
    : s_(std::make_unique<IntegralState>(scene, opt, set, path, max_work)) {}
IntegralContext::~IntegralContext() = default;
IntegralContext::IntegralContext(IntegralContext&&) noexcept = default;
RunResult IntegralContext::run(const RunRequest& req) { return s_->run(req); }
WorkModel IntegralContext::work_model() const { return s_->work_model(); }
void IntegralContext::preflight() { s_->preflight(); }
void IntegralContext::finish(const LevelSummary* sum, Outcome& o) { s_->finish(sum, o); }
bool IntegralContext::revise(const LevelSummary& sum) { return s_->revise(sum); }

IntegralPath IntegralDiscretisation::chosen(const Scene& scene) const {
  return path == IntegralPath::Auto ? choose_path(scene) : path;
}

// Resolve μ, the support period and the short contact of a stiff support (as moc).
int IntegralDiscretisation::start_resolution(const Scene& scene) const {
  const double beta_ = scene.beta();
  const double scale_tau = std::min({1.0, beta_ > 0 ? 1.0 / beta_ : 1.0,
                                     beta_ > 0 ? std::numbers::pi / std::sqrt(beta_) : 1.0});
  int n = std::max(4, static_cast<int>(std::ceil(8.0 / scale_tau)));
  // A compliant head: eight steps over its own time scale δ_m/v1, δ_m = ((p+1) m v1²/(2K))^(1/(p+1))
  // the compression that stops it against a wall (a stiff head's contact starts in that time).
  if (scene.contact.compliant()) {
    const double v1 = scene.impactor.normal_speed, mu = scene.mass_ratio_time();
    const double need = std::ceil(8.0 * mu * v1 / head_stop_compression(scene));
    if (need > n) n = need < 1e8 ? static_cast<int>(need) : 100'000'000;
    // The moving oscillator (a held spring, perhaps set down with v1 = 0): eight steps over
    // 1/ω0 = √(m/K) as well.
    if (scene.moving_load()) {
      // The spring's stiffness at the static compression (P/K)^(1/p) under the weight: K for p = 1.
      const ContactParams& c = scene.contact;
      const double P = scene.impactor.force;
      const double k_eff = c.exponent == 1 ? c.stiffness
                           : P > 0 ? c.stiffness * c.exponent *
                                         std::pow(P / c.stiffness, (c.exponent - 1) / c.exponent)
                                   : 0.0;
      const double osc = std::ceil(8.0 * mu * std::sqrt(k_eff / scene.impactor.mass));
      if (osc > n) n = osc < 1e8 ? static_cast<int>(osc) : 100'000'000;
    }
  }
  return n;
}

WorkModel IntegralDiscretisation::work_model(const Scene& scene) const {
  return integral_work_model(scene, chosen(scene), static_cast<double>(max_work), 1);
}

// The policy (core/numerics/driver.hpp): h = 0 is exact (the closed form); otherwise the
// levels double in even powers, the estimate the table's (no safety factor), a level started
// only while predicted under 0.4 of the limit (past that the levels stop at the best one and
// the answer says so), and levels that stopped too far apart refused.
DriverSettings IntegralDiscretisation::settings(const Scene& scene,
                                                const SolverOptions& opt) const {
  if (opt.resolution && *opt.resolution < 1)
    throw SolverError("integral: --resolution must be >= 1");
  const IntegralPath c = chosen(scene);
  DriverSettings s;
  s.path = std::string(path_name(c));
  if (c == IntegralPath::H0Ode) {
    // As analytic: u0, u0' exact, l by Odeint at 1e-14 (checked to 1e-12 by its tests).
    s.exact = DriverSettings::Exact{1e-12, "exact (closed form; l' and l by Odeint)", 64};
    return s;
  }
  if (c == IntegralPath::MovingMassEnds) {
    // Spectral panels: one run, its estimate its own (finish_moving: run_mass_ends).
    s.exact = DriverSettings::Exact{
        0.0, "Chebyshev panels between the front arrivals (24 points; estimate: a 20-point "
             "check march, the panels' tails and the image sum against u0)", 1};
    return s;
  }
  s.safety = 1;
  s.stalled_safety = 1;
  s.halving_order = 2;
  s.halving_floor_per_step = 0;
  s.max_stopped_estimate = kMaxStoppedEstimate;
  s.stopped_advice = "use moc";
  LevelSettings& set = s.levels;
  set.exponents = traits().error_exponents;  // trapezoid on a smooth kernel: even powers
  if (c == IntegralPath::Compliant) {
    set.exponents = compliant_error_exponents(scene.contact.exponent);
    s.passes = 1 + 3;  // the fitted end's refits (IntegralState::revise)
    // For a non-integer p the bests converge unevenly while the window fills (the start's
    // fractional powers): on the default scene with K = 100, p = 1.5 the table's estimates ran
    // 6.1e-5, 6.0e-6, 2.9e-9, 1.3e-9, 8.3e-9, 2.6e-9 over the levels, and the answer at the
    // third (2.9e-9) was 7.0e-9 from moc at --tol 1e-11. The estimate (the rate estimate,
    // set below for every path) is taken × 4 there: 1.2e-8 on that scene, whose answer at
    // --tol 1e-6 is 4.7e-9 (t*) and 7.0e-9 (l') from moc's at --tol 1e-11.
    if (fitted_end(scene)) s.safety = 4;
  }
  set.n_start = start_resolution(scene);
  // A central rigid impact on the infinite string at --tol >= 1e-7 starts 2x coarser (at least
  // 2 steps per μ): its fourth level, the first whose rate estimate may stop the levels, meets
  // 1e-7 there, where the start at 8 ran four levels to 64 steps per μ at any --tol. Central
  // β = 0.01, 1, 100 (k = 1e-4, 1, 1e4), four levels: errors against analytic's 4.8e-13,
  // 7.8e-13, 5.3e-11, estimates 4.2e-14 (the rounding floor), 1.4e-11, 2.0e-9. Started 4x
  // coarser the cells fell further (5.8x on β = 0.01) but the estimates were 32x and 38x the
  // errors on β = 1 and 100: a median estimate/error of 16.6 at each --tol 1e-4 … 1e-7 on the
  // honesty test's references, against 7.57 from the start 2x coarser.
  const bool sliding = scene.impactor.tangential_speed != 0;
  if (!opt.resolution && opt.effective_tol() >= kCoarseStartTol && !sliding &&
      rigid_impact_infinite(scene))
    set.n_start = std::max(2, set.n_start / 2);
  set.max_levels = 14;
  set.rate_safety = 2;  // the estimate from the bests' rate (core/numerics/levels.hpp)
  // A rigid skew impact (the point slides): the bests' ratios jump after the first levels, so
  // that the rate from levels 1-3 understated the error (φ0 = 65°-89°, k = 0.01-100 on the
  // default scene: the next ratio up to 118x the last, the answers' errors against moc and
  // integral at --tol 1e-11/1e-12 up to 5.9x their estimates; docs/notes/estimates.md). The
  // error is taken as at least half the table's estimate there: the largest error measured
  // over those levels' bests was 0.23 of it.
  if (sliding && rigid_impact_infinite(scene)) set.rate_floor = 0.5;
  // The next level's cost, known from this one: refuse rather than hang.
  set.work_growth = c == IntegralPath::DirectQuadrature ||
                            (c == IntegralPath::Compliant && scene.string.support_stiffness > 0) ||
                            (c == IntegralPath::MovingForce && !scene.string.infinite())
                        ? 4.2
                        : 2.5;
  set.max_work = 0.4 * static_cast<double>(max_work);
  set.throw_over_work = false;
  return s;
}

IntegralContext IntegralDiscretisation::prepare(const Scene& scene, const SolverOptions& opt,
                                                DriverSettings& s) const {
  return IntegralContext(scene, opt, s.levels, chosen(scene), max_work);
}

}  // namespace stringimpact::convolution
