// core/driver.hpp — one driver for every discretisation (Boost.Odeint's split: the driver
// never looks inside the stepper, and what is recorded is an observer's business).
//
// A DISCRETISATION D provides (the concept below):
//   static SolverTraits traits();              order, error exponents, resolution unit (data)
//   Support supports(const Scene&) const;      yes, or "no, because …"
//   int start_resolution(const Scene&) const;  the first --tol level, in its resolution unit
//   WorkModel work_model(const Scene&) const;  the predicted work of one run (core/budget.hpp)
//   RunResult run(const Scene&, int n, RunObserver&) const;
//                                              one run at resolution n: its end state, work
//                                              and event structure; the observer is told every
//                                              time node and asked for the field where wanted
//
// THE DRIVER, drive(d, scene, options), owns what every solver needs:
//   the supports check and the timer; the work refusal before any run; --tol: levels doubling
//   n, extrapolated with the traits' exponents (core/levels.hpp: one Richardson table, the
//   rounding floor, the stop rules); --resolution N: the run at N and the one at N/2, the
//   error estimated by halving with the declared order; the trace and snapshot rerun at the
//   chosen resolution (observers, so the levels themselves record nothing); the Outcome, with
//   `contacts` (first = `contact`) and the honesty rules: an estimate is never below the
//   rounding floor; the table's estimate and the step-halving one are doubled (each
//   understated a little on a reference: richardson_safety, step_halving_safety), and one
//   that stalled above --tol (noise) is doubled again, since the smallest of noisy estimates
//   understates; a run that cannot be estimated says so (infinite). With
//   traits().extrapolate = false, --tol takes plain levels instead (plain_levels).
//
// Driven<D> makes a discretisation a Solver (core/solver.hpp) for the registry.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "core/budget.hpp"
#include "core/contact.hpp"
#include "core/levels.hpp"
#include "core/solver.hpp"

namespace stringimpact {

// One run's result as the driver sees it.
struct RunResult {
  bool ended = false;
  PointState end;              // state at the end of the first contact, or at t_max
  long long work = 0;          // in the discretisation's unit (WorkModel::unit)
  double steps = 0;            // time steps (for the rounding floor)
  int event_class = 0;         // runs that disagree cannot be extrapolated together
  Diagnostics diagnostics;     // balance-law drifts of this run
  std::vector<ContactRecord> contacts;  // every contact, if the run follows them (else empty)
  bool contacts_complete = false;
};

// What a run reports besides its end: every time node, and the field at wanted times.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // Does the observer want anything at all? A run may skip the bookkeeping when not.
  virtual bool active() const { return false; }
  // At every time node: the point, the contact force m u0'' and the string's energy.
  virtual void point(double /*t*/, const PointState& /*s*/, double /*force*/,
                     double /*string_energy*/) {}
  // Times at which the field u(x, t) is wanted (ascending), and how many points each.
  virtual const std::vector<double>& field_times() const {
    static const std::vector<double> none;
    return none;
  }
  virtual int field_points() const { return 0; }
  // The field at field_times()[k].
  virtual void field(std::size_t /*k*/, Snapshot /*snap*/) {}
};

// Records the trace (every node) and the snapshots of the scene's output section.
class Recorder : public RunObserver {
 public:
  Recorder(const Scene& scene, bool trace, bool snapshots)
      : scene_(scene),
        trace_(trace),
        times_(snapshots ? scene.output.snapshot_times : std::vector<double>{}) {
    snaps_.resize(times_.size());
  }
  bool active() const override { return trace_ || !times_.empty(); }
  void point(double t, const PointState& s, double force, double es) override {
    if (trace_) out_.push(t, s.u0, s.v, s.l, s.w, force, es, point_energy(scene_, s));
  }
  const std::vector<double>& field_times() const override { return times_; }
  int field_points() const override { return scene_.output.snapshot_points; }
  void field(std::size_t k, Snapshot snap) override {
    if (k < snaps_.size()) snaps_[k] = std::move(snap);
  }
  Trace take_trace() { return std::move(out_); }
  std::vector<Snapshot> take_snapshots() { return std::move(snaps_); }

 private:
  const Scene& scene_;
  bool trace_;
  std::vector<double> times_;
  Trace out_;
  std::vector<Snapshot> snaps_;
};

template <class D>
concept Discretisation =
    requires(const D d, const Scene& scene, int n, RunObserver& obs) {
      { D::name } -> std::convertible_to<std::string_view>;
      { D::traits() } -> std::same_as<SolverTraits>;
      { d.supports(scene) } -> std::same_as<Support>;
      { d.start_resolution(scene) } -> std::convertible_to<int>;
      { d.work_model(scene) } -> std::same_as<WorkModel>;
      { d.run(scene, n, obs) } -> std::same_as<RunResult>;
    };

// Optional: the order a discretisation's --resolution estimate (one halving) assumes on a
// given scene, where it is below the declared one (fd on a string with ends).
template <class D>
concept HasHalvingOrder = requires(const D d, const Scene& scene) {
  { d.halving_order(scene) } -> std::convertible_to<double>;
};
template <class D>
double halving_order(const D& d, const Scene& scene, double declared) {
  if constexpr (HasHalvingOrder<D>) return std::min(declared, static_cast<double>(d.halving_order(scene)));
  else return declared;
}

// --tol without extrapolation, for a discretisation whose levels converge unevenly
// (traits().extrapolate = false): n doubles from start_resolution until the estimate of the
// finest level, 2 max(|d_k|, |d_{k−1}|)/(2^p − 1) with d_k the relative difference of the
// summaries at n_k and n_{k−1} (more where the differences shrink slower than 2^−p), is at
// most --tol, or the next level would pass the work
// limit (then the finest so far stands, its estimate said). Never the level with the
// smallest estimate: among uneven estimates the smallest understates.
struct PlainLevels {
  double error = std::numeric_limits<double>::infinity();
  int n = 0, levels = 0;
  long long work = 0;
};
template <class D>
PlainLevels plain_levels(const D& d, const Scene& scene, const SolverOptions& opt,
                         const WorkModel& model, double t_lb, double p, RunResult& fin) {
  const double mu = scene.mass_ratio_time(), V0 = scene.impactor.speed();
  const double tol = opt.effective_tol(), factor = 2 / (std::pow(2.0, p) - 1);
  RunObserver quiet;
  PlainLevels out;
  int n = d.start_resolution(scene);
  RunResult prev;
  double d_prev = std::numeric_limits<double>::infinity();
  for (int level = 0; level < 24; ++level) {
    fin = d.run(scene, n, quiet);
    out.work += fin.work;
    out.n = n;
    out.levels = level + 1;
    if (level > 0) {
      double dk = 1;  // runs that disagree on the ending (or the event structure) say nothing
      if (fin.ended == prev.ended && fin.event_class == prev.event_class) {
        const auto a = summary_vector(prev.end), b = summary_vector(fin.end);
        std::array<double, 5> diff{};
        for (int q = 0; q < 5; ++q) diff[q] = b[q] - a[q];
        dk = relative_error(diff, fin.end, mu, V0);
      }
      // Slower than the declared order (the differences shrink by r > 2^−p), the tail
      // beyond the finest level is d r/(1 − r): r measured from the last two, clipped to
      // [2^−p, 0.9].
      const double r = level > 1 && d_prev > 0
                           ? std::clamp(dk / d_prev, std::pow(2.0, -p), 0.9)
                           : std::pow(2.0, -p);
      const double tail = r / (1 - r) * (std::pow(2.0, p) - 1);
      out.error = factor * std::max(1.0, tail) * std::max(dk, level > 1 ? d_prev : dk);
      d_prev = dk;
    }
    if (opt.progress)
      std::fprintf(stderr, "%s: level %d, resolution %d, error estimate %.2e\n",
                   std::string(D::name).c_str(), level, n, out.error);
    if (level >= 2 && out.error <= tol) break;
    // The next level's work: this one's, measured, times the model's growth (the model alone
    // knows only a lower bound of the run's length).
    const double growth = model.work(2.0 * n, t_lb) / std::max(1.0, model.work(n, t_lb));
    if (n > std::numeric_limits<int>::max() / 2 || static_cast<double>(fin.work) * growth > model.limit)
      break;
    prev = fin;
    n *= 2;
  }
  return out;
}

inline constexpr double richardson_safety = 2;  // on the --tol estimate (drive, below)

template <Discretisation D>
Outcome drive(const D& d, const Scene& scene, const SolverOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  if (const Support s = d.supports(scene); !s) throw SolverError(s.reason);
  const SolverTraits traits = D::traits();
  const double mu = scene.mass_ratio_time(), V0 = scene.impactor.speed();
  const bool want_field = opt.record_trace && !scene.output.snapshot_times.empty();
  const double t_lb = run_length_lower_bound(scene, want_field);
  const WorkModel model = d.work_model(scene);
  const double p = traits.order.value_or(2);
  const double floor_per_step = 2e-15;  // rounding accumulates along a run (levels.hpp)

  Outcome o;
  o.solver = traits.name;
  RunObserver quiet;
  RunResult fin;  // the run whose diagnostics (and trace, snapshots) are reported
  long long work = 0;
  int n_used = 0;
  Recorder rec(scene, opt.record_trace, opt.record_trace);

  if (opt.resolution) {
    const int N = *opt.resolution;
    const int Nc = std::max(1, N / 2);
    WorkModel both = model;  // the run at N and its check at N/2
    both.work = [&model, N, Nc](double n, double t) {
      return model.work(n, t) * (1 + (static_cast<double>(Nc) / N) * (static_cast<double>(Nc) / N));
    };
    refuse_over_work(scene, opt, both, N, t_lb);
    const RunResult coarse = d.run(scene, Nc, quiet);
    fin = d.run(scene, N, rec);
    work = coarse.work + fin.work;
    const LevelRun c{coarse.ended, coarse.end, coarse.work, coarse.steps, coarse.event_class};
    const LevelRun f{fin.ended, fin.end, fin.work, fin.steps, fin.event_class};
    const double r = static_cast<double>(N) / Nc, ph = halving_order(d, scene, p);
    double err = N == Nc ? std::numeric_limits<double>::infinity()
                         : step_halving_error(c, f, mu, V0, ph) * (std::pow(2.0, ph) - 1) /
                               (std::pow(r, ph) - 1);
    err = std::max(err, floor_per_step * fin.steps);
    o.contact = summarize(scene, fin.end, fin.ended);
    o.accuracy.error_estimate = err;
    o.accuracy.method = "step-halving (order " + detail::sci(ph) + ", not extrapolated)";
    n_used = N;
    o.cost.levels = 1;
  } else if (!traits.extrapolate) {
    refuse_over_work(scene, opt, model, d.start_resolution(scene), t_lb);
    const PlainLevels pl = plain_levels(d, scene, opt, model, t_lb, p, fin);
    work = pl.work;
    o.contact = summarize(scene, fin.end, fin.ended);
    o.accuracy.error_estimate = std::max(pl.error, floor_per_step * fin.steps);
    o.accuracy.method = "level differences (order " + detail::sci(p) + ", not extrapolated)";
    n_used = pl.n;
    o.cost.levels = pl.levels;
    if (rec.active()) {
      fin = d.run(scene, pl.n, rec);
      work += fin.work;
    }
  } else {
    LevelSettings set;
    set.solver = o.solver.c_str();
    set.exponents = traits.error_exponents.empty() ? std::vector<double>{p, p + 1, p + 2}
                                                   : traits.error_exponents;
    set.n_start = d.start_resolution(scene);
    // The difference of the last two extrapolants understates the error of the better one
    // by a little at times (measured: the out-of-tree example's explicit midpoint over
    // φ0 = 10°…70° at --tol 1e-7, by up to 8%): the estimate is twice it, and the levels go
    // on until twice it meets --tol.
    set.tol = opt.effective_tol() / richardson_safety;
    set.mu = mu;
    set.V0 = V0;
    set.rounding_per_step = floor_per_step;
    set.short_table_factor = 3;  // little evidence of the asymptotic range with ≤ 3 levels
    set.work_growth = std::pow(2.0, 2.0);
    set.max_work = model.limit;
    set.progress = opt.progress;
    refuse_over_work(scene, opt, model, set.n_start, t_lb);
    // The next level's cost from the model, not a fixed growth: stop before a run that would
    // not fit (the best level so far stands, its estimate said).
    set.work_growth = model.work(2 * set.n_start, t_lb) / std::max(1.0, model.work(set.n_start, t_lb));
    int n_last = 0;
    const LevelSummary sum = extrapolate_levels(set, [&](int n) {
      fin = d.run(scene, n, quiet);
      n_last = n;
      return LevelRun{fin.ended, fin.end, fin.work, fin.steps, fin.event_class};
    });
    work = sum.work;
    o.contact = summarize(scene, sum.best, sum.ended);
    // Stalled above the tolerance, the levels' estimates are noise and the best of them is
    // their smallest, which understates as often as not: report twice it.
    o.accuracy.error_estimate = richardson_safety * (sum.error <= set.tol ? sum.error : 2 * sum.error);
    o.accuracy.method = "richardson (error exponents " + detail::sci(set.exponents.front()) +
                        ", " + detail::sci(set.exponents.size() > 1 ? set.exponents[1] : p + 1) +
                        ", …)";
    n_used = sum.n;
    o.cost.levels = sum.levels;
    // The trace and snapshots (and the diagnostics, if the best level was not the last)
    // come from one more run at the chosen resolution.
    if (rec.active() || sum.n != n_last) {
      fin = d.run(scene, sum.n, rec);
      work += fin.work;
    }
  }
  if (!fin.contacts.empty()) {
    set_contacts(o, fin.contacts, fin.contacts_complete);
  }
  o.diagnostics = fin.diagnostics;
  if (opt.record_trace) {
    o.trace = rec.take_trace();
    // A run that follows one contact records a few nodes past its end (for the end's
    // interpolation): cut there and close with the end state.
    if (fin.contacts.empty() && !o.trace.empty()) finish_trace(o.trace, scene, fin.end, fin.ended);
    o.snapshots = rec.take_snapshots();
  }
  o.cost.resolution = n_used;
  o.cost.work = work;
  o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}

// A discretisation as a Solver (core/solver.hpp), for the registry: make_entry<Driven<D>>().
template <Discretisation D>
struct Driven {
  static constexpr std::string_view name = D::name;
  static SolverTraits traits() { return D::traits(); }
  D discretisation{};
  Support supports(const Scene& scene) const { return discretisation.supports(scene); }
  Outcome solve(const Scene& scene, const SolverOptions& opt) const {
    return drive(discretisation, scene, opt);
  }
};

}  // namespace stringimpact
