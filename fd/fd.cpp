// fd/fd.cpp — the leapfrog finite-difference discretisation (fd/fd.hpp says what it solves).
#include "fd/fd.hpp"

#include "core/contact.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/contact.hpp"
#include "core/numerics/interpolation.hpp"

namespace stringimpact::fd {

namespace {

constexpr double kWorkLimit = 2e9;        // cell updates a run
constexpr double kMaxBeta = 1e4;
constexpr double kMinEndDistance = 1e-3;  // in aμ
constexpr long long kMaxNodes = 1LL << 40;
constexpr long long kNoEnd = std::numeric_limits<long long>::max() / 4;
constexpr int kDiagnosticsEvery = 16;     // steps between balance checks when nobody watches
// The compliant head's explicit coupling (fd.hpp, STABILITY), in Ω² = Δt² K_lin (1/m +
// Σw²/(ρΔx)) against the leapfrog's room 4(1 − ν²) − (hΔt)² (3 at ν = 1/2): the linear spring
// diverges from Ω² ≈ 3.4, a contact that lets go and strikes again gains energy from Ω² ≈ 2,
// so a run needs Ω² ≤ kStableShare · room; the head's spring is resolved (the contact not
// cut short by the light string node bouncing off it) from Ω ≈ 0.5, where --tol starts. A
// run whose compression passes kDivergence · δ_m (more than the energy allows) has diverged.
constexpr double kStableShare = 0.6;
constexpr double kStartOmega = 0.5;
constexpr double kDivergence = 2;

double length_scale(const Scene& s) {
  // μ, or a massless moving force's time unit (1/h; 1 without a support).
  const double a = s.string.wave_speed(), mu = s.time_unit(),
               h = s.string.support_frequency();
  return h > 0 ? std::min(a * mu, a / h) : a * mu;
}

// A compliant head: the largest compression the energy allows, K δ_m^(p+1)/(p+1) = ½ m v1²
// (the head against a wall), in logarithms (v1 may be 1e100 a).
double compression_bound(const Scene& s) {
  return head_stop_compression(s);
}

// The head's spring as the explicit step sees it, dF/dδ = p K δ^(p−1) (1 + α δ'), bounded with
// δ ≤ δ_m and δ' ≤ v1 (the compression grows at most as fast as the head arrives).
double head_stiffness_bound(const Scene& s) {
  const ContactParams& c = s.contact;
  const double v1 = s.impactor.normal_speed;
  return std::exp(std::log(c.exponent * c.stiffness) +
                  (c.exponent - 1) * std::log(compression_bound(s)) + std::log1p(c.damping * v1));
}

// The sufficient bound of the leapfrog on the string with the head (STABILITY): the largest
// Δt² λ of the string alone is 4ν² + (hΔt)², the head's spring adds Δt² K_lin (1/m + Σw²/(ρΔx)),
// and the sum must stay below 4.
double coupling_room(double nu, double h_dt) { return 4 * (1 - nu * nu) - h_dt * h_dt; }

// (hΔt)² ≤ (ν/16)² at every resolution fd runs (Δx ≤ a/(h n), n ≥ 16).
double stable_omega2(double cfl) { return kStableShare * coupling_room(cfl, cfl / 16); }

// The least n whose grid (Δx ≤ L/n, Δt = νΔx/a, Σw² ≤ 1) has Ω² ≤ omega2: the root of
// (ν² K_lin/a²)(Δx²/m + Δx/ρ) = omega2, as a quotient that does not cancel.
double resolution_for_omega2(const Scene& s, double cfl, double omega2) {
  if (!s.contact.compliant()) return 0;
  const double a = s.string.wave_speed(), rho = s.string.density, m = s.impactor.mass;
  const double L = length_scale(s);
  const double c = omega2 * a * a / (cfl * cfl * head_stiffness_bound(s));
  const double dx = 2 * c / (1 / rho + std::sqrt(1 / (rho * rho) + 4 * c / m));
  return std::ceil(L / dx);
}
double stable_resolution_for(const Scene& s, double cfl) {
  return resolution_for_omega2(s, cfl, stable_omega2(cfl));
}
double start_resolution_for(const Scene& s, double cfl) {
  return resolution_for_omega2(s, cfl, kStartOmega * kStartOmega);
}

// Distances from the impact to the ends (none: infinite that side).
struct Ends {
  std::optional<double> left, right;
  explicit Ends(const Scene& s) {
    const double x0 = s.impactor.position;
    if (s.string.left_end) left = x0 - *s.string.left_end;
    if (s.string.right_end) right = *s.string.right_end - x0;
  }
  double nearer() const {
    return std::min(left.value_or(std::numeric_limits<double>::infinity()),
                    right.value_or(std::numeric_limits<double>::infinity()));
  }
};

// The guided load's speed limits (supports(); measured in fd_moving_test and fd.hpp, MOVING
// LOADS): held, and lifting off.
constexpr double kMaxGuidedSpeed = 0.9;
constexpr double kMaxGuidedLiftSpeed = 0.85;

// A guided load's distance to the end ahead of it at t_max (∞: none, or not a moving load).
double guided_end_distance(const Scene& s) {
  const ImpactorParams& ip = s.impactor;
  if (!s.moving_load() || ip.tangential_speed == 0) return std::numeric_limits<double>::infinity();
  const double travel = std::abs(ip.tangential_speed) * s.run.t_max;
  if (ip.tangential_speed > 0 && s.string.right_end) return *s.string.right_end - ip.position - travel;
  if (ip.tangential_speed < 0 && s.string.left_end) return ip.position - *s.string.left_end - travel;
  return std::numeric_limits<double>::infinity();
}

// The uniform grid at resolution n: node i at X = x_off + i dx (X measured from the impact),
// the ends (u = 0) on nodes `left` < 0 < `right`.
struct Grid {
  double dx = 0, dt = 0, x_off = 0;
  long long left = -kNoEnd, right = kNoEnd;
};

// With two ends the grid is fitted to both; it also carries the impact on a node when the
// ends divide the span in a simple ratio (the symmetric string of seed 001 among them), so
// that a central impact keeps its point on a node.
Grid make_grid(const Scene& scene, double n, double cfl) {
  const Ends ends(scene);
  const double dx0 = length_scale(scene) / n;
  const auto cells = [](double d, double dx) {  // cells of at most dx over d
    const double c = std::ceil(d / dx);
    if (!(c < static_cast<double>(kMaxNodes)))
      throw SolverError("fd: the span needs more than 1e12 cells at this resolution");
    return c;
  };
  Grid g;
  g.dx = dx0;
  if (ends.left && ends.right) {
    const double D = *ends.left + *ends.right, r = *ends.left / D;
    double N = cells(D, dx0);
    long long jl = -1;
    for (int q = 1; q <= 64 && jl < 0; ++q) {
      const double p = std::round(r * q);
      if (std::abs(r * q - p) <= 1e-12 * q) {
        N = std::ceil(N / q) * q;
        jl = static_cast<long long>(N / q * p);
      }
    }
    g.dx = D / N;
    if (jl < 0) jl = std::llround(*ends.left / g.dx);
    g.x_off = jl * g.dx - *ends.left;
    g.left = -jl;
    g.right = static_cast<long long>(N) - jl;
  } else if (ends.left || ends.right) {  // one end: the grid divides the distance to it
    const double d = ends.right ? *ends.right : *ends.left;
    const double J = std::max(1.0, cells(d, dx0));
    g.dx = d / J;
    if (ends.right) g.right = static_cast<long long>(J);
    else g.left = -static_cast<long long>(J);
  }
  g.dt = cfl * g.dx / scene.string.wave_speed();
  return g;
}

// Σ_{k=0}^{S} min(c + ν k, J): the cells one side of the impact over S steps.
double side_cells(double c, double nu, double S, double J) {
  if (J <= c) return (S + 1) * J;
  if (c + nu * S <= J) return (S + 1) * c + nu * S * (S + 1) / 2;
  const double kc = (J - c) / nu;
  return (kc + 1) * c + nu * kc * (kc + 1) / 2 + (S - kc) * J;
}

// Three time levels of u on a window of nodes that grows as the waves spread; nodes never
// written are zero.
class Field {
 public:
  // Nodes lo − 1 … hi + 1 exist afterwards.
  void cover(long long lo, long long hi) {
    const long long size = static_cast<long long>(cur_.size());
    if (size > 0 && lo - 1 >= base_ && hi + 1 < base_ + size) return;
    const long long grow = std::max<long long>(64, size / 2);
    const long long new_lo = std::min(lo - 1, size ? base_ : lo - 1) - grow;
    const long long new_hi = std::max(hi + 1, size ? base_ + size - 1 : hi + 1) + grow;
    const long long new_size = new_hi - new_lo + 1;
    if (new_size > kMaxNodes) throw SolverError("fd: the grid outgrew 1e12 nodes");
    for (auto* v : {&old_, &cur_, &next_}) {
      std::vector<double> w(static_cast<std::size_t>(new_size), 0.0);
      if (size) std::copy(v->begin(), v->end(), w.begin() + (base_ - new_lo));
      v->swap(w);
    }
    base_ = new_lo;
  }
  double* old_at(long long i) { return &old_[static_cast<std::size_t>(i - base_)]; }
  double* cur_at(long long i) { return &cur_[static_cast<std::size_t>(i - base_)]; }
  double* next_at(long long i) { return &next_[static_cast<std::size_t>(i - base_)]; }
  double cur(long long i) const { return in(i) ? cur_[static_cast<std::size_t>(i - base_)] : 0.0; }
  double old(long long i) const { return in(i) ? old_[static_cast<std::size_t>(i - base_)] : 0.0; }
  double next(long long i) const {
    return in(i) ? next_[static_cast<std::size_t>(i - base_)] : 0.0;
  }
  // next = 2 cur − old + ν² δ² cur − (hΔt)² cur on [lo, hi].
  void leapfrog(long long lo, long long hi, double nu2, double h2dt2) {
    const double* c = cur_at(lo);
    const double* o = old_at(lo);
    double* nx = next_at(lo);
    const double diag = 2 - 2 * nu2 - h2dt2;
    const long long count = hi - lo + 1;
    for (long long k = 0; k < count; ++k) nx[k] = diag * c[k] + nu2 * (c[k - 1] + c[k + 1]) - o[k];
  }
  void rotate() {
    old_.swap(cur_);
    cur_.swap(next_);
  }

 private:
  bool in(long long i) const { return i >= base_ && i < base_ + static_cast<long long>(cur_.size()); }
  long long base_ = 0;
  std::vector<double> old_, cur_, next_;
};

// The point's place on the grid: node j at or left of it, θ ∈ [0, 1) its offset in the cell.
struct Place {
  long long j = 0;
  double theta = 0;
};
Place place(const Grid& g, double X) {
  const double s = (X - g.x_off) / g.dx;
  const double j = std::floor(s);
  return {static_cast<long long>(j), s - j};
}

// One node of the point's history; a compliant head adds its compression δ, δ' (centred), the
// power its damping takes, the energy it has taken since t = 0 and its spring's energy.
struct Node {
  double t = 0, u0 = 0, v = 0, X = 0, w = 0, force = 0;
  double delta = 0, ddelta = 0, power = 0, lost = 0, head_energy = 0;
  double grip = 1;  // 1 + α δ' of the contact's smooth solution, continued where it is ≤ 0
  double kink_energy = 0;  // the string's energy in the kink between two nodes, θ(1 − θ)Δx F²/(2T)
};

// The cubic through four nodes' y: its zero in [lo, hi], where y(lo) > 0 ≥ y(hi) at the nodes.
double cubic_zero(const double* ts, const double* y, double lo, double hi) {
  for (int it = 0; it < 200 && hi - lo > 1e-16 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (lagrange(ts, y, 4, mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The run: one object, one method per concern.
class Runner {
 public:
  Runner(const FdDiscretisation& d, const Scene& scene, int n, RunObserver& obs)
      : d_(d), scene_(scene), obs_(obs), g_(make_grid(scene, n, d.cfl)) {
    rho_ = scene.string.density;
    T_ = scene.string.tension;
    a_ = scene.string.wave_speed();
    k_ = scene.string.support_stiffness;
    m_ = scene.impactor.mass;
    mu_ = scene.time_unit();  // μ; a massless force's 1/h (or 1)
    v1_ = scene.impactor.normal_speed;
    v2_ = scene.impactor.tangential_speed;
    x0_ = scene.impactor.position;
    t_max_ = scene.run.t_max;
    nu2_ = (a_ * g_.dt / g_.dx) * (a_ * g_.dt / g_.dx);
    h2dt2_ = (k_ / rho_) * g_.dt * g_.dt;
    coupling_ = m_ / (rho_ * g_.dx);
    const Ends ends(scene);
    if (ends.left) d_left_ = *ends.left;
    if (ends.right) d_right_ = *ends.right;
    look_for_end_ = !(k_ == 0 && scene.string.infinite());
    moving_ = scene.moving_load();
    prescribed_ = scene.impactor.prescribed();
    massless_ = scene.impactor.massless();
    P_ = scene.impactor.force;
    // A held contact, or a massless force (F = P > 0 throughout), lasts to t_max.
    if (scene.contact.hold || massless_) look_for_end_ = false;
    for (double ts : obs.field_times())
      if (ts <= t_max_) last_field_time_ = std::max(last_field_time_, ts);
    work_cap_ = 2 * kWorkLimit;
    if (g_.left > -3 || g_.right < 3)
      throw SolverError("fd: at resolution " + std::to_string(n) +
                        " a fixed end is within 3 cells of the impact; resolution " +
                        std::to_string(start_resolution_for(scene)) + " or more is needed");
    compliant_ = scene.contact.compliant();
    if (compliant_) {
      K_ = scene.contact.stiffness;
      p_ = scene.contact.exponent;
      alpha_ = scene.contact.damping;
      delta_m_ = compression_bound(scene);
      // h = 0 on the infinite string ends the contact here (the head is thrown back), except
      // for the overdamped linear spring.
      look_for_end_ = !scene.contact_never_ends();
      const double n_s = stable_resolution_for(scene, d.cfl);
      if (d.hold_coupling_limit && n < n_s)
        throw SolverError("fd: resolution " + std::to_string(n) +
                          " is below the explicit coupling's stability limit for this head, " +
                          detail::sci(n_s) + " (" + coupling_limit_text(scene, d.cfl) +
                          "); --tol starts above it, where the head's spring is resolved");
    }
  }

  // The limit in words, for the refusals.
  static std::string coupling_limit_text(const Scene& scene, double cfl) {
    return "the head's spring on the string node under it, dt^2 K_lin (1/m + 1/(rho dx)) <= " +
           detail::sci(stable_omega2(cfl)) +
           ", K_lin = p K delta_m^(p-1) (1 + alpha v1) = " +
           detail::sci(head_stiffness_bound(scene)) +
           " at the largest compression the energy allows, delta_m = " +
           detail::sci(compression_bound(scene)) + "; fd/fd.hpp STABILITY";
  }

  RunResult run() {
    start();
    for (long long n = 0;; ++n) {
      step(n);
      if (finished_) break;
    }
    RunResult r;
    r.ended = ended_;
    r.end = end_;
    r.end.l = x0_ + end_.l;
    require_finite(r.end, "fd");
    r.work = work_;
    r.steps = static_cast<double>(steps_);
    r.event_class = event_class(end_.t);
    r.diagnostics = diag_;
    if (compliant_ && obs_.wants_trace()) {
      PointState end_abs = end_;
      end_abs.l = x0_ + end_.l;
      finish_trace(trace_, scene_, end_abs, ended_);
      obs_.points(std::move(trace_));
    }
    return r;
  }

  const HeadSummary& head() const { return head_; }
  const MovingExtremes& moving() const { return moving_sum_; }

  static int start_resolution_for(const Scene& scene) {
    const double d = std::min(Ends(scene).nearer(), guided_end_distance(scene));
    double n = 16;
    if (std::isfinite(d)) n = std::max(n, std::ceil(8 * length_scale(scene) / d));
    return static_cast<int>(std::min(n, 1.0 * (1 << 30)));
  }

 private:
  // t = 0: the string at rest, the point at the impact moving at (v2, −v1). The leapfrog's
  // level −1 of the point is its Taylor expansion backwards with the accelerations at 0+
  // (physics.md: m u0''(0+) = 2ρa v1; ⟨u_x⟩(0+) = v1 v2/(a² − v2²)). The jump of the string's
  // velocity under the point at t = 0 makes the grid ring (the force at the first steps of
  // central impact at n = 64: 1.99, 0.99, 1.73, 2.09 where it is 2.00 → 1.99); the ringing
  // decays slowly and is what holds fd to first order (measured, fd_test). Starting from the
  // exact early field instead was tried and measured worse.
  void start() {
    u0_ = 0;
    // m u0''(0+) = 2ρa v1 − P (a massless force: u0 is the string's, 0 at both levels).
    u0_old_ = massless_ ? 0.0 : v1_ * g_.dt + 0.5 * g_.dt * g_.dt * (v1_ / mu_ - P_ / m_);
    if (compliant_) {
      // The force grows from zero, F ≈ K (v1 t)^p (1 + α v1): the head's Taylor step back,
      // u0(−Δt) = v1 Δt − K v1^p (1 + α v1) Δt^(p+2)/(m (p+1)(p+2)), makes u0^1 right to that
      // order; the string is at rest at both levels (no force before t = 0).
      const double dt = g_.dt;
      const double rel =
          std::exp(std::log(K_) + (p_ - 1) * std::log(v1_) + std::log1p(alpha_ * v1_) +
                   (p_ + 1) * std::log(dt) - std::log(m_ * (p_ + 1) * (p_ + 2)));
      u0_old_ = v1_ * dt * (1 - rel);
    }
    X_ = 0;
    const double l_acc =
        prescribed_ ? 0.0 : -(v1_ / mu_) * v1_ * v2_ / (a_ * a_ - v2_ * v2_);
    X_old_ = -v2_ * g_.dt + 0.5 * g_.dt * g_.dt * l_acc;
    lo_ = hi_ = 0;
    field_.cover(-1, 1);
  }

  void step(long long n) {
    const double t = n * g_.dt;
    grow_window(n);
    field_.leapfrog(lo_, hi_, nu2_, h2dt2_);
    work_ += hi_ - lo_ + 1;
    ++steps_;
    if (static_cast<double>(work_) > work_cap_)
      throw SolverError("fd: the run passed " + detail::sci(work_cap_) +
                        " cell updates at t = " + detail::sci(t / mu_) +
                        " mu: the contact lasts longer than the work model predicted; lower "
                        "--resolution or --tol");
    double A = 0, X_new = 2 * X_ - X_old_, u0_new = 2 * u0_ - u0_old_;
    Node node;
    if (compliant_) {
      // The law acts whenever δ > 0, also after the first contact (the snapshots stay right
      // when the string strikes the head again; the summary is the first contact's).
      couple_head(node, u0_new, t);
      node.t = t;
      node.u0 = u0_;
      node.v = (u0_new - u0_old_) / (2 * g_.dt);
      node.X = X_;
      node.w = (X_new - X_old_) / (2 * g_.dt);
      lost_ += 0.5 * g_.dt * (power_prev_ + node.power);
      power_prev_ = node.power;
      node.lost = lost_;
    } else {
      if (in_contact_) {
        if (prescribed_) guide_point(A, X_new, u0_new, t);
        else couple_point(A, X_new, u0_new);
      }
      node = Node{t, u0_, (u0_new - u0_old_) / (2 * g_.dt), X_, (X_new - X_old_) / (2 * g_.dt),
                  m_ * A + (in_contact_ ? P_ : 0.0)};
      if (moving_ && !closed_ && node.t <= t_max_) {
        MovingExtremes& e = moving_sum_;
        if (n == 0) e.max_force = e.min_force = node.force;
        e.max_force = std::max(e.max_force, node.force);
        e.min_force = std::min(e.min_force, node.force);
        if (std::abs(node.u0) > std::abs(e.max_deflection)) e.max_deflection = node.u0;
      }
    }
    if (!(std::abs(node.w) < a_))
      throw SolverError("fd: the point's tangential speed reached the wave speed at t = " +
                        detail::sci(t / mu_) + " mu; the explicit step cannot follow it");
    const bool watched = obs_.active() && !closed_;
    double string_energy = 0;
    if (watched || n % kDiagnosticsEvery == 0) string_energy = balance(node);
    if (watched && !compliant_) {
      PointState s{node.t, node.u0, node.v, x0_ + node.X, node.w};
      obs_.point(node.t, s, node.force, string_energy);
    }
    if (compliant_ && !closed_) {
      if (watched && obs_.wants_trace()) {
        trace_.push(node.t, node.u0, node.v, x0_ + node.X, node.w, node.force,
                    string_energy + node.kink_energy,
                    0.5 * m_ * (node.v * node.v + node.w * node.w));
        trace_.compression.push_back(node.delta);
      }
      if (node.t <= t_max_) track_peaks(n, node);
    }
    take_snapshots(t);
    if (!closed_) close_contact(n, node);
    else if (!in_contact_) watch_gap(node);
    if (closed_ && fields_done(t)) finished_ = true;
    field_.rotate();
    u0_old_ = u0_;
    u0_ = u0_new;
    X_old_ = X_;
    X_ = X_new;
  }

  // The window of nodes updated at step n: the light cone at t_{n+1} plus the margin, inside
  // the ends.
  void grow_window(long long n) {
    const double reach = std::ceil(a_ * (n + 1) * g_.dt / g_.dx) + d_.margin_cells +
                         d_.margin_growth * std::cbrt(static_cast<double>(n)) + 1;
    const long long K = static_cast<long long>(std::min(reach, static_cast<double>(kNoEnd)));
    lo_ = std::max(g_.left + 1, -K);
    hi_ = std::min(g_.right - 1, K);
    field_.cover(lo_, hi_);
  }

  // A guided load (impactor.path = "prescribed"): l^{n+1} = v2 t_{n+1} is given, and the force
  // on the string is F = m A + P (A = u0''^n; a massless force: F = P). Continuity at n + 1,
  // w(l^{n+1})·u^{n+1} less the kink the hat interpolant misses, θ(1 − θ)Δx F/(ρ(a² − v2²)),
  // equal to u0^{n+1} = u0_free + Δt² A, is linear in A: one quotient. A massless force's u0
  // is that string value itself.
  void guide_point(double& A, double& X_new, double& u0_new, double t) {
    const Place p = place(g_, X_);
    X_new = v2_ * (t + g_.dt);
    const Place q = place(g_, X_new);
    if (std::min(p.j, q.j) - 2 < g_.left || std::max(p.j, q.j) + 3 > g_.right)
      throw SolverError("fd: the guided load came within 3 cells of a fixed end at t = " +
                        detail::sci(t) + " (it reaches the end at the end of the span: the "
                        "mass arriving there is singular, and fd stops short of it)");
    const double dt2 = g_.dt * g_.dt;
    const double S = (1 - q.theta) * field_.next(q.j) + q.theta * field_.next(q.j + 1);
    const double C = overlap(p, q);
    const double kappa = q.theta * (1 - q.theta) * g_.dx / (rho_ * (a_ * a_ - v2_ * v2_));
    const double dP = dt2 * C * P_ / (rho_ * g_.dx) + kappa * P_;  // the weight's share
    const double u0_free = 2 * u0_ - u0_old_;
    if (massless_) {
      A = 0;
      u0_new = S - dP;
    } else {
      A = (S - dP - u0_free) / (dt2 * (1 + coupling_ * C) + kappa * m_);
      u0_new = u0_free + dt2 * A;
    }
    const double push = dt2 * (coupling_ * A + P_ / (rho_ * g_.dx));
    *field_.next_at(p.j) -= push * (1 - p.theta);
    if (p.theta != 0) *field_.next_at(p.j + 1) -= push * p.theta;
    A_prev_ = A;
  }

  // The point's acceleration A = u0''^n: the one value that makes the interpolated string
  // equal u0 at n + 1, solved together with l^{n+1} (which moves the weights) to rounding.
  //
  // ⟨u_x⟩ for l'' = −u0''⟨u_x⟩ is not differenced across the kink: the hat-spread point
  // leaves grid-scale waves within a few cells of it, and one-sided slopes from the nodes
  // next to it are wrong by O(1) (measured: l' off by 1e-2 at every resolution). Instead
  // the incoming Riemann invariants q = u_t + a u_x ahead and r = u_t − a u_x behind, taken
  // slope_cells away where the field is smooth, give with continuity (u_t + l' u_x = u0' on
  // each side) u_x+ = (q − u0')/(a − l') and u_x− = (u0' − r)/(a + l'): exact for h = 0 on
  // an infinite string, first order in the distance otherwise.
  void couple_point(double& A, double& X_new, double& u0_new) {
    const Place p = place(g_, X_);
    if (p.j - 2 < g_.left || p.j + 3 > g_.right)
      throw SolverError("fd: the point came within 3 cells of a fixed end");
    const long long room = std::min(p.j - g_.left, g_.right - p.j - 1) - 2;
    const long long D = std::max<long long>(1, std::min<long long>(d_.slope_cells, room));
    const auto invariant = [&](long long i, double sign) {
      const double ut = (field_.next(i) - field_.old(i)) / (2 * g_.dt);
      const double ux = (field_.cur(i + 1) - field_.cur(i - 1)) / (2 * g_.dx);
      return ut + sign * a_ * ux;
    };
    // Symmetric about the point when it sits on a node (θ = 0): l stays 0 in central impact.
    const long long right = p.theta == 0 ? p.j + D : p.j + 1 + D;
    const double q_in = invariant(right, +1), r_in = invariant(p.j - D, -1);
    const double u0_free = 2 * u0_ - u0_old_, X_free = 2 * X_ - X_old_;
    const double dt2 = g_.dt * g_.dt;
    A = A_prev_;
    double mean_slope = 0;
    for (int it = 0; it < 50; ++it) {
      const double v = (u0_free + dt2 * A - u0_old_) / (2 * g_.dt);
      double w = (X_new - X_old_) / (2 * g_.dt);
      mean_slope = 0.5 * ((q_in - v) / (a_ - w) + (v - r_in) / (a_ + w));
      X_new = X_free - dt2 * A * mean_slope;
      const Place q = place(g_, X_new);
      const double S = (1 - q.theta) * field_.next(q.j) + q.theta * field_.next(q.j + 1);
      const double C = overlap(p, q);
      // The hat interpolant of a string with a kink at l lies θ(1 − θ)Δx [u_x] above it;
      // [u_x] = m u0''/(ρ(a² − l'²)) by the jump condition.
      w = (X_new - X_old_) / (2 * g_.dt);
      const double kink = q.theta * (1 - q.theta) * g_.dx * m_ / (rho_ * (a_ * a_ - w * w));
      const double A_new = (S - u0_free) / (dt2 * (1 + coupling_ * C) + kink);
      const bool done = std::abs(A_new - A) <= 4e-16 * std::abs(A_new);
      A = A_new;
      if (done) break;
    }
    X_new = X_free - dt2 * A * mean_slope;
    u0_new = u0_free + dt2 * A;
    const double push = dt2 * coupling_ * A;
    *field_.next_at(p.j) -= push * (1 - p.theta);
    if (p.theta != 0) *field_.next_at(p.j + 1) -= push * p.theta;
    A_prev_ = A;
  }

  // A compliant head (central: the point stays at l = 0, on its node or between two): the
  // compression δ^n = w·u^n − u0^n from the hat weights, the force
  //   F^n = K (δ^n)₊^p (1 + α δ'^n)₊,  δ'^n = (δ^{n+1} − δ^{n−1})/(2Δt),
  // explicit in the spring and centred in the damping: δ^{n+1} = δ_free − Δt² F^n (1/m +
  // Σw²/(ρΔx)) is linear in F^n, so F^n is one quotient; then the string takes −Δt² F^n
  // w/(ρΔx) and the head +Δt² F^n/m. Between two nodes (θ ≠ 0: ends in no simple ratio) the
  // hat interpolant lies θ(1 − θ)Δx F/T above the string's kink under the force (as in
  // couple_point), so δ^n = w·u^n − θ(1 − θ)Δx F^n/T − u0^n: F^n is then the root of one
  // increasing function (root_of_law). The node gets δ, δ', the grip 1 + α δ', the damping's
  // power and the spring's energy.
  void couple_head(Node& node, double& u0_new, double t) {
    const Place p = place(g_, X_);
    if (p.j - 2 < g_.left || p.j + 3 > g_.right)
      throw SolverError("fd: the point came within 3 cells of a fixed end");
    const double w0 = 1 - p.theta, w1 = p.theta;
    const auto under = [&](double u_j, double u_j1) {
      return w1 != 0 ? w0 * u_j + w1 * u_j1 : u_j;
    };
    const double kink = w1 != 0 ? w0 * w1 * g_.dx / (rho_ * a_ * a_) : 0.0;
    const double chord = under(field_.cur(p.j), field_.cur(p.j + 1)) - u0_;
    double delta_old = under(field_.old(p.j), field_.old(p.j + 1)) - u0_old_;
    if (kink != 0) delta_old -= kink * force_prev_;
    const double u0_free = 2 * u0_ - u0_old_;
    const double delta_free = under(field_.next(p.j), field_.next(p.j + 1)) - u0_free;
    const double dt = g_.dt, dt2 = dt * dt;
    const double M = 1 / m_ + (w0 * w0 + w1 * w1) / (rho_ * g_.dx);
    if (!(chord <= kDivergence * delta_m_)) {
      throw SolverError(
          "fd: the explicit head-string coupling diverged at t = " + detail::sci(t / mu_) +
          " mu: the compression " + detail::sci(chord) + " passed " + detail::sci(kDivergence) +
          " times the largest the energy allows (" + detail::sci(delta_m_) +
          "); here dt^2 K_lin (1/m + w^2/(rho dx)) = " +
          detail::sci(dt2 * head_stiffness_bound(scene_) * M) + " where fd needs <= " +
          detail::sci(stable_omega2(a_ * dt / g_.dx)) +
          " (fd/fd.hpp STABILITY): raise the resolution");
    }
    double F = 0;
    if (kink != 0) F = root_of_law(chord, kink, delta_free, delta_old, M);
    const double delta = kink != 0 ? chord - kink * F : chord;
    double spring = 0, grip = 1;
    if (delta > 0) {
      spring = K_ * std::pow(delta, p_);
      if (alpha_ == 0) {
        if (kink == 0) F = spring;
      } else {
        // F = spring · grip, grip = 1 + α δ' = (1 + α δ'_free)/(1 + ½ spring α Δt M): the
        // quotient continues smoothly below zero, where the clamped force is zero (δ' is then
        // δ'_free), so the cubic through it finds the release to the scheme's order.
        if (kink == 0) {
          grip = (1 + alpha_ * (delta_free - delta_old) / (2 * dt)) /
                 (1 + 0.5 * spring * alpha_ * dt * M);
          F = grip > 0 ? spring * grip : 0.0;
        } else if (F > 0) {
          grip = F / spring;
        } else {  // the same continuation with the kink's terms (root_of_law), δ held
          grip = (1 + alpha_ * (delta_free + kink * force_prev_ - delta_old) / (2 * dt)) /
                 (1 + spring * alpha_ * (dt * dt * M + 2 * kink) / (2 * dt));
        }
      }
    }
    const double push = dt2 * F / (rho_ * g_.dx);
    *field_.next_at(p.j) -= push * w0;
    if (w1 != 0) *field_.next_at(p.j + 1) -= push * w1;
    u0_new = u0_free + dt2 * F / m_;
    double delta_new = under(field_.next(p.j), field_.next(p.j + 1)) - u0_new;
    if (kink != 0) delta_new -= kink * (2 * F - force_prev_);  // F^{n+1} ≈ 2F^n − F^{n−1}
    force_prev_ = F;
    node.force = F;
    node.delta = delta;
    node.ddelta = (delta_new - delta_old) / (2 * dt);
    // The power the head takes from the motion, (F − K δ^p) δ': α K δ^p δ'² while it presses,
    // and −K δ^p δ' where the damping has let go with δ > 0 (the layer relaxes doing no work).
    node.power = delta > 0 ? (F - spring) * node.ddelta : 0.0;
    node.head_energy = delta > 0 ? spring * delta / (p_ + 1) : 0.0;
    node.grip = delta > 0 ? grip : 1 + alpha_ * node.ddelta;
    // The grid's chord misses the kink's energy: ∫F d(chord) = ∫F dδ + κF²/2.
    node.kink_energy = 0.5 * kink * F * F;
  }

  // The force between two nodes: F = K δ₊^p (1 + α δ')₊ with δ = chord − κF and δ^{n+1} =
  // δ_free − Δt² M F − κ(2F − F^{n−1}) (the kink at n + 1 extrapolated: δ' keeps its order),
  // whose right side falls as F grows; the root of F − law(F) in [0, law(0)] by regula falsi
  // (Illinois), to rounding.
  double root_of_law(double chord, double kink, double delta_free, double delta_old,
                     double M) const {
    const double dt = g_.dt;
    const auto law = [&](double F) {
      const double d = chord - kink * F;
      if (d <= 0) return 0.0;
      const double spring = K_ * std::pow(d, p_);
      if (alpha_ == 0) return spring;
      const double delta_next = delta_free - (dt * dt * M + 2 * kink) * F + kink * force_prev_;
      const double grip = 1 + alpha_ * (delta_next - delta_old) / (2 * dt);
      return grip > 0 ? spring * grip : 0.0;
    };
    const double hi0 = law(0);
    if (!(hi0 > 0)) return 0.0;
    double lo = 0, hi = hi0, g_lo = -hi0, g_hi = hi - law(hi);
    if (g_hi <= 0) return hi;
    int side = 0;
    for (int it = 0; it < 200 && hi - lo > 4e-16 * hi; ++it) {
      const double F = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
      const double g = F - law(F);
      if (g == 0) return F;
      if (g < 0) {
        lo = F;
        g_lo = g;
        if (side == -1) g_hi *= 0.5;
        side = -1;
      } else {
        hi = F;
        g_hi = g;
        if (side == 1) g_lo *= 0.5;
        side = 1;
      }
    }
    return 0.5 * (lo + hi);
  }

  // The largest force and compression of the first contact: the nodes', and the vertex of the
  // parabola through a node that is a local maximum and its two neighbours (second order).
  void track_peaks(long long n, const Node& node) {
    const auto peak = [&](double Node::*f, double& best) {
      best = std::max(best, node.*f);
      if (n < 2) return;
      const double y0 = hist_[static_cast<std::size_t>((n - 2) % kHist)].*f,
                   y1 = hist_[static_cast<std::size_t>((n - 1) % kHist)].*f, y2 = node.*f;
      const double curv = 2 * y1 - y0 - y2;
      if (y1 >= y0 && y1 >= y2 && curv > 0)
        best = std::max(best, y1 + (y2 - y0) * (y2 - y0) / (8 * curv));
    };
    peak(&Node::force, head_.max_force);
    peak(&Node::delta, head_.max_compression);
  }

  // Σ_i w_i(q) w_i(p) for the hat weights at two places less than a cell apart.
  static double overlap(const Place& p, const Place& q) {
    const auto w = [](const Place& s, long long i) {
      return i == s.j ? 1 - s.theta : i == s.j + 1 ? s.theta : 0.0;
    };
    double c = 0;
    for (long long i = std::min(p.j, q.j); i <= std::max(p.j, q.j) + 1; ++i) c += w(p, i) * w(q, i);
    return c;
  }

  // Energy and wave momentum at step n (levels n − 1, n, n + 1): returns the string's energy
  // and keeps the largest drifts.
  double balance(const Node& node) {
    const double dt2 = 2 * g_.dt, dx = g_.dx;
    double kin = 0, pot = 0, mom = 0;
    for (long long i = lo_ - 1; i <= hi_ + 1; ++i) {
      const double ut = (field_.next(i) - field_.old(i)) / dt2;
      const double u = field_.cur(i);
      kin += ut * ut;
      pot += k_ * u * u;
      if (i < hi_ + 1) {
        const double ux = (field_.cur(i + 1) - u) / dx;
        pot += T_ * ux * ux;
      }
      mom += ut * (field_.cur(i + 1) - field_.cur(i - 1)) / (2 * dx);
    }
    const double es = 0.5 * dx * (rho_ * kin + pot);
    // A moving load: P and the guide do work the balance does not count (not checked).
    if (moving_) return es;
    const double point = 0.5 * m_ * (node.v * node.v + node.w * node.w);
    const double e0 = 0.5 * m_ * (v1_ * v1_ + v2_ * v2_);
    if (compliant_)  // the head's spring holds energy, and its damping has taken some
      diag_.energy_drift = std::max(
          diag_.energy_drift,
          std::abs(es + node.kink_energy + point + node.head_energy + node.lost - e0) / e0);
    else
      diag_.energy_drift = std::max(diag_.energy_drift, std::abs(es + point - e0) / e0);
    // P* = m l' − ρ∫u_t u_x: conserved until a front reaches an end.
    if (a_ * node.t < std::min(d_left_, d_right_)) {
      const double P = m_ * node.w - rho_ * dx * mom;
      diag_.wave_momentum_drift =
          std::max(diag_.wave_momentum_drift,
                   std::abs(P - m_ * v2_) / (m_ * std::sqrt(v1_ * v1_ + v2_ * v2_)));
    }
    return es;
  }

  // The field at the wanted times in (t_{n−1}, t_{n+1}]: quadratic in time through the three
  // levels, linear between nodes; across the light cone, cut at the ends.
  void take_snapshots(double t) {
    const auto& times = obs_.field_times();
    while (next_field_ < times.size() && times[next_field_] <= t + g_.dt) {
      const double ts = times[next_field_];
      const std::size_t k = next_field_++;
      if (ts > t_max_) continue;
      const double tau = (ts - t) / g_.dt;
      const double lm = 0.5 * tau * (tau - 1), l0 = (1 - tau) * (1 + tau), lp = 0.5 * tau * (tau + 1);
      const auto u_at = [&](long long i) {
        return lm * field_.old(i) + l0 * field_.cur(i) + lp * field_.next(i);
      };
      const double xa = std::max(-a_ * ts, -d_left_), xb = std::min(a_ * ts, d_right_);
      const int P = std::max(2, obs_.field_points());
      Snapshot snap;
      snap.t = ts;
      snap.x.resize(P);
      snap.u.resize(P);
      for (int q = 0; q < P; ++q) {
        const double X = xa + (xb - xa) * q / (P - 1);
        const Place s = place(g_, X);
        snap.x[q] = X + x0_;
        snap.u[q] = (1 - s.theta) * u_at(s.j) + (s.theta != 0 ? s.theta * u_at(s.j + 1) : 0.0);
      }
      obs_.field(k, std::move(snap));
    }
  }
  bool fields_done(double t) const {
    return next_field_ >= obs_.field_times().size() || t + g_.dt >= last_field_time_ ||
           last_field_time_ < 0;
  }

  // A compliant head lets go where F = K δ₊^p (1 + α δ')₊ returns to zero: where δ or
  // 1 + α δ' crosses zero (both smooth there; the force, clamped, is not).
  bool head_released(const Node& node) const {
    return node.delta <= 0 || (alpha_ > 0 && node.grip <= 0);
  }

  // The end of the contact: the first zero of the force (the cubic through the four nodes
  // around its sign change), or t_max; the state there by cubics through the same nodes.
  void close_contact(long long n, const Node& node) {
    hist_[static_cast<std::size_t>(n % kHist)] = node;
    const double dt = g_.dt;
    const bool released = compliant_ ? head_released(node) : node.force <= 0;
    if (end_node_ < 0 && look_for_end_ && n >= 1 && released && (n - 1) * dt <= t_max_)
      end_node_ = n;
    long long first;
    if (end_node_ >= 0) {
      // A compliant head's nodes up to the end node are still the contact's smooth solution
      // (the clamped force first acts on the step after it): the window ends there.
      first = std::max<long long>(0, end_node_ - (compliant_ ? 3 : 2));
    } else {
      if (node.t < t_max_) return;
      first = std::max<long long>(0, static_cast<long long>(std::floor(t_max_ / dt)) - 1);
    }
    if (n < first + 3) return;  // the window's last node is not there yet
    std::array<double, 4> ts{}, F{}, u0{}, v{}, X{}, w{}, dl{}, q1{}, lost{};
    for (int q = 0; q < 4; ++q) {
      const Node& h = hist_[static_cast<std::size_t>((first + q) % kHist)];
      ts[q] = h.t; F[q] = h.force; u0[q] = h.u0; v[q] = h.v; X[q] = h.X; w[q] = h.w;
      dl[q] = h.delta; q1[q] = h.grip; lost[q] = h.lost;
    }
    double t_end = t_max_;
    ended_ = false;
    if (end_node_ >= 0) {
      const double lo = (end_node_ - 1) * dt, hi = end_node_ * dt;
      double root;
      if (!compliant_) {
        root = cubic_zero(ts.data(), F.data(), lo, hi);
      } else {  // the first of the zeros of δ and 1 + α δ' that the end node has crossed
        const Node& e = hist_[static_cast<std::size_t>(end_node_ % kHist)];
        root = hi;
        if (e.delta <= 0) root = cubic_zero(ts.data(), dl.data(), lo, hi);
        if (alpha_ > 0 && e.grip <= 0)
          root = std::min(root, cubic_zero(ts.data(), q1.data(), lo, hi));
      }
      if (root <= t_max_) {  // else the zero lies past t_max: the state there, not ended
        t_end = root;
        ended_ = true;
      }
    }
    end_ = PointState{t_end, lagrange(ts.data(), u0.data(), 4, t_end),
                      lagrange(ts.data(), v.data(), 4, t_end), lagrange(ts.data(), X.data(), 4, t_end),
                      lagrange(ts.data(), w.data(), 4, t_end)};
    closed_ = true;
    if (!compliant_) {
      in_contact_ = !ended_;
      return;
    }
    // The damping's energy up to the end: the trapezoids to the node before it, and the part
    // of the last interval, with the power at the end from δ and δ' there (the clamped force
    // is zero past the end, so the cumulative sum has a kink there). At t_max: the cubic.
    if (ended_ && alpha_ > 0) {
      const Node& b = hist_[static_cast<std::size_t>((end_node_ - 1) % kHist)];
      const double d_end = std::max(0.0, lagrange(ts.data(), dl.data(), 4, t_end));
      const double q_end = lagrange(ts.data(), q1.data(), 4, t_end);
      const double dd_end = (q_end - 1) / alpha_;
      const double p_end = alpha_ * K_ * std::pow(d_end, p_) * dd_end * dd_end;
      head_.energy_lost = b.lost + 0.5 * (t_end - b.t) * (b.power + p_end);
    } else if (alpha_ > 0) {
      head_.energy_lost = lagrange(ts.data(), lost.data(), 4, t_end);
    }
  }

  // After the contact, only for the snapshots: does the string catch the point again?
  void watch_gap(const Node& node) {
    const Place p = place(g_, node.X);
    const double under = (1 - p.theta) * field_.cur(p.j) + p.theta * field_.cur(p.j + 1);
    const double gap = node.u0 - under;
    if (gap > 1e-8 * v1_ * mu_) armed_ = true;
    if (armed_ && gap < 0)
      throw SolverError("fd: the string catches the point again at t = " + detail::sci(node.t / mu_) +
                        " mu, before the last snapshot time: fd follows the first contact only "
                        "(moc follows every contact)");
  }

  int event_class(double t) const {
    int c = 0;
    if (std::isfinite(d_left_)) c += static_cast<int>(std::floor(a_ * t / (2 * d_left_)));
    if (std::isfinite(d_right_)) c += static_cast<int>(std::floor(a_ * t / (2 * d_right_)));
    return c;
  }

  static constexpr long long kHist = 8;
  const FdDiscretisation& d_;
  const Scene& scene_;
  RunObserver& obs_;
  Grid g_;
  Field field_;
  double rho_ = 1, T_ = 1, a_ = 1, k_ = 0, m_ = 2, mu_ = 1, v1_ = 0, v2_ = 0, x0_ = 0, t_max_ = 0;
  double nu2_ = 0, h2dt2_ = 0, coupling_ = 0, work_cap_ = 0;
  double d_left_ = std::numeric_limits<double>::infinity();
  double d_right_ = std::numeric_limits<double>::infinity();
  double u0_ = 0, u0_old_ = 0, X_ = 0, X_old_ = 0, A_prev_ = 0;
  double last_field_time_ = -1;
  long long lo_ = 0, hi_ = 0, work_ = 0, steps_ = 0, end_node_ = -1;
  std::size_t next_field_ = 0;
  bool look_for_end_ = true, in_contact_ = true, closed_ = false, ended_ = false,
       finished_ = false, armed_ = false;
  std::array<Node, kHist> hist_{};
  // A compliant head: K, p, α, δ_m; the damping's energy so far and its last power; the
  // first contact's figures; the trace, handed over whole (with δ).
  // A moving load (Scene::moving_load): guided, its weight P, massless; its extremes.
  bool moving_ = false, prescribed_ = false, massless_ = false;
  double P_ = 0;
  MovingExtremes moving_sum_;
  bool compliant_ = false;
  double K_ = 0, p_ = 1, alpha_ = 0, delta_m_ = 0, lost_ = 0, power_prev_ = 0, force_prev_ = 0;
  HeadSummary head_;
  Trace trace_;
  PointState end_;
  Diagnostics diag_;
};

}  // namespace

SolverTraits FdDiscretisation::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary =
      "explicit leapfrog finite differences on a uniform grid, the point spread over its two "
      "nodes (the first-order baseline; normal impact, first contact only; rigid or a "
      "compliant head; a guided mass as a moving load)";
  t.description =
      "explicit leapfrog finite differences on a uniform grid, CFL 0.5, the point as a moving "
      "mass spread over its two nodes by hat weights (`fd/fd.hpp`); infinite, semi-infinite "
      "and fixed–fixed strings, normal impact (skew is refused: measured not to converge), "
      "first contact only; a compliant head by the explicit piano-hammer coupling (second "
      "order on the infinite string, its stability limit kept by the resolution)";
  t.order = 1;
  t.error_exponents = {1};
  // The ringing from the impact makes t* converge unevenly (fd.hpp, ORDER): Richardson on
  // such levels understated (conformance, central-infinite at β = 0.1: error 8.6e-5 where it
  // claimed 6.7e-5), so --tol takes the finest level and a conservative difference.
  t.extrapolate = false;
  // No auto_rank: the teaching baseline (first order, slow); --solver auto takes it only
  // where no ranked solver supports the scene.
  t.resolution_unit = "grid cells per a·min(μ, 1/h)";
  t.order_note =
      "1 (the grid rings from the impact), level differences, not extrapolated; 2e9 cell "
      "updates a run, predicted before working";
  t.compliant_contact = true;
  t.prescribed_path = true;  // a compliant head held at x0, a guided load; supports() says the rest
  // A rigid or massless load guided below the wave speed, held or lifting off, on every string
  // (short of the ends): fd.hpp, MOVING LOADS. First order, like the rest of fd.
  t.moving_load = true;
  // The rigid limit of a compliant head is out of fd's reach: the explicit coupling resolves a
  // spring K only from Ω ≤ 0.5, n ≈ K/4 on β = 1 (fd.hpp, STABILITY), so the levels are few and
  // far from their asymptote where |t*_K − t*_rigid| ~ 1/K is small (measured).
  t.known_failures = {
      {"compliant-rigid-limit", "hertz K=1000 p=1",
       "the levels n = 1001 ... 8008 fit the work limit and estimate 1.2e-2, above the 4.4e-4 "
       "to the rigid t* (the explicit coupling resolves K = 1000 from n ~ 1000: fd/fd.hpp "
       "STABILITY)"},
      {"compliant-rigid-limit", "hertz K=316.25 p=1",
       "the levels' estimate 9.6e-4 is above a tenth of the 1.5e-3 to the rigid t* (the "
       "explicit coupling resolves K = 316 from n ~ 320: fd/fd.hpp STABILITY)"},
      {"compliant-rigid-limit", "hertz K=10000 p=1",
       "the first --tol level, n = 10001 where the head's spring is resolved, takes 2.9e9 cell "
       "updates and no second fits: no estimate (fd/fd.hpp STABILITY)"}};
  return t;
}

Support FdDiscretisation::supports(const Scene& scene) const {
  const double a = scene.string.wave_speed(), mu = scene.time_unit();
  const ImpactorParams& ip = scene.impactor;
  if (scene.moving_load()) {
    // A guided load (fd.hpp, MOVING LOADS): rigid or massless, below the wave speed, stopping
    // short of the ends.
    if (ip.massless())
      return Support::no(
          "fd: a massless moving force is not answered: the deflection under a force moving "
          "across the cells oscillates at the rate it crosses them, so its rate u0' does not "
          "converge (measured: v/a = 0.5, h t = 10: u0' off by 0.09 where P/(2 rho a) = 0.5, at "
          "every resolution from 16 to 512, while u0 converges at first order); a guided mass "
          "(impactor.mass > 0) filters it; use analytic, moc, integral or spectral");
    if (scene.contact.compliant())
      return Support::no("fd: a moving load with a compliant head is not modelled (its explicit "
                         "coupling holds the head on the node at x0); use moc, integral or "
                         "spectral");
    if (ip.tangential_speed != 0 && !ip.prescribed())
      return Support::no("fd: a force or a held contact on a free skew path is not modelled "
                         "(the sliding point's l'' is biased by the grid: skew impact below); "
                         "use impactor.path = \"prescribed\"");
    const double va = std::abs(ip.tangential_speed) / a;
    if (!(va <= kMaxGuidedSpeed))
      return Support::no("fd: a guided load at |tangential_speed|/a = " + detail::sci(va) +
                         " is above the " + detail::sci(kMaxGuidedSpeed) +
                         " fd follows: the kink the hat weights miss grows like 1/(1 - v^2/a^2) "
                         "and the force oscillates as the load crosses the cells (measured: a "
                         "held mass at 0.95 converges unevenly, its estimate barely covering "
                         "the error); use moc, integral or spectral (analytic above a)");
    if (!scene.contact.hold && !(va <= kMaxGuidedLiftSpeed))
      return Support::no("fd: a guided mass that may lift off (contact.hold = false) at "
                         "|tangential_speed|/a = " + detail::sci(va) + " is above the " +
                         detail::sci(kMaxGuidedLiftSpeed) +
                         " fd follows: the crossing's force oscillation dips below zero in the "
                         "first steps and ends the contact there (measured at 0.88 and 0.9: t* "
                         "~5 steps at n = 16 ... 128, against 6.2 and 6.6 mu); use moc, "
                         "integral or spectral, or contact.hold = true");
    double t_e = std::numeric_limits<double>::infinity();
    if (ip.tangential_speed > 0 && scene.string.right_end)
      t_e = (*scene.string.right_end - ip.position) / ip.tangential_speed;
    if (ip.tangential_speed < 0 && scene.string.left_end)
      t_e = (*scene.string.left_end - ip.position) / ip.tangential_speed;
    if (!(scene.run.t_max < 0.98 * t_e))
      return Support::no("fd: the guided load reaches a fixed end at t = " + detail::sci(t_e) +
                         ", and run.t_max = " + detail::sci(scene.run.t_max) +
                         " is not below 0.98 of it: fd keeps the point 3 cells from an end "
                         "(the mass arriving there is singular: docs/methods.md); use analytic "
                         "(the massless force to the end) or a shorter run.t_max");
  }
  if (scene.impactor.tangential_speed != 0 && !(scene.moving_load() && ip.prescribed()))
    return Support::no(
        "fd: skew impact (tangential_speed = " + detail::sci(scene.impactor.tangential_speed) +
        ", angle_deg != 0) is outside what fd resolves: the point spread over its two nodes "
        "leaves grid-scale waves as it slides across cells, and they bias l'' by O(1) (measured: "
        "l' off by 1e-2 at every resolution from one-sided slopes, 7e-5 to 8e-4 and not "
        "converging from Riemann invariants; fd/fd.hpp); use moc, spectral or integral");
  if (!(scene.beta() <= kMaxBeta))
    return Support::no("fd: beta = h m/(2 rho a) = " + detail::sci(scene.beta()) +
                       " is above the largest fd resolves, " + detail::sci(kMaxBeta) +
                       " (the grid must resolve a/h while the contact lasts ~pi/sqrt(beta) mu)");
  const double d = std::min(Ends(scene).nearer(), guided_end_distance(scene));
  if (!(d >= kMinEndDistance * a * mu))
    return Support::no("fd: the nearer fixed end is " + detail::sci(d / (a * mu)) +
                       " a mu from the impact (mu = m/(2 rho a)), closer than the limit fd "
                       "resolves, " + detail::sci(kMinEndDistance) + " a mu");
  // The compliant coupling holds the head on its node (x0); a rigid point slides (l'' = −u0''
  // ⟨u_x⟩). Where symmetry does not fix the path, each is right for one path only.
  if (!scene.path_fixed_by_symmetry()) {
    if (scene.contact.compliant() && !scene.impactor.prescribed())
      return Support::no(
          "fd: its compliant coupling holds the head at x0, but a free head (impactor.path = "
          "\"free\", the default) slides once a reflection reaches it from the nearer end (m l'' "
          "= -F ux_mean); with the ends at unequal distances use moc or spectral, or "
          "impactor.path = \"prescribed\" for a head guided at x0");
    if (!scene.contact.compliant() && scene.impactor.prescribed() && !scene.moving_load())
      return Support::no("fd: a prescribed path (impactor.path = \"prescribed\") is held only "
                         "with a compliant head; its rigid point slides freely");
  }
  if (scene.contact.compliant()) {
    // The explicit coupling is stable only above resolutions that grow like the head's
    // stiffness (STABILITY); refused here where the least answer with an estimate, --resolution
    // 2 n_s (checked at n_s), is over the limit for the first contact. --tol starts higher,
    // where the spring is resolved (n_0); the driver refuses its levels (refuse_over_work).
    const double n_s = stable_resolution_for(scene, cfl), n_0 = start_resolution_for(scene, cfl);
    const double work = work_model(scene).work(2 * n_s, contact_duration_lower_bound(scene));
    if (!(work <= kWorkLimit))
      return Support::no(
          "fd: the compliant head is too stiff for fd's explicit coupling: it is stable only "
          "from resolution " + detail::sci(n_s) + " (" + Runner::coupling_limit_text(scene, cfl) +
          "), and at twice that (the least --resolution with a check) the first contact needs ~" +
          detail::sci(work) + " cell updates, over fd's limit " + detail::sci(kWorkLimit) +
          " (--tol starts where the spring is resolved, " + detail::sci(n_0) +
          ": dt sqrt(K_lin (1/m + 1/(rho dx))) <= " + detail::sci(kStartOmega) +
          "); a solver with an implicit coupling has no such limit");
  }
  return Support::yes();
}

int FdDiscretisation::start_resolution(const Scene& scene) const {
  const double n_0 = start_resolution_for(scene, cfl);  // 0 for the rigid contact
  return static_cast<int>(std::max<double>(Runner::start_resolution_for(scene),
                                           std::min(n_0, 1.0 * (1 << 30))));
}

int FdDiscretisation::stable_resolution(const Scene& scene) const {
  return static_cast<int>(std::min(stable_resolution_for(scene, cfl), 1.0 * (1 << 30)));
}

WorkModel FdDiscretisation::work_model(const Scene& scene) const {
  WorkModel m;
  m.solver = "fd";
  m.unit = "cell updates";
  m.limit = kWorkLimit;
  m.limit_note = "";
  const Scene sc = scene;
  const double cfl = this->cfl, mc = margin_cells, mg = margin_growth;
  m.work = [sc, cfl, mc, mg](double n, double t_run) {
    if (!(n >= 1)) n = 1;
    Grid g;
    try {
      g = make_grid(sc, n, cfl);
    } catch (const SolverError&) {
      return std::numeric_limits<double>::infinity();
    }
    const double S = std::ceil(t_run / g.dt) + 4;  // the end's interpolation needs 2 more
    const double c = mc + mg * std::cbrt(S) + 2;
    const double work = side_cells(c, cfl, S, static_cast<double>(-g.left - 1)) +
                        side_cells(c, cfl, S, static_cast<double>(g.right - 1)) + (S + 1);
    return std::isfinite(work) ? work : std::numeric_limits<double>::infinity();
  };
  return m;
}

RunResult FdDiscretisation::run(const Scene& scene, int n, RunObserver& obs) const {
  return run(scene, n, obs, nullptr);
}

RunResult FdDiscretisation::run(const Scene& scene, int n, RunObserver& obs,
                                HeadSummary* head, MovingExtremes* moving) const {
  if (const Support s = supports(scene); !s) throw SolverError(s.reason);
  Runner runner(*this, scene, n, obs);
  RunResult r = runner.run();
  if (head) *head = runner.head();
  if (moving) *moving = runner.moving();
  // A moving load: P and the guide do work that the balance does not count.
  if (scene.moving_load()) {
    r.diagnostics.energy_drift = r.diagnostics.wave_momentum_drift = 0;
    r.diagnostics.balance_checked = false;
  }
  return r;
}

FdContext FdDiscretisation::prepare(const Scene& scene, const SolverOptions& opt,
                                    DriverSettings&) const {
  return FdContext(*this, scene, !opt.resolution);
}

RunResult FdContext::run(const RunRequest& req) {
  if (scene_.contact.compliant() && req.role == RunRole::check && d_.hold_coupling_limit) {
    const int n_s = d_.stable_resolution(scene_);
    if (req.n < n_s)
      throw SolverError("fd: --resolution " + std::to_string(req.fine_n) + " checks itself at " +
                        std::to_string(req.n) +
                        ", below the explicit coupling's stability limit for this head, " +
                        std::to_string(n_s) + " (" + Runner::coupling_limit_text(scene_, d_.cfl) +
                        "): use --resolution " + std::to_string(2 * n_s) + " or more, or --tol");
  }
  if (scene_.moving_load()) {
    MovingExtremes m;
    RunResult r = d_.run(scene_, req.n, req.observer, nullptr, &m);
    moving_ = m;  // the driver's last run is the answer's
    return r;
  }
  if (!scene_.contact.compliant()) return d_.run(scene_, req.n, req.observer);
  HeadSummary head;
  RunResult r = d_.run(scene_, req.n, req.observer, &head);
  head_ = head;  // the driver's last run is the answer's
  last_work_ = r.work;
  return r;
}

WorkModel FdContext::work_model() const { return d_.work_model(scene_); }

void FdContext::finish(const LevelSummary*, Outcome& o) const {
  if (moving_) {
    o.contact.max_force = moving_->max_force;
    o.contact.min_force = moving_->min_force;
    o.contact.max_deflection = moving_->max_deflection;
    o.contact.steady_state_deflection = moving_load_steady_deflection(scene_);
    return;
  }
  if (!head_) return;
  // The contact of a stiff head outlasts what the work model can know before the run (its
  // duration's lower bound is the head's against a wall): where the first --tol level left no
  // room for a second, say why rather than hand on an estimate that is not there.
  if (levels_ && o.cost.levels < 2 && !std::isfinite(o.accuracy.error_estimate))
    throw SolverError(
        "fd: no error estimate: the compliant head's first --tol level (resolution " +
        std::to_string(d_.start_resolution(scene_)) + ", where its spring is resolved; fd/fd.hpp "
        "STABILITY) took " + detail::sci(static_cast<double>(last_work_)) +
        " cell updates and a second would pass fd's limit " + detail::sci(kWorkLimit) +
        "; use a solver with an implicit coupling (or --resolution, at least " +
        std::to_string(2 * d_.stable_resolution(scene_)) +
        ", twice the stability limit, and read its estimate: below the level above, the stiff "
        "head's contact is cut short)");
  o.contact.max_force = head_->max_force;
  o.contact.max_compression = head_->max_compression;
  o.contact.energy_lost = head_->energy_lost;
}

}  // namespace stringimpact::fd
