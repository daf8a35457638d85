// characteristics/supersonic.cpp — one run of the massless moving force above the wave speed
// on the infinite string (moc.hpp, MOVING LOADS, "Above the wave speed"): the Mach wedge
// behind the load as a Cauchy problem on the load's (spacelike) path plus the front, on a
// characteristic grid with nodes on the path and on the front, and the diamond cells.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "characteristics/grid.hpp"
#include "core/contact.hpp"

namespace stringimpact::characteristics {

bool supersonic_load(const Scene& scene) {
  // A rigid mass set down on the string (v1 = 0) rides on string at rest above the wave speed:
  // continuity pins it to u0 = u(l, t) = 0, so u0'' = 0 and F = P, the massless force's wake
  // (docs/methods.md, "The supersonic mass").
  const bool rides = scene.impactor.massless() ||
                     (!scene.contact.compliant() && scene.impactor.normal_speed == 0);
  return scene.string.infinite() && rides && scene.impactor.prescribed() &&
         std::abs(scene.impactor.tangential_speed) > scene.string.wave_speed();
}

namespace {

// The 4-point Lagrange weights on the nodes k0 … k0 + 3 at the fractional index f.
void weights4(double f, int k0, double w[4]) {
  for (int p = 0; p < 4; ++p) {
    double c = 1;
    for (int q = 0; q < 4; ++q)
      if (q != p) c *= (f - (k0 + q)) / static_cast<double>(p - q);
    w[p] = c;
  }
}

int stencil_start(double f, int n) {  // nodes 0 … n, n ≥ 3
  return std::clamp(static_cast<int>(std::floor(f)) - 1, 0, n - 3);
}

struct Sample {
  std::size_t k, q;  // snapshot, point
  double fa, fb;     // fractional indices in α and β (region II)
  int i0, j0;
};

}  // namespace

MocRun supersonic_run(const Scene& scene, const StepMap& steps, const RunPlan& plan) {
  const double rho = scene.string.density, a = scene.string.wave_speed(),
               h = scene.string.support_frequency(), P = scene.impactor.force,
               v = scene.impactor.tangential_speed, V = std::abs(v), sg = v > 0 ? 1.0 : -1.0,
               x0 = scene.impactor.position, t_max = scene.run.t_max, dt = steps.dt;
  if (!(dt > 0) || !std::isfinite(dt)) throw SolverError("moc: time step must be positive");
  if (steps.graded() || steps.refined())
    throw SolverError("moc: a supersonic load runs on uniform steps only");
  // Mirror a load moving left: ξ = sg (x − x0) ≥ 0 ahead. α = t + ξ/a, β = t − ξ/a.
  // Region I (between the path and the line β = 0): nodes (α, β) = (i dA, −j dB), 0 ≤ j ≤ i,
  // the path's nodes at j = i. Region II (β ≥ 0, α ≥ 0, up to the front α = 0): the nodes
  // (i dA, j dB2), dB2 = 2Δt.
  const double dA = (1 + V / a) * dt, dB = (V / a - 1) * dt, dB2 = 2 * dt;
  double t_cover = t_max;
  for (double ts : plan.snapshot_times)
    if (ts > 0 && std::isfinite(ts)) t_cover = std::max(t_cover, ts);
  const double nd = std::ceil(t_cover / dt * (1 - 1e-12));
  if (!(nd < static_cast<double>(kMaxSteps)))
    throw SolverError("moc: refused: a supersonic load over " + std::to_string(t_cover) +
                      " needs more than " + std::to_string(kMaxSteps) + " steps");
  const int N = std::max(4, static_cast<int>(nd));
  const int M = N;  // region II's rows: β up to 2 N Δt ≥ 2 t_cover
  if (static_cast<double>(N + 1) * (M + 1) > plan.max_cells)
    throw SolverError("moc: a supersonic load's grid of " +
                      std::to_string(static_cast<double>(N + 1) * (M + 1)) +
                      " cells is over the run's budget");
  MocRun out;

  // Region I. The data on the path and the grid are invariant under (i, j) → (i + 1, j + 1),
  // and a node there depends on region I only, so u(i dA, −j dB) = g(i − j): the diamond
  // cells reduce to g(d) = (2 − κ) g(d − 1) − g(d − 2), κ = h² dA dB/4. The first one, the
  // triangle (P_i, P_{i+1}, Q), integrates u_αβ = −(h²/4) u exactly: u_Q = u_α dA −
  // (h²/4) ∫∫ u, with u_α = (u_t + a u_x)/2 on the path (u_x = P/(ρ(v² − a²)) behind the
  // load, u_t = −V u_x), u_α dA = −P Δt/(2ρa), and ∫∫ u by the vertices' mean (u = 0 on P).
  const double k1 = 0.25 * h * h * dA * dB, k2 = 0.25 * h * h * dA * dB2;
  std::vector<double> g(N + 1, 0.0);
  g[1] = (-P * dt / (2 * rho * a)) / (1 + k1 / 6);
  for (int d = 2; d <= N; ++d) g[d] = (2 - k1) * g[d - 1] - g[d - 2];
  long long cells = N;  // region I's cells, one per diagonal

  // The snapshots: u on t = ts between the front and the load (0 ahead, beyond the front).
  // Region I: the 4-point Lagrange interpolant of g in s = α/dA + β/dB (s = d at the nodes);
  // region II: the tensor 4 × 4 one, one-sided at the front and on β = 0 (u is smooth on
  // each region up to its edges; the kinks lie on the front, β = 0 and the path). Exact for
  // h = 0 (u is piecewise linear in α, β there).
  out.snapshots.resize(plan.snapshot_times.size());
  std::vector<std::vector<Sample>> by_row(M + 1);
  const int np = std::max(plan.snapshot_points, 2);
  for (std::size_t k = 0; k < plan.snapshot_times.size(); ++k) {
    const double ts = plan.snapshot_times[k];
    Snapshot& sn = out.snapshots[k];
    sn.t = ts;
    sn.x.assign(np, x0);
    sn.u.assign(np, 0.0);
    if (!(ts > 0)) continue;
    const double lo = -a * ts, hi = V * ts;
    for (int q = 0; q < np; ++q) {
      // x increasing: ξ from the front to the load (v > 0), from the load to the front (v < 0)
      const int qq = sg > 0 ? q : np - 1 - q;
      const double xi = qq == np - 1 ? hi : std::min(hi, lo + (hi - lo) * qq / (np - 1));
      sn.x[q] = x0 + sg * xi;
      if (xi >= hi || xi <= lo) continue;  // under the load (u = 0) or on the front
      const double al = ts + xi / a, be = ts - xi / a;
      if (be <= 0) {
        const double s = std::max(0.0, al / dA + be / dB);
        const int s0 = stencil_start(s, N);
        double w[4];
        weights4(s, s0, w);
        sn.u[q] = w[0] * g[s0] + w[1] * g[s0 + 1] + w[2] * g[s0 + 2] + w[3] * g[s0 + 3];
      } else {
        Sample smp{k, static_cast<std::size_t>(q), al / dA, be / dB2, 0, 0};
        smp.i0 = stencil_start(smp.fa, N);
        smp.j0 = stencil_start(smp.fb, M);
        by_row[smp.j0 + 3].push_back(smp);
      }
    }
  }

  // The energy on the null staircase through the load's node n: up α = A_n from the load
  // (region I: g(0 … n), then region II's column n up to β = 2 t_n), then back along
  // β = 2 t_n to the front; each segment (Δu)²/Δ + (h²/4) Δ (u1² + u2²)/2, times ρa (exact
  // for h = 0). The load's work is −P times the mean of u_t on its two sides, −V u_x/2:
  // W = P² V t/(2ρ(v² − a²)) (u = 0 under the load and ahead).
  const double kap = 0.25 * h * h;
  const auto seg = [&](double u1, double u2, double w) {
    return (u2 - u1) * (u2 - u1) / w + kap * w * 0.5 * (u1 * u1 + u2 * u2);
  };
  std::vector<double> pre(N + 1, 0.0);  // region I along α = A_n: the segments d = 1 … n
  for (int d = 1; d <= N; ++d) pre[d] = pre[d - 1] + seg(g[d - 1], g[d], dB);
  std::vector<double> colsum(N + 1, 0.0);
  const double power = P * P * V / (2 * rho * (V * V - a * a));
  double drift = 0;
  // Region II is needed for α ≤ 2 t_cover only (the snapshots); the energy's staircase
  // through the load's node n spans α ≤ A_n, so the balance is checked up to
  // t_e = 2 t_max/(1 + v/a) < t_max (the columns up to I), its signed residual at t_e.
  const int I = std::min(N, static_cast<int>(std::ceil(2 * t_cover / dA)) + 4);
  const double t_e = 2 * t_max / (1 + V / a);
  const int n_tmax = static_cast<int>(std::min<double>(I - 1, std::floor(t_e / dt * (1 + 1e-12))));
  const int n_res = n_tmax + 1;  // the residual at t_e between two nodes
  std::vector<double> res(N + 1, 0.0);

  // Region II, row by row in β (u = 0 on the front i = 0; row 0 is g); four rows kept.
  std::vector<std::vector<double>> ring(4, std::vector<double>(N + 1, 0.0));
  ring[0] = g;
  const auto evaluate = [&](int j) {
    for (const Sample& smp : by_row[j]) {
      double wa[4], wb[4];
      weights4(smp.fa, smp.i0, wa);
      weights4(smp.fb, smp.j0, wb);
      double u = 0;
      for (int r = 0; r < 4; ++r) {
        const std::vector<double>& line = ring[(smp.j0 + r) % 4];
        u += wb[r] * (wa[0] * line[smp.i0] + wa[1] * line[smp.i0 + 1] +
                      wa[2] * line[smp.i0 + 2] + wa[3] * line[smp.i0 + 3]);
      }
      out.snapshots[smp.k].u[smp.q] = u;
    }
  };
  for (int j = 1; j <= M; ++j) {
    const std::vector<double>& old = ring[(j - 1) % 4];
    std::vector<double>& row = ring[j % 4];
    row[0] = 0;
    for (int i = 1; i <= I; ++i) {
      const double uw = row[i - 1], ue = old[i];
      row[i] = ue + uw - old[i - 1] - k2 * 0.5 * (ue + uw);
      colsum[i] += seg(old[i], row[i], dB2);
    }
    cells += I;
    evaluate(j);
    if (j <= n_res) {
      double back = 0;
      for (int i = 1; i <= j; ++i) back += seg(row[i - 1], row[i], dA);
      const double es = rho * a * (pre[j] + colsum[j] + back);
      const double w = power * j * dt;
      res[j] = (es - w) / std::max(es + w, std::numeric_limits<double>::min());
      if (j <= n_tmax) drift = std::max(drift, std::abs(res[j]));
    }
  }
  // The signed residual at t_e itself, linear between the nodes around it (smooth in Δt²:
  // the output runs extrapolate it, supersonic_output).
  if (n_tmax >= 1) {
    const double th = std::clamp(t_e / dt - n_tmax, 0.0, 1.0);
    out.end_energy_residual = (1 - th) * res[n_tmax] + th * res[n_res];
  } else {
    out.end_energy_residual = res[std::max(1, n_tmax)];
  }

  out.cells = cells;
  out.ended = false;
  out.energy_drift = drift;
  out.wave_momentum_drift = 0;  // not checked for a supersonic load
  out.end.t = t_max;
  out.end.u0 = 0;
  out.end.v = 0;
  out.end.l = x0 + v * t_max;
  out.end.w = v;
  out.min_force = out.max_force = P;
  out.max_deflection = 0;  // the string under the load stays at rest
  ContactRecord c;
  c.start = 0;
  c.end = t_max;
  c.ended = false;
  c.normal_velocity = 0;
  c.tangential_velocity = v;
  c.restitution = 0;
  out.contacts.push_back(c);
  out.contacts_complete = false;
  if (plan.record_trace) {
    // The string's energy there is the load's work (exact; the grid's balance is the drift).
    const int n_t = static_cast<int>(std::floor(t_max / dt * (1 + 1e-12)));
    for (int n = 0; n <= n_t; ++n) {
      const double t = n * dt;
      out.trace.push(t, 0, 0, x0 + v * t, v, P, power * t, 0);
    }
    finish_trace(out.trace, scene, out.end, false);
  }
  require_finite(out.end, "moc");
  return out;
}

}  // namespace stringimpact::characteristics
