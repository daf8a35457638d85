// spectral/spectral.cpp — Fourier modes with exact dispersion; see spectral.hpp for the scheme.
#include "spectral/spectral.hpp"

#include "core/numerics/interpolation.hpp"
#include "core/numerics/roots.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <numbers>
#include <string>

#include <Eigen/Dense>

#include "core/numerics/richardson.hpp"
#include "spectral/bounded.hpp"
#include "spectral/detail.hpp"
#include "spectral/fourier.hpp"

namespace stringimpact::spectral {
namespace {

using cplx = std::complex<double>;
using namespace detail;
constexpr double pi = std::numbers::pi;
// Scenes refused by supports() (spectral.hpp, SUPPORTED SCENES; the evidence for each limit:
// docs/spectral-notes.md, "Supported scenes").
constexpr double kMaxGrazing = 0.9;       // |v2|/a
constexpr double kMaxBetaGrazing = 60.0;  // β |v2|/a
constexpr double kMaxBeta = 1e4;          // β
// A skew point on an infinite string over a soft support: runs longer than this (in μ; the
// shorter of t_max and the contact's lower bound, 0.9·1.84/β μ) are refused.
constexpr double kMaxSkewRun = 50.0;

// The box and the step of a run at M modes with horizon H (PeriodicRunner; predict_periodic): the box
// L = 2.2 a H holds the light cone up to t_limit with the fronts 2 % of it apart, and Δt keeps
// the phase (ω + a|k|)Δt of every mode ≤ kPhase (also ≤ μ/8 and ≤ H/48). With the start
// reference (a held contact over a support, MOVING LOADS) the fronts are the reference's, whose
// tail is exact while no image has reached the point: L = 1.1 a H, t_limit = 0.95 L/a (the
// point's own image arrives at L/a), half the modes for the same cut-off.
struct PeriodicGrid {
  double L, t_limit, dt;
};
PeriodicGrid periodic_grid(double a, double h, double mu, double M, double H, bool ref) {
  const double L = (ref ? 1.1 : 2.2) * a * H, kmax = 2 * pi / L * std::floor(M / 2);
  const double dt = kPhase / (std::sqrt(a * a * kmax * kmax + h * h) + a * kmax);
  return {L, (ref ? 0.95 : 0.49) * L / a, std::min({dt, mu / 8, H / 48})};
}

}  // namespace

namespace detail {
// The scenes the start reference applies to (PeriodicRunner::ref_setup): a held contact,
// symmetric (l ≡ x0: the load's rest frame), on the infinite string over a support, rigid or
// the held linear spring.
bool start_reference_scene(const Scene& s) {
  if (!s.contact.hold || !s.string.infinite() || !symmetric_impact(s)) return false;
  if (!(s.string.support_frequency() > 0)) return false;
  if (s.contact.compliant() && (s.contact.exponent != 1 || s.contact.damping != 0)) return false;
  return true;
}
}  // namespace detail

namespace {

// The sums a kink correction needs at one point: Σ_{1≤|n|≤M/2} e^{ik d}/(L(ik)²) and its
// x-derivative, for a kink at distance d.
struct KinkSums {
  double value = 0, slope = 0;
};

// A block's sums at the point per step (nvec per node: the known part and each unknown
// force's), the kink sums at the fronts, and the point's affine u0, u0' at the nodes.
struct BlockSums {
  std::vector<double> su, sux, sut;
  std::vector<KinkSums> kr, kl;
  std::vector<Affine> u0a, va;
};

}  // namespace

// The start reference's grid I_j of a scene (h, λ, its spacing, the coefficients b) as the
// last run of the solve computed it.
struct StartReferenceCache {
  std::mutex mutex;
  double h = 0, lam = 0, dg = 0;
  std::array<double, 4> b{};
  std::vector<double> I;
};
std::shared_ptr<StartReferenceCache> make_start_reference_cache() {
  return std::make_shared<StartReferenceCache>();
}

namespace {

// One run in the periodic Fourier basis on a box that the light cone never leaves (the
// infinite string): what it swaps against SineRunner (bounded.cpp) is the basis.
class PeriodicRunner {
 public:
  PeriodicRunner(const Scene& scene, const SpectralSettings& st);
  SpectralRun run();

 private:
  // The loop's own state: the first node with F ≤ 0, and how often the balance is checked.
  struct Stepping {
    int end_node = -1;
    long long check_every = 1;
  };
  // The stages of a run.
  void start();
  void check(int n);
  bool advance(int& n, Stepping& sp, ProgressClock& clock);
  void block_with_snapshots(int n, int nb);
  void end_state(int n, int end_node);
  void moving_records();
  void compliant_end(int n, int end_node);
  void head_forces(int n0, int nb, const std::vector<Affine>& rows);
  void head_commit(int n0, int nb, const std::vector<Affine>& rows);
  // Step i of the block from n0, for the head's step: its basis, first node and length.
  auto head_step(int n0) const {
    return [this, n0](int i) {
      const int n = n0 + i, s0 = node_start(n);
      return HeadStep{&basis(n - s0), s0, dt_};
    };
  }
  // One block of nb steps from node n0; solves F, l'' at nodes n0+1 … n0+nb. Its stages:
  // the new nodes' guesses, the march (point steps and mode passes), the continuity rows,
  // the forces, the slide update (l''), iterated; then the commit.
  void block(int n0, int nb);
  void extend_history(int n0, int nb);
  void march_block(int n0, int nb, BlockSums& b);
  double front_tails(int node, const BlockSums& b, int i, double wR, double wL) const;
  Affine continuity_row_at(int n0, int nb, int i, const BlockSums& b) const;
  double update_slide(int n0, int nb, const BlockSums& b);
  // Modes advanced over step n (node n → n+1) for nvec right-hand sides; sums at x = l_end.
  void pass(int nvec, const Coef& coef,
            const std::array<double, kQ>& lg, double l_end, double t_end, double* su,
            double* sux, double* sut, KinkSums& right, KinkSums& left, bool fronts);
  const Basis& basis(int n) const { return bases_[std::min(n, kDeg - 1)]; }
  int node_start(int n) const { return std::max(0, n + 1 - kDeg); }
  double slope_jump(double F, double w) const { return F / (rho_ * (a_ * a_ - w * w)); }
  double kink_tail() const { return -L_ * trigamma(Mh_ + 1) / (2 * pi * pi); }
  double string_energy(double& momentum, double F, double w, double l, double t) const;
  void snapshot(double ts, int n);
  // The start reference (spectral.hpp, MOVING LOADS): a held contact over a support (h > 0)
  // on the infinite string, symmetric. F_ref(s) = e^{−λs} Σ_k b_k s^k/k! matches F and its
  // first three derivatives at 0+; the tail |n| > M/2 of its modes' velocity at the point is taken
  // exactly (its infinite-string value, J1 quadrature, less its modes ≤ M/2 in closed form) and
  // stands for the fronts' kinks, whose Klein–Gordon transport (the phase h²t/(2ak)) the
  // kink functions only expand; the point kink keeps the rest, F − F_ref.
  void ref_setup();
  void ref_extend(int node);  // ref_corr_ up to node
  double ref_force(double t, double& rate) const;
  double ref_exact_rate(double t) const;

  const Scene& scene_;
  SpectralSettings st_;
  double rho_, a_, m_, h_, mu_, v1_, w0_, L_, dk_, dt_, t_limit_, t_max_;
  int Mh_;
  bool corr_;
  bool never_ends_ = false;
  bool symmetric_ = false;
  // A moving load at v = 0 (MOVING LOADS; the load's rest frame): the weight P on the point
  // (m u0'' = F − P), a held contact (no end: F may pull), no balance checked (P does work).
  double P_ = 0;
  bool hold_ = false, moving_ = false;
  // A compliant head (COMPLIANT HEAD): the law, δ and δ' at the nodes, the damping's loss
  // ∫ K δ^p α δ'² dt up to each node.
  bool compliant_ = false;
  HeadLaw law_;
  std::vector<double> D_, Dd_, lost_;
  std::vector<Affine> dl_;  // the block's δ, affine in its forces
  double jR_, jL_;  // slope jumps at the fronts (constant)
  // Jumps of u_xx at the fronts: J2R(t) = q0R_ + q1R_ t, J2L(t) = q0L_ + q1L_ t (spectral.hpp:
  // the d'Alembert wave emitted at t = 0, plus the Klein–Gordon transport along the front).
  double q0R_ = 0, q1R_ = 0, q0L_ = 0, q1L_ = 0;
  double front2R(double t) const { return q0R_ + q1R_ * t; }
  double front2L(double t) const { return q0L_ + q1L_ * t; }
  std::array<Basis, kDeg> bases_;
  std::vector<double> om_;  // ω
  StepTable tab_;           // of the step Δt
  std::vector<cplx> U_, Ud_, U2_, Ud2_, U0_, Ud0_;  // [v * (Mh+1) + n]
  std::vector<double> u0_, v_, l_, w_, F_, G_;      // nodal history
  std::vector<double> snap_times_;
  std::size_t next_snap_ = 0;
  SpectralRun out_;
  double F0_ = 0;                     // the force at 0+
  bool ref_ = false;
  double ref_lam_ = 0, ref_dg_ = 0;
  std::array<double, 4> ref_b_{}, ref_B_{};
  std::vector<cplx> ref_A_, ref_ph_, ref_step_;
  std::vector<double> ref_I_;     // ∫₀ᵗ J1(h(t − s)) F_ref(s) ds on the grid t = j ref_dg_
  std::vector<double> ref_corr_;  // the velocity row's correction at each node
  double E0_ = 0, P0_ = 0, Ps_ = 0;   // the energy and momentum at 0+, the momentum's scale
  long long work_ = 0;
};

PeriodicRunner::PeriodicRunner(const Scene& scene, const SpectralSettings& st) : scene_(scene), st_(st) {
  rho_ = scene.string.density;
  a_ = scene.string.wave_speed();
  m_ = scene.impactor.mass;
  h_ = scene.string.support_frequency();
  mu_ = scene.mass_ratio_time();
  v1_ = scene.impactor.normal_speed;
  w0_ = scene.impactor.tangential_speed;
  t_max_ = scene.run.t_max;
  corr_ = st.kink_correction;
  if (st.modes < 8 || st.modes % 2) throw SolverError("spectral: modes must be even and ≥ 8");
  if (!(st.horizon > 0)) throw SolverError("spectral: the box horizon must be positive");
  Mh_ = st.modes / 2;
  check_memory(Mh_ + 1.0, (std::to_string(st.modes) + " Fourier modes").c_str());
  {
    ref_ = st.start_reference && corr_ && start_reference_scene(scene);
    const PeriodicGrid g = periodic_grid(a_, h_, mu_, st.modes, st.horizon, ref_);
    L_ = g.L;
    t_limit_ = g.t_limit;
    dt_ = g.dt;
  }
  dk_ = 2 * pi / L_;
  // h = 0: the force is 2ρa·v1·e^{−t/μ} > 0 at any angle (physics.md, exact result 1), so the
  // contact never ends; a sign change of the computed force, once it has decayed to the
  // truncation error, is not an end.
  never_ends_ = h_ == 0;
  // A central impact (v2 = 0) is symmetric under x → −x: l ≡ 0 and ⟨u_x⟩ = 0 at the point,
  // exactly. The computed ⟨u_x⟩ is then rounding noise, which the rebound amplifies — with
  // u0' > 0 the symmetric motion is unstable, l'' ≈ (F/m) u0' l'/a² grows at a rate up to
  // (v1/a)²/μ (measured: at v1 = 30a the noise drove the point to the wave speed) —, so it is
  // set to 0.
  symmetric_ = symmetric_impact(scene);
  const auto take_fronts = [this](const InitialFronts& f) {
    jR_ = f.jR;
    jL_ = f.jL;
    q0R_ = f.AR;
    q1R_ = f.BR;
    q0L_ = f.AL;
    q1L_ = f.BL;
  };
  P_ = scene.impactor.force;
  hold_ = scene.contact.hold;
  moving_ = scene.moving_load();
  take_fronts(initial_fronts(rho_, a_, m_, h_, v1_, w0_, P_));
  if (hold_) never_ends_ = true;
  compliant_ = scene.contact.compliant();
  if (compliant_) {
    // F(0+) = 0: the fronts carry no kink of the rigid kind (u ~ (t − |x|/a)^{p+1} there), and
    // the contact ends only where F does, unless the scene's contact never ends.
    // (compliant_fronts: no slope jump; for p = 1 a constant u_xx jump.)
    law_ = head_law(scene);
    law_.held = hold_;  // the held linear spring (MOVING LOADS; supports() checks p = 1, α = 0)
    take_fronts(compliant_fronts(rho_, a_, v1_, w0_, law_));
    never_ends_ = scene.contact_never_ends() || hold_;
  }
  for (int k = 0; k < kDeg; ++k) bases_[k] = Basis(k);

  const std::size_t n1 = Mh_ + 1;
  om_.resize(n1);
  for (std::size_t n = 0; n < n1; ++n) {
    const double k = dk_ * n;
    om_[n] = std::sqrt(a_ * a_ * k * k + h_ * h_);
  }
  make_step_table(tab_, om_, dt_);
  snap_times_ = scene.output.snapshot_times;
  std::sort(snap_times_.begin(), snap_times_.end());
  if (ref_) {
    take_fronts(InitialFronts{0, 0, 0, 0, 0, 0});  // the reference carries the fronts
    ref_setup();
  }
}

// The reference force: F's value and first three derivatives at 0+ from the point's equations
// (the infinite string under the point: u' = −(F − h J1 ∗ F)/(2ρa), J1(x) = x/2 − x³/16 …):
//   rigid (u0 = u, m u0'' = F − P, u0'(0) = −v1):  F0 = 2ρa v1, F1 = −(F0 − P)/μ,
//     F2 = h²F0/2 − F1/μ, F3 = h²F1/2 − F2/μ  (μ = m/(2ρa));
//   the held spring (F = K δ, δ = u − u0):  F0 = 0, F1 = K v1, F2 = K (P/m − F1/(2ρa)),
//     F3 = −K (F2/(2ρa) + F1/m);
// then F_ref = e^{−λs} P(s), P's derivatives b_k = Σ_i C(k, i) λ^{k−i} F_i, λ the fastest of
// h, 1/μ (and K/(2ρa), √(K/m)). Per mode, with z = λ + iω,
//   ∫₀ᵗ F_ref(s) e^{iω(t−s)} ds = e^{iωt} Σ_k b_k/z^{k+1} − e^{−λt} Σ_i (t^i/i!) Σ_{k≥i} b_k z^{i−k−1},
// whose real part times −1/(ρL) is the mode's velocity (the phases e^{iωt} by recurrence,
// the second sum summed over the modes once).
void PeriodicRunner::ref_setup() {
  const double Z = 2 * rho_ * a_;
  std::array<double, 4> F{};
  double lam = std::max(h_, Z / m_);
  if (!compliant_) {
    const double mu = m_ / Z;
    F[0] = Z * v1_;
    F[1] = -(F[0] - P_) / mu;
    F[2] = h_ * h_ * F[0] / 2 - F[1] / mu;
    F[3] = h_ * h_ * F[1] / 2 - F[2] / mu;
  } else {
    const double K = law_.K;
    F[1] = K * v1_;
    F[2] = K * (P_ / m_ - F[1] / Z);
    F[3] = -K * (F[2] / Z + F[1] / m_);
    lam = std::max({lam, K / Z, std::sqrt(K / m_)});
  }
  ref_lam_ = lam;
  const double C[4][4] = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};
  for (int k = 0; k < 4; ++k) {
    double b = 0;
    for (int i = 0; i <= k; ++i) b += C[k][i] * std::pow(lam, k - i) * F[i];
    ref_b_[k] = b;
  }
  const std::size_t n1 = Mh_ + 1;
  ref_A_.resize(n1);
  ref_ph_.assign(n1, cplx(1, 0));
  ref_step_.resize(n1);
  ref_B_ = {};
  for (std::size_t n = 0; n < n1; ++n) {
    const double wt = n ? 2.0 : 1.0;
    const cplx z(lam, om_[n]), iz = 1.0 / z;
    std::array<cplx, 5> zp;  // z^{−j}
    zp[0] = 1;
    for (int j = 1; j < 5; ++j) zp[j] = zp[j - 1] * iz;
    cplx A = 0;
    for (int k = 0; k < 4; ++k) A += ref_b_[k] * zp[k + 1];
    ref_A_[n] = A;
    for (int i = 0; i < 4; ++i) {
      cplx B = 0;
      for (int k = i; k < 4; ++k) B += ref_b_[k] * zp[k + 1 - i];
      ref_B_[i] += wt * B.real();
    }
    ref_step_[n] = std::polar(1.0, om_[n] * dt_);
  }
  // I(t) = ∫₀ᵗ J1(h(t − s)) F_ref(s) ds on the grid t_j = j Δ, Δ = 0.05/max(h, λ): 8-point
  // Gauss on each [pΔ, (p+1)Δ] (so J1 is needed at (m + 1 − x_g)Δ only), the panels where
  // F_ref is below 1e-17 of its scale left out.
  const double dg = 0.05 / std::max(h_, lam);
  ref_dg_ = dg;
  const double t_end = std::min(t_limit_, t_max_ + (kInterp + 4) * dt_);
  const int G = static_cast<int>(std::ceil(t_end / dg)) + 12;
  // The grid depends on the scene only (not on M): kept between the runs of a solve.
  StartReferenceCache* cache = st_.reference_cache.get();
  if (cache) {
    const std::lock_guard<std::mutex> lock(cache->mutex);
    if (cache->h == h_ && cache->lam == lam && cache->dg == dg && cache->b == ref_b_ &&
        static_cast<int>(cache->I.size()) >= G + 1) {
      ref_I_ = cache->I;
      ref_corr_.clear();
      return;
    }
  }
  double scale = 0;
  for (int k = 0; k < 4; ++k) scale = std::max(scale, std::abs(F[k]) / std::pow(lam, k));
  int Pc = 0;
  std::vector<std::array<double, kQ>> Fq;
  for (; Pc < G; ++Pc) {
    const double s = Pc * dg;
    double bound = 0, sk = 1;
    for (int k = 0; k < 4; ++k) {
      bound += std::abs(ref_b_[k]) * sk;
      sk *= (s + dg) / (k + 1);
    }
    if (bound * std::exp(-lam * s) < 1e-17 * scale) break;
    std::array<double, kQ> fq;
    for (int g = 0; g < kQ; ++g) {
      double r;
      fq[g] = ref_force((Pc + gauss_x[g]) * dg, r);
    }
    Fq.push_back(fq);
  }
  std::vector<std::array<double, kQ>> J(G + 1);
  for (int m = 0; m <= G; ++m)
    for (int g = 0; g < kQ; ++g) J[m][g] = std::cyl_bessel_j(1.0, h_ * (m + 1 - gauss_x[g]) * dg);
  ref_I_.assign(G + 1, 0.0);
  for (int j = 1; j <= G; ++j) {
    double s = 0;
    for (int p = 0; p < std::min(j, Pc); ++p)
      for (int g = 0; g < kQ; ++g) s += gauss_w[g] * J[j - p - 1][g] * Fq[p][g];
    ref_I_[j] = s * dg;
  }
  if (cache) {
    const std::lock_guard<std::mutex> lock(cache->mutex);
    cache->h = h_;
    cache->lam = lam;
    cache->dg = dg;
    cache->b = ref_b_;
    cache->I = ref_I_;
  }
  ref_corr_.clear();
}

// F_ref(t), and its rate.
double PeriodicRunner::ref_force(double t, double& rate) const {
  double p = 0, dp = 0, tk = 1;
  for (int k = 0; k < 4; ++k) {  // P = Σ b_k t^k/k!, P' = Σ b_{k+1} t^k/k!
    p += ref_b_[k] * tk;
    if (k < 3) dp += ref_b_[k + 1] * tk;
    tk *= t / (k + 1);
  }
  const double e = std::exp(-ref_lam_ * t);
  rate = e * (dp - ref_lam_ * p);
  return e * p;
}

// The infinite string's velocity under the point of the reference force alone:
// u_t(0, t) = −(F_ref(t) − h I(t))/(2ρa), I interpolated (degree 9) on its grid.
double PeriodicRunner::ref_exact_rate(double t) const {
  const int G = static_cast<int>(ref_I_.size());
  const double pos = t / ref_dg_;
  const int w = 10, s0 = std::clamp(static_cast<int>(std::floor(pos)) - w / 2 + 1, 0, G - w);
  double xs[w], ys[w];
  for (int q = 0; q < w; ++q) { xs[q] = s0 + q; ys[q] = ref_I_[s0 + q]; }
  const double I = lagrange(xs, ys, w, pos);
  double r;
  const double F = ref_force(t, r);
  return -(F - h_ * I) / (2 * rho_ * a_);
}

// The velocity row's known part gains, at each node, the reference's exact tail less the part
// of it the point kink already takes (the tail × F_ref'/(ρa²)):
//   Σ_{|n|>M/2} û_ref,n' = u_t,ref(0, t) − Σ_{|n|≤M/2} û_ref,n'.
void PeriodicRunner::ref_extend(int node) {
  const std::size_t n1 = Mh_ + 1;
  const double tail = kink_tail();
  while (static_cast<int>(ref_corr_.size()) <= node) {
    const int j = static_cast<int>(ref_corr_.size());
    const double t = j * dt_;
    double sre = 0;
    if (j > 0 && j % 256 == 0)
      for (std::size_t n = 0; n < n1; ++n) ref_ph_[n] = std::polar(1.0, om_[n] * t);
    for (std::size_t n = 0; n < n1; ++n) {
      const double wt = n ? 2.0 : 1.0;
      sre += wt * (ref_ph_[n] * ref_A_[n]).real();
      ref_ph_[n] *= ref_step_[n];
    }
    double tk = 1, q = 0;
    for (int i = 0; i < 4; ++i) { q += tk * ref_B_[i]; tk *= t / (i + 1); }
    const double S = -(sre - std::exp(-ref_lam_ * t) * q) / (rho_ * L_);
    double rate;
    ref_force(t, rate);
    ref_corr_.push_back(ref_exact_rate(t) - S - tail * rate / (rho_ * a_ * a_));
  }
}

void PeriodicRunner::pass(int nvec, const Coef& coef,
                  const std::array<double, kQ>& lg, double l_end, double t_end, double* su,
                  double* sux, double* sut, KinkSums& right, KinkSums& left, bool fronts) {
  const std::size_t n1 = Mh_ + 1;
  std::array<cplx, kQ> b, p;
  for (int g = 0; g < kQ; ++g) { b[g] = std::polar(1.0, -dk_ * lg[g]); p[g] = 1; }
  const cplx be = std::polar(1.0, dk_ * l_end);
  const double dR = l_end - a_ * t_end, dL = l_end + a_ * t_end;
  const cplx bR = std::polar(1.0, dk_ * dR), bL = std::polar(1.0, dk_ * dL);
  cplx pe = 1, pR = 1, pL = 1;
  std::array<double, kDeg + 2> acc_u{}, acc_x{}, acc_t{};
  double fR = 0, fRx = 0, fL = 0, fLx = 0;
  for (std::size_t n = 0; n < n1; ++n) {
    if (n % 256 == 0 && n) {  // renormalise the recurrences (rounding drift)
      for (int g = 0; g < kQ; ++g) p[g] = std::polar(1.0, -dk_ * lg[g] * double(n));
      pe = std::polar(1.0, dk_ * l_end * double(n));
      pR = std::polar(1.0, dk_ * dR * double(n));
      pL = std::polar(1.0, dk_ * dL * double(n));
    }
    std::array<cplx, kQ> A, B;
    const double* ks = &tab_.Ks[n * kQ];
    const double* kc = &tab_.Kc[n * kQ];
    for (int g = 0; g < kQ; ++g) {
      A[g] = ks[g] * p[g];
      B[g] = kc[g] * p[g];
      p[g] *= b[g];
    }
    const double k = dk_ * n, wt = n ? 2.0 : 1.0;
    for (int v = 0; v < nvec; ++v) {
      cplx fu = 0, fv = 0;
      for (int g = 0; g < kQ; ++g) { fu += coef[v][g] * A[g]; fv += coef[v][g] * B[g]; }
      const std::size_t i = v * n1 + n;
      const cplx u = U_[i], ud = Ud_[i];
      const cplx un = tab_.cw[n] * u + tab_.sw[n] * ud + fu;
      const cplx udn = -tab_.wsw[n] * u + tab_.cw[n] * ud + fv;
      U2_[i] = un;
      Ud2_[i] = udn;
      const cplx e = un * pe;
      acc_u[v] += wt * e.real();
      acc_t[v] += wt * (udn * pe).real();
      acc_x[v] -= wt * k * e.imag();
    }
    if (fronts && n) {
      const double ik2 = 2 / (L_ * k * k), ik1 = 2 / (L_ * k);
      fR -= ik2 * pR.real(); fRx -= ik1 * pR.imag() * -1.0;
      fL -= ik2 * pL.real(); fLx -= ik1 * pL.imag() * -1.0;
    }
    pR *= bR;
    pL *= bL;
    pe *= be;
  }
  for (int v = 0; v < nvec; ++v) { su[v] = acc_u[v]; sux[v] = acc_x[v]; sut[v] = acc_t[v]; }
  // Σ_{1≤|n|≤M/2} e^{ikd}/(L(ik)²) = −(2/L)Σ cos(kd)/k²; its derivative (2/L)Σ sin(kd)/k.
  right = {fR, fRx};
  left = {fL, fLx};
  std::swap(U_, U2_);
  std::swap(Ud_, Ud2_);
  work_ += static_cast<long long>(n1) * nvec;
}

// The block's unknowns: node's force index in the block (0: known).
static int block_unknown(int node, int n0, int nb) {
  return node > n0 && node <= n0 + nb ? node - n0 : 0;
}

// Guesses at the block's new nodes: the force is solved for exactly; l'' is extrapolated
// (cubic).
void PeriodicRunner::extend_history(int n0, int nb) {
  for (int j = n0 + 1; j <= n0 + nb; ++j)
    if (static_cast<int>(F_.size()) <= j) {
      const std::size_t k = G_.size();
      F_.push_back(F_.back());
      G_.push_back(k >= 4 ? 4 * G_[k - 1] - 6 * G_[k - 2] + 4 * G_[k - 3] - G_[k - 4] : G_.back());
      u0_.push_back(0); v_.push_back(0); l_.push_back(0); w_.push_back(0);
      if (compliant_) { D_.push_back(0); Dd_.push_back(0); lost_.push_back(0); }
    }
}

// Point step and mode pass over each step of the block, from its saved initial modes: l on
// the steps from l''; u0, u0' and the sums at the point affine in the unknown forces.
void PeriodicRunner::march_block(int n0, int nb, BlockSums& b) {
  const int nvec = nb + 1;
  auto unknown = [&](int node) { return block_unknown(node, n0, nb); };
  auto load = [&](double x) { return x / (rho_ * L_); };
  restart_block(U_, Ud_, U0_, Ud0_, b.u0a[0], b.va[0], u0_[n0], v_[n0]);
  for (int i = 0; i < nb; ++i) {
    const int n = n0 + i, s0 = node_start(n);
    const Basis& B = basis(n - s0);
    std::array<double, kQ> lg;
    double lend, wend;
    Coef coef;
    point_step(B, s0, dt_, m_, a_, l_[n], w_[n], F_, G_, nvec, unknown, load, lg, lend, wend,
               coef, b.u0a[i], b.va[i], b.u0a[i + 1], b.va[i + 1], P_);
    l_[n + 1] = lend;
    w_[n + 1] = wend;
    pass(nvec, coef, lg, lend, (n + 1) * dt_, &b.su[i * nvec], &b.sux[i * nvec],
         &b.sut[i * nvec], b.kr[i], b.kl[i], corr_ && !ref_);
  }
}

// The fronts' kink tails at node `node` (step i of the block): their slope and u_xx terms at
// the point, the right front's weighted by wR, the left's by wL.
double PeriodicRunner::front_tails(int node, const BlockSums& b, int i, double wR,
                                   double wL) const {
  const double t = node * dt_;
  auto dslope = [&](double d) { return 0.5 - (d / L_ - std::floor(d / L_)); };
  const double dR = l_[node] - a_ * t, dL = l_[node] + a_ * t;
  return wR * (jR_ * (dslope(dR) - b.kr[i].slope) +
               front2R(t) * (kink_function(2, dR, L_) - b.kr[i].value)) +
         wL * (jL_ * (dslope(dL) - b.kl[i].slope) +
               front2L(t) * (kink_function(2, dL, L_) - b.kl[i].value));
}

// Continuity at node n0 + i + 1, differentiated along the path so that the equation is of the
// second kind in F (the displacement form is a first-kind Volterra equation, for which the
// multistep force polynomial is unstable):
//   u0' = d/dt u(l(t), t) = ⟨u_t⟩ + l'⟨u_x⟩   at x = l,
// with the tails of the kinks: [u_x]' Σ_{|n|>M/2} 1/(L(ik)²) at the point (through F'),
// and (l' ∓ a) × the slope tails at the fronts.
Affine PeriodicRunner::continuity_row_at(int n0, int nb, int i, const BlockSums& b) const {
  const int nvec = nb + 1, node = n0 + i + 1, n = node - 1, s0 = node_start(n);
  const double w = w_[node];
  Affine row = continuity_row(b.sut, b.sux, b.va[i + 1], i, nvec, w);
  if (!corr_) return row;
  const double c2 = a_ * a_ - w * w, tail = kink_tail();
  row[0] += ref_ ? ref_corr_[node] : front_tails(node, b, i, w - a_, w + a_);
  const Basis& B = basis(n - s0);
  for (int j = 0; j <= kDeg; ++j) {  // F' at the node, from the step's polynomial
    const int nd = s0 + j, v = block_unknown(nd, n0, nb);
    row[v] += tail * B.d1[j] / dt_ / (rho_ * c2) * (v ? 1.0 : F_[nd]);
  }
  row[i + 1] += tail * 2 * w * G_[node] / (rho_ * c2 * c2);
  return row;
}

// The slide update: l'' = −(F/m)⟨u_x⟩ at the block's nodes, with the tails of the kinks.
// Returns the largest change of l''.
double PeriodicRunner::update_slide(int n0, int nb, const BlockSums& b) {
  const int nvec = nb + 1;
  double change = 0;
  for (int i = 0; i < nb; ++i) {
    const int node = n0 + i + 1, n = node - 1, s0 = node_start(n);
    double ux = mean_slope(b.sux, i, nvec, F_, n0);
    const double F = F_[node], w = w_[node];
    if (corr_) {
      const double Fd = force_rate(basis(n - s0), F_, s0, dt_);
      const double c2 = a_ * a_ - w * w, J1 = slope_jump(F, w);
      const double J1d = Fd / (rho_ * c2) + 2 * F * w * G_[node] / (rho_ * c2 * c2);
      const double J2 = -(G_[node] * J1 + 2 * w * J1d) / c2;
      const double t = node * dt_;
      auto dslope = [&](double d) { return 0.5 - (d / L_ - std::floor(d / L_)); };
      const double dR = l_[node] - a_ * t, dL = l_[node] + a_ * t;
      ux += J2 * kink_tail() + jR_ * (dslope(dR) - b.kr[i].slope) +
            jL_ * (dslope(dL) - b.kl[i].slope) +
            front2R(t) * (kink_function(2, dR, L_) - b.kr[i].value) +
            front2L(t) * (kink_function(2, dL, L_) - b.kl[i].value);
    }
    if (symmetric_) ux = 0;
    const double Gn = -F / m_ * ux;
    change = std::max(change, std::abs(Gn - G_[node]));
    G_[node] = Gn;
  }
  return change;
}

// One block: iterate march, continuity rows, forces and slide update until l'' is settled.
void PeriodicRunner::block(int n0, int nb) {
  const std::size_t n1 = Mh_ + 1;
  const int nvec = nb + 1;
  U0_.assign(U_.begin(), U_.begin() + n1);  // the modes at the block start (base)
  Ud0_.assign(Ud_.begin(), Ud_.begin() + n1);
  extend_history(n0, nb);
  const double V0 = scene_.impactor.speed();
  const double Gscale = V0 / mu_ * std::max(1.0, V0 / a_);
  double last_change = std::numeric_limits<double>::infinity();
  BlockSums b;
  b.su.resize(nvec * nb); b.sux.resize(nvec * nb); b.sut.resize(nvec * nb);
  b.kr.resize(nb); b.kl.resize(nb);
  b.u0a.resize(nb + 1); b.va.resize(nb + 1);
  std::vector<Affine> rows(nb);
  if (ref_) ref_extend(n0 + nb);
  bool converged = false;
  for (int it = 0; it < 60; ++it) {
    march_block(n0, nb, b);
    for (int i = 0; i < nb; ++i) rows[i] = continuity_row_at(n0, nb, i, b);
    if (compliant_)
      head_forces(n0, nb, rows);
    else
      solve_forces(rows, n0, F_);
    const double change = update_slide(n0, nb, b);
    if (!std::isfinite(change)) break;
    // Done at rounding, or when the change has stopped decreasing at the rounding floor (a
    // 2-cycle in the last bits of the mode sums, which grows with M and the force; the
    // bounded runner's floor, 1e-9, is used).
    if (change <= 1e-15 * Gscale || (it > 0 && change >= last_change && change < 1e-9 * Gscale)) {
      converged = true;
      break;
    }
    last_change = change;
  }
  if (!converged) throw SolverError("spectral: the implicit point step did not converge");
  commit_block(U_, Ud_, n1, n0, nb, F_, b.u0a, b.va, u0_, v_);  // modes and point at the nodes
  if (compliant_) head_commit(n0, nb, rows);
}

// The compliant head's forces of a block (detail.hpp, head_block_forces).
void PeriodicRunner::head_forces(int n0, int nb, const std::vector<Affine>& rows) {
  head_block_forces(law_, rows, n0, nb, D_, Dd_, F_, 2 * rho_ * a_ * v1_, head_step(n0), dl_);
}

// δ, δ' and the loss at the block's nodes, with its solved forces.
void PeriodicRunner::head_commit(int n0, int nb, const std::vector<Affine>& rows) {
  head_block_commit(law_, dl_, rows, n0, nb, F_, D_, Dd_, lost_, head_step(n0));
}

// E_string = (ρL/2) Σ_{all n} (|û'|² + ω²|û|²), P_string = −ρ∫u_t u_x = −ρL Σ Re(conj(û') i k û),
// plus the tails |n| > M/2 of the three slope kinks (point, fronts), cross terms included:
// with kink i of jump J_i at X_i moving at X_i', T(Δ) = Σ_{n>M/2} cos(k_n Δ)/k_n²,
//   E_tail = (ρ/L) Σ_ij J_i J_j (X_i'X_j' + a²) T(X_i − X_j),
//   P_tail = (ρ/L) Σ_ij J_i J_j (X_i' + X_j') T(X_i − X_j).
// (The cross terms matter while the fronts are still near the point.)
double PeriodicRunner::string_energy(double& momentum, double F, double w, double l, double t) const {
  double e = 0, p = 0;
  const std::array<double, 3> X = {l, a_ * t, -a_ * t}, V = {w, a_, -a_};
  const std::array<double, 3> J = {slope_jump(F, w), jR_, jL_};
  std::array<double, 3> trunc{};  // Σ_{1≤n≤M/2} cos(kΔ)/k² for Δ = X0−X1, X0−X2, X1−X2
  const std::array<double, 3> D = {X[0] - X[1], X[0] - X[2], X[1] - X[2]};
  for (int n = 0; n <= Mh_; ++n) {
    const double wt = n ? 2.0 : 1.0, k = dk_ * n;
    const cplx u = U_[n], ud = Ud_[n];
    e += wt * (std::norm(ud) + om_[n] * om_[n] * std::norm(u));
    p += wt * (std::conj(ud) * cplx(0, k) * u).real();
    if (corr_ && n)
      for (int q = 0; q < 3; ++q) trunc[q] += std::cos(k * D[q]) / (k * k);
  }
  e *= 0.5 * rho_ * L_;
  p *= -rho_ * L_;
  if (corr_) {
    const double T0 = L_ * L_ * trigamma(Mh_ + 1) / (4 * pi * pi);
    auto T = [&](int i, int j) {
      if (i == j) return T0;
      const int q = i + j - 1;  // (0,1) → 0, (0,2) → 1, (1,2) → 2
      return -0.5 * L_ * kink_function(2, D[q], L_) - trunc[q];
    };
    double et = 0, pt = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double c = J[i] * J[j] * T(i, j);
        et += c * (V[i] * V[j] + a_ * a_);
        pt += c * (V[i] + V[j]);
      }
    e += rho_ / L_ * et;
    p += rho_ / L_ * pt;
  }
  momentum = p;
  return e;
}

// u(x, ts) for ts in (t_n, t_{n+1}]: the modes advanced from node n by a partial step (U2_, Ud2_
// hold the modes at node n), then the remainder by c2r and the kinks in closed form.
void PeriodicRunner::snapshot(double ts, int n) {
  const std::size_t n1 = Mh_ + 1;
  const double th = (ts - n * dt_) / dt_, tau = th * dt_;
  const int s0 = node_start(n);
  const Basis& B = basis(n - s0);
  // Point at ts and the force.
  double lt = l_[n] + tau * w_[n], wt = w_[n], Ft = 0;
  std::array<double, kQ> lg, fg;
  for (int g = 0; g < kQ; ++g) { lg[g] = l_[n] + tau * w_[n] * gauss_x[g]; fg[g] = 0; }
  for (int j = 0; j <= kDeg; ++j) {
    lt += dt_ * dt_ * B.second_integral(j, th) * G_[s0 + j];
    wt += dt_ * B.integral(j, th) * G_[s0 + j];
    Ft += B.value(j, th) * F_[s0 + j];
    for (int g = 0; g < kQ; ++g) {
      lg[g] += dt_ * dt_ * B.second_integral(j, th * gauss_x[g]) * G_[s0 + j];
      fg[g] += B.value(j, th * gauss_x[g]) * F_[s0 + j];
    }
  }
  std::vector<cplx> c(n1);
  for (std::size_t m = 0; m < n1; ++m) {
    const double k = dk_ * m, om = om_[m];
    cplx u = std::cos(om * tau) * U2_[m] +
             (om > 0 ? std::sin(om * tau) / om : tau) * Ud2_[m];
    for (int g = 0; g < kQ; ++g) {
      const double r = (1 - gauss_x[g]) * tau;
      u += tau * gauss_w[g] * (om > 0 ? std::sin(om * r) / om : r) *
           (-fg[g] / (rho_ * L_)) * std::polar(1.0, -k * lg[g]);
    }
    c[m] = u;
  }
  // Subtract the kink functions' modes, synthesise the remainder, add the kinks back.
  const double J1 = corr_ ? slope_jump(Ft, wt) : 0, jr = corr_ ? jR_ : 0, jl = corr_ ? jL_ : 0;
  const double xR = a_ * ts, xL = -a_ * ts;
  const double j2r = corr_ ? front2R(ts) : 0, j2l = corr_ ? front2L(ts) : 0;
  for (std::size_t m = 1; m < n1; ++m) {
    const double k = dk_ * m;
    const double f = -1 / (L_ * k * k);          // 1/(L (ik)²)
    const cplx f3(0, 1 / (L_ * k * k * k));      // 1/(L (ik)³)
    c[m] -= f * (J1 * std::polar(1.0, -k * lt) + jr * std::polar(1.0, -k * xR) +
                 jl * std::polar(1.0, -k * xL)) +
            f3 * (j2r * std::polar(1.0, -k * xR) + j2l * std::polar(1.0, -k * xL));
  }
  const int P = std::max(2, scene_.output.snapshot_points);
  Snapshot s;
  s.t = ts;
  s.x.resize(P);
  s.u.resize(P);
  const FourierGrid& grid = FourierGrid::get(4 * static_cast<int>(n1));
  const std::vector<double> g = grid.synthesize(c, -L_ / 2, L_);
  const int Ng = grid.size();
  const double hx = L_ / Ng, x0 = scene_.impactor.position;
  for (int i = 0; i < P; ++i) {
    const double x = xL + (xR - xL) * i / (P - 1);
    const double pos = (x + L_ / 2) / hx;
    const int j0 = static_cast<int>(std::floor(pos)) - 3;
    double xs[kInterp], ys[kInterp];
    for (int q = 0; q < kInterp; ++q) {
      xs[q] = j0 + q;
      ys[q] = g[((j0 + q) % Ng + Ng) % Ng];
    }
    double u = lagrange(xs, ys, kInterp, pos);
    u += J1 * kink_function(2, x - lt, L_) + jr * kink_function(2, x - xR, L_) +
         jl * kink_function(2, x - xL, L_) + j2r * kink_function(3, x - xR, L_) +
         j2l * kink_function(3, x - xL, L_);
    s.x[i] = x + x0;
    s.u[i] = std::abs(x) <= a_ * ts ? u : 0.0;
  }
  s.u.front() = s.u.back() = 0;  // the fronts: u = 0 exactly
  out_.snapshots.push_back(std::move(s));
}

// The run: the start, blocks of steps until the contact's end (or t_max, or the box's
// horizon), then the end state.
SpectralRun PeriodicRunner::run() {
  start();
  Stepping sp;
  const long long planned = static_cast<long long>(std::min(t_max_, t_limit_) / dt_) + kInterp;
  sp.check_every = std::max<long long>(1, planned / 16);
  int n = 0;
  ProgressClock clock(st_.progress);
  while (advance(n, sp, clock)) {
  }
  check(n);
  out_.steps = n;
  out_.work = work_;
  end_state(n, sp.end_node);
  if (moving_) moving_records();
  // Snapshots after the end of the run are not computed (the run stops at the contact end).
  out_.end.l += scene_.impactor.position;
  if (st_.record_trace) finish_trace(out_.trace, scene_, out_.end, out_.ended);
  require_finite(out_.end, "spectral");
  return std::move(out_);
}

// t = 0: no modes excited; the point's history starts with its 0+ state (d'Alembert).
void PeriodicRunner::start() {
  const std::size_t n1 = Mh_ + 1;
  const int nv = kDeg + 1;
  U_.assign(n1 * nv, {}); Ud_.assign(n1 * nv, {});
  U2_.assign(n1 * nv, {}); Ud2_.assign(n1 * nv, {});
  F0_ = 2 * rho_ * a_ * v1_;  // string at rest: no incoming wave
  u0_ = {0}; v_ = {-v1_}; l_ = {0}; w_ = {w0_}; F_ = {F0_};
  G_ = {-(F0_ / m_) * v1_ * w0_ / (a_ * a_ - w0_ * w0_)};  // ⟨u_x⟩(0+) from d'Alembert
  if (compliant_) {  // the head touches with δ = 0, δ' = v1: no force yet
    F_ = {0};
    G_ = {0};
    D_ = {0};
    Dd_ = {v1_};
    lost_ = {0};
  }
  E0_ = initial_energy(scene_);
  P0_ = m_ * w0_;
  Ps_ = momentum_scale(scene_);
  out_.box_length = L_;
  out_.dt = dt_;
  if (st_.record_trace) check(0);
}

// The balance (and the trace) at node n: the energy and the wave momentum.
void PeriodicRunner::check(int n) {
  const double x0 = scene_.impactor.position;
  double p = 0;
  const double es = string_energy(p, F_[n], w_[n], l_[n], n * dt_);
  const double ep = 0.5 * m_ * (v_[n] * v_[n] + w_[n] * w_[n]);
  const double eh = compliant_ ? law_.potential(D_[n]) + lost_[n] : 0.0;
  if (!moving_) {  // a moving load: P does work (and E0 may be 0): not checked
    out_.energy_drift = std::max(out_.energy_drift, std::abs(es + ep + eh - E0_) / E0_);
    out_.wave_momentum_drift =
        std::max(out_.wave_momentum_drift, std::abs(m_ * w_[n] + p - P0_) / Ps_);
  }
  if (st_.record_trace) {
    out_.trace.push(n * dt_, u0_[n], v_[n], l_[n] + x0, w_[n], F_[n], es, ep);
    if (compliant_) out_.trace.compression.push_back(D_[n]);
  }
}

// One pass of the loop from node n: the stop rules (the box's horizon, the limits), one block
// of steps with the snapshots inside it, the force's sign and the balance at its nodes. False
// when the run is over.
bool PeriodicRunner::advance(int& n, Stepping& sp, ProgressClock& clock) {
  const std::size_t n1 = Mh_ + 1;
  const int nb = n == 0 ? kDeg : 1;
  if ((n + nb) * dt_ > t_limit_) {
    out_.box_exceeded = true;
    return false;
  }
  check_budget(work_, st_.max_work, st_.modes, n * dt_, t_max_);
  if (run_bytes(n1, n + nb, st_.record_trace) > kMaxBytes)
    throw SolverError("spectral: the nodal history of " + std::to_string(n) +
                      " steps reached the memory limit");
  if (clock.due())
    std::fprintf(stderr, "spectral: level %d, %d modes, t = %.4g of %.4g\n", st_.level,
                 st_.modes, n * dt_, t_max_);
  block_with_snapshots(n, nb);
  for (int j = n + 1; j <= n + nb; ++j) {
    if (!std::isfinite(F_[j]) || !std::isfinite(G_[j]))
      throw SolverError("spectral: non-finite state; the scene is outside the scheme's reach");
    // Energies need the modes, which exist only at the block's last node.
    if (j == n + nb && (j % sp.check_every == 0 || st_.record_trace || nb > 1)) check(j);
    // A sign change at rounding level (a force decaying like e^{−t/μ}) is not an end.
    if (sp.end_node < 0 && !never_ends_ && F_[j] <= 0 && F_[j - 1] > 0 &&
        (compliant_ || std::max(F_[j - 1], -F_[j]) > 1e-12 * F0_))
      sp.end_node = j;
  }
  n += nb;
  if (sp.end_node >= 0 && n >= sp.end_node + kInterp / 2) return false;
  if (sp.end_node < 0 && n * dt_ >= t_max_ + (kInterp / 2) * dt_) return false;
  return true;
}

// The block of nb steps from node n, and the snapshots in (t_n, t_{n+nb}], taken from the
// modes kept at node n.
void PeriodicRunner::block_with_snapshots(int n, int nb) {
  const std::size_t n1 = Mh_ + 1;
  // Keep the modes at node n (for snapshots inside the step).
  const bool snap_here = st_.want_snapshots && next_snap_ < snap_times_.size() &&
                         snap_times_[next_snap_] <= (n + nb) * dt_;
  std::vector<cplx> Us, Uds;
  if (snap_here) { Us.assign(U_.begin(), U_.begin() + n1); Uds.assign(Ud_.begin(), Ud_.begin() + n1); }
  block(n, nb);
  while (snap_here && next_snap_ < snap_times_.size() && snap_times_[next_snap_] <= (n + nb) * dt_) {
    // Inside the start block (t ≤ 4Δt) the intermediate modes are not kept: no snapshot
    // there (reported by the missing entry, never a wrong field).
    if (nb == 1 && snap_times_[next_snap_] > n * dt_) {
      std::copy(Us.begin(), Us.end(), U2_.begin());
      std::copy(Uds.begin(), Uds.end(), Ud2_.begin());
      snapshot(snap_times_[next_snap_], n);
    }
    ++next_snap_;
  }
}

// A moving load's records (MOVING LOADS): the largest and smallest F and the largest |u0|
// (signed) over [0, t*], the nodes' extremes refined on their degree-7 interpolant (golden
// section over the neighbouring steps), and the end's values.
void PeriodicRunner::moving_records() {
  const int N = static_cast<int>(F_.size());
  const double te = out_.end.t;
  int last = 0;
  while (last + 1 < N && (last + 1) * dt_ <= te) ++last;
  std::vector<double> t(N);
  for (int j = 0; j < N; ++j) t[j] = j * dt_;
  auto refined = [&](const std::vector<double>& y, double sign) {
    int jb = 0;
    for (int j = 1; j <= last; ++j)
      if (sign * y[j] > sign * y[jb]) jb = j;
    double best = y[jb];
    if (jb > 0 && jb < last) {
      const int w = std::min(kInterp, N), s0 = window_start(jb, w, N);
      auto f = [&](double x) { return sign * lagrange(&t[s0], &y[s0], w, x); };
      best = std::max(sign * best, golden_max(f, t[jb - 1], t[jb + 1])) * sign;
    }
    return best;
  };
  double fmax = refined(F_, 1), fmin = refined(F_, -1);
  // The string under the load: u0, or the head's W = u0 + δ.
  std::vector<double> W = u0_;
  if (compliant_)
    for (std::size_t j = 0; j < W.size() && j < D_.size(); ++j) W[j] += D_[j];
  const double umax = refined(W, 1), umin = refined(W, -1);
  double umag = std::abs(umin) >= std::abs(umax) ? umin : umax;
  if (!compliant_ && std::abs(out_.end.u0) > std::abs(umag)) umag = out_.end.u0;
  if (out_.ended) fmin = std::min(fmin, 0.0);
  out_.moving = true;
  out_.max_force = fmax;
  out_.min_force = fmin;
  out_.max_deflection = umag;
}

// The end state of a run that stopped at node n: at the force's zero after end_node − 1, or
// at t_max, or (the box's horizon reached first) at the last node.
void PeriodicRunner::end_state(int n, int end_node) {
  if (compliant_) return compliant_end(n, end_node);
  const int N = n + 1;
  std::vector<double> t(N);
  for (int j = 0; j < N; ++j) t[j] = j * dt_;
  auto state_at = [&](double time) {
    const int c = static_cast<int>(std::lower_bound(t.begin(), t.end(), time) - t.begin());
    const int w = std::min(kInterp, N), s = window_start(c, w, N);
    return interpolate_state(t, u0_, v_, l_, w_, s, w, time);
  };
  if (end_node >= 0 && !out_.box_exceeded) {
    // The zero of the degree-7 interpolant of F between nodes end_node − 1 and end_node.
    const int w = std::min(kInterp, N), s = window_start(end_node, w, N);
    auto Fi = [&](double x) { return lagrange(&t[s], &F_[s], w, x); };
    double lo = t[end_node - 1], hi = t[end_node], flo = Fi(lo), fhi = Fi(hi);
    double ts = lo + (hi - lo) * F_[end_node - 1] / (F_[end_node - 1] - F_[end_node]);
    if (flo > 0 && fhi <= 0) ts = falling_root(Fi, lo, hi, flo, fhi);
    if (ts <= t_max_) {
      out_.ended = true;
      out_.end = state_at(ts);
    }
  }
  if (!out_.ended && !out_.box_exceeded) out_.end = state_at(std::min(t_max_, t.back()));
  if (out_.box_exceeded && end_node < 0) out_.end = state_at(t.back());
}

// The compliant head's end (COMPLIANT HEAD): the first zero of δ (or of 1 + αδ') after node
// end_node − 1, on the degree-7 extrapolant of the nodes up to it (F is smooth up to the end
// from the left, not across it; the nodes after it are not used), the state there likewise;
// without an end, the state at t_max (or at the last node when the box ran out). The largest
// force and compression over the contact: the nodes', refined on their interpolant; the loss
// to the end.
void PeriodicRunner::compliant_end(int n, int end_node) {
  const int N = n + 1;
  std::vector<double> t(N);
  for (int j = 0; j < N; ++j) t[j] = j * dt_;
  const bool ends = end_node > 0 && !out_.box_exceeded;
  const int last = ends ? end_node - 1 : N - 1;  // the last node inside the contact
  const int wl = std::min(kInterp, last + 1), sl = last + 1 - wl;  // one-sided window
  auto centred = [&](double time) {
    const int c = static_cast<int>(std::lower_bound(t.begin(), t.end(), time) - t.begin());
    const int w = std::min(kInterp, last + 1);
    return std::pair{std::min(window_start(c, w, N), last + 1 - w), w};
  };
  out_.compliant = true;
  double t_end = t[last];
  if (ends) {
    const bool by_delta = !(D_[end_node] > 0) || law_.alpha == 0;
    std::vector<double> ind(D_.begin(), D_.begin() + end_node);
    if (!by_delta)
      for (int j = 0; j < end_node; ++j) ind[j] = 1 + law_.alpha * Dd_[j];
    auto Y = [&](double x) { return lagrange(&t[sl], &ind[sl], wl, x); };
    const double lo = t[last], hi = t[end_node], ylo = ind[last], yhi = Y(hi);
    double ts;
    if (ylo > 0 && yhi <= 0) {
      ts = falling_root(Y, lo, hi, ylo, yhi);
    } else {  // the extrapolant does not cross inside the step: linear in the end node's value
      const double yend = by_delta ? D_[end_node] : 1 + law_.alpha * Dd_[end_node];
      ts = std::clamp(lo + dt_ * ylo / std::max(ylo - yend, 1e-300), lo, hi);
    }
    if (ts <= t_max_) {
      out_.ended = true;
      out_.end = interpolate_state(t, u0_, v_, l_, w_, sl, wl, ts);
      // The loss over (t_last, t*]: the extrapolated rate by Gauss.
      std::vector<double> rate(wl);
      for (int q = 0; q < wl; ++q) rate[q] = law_.loss_rate(D_[sl + q], Dd_[sl + q]);
      double inc = 0;
      for (int g = 0; g < kQ; ++g)
        inc += gauss_w[g] * std::max(0.0, lagrange(&t[sl], rate.data(), wl, lo + (ts - lo) * gauss_x[g]));
      out_.energy_lost = lost_[last] + (ts - lo) * inc;
      t_end = ts;
    }
  }
  if (!out_.ended) {
    const double te = out_.box_exceeded ? t.back() : std::min(t_max_, t.back());
    const auto [s, w] = centred(te);
    out_.end = interpolate_state(t, u0_, v_, l_, w_, s, w, te);
    out_.energy_lost = lagrange(&t[s], &lost_[s], w, te);
    t_end = te;
  }
  auto peak = [&](const std::vector<double>& y) {
    int i = 0;
    for (int j = 1; j <= last && t[j] <= t_end; ++j)
      if (y[j] > y[i]) i = j;
    double best = y[i];
    if (i > 0 && i + 1 <= last) {
      const auto [s, w] = centred(t[i]);
      best = std::max(best, golden_max([&](double x) { return lagrange(&t[s], &y[s], w, x); },
                                        t[i - 1], t[i + 1]));
    }
    return best;
  };
  out_.max_force = peak(F_);
  out_.max_compression = peak(D_);
}

}  // namespace

double kink_function(int p, double x, double L) {
  const double y = x / L - std::floor(x / L);
  if (p == 2) return -L * (y * y - y + 1.0 / 6) / 2;
  if (p == 3) return -L * L * (y * y * y - 1.5 * y * y + 0.5 * y) / 6;
  throw SolverError("kink_function: p must be 2 or 3");
}

SpectralRun spectral_run(const Scene& scene, const SpectralSettings& settings) {
  if (!scene.string.infinite()) return bounded_run(scene, settings);
  return PeriodicRunner(scene, settings).run();
}

namespace {

// The coarsest --tol level: the box for the first horizon (a guess of the contact time, grown
// on demand), 8 points per min(μa, a/h) — the length scales of the field — and the run's
// length for predictions: predicted_run_length (detail.hpp; core's
// contact_duration_lower_bound, or a compliant head's own time scale).
Plan plan_periodic(const Scene& scene) {
  const double mu = scene.mass_ratio_time(), beta = scene.beta(), a = scene.string.wave_speed();
  const double h = scene.string.support_frequency(), t_max = scene.run.t_max;
  Plan p;
  // (No floor: an earlier H ≥ μ/2 made the first box up to 10× the contact on stiff supports,
  // β = 1e4, and its run 100× the work of one sized to the contact; a guess too short only
  // costs a box growth, a quarter of the next run.)
  p.H0 = contact_time_guess(beta, mu, t_max);
  // A held contact lasts to t_max (MOVING LOADS): its box at once.
  if (scene.contact.hold) p.H0 = t_max;
  double ell = std::min(mu * a, h > 0 ? a / h : mu * a) / 8;
  // A compliant head: also 8 points over a δ_m/v1, the time it takes to compress (COMPLIANT
  // HEAD), on which F rises from 0.
  if (scene.contact.compliant()) ell = std::min(ell, a * head_time(scene) / 8);
  // The start reference: the fronts' chirp is the reference's, and the field under the point
  // converges at order 3 from 2 points per a/h (the cut-off's Δt sets the error there).
  const bool ref = start_reference_scene(scene);
  if (ref) {
    ell = std::min(mu * a / 8, a / (2 * h));
    if (scene.contact.compliant()) ell = std::min(ell, a * head_time(scene) / 8);
  }
  const double L = (ref ? 1.1 : 2.2) * a * p.H0;
  p.M0 = 64;
  while (p.M0 * ell < L && p.M0 < 1e300) p.M0 *= 2;
  p.T = predicted_run_length(scene);
  return p;
}

// The cost of run_sized at M modes from horizon H over a run of length T (the contact end or
// t_max): each run that reaches the box's horizon first costs its full box, and is run again
// with the box and the modes doubled (PeriodicRunner::run, run_sized).
RunCost predict_periodic(const Scene& scene, double M, double H, double T, bool trace) {
  const double mu = scene.mass_ratio_time(), a = scene.string.wave_speed();
  const double h = scene.string.support_frequency(), t_max = scene.run.t_max;
  T = std::min(T, t_max);
  RunCost c;
  for (int grow = 0; grow < 12; ++grow) {
    const PeriodicGrid g = periodic_grid(a, h, mu, M, H, start_reference_scene(scene));
    const double n1 = std::floor(M / 2) + 1, tail = (kInterp / 2 + 1) * g.dt;
    const bool exceeded = T + tail > g.t_limit;
    const double steps = exceeded ? g.t_limit / g.dt : (T + tail) / g.dt;
    c.work += n1 * 2 * point_iterations(scene) * steps;
    c.bytes = std::max(c.bytes, run_bytes(n1, steps, trace));
    c.modes = M;
    c.horizon = H;
    c.steps = steps;
    c.box = g.L;
    if (!exceeded) break;
    H = std::min(t_max, 2 * H);
    M *= 2;
  }
  return c;
}

// The modes for a box resized from horizon `old` to `need` (the same modes per length).
double resized_periodic(double m, double old, double need) {
  return std::max(64.0, 2 * std::ceil(m * (need / old) / 2));
}

}  // namespace

SolverTraits SpectralDiscretisation::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary =
      "FFTW Fourier modes (sine modes, DST, with fixed ends) with exact Klein-Gordon "
      "dispersion and kink subtraction";
  t.description =
      "Fourier modes (FFTW r2c) advanced with the exact Klein–Gordon dispersion, the kink under "
      "the point subtracted in closed form (`spectral/spectral.hpp`); with fixed ends sine modes "
      "(FFTW's DST, `spectral/bounded.hpp`), reflected fronts landed on and subtracted too; "
      "first contact only";
  t.order = 3;
  t.error_exponents = {2, 3, 4, 5, 6};
  t.resolution_unit = "modes M";
  t.order_note =
      "≈ 3 in M with the kink subtraction (unstable without it), Richardson in 1/M; β ≤ 1e4; "
      "1e9 mode updates a solve (2.5e8 where the contact never ends) and 2 GiB a run, "
      "predicted before working (stops at the best "
      "level within them, or refuses)";
  t.auto_rank = 30;  // --solver auto: after moc and integral
  t.compliant_contact = true;  // infinite and fixed ends (spectral.hpp, COMPLIANT HEAD)
  t.prescribed_path = true;    // held at x0 (v2 = 0): l ≡ x0 as in a symmetric impact
  // Moving loads on the infinite string below the wave speed (spectral.hpp, MOVING LOADS): the
  // massless force, the guided rigid mass with its weight, held or lifting off.
  t.moving_load = true;
  // (A linear spring of K = 1e4 on central impact, β = 1, needs ~1.3e5 modes for its stiff
  // layer over a contact as long as the rigid one: refused by supports() before any work
  // (predicted_run_length). The rigid-limit case stops at K = 1e3.)
  // The tightest --tol the work limit admits on the default scene (docs/spectral-notes.md).
  t.finest_tol = 1e-7;
  return t;
}

Support SpectralDiscretisation::supports(const Scene& scene) const {
  const double a = scene.string.wave_speed();
  // Moving loads (MOVING LOADS, moving.cpp): at v != 0 or massless, moving_support alone; at
  // v = 0 (the load's rest frame) its own checks, then the central impact's below.
  if (scene.moving_load()) {
    if (const Support s = moving_support(scene, *this); !s) return s;
    if (scene.impactor.tangential_speed != 0 || !(scene.impactor.mass > 0)) return Support::yes();
  }
  if (scene.impactor.prescribed() && scene.impactor.tangential_speed != 0)
    return Support::no(
        "spectral: a prescribed path is held only at x0 (impactor.path = \"prescribed\" with "
        "tangential_speed = 0); a moving load (tangential_speed != 0, the guide doing work on "
        "the point) is not solved yet");
  if (!(std::abs(scene.impactor.tangential_speed) < a))
    return Support::no("spectral: |tangential_speed| must be below the wave speed");
  if (!(scene.impactor.normal_speed > 0) && !(scene.impactor.force > 0))
    return Support::no("spectral: normal_speed must be positive (moving into the string)");
  if (scene.contact.compliant()) {
    if (!(scene.impactor.speed() >= 1e-30 * a))
      return Support::no("spectral: a compliant head below V0 = 1e-30 a is not solved (the "
                         "contact law is not linear in V0, so the slow-impact scaling does not "
                         "apply); use integral");
  }
  // Measured limits (spectral.hpp, SUPPORTED SCENES): near-grazing impacts, and stiff supports
  // at larger angles, fail or return errors above the estimate.
  const double g = std::abs(scene.impactor.tangential_speed) / a;
  if (g > kMaxGrazing)
    return Support::no("spectral: |tangential_speed|/wave_speed = " + g3(g) + " is above " +
                       g3(kMaxGrazing) +
                       " (near-grazing: the point step fails as l' approaches a); use moc");
  if (!(scene.beta() <= kMaxBeta))
    return Support::no("spectral: beta = h m/(2 rho a) = " + g3(scene.beta()) + " is above " +
                       g3(kMaxBeta) + " (a stiff support: the modes must resolve a/h over the "
                       "box, so the work grows like beta; checked against analytic up to " +
                       g3(kMaxBeta) + "); use moc or analytic");
  if (scene.beta() * g > kMaxBetaGrazing)
    return Support::no("spectral: beta * |tangential_speed|/wave_speed = " +
                       g3(scene.beta() * g) + " is above " + g3(kMaxBetaGrazing) +
                       " (stiff support at a large angle: the implicit point step does not "
                       "converge); use moc");
  if (scene.string.infinite() && g > 0 && scene.beta() > 0) {
    const double mu = scene.mass_ratio_time();
    const double run = std::min(scene.run.t_max, contact_duration_lower_bound(scene)) / mu;
    if (run > kMaxSkewRun)
      return Support::no("spectral: a skew point on a soft support (beta = " + g3(scene.beta()) +
                         "): the contact lasts at least " + g3(run) +
                         " mu = m/(2 rho a), and runs over " + g3(kMaxSkewRun) +
                         " mu miss --tol 1e-6 by 100x or more within the work limit (the box "
                         "grows with the contact); use moc or integral, "
                         "or lower run.t_max");
  }
  const std::string why = scene.string.infinite()
                              ? coarsest_refusal(scene, plan_periodic, predict_periodic)
                              : bounded_refusal(scene);
  if (!why.empty()) return Support::no(why);
  return Support::yes();
}

namespace detail {

// The infinite string: the periodic box, grown by doubling (horizon and modes) and sized to
// the contact; --resolution N runs N modes rounded up to even, its check half as many.
Geometry periodic_geometry(const Scene& scene) {
  Geometry g;
  g.plan = plan_periodic(scene);
  g.path = "fourier-kink-subtracted";
  g.resize = true;
  g.momentum = true;
  g.predict = predict_periodic;
  g.resized = resized_periodic;
  g.grown = [](int m, double, double) { return 2 * m; };
  g.answer_modes = [](double m) { return std::max(8.0, m + std::fmod(m, 2.0)); };
  g.coarse_modes = [](double m) { return std::max(8.0, 2 * std::floor(m / 4)); };
  g.run = [](const Scene& sc, const SpectralSettings& st) { return PeriodicRunner(sc, st).run(); };
  g.grow_failure = "spectral: the box could not be sized for the contact";
  return g;
}

}  // namespace detail

}  // namespace stringimpact::spectral
