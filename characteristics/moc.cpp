// characteristics/moc.cpp — the solver: its traits, the scenes it supports, the work it
// predicts, and the runs it makes (--resolution, or the Richardson levels of --tol); the
// grid of one run is in grid.cpp. See moc.hpp for the scheme.
#include "characteristics/moc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "characteristics/grid.hpp"
#include "core/budget.hpp"
#include "core/levels.hpp"

namespace stringimpact::characteristics {
namespace {

// The stiffest support resolved: the step must resolve 1/h = μ/β, the contact lasts
// ~π/√β μ, so a run costs ~(π√β)² cells per level (β = 1e6: 9 s at --tol 1e-6, estimate 3e-4).
constexpr double kMaxBeta = 1e6;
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

}  // namespace

MocRun moc_run(const Scene& scene, const StepMap& steps, bool record_trace, bool want_snapshots,
               bool first_contact_only, const std::vector<int>& decide, double max_cells) {
  RunPlan plan;
  plan.max_cells = max_cells;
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

SolverTraits MocSolver::traits() {
  SolverTraits t;
  t.name = std::string(name);
  t.summary =
      "method of characteristics on a grid fitted to the point, Richardson-extrapolated "
      "(infinite, semi-infinite or fixed-fixed string, any h, any angle, repeated contacts)";
  t.description =
      "method of characteristics on a grid fitted to the point (`characteristics/moc.hpp`); "
      "infinite, semi-infinite and fixed–fixed strings, repeated contacts";
  t.order = 2;
  // With an end; on an infinite string 2, 4, 6, … (moc.hpp, ORDER; ToleranceSolve).
  t.error_exponents = {2, 3, 4, 5, 6, 7, 8};
  t.resolution_unit = "time steps per μ = m/(2ρa)";
  t.order_note = "2, Richardson-extrapolated";
  // --solver auto: the fastest general solver. Measured (cost.wall_seconds, this build, one
  // core): default scene at --tol 1e-4 / 1e-6 / 1e-8: moc 0.0008 / 0.0014 / 0.0068 s,
  // integral 0.009 / 0.014 / 0.03 s, spectral 0.45 / 5.7 / 23 s (process wall); beta 1e-4:
  // moc 0.14 s, integral 0.32 s; beta 100: moc 0.038 s, integral 0.56 s. The order does not
  // change with the tolerance.
  t.auto_rank = 10;
  // Reached reliably: --tol 1e-11 (a sweep of the default scene over φ0 = 0-60°, 800 points:
  // all met, 0.48 s). --tol 1e-12 is the rounding floor (ToleranceSolve::rounding_per_step):
  // met on the default scene itself (estimate 8.1e-13 at 64 steps per μ, 0.47 ms), by 6 of 11
  // variants of it with the mass moved by 1-9 ulps and by 39 of the 800 angles (2026-12-22).
  t.finest_tol = 1e-11;
  // No known failures. The one declared until issue 11 (cross-check, beta=1 phi0=30 ends
  // -1/1.5 x0=0.2: levels stalled at 1.48e-7, 5e-7 off spectral) passes since the landing
  // step predicts its other cell for its own length (choose_step): at --tol 1e-8 moc and
  // spectral agree on l' to 2e-10. Still weak there: at --tol 1e-6 moc's own estimate covers
  // its error narrowly, 4.48e-7 against 4.23e-7 (it was 1.5e-7 before the irregular-window
  // factor, core/levels.hpp; measured 2026-12-22).
  return t;
}

Support MocSolver::supports(const Scene& scene) const {
  if (std::abs(scene.impactor.tangential_speed) >= scene.string.wave_speed())
    return Support::no("moc: |tangential_speed| must be below the wave speed");
  if (!scene.string.infinite() &&
      std::abs(scene.impactor.tangential_speed) > kMaxBoundedSlide * scene.string.wave_speed())
    return Support::no("moc: on a string with a fixed end, |tangential_speed|/wave_speed = " +
                       detail::sci(std::abs(scene.impactor.tangential_speed) /
                                   scene.string.wave_speed()) +
                       " is above " + detail::sci(kMaxBoundedSlide) +
                       ": the point slides onto the end or the point step overshoots the wave "
                       "speed there (measured on the conformance grid at phi0 = 75 deg; not yet "
                       "handled)");
  {
    // The step resolves the distance to the nearer end (8 steps on the way there).
    const double mu = scene.mass_ratio_time(), a = scene.string.wave_speed(),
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
  m.limit = kMaxCells;
  m.limit_note = "~20 s here";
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

LevelRun level_run(const MocRun& r, const StepMap& steps) {
  return LevelRun{r.ended, r.end, r.cells, steps.index(r.end.t), r.event_class,
                  r.end_rounding};
}

// --resolution N: the raw knob, N steps per μ, no extrapolation; the error estimated from
// a run at N/2. Fills o's accuracy, cost and contact; returns the run at N.
MocRun solve_at_resolution(const Scene& scene, const SolverOptions& opt, double mu, Outcome& o) {
  const double V0 = scene.impactor.speed();
  const int N = *opt.resolution;
  refuse_over_work(scene, opt, moc_work_model(scene, mu, 0, 1.25), N,
                   run_length_lower_bound(scene, opt.record_trace));
  const StepMap steps = step_for(scene, mu, N, N);
  StepMap coarse_steps = steps;  // the same map at N/2
  coarse_steps.dt *= 2;
  // The check at N/2 runs first, on a fifth of the budget: its work, times four, is the
  // run at N's (steps and cells per step both double), known before that run starts.
  const MocRun coarse = moc_run(scene, coarse_steps, false, false, true, {}, 0.2 * kMaxCells);
  const double predicted = 4.0 * static_cast<double>(coarse.cells);
  if (predicted > 0.8 * kMaxCells) {
    const double fit = N * std::sqrt(kMaxCells / (5.0 * static_cast<double>(coarse.cells)));
    throw SolverError("moc: refused: the run at --resolution " + std::to_string(N) + " needs ~" +
                      detail::sci(predicted) + " grid-cell updates (measured at " +
                      std::to_string(N / 2) + "), over the limit of " + detail::sci(kMaxCells) +
                      " (~20 s here); the largest --resolution that fits is about " +
                      std::to_string(static_cast<long long>(fit)));
  }
  MocRun fin = moc_run(scene, steps, opt.record_trace, opt.record_trace, false, {},
                       kMaxCells - static_cast<double>(coarse.cells));
  o.accuracy.error_estimate =
      step_halving_error(level_run(coarse, coarse_steps), level_run(fin, steps), mu, V0);
  o.accuracy.method = "step-halving (order 2, not extrapolated)";
  o.cost.resolution = N;
  o.cost.work = coarse.cells + fin.cells;
  o.cost.levels = 1;
  o.contact = summarize(scene, fin.end, fin.ended);
  return fin;
}

// The coarsest level of --tol: resolve μ, the support period and the short contact of a
// stiff support (τ* ≈ π/√β), and with an end the distance to it (at least 8 steps on the
// way there).
int first_level(const Scene& scene, double mu) {
  const double beta_ = scene.beta();
  const double scale_tau = std::min({1.0, beta_ > 0 ? 1.0 / beta_ : 1.0,
                                     beta_ > 0 ? std::numbers::pi / std::sqrt(beta_) : 1.0});
  // A stiff support (beta >= 100): 4 steps per 1/h at the coarsest level are enough to start
  // the table (measured: central beta = 1e2, 1e4 within the estimate at every --tol); from
  // beta = 1000, 2 (central beta = 1e3, 1e4 against analytic within the estimate at --tol 1e-4
  // … 1e-10; beta = 1e4 at 45 … 89.99 deg the same answers to 1e-10 as with 4, and 89.99 deg
  // in 1.9 s instead of 7.4 s, 89.9 deg 0.7 s instead of 2.6 s, on a loaded machine).
  const double per_scale = beta_ >= 1000 ? 2.0 : beta_ >= 100 ? 4.0 : 8.0;
  // Rounded up, but not for the last ulps: a mass 1 ulp off the default scene's (β = 1 +
  // 1e-16) took the levels from 8, 12, … to 10, 15, … and --tol 1e-12 from met at 64 steps
  // per μ (estimate 8.1e-13) to not met at 80 (1.02e-12).
  const auto up = [](double x) { return static_cast<int>(std::ceil(x * (1 - 1e-12))); };
  int n_start = std::max(4, up(per_scale / scale_tau));
  {
    const double a = scene.string.wave_speed(), x0 = scene.impactor.position;
    double d = std::numeric_limits<double>::infinity();
    if (scene.string.right_end) d = std::min(d, *scene.string.right_end - x0);
    if (scene.string.left_end) d = std::min(d, x0 - *scene.string.left_end);
    if (std::isfinite(d)) n_start = std::max(n_start, up(8 * mu * a / d));
  }
  return n_start;
}

// Between the lower bound and the limit, a probe at a quarter of the resolution, on a
// sixteenth of the budget, measures the first level's work before it runs (a skew or
// bounded contact can last several times the bound). Throws if the first level would not fit.
void probe_first_level(const Scene& scene, double mu, int n_start, double t_lb) {
  if (!(n_start >= 8 && moc_work_model(scene, mu, n_start, 1).work(n_start, t_lb) > kMaxCells / 16))
    return;
  const int n_probe = n_start / 4;
  const double budget = kMaxCells / 16;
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
  if (16 * probe > kMaxCells)
    throw SolverError(
        "moc: refused before the first level: a probe at " + std::to_string(n_probe) +
        " steps per mu " +
        (t_probe > 0 ? "ended its contact at t = " + detail::sci(t_probe) + " mu and needed " +
                           detail::sci(probe)
                     : "ran past its budget of " + detail::sci(budget)) +
        " grid-cell updates, so the coarsest level (" + std::to_string(n_start) +
        " steps per mu) needs ~" + detail::sci(16 * probe) + ", over the limit of " +
        detail::sci(kMaxCells) + " (~20 s here), whatever --tol; lower run.t_max");
}

// --tol: Richardson levels until the estimate of the first contact meets the tolerance;
// on a bounded string the later contacts extrapolated over the levels too, and the fronts'
// decisions near a critical mass ratio made from the extrapolated force.
class ToleranceSolve {
 public:
  ToleranceSolve(const Scene& scene, const SolverOptions& opt, double mu);
  // Fills o's contact, accuracy and cost; returns the run whose diagnostics, trace and
  // snapshots are reported.
  MocRun run(Outcome& o);

 private:
  void run_levels();
  bool refine_near_end(const EndGapError& e);
  StepMap steps_at(int n) const { return step_for(scene, mu, n, set.n_start, refine); }
  bool redecide();
  double later(int n_best);
  void refine_later();
  void rerun_for_output();
  void extrapolate_balance();

  const Scene& scene;
  const SolverOptions& opt;
  const double mu, V0;
  const bool bounded;
  // On a bounded string every level follows all the contacts, so that the later ones are
  // extrapolated too; the stopping rule looks at the first.
  const bool all;
  LevelSettings set;
  MocRun fin;  // the finest run
  int n_fin = 0;
  std::vector<std::pair<int, std::vector<ContactRecord>>> per_level;
  std::vector<std::pair<int, std::vector<FrontArrival>>> fronts;
  // Per level (this pass): resolution, ended, event class, the end's balance residuals.
  struct EndBalance { int n; bool ended; int event_class; double energy, momentum; };
  std::vector<EndBalance> balances;
  // Near a critical mass ratio the force just before a reflection arrives is close to
  // zero, and each level decides from its own force whether the contact ends there. The
  // decision is made instead from the force extrapolated over the levels, and the levels
  // are run again with it imposed, so that they all follow the same branch.
  std::vector<int> decide;
  // Where the point comes within two cells of an end (EndGapError), the steps are refined
  // there (StepMap::refine), the same at every level.
  std::vector<Refinement> refine;
  LevelSummary sum;
  long long work = 0;
};

ToleranceSolve::ToleranceSolve(const Scene& scene_, const SolverOptions& opt_, double mu_)
    : scene(scene_),
      opt(opt_),
      mu(mu_),
      V0(scene.impactor.speed()),
      bounded(!scene.string.infinite()),
      all(bounded && !opt.first_contact_only) {
  set.solver = "moc";
  // An infinite string: Δt², Δt⁴, … (the point's triangles carry the cells' error density,
  // grid.cpp point_map; measured on the default scene, central impact and at 80°). With an end
  // every power is kept (the reflections arriving at the point, the end cells' one-sided
  // interpolation: not measured clean).
  set.exponents = bounded ? std::vector<double>{2, 3, 4, 5, 6, 7, 8}
                          : std::vector<double>{2, 4, 6, 8, 10, 12, 14};
  set.n_start = first_level(scene, mu);
  // On an infinite string the levels refine by 3/2 and 4/3 (core/levels.hpp); with an end
  // they double, so that the reflections keep arriving on grid nodes (step_for).
  set.fine_sequence = !bounded;
  if (set.fine_sequence) set.n_start += set.n_start % 2;
  const double t_lb = run_length_lower_bound(scene, opt.record_trace);
  refuse_over_work(scene, opt, moc_work_model(scene, mu, set.n_start, 1), set.n_start, t_lb);
  probe_first_level(scene, mu, set.n_start, t_lb);
  set.tol = opt.effective_tol();
  set.mu = mu;
  set.V0 = V0;
  // Rounding accumulates along the run: against the independent `integral` solver the
  // extrapolated τ* stops improving near 2e-11 relative at ~17000 steps. On an infinite
  // string (even powers, a window's noise amplified ~9× instead of ~400×) the floor is
  // reached at --tol 1e-12: the default scene and ten variants with its mass moved by 1-9 ulps
  // erred by up to 7.5e-13 at 271 steps (2.8e-15 a step; 2026-12-22), so 3e-15 there.
  set.rounding_per_step = bounded ? 2e-15 : 3e-15;
  // With three levels or fewer there is little evidence that the expansion is in its
  // asymptotic range; a factor 3 covers the worst case measured (central impact,
  // β = 0.01: true error 1.8× the raw estimate).
  set.short_table_factor = 3;
  // Levels that converge irregularly (core/levels.hpp, window_is_irregular; reflections
  // arriving between nodes on a bounded string): the estimate × 3 (the measured case there:
  // error 2.9× the table's estimate).
  set.irregular_factor = 3;
  set.max_work = 1e10;
  set.progress = opt.progress;
  set.stop_on_level_failure = true;
}

MocRun ToleranceSolve::run(Outcome& o) {
  run_levels();
  // No two levels agreed on the run's events (the contact's end, or a wave's arrival, moved
  // class at every level): there is no estimate, so no answer (seen on a bounded skew scene
  // over a stiff support before the landing fix; a report with an infinite estimate failed).
  if (!std::isfinite(sum.error))
    throw SolverError("moc: no error estimate: the run's events (the contact's end, a wave's "
                      "arrival at the point) differed at every level up to resolution " +
                      std::to_string(sum.n) + "; try --resolution, or another solver");
  if (all) refine_later();
  rerun_for_output();
  extrapolate_balance();
  o.contact = summarize(scene, sum.best, sum.ended);
  o.accuracy.error_estimate = sum.error;
  // The method says the exponents used (appended piecewise: gcc 12 warns, falsely, on
  // " " + std::string).
  o.accuracy.method = "richardson (error exponents";
  for (int k = 0; k < 3; ++k) {
    o.accuracy.method += ' ';
    o.accuracy.method += std::to_string(static_cast<int>(set.exponents[k]));
    o.accuracy.method += ',';
  }
  o.accuracy.method += " ...)";
  if (!refine.empty()) {
    const double top = steps_at(sum.n).peak_refinement();
    char note[160];
    std::snprintf(note, sizeof note,
                  "; steps refined up to %.0f times near t = %.6g mu (the point came within two "
                  "grid cells of an end)",
                  top, refine.back().t1 + 0.5 * (refine.back().t2 - refine.back().t1));
    o.accuracy.method += note;
  }
  if (!sum.stopped_by.empty()) o.accuracy.method += "; stopped at the best level: " + sum.stopped_by;
  o.cost.resolution = sum.n;
  o.cost.work = work;
  o.cost.levels = sum.levels;
  return std::move(fin);
}

// The levels, rerun (at most three more passes) while the fronts' decisions change.
void ToleranceSolve::run_levels() {
  // Every run's cells, the levels of every pass and the runs a refinement restarted.
  long long spent = 0;
  for (int pass = 0; pass < 4; ++pass) {
    per_level.clear();
    fronts.clear();
    balances.clear();
    const auto level = [&](int n) {
      const StepMap steps = steps_at(n);
      fin = moc_run(scene, steps, false, false, !all, decide);
      spent += fin.cells;
      n_fin = n;
      if (all) per_level.emplace_back(n, fin.contacts);
      fronts.emplace_back(n, fin.fronts);
      balances.push_back(
          {n, fin.ended, fin.event_class, fin.end_energy_residual, fin.end_momentum_residual});
      return level_run(fin, steps);
    };
    for (int retry = 0;; ++retry) {
      try {
        sum = extrapolate_levels(set, level);
        break;
      } catch (const EndGapError& e) {
        // Before any estimate, a level came within two cells of an end: refine the steps
        // there and start the levels again.
        spent += e.cells;
        if (!refine_near_end(e)) {
          if (refine.empty()) throw;
          throw SolverError(std::string(e.what()) + ", even with the steps refined " +
                            detail::sci(refine.back().R) +
                            " times there (the most moc refines): the point comes closer to "
                            "the end than it resolves, or reaches it");
        }
        per_level.clear();
        fronts.clear();
        balances.clear();
        --retry;
      } catch (const SolverError& e) {
        // The coarsest level failed in its step otherwise (an overshoot past the wave speed
        // that a finer grid resolves; the point within two cells of an end is refined for
        // above): start the levels twice as fine, at most kFirstLevelRetries times, within
        // the work limit.
        const std::string what = e.what();
        if (!fronts.empty() || retry >= kFirstLevelRetries ||
            what.find("refused") != std::string::npos ||
            what.find("budget") != std::string::npos)
          throw;
        set.n_start *= 2;
        refuse_over_work(scene, opt, moc_work_model(scene, mu, set.n_start, 1, refine),
                         set.n_start, run_length_lower_bound(scene, opt.record_trace));
        if (set.progress)
          std::fprintf(stderr, "moc: the first level failed (%s); starting at resolution %d\n",
                       what.c_str(), set.n_start);
      }
    }
    if (!bounded) break;
    if (!redecide()) break;
  }
  sum.work = spent;
  work = sum.work;
}

// A level came within two grid cells of an end at e.t, before any estimate (the point sliding
// close to the end, where its own fronts come back ever faster: V0 = a/2 from x0 = 0.5 on
// ends ∓1 at φ0 = 80° turns 0.0048 aμ from the end, which uniform steps first resolve at 1024
// per μ). The k-th call (k = 0, 1, …) adds the stretch e.t ± 0.2μ/4^k, edges half that wide,
// with steps 4^(k+1)× smaller: each failure comes closer to the turn, where the gap is smaller,
// so the stretches narrow onto it. False when the stretch would pass kMaxRefinement (a turn
// closer to the end than that resolves, or a point that reaches it); throws (a refusal) past
// the levels' work limit.
bool ToleranceSolve::refine_near_end(const EndGapError& e) {
  const double k = static_cast<double>(refine.size());
  const double D = 0.2 * mu * std::pow(0.25, k), R = std::pow(4.0, k + 1);
  if (R > kMaxRefinement) return false;
  refine.push_back(Refinement{e.t - D, e.t + D, 0.5 * D, R});
  set.patience = 3;
  refuse_over_work(scene, opt, moc_work_model(scene, mu, set.n_start, 1, refine), set.n_start,
                   run_length_lower_bound(scene, opt.record_trace));
  if (set.progress)
    std::fprintf(stderr,
                 "moc: the point came within two cells of an end at t = %.6g mu; steps refined "
                 "%g times more over [%.6g, %.6g] mu\n",
                 e.t, refine.back().R, refine.back().t1, refine.back().t2);
  return true;
}

// The fronts reaching the point in the first contact: decide from the force before each,
// extrapolated over the levels, whether the contact ends there. True if the levels must be
// run again with the new decision imposed.
bool ToleranceSolve::redecide() {
  const double f_noise = 1e-12 * 2 * scene.string.density * scene.string.wave_speed() * V0;
  const std::vector<FrontArrival>* best = nullptr;
  for (const auto& [n, f] : fronts)
    if (n == sum.n) best = &f;
  if (!best) return false;
  int target = -1, actual = -1;
  for (std::size_t i = 0; i < best->size(); ++i) {
    if ((*best)[i].ended && actual < 0) actual = static_cast<int>(i);
    Extrapolation<1> tab(set.exponents);
    for (const auto& [n, f] : fronts)
      if (n <= sum.n && f.size() > i && std::abs(f[i].t - (*best)[i].t) < 1e-9 * (1 + f[i].t))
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
double ToleranceSolve::later(int n_best) {
  std::vector<const std::vector<ContactRecord>*> use;
  const std::vector<ContactRecord>* ref = nullptr;
  std::vector<int> ns;
  for (auto it = per_level.rbegin(); it != per_level.rend(); ++it) {
    if (it->first > n_best) continue;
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

// More levels (at most four) for the later contacts while their estimate exceeds the
// tolerance, until they stall (core/levels.hpp, Stall; x0 = 0.115, m = 1.40, phi0 = 21.7 deg
// on ends -1, 1: the second contact's 1.2e-5 at 128 steps per mu; the level at 256 was worse,
// and the solve used to stop there).
void ToleranceSolve::refine_later() {
  int n = n_fin, best_n = n_fin;
  double worst = later(n_fin);
  Stall stall(set.patience, worst);
  for (int extra = 0; extra < 4 && worst > set.tol; ++extra) {
    if (static_cast<double>(fin.cells) * 4 > 0.2 * set.max_work) break;
    n *= 2;
    const MocRun r =
        moc_run(scene, steps_at(n), false, false, false, decide);
    work += r.cells;
    per_level.emplace_back(n, r.contacts);
    fin.cells = r.cells;
    const double w = later(n);
    if (stall.stops(w, worst)) break;  // no longer improving
    if (w > worst) continue;
    worst = w;
    best_n = n;
    fin.energy_drift = r.energy_drift;
    fin.wave_momentum_drift = r.wave_momentum_drift;
    fin.contacts_complete = r.contacts_complete;
    fin.later_failure = r.later_failure;
  }
  later(best_n);
}

// The trace and the snapshots (and the diagnostics, if the best level was not the last)
// come from one more run at the best level's step.
void ToleranceSolve::rerun_for_output() {
  if (!(opt.record_trace || sum.n != n_fin)) return;
  const auto keep_contacts = fin.contacts;
  const bool keep_complete = fin.contacts_complete;
  MocRun tr = moc_run(scene, steps_at(sum.n), opt.record_trace,
                      opt.record_trace, opt.first_contact_only, decide);
  work += tr.cells;
  fin.trace = std::move(tr.trace);
  fin.snapshots = std::move(tr.snapshots);
  fin.contacts = all ? keep_contacts : std::move(tr.contacts);
  fin.contacts_complete = all ? keep_complete : tr.contacts_complete;
  fin.energy_drift = tr.energy_drift;
  fin.wave_momentum_drift = tr.wave_momentum_drift;
}

// On an infinite string the drifts reported are the balance residuals at the end of the
// contact extrapolated over the levels of the answer (at most three, the finest the best
// level's), like integral's: the finest level alone is as coarse as 24 steps per μ at
// --tol 1e-6 (energy drift 1.8e-5 on the default scene, against an answer good to 1e-7).
// They are left as the finest run's where a level has no residual at an end (t_max, or
// an end at a front), or the levels differ in their events.
void ToleranceSolve::extrapolate_balance() {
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

// The finest run's contacts (the first one the summary's), diagnostics, trace and snapshots.
void report(const Scene& scene, MocRun& fin, Outcome& o) {
  const bool bounded = !scene.string.infinite();
  if (bounded && !fin.contacts.empty()) {
    set_contacts(o, fin.contacts, fin.contacts_complete);
  }
  o.contacts_note = fin.later_failure.empty()
                        ? ""
                        : "the contacts after the first stop at one moc could not follow: " +
                              fin.later_failure;
  o.diagnostics.energy_drift = fin.energy_drift;
  o.diagnostics.wave_momentum_drift = fin.wave_momentum_drift;
  o.trace = std::move(fin.trace);
  o.snapshots = std::move(fin.snapshots);
}

}  // namespace

Outcome MocSolver::solve(const Scene& scene, const SolverOptions& opt) const {
  const auto start = std::chrono::steady_clock::now();
  if (auto sup = supports(scene); !sup) throw SolverError(sup.reason);
  const double mu = scene.mass_ratio_time();
  Outcome o;
  o.solver = std::string(name);
  o.cost.path = "fitted-grid";
  // The finest run: its diagnostics, trace and snapshots are reported.
  MocRun fin;
  if (opt.resolution) {
    try {
      fin = solve_at_resolution(scene, opt, mu, o);
    } catch (const EndGapError& e) {
      throw SolverError(std::string(e.what()) +
                        " (--resolution steps uniformly; --tol refines the steps near the end)");
    }
  } else {
    fin = ToleranceSolve(scene, opt, mu).run(o);
  }
  report(scene, fin, o);
  o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

}  // namespace stringimpact::characteristics
