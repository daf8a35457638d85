// fd/fd.cpp — the leapfrog finite-difference discretisation (fd/fd.hpp says what it solves).
#include "fd/fd.hpp"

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

double length_scale(const Scene& s) {
  const double a = s.string.wave_speed(), mu = s.mass_ratio_time(),
               h = s.string.support_frequency();
  return h > 0 ? std::min(a * mu, a / h) : a * mu;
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

// One node of the point's history.
struct Node {
  double t = 0, u0 = 0, v = 0, X = 0, w = 0, force = 0;
};

// The run: one object, one method per concern.
class Runner {
 public:
  Runner(const FdDiscretisation& d, const Scene& scene, int n, RunObserver& obs)
      : d_(d), obs_(obs), g_(make_grid(scene, n, d.cfl)) {
    rho_ = scene.string.density;
    T_ = scene.string.tension;
    a_ = scene.string.wave_speed();
    k_ = scene.string.support_stiffness;
    m_ = scene.impactor.mass;
    mu_ = scene.mass_ratio_time();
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
    for (double ts : obs.field_times())
      if (ts <= t_max_) last_field_time_ = std::max(last_field_time_, ts);
    work_cap_ = 2 * kWorkLimit;
    if (g_.left > -3 || g_.right < 3)
      throw SolverError("fd: at resolution " + std::to_string(n) +
                        " a fixed end is within 3 cells of the impact; resolution " +
                        std::to_string(start_resolution_for(scene)) + " or more is needed");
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
    return r;
  }

  static int start_resolution_for(const Scene& scene) {
    const double d = Ends(scene).nearer();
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
    u0_old_ = v1_ * g_.dt + 0.5 * g_.dt * g_.dt * v1_ / mu_;
    X_ = 0;
    const double l_acc = -(v1_ / mu_) * v1_ * v2_ / (a_ * a_ - v2_ * v2_);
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
    if (in_contact_) couple_point(A, X_new, u0_new);
    const Node node{t, u0_, (u0_new - u0_old_) / (2 * g_.dt), X_, (X_new - X_old_) / (2 * g_.dt),
                    m_ * A};
    if (!(std::abs(node.w) < a_))
      throw SolverError("fd: the point's tangential speed reached the wave speed at t = " +
                        detail::sci(t / mu_) + " mu; the explicit step cannot follow it");
    const bool watched = obs_.active() && !closed_;
    double string_energy = 0;
    if (watched || n % kDiagnosticsEvery == 0) string_energy = balance(node);
    if (watched) {
      PointState s{node.t, node.u0, node.v, x0_ + node.X, node.w};
      obs_.point(node.t, s, node.force, string_energy);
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
    const double point = 0.5 * m_ * (node.v * node.v + node.w * node.w);
    const double e0 = 0.5 * m_ * (v1_ * v1_ + v2_ * v2_);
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

  // The end of the contact: the first zero of the force (the cubic through the four nodes
  // around its sign change), or t_max; the state there by cubics through the same nodes.
  void close_contact(long long n, const Node& node) {
    hist_[static_cast<std::size_t>(n % kHist)] = node;
    const double dt = g_.dt;
    if (end_node_ < 0 && look_for_end_ && n >= 1 && node.force <= 0 && (n - 1) * dt <= t_max_)
      end_node_ = n;
    long long first;
    if (end_node_ >= 0) {
      first = std::max<long long>(0, end_node_ - 2);
    } else {
      if (node.t < t_max_) return;
      first = std::max<long long>(0, static_cast<long long>(std::floor(t_max_ / dt)) - 1);
    }
    if (n < first + 3) return;  // the window's last node is not there yet
    std::array<double, 4> ts{}, F{}, u0{}, v{}, X{}, w{};
    for (int q = 0; q < 4; ++q) {
      const Node& h = hist_[static_cast<std::size_t>((first + q) % kHist)];
      ts[q] = h.t; F[q] = h.force; u0[q] = h.u0; v[q] = h.v; X[q] = h.X; w[q] = h.w;
    }
    double t_end = t_max_;
    ended_ = false;
    if (end_node_ >= 0) {
      double lo = (end_node_ - 1) * dt, hi = end_node_ * dt;
      for (int it = 0; it < 200 && hi - lo > 1e-16 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (lagrange(ts.data(), F.data(), 4, mid) > 0 ? lo : hi) = mid;
      }
      const double root = 0.5 * (lo + hi);
      if (root <= t_max_) {  // else the zero lies past t_max: the state there, not ended
        t_end = root;
        ended_ = true;
      }
    }
    end_ = PointState{t_end, lagrange(ts.data(), u0.data(), 4, t_end),
                      lagrange(ts.data(), v.data(), 4, t_end), lagrange(ts.data(), X.data(), 4, t_end),
                      lagrange(ts.data(), w.data(), 4, t_end)};
    closed_ = true;
    in_contact_ = !ended_;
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
  PointState end_;
  Diagnostics diag_;
};

}  // namespace

SolverTraits FdDiscretisation::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary =
      "explicit leapfrog finite differences on a uniform grid, the point spread over its two "
      "nodes (the first-order baseline; normal impact, first contact only)";
  t.description =
      "explicit leapfrog finite differences on a uniform grid, CFL 0.5, the point as a moving "
      "mass spread over its two nodes by hat weights (`fd/fd.hpp`); infinite, semi-infinite "
      "and fixed–fixed strings, normal impact (skew is refused: measured not to converge), "
      "first contact only";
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
  return t;
}

Support FdDiscretisation::supports(const Scene& scene) const {
  const double a = scene.string.wave_speed(), mu = scene.mass_ratio_time();
  if (scene.impactor.tangential_speed != 0)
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
  const double d = Ends(scene).nearer();
  if (!(d >= kMinEndDistance * a * mu))
    return Support::no("fd: the nearer fixed end is " + detail::sci(d / (a * mu)) +
                       " a mu from the impact (mu = m/(2 rho a)), closer than the limit fd "
                       "resolves, " + detail::sci(kMinEndDistance) + " a mu");
  return Support::yes();
}

int FdDiscretisation::start_resolution(const Scene& scene) const {
  return Runner::start_resolution_for(scene);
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
  if (const Support s = supports(scene); !s) throw SolverError(s.reason);
  Runner runner(*this, scene, n, obs);
  return runner.run();
}

}  // namespace stringimpact::fd
