// characteristics/moc.cpp — the solver: its traits, the scenes it supports, the work it
// predicts, and the runs it makes (--resolution, or the Richardson levels of --tol); the
// grid of one run is in grid.cpp. See moc.hpp for the scheme.
#include "characteristics/moc.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "characteristics/grid.hpp"
#include "core/numerics/budget.hpp"
#include "core/numerics/levels.hpp"

namespace stringimpact::characteristics {
namespace {

// The stiffest support resolved: the step must resolve 1/h = μ/β, the contact lasts
// ~π/√β μ, so a run costs ~(π√β)² cells per level.
constexpr double kMaxBeta = 1e6;
// The softest support resolved (β > 0): the contact lasts ~1.84/β μ and the force falls by
// ~β² m V0/μ per μ, which below this sinks into the rounding the field carries. Measured
// against analytic (central) and moc's own levels (skew, φ0 = 45°): honest down to 1e-9 (the
// estimate 2–4× the error, but ≥ 1e-4); at 1e-10 the estimate is 3e9 and at 1e-11 a skew
// t* = 81 against ~1.84 with an estimate of 0.018; a skew run at 1e-15 never ended.
constexpr double kMinBeta = 1e-9;
constexpr double kMaxBoundedSlide = 0.9;  // |v2|/a on a string with an end (supports)
// The nearest end resolved, in aμ (8 steps on the way there: 8e6 steps per μ at most).
constexpr double kMinEndDistance = 1e-6;
// Graded steps (step_for): below this β, growing on this scale in μ.
constexpr double kGradedBeta = 0.1;
constexpr double kGrowth = 4.0;
// A first level that fails in its step is retried this many times, each twice as fine.
constexpr int kFirstLevelRetries = 3;
// The largest refinement of the steps near an end (ToleranceSolve::refine_near_end).
constexpr double kMaxRefinement = 4096;

// The time a guided load reaches the fixed end ahead of it (∞: none, or v2 = 0).
double load_reach_time(const Scene& scene) {
  const double v = scene.impactor.tangential_speed, x0 = scene.impactor.position;
  if (v > 0 && scene.string.right_end) return (*scene.string.right_end - x0) / v;
  if (v < 0 && scene.string.left_end) return (x0 - *scene.string.left_end) / -v;
  return std::numeric_limits<double>::infinity();
}


}  // namespace

MocRun moc_run(const Scene& scene, const StepMap& steps, bool record_trace, bool want_snapshots,
               bool first_contact_only, const std::vector<int>& decide, double max_cells) {
  RunPlan plan;
  plan.max_cells = max_cells > 0 ? max_cells : cell_limit(scene);
  plan.decide = decide;
  plan.record_trace = record_trace;
  plan.first_contact_only = first_contact_only;
  if (want_snapshots) {
    plan.snapshot_times = scene.output.snapshot_times;
    plan.snapshot_points = scene.output.snapshot_points;
  }
  return grid_run(scene, steps, plan);
}

MocRun moc_run(const Scene& scene, double dt, bool record_trace, bool want_snapshots,
               bool first_contact_only, const std::vector<int>& decide, double max_cells) {
  StepMap steps;
  steps.dt = dt;
  return moc_run(scene, steps, record_trace, want_snapshots, first_contact_only, decide,
                 max_cells);
}

SolverTraits MocDiscretisation::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary =
      "method of characteristics on a grid fitted to the point, Richardson-extrapolated "
      "(infinite, semi-infinite or fixed-fixed string, any h, any angle, repeated contacts)";
  t.description =
      "method of characteristics on a grid fitted to the point (`characteristics/moc.hpp`); "
      "infinite, semi-infinite and fixed–fixed strings, repeated contacts";
  t.order = 2;
  // With an end; on an infinite string 2, 4, 6, … (moc.hpp, ORDER; settings()).
  t.error_exponents = {2, 3, 4, 5, 6, 7, 8};
  t.resolution_unit = "time steps per μ = m/(2ρa)";
  t.order_note = "2, Richardson-extrapolated";
  // --solver auto: the fastest general solver (bench/bench_solvers compares them); the order
  // does not change with the tolerance.
  t.auto_rank = 10;
  // Reached reliably: --tol 1e-11; 1e-12 is at the rounding floor (settings():
  // rounding_per_step), met on some scenes only (docs/notes/moc.md).
  t.finest_tol = 1e-11;
  // A compliant head ([contact] law = "hertz"), on any string, with its repeated contacts on a
  // string with an end (moc.hpp, COMPLIANT HEAD).
  t.compliant_contact = true;
  // impactor.path = "prescribed" with v2 = 0: the point held at x0 (l′ ≡ 0), rigid or compliant.
  t.prescribed_path = true;
  // The moving-load keys on an infinite string below the wave speed (moc.hpp, MOVING LOADS):
  // a guided point moving at v2, a force P on the point, a massless moving force, a held
  // contact (rigid, or the linear spring); with fixed ends the guided ones (|v2| <= 0.9a), the
  // massless force up to the end it reaches (end_reason "left_span"), the others to a t_max
  // before it.
  t.moving_load = true;
  // No known failures (docs/notes/moc.md: the sliding bounded scene whose estimate covers its
  // error narrowly).
  return t;
}

Support MocDiscretisation::supports(const Scene& scene) const {
  const ImpactorParams& ip = scene.impactor;
  if (!scene.string.infinite() && scene.moving_load()) {
    // With a fixed end (MOVING LOADS, "With fixed ends"): guided loads only, below the wave
    // speed; the massless force, the rigid mass (with or without weight, held or lifting
    // off) and the held linear spring.
    if (!ip.prescribed())
      return Support::no(
          "moc: a moving load on a free path (impactor.force or contact.hold without impactor.path "
          "= \"prescribed\") is solved on an infinite string only; with a fixed end the point "
          "slides under the weight and its reflections (not measured)");
    if (std::abs(ip.tangential_speed) >= scene.string.wave_speed())
      return Support::no(
          "moc: a moving load at or above the wave speed on a string with a fixed end (|v2|/a = " +
          detail::sci(std::abs(ip.tangential_speed) / scene.string.wave_speed()) +
          "): solved on an infinite string only (the Mach wedge; supersonic.cpp)");
    if (scene.contact.compliant() && !scene.contact.hold)
      return Support::no(
          "moc: a compliant head (law = \"hertz\") as a moving load on a string with a fixed end "
          "is solved only held (contact.hold = true, the linear spring: the moving oscillator); "
          "one free to lift off is not measured there");
    const double t_reach = load_reach_time(scene);
    if (t_reach <= scene.run.t_max) {
      if (!ip.massless() && !scene.contact.compliant())
        return Support::no(
            "moc: the guided rigid mass reaches the fixed end at t = " + detail::sci(t_reach) +
            " <= run.t_max: u = 0 at the end, but the mass arrives with its deflection (the "
            "string's slope between them and its force on the mass grow like 1/(distance to the "
            "end); measured: u0 stays near its value, the levels fail within ~0.01 time units "
            "of the end; moc.hpp, MOVING LOADS): the singular case; lower run.t_max below that "
            "time (only the massless force's run stops at the end)");
      if (!ip.massless())
        return Support::no(
            "moc: the held moving oscillator reaches the fixed end at t = " +
            detail::sci(t_reach) +
            " <= run.t_max: its levels converge irregularly as the head nears the end (measured; "
            "not handled yet); lower run.t_max below that time (only the massless force's run "
            "stops at the end, end_reason left_span)");
      for (double ts : scene.output.snapshot_times)
        if (ts > t_reach)
          return Support::no("moc: a snapshot at t = " + detail::sci(ts) +
                             " after the load reaches the fixed end (t = " +
                             detail::sci(t_reach) +
                             "): the run stops there (end_reason left_span)");
    }
  }
  // The massless force above the wave speed on an infinite string: the Mach wedge behind it
  // (supersonic.cpp; MOVING LOADS).
  if (supersonic_load(scene) && !scene.contact.compliant()) return Support::yes();
  if (ip.prescribed() && std::abs(ip.tangential_speed) >= scene.string.wave_speed())
    return Support::no(
        "moc: a prescribed path at or above the wave speed (|tangential_speed|/wave_speed = " +
        detail::sci(std::abs(ip.tangential_speed) / scene.string.wave_speed()) +
        "): the load outruns its own waves and the fitted grid (the point's characteristics "
        "emitted behind it) does not exist; solved for a massless force and a rigid mass set "
        "down at rest (impactor.normal_speed = 0: it rides as the force P on string at rest); "
        "a mass arriving with a normal speed would need an impulse the attached contact has no "
        "law for, and a compliant head (the supersonic oscillator) is not modelled");
  if (std::abs(scene.impactor.tangential_speed) >= scene.string.wave_speed())
    return Support::no("moc: |tangential_speed| must be below the wave speed");
  if (!scene.string.infinite() &&
      std::abs(scene.impactor.tangential_speed) > kMaxBoundedSlide * scene.string.wave_speed())
    return Support::no("moc: on a string with a fixed end, |tangential_speed|/wave_speed = " +
                       detail::sci(std::abs(scene.impactor.tangential_speed) /
                                   scene.string.wave_speed()) +
                       " is above " + detail::sci(kMaxBoundedSlide) +
                       (ip.prescribed() && scene.moving_load()
                            ? ": a guided load that fast is not measured with an end (the gap "
                              "to the end it nears closes by 2v/(a - v) cells a step)"
                            : ": the point slides onto the end or the point step overshoots "
                              "the wave speed there (measured on the conformance grid at phi0 "
                              "= 75 deg; not yet handled)"));
  {
    // The step resolves the distance to the nearer end (8 steps on the way there).
    const double mu = scene.time_unit(), a = scene.string.wave_speed(),
                 x0 = scene.impactor.position;
    double d = std::numeric_limits<double>::infinity();
    if (scene.string.right_end) d = std::min(d, *scene.string.right_end - x0);
    if (scene.string.left_end) d = std::min(d, x0 - *scene.string.left_end);
    if (!(d >= kMinEndDistance * a * mu))
      return Support::no("moc: the nearer fixed end is " + detail::sci(d / (a * mu)) +
                         " a mu from the impact (mu = m/(2 rho a)), closer than moc resolves, " +
                         detail::sci(kMinEndDistance) +
                         " a mu: a point this heavy for the span (m/(2 rho d) > " +
                         detail::sci(1 / kMinEndDistance) + ") needs more than 8e6 steps per mu");
  }
  if (scene.beta() > 0 && scene.beta() < kMinBeta)
    return Support::no("moc: beta = h m/(2 rho a) = " + detail::sci(scene.beta()) +
                       " is below the softest support moc resolves, " + detail::sci(kMinBeta) +
                       " (the contact lasts ~1.84/beta mu and the support's force sinks into "
                       "the rounding: errors above the estimate were measured below it); for a "
                       "central impact use analytic");
  if (!(scene.beta() <= kMaxBeta))
    return Support::no("moc: beta = h m/(2 rho a) = " + detail::sci(scene.beta()) +
                       " is above the largest moc resolves, " + detail::sci(kMaxBeta) +
                       " (the contact, ~pi/sqrt(beta) mu, would need more than 1e10 cells "
                       "at h dt <= 1)");
  return Support::yes();
}

namespace {

// The regular nodes for n steps per μ. With an end, Δt divides the round trip 2d/a to it, so
// that a point at rest sees the reflections arrive on grid nodes (exactly so for a central
// impact, where both ends align). The division count is fixed at the base resolution
// n_base and doubles with n = n_base·2^k, so the levels' steps halve exactly.
// On an infinite string over a soft support (β < kGradedBeta) the steps are graded
// (StepMap): Δσ = μ/n at the start, growing on the scale L = kGrowth μ to 1/(β n) μ = 1/(h n),
// so a long contact costs ~n (ln(τ*/μ) + β τ*/μ) steps instead of n τ*/μ.
// With `refine` (a string with an end, ToleranceSolve::refine_near_end), the stretches refined.
StepMap step_for(const Scene& scene, double mu, double n, double n_base,
                 const std::vector<Refinement>& refine = {}) {
  StepMap m;
  m.dt = mu / n;
  m.refine = refine;
  const double a = scene.string.wave_speed(), x0 = scene.impactor.position;
  double c = std::numeric_limits<double>::infinity();
  if (scene.string.right_end) c = std::min(c, 2 * (*scene.string.right_end - x0) / a);
  if (scene.string.left_end) c = std::min(c, 2 * (x0 - *scene.string.left_end) / a);
  if (!std::isfinite(c)) {
    const double beta_ = scene.beta();
    if (beta_ > 0 && beta_ < kGradedBeta) {
      m.growth_length = kGrowth * mu;
      m.max_ratio = 1 / beta_;
    }
    return m;
  }
  const double k0 = std::ceil(c * n_base / mu - 1e-9);
  m.dt = c / (k0 * (n / n_base));
  return m;
}

// Grid-cell updates of a run over [0, t_run]: at step k the row and the column hold
// min(k, 2d/(a dt)) nodes, d the distance to the end on that side (infinite: k).
double predicted_cells(const Scene& scene, const StepMap& steps, double t_run) {
  const double S = steps.index(t_run), a = scene.string.wave_speed(),
               x0 = scene.impactor.position;
  if (steps.refined()) {
    // The row on a side holds the nodes of the last round trip to its end: sum, over 512
    // stretches of the run, the steps there times the nodes then.
    const auto side = [&](const std::optional<double>& end) {
      const double trip = end ? 2 * std::abs(*end - x0) / a : t_run;
      double sum = 0, k_prev = 0;
      for (int q = 1; q <= 512; ++q) {
        const double t = t_run * q / 512, k = steps.index(t);
        sum += (k - k_prev) * (k - steps.index(std::max(0.0, t - trip)));
        k_prev = k;
      }
      return sum;
    };
    return side(scene.string.right_end) + side(scene.string.left_end);
  }
  const auto side = [&](const std::optional<double>& end) {
    const double w = end ? 2 * std::abs(*end - x0) / (a * steps.dt) : S;
    return S <= w ? 0.5 * S * S : 0.5 * w * w + (S - w) * w;
  };
  return side(scene.string.right_end) + side(scene.string.left_end);
}

// The work of a solve's runs at n steps per μ covering [0, t_run]: `runs` runs of that
// size (a run and its check at half the resolution: 1.25), and the steps of one run.
WorkModel moc_work_model(const Scene& scene, double mu, int n_base, double runs,
                         const std::vector<Refinement>& refine = {}) {
  WorkModel m;
  m.solver = "moc";
  m.unit = "grid-cell updates";
  m.limit = cell_limit(scene);
  const auto map = [&scene, mu, n_base, refine](double n) {
    return step_for(scene, mu, n, n_base > 0 ? n_base : n, refine);
  };
  m.work = [&scene, runs, map](double n, double t_run) {
    return runs * predicted_cells(scene, map(n), t_run);
  };
  m.steps = [map](double n, double t_run) { return map(n).index(t_run); };
  m.max_steps = static_cast<double>(kMaxSteps);
  return m;
}

// The coarsest level of --tol: resolve μ, the support period and the short contact of a
// stiff support (τ* ≈ π/√β), and with an end the distance to it (at least 8 steps on the
// way there).
int first_level(const Scene& scene, double mu) {
  const double beta_ = scene.beta();
  const double scale_tau = std::min({1.0, beta_ > 0 ? 1.0 / beta_ : 1.0,
                                     beta_ > 0 ? std::numbers::pi / std::sqrt(beta_) : 1.0});
  // A stiff support (beta >= 100): 4 steps per 1/h at the coarsest level are enough to start
  // the table, from beta = 1000 2 (central impact against analytic within the estimate at
  // every --tol; docs/notes/moc.md).
  double per_scale = beta_ >= 1000 ? 2.0 : beta_ >= 100 ? 4.0 : 8.0;
  // A rigid point (no compliant head, no moving load) on the infinite string below beta = 1000
  // starts coarser, at 5 steps a time scale (2.5 in 1/h from beta = 100): the rate estimate
  // waits for four levels (core/numerics/levels.hpp), and from 8 steps those four ran further
  // than the tolerance asked. Measured (scripts/work-saved.py: the honesty references and three
  // default-scene variants at --tol 1e-4 ... 1e-10) against 8: cells 1.8x fewer at 1e-4, 1.2x at
  // 1e-6, 1.1x at 1e-8, the same at 1e-9 and 1e-10; the median estimate/error on the
  // references 4.7 -> 2.2 (honesty test), at most 4.7 at every --tol. Started at 4 the cells
  // were 3x fewer at 1e-4, but the median estimate/error rose to 13 at 1e-4 ... 1e-6. The
  // others keep 8: started at 4 their estimates fell below their errors (the moving force's
  // 2.30e-11 against 2.96e-11, MocMovingForce; on ends, the random family's scene 29:
  // 1.90e-7 against 2.47e-7, moc_bounded_family).
  if (beta_ < 1000 && scene.string.infinite() && !scene.contact.compliant() &&
      !scene.moving_load())
    per_scale *= 5.0 / 8.0;
  // Rounded up, but not for the last ulps: a mass 1 ulp off the default scene's (β = 1 +
  // 1e-16) took the levels from 8, 12, … to 10, 15, … and --tol 1e-12 from met at 64 steps
  // per μ (estimate 8.1e-13) to not met at 80 (1.02e-12).
  const auto up = [](double x) { return static_cast<int>(std::ceil(x * (1 - 1e-12))); };
  int n_start = std::max(4, up(per_scale / scale_tau));
  // A compliant head: eight steps over its own time scale δ_m/v1, δ_m = ((p + 1) m v1²/(2K))^
  // (1/(p+1)) the compression that stops it against a wall (as integral).
  if (scene.contact.compliant()) {
    const double v1 = scene.impactor.normal_speed;
    const double need = std::ceil(8.0 * mu * v1 / head_stop_compression(scene));
    if (std::isfinite(need) && need > n_start) n_start = need < 1e7 ? static_cast<int>(need) : 10'000'000;
    // A moving load (a head set down at rest, v1 = 0, or held): eight steps a radian of the
    // head's own oscillation, ω0 = √(K/m) (p = 1; δ_m's scale otherwise).
    if (scene.moving_load() && scene.impactor.mass > 0) {
      const double w0 = std::sqrt(scene.contact.stiffness / scene.impactor.mass);
      const double need_w = std::ceil(8.0 * mu * w0 * (1 - 1e-12));
      if (std::isfinite(need_w) && need_w > n_start)
        n_start = need_w < 1e7 ? static_cast<int>(need_w) : 10'000'000;
    }
  }
  {
    const double a = scene.string.wave_speed(), x0 = scene.impactor.position;
    double d = std::numeric_limits<double>::infinity();
    if (scene.string.right_end) d = std::min(d, *scene.string.right_end - x0);
    if (scene.string.left_end) d = std::min(d, x0 - *scene.string.left_end);
    if (std::isfinite(d)) n_start = std::max(n_start, up(8 * mu * a / d));
    // A guided load reaching an end before t_max: the run stops kReachCells cells before it
    // and extrapolates the state to the end over kReachCells (a − |v|)/(2|v|) steps; those stay
    // within kReachSpan time units (grid.hpp; measured: irregular levels above it at v/a = 0.2).
    // Reaching it just after t_max: those steps stay within half the time left after t_max.
    const double v = std::abs(scene.impactor.tangential_speed);
    if (scene.impactor.prescribed() && scene.moving_load() && v > 0 && v < a) {
      const double tr = load_reach_time(scene), reach = kReachCells * (a - v) / (2 * v);
      if (tr <= scene.run.t_max)
        n_start = std::max(n_start, up(reach / kReachSpan));
      else if (std::isfinite(tr))
        n_start = std::max(
            n_start, up(std::min(1e7, 2 * reach * mu / (tr - scene.run.t_max))));
    }
  }
  return n_start;
}

// Between the lower bound and the limit, a probe at a quarter of the resolution, on a
// sixteenth of the budget, measures the first level's work before it runs (a skew or
// bounded contact can last several times the bound). Throws if the first level would not fit.
void probe_first_level(const Scene& scene, double mu, int n_start, double t_lb) {
  const double limit = cell_limit(scene);
  if (!(n_start >= 8 && moc_work_model(scene, mu, n_start, 1).work(n_start, t_lb) > limit / 16))
    return;
  const int n_probe = n_start / 4;
  const double budget = limit / 16;
  double probe = 2 * budget;
  double t_probe = 0;
  try {
    const MocRun r = moc_run(scene, step_for(scene, mu, n_probe, n_start), false, false, true,
                             {}, budget);
    probe = static_cast<double>(r.cells);
    t_probe = r.end.t;
  } catch (const SolverError&) {
    // Over its budget, or the probe's coarse step failed: judge by the budget alone.
  }
  if (16 * probe > limit)
    throw SolverError(
        "moc: refused before the first level: a probe at " + std::to_string(n_probe) +
        " steps per mu " +
        (t_probe > 0 ? "ended its contact at t = " + detail::sci(t_probe) + " mu and needed " +
                           detail::sci(probe)
                     : "ran past its budget of " + detail::sci(budget)) +
        " grid-cell updates, so the coarsest level (" + std::to_string(n_start) +
        " steps per mu) needs ~" + detail::sci(16 * probe) + ", over the limit of " +
        detail::sci(limit) + ", whatever --tol; lower run.t_max");
}

}  // namespace

// The solve's context (core/numerics/driver.hpp, SolveContext): the step map, the fronts'
// decisions and the levels' records that the driver's runs leave here. --resolution N runs the
// same map at N/2 (its check, first, on a fifth of the budget) and at N; --tol sizes and probes
// the first level (preflight), refines the steps near an end or starts finer when a first level
// fails (retry), redecides the fronts near a critical mass ratio from the extrapolated force
// (revise), extrapolates the later contacts over the levels (side_estimate) and the end's
// balance residuals on an infinite string (finish).
class MocState {
 public:
  MocState(const Scene& scene, const SolverOptions& opt, LevelSettings& set)
      : scene(scene),
        opt(opt),
        set(set),
        mu(scene.time_unit()),
        V0(scene.impactor.speed()),
        bounded(!scene.string.infinite()),
        all(bounded && !opt.first_contact_only),
        fit_end(scene.contact.compliant() && !bounded &&
                std::abs(scene.contact.exponent - std::round(scene.contact.exponent)) > 1e-12) {}

  RunResult run(const RunRequest& req);
  WorkModel work_model() const {
    // --resolution N: the map at N itself (step_for(N, N)); --tol: the map of the first level.
    return opt.resolution ? moc_work_model(scene, mu, 0, 1)
                          : moc_work_model(scene, mu, set.n_start, 1, stretches());
  }
  void preflight() {
    probe_first_level(scene, mu, set.n_start, run_length_lower_bound(scene, opt.record_trace));
  }
  void begin_levels() {
    if (fit_end && !(t_ref > 0)) probe_end();
    per_level.clear();
    fronts.clear();
    balances.clear();
    // A compliant head: no kicks (the force does not jump where a front arrives).
    // A guided point (l' fixed): no slide for a front to kick.
    if (bounded && !fronts_placed && !scene.contact.compliant() && !scene.impactor.prescribed())
      refine_after_fronts();
  }
  bool retry(const SolverError& e, LevelSettings& s);
  long long retry_work() {
    const long long w = failed_cells;
    failed_cells = 0;
    return w;
  }
  bool revise(const LevelSummary& sum) {
    n_best = sum.n;
    if (fit_end) return refit_end(sum);
    return bounded && redecide();
  }
  std::optional<double> side_estimate(int n) {
    if (!all) return std::nullopt;
    return later(n);
  }
  void side_accept(const RunResult&) {
    fin.energy_drift = side.energy_drift;
    fin.wave_momentum_drift = side.wave_momentum_drift;
    fin.contacts_complete = side.contacts_complete;
    fin.later_failure = side.later_failure;
  }
  void finish(const LevelSummary* sum, Outcome& o);
  std::string method_note() const;

 private:
  StepMap steps_at(int n) const {
    StepMap m = step_for(scene, mu, n, set.n_start, stretches());
    if (t_ref > 0) {
      // A compliant head with a non-integer p: the end t* on a node (COMPLIANT HEAD, moc.hpp):
      // σ(t_ref) = k n Δσ, k the whole number of μ nearest σ(t_ref).
      const double sig = m.index(t_ref) * m.dt;
      const double k = std::max(1.0, std::round(sig / mu));
      m.dt = sig / (k * n);
    }
    return m;
  }
  void probe_end();
  bool refit_end(const LevelSummary& sum);
  // The map's stretches: those near an end, then those after the kicks.
  std::vector<Refinement> stretches() const {
    std::vector<Refinement> all_ = near_end;
    all_.insert(all_.end(), kicks.begin(), kicks.end());
    return all_;
  }
  RunResult halving_run(const RunRequest& req);
  RunResult supersonic_output(const RunRequest& req, StepMap steps);
  bool refine_near_end(const EndGapError& e);
  void refine_after_fronts();
  bool redecide();
  double later(int n_best);
  void extrapolate_balance(const LevelSummary& sum);
  void head_summary(const LevelSummary* sum, Outcome& o) const;
  // The answer's level among `balances` (the last of the summary's n where --tol ran levels);
  // -1: none.
  int answer_balance(const LevelSummary* sum) const;
  // Two quantities of a level, q(balance), extrapolated over (at most four of) the levels of
  // the answer like the answer itself; nullopt without a summary or with fewer than two levels.
  template <class Q>
  std::optional<std::array<double, 2>> extrapolated(const LevelSummary* sum, Q q) const;

  const Scene& scene;
  const SolverOptions& opt;
  LevelSettings& set;
  const double mu, V0;
  const bool bounded;
  // On a bounded string every level follows all the contacts, so that the later ones are
  // extrapolated too; the stopping rule looks at the first.
  const bool all;
  MocRun fin;   // the finest run: its contacts, diagnostics
  MocRun side;  // the last side level
  int n_best = 0;
  // A supersonic load's output runs (supersonic_output): the steps per time unit of the run
  // handed over, the wake's estimate there (relative to max |u|; NaN: no snapshots), and
  // whether both it and the energy drift met the tolerance.
  double super_n = 0, super_field = std::numeric_limits<double>::quiet_NaN();
  bool super_met = true;
  long long coarse_cells = 0;  // --resolution: the check's
  long long failed_cells = 0;  // the runs a refinement near an end restarted
  int retries = 0;             // first levels retried twice as fine
  std::vector<std::pair<int, std::vector<ContactRecord>>> per_level;
  std::vector<std::pair<int, std::vector<FrontArrival>>> fronts;
  // Per level (this pass): resolution, ended, event class, the end's balance residuals.
  struct EndBalance {
    int n;
    bool ended;
    int event_class;
    double energy, momentum;
    double max_force = 0, max_compression = 0, energy_lost = 0;  // a compliant head
    double min_force = 0, load_max_force = 0, max_deflection = 0;  // a moving load
  };
  std::vector<EndBalance> balances;
  // Near a critical mass ratio the force just before a reflection arrives is close to
  // zero, and each level decides from its own force whether the contact ends there. The
  // decision is made instead from the force extrapolated over the levels, and the levels
  // are run again with it imposed, so that they all follow the same branch.
  std::vector<int> decide;
  // Where the point comes within two cells of an end (EndGapError), the steps are refined
  // there (StepMap::refine), the same at every level; and after the fronts that kick the point
  // (refine_after_fronts, placed once, again after a new stretch near an end). The probes'
  // cells are counted in the first level's work.
  std::vector<Refinement> near_end, kicks;
  bool fronts_placed = false;
  long long probe_cells = 0;
  // A compliant head with a non-integer p (infinite string): the levels' steps put the node
  // k n at t_ref, the end's estimate (probe_end, refit_end); 0: not fitted.
  const bool fit_end;
  double t_ref = 0;
  int refits = 0;
};

// The end of a compliant contact with a non-integer p is singular (F ~ (t* − t)^p): off the
// grid its offset from the last node enters the error at O(Δt^(p+1)), irregularly in Δt. The
// levels therefore land a node on t_ref, first from two probes at the first level's
// resolution and twice it (Richardson, order 2).
void MocState::probe_end() {
  try {
    const MocRun r1 = moc_run(scene, step_for(scene, mu, set.n_start, set.n_start), false,
                              false, true, {}, cell_limit(scene) / 64);
    const MocRun r2 = moc_run(scene, step_for(scene, mu, 2 * set.n_start, set.n_start), false,
                              false, true, {}, cell_limit(scene) / 16);
    probe_cells += r1.cells + r2.cells;
    if (r1.ended && r2.ended) t_ref = r2.end.t + (r2.end.t - r1.end.t) / 3;
  } catch (const SolverError&) {
    // The levels meet the same failure and handle it.
  }
}

// After the levels: if the answer's t* lies off the node aimed at by more than 1e-3 of the
// best level's step, aim at it and run the levels again (the driver's passes bound this).
bool MocState::refit_end(const LevelSummary& sum) {
  if (!(t_ref > 0) || !sum.ended || !std::isfinite(sum.best.t) || !(sum.best.t > 0)) return false;
  const double step = steps_at(sum.n).step_at(t_ref);
  if (std::abs(sum.best.t - t_ref) <= 1e-3 * step || refits >= 3) return false;
  t_ref = sum.best.t;
  ++refits;
  return true;
}

namespace {

RunResult as_result(const MocRun& r, const StepMap& steps) {
  RunResult out;
  out.ended = r.ended;
  out.end = r.end;
  out.work = r.cells;
  out.steps = steps.index(r.end.t);
  out.event_class = r.event_class;
  out.floor = r.end_rounding;
  return out;
}

// The trace and snapshots leave through the observer.
void hand_over(MocRun& r, RunObserver& obs) {
  if (obs.wants_trace()) obs.points(std::move(r.trace));
  if (!obs.field_times().empty()) obs.fields(std::move(r.snapshots));
}

}  // namespace

// --resolution N: the check at N/2 (the same map, twice the step) first, on a fifth of the
// budget: its work, times four, is the run at N's (steps and cells per step both double),
// known before that run starts.
RunResult MocState::halving_run(const RunRequest& req) {
  const int N = req.role == RunRole::check ? req.fine_n : req.n;
  const StepMap steps = step_for(scene, mu, N, N);
  const double limit = cell_limit(scene);
  if (req.role == RunRole::check) {
    StepMap coarse_steps = steps;
    coarse_steps.dt *= 2;
    const MocRun coarse = moc_run(scene, coarse_steps, false, false, true, {}, 0.2 * limit);
    coarse_cells = coarse.cells;
    RunResult out = as_result(coarse, coarse_steps);
    out.resolution = N / 2.0;
    return out;
  }
  const double predicted = 4.0 * static_cast<double>(coarse_cells);
  if (predicted > 0.8 * limit) {
    const double fit = N * std::sqrt(limit / (5.0 * static_cast<double>(coarse_cells)));
    throw SolverError("moc: refused: the run at --resolution " + std::to_string(N) + " needs ~" +
                      detail::sci(predicted) + " grid-cell updates (measured at " +
                      std::to_string(N / 2) + "), over the limit of " + detail::sci(limit) +
                      "; the largest --resolution that fits is about " +
                      std::to_string(static_cast<long long>(fit)));
  }
  const bool trace = req.observer.wants_trace(), snaps = !req.observer.field_times().empty();
  fin = moc_run(scene, steps, trace, snaps, false, {},
                limit - static_cast<double>(coarse_cells));
  hand_over(fin, req.observer);
  return as_result(fin, steps);
}

RunResult MocState::run(const RunRequest& req) {
  if (req.role == RunRole::check || req.role == RunRole::answer) {
    try {
      return halving_run(req);
    } catch (const EndGapError& e) {
      throw SolverError(std::string(e.what()) +
                        " (--resolution steps uniformly; --tol refines the steps near the end)");
    }
  }
  const StepMap steps = steps_at(req.n);
  if (req.role == RunRole::level) {
    fin = moc_run(scene, steps, false, false, !all, decide);
    fin.cells += probe_cells;
    probe_cells = 0;
    if (all) per_level.emplace_back(req.n, fin.contacts);
    fronts.emplace_back(req.n, fin.fronts);
    balances.push_back({req.n, fin.ended, fin.event_class, fin.end_energy_residual,
                        fin.end_momentum_residual, fin.max_force, fin.max_compression,
                        fin.energy_lost, fin.min_force, fin.max_force, fin.max_deflection});
    return as_result(fin, steps);
  }
  if (req.role == RunRole::side) {
    side = moc_run(scene, steps, false, false, false, decide);
    per_level.emplace_back(req.n, side.contacts);
    return as_result(side, steps);
  }
  if (supersonic_load(scene)) return supersonic_output(req, steps);
  // The output rerun at the best level (the trace, the snapshots and the diagnostics); the
  // later contacts stay those extrapolated over the levels.
  const bool trace = req.observer.wants_trace(), snaps = !req.observer.field_times().empty();
  MocRun tr = moc_run(scene, steps, trace, snaps, opt.first_contact_only, decide);
  hand_over(tr, req.observer);
  if (!all) {
    fin.contacts = std::move(tr.contacts);
    fin.contacts_complete = tr.contacts_complete;
  }
  fin.energy_drift = tr.energy_drift;
  fin.wave_momentum_drift = tr.wave_momentum_drift;
  fin.min_force = tr.min_force;
  fin.max_deflection = tr.max_deflection;
  if (!scene.contact.compliant()) fin.max_force = tr.max_force;
  return as_result(tr, steps);
}

// A supersonic massless load (supersonic.cpp): the record at t_max is exact on every level
// (u = 0 under the load), so the levels stop at once; what carries the error is the wake (the
// snapshots) and the energy balance. The output runs halve the step from the best level's:
// with three runs at Δt, Δt/2, Δt/4 the snapshots are Richardson-extrapolated twice over
// pairs (order 2: R = (4 u_fine − u_coarse)/3), the finer pair's R handed over, its estimate
// |R(Δt/2, Δt/4) − R(Δt, Δt/2)|/4 relative to max |u| (R's error falls like Δt⁴, so 15× R2's
// error; measured 6.6× at v/a = 1.05), halving again until that is within the tolerance or the next run would pass a tenth of the
// solve's cell limit (then said in the note). The energy residual (at 2 t_max/(1 + |v|/a)) is
// extrapolated over the three runs alike (exponents 2, 4); the trace is the finest run's.
RunResult MocState::supersonic_output(const RunRequest& req, StepMap steps) {
  const bool trace = req.observer.wants_trace(), snaps = !req.observer.field_times().empty();
  const double tol = opt.effective_tol();
  std::vector<MocRun> r;
  double used = 0;
  const auto add = [&] {
    r.push_back(moc_run(scene, steps, trace, snaps, true));
    used += static_cast<double>(r.back().cells);
    steps.dt /= 2;
  };
  add();
  add();
  add();
  std::vector<Snapshot> best;
  double field = std::numeric_limits<double>::quiet_NaN();
  bool met = !snaps;
  for (;;) {
    const std::size_t c = r.size() - 3;
    if (snaps) {
      best = r[c + 2].snapshots;
      double d = 0, sc = std::numeric_limits<double>::min();
      for (std::size_t k = 0; k < best.size(); ++k)
        for (std::size_t q = 0; q < best[k].u.size(); ++q) {
          const double u0 = r[c].snapshots[k].u[q], u1 = r[c + 1].snapshots[k].u[q],
                       u2 = r[c + 2].snapshots[k].u[q];
          const double R1 = (4 * u1 - u0) / 3, R2 = (4 * u2 - u1) / 3;
          best[k].u[q] = R2;
          d = std::max(d, std::abs(R2 - R1));
          sc = std::max(sc, std::abs(u2));
        }
      // R's error falls like Δt⁴ (the cells' expansion in Δt², Δt⁴, …; the cubic
      // interpolation's Δt⁴), so |R2 − R1| would be ~15× R2's error; measured as low as 6.6×
      // (v/a = 1.05): /4.
      field = d / sc / 4;
      met = field <= tol;
    }
    if (met || used + 4.0 * static_cast<double>(r.back().cells) > 0.1 * cell_limit(scene)) break;
    add();
  }
  const std::size_t c = r.size() - 3;
  const double e0 = r[c].end_energy_residual, e1 = r[c + 1].end_energy_residual,
               e2 = r[c + 2].end_energy_residual;
  const double E1 = (4 * e1 - e0) / 3, E2 = (4 * e2 - e1) / 3, E = (16 * E2 - E1) / 15;
  MocRun out = std::move(r.back());
  steps.dt *= 2;  // the finest run's
  super_n = mu / steps.dt;
  super_field = field;
  super_met = met;
  out.cells = static_cast<long long>(used);
  if (snaps) out.snapshots = std::move(best);
  hand_over(out, req.observer);
  fin.energy_drift = std::isfinite(E) ? std::abs(E) : out.energy_drift;
  fin.wave_momentum_drift = out.wave_momentum_drift;
  fin.min_force = out.min_force;
  fin.max_force = out.max_force;
  fin.max_deflection = out.max_deflection;
  return as_result(out, steps);
}

// A level failed before any estimate. Within two cells of an end: refine the steps there
// (refine_near_end). Otherwise (an overshoot past the wave speed that a finer grid resolves):
// start the levels twice as fine, at most kFirstLevelRetries times, within the work limit.
bool MocState::retry(const SolverError& e, LevelSettings& s) {
  if (const auto* gap = dynamic_cast<const EndGapError*>(&e)) {
    failed_cells = gap->cells;
    if (refine_near_end(*gap)) return true;
    if (near_end.empty()) return false;
    throw SolverError(std::string(e.what()) + ", even with the steps refined " +
                      detail::sci(near_end.back().R) +
                      " times there (the most moc refines): the point comes closer to "
                      "the end than it resolves, or reaches it");
  }
  const std::string what = e.what();
  if (!fronts.empty() || retries >= kFirstLevelRetries ||
      what.find("refused") != std::string::npos || what.find("budget") != std::string::npos)
    return false;
  ++retries;
  s.n_start *= 2;
  refuse_over_work(scene, opt, moc_work_model(scene, mu, s.n_start, 1, stretches()),
                   s.n_start, run_length_lower_bound(scene, opt.record_trace));
  if (s.progress)
    std::fprintf(stderr, "moc: the first level failed (%s); starting at resolution %d\n",
                 what.c_str(), s.n_start);
  return true;
}

// A level came within two grid cells of an end at e.t, before any estimate (the point sliding
// close to the end, where its own fronts come back ever faster). The k-th call (k = 0, 1, …)
// adds the stretch e.t ± 0.2μ/4^k, edges half that wide, with steps 4^(k+1)× smaller: each
// failure comes closer to the turn, where the gap is smaller, so the stretches narrow onto it.
// False when the stretch would pass kMaxRefinement (a turn closer to the end than that
// resolves, or a point that reaches it); throws (a refusal) past the levels' work limit.
bool MocState::refine_near_end(const EndGapError& e) {
  const double k = static_cast<double>(near_end.size());
  const double D = 0.2 * mu * std::pow(0.25, k), R = std::pow(4.0, k + 1);
  if (R > kMaxRefinement) return false;
  near_end.push_back(Refinement{e.t - D, e.t + D, 0.5 * D, R});
  // The kicks are measured again on the new map (their probes may have met the same gap).
  kicks.clear();
  fronts_placed = false;
  // The coarsest levels do not resolve the stretches' edges: three levels in a row without
  // improvement before the levels stop.
  set.patience = 3;
  refuse_over_work(scene, opt, moc_work_model(scene, mu, set.n_start, 1, stretches()),
                   set.n_start, run_length_lower_bound(scene, opt.record_trace));
  if (set.progress)
    std::fprintf(stderr,
                 "moc: the point came within two cells of an end at t = %.6g mu; steps refined "
                 "%g times more over [%.6g, %.6g] mu\n",
                 e.t, near_end.back().R, near_end.back().t1, near_end.back().t2);
  return true;
}

namespace {

// A kick: a front reaching the point in contact (or the point landing on the string again)
// that makes the force jump and then relax fast. Measured on a probe's trace: the force just
// before the arrival, just after it, and `span` later (or at the contact's end); τ is the time
// the force takes to come within 1/e of the later value, returned.
std::optional<double> kick_tau(const Trace& tr, double ta, double span, double slide_scale) {
  const auto& t = tr.t;
  const auto& f = tr.contact_force;
  const std::size_t i0 = std::upper_bound(t.begin(), t.end(), ta * (1 + 1e-12)) - t.begin();
  if (i0 == 0 || i0 + 1 >= t.size()) return std::nullopt;
  std::size_t ib = i0;
  while (ib + 1 < t.size() && t[ib] < ta + span && f[ib + 1] > 0) ++ib;
  const double before = f[i0 - 1], after = f[i0], later = f[ib];
  // A jump of at least half the forces around it that moves the point along the string: the
  // fast part is the slide (l'' = −u0''⟨u_x⟩), and a coarse probe smears the force's peak but
  // not the change in l'. On a point that does not slide (a central impact, whose fronts
  // arrive on nodes) a jump is no transient to resolve.
  const double jump = std::abs(after - before);
  const double slides = std::abs(tr.l_dot[ib] - tr.l_dot[i0 - 1]);
  if (!(jump > 0.5 * std::max(std::abs(before), std::abs(later))) || !(slides > slide_scale))
    return std::nullopt;
  std::size_t k = i0;
  while (k < ib && std::abs(f[k] - later) > std::abs(after - later) / std::numbers::e) ++k;
  return std::max(t[k] - ta, 0.0);
}

}  // namespace

// A front reaching a sliding point can kick it: where the front comes back Doppler-compressed
// off a near end, the force jumps (27-fold, to 30 m V0/μ, on a family scene) and relaxes on
// ~0.002 μ, and a uniform grid resolves that only at resolutions where its error no longer
// expands smoothly (docs/notes/moc.md). The kicks (in every contact followed, and the later
// contacts' starts) get stretches of finer steps, R times, with R chosen so that the first level puts kKickSteps steps into the relaxation
// time τ, over [t − 2τ, t + 12τ] (edges τ wide): fixed for the solve, like the stretches near
// an end, so that the levels' error expands smoothly in Δσ again. τ is measured on probes at
// the first level's resolution: a kick the probe does not resolve (τ under kKickSteps local
// steps) gets 8× finer steps and the next probe measures again, at most kKickPasses probes.
void MocState::refine_after_fronts() {
  fronts_placed = true;
  constexpr int kKickPasses = 6;
  constexpr double kKickSteps = 4;
  const double dsig = mu / set.n_start;
  std::vector<double> R, tau;  // per front, in the probes' order
  std::vector<bool> final_;
  for (int pass = 0; pass < kKickPasses; ++pass) {
    MocRun p;
    const StepMap steps = steps_at(set.n_start);
    try {
      p = moc_run(scene, steps, true, false, !all, decide, cell_limit(scene) / 64);
    } catch (const SolverError&) {
      break;  // the levels meet the same failure and handle it
    }
    probe_cells += p.cells;
    // The candidates: the fronts reaching the point in contact, and the later contacts'
    // starts (the point lands on the string again: the force jumps from zero).
    std::vector<double> at = p.arrivals;
    for (std::size_t k = 1; k < p.contacts.size(); ++k) at.push_back(p.contacts[k].start);
    std::sort(at.begin(), at.end());
    if (R.size() != at.size()) {
      R.assign(at.size(), 1);
      tau.assign(at.size(), 0);
      final_.assign(at.size(), false);
    }
    bool changed = false;
    for (std::size_t i = 0; i < at.size(); ++i) {
      if (final_[i]) continue;
      const double ta = at[i];
      const auto tau_k = kick_tau(p.trace, ta, 0.05 * mu, 0.01 * scene.string.wave_speed());
      if (!tau_k) {  // no kick (a coarser probe may have seen one): no stretch
        changed = changed || R[i] != 1;
        R[i] = 1;
        final_[i] = true;
        continue;
      }
      const double h = steps.step_at(ta);
      double Rn;
      if (*tau_k < kKickSteps * h) {
        Rn = std::min(R[i] * 8, kMaxRefinement);  // not resolved: finer, and measure again
        tau[i] = std::max(*tau_k, h);
        if (Rn == R[i]) final_[i] = true;
      } else {
        Rn = std::clamp(std::exp2(std::ceil(std::log2(kKickSteps * dsig / *tau_k))), 1.0,
                        kMaxRefinement);
        tau[i] = *tau_k;
        final_[i] = true;
      }
      changed = changed || Rn != R[i];
      R[i] = Rn;
    }
    // The stretches: one a kick, merged where they overlap (the larger R).
    std::vector<Refinement> add;
    for (std::size_t i = 0; i < R.size(); ++i) {
      if (R[i] <= 1) continue;
      const double ta = at[i];
      Refinement r{ta - 2 * tau[i], ta + 12 * tau[i], tau[i], R[i]};
      if (!add.empty() && r.t1 <= add.back().t2) {
        add.back().t2 = std::max(add.back().t2, r.t2);
        add.back().R = std::max(add.back().R, r.R);
        add.back().s = std::min(add.back().s, r.s);
      } else {
        add.push_back(r);
      }
    }
    kicks = std::move(add);
    if (!changed) break;
  }
  // A kicked map's coarse levels do not resolve the kicks' stretches: one more level before the
  // levels may stop (patience), and an estimate of at least a quarter of the last two levels'
  // raw distance (raw_floor). Their error carries a part that is not smooth in the step and
  // shows only at finer levels: the raw distances' ratios wobble by up to a quarter there
  // (3.11 and 3.22 against 4), and tables that agreed to 2.4e-8 and 5.8e-8 were 4.2e-7 and
  // 1.5e-6 off, 0.08 and 0.03 of their raw distance (docs/notes/moc.md).
  if (!kicks.empty()) {
    set.patience = 3;
    set.raw_floor = 0.25;
  }
  // Within the levels' work limit, or not at all.
  const WorkModel wm = moc_work_model(scene, mu, set.n_start, 1, stretches());
  try {
    refuse_over_work(scene, opt, wm, set.n_start,
                     run_length_lower_bound(scene, opt.record_trace));
  } catch (const SolverError&) {
    kicks.clear();
  }
}

// The fronts reaching the point in the first contact: decide from the force before each,
// extrapolated over the levels, whether the contact ends there. True if the levels must be
// run again with the new decision imposed.
bool MocState::redecide() {
  const double f_noise = 1e-12 * 2 * scene.string.density * scene.string.wave_speed() * V0;
  const std::vector<FrontArrival>* best = nullptr;
  for (const auto& [n, f] : fronts)
    if (n == n_best) best = &f;
  if (!best) return false;
  int target = -1, actual = -1;
  for (std::size_t i = 0; i < best->size(); ++i) {
    if ((*best)[i].ended && actual < 0) actual = static_cast<int>(i);
    Extrapolation<1> tab(set.exponents);
    for (const auto& [n, f] : fronts)
      if (n <= n_best && f.size() > i && std::abs(f[i].t - (*best)[i].t) < 1e-9 * (1 + f[i].t))
        tab.add(1.0 / n, {f[i].force_before});
    const double F = tab.size() >= 2 ? tab.best()[0] : (*best)[i].force_before;
    if (F <= -f_noise && target < 0) target = static_cast<int>(i);
  }
  if (target == actual) return false;
  std::vector<int> next;
  if (target >= 0) {
    next.assign(target + 1, 0);
    next[target] = 1;
  } else {
    next.assign(actual + 1, 0);
  }
  if (next == decide) return false;
  decide = std::move(next);
  return true;
}

// The later contacts: extrapolated over the finest levels up to n_best that agree on the
// sequence of contacts, into fin.contacts; returns the worst estimate.
double MocState::later(int n_last) {
  std::vector<const std::vector<ContactRecord>*> use;
  const std::vector<ContactRecord>* ref = nullptr;
  std::vector<int> ns;
  for (auto it = per_level.rbegin(); it != per_level.rend(); ++it) {
    if (it->first > n_last) continue;
    if (!ref) ref = &it->second;
    const auto& c = it->second;
    bool same = c.size() == ref->size();
    for (std::size_t k = 0; same && k < c.size(); ++k) same = c[k].ended == (*ref)[k].ended;
    if (!same || use.size() == 6) break;
    use.push_back(&c);
    ns.push_back(it->first);
  }
  double worst = 0;
  if (!ref) return worst;
  fin.contacts = *ref;
  for (std::size_t k = 1; k < ref->size(); ++k) {
    ContactRecord& c = fin.contacts[k];
    if (use.size() < 2) {
      c.error_estimate = std::numeric_limits<double>::infinity();
      worst = c.error_estimate;
      continue;
    }
    Extrapolation<4> tab(set.exponents);
    for (std::size_t q = use.size(); q-- > 0;) {
      const ContactRecord& r = (*use[q])[k];
      tab.add(1.0 / ns[q], {r.start, r.end, r.normal_velocity, r.tangential_velocity});
    }
    const auto bst = tab.best(), e = tab.error();
    c.start = bst[0]; c.end = bst[1]; c.normal_velocity = bst[2]; c.tangential_velocity = bst[3];
    c.restitution = (bst[2] * bst[2] + bst[3] * bst[3]) / (V0 * V0);
    const double ts = std::max(c.end, mu * 1e-3);
    c.error_estimate = std::max({e[0] / ts, e[1] / ts, e[2] / V0, e[3] / V0}) *
                       (use.size() <= 3 ? set.short_table_factor : 1.0);
    worst = std::max(worst, c.error_estimate);
  }
  return worst;
}

// On an infinite string the drifts reported are the balance residuals at the end of the
// contact extrapolated over the levels of the answer (at most three, the finest the best
// level's), like integral's: the finest level alone is coarse where the answer is
// extrapolated. They are left as the finest run's where a level has no residual at an end
// (t_max, or an end at a front), or the levels differ in their events.
void MocState::extrapolate_balance(const LevelSummary& sum) {
  if (bounded) return;
  std::vector<int> ns;
  for (const EndBalance& b : balances) ns.push_back(b.n);
  const auto best = extrapolate_residuals(
      ns, sum.n, std::min(sum.levels, 3), set.exponents,
      [&](int k, int last) -> std::optional<std::array<double, 2>> {
        const EndBalance& b = balances[k];
        if (!b.ended || b.event_class != balances[last].event_class ||
            !std::isfinite(b.energy) || !std::isfinite(b.momentum))
          return std::nullopt;
        return std::array<double, 2>{b.energy, b.momentum};
      });
  if (!best) return;
  fin.energy_drift = std::abs((*best)[0]);
  fin.wave_momentum_drift = std::abs((*best)[1]);
}

// The finest run's contacts (the first one the summary's) and diagnostics.
void MocState::finish(const LevelSummary* sum, Outcome& o) {
  if (sum) {
    n_best = sum->n;
    extrapolate_balance(*sum);
  }
  // A guided load that reached a fixed end: the run stopped there (MOVING LOADS).
  if (fin.left_span && o.contact.ended) o.contact.end_reason = "left_span";
  if (bounded && !fin.contacts.empty()) set_contacts(o, fin.contacts, fin.contacts_complete);
  o.contacts_note = fin.later_failure.empty()
                        ? ""
                        : "the contacts after the first stop at one moc could not follow: " +
                              fin.later_failure;
  o.diagnostics.energy_drift = fin.energy_drift;
  o.diagnostics.wave_momentum_drift = fin.wave_momentum_drift;
  if (scene.contact.compliant()) head_summary(sum, o);
  if (scene.moving_load()) {
    // The answer's level's extremes (MOVING LOADS), extrapolated over (at most four of) the
    // answer's levels where --tol ran levels (not covered by the estimate); the largest force
    // of a compliant head is head_summary's.
    double fmin = fin.min_force, fmax = fin.max_force, dmax = fin.max_deflection;
    if (const int at = answer_balance(sum); at >= 0) {
      fmin = balances[at].min_force;
      fmax = balances[at].load_max_force;
      dmax = balances[at].max_deflection;
    }
    const auto fx = extrapolated(sum, [](const EndBalance& b) {
      return std::array<double, 2>{b.min_force, b.load_max_force};
    });
    const auto dx = extrapolated(sum, [](const EndBalance& b) {
      return std::array<double, 2>{b.max_deflection, 0.0};
    });
    // Not where the force jumps (a rigid mass with an end: the samples nearest a jump move
    // with Δt, so the levels' extremes are not smooth in it): the answer level's.
    const bool jumps = !scene.string.infinite() && !scene.contact.compliant() &&
                       !scene.impactor.massless();
    if (!jumps && fx && std::isfinite((*fx)[0]) && std::isfinite((*fx)[1])) {
      fmin = (*fx)[0];
      fmax = (*fx)[1];
    }
    if (dx && std::isfinite((*dx)[0])) dmax = (*dx)[0];
    o.contact.min_force = fmin + 0.0;  // never −0 (a lift-off's zero)
    if (!scene.contact.compliant()) o.contact.max_force = fmax;
    o.contact.max_deflection = dmax;
    // The answer's own deflection at the end (extrapolated, where the level's samples are not)
    // when it is the largest (a load sinking to t_max).
    if (!scene.contact.compliant() && std::abs(o.contact.deflection) >= std::abs(dmax))
      o.contact.max_deflection = o.contact.deflection;
    o.contact.steady_state_deflection = moving_load_steady_deflection(scene);
    if (supersonic_load(scene)) {
      // Exact: the string under a load outrunning its waves stays at rest (MOVING LOADS).
      o.contact.min_force = o.contact.max_force = scene.impactor.force;
      o.contact.max_deflection = 0.0;
      o.contact.steady_state_deflection.reset();
    }
  }
}

int MocState::answer_balance(const LevelSummary* sum) const {
  if (sum)
    for (int k = static_cast<int>(balances.size()) - 1; k >= 0; --k)
      if (balances[k].n == sum->n) return k;
  return -1;
}

template <class Q>
std::optional<std::array<double, 2>> MocState::extrapolated(const LevelSummary* sum, Q q) const {
  if (!sum || sum->levels < 2 || answer_balance(sum) < 0) return std::nullopt;
  std::vector<int> ns;
  for (const EndBalance& b : balances) ns.push_back(b.n);
  return extrapolate_residuals(ns, sum->n, std::min(sum->levels, 4), set.exponents,
                               [&](int k, int) -> std::optional<std::array<double, 2>> {
                                 return q(balances[k]);
                               });
}

// A compliant head's largest force and compression and the damping's loss: the answer's
// level (--resolution: its run), extrapolated over (at most four of) the levels of the answer
// like the answer itself where --tol ran levels (as integral).
void MocState::head_summary(const LevelSummary* sum, Outcome& o) const {
  double fmax = fin.max_force, dmax = fin.max_compression, lost = fin.energy_lost;
  if (const int at = answer_balance(sum); at >= 0) {
    fmax = balances[at].max_force;
    dmax = balances[at].max_compression;
    lost = balances[at].energy_lost;
  }
  const auto peaks = extrapolated(sum, [](const EndBalance& b) {
    return std::array<double, 2>{b.max_force, b.max_compression};
  });
  const auto loss = extrapolated(sum, [](const EndBalance& b) {
    return std::array<double, 2>{b.energy_lost, 0.0};
  });
  if (peaks && std::isfinite((*peaks)[0]) && std::isfinite((*peaks)[1])) {
    fmax = (*peaks)[0];
    dmax = (*peaks)[1];
  }
  if (loss && std::isfinite((*loss)[0]) && scene.contact.damping > 0)
    lost = std::max(0.0, (*loss)[0]);
  o.contact.max_force = fmax;
  o.contact.max_compression = dmax;
  o.contact.energy_lost = lost;
}

std::string MocState::method_note() const {
  std::string note;
  char part[400];
  if (supersonic_load(scene) && super_n > 0) {
    if (std::isfinite(super_field))
      std::snprintf(part, sizeof part,
                    "; supersonic load: u = 0 under the load and ahead (exact); the wake "
                    "(snapshots) Richardson-extrapolated over runs up to %.6g steps per time "
                    "unit, estimate %.2g of max |u|%s",
                    super_n, super_field, super_met ? "" : " (above the tolerance: cell limit)");
    else
      std::snprintf(part, sizeof part,
                    "; supersonic load: u = 0 under the load and ahead (exact); the energy "
                    "balance extrapolated over runs up to %.6g steps per time unit%s",
                    super_n, super_met ? "" : " (above the tolerance: cell limit)");
    note += part;
  }
  if (!kicks.empty()) {
    double top = 1;
    for (const Refinement& r : kicks) top = std::max(top, r.R);
    std::snprintf(part, sizeof part,
                  "; steps refined up to %.0f times after %zu front%s kicking the point (the "
                  "first from t = %.6g mu)",
                  top, kicks.size(), kicks.size() == 1 ? "" : "s", kicks.front().t1 / mu);
    note += part;
  }
  if (!near_end.empty()) {
    StepMap ends;
    ends.refine = near_end;
    std::snprintf(part, sizeof part,
                  "; steps refined up to %.0f times near t = %.6g mu (the point came within two "
                  "grid cells of an end)",
                  ends.peak_refinement(),
                  (near_end.back().t1 + 0.5 * (near_end.back().t2 - near_end.back().t1)) / mu);
    note += part;
  }
  return note;
}

MocContext::MocContext(const Scene& scene, const SolverOptions& opt, LevelSettings& set)
    : s_(std::make_unique<MocState>(scene, opt, set)) {}
MocContext::~MocContext() = default;
MocContext::MocContext(MocContext&&) noexcept = default;
RunResult MocContext::run(const RunRequest& req) { return s_->run(req); }
WorkModel MocContext::work_model() const { return s_->work_model(); }
void MocContext::preflight() { s_->preflight(); }
void MocContext::begin_levels() { s_->begin_levels(); }
bool MocContext::retry(const SolverError& e, LevelSettings& set) { return s_->retry(e, set); }
long long MocContext::retry_work() { return s_->retry_work(); }
bool MocContext::revise(const LevelSummary& sum) { return s_->revise(sum); }
std::optional<double> MocContext::side_estimate(int n) { return s_->side_estimate(n); }
void MocContext::side_accept(const RunResult& r) { s_->side_accept(r); }
void MocContext::finish(const LevelSummary* sum, Outcome& o) { s_->finish(sum, o); }
std::string MocContext::method_note() const { return s_->method_note(); }

int MocDiscretisation::start_resolution(const Scene& scene) const {
  int n = first_level(scene, scene.time_unit());
  // On an infinite string the levels refine by 3/2 and 4/3 (core/numerics/levels.hpp): even.
  if (scene.string.infinite()) n += n % 2;
  return n;
}

WorkModel MocDiscretisation::work_model(const Scene& scene) const {
  return moc_work_model(scene, scene.time_unit(), 0, 1);
}

// The policy (core/numerics/driver.hpp). The estimate is the table's, no safety factor: the
// short-table and irregular-window factors and the rounding floor cover the reference cases
// (the honesty test).
DriverSettings MocDiscretisation::settings(const Scene& scene, const SolverOptions&) const {
  const bool bounded = !scene.string.infinite();
  DriverSettings s;
  s.path = "fitted-grid";
  s.safety = 1;
  s.stalled_safety = 1;
  s.halving_order = 2;
  s.halving_floor_per_step = 0;
  s.passes = 4;        // the fronts' decisions revised at most three times
  s.side.max_levels = 4;
  s.side.work_share = 0.2;
  s.need_estimate = true;
  LevelSettings& set = s.levels;
  // An infinite string: Δt², Δt⁴, … (the point's triangles carry the cells' error density,
  // grid.cpp point_map). With an end every power is kept (the reflections arriving at the
  // point, the end cells' one-sided interpolation).
  set.exponents = bounded ? std::vector<double>{2, 3, 4, 5, 6, 7, 8}
                          : std::vector<double>{2, 4, 6, 8, 10, 12, 14};
  if (scene.contact.compliant()) {
    // A compliant head: the step is symmetric in time, so the smooth part of the error expands
    // in Δt², Δt⁴, …, and a non-integer p adds k p + 1 + j (core/contact.hpp; measured:
    // MocCompliant).
    set.exponents = compliant_error_exponents(scene.contact.exponent);
    if (bounded) {
      // With an end every whole power too (the end cells' one-sided interpolation; the
      // reflections' kinks at the head).
      std::vector<double> e = set.exponents;
      for (int k = 2; k <= 8; ++k) e.push_back(k);
      std::sort(e.begin(), e.end());
      std::vector<double> u;
      for (double x : e)
        if (u.empty() || x - u.back() > 1e-9) u.push_back(x);
      if (u.size() > 12) u.resize(12);
      set.exponents = std::move(u);
    }
    // The dense exponents of a non-integer p (2, 2.5, 3.5, 4, …) make a short table's
    // estimate less sure: a grazing head (φ0 = 85°, K = 100, p = 1.5) at --tol 1e-8 had its
    // table's 4.3e-9 against an error of 4.9e-9 (integral at 1e-9 and moc at 1e-10 agree to
    // 3e-10). The project's default safety, 2, for every compliant head.
    s.safety = 2;
    s.stalled_safety = 2;
    // With an end and a non-integer p, the end t* is not fitted to a node (the steps divide
    // the round trips to the ends instead), so its Δt^(p+1) Φ(θ) term is irregular in Δt (the
    // raw orders of t* 1.86, 1.88, 2.05, 1.91, 1.97 on seed 001's scene, m = 1, K = 100,
    // p = 1.5, α = 0.3) and a four-level table's estimate with safety 2 fell short: 6.1e-9
    // against 6.4e-9 measured (analytic). Twice that safety there.
    if (bounded && std::abs(scene.contact.exponent - std::round(scene.contact.exponent)) > 1e-12) {
      s.safety = 4;
      s.stalled_safety = 4;
    }
  }
  // A moving load: the project's default safety, 2; a massless force 3 (its u0' at t_max, the
  // derivative of u0's interpolant, had twice a four-level table's estimate: 1.2e-10 against
  // 5.8e-11 at v = 0.5, h t = 100; moc_moving_test).
  // Over a long run on a support (many support periods: a held load, a massless force) the
  // phase error accumulates and a short table's estimate is less sure: at h t_max = 100 the
  // massless force's u0 had 1.3 times the estimate with 3 (4.3e-10 against 3.4e-10, v/a = 0.2),
  // and at h t_max = 200 a held weighted mass's u0' 2.3 times it with 2 (5.3e-9 against 2.3e-9
  // from analytic, beta = 10, v/a = 0.2; conformance moving-load-*). So the safety grows like
  // sqrt(h t_max / 20) past 20 support radians.
  if (scene.moving_load()) {
    // (A guided load that reaches a fixed end runs only until then.)
    const double ht =
        scene.string.support_frequency() * std::min(scene.run.t_max, load_reach_time(scene));
    const double sf = (scene.impactor.massless() ? 3.0 : 2.0) * std::max(1.0, std::sqrt(ht / 20));
    s.safety = std::max(s.safety, sf);
    s.stalled_safety = std::max(s.stalled_safety, sf);
    // A mass with an end (rigid or the held oscillator): the reflections reach it between
    // regular nodes and its levels converge less regularly (the oscillator's energy residual
    // had raw orders 2.26, 2.56 at n = 64…256, v = 0.5). The table's estimate fell to 0.64 of the
    // error on the oscillator (1.06e-7 against 1.65e-7 from --tol 1e-8, v = 0.5, t_max 0.16
    // before the end) and to 0.97 on the weighted held mass at h = 0 against analytic (2.36e-10
    // against 2.42e-10 at --tol 1e-8; moc_moving_bounded_test). Three times the safety.
    if (bounded && !scene.impactor.massless()) {
      s.safety *= 3;
      s.stalled_safety *= 3;
    }
  }
  // On an infinite string the levels refine by 3/2 and 4/3; with an end they double, so that
  // the reflections keep arriving on grid nodes (step_for).
  set.fine_sequence = !bounded;
  set.n_start = start_resolution(scene);
  // Rounding accumulates along the run, a little more a step where even powers amplify a
  // window's noise less (the floor is reached at tighter tolerances there).
  set.rounding_per_step = bounded ? 2e-15 : 3e-15;
  // With three levels or fewer there is little evidence that the expansion is in its
  // asymptotic range.
  set.short_table_factor = 3;
  // Levels that converge irregularly (core/numerics/levels.hpp, window_is_irregular;
  // reflections arriving between nodes on a bounded string): the estimate × 3.
  set.irregular_factor = 3;
  // The estimate from the bests' rate of convergence (core/numerics/levels.hpp, rate_estimate).
  set.rate_safety = 2;
  set.max_work = cell_limit(scene);
  set.stop_on_level_failure = true;
  return s;
}

MocContext MocDiscretisation::prepare(const Scene& scene, const SolverOptions& opt,
                                      DriverSettings& s) const {
  return MocContext(scene, opt, s.levels);
}

}  // namespace stringimpact::characteristics
