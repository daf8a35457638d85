// spectral/detail.hpp — internals shared by the periodic (spectral.cpp) and the bounded
// (bounded.cpp) runners: the Gauss rule on a step, the Lagrange basis of the force and l''
// polynomials, the trigamma tail of the kink sums. Not part of the solver's interface.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <chrono>
#include <climits>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <functional>
#include <utility>

#include <Eigen/Dense>

#include "core/contact.hpp"
#include "core/numerics/budget.hpp"
#include "core/numerics/interpolation.hpp"
#include "core/numerics/richardson.hpp"
#include "core/solver.hpp"
#include "spectral/spectral.hpp"

namespace stringimpact::spectral::detail {

constexpr int kQ = 8;           // Gauss–Legendre nodes per step
constexpr int kDeg = 3;         // degree of the force / l'' polynomial (4 is unstable)
constexpr int kInterp = 8;      // points of the end-of-contact interpolation (degree 7)
constexpr double kPhase = 4.0;  // max (ω + a|k|) Δt: 3 rings at the cut-off (spectral.hpp)
// ---- Work and memory limits (spectral.hpp, "WORK AND MEMORY LIMITS"). The work is counted in
// mode updates (one mode advanced over one step for one right-hand side: the time loop costs
// O(M) per step and iteration, no FFT in it), reported as Outcome::cost.work.
constexpr double kMaxWork = 1e9;     // per solve: every level, box growth, the trace rerun
// A contact that never ends (h = 0 on an infinite string) runs its whole t_max on a box that
// grows with it (work ∝ t_max²): a quarter of that, so that such a run stops (or is refused)
// within ~5 s on the 2-core machine (k = 0, t_max = 100 at --tol 1e-4 ran 11 s to a fourth
// level under the full limit).
constexpr double kMaxWorkNeverEnding = 2.5e8;
inline double max_work(const Scene& scene) {
  return scene.contact_never_ends() ? kMaxWorkNeverEnding : kMaxWork;
}
constexpr double kMaxBytes = 2.0 * 1024 * 1024 * 1024;  // the memory of one run
constexpr double kItersPerStep = 3;  // point-step iterations per step, for predictions
                                     // (measured 3.0–3.7 once Δt resolves μ; more when coarse;
                                     // 1 for a symmetric impact: point_iterations)
// Bytes a runner allocates per mode coefficient (periodic: M/2 + 1 complex coefficients; sine:
// M real ones) — the four mode arrays of kDeg + 1 vectors, the block's saved modes, ω, the
// step tables, a snapshot's padded grid — and per time step (the nodal history; the trace).
constexpr double kBytesPerCoefficient = 576;
constexpr double kBytesPerStep = 64, kBytesPerTraceStep = 64;

// 8-point Gauss–Legendre on [0, 1].
constexpr std::array<double, kQ> gauss_x = {
    0.019855071751231856, 0.10166676129318664, 0.2372337950418355, 0.4082826787521751,
    0.5917173212478249,   0.7627662049581645,  0.8983332387068134, 0.9801449282487681};
constexpr std::array<double, kQ> gauss_w = {
    0.050614268145188126, 0.11119051722668724, 0.15685332293894363, 0.18134189168918100,
    0.18134189168918100,  0.15685332293894363, 0.11119051722668724, 0.050614268145188126};

// Σ_{n>x−1} 1/n² = ψ1(x), the trigamma function, x ≥ 1.
inline double trigamma(double x) {
  double s = 0;
  while (x < 10) { s += 1 / (x * x); x += 1; }
  const double r = 1 / x, r2 = r * r;
  return s + r + r2 / 2 + r * r2 * (1.0 / 6 - r2 * (1.0 / 30 - r2 * (1.0 / 42 - r2 / 30)));
}

// The Lagrange basis ℓ_j of kDeg + 1 nodes at offsets θ_j (in units of the step, the step
// being θ ∈ [0, 1]), with the integrals the step needs precomputed at the Gauss nodes.
// Basis(key): uniform nodes θ_j = j − key (the step runs from node key to node key + 1).
struct Basis {
  using Nodes = std::array<double, kDeg + 1>;
  std::array<std::array<double, kDeg + 1>, kDeg + 1> c{};  // monomial coefficients c[j][p]
  std::array<std::array<double, kQ>, kDeg + 1> val{}, ll{};  // ℓ_j, ∫∫ℓ_j at Gauss nodes
  std::array<double, kDeg + 1> il1{}, ll1{}, d1{};  // ∫_0^1 ℓ, ∫_0^1 (1−θ)ℓ, ℓ'(1)

  static Nodes uniform(int key) {
    Nodes o{};
    for (int i = 0; i <= kDeg; ++i) o[i] = i - key;
    return o;
  }
  explicit Basis(int key = kDeg - 1) : Basis(uniform(key)) {}
  explicit Basis(const Nodes& off) {
    for (int j = 0; j <= kDeg; ++j) {
      std::array<double, kDeg + 1> p{};
      p[0] = 1;
      double den = 1;
      int deg = 0;
      for (int i = 0; i <= kDeg; ++i) {
        if (i == j) continue;
        const double oi = off[i];
        for (int q = deg + 1; q >= 1; --q) p[q] = p[q - 1] - oi * p[q];
        p[0] *= -oi;
        ++deg;
        den *= (off[j] - off[i]);
      }
      for (int q = 0; q <= kDeg; ++q) c[j][q] = p[q] / den;
      for (int g = 0; g < kQ; ++g) {
        val[j][g] = value(j, gauss_x[g]);
        ll[j][g] = second_integral(j, gauss_x[g]);
      }
      il1[j] = integral(j, 1);
      ll1[j] = second_integral(j, 1);
      d1[j] = derivative(j, 1);
    }
  }
  double value(int j, double th) const {
    double s = 0;
    for (int q = kDeg; q >= 0; --q) s = s * th + c[j][q];
    return s;
  }
  double derivative(int j, double th) const {  // ℓ_j'(θ)
    double s = 0;
    for (int q = kDeg; q >= 1; --q) s = s * th + q * c[j][q];
    return s;
  }
  double integral(int j, double th) const {  // ∫_0^θ ℓ_j
    double s = 0;
    for (int q = kDeg; q >= 0; --q) s = s * th + c[j][q] / (q + 1);
    return s * th;
  }
  double second_integral(int j, double th) const {  // ∫_0^θ (θ − σ) ℓ_j(σ) dσ
    double s = 0;
    for (int q = kDeg; q >= 0; --q) s = s * th + c[j][q] / ((q + 1) * (q + 2));
    return s * th * th;
  }
};

// cos ωh, sin(ωh)/ω, ω sin ωh and the Duhamel weights (h w_g sin(ω(1−θ_g)h)/ω, h w_g
// cos(…)) of one step length h, per mode (ω = 0: the limits).
struct StepTable {
  double h = -1;
  std::vector<double> cw, sw, wsw, Ks, Kc;
};

inline void make_step_table(StepTable& tab, const std::vector<double>& om, double h) {
  const std::size_t n1 = om.size();
  tab.h = h;
  tab.cw.resize(n1); tab.sw.resize(n1); tab.wsw.resize(n1);
  tab.Ks.resize(n1 * kQ); tab.Kc.resize(n1 * kQ);
  for (std::size_t n = 0; n < n1; ++n) {
    const double w = om[n];
    tab.cw[n] = std::cos(w * h);
    tab.sw[n] = w > 0 ? std::sin(w * h) / w : h;
    tab.wsw[n] = w * std::sin(w * h);
    for (int g = 0; g < kQ; ++g) {
      const double r = (1 - gauss_x[g]) * h;
      tab.Ks[n * kQ + g] = h * gauss_w[g] * (w > 0 ? std::sin(w * r) / w : r);
      tab.Kc[n * kQ + g] = h * gauss_w[g] * std::cos(w * r);
    }
  }
}

// The fronts emitted at t = 0: slope jumps jR, jL and u_xx jumps A + B t (d'Alembert, plus
// the Klein–Gordon transport along the front). Near the right front u = f(t − x/a) with
// u0(t) = f(t − l/a), f'' = (u0'' + f' l''/a)/(1 − l'/a)², f' = u0'/(1 − l'/a); on the left
// u = g(t + x/a) likewise; along a front d/dt u_xx(inside) = ±h² s/(2a), s the inside slope.
struct InitialFronts {
  double jR, jL, AR, BR, AL, BL;
};
inline InitialFronts initial_fronts(double rho, double a, double m, double h, double v1,
                                    double w0, double P = 0) {
  // (P: a weight on the point, m u0''(0+) = F0 − P.)
  const double F0 = 2 * rho * a * v1, acc = (F0 - P) / m;
  const double G0 = -acc * v1 * w0 / (a * a - w0 * w0);
  const double cR = 1 - w0 / a, cL = 1 + w0 / a;
  const double fpp = (acc + (-v1 / cR) * G0 / a) / (cR * cR);
  const double gpp = (acc - (-v1 / cL) * G0 / a) / (cL * cL);
  InitialFronts f;
  f.jR = -v1 / (a - w0);
  f.jL = -v1 / (a + w0);
  f.AR = -fpp / (a * a);
  f.BR = h * h * f.jR / (2 * a);
  f.AL = gpp / (a * a);
  f.BL = -h * h * f.jL / (2 * a);
  return f;
}

// A central impact (v2 = 0) on the infinite string, or in the middle of one with two fixed
// ends, is symmetric under the mirror through the point: l ≡ 0 and ⟨u_x⟩ = 0 there exactly
// (spectral.hpp, STABILITY). The runners then set l'' = 0, and the point step needs one pass.
// The largest value of a unimodal f on [lo, hi] by golden-section search (to 1e-15 of hi): the
// peak of an interpolant around its largest sample (a compliant head's max force, compression).
template <class F>
double golden_max(F&& f, double lo, double hi) {
  const double gr = 0.5 * (std::sqrt(5.0) - 1);
  for (int it = 0; it < 80 && hi - lo > 1e-15 * hi; ++it) {
    const double c = hi - gr * (hi - lo), d = lo + gr * (hi - lo);
    if (f(c) > f(d)) hi = d; else lo = c;
  }
  return f(0.5 * (lo + hi));
}

// (Or a head guided at x0: impactor.path = "prescribed" with v2 = 0, l ≡ x0 as well.)
inline bool symmetric_impact(const Scene& s) {
  if (s.impactor.tangential_speed != 0) return false;
  if (s.impactor.prescribed()) return true;
  const auto& str = s.string;
  if (str.infinite()) return true;
  return str.left_end && str.right_end &&
         s.impactor.position - *str.left_end == *str.right_end - s.impactor.position;
}

// Point-step iterations per step, for predictions: one pass for a symmetric impact (the force
// is solved exactly for a given path), kItersPerStep otherwise (measured 3.0–3.7).
inline double point_iterations(const Scene& s) { return symmetric_impact(s) ? 1 : kItersPerStep; }

// The exception of a run that reached its work budget (SpectralSettings::max_work): the level
// driver keeps the levels it has, a single run reports it.
class WorkLimitError : public SolverError {
 public:
  using SolverError::SolverError;
};

// Three significant digits; past double range "over 1.8e+308" (core's prediction_text).
inline std::string g3(double x) { return stringimpact::detail::prediction_text(x, 3); }

// The predicted cost of a run (or of a run with its box growth, run_sized): work in mode
// updates, the memory of the largest run, and the final run's modes, horizon and steps.
struct RunCost {
  double work = 0, bytes = 0;
  double modes = 0, horizon = 0, steps = 0, box = 0;  // box: its length
};

// Memory of a run with `coefficients` mode coefficients over `steps` steps.
inline double run_bytes(double coefficients, double steps, bool trace) {
  return coefficients * kBytesPerCoefficient +
         steps * (kBytesPerStep + (trace ? kBytesPerTraceStep : 0));
}

// Refuses a run before it allocates more than the memory limit (the runners' constructors).
inline void check_memory(double coefficients, const char* what) {
  const double bytes = run_bytes(coefficients, 0, false);
  if (bytes > kMaxBytes)
    throw SolverError(std::string("spectral: ") + what + " need ~" + g3(bytes / (1 << 30)) +
                      " GiB for the modes alone, over the memory limit " +
                      g3(kMaxBytes / (1 << 30)) + " GiB");
}

// Progress lines (SolverOptions::progress) on stderr during a run, at most one a second.
class ProgressClock {
 public:
  explicit ProgressClock(bool on) : on_(on), last_(std::chrono::steady_clock::now()) {}
  bool due() {
    if (!on_) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::seconds(1)) return false;
    last_ = now;
    return true;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point last_;
};

// The budget check of a run, every block: over it, a WorkLimitError that says where.
inline void check_budget(long long work, double max_work, int modes, double t, double t_max) {
  if (static_cast<double>(work) > max_work)
    throw WorkLimitError("spectral: the run at " + std::to_string(modes) + " modes reached its "
                         "work budget (" + g3(max_work) + " mode updates) at t = " + g3(t) +
                         " of t_max = " + g3(t_max) + " before the contact ended");
}

// The point's polynomials on a block: u0 and u0' at the block's nodes, affine in the unknown
// forces (entry 0 the known part, entry v the coefficient of the block's v-th force).
using Affine = std::array<double, kDeg + 2>;
using Coef = std::array<std::array<double, kQ>, kDeg + 2>;

// Restart a block from its saved initial modes (U0, Ud0: the base vector) with zero response
// vectors, and the point's affine state at the block start. T: the mode scalar (complex
// Fourier or real sine coefficients).
template <class T>
void restart_block(std::vector<T>& U, std::vector<T>& Ud, const std::vector<T>& U0,
                   const std::vector<T>& Ud0, Affine& u0a, Affine& va, double u0, double v) {
  std::fill(U.begin(), U.end(), T{});
  std::fill(Ud.begin(), Ud.end(), T{});
  std::copy(U0.begin(), U0.end(), U.begin());
  std::copy(Ud0.begin(), Ud0.end(), Ud.begin());
  u0a = {};
  va = {};
  u0a[0] = u0;
  va[0] = v;
}

// The point passed the wave speed in a step (point_step): a step too coarse for a kick, which
// a finer level may follow (SpectralState::retry).
class WaveSpeedError : public SolverError {
 public:
  using SolverError::SolverError;
};

// One step (length h) of the point inside a block: l at the Gauss nodes and at the step end,
// l' at the end, the Duhamel coefficients of the force (load(x): the force density of a unit
// force x on the modes), and u0, u0' at the step end (from those at its start), affine in the
// unknown forces. unknown(node) is the node's force index in the block (0: known).
template <class Unknown, class Load>
void point_step(const Basis& B, int s0, double h, double m, double a, double l, double w,
                const std::vector<double>& F, const std::vector<double>& G, int nvec,
                const Unknown& unknown, const Load& load, std::array<double, kQ>& lg,
                double& lend, double& wend, Coef& coef, const Affine& u0a_prev,
                const Affine& va_prev, Affine& u0a, Affine& va, double P = 0) {
  lend = l + h * w;
  wend = w;
  for (int g = 0; g < kQ; ++g) lg[g] = l + h * w * gauss_x[g];
  coef = {};
  u0a = u0a_prev;
  va = va_prev;
  for (int v = 0; v < nvec; ++v) u0a[v] += h * va_prev[v];
  for (int j = 0; j <= kDeg; ++j) {
    const int node = s0 + j, v = unknown(node);
    const double Fk = v ? 1.0 : F[node];
    for (int g = 0; g < kQ; ++g) {
      lg[g] += h * h * B.ll[j][g] * G[node];
      coef[v][g] -= load(B.val[j][g] * Fk);
    }
    lend += h * h * B.ll1[j] * G[node];
    wend += h * B.il1[j] * G[node];
    u0a[v] += h * h * B.ll1[j] * Fk / m;
    va[v] += h * B.il1[j] * Fk / m;
  }
  if (P != 0) {  // a weight on the point (MOVING LOADS): m u0'' = F − P
    u0a[0] -= 0.5 * h * h * P / m;
    va[0] -= h * P / m;
  }
  if (!(std::abs(wend) < a))
    throw WaveSpeedError("spectral: the point reached the wave speed (|l'| ≥ a)");
}

// The continuity row of node i of a block before the kink tails: u0' = ⟨u_t⟩ + l'⟨u_x⟩ at
// the point, affine in the unknown forces (su*: the sums of pass(), nvec per node).
inline Affine continuity_row(const std::vector<double>& sut, const std::vector<double>& sux,
                             const Affine& va, int i, int nvec, double w) {
  Affine row{};
  for (int v = 0; v < nvec; ++v) row[v] = sut[i * nvec + v] + w * sux[i * nvec + v] - va[v];
  return row;
}

// Solve the block's continuity rows (row[0] the known part) for its forces F[n0 + 1 …].
inline void solve_forces(const std::vector<Affine>& rows, int n0, std::vector<double>& F) {
  const int nb = static_cast<int>(rows.size()), nvec = nb + 1;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nb, nb);
  Eigen::VectorXd rhs(nb);
  for (int i = 0; i < nb; ++i) {
    rhs(i) = -rows[i][0];
    for (int v = 1; v < nvec; ++v) A(i, v - 1) = rows[i][v];
  }
  const Eigen::VectorXd Fs = A.fullPivLu().solve(rhs);
  for (int i = 0; i < nb; ++i) F[n0 + i + 1] = Fs(i);
}

// ⟨u_x⟩ at node i of the block from the pass sums, with the solved forces.
inline double mean_slope(const std::vector<double>& sux, int i, int nvec,
                         const std::vector<double>& F, int n0) {
  double ux = sux[i * nvec];
  for (int v = 1; v < nvec; ++v) ux += sux[i * nvec + v] * F[n0 + v];
  return ux;
}

// F' at the end of a step of length h, from the step's polynomial on nodes s0 … s0 + kDeg.
inline double force_rate(const Basis& B, const std::vector<double>& F, int s0, double h) {
  double Fd = 0;
  for (int j = 0; j <= kDeg; ++j) Fd += B.d1[j] * F[s0 + j] / h;
  return Fd;
}

// Commit a converged block: combine the response vectors (stride n1) into the modes with the
// solved forces F[n0 + v], and the point's u0, u0' at the block's nodes.
template <class T>
void commit_block(std::vector<T>& U, std::vector<T>& Ud, std::size_t n1, int n0, int nb,
                  const std::vector<double>& F, const std::vector<Affine>& u0a,
                  const std::vector<Affine>& va, std::vector<double>& u0,
                  std::vector<double>& v) {
  const int nvec = nb + 1;
  for (std::size_t n = 0; n < n1; ++n) {
    T u = U[n], ud = Ud[n];
    for (int k = 1; k < nvec; ++k) {
      u += F[n0 + k] * U[k * n1 + n];
      ud += F[n0 + k] * Ud[k * n1 + n];
    }
    U[n] = u;
    Ud[n] = ud;
  }
  for (int i = 1; i <= nb; ++i) {
    double x = u0a[i][0], y = va[i][0];
    for (int k = 1; k < nvec; ++k) { x += u0a[i][k] * F[n0 + k]; y += va[i][k] * F[n0 + k]; }
    u0[n0 + i] = x;
    v[n0 + i] = y;
  }
}

// ---- The compliant head (spectral.hpp, COMPLIANT HEAD): F = K δ₊^p (1 + α δ')₊.
struct HeadLaw {
  double K = 0, p = 1, alpha = 0;
  // A held linear spring (MOVING LOADS: contact.hold, p = 1, α = 0): F = K δ of either sign.
  bool held = false;
  double force(double d, double dd) const {
    if (held) return K * d;
    if (!(d > 0)) return 0;
    const double damp = 1 + alpha * dd;
    return damp > 0 ? K * std::pow(d, p) * damp : 0.0;
  }
  // ∂F/∂δ and ∂F/∂δ' (0 where F = 0).
  void slopes(double d, double dd, double& fd, double& fdd) const {
    fd = fdd = 0;
    if (held) { fd = K; return; }
    if (!(d > 0) || !(1 + alpha * dd > 0)) return;
    const double dp = std::pow(d, p);
    fd = K * p * (dp / d) * (1 + alpha * dd);
    fdd = K * dp * alpha;
  }
  double potential(double d) const {
    if (held) return 0.5 * K * d * d;
    return d > 0 ? K * std::pow(d, p + 1) / (p + 1) : 0.0;
  }
  double loss_rate(double d, double dd) const {
    return d > 0 && 1 + alpha * dd > 0 ? K * std::pow(d, p) * alpha * dd * dd : 0.0;
  }
};
inline HeadLaw head_law(const Scene& s) {
  return {s.contact.stiffness, s.contact.exponent, s.contact.damping};
}

// The head's forces of a block: F_i = F(δ_i, δ'_i) at its nodes n0 + 1 … n0 + nb, with δ_i
// and δ'_i affine in them (d, dd: entry 0 the known part, entry v the v-th force's
// coefficient). One force (a step): g(f) = f − F(A + Bf, C + Df) rises from g(0) ≤ 0 (B, D < 0:
// more force, less compression), bracketed Newton. Several (the start block): Newton from the
// guesses in F, the step halved while the residual does not fall. `scale`: the force scale.
inline void solve_head_forces(const HeadLaw& law, const std::vector<Affine>& d,
                              const std::vector<Affine>& dd, int n0, std::vector<double>& F,
                              double scale) {
  const int nb = static_cast<int>(d.size());
  if (law.held) {  // linear: (I − K d_F) f = K d_0
    Eigen::MatrixXd J = Eigen::MatrixXd::Identity(nb, nb);
    Eigen::VectorXd rhs(nb);
    for (int i = 0; i < nb; ++i) {
      rhs(i) = law.K * d[i][0];
      for (int v = 1; v <= nb; ++v) J(i, v - 1) -= law.K * d[i][v];
    }
    const Eigen::VectorXd f = J.fullPivLu().solve(rhs);
    for (int i = 0; i < nb; ++i) F[n0 + i + 1] = f(i);
    return;
  }
  if (nb == 1) {
    const double A = d[0][0], B = d[0][1], C = dd[0][0], D = dd[0][1];
    const auto g = [&](double f) { return f - law.force(A + B * f, C + D * f); };
    const double F0 = law.force(A, C);
    if (!(F0 > 0)) { F[n0 + 1] = 0; return; }
    double lo = 0, hi = std::numeric_limits<double>::infinity();
    if (B < 0) hi = -A / B;
    if (law.alpha > 0 && D < 0) hi = std::min(hi, -(1 + law.alpha * C) / (law.alpha * D));
    if (!(hi < std::numeric_limits<double>::infinity())) {
      hi = std::max(F0, scale);
      for (int k = 0; k < 200 && !(g(hi) > 0); ++k) hi *= 2;
    }
    double f = std::min(F0, 0.5 * (lo + hi));
    for (int it = 0; it < 200; ++it) {
      const double gf = g(f);
      if (gf == 0) break;
      (gf < 0 ? lo : hi) = f;
      double fd, fdd;
      law.slopes(A + B * f, C + D * f, fd, fdd);
      const double dg = 1 - fd * B - fdd * D;
      double next = f - gf / dg;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool done = std::abs(next - f) <= 1e-16 * std::max(std::abs(f), 1e-300) ||
                        hi - lo <= 4e-16 * hi;
      f = next;
      if (done) break;
    }
    F[n0 + 1] = f;
    return;
  }
  Eigen::VectorXd f(nb), r(nb);
  for (int i = 0; i < nb; ++i) f(i) = std::max(0.0, F[n0 + i + 1]);
  auto residual = [&](const Eigen::VectorXd& x, Eigen::VectorXd& res) {
    for (int i = 0; i < nb; ++i) {
      double di = d[i][0], ddi = dd[i][0];
      for (int v = 1; v <= nb; ++v) { di += d[i][v] * x(v - 1); ddi += dd[i][v] * x(v - 1); }
      res(i) = x(i) - law.force(di, ddi);
    }
    return res.cwiseAbs().maxCoeff();
  };
  double norm = residual(f, r);
  bool ok = norm <= 1e-15 * scale;
  for (int it = 0; it < 100 && !ok; ++it) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Identity(nb, nb);
    for (int i = 0; i < nb; ++i) {
      double di = d[i][0], ddi = dd[i][0];
      for (int v = 1; v <= nb; ++v) { di += d[i][v] * f(v - 1); ddi += dd[i][v] * f(v - 1); }
      double fd, fdd;
      law.slopes(di, ddi, fd, fdd);
      for (int v = 1; v <= nb; ++v) J(i, v - 1) -= fd * d[i][v] + fdd * dd[i][v];
    }
    const Eigen::VectorXd step = J.fullPivLu().solve(r);
    double lam = 1;
    Eigen::VectorXd trial(nb), rt(nb);
    double nt = norm;
    for (int k = 0; k < 40; ++k, lam *= 0.5) {
      trial = (f - lam * step).cwiseMax(0.0);
      nt = residual(trial, rt);
      if (nt < norm || !(nt > 1e-15 * scale)) break;
    }
    const double change = (trial - f).cwiseAbs().maxCoeff();
    f = trial;
    r = rt;
    norm = nt;
    ok = norm <= 1e-14 * scale || change <= 1e-16 * std::max(f.cwiseAbs().maxCoeff(), 1e-300);
  }
  if (!ok) throw SolverError("spectral: the compliant head's start did not converge");
  for (int i = 0; i < nb; ++i) F[n0 + i + 1] = f(i);
}

// The fronts a compliant head emits at t = 0 (both runners): F(0+) = 0, so no slope jump; for
// p = 1, F'(0+) = K v1 (1 + α v1) and the string under the point W' = −F/(2ρa) (any l'), so
// the fronts carry a constant u_xx jump from W''(0+) = −F'(0+)/(2ρa) (initial_fronts with
// u0'' → W''); p > 1: F'(0+) = 0, the fronts are smoother (u ~ (t − |x|/a)^(p+1)).
inline InitialFronts compliant_fronts(double rho, double a, double v1, double w0,
                                      const HeadLaw& law) {
  InitialFronts f{0, 0, 0, 0, 0, 0};
  if (law.p == 1) {
    const double Wdd = -law.K * v1 * (1 + law.alpha * v1) / (2 * rho * a);
    const double cR = 1 - w0 / a, cL = 1 + w0 / a;
    f.AR = -Wdd / (cR * cR * a * a);
    f.AL = Wdd / (cL * cL * a * a);
  }
  return f;
}

// The head's step of a block (both runners). rows[i] is δ' at node n0 + i + 1 (the continuity
// row: ⟨u_t⟩ + l'⟨u_x⟩ − u0' at the point), affine in the block's forces; δ follows from it on
// the steps' cubic, δ_{n+1} = δ_n + h Σ_j ∫ℓ_j δ'_j, so that F = K δ₊^p (1 + αδ')₊ is one
// monotone equation per step (nb equations in a start block). step(i) gives step i's basis,
// its first node and its length; D, Dd: δ and δ' at the nodes; dl: the block's δ, affine.
struct HeadStep {
  const Basis* B;
  int s0;
  double h;
};
template <class StepOf>
void head_block_forces(const HeadLaw& law, const std::vector<Affine>& rows, int n0, int nb,
                       const std::vector<double>& D, const std::vector<double>& Dd,
                       std::vector<double>& F, double scale, const StepOf& step,
                       std::vector<Affine>& dl) {
  dl.assign(nb, Affine{});
  Affine prev{};
  prev[0] = D[n0];
  for (int i = 0; i < nb; ++i) {
    const HeadStep st = step(i);
    Affine cur = prev;
    for (int j = 0; j <= kDeg; ++j) {
      const int nd = st.s0 + j, v = nd > n0 && nd <= n0 + nb ? nd - n0 : 0;
      const double c = st.h * st.B->il1[j];
      if (v)
        for (int q = 0; q <= nb; ++q) cur[q] += c * rows[v - 1][q];
      else
        cur[0] += c * Dd[nd];
    }
    dl[i] = cur;
    prev = cur;
  }
  solve_head_forces(law, dl, rows, n0, F, scale);
}

// δ, δ' and the damping's loss ∫ K δ^p α δ'² dt at the block's nodes, with its solved forces.
template <class StepOf>
void head_block_commit(const HeadLaw& law, const std::vector<Affine>& dl,
                       const std::vector<Affine>& rows, int n0, int nb,
                       const std::vector<double>& F, std::vector<double>& D,
                       std::vector<double>& Dd, std::vector<double>& lost, const StepOf& step) {
  for (int i = 0; i < nb; ++i) {
    double d = dl[i][0], dd = rows[i][0];
    for (int v = 1; v <= nb; ++v) { d += dl[i][v] * F[n0 + v]; dd += rows[i][v] * F[n0 + v]; }
    D[n0 + i + 1] = d;
    Dd[n0 + i + 1] = dd;
  }
  for (int i = 0; i < nb; ++i) {
    const HeadStep st = step(i);
    double inc = 0;
    for (int j = 0; j <= kDeg; ++j)
      inc += st.B->il1[j] * law.loss_rate(D[st.s0 + j], Dd[st.s0 + j]);
    lost[n0 + i + 1] = lost[n0 + i] + st.h * inc;
  }
}

// The compliant head's own time for the modes of the first level (COMPLIANT HEAD): δ_m/v1,
// δ_m = ((p+1) m v1²/(2K))^(1/(p+1)) the compression that stops it against a wall, or, if
// shorter, 6 τ_r: a stiff head relaxes against the string's impedance 2ρa in τ_r = δ_s/(p v1),
// δ_s = (2ρa v1/K)^(1/p) the compression that carries the string's reaction, and the step's
// force law is a stiff equation there (the contact "ended" spuriously at K = 1e8 with Δt ≈
// 10 τ_r; stable at Δt ≈ τ_r/2, K = 1e3, p = 2.5: 6 τ_r at 8 points is Δt ≈ 0.08 of it).
inline double head_relax_time(const Scene& scene) {
  const ContactParams& c = scene.contact;
  const double v1 = scene.impactor.normal_speed;
  const double rho = scene.string.density, a = scene.string.wave_speed();
  const double ds = std::exp(std::log(2 * rho * a * v1 / c.stiffness) / c.exponent);
  return ds / (c.exponent * v1);
}
inline double head_time(const Scene& scene) {
  const double dm = head_stop_compression(scene);
  return std::min(dm / scene.impactor.normal_speed, 6 * head_relax_time(scene));
}

// The run's length for the work predictions (Plan::T). Rigid: core's
// contact_duration_lower_bound. A compliant head (α = 0): its own time scale, t_w ζ'² (at least
// t_w), 0.9 of it, where t_w = 2 (δ_m/v1) ∫_0^1 dx/√(1 − x^(p+1)) is its contact against a wall
// and ζ' = t_w/(2π τ_r) its damping ratio against the string's impedance (ζ' = √(Km)/(4ρa) at
// p = 1): a stiff head sinks in within τ_r and the string carries the load, so the contact
// lasts longer the stiffer the head, up to the rigid one — capped by core's rigid bound, never
// below core's compliant one (a quarter of 2δ_m/v1). An empirical bound, like core's: on the
// infinite string, β = 0.1, 1, 10, φ0 = 0°, 45°, p = 1, 1.5, 2.5, K = 0.1 … 100 (moc), t*
// over it 1.13–15.8 (t_w/√(1 − ζ²), exact at h = 0, p = 1, failed for p = 2.5 at
// ζ' = 0.9, β = 0.1; the rigid bound itself for ζ' ≥ 1 failed at β = 0.1, the head thrown back
// after 0.25–0.4 of it). With fixed ends a contact that lasts less than the reflections' d/a
// is the infinite string's. α > 0 (the damping may shorten the restitution): core's bound.
inline double predicted_run_length(const Scene& scene) {
  const double lower = contact_duration_lower_bound(scene);
  const ContactParams& c = scene.contact;
  if (!c.compliant() || c.damping > 0) return lower;
  Scene rigid = scene;
  rigid.contact = ContactParams{};
  const double rigid_bound = contact_duration_lower_bound(rigid);
  const double q = c.exponent + 1;
  const double Iq =
      std::tgamma(1 / q) * std::sqrt(std::numbers::pi) / (q * std::tgamma(1 / q + 0.5));
  const double tw = 2 * head_stop_compression(scene) / scene.impactor.normal_speed * Iq;
  const double zeta = tw / (2 * std::numbers::pi * head_relax_time(scene));
  const double head = 0.9 * tw * std::max(1.0, zeta * zeta);
  return std::max(lower, std::min(rigid_bound, head));
}

// ---- The level drivers of spectral.cpp (SpectralSolver::solve) and bounded.cpp
// (bounded_solve): Richardson extrapolation in 1/M over runs at M, 2M, 4M, …

using Summary = std::array<double, 5>;  // t*, u0', l', l, u0 at the contact end

inline Summary summary_vector(const SpectralRun& r) {
  return {r.end.t, r.end.v, r.end.w, r.end.l, r.end.u0};
}

// Scales of the summary's entries (relative errors), V0 the impact speed.
inline Summary error_scales(const SpectralRun& r, double mu, double V0) {
  const double ts = std::max(r.end.t, mu * 1e-3);
  return Summary{ts, V0, V0, V0 * ts, V0 * mu};
}

// The first horizon: a guess of the contact time (τ* ≈ π/√β for a stiff support).
inline double contact_time_guess(double beta, double mu, double t_max) {
  return beta > 0 ? std::min(t_max, 1.5 * std::numbers::pi * mu / std::sqrt(beta)) : t_max;
}

// Run at `modes`; while the run ran out of its box (box_exceeded) before the contact ended,
// grow the horizon (doubled, capped at t_max; grow_modes(modes, old horizon, new horizon)
// gives the modes for the grown box) and run again. Returns the run and whether
// it had to grow.
template <class Run, class GrowModes>
std::pair<SpectralRun, bool> run_sized(SpectralSettings& st, int modes, bool trace, bool snaps,
                                       double t_max, const Run& run, const GrowModes& grow_modes,
                                       const std::string& failure) {
  for (int grow = 0; grow < 12; ++grow) {
    st.modes = modes;
    st.record_trace = trace;
    st.want_snapshots = snaps;
    SpectralRun r = run(st);
    if (!r.box_exceeded) return std::pair{r, grow > 0};
    const double old = st.horizon;
    st.horizon = std::min(t_max, 2 * st.horizon);
    modes = grow_modes(modes, old, st.horizon);
  }
  throw SolverError(failure);
}

// ---- Predicting the work before it is done. Each runner supplies
//   predict(M, H, T, trace) → RunCost   a run_sized at M modes from horizon H, over a run of
//                                       length T (the contact, or t_max), box growth included
// and the solver asks, before any run: does the coarsest level fit (supports())? do the
// first two levels (--tol: the least that estimates an error) fit? does --resolution N
// (the run at N and the one at N/2 for the estimate) fit? T is core's
// contact_duration_lower_bound(scene): the predictions err low, so a refusal does not turn
// away a run that would have fitted (and one that passes may still stop at the limit between
// levels, with the reason).

struct Plan {
  double M0 = 0;  // modes of the coarsest --tol level (may exceed int: then refused)
  double H0 = 0;  // its horizon
  double T = 0;   // the run's length, at least: predicted_run_length(scene)
};

inline std::string fit_text(const RunCost& c, double work, double limit) {
  std::string s(1, '~');  // (appended piecewise: GCC 12 warns falsely on "~" + string)
  s.append(g3(work)).append(" mode updates");
  if (work > limit) s.append(" (work limit ").append(g3(limit)).append(")");
  if (c.bytes > kMaxBytes)
    s.append(" and ~").append(g3(c.bytes / (1 << 30))).append(" GiB (memory limit ")
        .append(g3(kMaxBytes / (1 << 30))).append(" GiB)");
  return s;
}

// supports(): the coarsest level alone, over the shortest run the scene allows. Empty if it
// fits; otherwise the reason, with the largest run.t_max that would fit.
template <class PlanF, class Predict>
std::string coarsest_refusal(const Scene& scene, const PlanF& plan, const Predict& predict) {
  const Plan p = plan(scene);
  const RunCost c = predict(scene, p.M0, p.H0, p.T, false);
  if (c.work <= max_work(scene) && c.bytes <= kMaxBytes) return {};
  const double mu = scene.mass_ratio_time();
  auto fits = [&](double t_max) {
    Scene s = scene;
    s.run.t_max = t_max;
    const Plan q = plan(s);
    const RunCost d = predict(s, q.M0, q.H0, q.T, false);
    return d.work <= max_work(s) && d.bytes <= kMaxBytes;
  };
  std::string advice;
  double lo = scene.run.t_max * 1e-9, hi = scene.run.t_max;
  if (!fits(lo)) {
    advice = "no run.t_max makes it fit";
  } else {
    for (int i = 0; i < 60 && hi > lo * (1 + 1e-3); ++i) {
      const double mid = std::sqrt(lo * hi);
      (fits(mid) ? lo : hi) = mid;
    }
    advice = "run.t_max <= " + g3(lo / mu) + " mu fits (the state at t_max is then reported)";
  }
  const double a = scene.string.wave_speed(), x0 = scene.impactor.position;
  const bool by_t_max = p.T >= scene.run.t_max;
  std::string end_note;  // a fixed end bounds the contact from below too (d/a)
  if (!scene.string.infinite()) {
    double d = std::numeric_limits<double>::infinity();
    if (scene.string.left_end) d = x0 - *scene.string.left_end;
    if (scene.string.right_end) d = std::min(d, *scene.string.right_end - x0);
    end_note = " with the nearer fixed end " + g3(d / (a * mu)) + " a mu away";
  }
  return "spectral: the coarsest level alone (" + g3(c.modes) + " modes for a box " +
         g3(c.box / (a * mu)) + " a mu long, ~" + g3(c.steps) + " steps over a run of at least " +
         g3(p.T / mu) + " mu = m/(2 rho a): " +
         (by_t_max ? std::string("run.t_max, the contact does not end sooner")
                   : "the shortest contact at beta = " + g3(scene.beta()) + end_note) +
         ") needs " + fit_text(c, c.work, max_work(scene)) + "; " + advice;
}

// --tol: the first two levels (the least that estimates an error), the box resized to the
// contact after the first (resized(M, old H, new H)) as the solve does, and the
// trace rerun at the second if asked for. Throws the refusal.
template <class Predict, class Resized>
void check_first_levels(const Scene& scene, const SolverOptions& opt, const Plan& p, bool resize,
                        bool rerun, const Predict& predict, const Resized& resized) {
  const RunCost c0 = predict(scene, p.M0, p.H0, p.T, false);
  double work = c0.work, M1 = c0.modes, H1 = c0.horizon;
  if (resize) {
    const double need = std::min(scene.run.t_max, 1.15 * p.T);
    if (need < 0.8 * H1) {
      M1 = resized(M1, H1, need);
      H1 = need;
      work += predict(scene, M1, H1, p.T, false).work;
    }
  }
  const RunCost c1 = predict(scene, 2 * M1, H1, p.T, rerun && opt.record_trace);
  work += c1.work * (rerun ? 2 : 1);
  if (work <= max_work(scene) && c1.bytes <= kMaxBytes) return;
  throw SolverError("spectral: --tol " + g3(opt.effective_tol()) + " needs at least two levels " +
                    "(the first at " + g3(c0.modes) + " modes, the second at " + g3(c1.modes) +
                    (resize ? " once the box is sized to the contact" : "") + ", ~" +
                    g3(c1.steps) + " steps over a "
                    "run of at least " + g3(p.T / scene.mass_ratio_time()) + " mu = m/(2 rho a)" +
                    (rerun ? ", and the trace rerun" : "") + "): " + fit_text(c1, work, max_work(scene)) +
                    "; lower run.t_max or use another solver");
}

// --resolution N: the run at N (box growth included) and the one at N/2 on the final box.
template <class Predict, class Coarse>
RunCost resolution_cost(const Scene& scene, double N, double H0, double T, bool trace,
                        const Predict& predict, const Coarse& coarse_modes) {
  RunCost f = predict(scene, N, H0, T, trace);
  const RunCost c = predict(scene, coarse_modes(f.modes), f.horizon, T, false);
  f.work += c.work;
  return f;
}
template <class Predict, class Coarse>
void check_resolution(const Scene& scene, long long given, long long N, double H0, double T,
                      bool trace, const Predict& predict, const Coarse& coarse_modes) {
  const RunCost f = resolution_cost(scene, double(N), H0, T, trace, predict, coarse_modes);
  auto fits = [&](const RunCost& c) {
    return c.work <= max_work(scene) && c.bytes <= kMaxBytes;
  };
  if (fits(f)) return;
  std::string advice;
  if (!fits(resolution_cost(scene, 8, H0, T, trace, predict, coarse_modes))) {
    advice = "no --resolution fits a run this long: lower run.t_max";
  } else {
    long long lo = 8, hi = N;  // lo fits, hi does not
    while (hi - lo > 1) {
      const long long mid = lo + (hi - lo) / 2;
      (fits(resolution_cost(scene, double(mid), H0, T, trace, predict, coarse_modes)) ? lo : hi) =
          mid;
    }
    advice = "the largest --resolution that fits is " + std::to_string(lo);
  }
  throw SolverError("spectral: --resolution " + std::to_string(given) + " needs " + fit_text(f, f.work, max_work(scene)) +
                    " (" + g3(f.modes) + " modes over ~" + g3(f.steps) + " steps of a run of at least " +
                    g3(T / scene.mass_ratio_time()) + " mu = m/(2 rho a), and the run at half the "
                    "modes for the error estimate); " + advice);
}

// The next level's cost: the prediction at 2M over the run just seen (its length), calibrated
// by the measured work of that run against the prediction at M.
template <class Predict>
RunCost next_level_cost(const Scene& scene, const Predict& predict, int M, double H,
                        const SpectralRun& r, bool trace) {
  const double T = r.ended ? r.end.t : scene.run.t_max;
  const RunCost now = predict(scene, double(M), H, T, false);
  RunCost next = predict(scene, 2.0 * M, H, T, trace);
  if (now.work > 0 && r.work > 0) next.work *= static_cast<double>(r.work) / now.work;
  return next;
}

// What the two bases do differently, for the solve (spectral/solve.cpp): the coarsest level,
// the cost of a run, the box's resizing and growth, the modes of --resolution N and of its
// check at N/2, and the runner.
struct Geometry {
  Plan plan;
  std::string path;          // Cost::path
  bool resize = false;       // the box sized to the contact found on the first level
  bool momentum = false;     // the wave momentum is evaluated (infinite string)
  bool events = false;       // reflected fronts: event classes and the branch decision
  // predict(scene, M, H, T, trace): a run_sized at M modes from horizon H over a run of T.
  std::function<RunCost(const Scene&, double, double, double, bool)> predict;
  std::function<double(double, double, double)> resized;  // (M, old H, new H): modes
  std::function<int(int, double, double)> grown;          // the same for run_sized's growth
  std::function<double(double)> answer_modes;             // --resolution N: the modes run
  std::function<double(double)> coarse_modes;             // its check's modes
  std::function<SpectralRun(const Scene&, const SpectralSettings&)> run;
  std::string grow_failure;  // run_sized could not size the box
};

// The geometry of an infinite string (spectral.cpp) and of one with a fixed end (bounded.cpp).
Geometry periodic_geometry(const Scene& scene);
// A held contact over a support, symmetric, on the infinite string (rigid or the held linear
// spring): the periodic runner's start reference applies (spectral.cpp; MOVING LOADS).
bool start_reference_scene(const Scene& s);
Geometry sine_geometry(const Scene& scene);

}  // namespace stringimpact::spectral::detail
