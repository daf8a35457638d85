// characteristics/moc.cpp — the fitted characteristic grid; see moc.hpp for the scheme.
#include "characteristics/moc.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/interpolation.hpp"
#include "core/levels.hpp"
#include "core/roots.hpp"

namespace stringimpact::characteristics {
namespace {

constexpr int kInterp = 8;  // points of the end-of-contact interpolation (degree 7)

struct History {
  std::vector<double> t, u0, v, l, w;  // nodal values
  std::vector<double> tf, f;           // contact force at mid-steps
  void push(double t_, double u0_, double v_, double l_, double w_) {
    t.push_back(t_); u0.push_back(u0_); v.push_back(v_); l.push_back(l_); w.push_back(w_);
  }
  PointState at(double time) const {
    const int n = static_cast<int>(t.size());
    const auto it = std::lower_bound(t.begin(), t.end(), time);
    const int c = static_cast<int>(it - t.begin());
    const int w0 = std::min(kInterp, n);
    const int s = window_start(c, w0, n);
    PointState p;
    p.t = time;
    p.u0 = lagrange(&t[s], &u0[s], w0, time);
    p.v = lagrange(&t[s], &v[s], w0, time);
    p.l = lagrange(&t[s], &l[s], w0, time);
    p.w = lagrange(&t[s], &w[s], w0, time);
    return p;
  }
};

// The zero of the interpolated force between mid-steps k−1 (f > 0) and k (f ≤ 0).
double force_zero(const History& h, int k) {
  const int n = static_cast<int>(h.f.size());
  const int w0 = std::min(kInterp, n);
  const int s = window_start(k, w0, n);
  auto F = [&](double x) { return lagrange(&h.tf[s], &h.f[s], w0, x); };
  double lo = h.tf[k - 1], hi = h.tf[k];
  double flo = F(lo), fhi = F(hi);
  if (!(flo > 0) || fhi > 0) {  // interpolant disagrees with the data: fall back to linear
    return lo + (hi - lo) * h.f[k - 1] / (h.f[k - 1] - h.f[k]);
  }
  return falling_root(F, lo, hi, flo, fhi);
}

}  // namespace

namespace {

// What a snapshot run needs: the contact end from a first pass (the point flies freely
// after it, so the grid can go on until every requested slice is covered), and the slices.
struct SnapshotPlan {
  double free_after = std::numeric_limits<double>::infinity();
  std::vector<double> times;
  int points = 201;
};

// A field value wanted on a snapshot slice, at characteristic coordinates (α, β).
struct Sample {
  double alpha, beta;
  std::size_t snap, index;
};

MocRun grid_run(const Scene& scene, double dt, bool record_trace, const SnapshotPlan* plan) {
  if (!(dt > 0) || !std::isfinite(dt)) throw SolverError("moc: time step must be positive");
  const double rho = scene.string.density;
  const double a = scene.string.wave_speed();
  const double m = scene.impactor.mass;
  const double h = scene.string.support_frequency();
  const double kappa = 0.25 * h * h;  // u_αβ = −κ u
  const double g = 2 * rho * a / m;   // 1/μ
  const double t_max = scene.run.t_max;
  const double x0 = scene.impactor.position;
  const double V0 = scene.impactor.speed();

  const long long max_steps = 400000;  // ~8e10 cell updates: beyond that we refuse
  const long long planned = static_cast<long long>(std::ceil(t_max / dt)) + kInterp;

  // Grid coordinates of the point's characteristics; l is measured from x0.
  std::vector<double> alpha{0.0}, beta{0.0};
  // Last row (α = α_n; index j over β_j) and last column (β = β_n; index i over α_i).
  std::vector<double> row{0.0}, col{0.0}, drow, dcol;
  std::vector<double> width_a{0.0}, width_b{0.0};  // cell widths, for the inner loop
  const std::size_t reserve = static_cast<std::size_t>(std::min<long long>(planned, 1 << 20));
  for (auto* v : {&alpha, &beta, &row, &col, &width_a, &width_b}) v->reserve(reserve);

  MocRun out;
  History hist;
  PointState s = initial_state(scene);
  s.l = 0;  // internal coordinate
  hist.push(0, s.u0, s.v, s.l, s.w);

  const double E0 = initial_energy(scene);
  const double P0 = m * s.w;
  const double Pscale = momentum_scale(scene);

  // String energy and wave momentum on the null staircase through P_n (exact balance:
  // on the continuum they equal the values on the time slice t_n).
  auto string_balance = [&](double& energy, double& momentum) {
    double eR = 0, pR = 0, eL = 0, pL = 0;
    const std::size_t n = row.size() - 1;
    for (std::size_t j = 1; j <= n; ++j) {
      const double B = beta[j] - beta[j - 1], du = row[j] - row[j - 1];
      const double uu = 0.5 * B * (row[j] * row[j] + row[j - 1] * row[j - 1]);
      eR += du * du / B + kappa * uu;
      pR += du * du / B - kappa * uu;
    }
    for (std::size_t i = 1; i <= n; ++i) {
      const double A = alpha[i] - alpha[i - 1], du = col[i] - col[i - 1];
      const double uu = 0.5 * A * (col[i] * col[i] + col[i - 1] * col[i - 1]);
      eL += du * du / A + kappa * uu;
      pL += du * du / A - kappa * uu;
    }
    energy = a * rho * (eR + eL);
    momentum = rho * (pR - pL);
  };
  auto check_balance = [&](const PointState& p) {
    double es = 0, gs = 0;
    string_balance(es, gs);
    const double ep = 0.5 * m * (p.v * p.v + p.w * p.w);
    out.energy_drift = std::max(out.energy_drift, std::abs(es + ep - E0) / E0);
    out.wave_momentum_drift =
        std::max(out.wave_momentum_drift, std::abs(m * p.w + gs - P0) / Pscale);
    return std::pair{es, ep};
  };
  // At t = 0 the string is at rest: no incoming wave, so m u0'' = 2ρa v1.
  if (record_trace) out.trace.push(0, s.u0, s.v, x0, s.w, -g * m * s.v, 0, 0.5 * m * (s.v * s.v + s.w * s.w));

  const long long check_every = std::max<long long>(1, planned / 16);
  double w_dot_prev = 0;  // l'' of the last step, for the predictor
  int end_mid = -1;       // index of the first mid-step with f ≤ 0

  // Snapshots: each slice t = t_s is sampled as the grid's rows (right of the point) and
  // columns (left of it) sweep past its samples; bilinear in (α, β) in regular cells,
  // linear on the half of the crossed cell. Needs the previous row and column.
  std::vector<Sample> right_pending, left_pending;  // sorted by α, resp. β (descending)
  std::vector<double> row_old, col_old;
  std::size_t scheduled = 0;
  if (plan) {
    out.snapshots.resize(plan->times.size());
    for (std::size_t k = 0; k < plan->times.size(); ++k) {
      out.snapshots[k].t = plan->times[k];
      out.snapshots[k].x.assign(plan->points, 0.0);
      out.snapshots[k].u.assign(plan->points, 0.0);
    }
  }
  std::vector<std::size_t> order(plan ? plan->times.size() : 0);
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  if (plan)
    std::sort(order.begin(), order.end(),
              [&](std::size_t p, std::size_t q) { return plan->times[p] < plan->times[q]; });
  auto snapshots_done = [&] {
    return !plan || (scheduled == order.size() && right_pending.empty() && left_pending.empty());
  };
  long long n = 0;
  for (;; ++n) {
    if (n >= max_steps)
      throw SolverError("moc: more than " + std::to_string(max_steps) +
                        " time steps needed; raise --tol/lower --resolution or t_max");
    const double t_next = (n + 1) * dt;  // direct computation avoids drift of t += dt
    const bool free_flight = plan && n * dt >= plan->free_after;  // the point has left

    // Predict l_{n+1}, hence the cell sizes A0 = Δα, B0 = Δβ of the new row/column.
    if (free_flight) w_dot_prev = 0;
    const double dl_pred = dt * s.w + 0.5 * dt * dt * w_dot_prev;
    const double A0 = dt + dl_pred / a, B0 = dt - dl_pred / a;

    // New row at α_{n+1} (right region) and new column at β_{n+1} (left region), in
    // place, with their derivatives with respect to the cell size A (resp. B). The two
    // recurrences are independent: one loop carries both so their latencies overlap.
    // For h = 0 the diamond rule is u_N = u_E + u_W − u_S: the new row equals the old.
    const std::size_t N = row.size() - 1;  // = n
    const double row_old_N1 = N >= 1 ? row[N - 1] : 0, col_old_N1 = N >= 1 ? col[N - 1] : 0;
    const double diag_old = row[N];  // the string at P_n (= u0_n while in contact)
    if (plan && !snapshots_done()) {
      row_old = row;
      col_old = col;
    }
    if (kappa > 0) {
      if (drow.size() < N + 1) { drow.resize(2 * N + 2); dcol.resize(2 * N + 2); }
      double Sr = row[0], Er = 0, dEr = 0, Sc = col[0], Ec = 0, dEc = 0;
      const double kA = 0.5 * kappa * A0, kB = 0.5 * kappa * B0;
      for (std::size_t j = 1; j <= N; ++j) {
        const double cr = width_b[j], cc = width_a[j];  // β_j − β_{j−1}, α_j − α_{j−1}
        const double Wr = row[j], sr = Er + Wr;
        const double Nr = sr - Sr - kA * cr * sr;
        const double dNr = dEr * (1 - kA * cr) - 0.5 * kappa * cr * sr;
        const double Wc = col[j], sc = Ec + Wc;
        const double Nc = sc - Sc - kB * cc * sc;
        const double dNc = dEc * (1 - kB * cc) - 0.5 * kappa * cc * sc;
        row[j] = Nr; drow[j] = dNr; Sr = Wr; Er = Nr; dEr = dNr;
        col[j] = Nc; dcol[j] = dNc; Sc = Wc; Ec = Nc; dEc = dNc;
      }
    }
    const double rowN = row[N], colN = col[N];
    // Values for the quadrature correction of the crossed cell (second differences on
    // each side of the point): the new row/column one node off the point, the old ones
    // (saved before the in-place update) and the point one step back.
    const bool curved = kappa > 0 && N >= 1;
    const double rowN1 = curved ? row[N - 1] : 0, colN1 = curved ? col[N - 1] : 0;
    const double drowN1 = curved ? drow[N - 1] : 0, dcolN1 = curved ? dcol[N - 1] : 0;
    const double drowN = kappa > 0 ? drow[N] : 0.0, dcolN = kappa > 0 ? dcol[N] : 0.0;
    out.cells += 2 * static_cast<long long>(N) + 1;

    // The point: implicit step in (u0, u0', l, l'), fixed-point iteration.
    const double u0n = s.u0, vn = s.v, wn = s.w;
    double W = free_flight ? wn : wn + dt * w_dot_prev, U = u0n, V = vn, A = A0, B = B0, uE = 0, uW = 0;
    bool converged = free_flight;
    if (free_flight) {
      uE = rowN;
      uW = colN;
      V = vn;
      U = u0n + dt * vn;
    }
    double last_change = std::numeric_limits<double>::infinity();
    for (int it = 0; it < (free_flight ? 0 : 100); ++it) {
      const double dl = 0.5 * dt * (wn + W);
      A = dt + dl / a;
      B = dt - dl / a;
      if (!(A > 0) || !(B > 0))
        throw SolverError("moc: the point reached the wave speed (|l'| ≥ a)");
      uE = rowN + drowN * (A - A0);
      uW = colN + dcolN * (B - B0);
      const double kAB = kappa * A * B;
      // ∫∫ u over the two halves T± of the crossed cell: the vertex rule on each
      // triangle, plus its O(Δ⁴) correction from one-sided second derivatives
      // (u_αβ = −κu from the equation), plus the sliver between the curved path and
      // the cell diagonal (area −l''Δt³/(6a) moves from T+ to T−). Without them the
      // error expansion gains a Δt³ term.
      double corr_p = 0, corr_m = 0;
      if (curved) {
        const double Ap = width_a[N], Bp = width_b[N], u_prev = hist.u0[n - 1];
        const double r1 = rowN1 + drowN1 * (A - A0), c1 = colN1 + dcolN1 * (B - B0);
        const double ubb_p = 2 * ((U - uE) / B - (uE - r1) / Bp) / (B + Bp);
        const double uaa_p = 2 * ((r1 - row_old_N1) / A - (row_old_N1 - u_prev) / Ap) / (A + Ap);
        const double uaa_m = 2 * ((U - uW) / A - (uW - c1) / Ap) / (A + Ap);
        const double ubb_m = 2 * ((c1 - col_old_N1) / B - (col_old_N1 - u_prev) / Bp) / (B + Bp);
        const double u_mid = 0.5 * (u0n + U);
        corr_p = -(A * B / 24) * (A * A * uaa_p - kappa * A * B * u_mid + B * B * ubb_p);
        corr_m = -(A * B / 24) * (A * A * uaa_m - kappa * A * B * u_mid + B * B * ubb_m);
        const double sliver = -(W - wn) * dt * dt / (6 * a);
        corr_p -= sliver * u_mid;
        corr_m += sliver * u_mid;
      }
      const double X = uE + uW - u0n - kAB * (2 * u0n + uE + uW) / 6 - kappa * (corr_p + corr_m);
      const double cc = 1 + kAB / 3;
      const double Vn = (vn + g * X - g * cc * (u0n + 0.5 * dt * vn)) / (1 + 0.5 * g * cc * dt);
      const double Un = u0n + 0.5 * dt * (vn + Vn);
      const double p_in = (uE - u0n - kAB * (u0n + uE + Un) / 6 - kappa * corr_p) / A;  // ⟨u_α⟩ right
      const double q_in = (uW - u0n - kAB * (u0n + uW + Un) / 6 - kappa * corr_m) / B;  // ⟨u_β⟩ left
      const double vh = 0.5 * (vn + Vn), wh = 0.5 * (wn + W);
      const double cp = 1 + wh / a, cm = 1 - wh / a;
      const double mean_slope = 0.5 * ((2 * p_in - vh) / cm + (vh - 2 * q_in) / cp) / a;
      const double Wn = wn - (Vn - vn) * mean_slope;
      const double change = std::abs(Wn - W) + std::abs(Vn - V);
      U = Un; V = Vn; W = Wn;
      if (!std::isfinite(change)) break;
      // Converged at rounding level: tiny, or no longer decreasing while already small.
      if (it > 0 && (change <= 1e-15 * V0 || (change >= last_change && change < 1e-11 * V0))) {
        converged = true;
        break;
      }
      last_change = change;
    }
    if (!converged) throw SolverError("moc: the implicit point step did not converge");
    const double dl = 0.5 * dt * (wn + W);
    A = dt + dl / a;
    B = dt - dl / a;

    // Commit: correct the row and column to the final cell sizes, append the point.
    if (kappa > 0) {
      const double dA = A - A0, dB = B - B0;
      for (std::size_t j = 1; j <= N; ++j) {
        row[j] += drow[j] * dA;
        col[j] += dcol[j] * dB;
      }
    }
    // The string at P_{n+1}: the point's u0 while in contact; after it, the diamond rule
    // across the (now ordinary) diagonal cell.
    const double u_diag =
        free_flight ? uE + uW - diag_old - 0.5 * kappa * A * B * (uE + uW) : U;
    row.push_back(u_diag);
    col.push_back(u_diag);
    alpha.push_back(alpha.back() + A);
    beta.push_back(beta.back() + B);
    width_a.push_back(A);
    width_b.push_back(B);

    w_dot_prev = (W - wn) / dt;
    const double force = m * (V - vn) / dt;  // at t_{n+1/2}
    s = PointState{t_next, U, V, s.l + dl, W};
    hist.push(t_next, U, V, s.l, W);
    hist.tf.push_back(t_next - 0.5 * dt);
    hist.f.push_back(force);

    if ((n + 1) % check_every == 0 || record_trace) {
      auto [es, ep] = check_balance(s);
      if (record_trace) out.trace.push(t_next, U, V, s.l + x0, W, force, es, ep);
    }

    if (plan) {
      // Schedule the slices the point has now passed: l(t_s) splits them into the part
      // right of the point (met by rows) and left of it (met by columns).
      while (scheduled < order.size() && plan->times[order[scheduled]] <= t_next) {
        const std::size_t k = order[scheduled++];
        const double ts = plan->times[k];
        const double ls = hist.at(ts).l;
        Snapshot& snap = out.snapshots[k];
        for (int q = 0; q < plan->points; ++q) {
          const double x = -a * ts + 2 * a * ts * q / (plan->points - 1);
          snap.x[q] = x + x0;
          const Sample smp{ts + x / a, ts - x / a, k, static_cast<std::size_t>(q)};
          (x >= ls ? right_pending : left_pending).push_back(smp);
        }
        std::sort(right_pending.begin(), right_pending.end(),
                  [](const Sample& p, const Sample& q) { return p.alpha > q.alpha; });
        std::sort(left_pending.begin(), left_pending.end(),
                  [](const Sample& p, const Sample& q) { return p.beta > q.beta; });
      }
      // The samples the new row (right: sweep coordinate α, position along the row β) or
      // the new column (left: sweep β, position α) has passed. Within the crossed cell
      // the half on the sample's side is linear through the point's two nodes.
      auto sweep = [&](std::vector<Sample>& pending, double Sample::*sweep_c, double Sample::*pos_c,
                       double lo, double width, const std::vector<double>& grid, double pos_width,
                       const std::vector<double>& old_line, const std::vector<double>& new_line) {
        while (!pending.empty() && pending.back().*sweep_c <= lo + width) {
          const Sample smp = pending.back();
          pending.pop_back();
          const double sw = std::clamp((smp.*sweep_c - lo) / width, 0.0, 1.0);
          const double pos = smp.*pos_c;
          const std::size_t j = std::min<std::size_t>(
              N, std::upper_bound(grid.begin(), grid.end(), pos) - grid.begin() - 1);
          double u;
          if (j >= N) {
            const double ps = (pos - grid[N]) / pos_width;
            u = old_line[N] + sw * (new_line[N] - old_line[N]) + ps * (new_line[N + 1] - new_line[N]);
          } else {
            const double ps = std::clamp((pos - grid[j]) / (grid[j + 1] - grid[j]), 0.0, 1.0);
            u = (1 - sw) * (1 - ps) * old_line[j] + sw * (1 - ps) * new_line[j] +
                (1 - sw) * ps * old_line[j + 1] + sw * ps * new_line[j + 1];
          }
          out.snapshots[smp.snap].u[smp.index] = u;
        }
      };
      sweep(right_pending, &Sample::alpha, &Sample::beta, alpha[N], A, beta, B, row_old, row);
      sweep(left_pending, &Sample::beta, &Sample::alpha, beta[N], B, alpha, A, col_old, col);
    }

    const int k = static_cast<int>(hist.f.size()) - 1;
    if (!free_flight && end_mid < 0 && k > 0 && hist.f[k] <= 0 && hist.f[k - 1] > 0) end_mid = k;
    const bool contact_done = (end_mid >= 0 && k >= end_mid + kInterp / 2) ||  // points past the zero
                              (end_mid < 0 && t_next >= t_max + (kInterp / 2) * dt);
    if (contact_done && snapshots_done()) break;
  }
  check_balance(s);

  if (end_mid >= 0) {
    const double t_star = force_zero(hist, end_mid);
    if (t_star <= t_max) {
      out.ended = true;
      out.end = hist.at(t_star);
    }
  }
  if (!out.ended) out.end = hist.at(t_max);
  out.end.l += x0;
  if (record_trace) finish_trace(out.trace, scene, out.end, out.ended);
  require_finite(out.end, "moc");
  return out;
}

}  // namespace

MocRun moc_run(const Scene& scene, double dt, bool record_trace, bool want_snapshots) {
  MocRun run = grid_run(scene, dt, record_trace, nullptr);
  if (want_snapshots && !scene.output.snapshot_times.empty()) {
    SnapshotPlan plan;
    plan.free_after = run.ended ? run.end.t : std::numeric_limits<double>::infinity();
    plan.times = scene.output.snapshot_times;
    plan.points = scene.output.snapshot_points;
    run.snapshots = grid_run(scene, dt, false, &plan).snapshots;
  }
  return run;
}

Support MocSolver::supports(const Scene& scene) const {
  if (!scene.string.infinite())
    return Support::no("moc: bounded strings (left_end/right_end) are not supported yet");
  if (std::abs(scene.impactor.tangential_speed) >= scene.string.wave_speed())
    return Support::no("moc: |tangential_speed| must be below the wave speed");
  return Support::yes();
}

Outcome MocSolver::solve(const Scene& scene, const SolverOptions& opt) const {
  const auto start = std::chrono::steady_clock::now();
  if (auto sup = supports(scene); !sup) throw SolverError(sup.reason);
  const double mu = scene.mass_ratio_time();
  const double beta_ = scene.beta();
  const double V0 = scene.impactor.speed();
  Outcome o;
  o.solver = std::string(name);
  o.cost.path = "fitted-grid";
  auto level_run = [](const MocRun& r, double dt) {
    return LevelRun{r.ended, r.end, r.cells, r.end.t / dt};
  };

  MocRun fin;  // the finest run: its diagnostics, trace and snapshots are reported
  if (opt.resolution) {
    // Raw knob: N steps per μ, no extrapolation; the error estimated from N/2.
    const int N = *opt.resolution;
    const double dt = mu / N;
    const MocRun coarse = moc_run(scene, 2 * dt);
    fin = moc_run(scene, dt, opt.record_trace, opt.record_trace);
    o.accuracy.error_estimate =
        step_halving_error(level_run(coarse, 2 * dt), level_run(fin, dt), mu, V0);
    o.accuracy.method = "step-halving (order 2, not extrapolated)";
    o.cost.resolution = N;
    o.cost.work = coarse.cells + fin.cells;
    o.cost.levels = 1;
    o.contact = summarize(scene, fin.end, fin.ended);
  } else {
    LevelSettings set;
    set.solver = "moc";
    set.exponents = {2, 3, 4, 5, 6, 7, 8};  // the coupling at the point adds a Δt³ term
    // Resolve μ, the support period and the short contact of a stiff support (τ* ≈ π/√β).
    const double scale_tau = std::min({1.0, beta_ > 0 ? 1.0 / beta_ : 1.0,
                                       beta_ > 0 ? std::numbers::pi / std::sqrt(beta_) : 1.0});
    set.n_start = std::max(4, static_cast<int>(std::ceil(8.0 / scale_tau)));
    set.tol = opt.effective_tol();
    set.mu = mu;
    set.V0 = V0;
    // Rounding accumulates along the run: against the independent `integral` solver the
    // extrapolated τ* stops improving near 2e-11 relative at ~17000 steps.
    set.rounding_per_step = 2e-15;
    // With three levels or fewer there is little evidence that the expansion is in its
    // asymptotic range; a factor 3 covers the worst case measured (central impact,
    // β = 0.01: true error 1.8× the raw estimate).
    set.short_table_factor = 3;
    set.max_work = 1e10;
    set.progress = opt.progress;
    const LevelSummary sum = extrapolate_levels(set, [&](int n) {
      fin = moc_run(scene, mu / n);
      return level_run(fin, mu / n);
    });
    long long work = sum.work;
    if (opt.record_trace) {
      MocRun tr = moc_run(scene, mu / sum.n, true, true);
      work += tr.cells;
      fin.trace = std::move(tr.trace);
      fin.snapshots = std::move(tr.snapshots);
    }
    o.contact = summarize(scene, sum.best, sum.ended);
    o.accuracy.error_estimate = sum.error;
    o.accuracy.method = "richardson (error exponents 2, 3, 4, ...)";
    o.cost.resolution = sum.n;
    o.cost.work = work;
    o.cost.levels = sum.levels;
  }
  o.diagnostics.energy_drift = fin.energy_drift;
  o.diagnostics.wave_momentum_drift = fin.wave_momentum_drift;
  o.trace = std::move(fin.trace);
  o.snapshots = std::move(fin.snapshots);
  o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

}  // namespace stringimpact::characteristics
