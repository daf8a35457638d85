// spectral/bounded.cpp — the sine basis on a string with fixed ends (and, with a virtual far
// end, on a semi-infinite string); see spectral.hpp for the scheme.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <functional>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "core/contact.hpp"
#include "core/numerics/interpolation.hpp"
#include "core/numerics/richardson.hpp"
#include "core/numerics/roots.hpp"
#include "spectral/bounded.hpp"
#include "spectral/detail.hpp"
#include "spectral/fourier.hpp"

namespace stringimpact::spectral {
namespace {

using cplx = std::complex<double>;
using namespace detail;
constexpr double pi = std::numbers::pi;
constexpr std::size_t kMaxFronts = 256;    // fronts tracked on the circle (images included)
constexpr double kEventReach = 1.2;        // an arrival this far past a block's end is pulled in
constexpr int kFitWindow = 32;             // nodes of the least-squares fit of F at its zero
// A force below this (relative to F0 = 2ρa v1) on both sides of a zero is not resolved in
// sign: a light point at rest on an unsupported string, its force decaying like e^{−t/μ},
// whose computed force turns negative before a reflection arrives (x0 = 0.3, m = 0.158 on
// ends ∓1: the levels' zeros at 12.9 … 17.6 μ, the force there 1.3e-6 … 3e-8 F0 and falling
// with the level, extrapolated to t* = 1.4006 just before the reflection from the near end,
// which pushes the point on to t* = 1.4832). A zero there ends the contact only once the
// force falls clearly below zero (−this × F0); a front arriving first decides, and the force
// at that arrival is no evidence of a critical mass ratio (whose force crosses zero at a
// slope of order F0/μ: of order F0 Δt/μ at the nodes next to the zero).
constexpr double kUnresolvedForce = 1e-6;
constexpr int kDegFit = 7;

// The step of a run at N sine modes on [0, D] with the point at y0: the phase (ω + a k)Δt of
// every mode ≤ kPhase, Δt ≤ μ/8, and Δt divides the round trip to the nearer end, so that a
// point at rest (central impact) meets the first reflections on a node.
double sine_step(double a, double h, double mu, double N, double D, double y0) {
  const double kmax = pi / D * N;
  double dt = kPhase / (std::sqrt(a * a * kmax * kmax + h * h) + a * kmax);
  dt = std::min(dt, mu / 8);
  const double c = 2 * std::min(y0, D - y0) / a;
  return c / std::ceil(c / dt - 1e-9);
}

// A front (a slope kink travelling at ±a) on the circle y ∈ [0, 2D) of the odd extension of
// the string; the images of the physical fronts are fronts of their own (−J, same u_xx jump,
// opposite velocity), so a reflection at an end needs no bookkeeping.
struct Front {
  double x0 = 0, t0 = 0;  // position at t0 (unreduced)
  double v = 0;           // ±a
  double J = 0;           // slope jump [u_x], right minus left
  double A = 0, B = 0;    // [u_xx] = A + B t (Klein–Gordon transport: B = ±h²J/(2a))
  double target = 0;      // rel = X − y_l at its next arrival at the point (a multiple of 2D)
  double pos(double t) const { return x0 + v * (t - t0); }
  double J2(double t) const { return A + B * t; }
};

// A block's working state over its iterations (SineRunner::block): the steps' bases and
// length, the sums at the point per step (nvec per node: the known part and each unknown
// force's), the kink sums at the point's image and at the fronts (1 + nf per step), the
// point's affine u0, u0' at the nodes, and the fronts' slope terms at each node.
struct SineBlock {
  int n0, nb, nvec, nf, nd;
  double hb = 0, tail = 0, Gscale = 0;
  std::vector<double> su, sux, sut, dist, tk, tkp, front_x;
  std::vector<Affine> u0a, va;
  std::vector<Basis> bases;
  SineBlock(int n0_, int nb_, int nf_, bool corr)
      : n0(n0_), nb(nb_), nvec(nb_ + 1), nf(nf_), nd(corr ? 1 + nf_ : 0),
        su(nvec * nb), sux(nvec * nb), sut(nvec * nb), dist(1 + nf), tk((1 + nf) * nb),
        tkp((1 + nf) * nb), front_x(nb), u0a(nb + 1), va(nb + 1), bases(nb) {}
  // The node's force index in the block (0: known).
  int unknown(int node) const { return node > n0 && node <= n0 + nb ? node - n0 : 0; }
};

// One run in the sine basis (fixed ends; a semi-infinite string gets a virtual far end):
// what it swaps against PeriodicRunner (spectral.cpp) is the basis, and with it the
// reflected fronts it must land on and subtract.
class SineRunner {
 public:
  SineRunner(const Scene& scene, const SpectralSettings& st);
  SpectralRun run();

 private:
  // The loop's own state: where the force changed sign, where an arrival ended the contact,
  // and when the balance is checked next (every kCheckEvery steps: the contact time is not
  // known ahead).
  static constexpr int kCheckEvery = 32;
  struct Stepping {
    int end_node = -1, event_end = -1;
    // The zero at end_node ends the contact: the force there was resolved in sign (not
    // unresolved_force), or it has fallen below −kUnresolvedForce·F0 since.
    bool end_confirmed = false;
    double check_dt = 0, next_check = 0;
  };
  void start();
  void check(int n);
  bool advance(int& n, Stepping& sp, ProgressClock& clock);
  void place_block(int n, int nb);
  void segment(int j, int& lo, int& hi) const;
  PointState state_at(double time, int lo, int hi) const;
  void close_at_event(int event_end);
  void close_at_zero(int end_node);
  void state_at_t_max();
  void make_table(StepTable& tab, double h) const;
  const StepTable& table_for(double h);
  Basis step_basis(int n, double h) const;
  int window_first(int n) const { return std::max(seg_, n + 1 - kDeg); }
  // [u_x] kink slope at the point from front f, on the side it is on (before/after arrival).
  double side_slope(const Front& f, double rel) const {
    const double d = f.target - rel;
    return (f.v > 0 ? 0.5 : -0.5) - d / L_;
  }
  // The point's position y_l on the box (l_ holds the slide y_l − y0, exact from 0).
  double yl(int n) const { return y0_ + l_[n]; }
  double arrival_gap(const Front& f, int n) const { return f.target - (f.pos(t_[n]) - yl(n)); }
  // The force at nodes j − 1 and j both below kUnresolvedForce × F0.
  bool unresolved_force(int j) const {
    return j > 0 && std::max(std::abs(F_[j]), std::abs(F_[j - 1])) < kUnresolvedForce * F0_;
  }
  bool passed(const Front& f, double gap) const { return f.v > 0 ? gap < -ev_tol_ : gap > ev_tol_; }
  double predict_arrival(const Front& f, int n) const;
  double end_position(int n0, int nb, double H, double& w_end) const;
  void block(int n0, int nb, double H, int ev);
  // Step i of block b, for the head's step: its basis, first node and length.
  auto head_step(const SineBlock& b) const {
    return [this, &b](int i) { return HeadStep{&b.bases[i], window_first(b.n0 + i), b.hb}; };
  }
  // The stages of a block.
  void guess_nodes(int n0, int nb, double H);
  void march_block(double H, SineBlock& b);
  Affine continuity_row_at(int i, SineBlock& b) const;
  double update_slide(const SineBlock& b);
  double land_on_front(int n0, int nb, double H, int ev) const;
  void pass(int nvec, const Coef& coef, const std::array<double, kQ>& lg, double yend,
            const StepTable& tab, int nd, const double* dist, double* tk, double* tkp,
            double* su, double* sux, double* sut);
  bool process_event(int e, const std::vector<int>& arrivals);
  void compliant_event(int e, const std::vector<int>& arrivals);
  void compliant_end(int end_node);
  // The nodal histories (resized together; with a compliant head δ, δ' and the loss too).
  std::vector<std::vector<double>*> histories() {
    std::vector<std::vector<double>*> h = {&t_, &u0_, &v_, &l_, &w_, &F_, &G_, &ux_};
    if (compliant_) h.insert(h.end(), {&dc_, &dcd_, &lost_});
    return h;
  }
  double string_energy(int node) const;
  void snapshot(double ts, int n0);
  // The stages of a snapshot: the point's path over the partial block (Gauss nodes: time,
  // weight, F, y_l; and the point at ts), the advanced modes, the kinks, the synthesis.
  struct SnapPath {
    struct Q { double s, w, F, y; };
    std::vector<Q> q;
    double yt = 0, wt = 0, Ft = 0, Fdt = 0, Gt = 0;
  };
  struct SnapKinks {
    std::vector<double> X, J, J2;  // positions on the circle, [u_x], [u_xx]
  };
  SnapPath snapshot_path(double ts, int n0) const;
  std::vector<double> snapshot_modes(double ts, int n0, const SnapPath& path) const;
  SnapKinks snapshot_kinks(double ts, const SnapPath& path, std::vector<double>& r) const;
  void synthesize_snapshot(const std::vector<double>& r, const SnapKinks& kinks, double ts,
                           Snapshot& s) const;
  double self_tail() const { return -L_ * trigamma(N_ + 1) / (2 * pi * pi); }

  const Scene& scene_;
  SpectralSettings st_;
  double rho_, a_, m_, h_, mu_, v1_, w0_, V0_, t_max_, x0_;
  double xl_, D_, L_, y0_, dk_, dt_, fscale_, ev_tol_;
  double phys_l_, phys_r_;      // the physical string (±inf on an open side)
  bool virt_r_ = false, virt_l_ = false;  // semi-infinite: which end is virtual
  int N_;
  bool corr_;
  bool symmetric_ = false;
  double F0_;
  // A compliant head (spectral.hpp, COMPLIANT HEAD): the law, δ and δ' at the nodes, the
  // damping's loss ∫ K δ^p α δ'² dt up to each node, the block's δ affine in its forces.
  bool compliant_ = false;
  HeadLaw law_;
  std::vector<double> dc_, dcd_, lost_;
  std::vector<Affine> dl_;
  std::vector<double> om_, ik_, ik2_;
  StepTable std_table_, ev_table_;
  std::vector<Front> fronts_;
  std::vector<double> b_, bd_, b2_, bd2_, b0_, bd0_;   // [v * N + i], mode n = i + 1
  std::vector<double> t_, u0_, v_, l_, w_, F_, G_, ux_;  // nodal history (l in y = x − xl)
  std::vector<int> seg_starts_;
  int seg_ = 0;
  int events_ = 0;
  std::vector<double> snap_times_;
  std::size_t next_snap_ = 0;
  SpectralRun out_;
  double E0_ = 0;  // the energy at 0+
  long long work_ = 0;
};

SineRunner::SineRunner(const Scene& scene, const SpectralSettings& st)
    : scene_(scene), st_(st) {
  rho_ = scene.string.density;
  a_ = scene.string.wave_speed();
  m_ = scene.impactor.mass;
  h_ = scene.string.support_frequency();
  mu_ = scene.mass_ratio_time();
  v1_ = scene.impactor.normal_speed;
  w0_ = scene.impactor.tangential_speed;
  V0_ = scene.impactor.speed();
  t_max_ = scene.run.t_max;
  x0_ = scene.impactor.position;
  corr_ = st.kink_correction;
  const double inf = std::numeric_limits<double>::infinity();
  phys_l_ = scene.string.left_end ? *scene.string.left_end : -inf;
  phys_r_ = scene.string.right_end ? *scene.string.right_end : inf;
  if (scene.string.infinite()) throw SolverError("spectral: the sine basis needs a fixed end");
  // A semi-infinite string gets a virtual end where nothing reflected from it can reach the
  // point before t = H (run() stops there: box_exceeded).
  double xl = phys_l_, xr = phys_r_;
  if (!scene.string.right_end || !scene.string.left_end) {
    if (!(st.horizon > 0)) throw SolverError("spectral: the virtual end needs a positive horizon");
    if (!scene.string.right_end) { xr = x0_ + 1.1 * a_ * st.horizon; virt_r_ = true; }
    else { xl = x0_ - 1.1 * a_ * st.horizon; virt_l_ = true; }
  }
  xl_ = xl;
  D_ = xr - xl;
  L_ = 2 * D_;
  y0_ = x0_ - xl_;
  if (!(y0_ > 0 && y0_ < D_))
    throw SolverError("spectral: the impact point must lie between the ends");
  if (st.modes < 8) throw SolverError("spectral: modes must be ≥ 8");
  check_memory(st.modes, (std::to_string(st.modes) + " sine modes").c_str());
  N_ = st.modes;
  dk_ = pi / D_;
  dt_ = sine_step(a_, h_, mu_, N_, D_, y0_);
  ev_tol_ = 1e-9 * a_ * dt_;
  // Central (v2 = 0) in the middle of a string with two fixed ends: symmetric under the mirror
  // through the point, so l ≡ 0 and ⟨u_x⟩ = 0 there exactly (spectral.cpp, PeriodicRunner: the rebound
  // amplifies the rounding noise of the computed one).
  symmetric_ = symmetric_impact(scene);
  fscale_ = 2 / (rho_ * D_);
  om_.resize(N_);
  ik_.resize(N_);
  ik2_.resize(N_);
  for (int i = 0; i < N_; ++i) {
    const double k = dk_ * (i + 1);
    om_[i] = std::sqrt(a_ * a_ * k * k + h_ * h_);
    ik_[i] = 1 / k;
    ik2_[i] = 1 / (k * k);
  }
  make_table(std_table_, dt_);
  // The fronts emitted at t = 0 (as on the infinite string, spectral.cpp): near the right
  // front u = f(t − x/a) with u0 = f(t − l/a); f'' = (u0'' + f' l''/a)/(1 − l'/a)².
  F0_ = 2 * rho_ * a_ * v1_;  // the force scale (a compliant head starts from F = 0)
  compliant_ = scene.contact.compliant();
  if (compliant_) law_ = head_law(scene);
  const auto [jR, jL, AR, BR, AL, BL] = compliant_
                                            ? compliant_fronts(rho_, a_, v1_, w0_, law_)
                                            : initial_fronts(rho_, a_, m_, h_, v1_, w0_);
  const double rel_img = -2 * y0_;  // images at −y0: first arrivals after one reflection
  fronts_.push_back({y0_, 0, a_, jR, AR, BR, L_});
  fronts_.push_back({y0_, 0, -a_, jL, AL, BL, -L_});
  fronts_.push_back({-y0_, 0, -a_, -jR, AR, BR, L_ * (std::ceil(rel_img / L_) - 1)});
  fronts_.push_back({-y0_, 0, a_, -jL, AL, BL, L_ * (std::floor(rel_img / L_) + 1)});
  snap_times_ = scene.output.snapshot_times;
  std::sort(snap_times_.begin(), snap_times_.end());
}

// The step table of length h (as make_step_table, but with the Duhamel weight rounded as
// h w_g sin(ωr) / ω: every sine mode has ω > 0).
void SineRunner::make_table(StepTable& tab, double h) const {
  tab.h = h;
  tab.cw.resize(N_); tab.sw.resize(N_); tab.wsw.resize(N_);
  tab.Ks.resize(std::size_t(N_) * kQ); tab.Kc.resize(std::size_t(N_) * kQ);
  for (int i = 0; i < N_; ++i) {
    const double om = om_[i];
    tab.cw[i] = std::cos(om * h);
    tab.sw[i] = std::sin(om * h) / om;
    tab.wsw[i] = om * std::sin(om * h);
    for (int g = 0; g < kQ; ++g) {
      const double r = (1 - gauss_x[g]) * h;
      tab.Ks[i * kQ + g] = h * gauss_w[g] * std::sin(om * r) / om;
      tab.Kc[i * kQ + g] = h * gauss_w[g] * std::cos(om * r);
    }
  }
}

const StepTable& SineRunner::table_for(double h) {
  if (h == dt_) return std_table_;
  if (ev_table_.h != h) make_table(ev_table_, h);
  return ev_table_;
}

// The polynomial of F and l'' on step n → n + 1 (length h): the kDeg + 1 nodes of the
// segment nearest to it, at their offsets in units of h.
Basis SineRunner::step_basis(int n, double h) const {
  const int s0 = window_first(n);
  Basis::Nodes off{};
  for (int j = 0; j <= kDeg; ++j) {
    const int node = s0 + j;
    off[j] = node == n ? 0.0 : node == n + 1 ? 1.0 : (t_[node] - t_[n]) / h;
  }
  return Basis(off);
}

// Time from node n to the next arrival of front f, with l'' held at its node value.
double SineRunner::predict_arrival(const Front& f, int n) const {
  const double gap = arrival_gap(f, n), w = w_[n], G = G_[n];
  const double s_lin = gap / (f.v - w);
  if (!(s_lin > 0) || s_lin > 4 * kDeg * dt_) return s_lin;  // far: the linear estimate will do
  double s = s_lin;
  for (int it = 0; it < 3; ++it) {
    const double phi = (f.v - w) * s - 0.5 * G * s * s - gap;
    const double sn = s - phi / (f.v - w - G * s);
    if (!(sn > 0) || sn > 2 * s_lin) break;  // keep the estimate where the model is poor
    s = sn;
  }
  return s;
}

// y_l and l' at the end of a block of nb steps of total length H from node n0 (the current
// l'' node values; for nb = 1 the step's nodes, for a start block its single cubic).
double SineRunner::end_position(int n0, int nb, double H, double& w_end) const {
  const double hb = H / nb;
  const int s0 = window_first(n0);
  Basis::Nodes off{};
  if (nb == 1) {
    for (int j = 0; j <= kDeg; ++j) {
      const int node = s0 + j;
      off[j] = node == n0 ? 0.0 : node == n0 + 1 ? 1.0 : (t_[node] - t_[n0]) / hb;
    }
  } else {
    off = Basis::uniform(0);
  }
  const Basis B(off);
  double y = yl(n0) + H * w_[n0], w = w_[n0];
  for (int j = 0; j <= kDeg; ++j) {
    y += hb * hb * B.second_integral(j, nb) * G_[s0 + j];
    w += hb * B.integral(j, nb) * G_[s0 + j];
  }
  w_end = w;
  return y;
}

void SineRunner::pass(int nvec, const Coef& coef, const std::array<double, kQ>& lg,
                         double yend, const StepTable& tab, int nd, const double* dist,
                         double* tk, double* tkp, double* su, double* sux, double* sut) {
  const std::size_t N = N_;
  std::array<cplx, kQ> bq, pq;
  for (int g = 0; g < kQ; ++g) pq[g] = bq[g] = std::polar(1.0, dk_ * lg[g]);
  const cplx be = std::polar(1.0, dk_ * yend);
  cplx pe = be;
  constexpr int kMaxD = 1 + static_cast<int>(kMaxFronts);
  std::array<cplx, kMaxD> bk, pk;
  for (int q = 0; q < nd; ++q) pk[q] = bk[q] = std::polar(1.0, dk_ * dist[q]);
  std::array<double, kDeg + 2> acc_u{}, acc_x{}, acc_t{};
  std::array<double, kMaxD> sk{}, skp{};
  for (std::size_t i = 0; i < N; ++i) {
    if (i % 256 == 0 && i) {  // renormalise the recurrences (rounding drift)
      const double n = double(i + 1);
      for (int g = 0; g < kQ; ++g) pq[g] = std::polar(1.0, dk_ * lg[g] * n);
      pe = std::polar(1.0, dk_ * yend * n);
      for (int q = 0; q < nd; ++q) pk[q] = std::polar(1.0, dk_ * dist[q] * n);
    }
    std::array<double, kQ> A, B;
    const double* ks = &tab.Ks[i * kQ];
    const double* kc = &tab.Kc[i * kQ];
    for (int g = 0; g < kQ; ++g) {
      const double s = pq[g].imag();
      A[g] = ks[g] * s;
      B[g] = kc[g] * s;
      pq[g] *= bq[g];
    }
    const double se = pe.imag(), ce = pe.real(), k = dk_ * double(i + 1);
    const double cw = tab.cw[i], sw = tab.sw[i], wsw = tab.wsw[i];
    for (int v = 0; v < nvec; ++v) {
      double fu = 0, fv = 0;
      for (int g = 0; g < kQ; ++g) { fu += coef[v][g] * A[g]; fv += coef[v][g] * B[g]; }
      const std::size_t j = v * N + i;
      const double u = b_[j], ud = bd_[j];
      const double un = cw * u + sw * ud + fu;
      const double udn = -wsw * u + cw * ud + fv;
      b2_[j] = un;
      bd2_[j] = udn;
      acc_u[v] += un * se;
      acc_t[v] += udn * se;
      acc_x[v] += k * un * ce;
    }
    for (int q = 0; q < nd; ++q) {
      sk[q] += ik2_[i] * pk[q].real();
      skp[q] += ik_[i] * pk[q].imag();
      pk[q] *= bk[q];
    }
    pe *= be;
  }
  for (int v = 0; v < nvec; ++v) { su[v] = acc_u[v]; sux[v] = acc_x[v]; sut[v] = acc_t[v]; }
  // The truncated kink sums Σ_{1≤|n|≤N} e^{ikd}/(L(ik)²) = −(2/L) Σ cos(kd)/k² and their
  // d-derivative (2/L) Σ sin(kd)/k, k = 2πn/L = nπ/D.
  for (int q = 0; q < nd; ++q) { tk[q] = -2 / L_ * sk[q]; tkp[q] = 2 / L_ * skp[q]; }
  std::swap(b_, b2_);
  std::swap(bd_, bd2_);
  work_ += static_cast<long long>(N) * nvec;
}

// One block of nb steps (total length H) from node n0; solves F, l'' at nodes n0+1 … n0+nb,
// and with ev ≥ 0 the block's length too, so that front ev meets the point at its end.
// Iterated until l'' (and H) are settled; then the commit.
void SineRunner::block(int n0, int nb, double H, int ev) {
  const std::size_t N = N_;
  b0_.assign(b_.begin(), b_.begin() + N);
  bd0_.assign(bd_.begin(), bd_.begin() + N);
  guess_nodes(n0, nb, H);
  SineBlock b(n0, nb, static_cast<int>(fronts_.size()), corr_);
  b.Gscale = V0_ / mu_ * std::max(1.0, V0_ / a_);
  b.tail = self_tail();
  std::vector<Affine> rows(nb);
  double last_change = std::numeric_limits<double>::infinity();
  bool converged = false;
  for (int it = 0; it < 60; ++it) {
    march_block(H, b);
    for (int i = 0; i < nb; ++i) rows[i] = continuity_row_at(i, b);
    if (compliant_)
      head_block_forces(law_, rows, n0, nb, dc_, dcd_, F_, F0_, head_step(b), dl_);
    else
      solve_forces(rows, n0, F_);
    double change = update_slide(b);
    if (ev >= 0) {  // the block ends where front ev meets the point
      const double Hn = land_on_front(n0, nb, H, ev);
      change = std::max(change, std::abs(Hn - H) / dt_);
      H = Hn;
    }
    if (!std::isfinite(change)) break;
    // Done when the change is at rounding, or when the observed contraction says the next
    // one would be (the iteration contracts like Δt²: this saves a pass per step), or when it
    // has stopped decreasing at the rounding floor (a 2-cycle in the last bits; the floor
    // grows with the force: 1.8e-11 measured at β = 100, where F ≈ 8.5 F0).
    const double ratio = it > 0 ? change / last_change : 1.0;
    if (change <= 1e-15 || (ratio < 0.1 && change * ratio <= 1e-15) ||
        (it > 0 && change >= last_change && change < 1e-9)) {
      converged = true;
      break;
    }
    last_change = change;
  }
  if (!converged) throw SolverError("spectral: the implicit point step did not converge");
  // Commit: combine the response vectors into the modes; point state at the nodes.
  commit_block(b_, bd_, N, n0, nb, F_, b.u0a, b.va, u0_, v_);
  if (compliant_) head_block_commit(law_, dl_, rows, n0, nb, F_, dc_, dcd_, lost_, head_step(b));
}

// The block's new nodes with guesses: F is solved for exactly; l'' extrapolated in the segment.
void SineRunner::guess_nodes(int n0, int nb, double H) {
  const int last = n0 + nb;
  for (auto* h : histories()) h->resize(last + 1);
  for (int j = n0 + 1; j <= last; ++j) {
    F_[j] = F_[n0];
    G_[j] = G_[n0];
    ux_[j] = ux_[n0];
    const int k = n0 - seg_;
    if (k >= kDeg) {
      const double tj = t_[n0] + (j - n0) * H / nb;
      G_[j] = lagrange(&t_[n0 - kDeg], &G_[n0 - kDeg], kDeg + 1, tj);
    }
  }
}

// The march over the block from its saved initial modes: the nodes' times, and on each step
// the point step (the slide y_l from l''; u0, u0' affine in the unknown forces) and the mode
// pass with its sums at the point, its image and the fronts.
void SineRunner::march_block(double H, SineBlock& b) {
  const int n0 = b.n0, nb = b.nb, nvec = b.nvec, nf = b.nf;
  b.hb = H / nb;
  const double hb = b.hb;
  for (int i = 1; i <= nb; ++i) t_[n0 + i] = i == nb ? t_[n0] + H : t_[n0] + i * hb;
  const StepTable& tab = table_for(hb);
  auto unknown = [&](int node) { return b.unknown(node); };
  auto load = [&](double x) { return x * fscale_; };
  restart_block(b_, bd_, b0_, bd0_, b.u0a[0], b.va[0], u0_[n0], v_[n0]);
  for (int i = 0; i < nb; ++i) {
    const int n = n0 + i, s0 = window_first(n);
    b.bases[i] = step_basis(n, hb);
    const Basis& B = b.bases[i];
    // The point on the step: y_l from l''; u0, u0' affine in the unknown forces.
    std::array<double, kQ> lg;
    double lend, wend;
    Coef coef;
    point_step(B, s0, hb, m_, a_, l_[n], w_[n], F_, G_, nvec, unknown, load, lg, lend, wend,
               coef, b.u0a[i], b.va[i], b.u0a[i + 1], b.va[i + 1]);
    const double yend = y0_ + lend;  // lend, lg: the slide
    if (!(yend > 0 && yend < D_))
      throw SolverError("spectral: the point reached a fixed end of the string");
    l_[n + 1] = lend;
    w_[n + 1] = wend;
    for (double& y : lg) y += y0_;
    const double te = t_[n + 1];
    b.dist[0] = 2 * yend;  // the point's image at −y_l
    for (int f = 0; f < nf; ++f) b.dist[1 + f] = yend - fronts_[f].pos(te);
    pass(nvec, coef, lg, yend, tab, b.nd, b.dist.data(), &b.tk[i * (1 + nf)],
         &b.tkp[i * (1 + nf)], &b.su[i * nvec], &b.sux[i * nvec], &b.sut[i * nvec]);
  }
}

// Continuity at node n0 + i + 1, differentiated along the path (u0' = ⟨u_t⟩ + l'⟨u_x⟩ at
// y = y_l), with the tails of the kinks: the point's own (through F'), its image at −y_l
// (slope jump −[u_x], the same u_xx jump, moving at −l'), and every front at its
// distance, on the side of the point it is on. Keeps the fronts' slope terms for the slide
// update (b.front_x).
Affine SineRunner::continuity_row_at(int i, SineBlock& b) const {
  const int nf = b.nf, nvec = b.nvec;
  const int node = b.n0 + i + 1, n = node - 1, s0 = window_first(n);
  const double hb = b.hb, tail = b.tail;
  const Basis& B = b.bases[i];
  const double w = w_[node], y = yl(node), t = t_[node], G = G_[node];
  Affine row = continuity_row(b.sut, b.sux, b.va[i + 1], i, nvec, w);
  if (!corr_) return row;
  const double c2 = a_ * a_ - w * w, al = 1 / (rho_ * c2), be = 2 * w * G / (rho_ * c2 * c2);
  const double* tq = &b.tk[i * (1 + nf)];
  const double* tqp = &b.tkp[i * (1 + nf)];
  std::array<double, kDeg + 2> eFd{};  // F' at the node as a combination of the unknowns
  for (int j = 0; j <= kDeg; ++j) {
    const int nd_ = s0 + j, v = b.unknown(nd_);
    eFd[v] += B.d1[j] / hb * (v ? 1.0 : F_[nd_]);
  }
  // [u_x] = αF, [u_x]' = αF' + βF, [u_xx] = −(l''[u_x] + 2l'[u_x]')/c².
  const double T2 = kink_function(2, 2 * y, L_) - tq[0];
  const double T2p = (0.5 - 2 * y / L_) - tqp[0];
  const double cFd = tail * al - T2 * al - 4 * w * w * T2 * al / c2;
  const double cF = tail * be - T2 * be - 2 * w * T2p * al -
                    2 * w * T2 * (G * al + 2 * w * be) / c2;
  for (int v = 0; v < nvec; ++v) row[v] += cFd * eFd[v];
  row[i + 1] += cF;
  double sx = 0, st = 0;
  for (int f = 0; f < nf; ++f) {
    const Front& fr = fronts_[f];
    const double rel = fr.pos(t) - y;
    const double S = side_slope(fr, rel) - tqp[1 + f];
    const double R = kink_function(2, rel, L_) - tq[1 + f];
    const double c = fr.J * S + fr.J2(t) * R;
    sx += c;
    st += (w - fr.v) * c;
  }
  b.front_x[i] = sx;
  row[0] += st;
  return row;
}

// The slide update: l'' = −(F/m)⟨u_x⟩ at the nodes, with the tails of the kinks. Returns the
// largest change of l'' (relative to its scale).
double SineRunner::update_slide(const SineBlock& b) {
  const int n0 = b.n0, nb = b.nb, nvec = b.nvec, nf = b.nf;
  const double hb = b.hb, tail = b.tail;
  double change = 0;
  for (int i = 0; i < nb; ++i) {
    const int node = n0 + i + 1, n = node - 1, s0 = window_first(n);
    double ux = mean_slope(b.sux, i, nvec, F_, n0);
    const double F = F_[node], w = w_[node], y = yl(node), G = G_[node];
    if (corr_) {
      const Basis& B = b.bases[i];
      const double Fd = force_rate(B, F_, s0, hb);
      const double c2 = a_ * a_ - w * w, al = 1 / (rho_ * c2), be = 2 * w * G / (rho_ * c2 * c2);
      const double J1 = al * F, J1d = al * Fd + be * F, J2 = -(G * J1 + 2 * w * J1d) / c2;
      const double T2 = kink_function(2, 2 * y, L_) - b.tk[i * (1 + nf)];
      const double T2p = (0.5 - 2 * y / L_) - b.tkp[i * (1 + nf)];
      ux += J2 * tail - J1 * T2p + J2 * T2 + b.front_x[i];
    }
    if (symmetric_) ux = 0;
    ux_[node] = ux;
    const double Gn = -F / m_ * ux;
    change = std::max(change, std::abs(Gn - G_[node]) / b.Gscale);
    G_[node] = Gn;
  }
  return change;
}

// The landing: the block's length H for which front ev meets the point at the block's end
// (Newton on the gap, with the current l''). Returns the new length.
double SineRunner::land_on_front(int n0, int nb, double H, int ev) const {
  const Front& fr = fronts_[ev];
  double Hn = H;
  for (int k = 0; k < 8; ++k) {
    double we = 0;
    const double y = end_position(n0, nb, Hn, we);
    const double phi = fr.pos(t_[n0] + Hn) - y - fr.target;
    Hn -= phi / (fr.v - we);
    if (std::abs(phi) < 1e-15 * D_) break;
  }
  if (!(Hn > 0) || !std::isfinite(Hn))
    throw SolverError("spectral: could not place a reflected front's arrival on a step");
  return Hn;
}

// Fronts meeting the point at node e. Near the point, on each side, u is an outgoing and an
// incoming wave: right u = f(t − x/a) + g(t + x/a), left u = p(t + x/a) + q(t − x/a) (with
// h > 0 the jumps across a characteristic obey the same algebra: [u_t, u_xt, u_tt] =
// (∓a, ∓a, a²)·[u_x, u_xx, u_xx]). An arriving front jumps the incoming wave's derivatives
// (g from the right, q from the left); continuity along the path,
//   f'(1 − r) + g'(1 + r) = u0',   f''(1 − r)² − f'l''/a + g''(1 + r)² + g'l''/a = u0''
// (r = l'/a; mirrored on the left), then fixes the outgoing jumps: the slopes (Δf' =
// −Δg'(1 + r)/(1 − r): the massive point reflects a slope kink totally, so the force jumps
// by ΔF = 2ρa(a ± l')J for a front of jump J from the left/right), and the u_xx jumps from
// Δu0'' = ΔF/m and the jump of l'' (l''_+ = −(F_+/m)⟨u_x⟩_+). The point emits a right- and a
// left-moving front carrying the outgoing jumps less those of the arriving fronts, which go
// on along the same paths (and merge with them). Only values before the arrival and l''_+
// enter: no iteration. Node e is duplicated: e keeps the values before the arrival (ending a
// segment), e + 1 the values after (starting one). Returns false if the force falls to ≤ 0:
// the contact ends at the arrival.
bool SineRunner::process_event(int e, const std::vector<int>& arrivals) {
  const double te = t_[e], y = yl(e), w = w_[e], r = w / a_;
  const double Fm = F_[e], Gm = G_[e], c2 = a_ * a_ - w * w;
  // One-sided slopes before, and the waves' derivatives they imply.
  const double J1m = Fm / (rho_ * c2), uxr = ux_[e] + 0.5 * J1m, uxl = ux_[e] - 0.5 * J1m;
  const double u0d = v_[e];
  const double gm = 0.5 * (u0d + (1 - r) * a_ * uxr), fm = gm - a_ * uxr;
  const double qm = 0.5 * (u0d - (1 + r) * a_ * uxl), pm = qm + a_ * uxl;
  double dg1 = 0, dg2 = 0, dq1 = 0, dq2 = 0, JinR = 0, J2inR = 0, JinL = 0, J2inL = 0;
  for (int c : arrivals) {
    Front& f = fronts_[c];
    const double J2 = f.J2(te);
    if (f.v < 0) {  // from the right: g(t + x/a), new values to the right of the front
      dg1 += a_ * f.J;
      dg2 += a_ * a_ * J2;
      JinL += f.J;  // goes on to the left
      J2inL += J2;
    } else {        // from the left: q(t − x/a), new values to the left of the front
      dq1 += a_ * f.J;
      dq2 -= a_ * a_ * J2;
      JinR += f.J;
      J2inR += J2;
    }
    f.target += f.v > 0 ? L_ : -L_;
  }
  ++events_;
  const double df1 = -dg1 * (1 + r) / (1 - r), dp1 = -dq1 * (1 - r) / (1 + r);
  const double fp = fm + df1, gp = gm + dg1, pp = pm + dp1, qp = qm + dq1;
  const double uxr_p = (gp - fp) / a_, uxl_p = (pp - qp) / a_;
  const double Fp = rho_ * c2 * (uxr_p - uxl_p), dF = Fp - Fm;
  const double uxp = 0.5 * (uxr_p + uxl_p), Gp = -Fp / m_ * uxp;
  if (!(Fp > 0)) return false;
  const double df2 = (dF / m_ + (fp * Gp - fm * Gm) / a_ - (gp * Gp - gm * Gm) / a_ -
                      dg2 * (1 + r) * (1 + r)) / ((1 - r) * (1 - r));
  const double dp2 = (dF / m_ - (pp * Gp - pm * Gm) / a_ + (qp * Gp - qm * Gm) / a_ -
                      dq2 * (1 - r) * (1 - r)) / ((1 + r) * (1 + r));
  for (auto* h : {&t_, &u0_, &v_, &l_, &w_}) h->push_back((*h)[e]);
  F_.push_back(Fp);
  G_.push_back(Gp);
  ux_.push_back(uxp);
  seg_ = e + 1;
  seg_starts_.push_back(seg_);
  // The new fronts: the outgoing jumps (right [·] = outside − inside = −Δf''/a², Δf'/a; left
  // [·] = inside − outside = Δp''/a², Δp'/a) less the arriving fronts going on with them.
  const double jR = df1 / a_ - JinR, jL = dp1 / a_ - JinL;
  const double J2R = -df2 / (a_ * a_) - J2inR, J2L = dp2 / (a_ * a_) - J2inL;
  const double BR = h_ * h_ * jR / (2 * a_), BL = -h_ * h_ * jL / (2 * a_);
  const double AR = J2R - BR * te, AL = J2L - BL * te;
  const double rel_img = -2 * y;
  const std::size_t first_new = fronts_.size();
  fronts_.push_back({y, te, a_, jR, AR, BR, L_});
  fronts_.push_back({y, te, -a_, jL, AL, BL, -L_});
  fronts_.push_back({-y, te, -a_, -jR, AR, BR, L_ * (std::ceil(rel_img / L_) - 1)});
  fronts_.push_back({-y, te, a_, -jL, AL, BL, L_ * (std::floor(rel_img / L_) + 1)});
  // Merge fronts on the same path into the new one; drop fronts that carry nothing.
  std::vector<bool> gone(fronts_.size(), false);
  for (std::size_t j = first_new; j < fronts_.size(); ++j)
    for (std::size_t i = 0; i < first_new; ++i) {
      if (gone[i] || fronts_[i].v != fronts_[j].v) continue;
      const double apart = std::remainder(fronts_[i].pos(te) - fronts_[j].pos(te), L_);
      if (std::abs(apart) > 1e-9 * D_) continue;
      fronts_[j].J += fronts_[i].J;
      fronts_[j].A += fronts_[i].A;
      fronts_[j].B += fronts_[i].B;
      gone[i] = true;
    }
  const double Js = V0_ / a_, J2s = Js / std::min(mu_ * a_, D_);
  std::vector<Front> kept;
  for (std::size_t i = 0; i < fronts_.size(); ++i) {
    const Front& f = fronts_[i];
    if (gone[i]) continue;
    if (std::abs(f.J) <= 1e-13 * Js && std::abs(f.J2(te)) <= 1e-12 * J2s) continue;
    kept.push_back(f);
  }
  fronts_ = std::move(kept);
  if (fronts_.size() > kMaxFronts)
    throw SolverError("spectral: more than " + std::to_string(kMaxFronts) +
                      " reflected fronts to track before the contact ended; lower t_max");
  return true;
}

// E_string = (ρD/4) Σ (b'² + ω² b²) plus the tails n > N of the slope kinks (the point, its
// image and every front on the circle of length 2D, cross terms included), halved: the circle
// holds the string and its odd image (spectral.cpp, PeriodicRunner::string_energy).
double SineRunner::string_energy(int node) const {
  double e = 0;
  for (int i = 0; i < N_; ++i) e += bd_[i] * bd_[i] + om_[i] * om_[i] * b_[i] * b_[i];
  e *= 0.25 * rho_ * D_;
  if (!corr_) return e;
  const double t = t_[node], y = yl(node), w = w_[node];
  std::vector<double> X = {y, -y}, V = {w, -w};
  const double J1 = F_[node] / (rho_ * (a_ * a_ - w * w));
  std::vector<double> J = {J1, -J1};
  for (const Front& f : fronts_) {
    X.push_back(f.pos(t));
    V.push_back(f.v);
    J.push_back(f.J);
  }
  const std::size_t K = X.size();
  const double T0 = L_ * L_ * trigamma(N_ + 1) / (4 * pi * pi);
  double et = 0;
  for (std::size_t i = 0; i < K; ++i) {
    et += J[i] * J[i] * (V[i] * V[i] + a_ * a_) * T0;
    for (std::size_t j = i + 1; j < K; ++j) {
      if (J[i] == 0 || J[j] == 0) continue;
      const double d = X[i] - X[j];
      const cplx b = std::polar(1.0, dk_ * d);
      cplx p = b;
      double tr = 0;
      for (int n = 0; n < N_; ++n) {
        if (n % 256 == 0 && n) p = std::polar(1.0, dk_ * d * double(n + 1));
        tr += p.real() * ik2_[n];
        p *= b;
      }
      const double T = -0.5 * L_ * kink_function(2, d, L_) - tr;
      et += 2 * J[i] * J[j] * (V[i] * V[j] + a_ * a_) * T;
    }
  }
  return e + 0.5 * rho_ / L_ * et;
}

// u(x, ts) for ts in (t_{n0}, end of the block from n0]: the modes at node n0 (b0_) advanced by
// Duhamel over the block's steps (Gauss nodes on each), the kinks' sine coefficients
// subtracted, the remainder synthesised by the DST-I on a 4× padded grid and interpolated
// (degree 7, odd reflection at the ends), the kinks added back in closed form.
void SineRunner::snapshot(double ts, int n0) {
  const int P = std::max(2, scene_.output.snapshot_points);
  Snapshot s;
  s.t = ts;
  s.x.resize(P);
  s.u.assign(P, 0.0);
  const double xa = std::max(phys_l_, x0_ - a_ * ts), xb = std::min(phys_r_, x0_ + a_ * ts);
  for (int i = 0; i < P; ++i) s.x[i] = xa + (xb - xa) * i / (P - 1);
  if (!(ts > 0)) {
    for (int i = 0; i < P; ++i) s.x[i] = x0_;
    out_.snapshots.push_back(std::move(s));
    return;
  }
  const SnapPath path = snapshot_path(ts, n0);
  std::vector<double> r = snapshot_modes(ts, n0, path);
  const SnapKinks kinks = snapshot_kinks(ts, path, r);
  synthesize_snapshot(r, kinks, ts, s);
  out_.snapshots.push_back(std::move(s));
}

// The point's path over [t_{n0}, ts], step by step: Gauss nodes with F and y_l there (the
// Duhamel integral's forcing), and y_l, l', F, F', l'' at ts.
SineRunner::SnapPath SineRunner::snapshot_path(double ts, int n0) const {
  SnapPath path;
  auto& q = path.q;
  double &yt = path.yt, &wt = path.wt, &Ft = path.Ft, &Fdt = path.Fdt, &Gt = path.Gt;
  for (int n = n0; n + 1 < static_cast<int>(t_.size()) && t_[n] < ts; ++n) {
    const double h = t_[n + 1] - t_[n], tb = std::min(t_[n + 1], ts), th_b = (tb - t_[n]) / h;
    const Basis B = step_basis(n, h);
    const int s0 = window_first(n);
    auto at = [&](double th, double& F, double& y) {
      F = 0;
      y = yl(n) + h * w_[n] * th;
      for (int j = 0; j <= kDeg; ++j) {
        F += B.value(j, th) * F_[s0 + j];
        y += h * h * B.second_integral(j, th) * G_[s0 + j];
      }
    };
    for (int g = 0; g < kQ; ++g) {
      SnapPath::Q e;
      e.s = t_[n] + (tb - t_[n]) * gauss_x[g];
      e.w = (tb - t_[n]) * gauss_w[g];
      at(th_b * gauss_x[g], e.F, e.y);
      q.push_back(e);
    }
    at(th_b, Ft, yt);
    wt = w_[n];
    Fdt = Gt = 0;
    for (int j = 0; j <= kDeg; ++j) {
      wt += h * B.integral(j, th_b) * G_[s0 + j];
      Fdt += B.derivative(j, th_b) * F_[s0 + j] / h;
      Gt += B.value(j, th_b) * G_[s0 + j];
    }
  }
  return path;
}

// The sine coefficients at ts: the modes at node n0 (b0_) advanced by Duhamel over the path.
std::vector<double> SineRunner::snapshot_modes(double ts, int n0, const SnapPath& path) const {
  const double tau = ts - t_[n0];
  std::vector<double> r(N_);
  for (int i = 0; i < N_; ++i) {
    const double om = om_[i], k = dk_ * (i + 1);
    double u = std::cos(om * tau) * b0_[i] + std::sin(om * tau) / om * bd0_[i];
    for (const SnapPath::Q& e : path.q)
      u -= e.w * std::sin(om * (ts - e.s)) / om * fscale_ * e.F * std::sin(k * e.y);
    r[i] = u;
  }
  return r;
}

// The kinks at ts: the point and its image, and the fronts (all on the circle); their sine
// coefficients subtracted from r.
SineRunner::SnapKinks SineRunner::snapshot_kinks(double ts, const SnapPath& path,
                                                 std::vector<double>& r) const {
  const double yt = path.yt, wt = path.wt, Ft = path.Ft, Fdt = path.Fdt, Gt = path.Gt;
  SnapKinks kinks;
  std::vector<double>&X = kinks.X, &J = kinks.J, &J2 = kinks.J2;
  const double J1 = corr_ ? Ft / (rho_ * (a_ * a_ - wt * wt)) : 0;
  const double c2 = a_ * a_ - wt * wt;
  const double J1d = corr_ ? Fdt / (rho_ * c2) + 2 * Ft * wt * Gt / (rho_ * c2 * c2) : 0;
  const double J2p = corr_ ? -(Gt * J1 + 2 * wt * J1d) / c2 : 0;
  if (corr_) {
    X = {yt, -yt};
    J = {J1, -J1};
    J2 = {J2p, J2p};
    for (const Front& f : fronts_) {
      X.push_back(f.pos(ts));
      J.push_back(f.J);
      J2.push_back(f.J2(ts));
    }
  }
  for (int i = 0; i < N_; ++i) {
    const double k = dk_ * (i + 1);
    double c = 0;
    for (std::size_t p = 0; p < X.size(); ++p)
      c -= 2 * J[p] * std::sin(k * X[p]) / (L_ * k * k) +
           2 * J2[p] * std::cos(k * X[p]) / (L_ * k * k * k);
    r[i] -= c;
  }
  return kinks;
}

// The field on the snapshot's points: the remainder r synthesised by the DST-I on a 4× padded
// grid and interpolated (degree 7, odd about both ends), the kinks added back in closed form.
void SineRunner::synthesize_snapshot(const std::vector<double>& r, const SnapKinks& kinks,
                                     double ts, Snapshot& s) const {
  const std::vector<double>&X = kinks.X, &J = kinks.J, &J2 = kinks.J2;
  const int P = static_cast<int>(s.x.size());
  const int Ng = 4 * (N_ + 1) - 1;
  const std::vector<double> g = SineGrid::get(Ng).synthesize(r);
  const double hy = D_ / (Ng + 1);
  auto grid = [&](int j) {  // u on the padded grid, odd about both ends
    const int M2 = 2 * (Ng + 1);
    j = ((j % M2) + M2) % M2;
    if (j == 0 || j == Ng + 1) return 0.0;
    return j <= Ng ? g[j - 1] : -g[M2 - j - 1];
  };
  for (int i = 0; i < P; ++i) {
    const double y = s.x[i] - xl_, pos = y / hy;
    const int j0 = static_cast<int>(std::floor(pos)) - 3;
    double xs[kInterp], ys[kInterp];
    for (int k = 0; k < kInterp; ++k) {
      xs[k] = j0 + k;
      ys[k] = grid(j0 + k);
    }
    double u = lagrange(xs, ys, kInterp, pos);
    for (std::size_t p = 0; p < X.size(); ++p)
      u += J[p] * kink_function(2, y - X[p], L_) + J2[p] * kink_function(3, y - X[p], L_);
    s.u[i] = std::abs(s.x[i] - x0_) <= a_ * ts ? u : 0.0;
  }
  // Each end of the grid is a fixed end or a front that has not reached one: u = 0 there.
  s.u.front() = s.u.back() = 0;
}

// The run: the start, blocks of steps until the contact's end (or t_max, or the box's
// reach), then the end state.
SpectralRun SineRunner::run() {
  start();
  Stepping sp;
  sp.check_dt = kCheckEvery * dt_;
  sp.next_check = sp.check_dt;
  ProgressClock clock(st_.progress);
  int n = 0;
  while (advance(n, sp, clock)) {
  }
  check(static_cast<int>(t_.size()) - 1);
  out_.steps = static_cast<long long>(t_.size()) - 1;
  out_.work = work_;
  out_.events = events_;
  if (compliant_) compliant_end(sp.end_node);
  else if (sp.event_end >= 0) close_at_event(sp.event_end);
  else if (sp.end_node >= 0 && !out_.box_exceeded) close_at_zero(sp.end_node);
  if (!out_.ended) state_at_t_max();
  out_.end.l += x0_;
  if (st_.record_trace) finish_trace(out_.trace, scene_, out_.end, out_.ended);
  require_finite(out_.end, "spectral");
  return std::move(out_);
}

// t = 0: no modes excited; the point's history starts with its 0+ state (d'Alembert).
void SineRunner::start() {
  const std::size_t N = N_;
  const int nv = kDeg + 1;
  b_.assign(N * nv, 0.0); bd_.assign(N * nv, 0.0);
  b2_.assign(N * nv, 0.0); bd2_.assign(N * nv, 0.0);
  const double G0 = -(F0_ / m_) * v1_ * w0_ / (a_ * a_ - w0_ * w0_);  // ⟨u_x⟩(0+), d'Alembert
  t_ = {0}; u0_ = {0}; v_ = {-v1_}; l_ = {0}; w_ = {w0_}; F_ = {F0_}; G_ = {G0};
  ux_ = {v1_ * w0_ / (a_ * a_ - w0_ * w0_)};
  if (compliant_) {  // the head touches with δ = 0, δ' = v1: no force yet
    F_ = {0};
    G_ = {0};
    ux_ = {0};
    dc_ = {0};
    dcd_ = {v1_};
    lost_ = {0};
  }
  seg_starts_ = {0};
  seg_ = 0;
  E0_ = initial_energy(scene_);
  out_.box_length = L_;
  out_.dt = dt_;
  if (st_.record_trace) check(0);
}

// The balance (and the trace) at node n.
void SineRunner::check(int n) {
  const double es = string_energy(n);
  const double ep = 0.5 * m_ * (v_[n] * v_[n] + w_[n] * w_[n]);
  const double eh = compliant_ ? law_.potential(dc_[n]) + lost_[n] : 0.0;
  out_.energy_drift = std::max(out_.energy_drift, std::abs(es + ep + eh - E0_) / E0_);
  if (st_.record_trace) {
    out_.trace.push(t_[n], u0_[n], v_[n], l_[n] + x0_, w_[n], F_[n], es, ep);
    if (compliant_) out_.trace.compression.push_back(dc_[n]);
  }
}

// One pass of the loop from node n: the arrivals there, the stop rules, one block of steps
// (landing on a front's arrival when one falls inside), the force's sign, the balance and
// the snapshots. False when the run is over.
bool SineRunner::advance(int& n, Stepping& sp, ProgressClock& clock) {
  // Fronts meeting the point at this node.
  std::vector<int> arrivals;
  for (int f = 0; f < static_cast<int>(fronts_.size()); ++f) {
    const double gap = arrival_gap(fronts_[f], n);
    if (std::abs(gap) <= ev_tol_) arrivals.push_back(f);
    else if (passed(fronts_[f], gap))
      throw SolverError("spectral: internal: a reflected front passed the point unnoticed");
  }
  if (!arrivals.empty()) {
    // (A compliant head's force is continuous at an arrival: no branch to decide there.)
    if (!compliant_ && !unresolved_force(n))
      out_.min_arrival_force = std::min(out_.min_arrival_force, F_[n] / F0_);
    if (sp.end_node >= 0 && !sp.end_confirmed) sp.end_node = -1;  // the front decides
    if (sp.end_node >= 0 || t_[n] > t_max_) return false;
    if (compliant_) compliant_event(n, arrivals);
    else if (!process_event(n, arrivals)) { sp.event_end = n; return false; }
    ++n;
  }
  // The end's fit takes kFitWindow/2 nodes past the zero; a compliant head's end uses the
  // nodes before it only.
  const int past_end = compliant_ ? 1 : kFitWindow / 2;
  if (sp.end_node >= 0 && sp.end_confirmed && n >= sp.end_node + past_end) return false;
  if ((sp.end_node < 0 || !sp.end_confirmed) && t_[n] >= t_max_ + (kInterp / 2) * dt_)
    return false;
  // Semi-infinite: stop before anything reflected from the virtual end can reach the point
  // (the first such signal is the initial front; margin: a start block, 3 × 1.2 steps).
  const double reach = a_ * (t_[n] + 5 * dt_);
  if ((virt_r_ && reach >= 2 * D_ - y0_ - yl(n)) || (virt_l_ && reach >= y0_ + yl(n))) {
    out_.box_exceeded = true;
    return false;
  }
  check_budget(work_, st_.max_work, N_, t_[n], t_max_);
  if (run_bytes(N_, n, st_.record_trace) > kMaxBytes)
    throw SolverError("spectral: the nodal history of " + std::to_string(n) +
                      " steps reached the memory limit");
  if (clock.due())
    std::fprintf(stderr, "spectral: level %d, %d modes, t = %.4g of %.4g\n", st_.level, N_,
                 t_[n], t_max_);
  const int nb = n == seg_ ? kDeg : 1;
  place_block(n, nb);
  for (int j = n + 1; j <= n + nb; ++j) {
    if (!std::isfinite(F_[j]) || !std::isfinite(G_[j]) || !std::isfinite(v_[j]))
      throw SolverError("spectral: non-finite state; the scene is outside the scheme's reach");
    // A sign change at rounding level (a light point at rest on an unsupported string,
    // its force decaying like e^{−t/μ}) is not an end.
    // A compliant head: F = 0 exactly once δ (or 1 + αδ') is ≤ 0, the end is its zero.
    if (sp.end_node < 0 && F_[j] <= 0 && F_[j - 1] > 0 &&
        (compliant_ || std::max(F_[j - 1], -F_[j]) > 1e-12 * F0_)) {
      sp.end_node = j;
      sp.end_confirmed = compliant_ || !unresolved_force(j);
    }
    if (sp.end_node >= 0 && F_[j] < -kUnresolvedForce * F0_) sp.end_confirmed = true;
  }
  if (st_.record_trace || t_[n + nb] >= sp.next_check || nb > 1) {
    check(n + nb);
    while (sp.next_check <= t_[n + nb]) sp.next_check += sp.check_dt;
  }
  // Snapshots in (t_n, t_{n+nb}] from the modes at node n; none after the step in which the
  // force fell to zero (the run goes on a few steps with the point attached, for the fit of
  // the end, which a free string would not see).
  while (st_.want_snapshots && next_snap_ < snap_times_.size() &&
         snap_times_[next_snap_] <= t_[n + nb]) {
    const double ts = snap_times_[next_snap_];
    if ((ts > t_[n] || n == 0) && (sp.end_node < 0 || ts <= t_[sp.end_node])) snapshot(ts, n);
    ++next_snap_;
  }
  n += nb;
  return true;
}

// The block of nb steps from node n, shortened to end on the first front's arrival the
// prediction sees inside it; an arrival it missed makes the block be redone ending there.
void SineRunner::place_block(int n, int nb) {
  double H = nb * dt_;
  int ev = -1;
  for (int f = 0; f < static_cast<int>(fronts_.size()); ++f) {
    const double s = predict_arrival(fronts_[f], n);
    if (s > 0 && s <= kEventReach * nb * dt_ && (ev < 0 || s < H)) { H = s; ev = f; }
  }
  for (int attempt = 0; attempt < 4; ++attempt) {
    block(n, nb, H, ev);
    int miss = -1;
    double s_miss = std::numeric_limits<double>::infinity();
    const double Hb = t_[n + nb] - t_[n];
    for (int f = 0; f < static_cast<int>(fronts_.size()); ++f) {
      if (f == ev) continue;
      const double gap = arrival_gap(fronts_[f], n + nb);
      if (!passed(fronts_[f], gap)) continue;
      const double s = Hb - std::abs(gap) / std::abs(fronts_[f].v - w_[n + nb]);
      if (s < s_miss) { s_miss = s; miss = f; }
    }
    if (miss < 0) return;
    // An arrival inside the block the prediction missed: redo the block ending there.
    for (auto* h : histories()) h->resize(n + 1);
    std::copy(b0_.begin(), b0_.end(), b_.begin());
    std::copy(bd0_.begin(), bd0_.end(), bd_.begin());
    ev = miss;
    H = std::max(s_miss, 1e-6 * dt_);
  }
  throw SolverError("spectral: could not place a reflected front's arrival on a step");
}

// The segment [lo, hi] (between arrivals) holding node j; interpolation stays inside it.
void SineRunner::segment(int j, int& lo, int& hi) const {
  const int last = static_cast<int>(t_.size()) - 1;
  lo = 0;
  hi = last;
  for (int s : seg_starts_) {
    if (s <= j) lo = s;
    else { hi = s - 1; break; }
  }
}

PointState SineRunner::state_at(double time, int lo, int hi) const {
  const auto it = std::lower_bound(t_.begin() + lo, t_.begin() + hi + 1, time);
  const int c = static_cast<int>(it - t_.begin());
  const int w = std::min(kInterp, hi - lo + 1), s = lo + window_start(c - lo, w, hi - lo + 1);
  return interpolate_state(t_, u0_, v_, l_, w_, s, w, time);
}

// The force fell to ≤ 0 at an arrival: the contact ends there, on the node.
void SineRunner::close_at_event(int event_end) {
  PointState p;
  p.t = t_[event_end]; p.u0 = u0_[event_end]; p.v = v_[event_end];
  p.l = l_[event_end]; p.w = w_[event_end];
  if (p.t <= t_max_) { out_.ended = true; out_.ended_at_event = true; out_.end = p; }
}

// The zero of F after node end_node − 1: a least-squares polynomial (degree kDegFit) through
// up to kFitWindow nodes around it, which filters the ringing at the cut-off frequency
// a k_max (period ≈ π steps) that an arrival leaves in F at O(M⁻³) and that made τ* converge
// irregularly; u0' (F integrated) does not see it. Degree-7 interpolation where the segment
// is short.
void SineRunner::close_at_zero(int end_node) {
  int lo, hi;
  segment(end_node, lo, hi);
  const int w = std::min(kFitWindow, hi - lo + 1);
  const int s = lo + window_start(end_node - lo, w, hi - lo + 1);
  std::function<double(double)> Fi, dFi;
  double noise = 0;
  if (w >= 2 * kDegFit) {
    const double tc = t_[end_node], sc = t_[s + w - 1] - t_[s];
    Eigen::MatrixXd V(w, kDegFit + 1);
    Eigen::VectorXd rhs(w);
    for (int r = 0; r < w; ++r) {
      const double x = (t_[s + r] - tc) / sc;
      double p = 1;
      for (int c = 0; c <= kDegFit; ++c) { V(r, c) = p; p *= x; }
      rhs(r) = F_[s + r];
    }
    const Eigen::VectorXd coef = V.colPivHouseholderQr().solve(rhs);
    Fi = [coef, tc, sc](double t) {
      const double x = (t - tc) / sc;
      double v = 0;
      for (int c = kDegFit; c >= 0; --c) v = v * x + coef(c);
      return v;
    };
    // The force's noise: the fit's residual (its degrees of freedom w − kDegFit − 1).
    noise = std::sqrt((V * coef - rhs).squaredNorm() / (w - kDegFit - 1));
    dFi = [coef, tc, sc](double t) {
      const double x = (t - tc) / sc;
      double v = 0;
      for (int c = kDegFit; c >= 1; --c) v = v * x + c * coef(c);
      return v / sc;
    };
  } else {
    const int wi = std::min(kInterp, hi - lo + 1);
    const int si = lo + window_start(end_node - lo, wi, hi - lo + 1);
    Fi = [this, si, wi](double t) { return lagrange(&t_[si], &F_[si], wi, t); };
  }
  // The filtered zero may lie a node either side of the nodes' sign change.
  int a0 = end_node - 1, a1 = end_node;
  for (int k = 0; k < 3 && !(Fi(t_[a0]) > 0); ++k) a0 = std::max(s, a0 - 1);
  for (int k = 0; k < 3 && !(Fi(t_[a1]) <= 0); ++k) a1 = std::min(s + w - 1, a1 + 1);
  const double lo_t = t_[a0], hi_t = t_[a1];
  const double flo = Fi(lo_t), fhi = Fi(hi_t);
  double ts = t_[end_node - 1] + (t_[end_node] - t_[end_node - 1]) * F_[end_node - 1] /
                                     (F_[end_node - 1] - F_[end_node]);
  if (flo > 0 && fhi <= 0) ts = falling_root(Fi, lo_t, hi_t, flo, fhi);
  if (ts <= t_max_) {
    out_.ended = true;
    out_.end = state_at(ts, lo, hi);
    // The zero moves by the noise over the slope: where the force decays to nothing (a light
    // point at rest, F ~ e^{−t/μ}) that is the whole tail, a reflection may arrive within it,
    // and the end is not determined: past 1% of t*, the floor is 1 (x0 = 0.3, m = 0.158 at
    // --resolution 256 … 2048: 0.25 … 0.13 of t*, where the ends at 1.02 … 1.35 miss the
    // reflection's push and u0' is off by 0.32).
    if (dFi && noise > 0) {
      const double slope = std::abs(dFi(ts));
      const double rel = slope > 0 ? 3 * noise / slope / std::max(ts, 1e-3 * mu_) : 1.0;
      out_.end_floor = rel > 0.01 ? 1.0 : rel;
    }
  }
}

// Fronts meeting a compliant head at node e. The force is continuous there (the fronts carry
// no slope jump: compliant_fronts), so they pass the point: the transmitted jumps equal the
// arriving ones and nothing is reflected to this order (a p = 1 front's u_xx jump makes δ''
// jump, F'' for α = 0; with α > 0 F' jumps, and the u_xx jumps the point then emits are not
// tracked: spectral.hpp, COMPLIANT HEAD). The step lands on the arrival all the same and a
// segment starts there (the force's higher derivatives jump): node e is duplicated.
void SineRunner::compliant_event(int e, const std::vector<int>& arrivals) {
  for (int c : arrivals) {
    Front& f = fronts_[c];
    f.target += f.v > 0 ? L_ : -L_;
  }
  ++events_;
  for (auto* h : histories()) h->push_back((*h)[e]);
  seg_ = e + 1;
  seg_starts_.push_back(seg_);
}

// The compliant head's end (as PeriodicRunner::compliant_end): the first zero of δ (or of
// 1 + αδ') after node end_node − 1, on the degree-7 extrapolant of the nodes of its segment up
// to it (F is not smooth across the end; the nodes after it are not used), the state there
// likewise; without an end, the state at t_max (state_at_t_max). The largest force and
// compression: the nodes', refined on their interpolant in the segment; the loss to the end.
void SineRunner::compliant_end(int end_node) {
  out_.compliant = true;
  const int N = static_cast<int>(t_.size());
  const bool ends = end_node > 0 && !out_.box_exceeded;
  const int last = ends ? end_node - 1 : N - 1;  // the last node inside the contact
  int lo, hi;
  segment(last, lo, hi);
  const int wl = std::min(kInterp, last - lo + 1), sl = last + 1 - wl;  // one-sided window
  double t_end = t_[last];
  if (ends) {
    const bool by_delta = !(dc_[end_node] > 0) || law_.alpha == 0;
    std::vector<double> ind(dc_.begin(), dc_.begin() + end_node);
    if (!by_delta)
      for (int j = 0; j < end_node; ++j) ind[j] = 1 + law_.alpha * dcd_[j];
    // A least-squares polynomial (degree kDegFit) through up to kFitWindow nodes of the
    // segment before the end, as close_at_zero does for the rigid force: it filters the
    // ringing at the cut-off that an arrival leaves in δ (with the degree-7 extrapolant of the
    // last 8 nodes t* converged irregularly after an arrival while u0' did at order 3).
    std::function<double(double)> Y = [&](double x) {
      return lagrange(&t_[sl], &ind[sl], wl, x);
    };
    const int wf = std::min(kFitWindow, last - lo + 1), sf = last + 1 - wf;
    if (wf >= 2 * kDegFit) {
      const double tc = t_[last], sc = t_[last] - t_[sf];
      Eigen::MatrixXd V(wf, kDegFit + 1);
      Eigen::VectorXd rhs(wf);
      for (int r = 0; r < wf; ++r) {
        const double x = (t_[sf + r] - tc) / sc;
        double q = 1;
        for (int c = 0; c <= kDegFit; ++c) { V(r, c) = q; q *= x; }
        rhs(r) = ind[sf + r];
      }
      const Eigen::VectorXd coef = V.colPivHouseholderQr().solve(rhs);
      Y = [coef, tc, sc](double x) {
        const double y = (x - tc) / sc;
        double v = 0;
        for (int c = kDegFit; c >= 0; --c) v = v * y + coef(c);
        return v;
      };
    }
    const double tlo = t_[last], thi = t_[end_node], ylo = Y(tlo), yhi = Y(thi);
    double ts;
    if (ylo > 0 && yhi <= 0 && wl > 1) {
      ts = falling_root(Y, tlo, thi, ylo, yhi);
    } else {  // the extrapolant does not cross inside the step: linear in the end node's value
      const double yend = by_delta ? dc_[end_node] : 1 + law_.alpha * dcd_[end_node];
      ts = std::clamp(tlo + (thi - tlo) * ylo / std::max(ylo - yend, 1e-300), tlo, thi);
    }
    if (ts <= t_max_) {
      out_.ended = true;
      out_.end = interpolate_state(t_, u0_, v_, l_, w_, sl, wl, ts);
      // The loss over (t_last, t*]: the extrapolated rate by Gauss.
      std::vector<double> rate(wl);
      for (int q = 0; q < wl; ++q) rate[q] = law_.loss_rate(dc_[sl + q], dcd_[sl + q]);
      double inc = 0;
      for (int g = 0; g < kQ; ++g)
        inc += gauss_w[g] *
               std::max(0.0, lagrange(&t_[sl], rate.data(), wl, tlo + (ts - tlo) * gauss_x[g]));
      out_.energy_lost = lost_[last] + (ts - tlo) * inc;
      t_end = ts;
    }
  }
  if (!out_.ended) {
    const double te = std::min(t_max_, t_.back());
    int j = static_cast<int>(std::lower_bound(t_.begin(), t_.end(), te) - t_.begin());
    j = std::min(j, N - 1);
    int a, z;
    segment(j, a, z);
    const int w = std::min(kInterp, z - a + 1), s = a + window_start(j - a, w, z - a + 1);
    out_.energy_lost = lagrange(&t_[s], &lost_[s], w, te);
    t_end = te;
  }
  // The peak of y over the contact: the largest node, refined (golden section) on the
  // interpolant of its segment's nodes around it.
  auto peak = [&](const std::vector<double>& y) {
    int i = 0;
    for (int j = 1; j <= last && t_[j] <= t_end; ++j)
      if (y[j] > y[i]) i = j;
    double best = y[i];
    int a, z;
    segment(i, a, z);
    z = std::min(z, last);
    if (i > a && i < z) {
      const int w = std::min(kInterp, z - a + 1), s = a + window_start(i - a, w, z - a + 1);
      best = std::max(best, golden_max([&](double x) { return lagrange(&t_[s], &y[s], w, x); },
                                        t_[i - 1], t_[i + 1]));
    }
    return best;
  };
  out_.max_force = peak(F_);
  out_.max_compression = peak(dc_);
}

// No end: the state at t_max (or where the run stopped, before it).
void SineRunner::state_at_t_max() {
  const int last = static_cast<int>(t_.size()) - 1;
  const double time = std::min(t_max_, t_.back());
  int j = static_cast<int>(std::lower_bound(t_.begin(), t_.end(), time) - t_.begin());
  j = std::min(j, last);
  int lo, hi;
  segment(j, lo, hi);
  out_.end = state_at(time, lo, hi);
}

}  // namespace

SpectralRun bounded_run(const Scene& scene, const SpectralSettings& settings) {
  return SineRunner(scene, settings).run();
}

}  // namespace stringimpact::spectral

namespace stringimpact::spectral {

namespace {

using namespace detail;

// The length of the sine box at horizon H: the string, or (semi-infinite) the string up to a
// virtual end 1.1 a H beyond the impact point; and the point's distance from the box's left end.
double sine_length(const Scene& scene, double H, double* y0 = nullptr) {
  const auto& str = scene.string;
  const double x0 = scene.impactor.position, a = str.wave_speed();
  const double xl = str.left_end ? *str.left_end : x0 - 1.1 * a * H;
  const double xr = str.right_end ? *str.right_end : x0 + 1.1 * a * H;
  if (y0) *y0 = x0 - xl;
  return xr - xl;
}

double nearer_end(const Scene& scene) {
  const auto& str = scene.string;
  const double x0 = scene.impactor.position;
  double d = std::numeric_limits<double>::infinity();
  if (str.left_end) d = x0 - *str.left_end;
  if (str.right_end) d = std::min(d, *str.right_end - x0);
  return d;
}

// The coarsest --tol level: 8 modes per min(μa, a/h, distance to the nearer end); the
// horizon (semi-infinite: where the virtual end goes) a guess of the contact time, grown on
// demand; the run's length for predictions: predicted_run_length (detail.hpp).
Plan plan_sine(const Scene& scene) {
  const double mu = scene.mass_ratio_time(), beta = scene.beta(), a = scene.string.wave_speed();
  const double h = scene.string.support_frequency(), t_max = scene.run.t_max;
  const double dmin = nearer_end(scene);
  Plan p;
  p.H0 = std::max(contact_time_guess(beta, mu, t_max),
                  std::min(t_max, std::max(0.5 * mu, 2.5 * dmin / a)));
  double ell = std::min({mu * a, h > 0 ? a / h : mu * a, dmin}) / 8;
  // A compliant head: also 8 points over a times its own time (COMPLIANT HEAD, head_time).
  if (scene.contact.compliant()) ell = std::min(ell, a * head_time(scene) / 8);
  const double D = sine_length(scene, p.H0);
  p.M0 = 64;
  while (p.M0 * ell < D && p.M0 < 1e300) p.M0 *= 2;
  p.T = predicted_run_length(scene);
  return p;
}

// The cost of run_sized at N modes from horizon H over a run of length T (SineRunner::run:
// the fit of the end takes kFitWindow/2 steps more; semi-infinite: the run stops when a
// signal from the virtual end could reach the point, ~2.2 H, and is redone with the end
// moved out twice as far, the modes per length kept).
RunCost predict_sine(const Scene& scene, double N, double H, double T, bool trace) {
  const double mu = scene.mass_ratio_time(), a = scene.string.wave_speed();
  const double h = scene.string.support_frequency(), t_max = scene.run.t_max;
  const bool semi = !scene.string.left_end || !scene.string.right_end;
  T = std::min(T, t_max);
  RunCost c;
  for (int grow = 0; grow < 12; ++grow) {
    double y0 = 0;
    const double D = sine_length(scene, H, &y0);
    const double dt = sine_step(a, h, mu, N, D, y0), tail = (kFitWindow / 2 + 1) * dt;
    const double t_limit = semi ? 2.2 * H - 5 * dt : std::numeric_limits<double>::infinity();
    const bool exceeded = T + tail > t_limit;
    const double steps = exceeded ? t_limit / dt : (T + tail) / dt;
    c.work += N * 2 * point_iterations(scene) * steps;
    c.bytes = std::max(c.bytes, run_bytes(N, steps, trace));
    c.modes = N;
    c.horizon = H;
    c.steps = steps;
    c.box = D;
    if (!exceeded) break;
    const double H2 = std::min(t_max, 2 * H);
    N = std::ceil(N * sine_length(scene, H2) / D);
    H = H2;
  }
  return c;
}

}  // namespace

std::string bounded_refusal(const Scene& scene) {
  return coarsest_refusal(scene, plan_sine, predict_sine);
}

namespace detail {

// A string with a fixed end: the sine box; on a semi-infinite string the virtual end moved out
// (the modes per length kept) when a run could hear it, and the box sized to the contact.
// Levels that saw a different number of arrivals (or ended at one) are different pieces of the
// solution (RunResult::event_class).
Geometry sine_geometry(const Scene& scene) {
  const auto& str = scene.string;
  const bool semi = !str.left_end || !str.right_end;
  Geometry g;
  g.plan = plan_sine(scene);
  g.path = semi ? "sine-kink-subtracted-virtual-end" : "sine-kink-subtracted";
  g.resize = semi;
  g.events = true;
  g.predict = predict_sine;
  auto length = [scene](double horizon) { return sine_length(scene, horizon); };
  g.resized = [length](double m, double old, double need) {
    return std::max(64.0, std::ceil(m * length(need) / length(old)));
  };
  g.grown = [length](int m, double old, double now) {
    return static_cast<int>(std::ceil(m * length(now) / length(old)));
  };
  g.answer_modes = [](double m) { return std::max(8.0, m); };
  g.coarse_modes = [](double m) { return std::max(8.0, std::floor(m / 2)); };
  g.run = [](const Scene& sc, const SpectralSettings& st) { return bounded_run(sc, st); };
  g.grow_failure = "spectral: the virtual end could not be placed beyond the contact";
  return g;
}

}  // namespace detail

}  // namespace stringimpact::spectral
