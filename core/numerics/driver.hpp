// core/numerics/driver.hpp — one driver for every discretisation (Boost.Odeint's split: the
// driver never looks inside the stepper, and what is recorded is an observer's business).
//
// A DISCRETISATION D provides (the concept below):
//   static SolverTraits traits();              order, error exponents, resolution unit (data)
//   Support supports(const Scene&) const;      yes, or "no, because …"
//   int start_resolution(const Scene&) const;  the first --tol level, in its resolution unit
//   WorkModel work_model(const Scene&) const;  the predicted work of one run (core/numerics/budget.hpp)
//   RunResult run(const Scene&, int n, RunObserver&) const;
//                                              one run at resolution n: its end state, work
//                                              and event structure; the observer is told every
//                                              time node and asked for the field where wanted
// and optionally
//   DriverSettings settings(const Scene&, const SolverOptions&) const;
//                                              the driver's policy as data (default below:
//                                              default_settings); and/or
//   Context prepare(const Scene&, const SolverOptions&, DriverSettings&) const;
//                                              a solve-scoped context (SolveContext below),
//                                              for a discretisation that keeps state between
//                                              its runs (a step map refined on a failure,
//                                              decisions revised from the levels, quantities
//                                              extrapolated beside the answer).
//
// THE DRIVER, drive(d, scene, options), owns what every solver needs:
//   the supports check and the timer; the work refusal before any run; the exact branch
//   (settings.exact: one run, its error declared); --resolution N: the run at N and the one at
//   N/2, the error estimated by halving with the declared order (step_halving_error, the one
//   formula); --tol: the levels (core/numerics/levels.hpp: one Richardson table, the
//   schedule, the rounding floor, the stall rule), retried while the context changes itself on
//   a failed level, passed again while it revises decisions, then extended for side
//   quantities (later contacts) while those miss the tolerance; with settings.extrapolate =
//   false, plain levels instead (plain_levels); the output rerun at the chosen resolution
//   (observers, so the levels themselves record nothing); the Outcome, with `contacts` (first
//   = `contact`), accuracy.method, the cost, and the honesty rules: an estimate is never below
//   the rounding floor; it is settings.safety times the table's, and settings.stalled_safety
//   times more when the levels stalled above --tol (the smallest of noisy estimates
//   understates); a run that cannot be estimated says so (infinite, or refused:
//   settings.need_estimate).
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
#include <optional>
#include <string>
#include <vector>

#include "core/contact.hpp"
#include "core/numerics/budget.hpp"
#include "core/numerics/levels.hpp"
#include "core/solver.hpp"

namespace stringimpact {

// One run's result as the driver sees it.
struct RunResult {
  bool ended = false;
  PointState end;              // state at the end of the first contact, or at t_max
  long long work = 0;          // in the discretisation's unit (WorkModel::unit)
  double steps = 0;            // time steps (for the rounding floor)
  int event_class = 0;         // runs that disagree cannot be extrapolated together
  double floor = 0;            // the run's own rounding floor of the summary (relative), if known
  // The resolution the run used, where it is not the one asked for (a box resized to the
  // contact: more modes); 0: the one asked for. The Richardson table steps in its 1/n.
  double resolution = 0;
  bool settled = true;         // false: not settled at this resolution (LevelRun::settled)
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
  virtual bool wants_trace() const { return false; }
  // At every time node: the point, the contact force m u0'' and the string's energy.
  virtual void point(double /*t*/, const PointState& /*s*/, double /*force*/,
                     double /*string_energy*/) {}
  // Or the whole time series at once, for a run that records its own (already cut at the
  // contact's end and closed with the end state).
  virtual void points(Trace /*trace*/) {}
  // Times at which the field u(x, t) is wanted (ascending), and how many points each.
  virtual const std::vector<double>& field_times() const {
    static const std::vector<double> none;
    return none;
  }
  virtual int field_points() const { return 0; }
  // The field at field_times()[k]; or every snapshot at once, for a run that samples its own.
  virtual void field(std::size_t /*k*/, Snapshot /*snap*/) {}
  virtual void fields(std::vector<Snapshot> /*snaps*/) {}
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
  bool wants_trace() const override { return trace_; }
  void point(double t, const PointState& s, double force, double es) override {
    if (trace_) out_.push(t, s.u0, s.v, s.l, s.w, force, es, point_energy(scene_, s));
  }
  void points(Trace trace) override {
    if (!trace_) return;
    out_ = std::move(trace);
    whole_ = true;
  }
  const std::vector<double>& field_times() const override { return times_; }
  int field_points() const override { return scene_.output.snapshot_points; }
  void field(std::size_t k, Snapshot snap) override {
    if (k < snaps_.size()) snaps_[k] = std::move(snap);
  }
  void fields(std::vector<Snapshot> snaps) override {
    if (!times_.empty()) snaps_ = std::move(snaps);
  }
  bool whole() const { return whole_; }  // handed over whole (points()), not node by node
  Trace take_trace() { return std::move(out_); }
  std::vector<Snapshot> take_snapshots() { return std::move(snaps_); }

 private:
  const Scene& scene_;
  bool trace_;
  std::vector<double> times_;
  Trace out_;
  std::vector<Snapshot> snaps_;
  bool whole_ = false;
};

// ---- The policy, as data ------------------------------------------------------------------
inline constexpr double richardson_safety = 2;  // the default settings' safety (below)

struct DriverSettings {
  LevelSettings levels;        // --tol: schedule, exponents, floors, stall rule, limits
  bool extrapolate = true;     // false: plain levels (their estimate from level differences)
  // The --tol estimate reported is safety × the table's (the levels aim at tol/safety), and
  // stalled_safety × that again where the levels stopped above it.
  double safety = richardson_safety;
  double stalled_safety = 2;
  // --resolution: the order the halving estimate assumes, and the rounding floor a step.
  double halving_order = 2;
  double halving_floor_per_step = 2e-15;
  // Passes of the levels while the context revises its decisions (SolveContext::revise).
  int passes = 1;
  // Side quantities (SolveContext::side_estimate): at most this many more levels, each
  // doubling the last, while their estimate is above --tol and the next level's predicted
  // work (the last one's × 4) stays within work_share of the levels' limit.
  struct Side {
    int max_levels = 0;
    double work_share = 0.2;
  } side;
  // Refuse (SolverError) where the levels end with no finite estimate …
  bool need_estimate = false;
  // … or stopped above --tol with an estimate above this (too far apart to trust); the
  // refusal ends with `stopped_advice`.
  double max_stopped_estimate = std::numeric_limits<double>::infinity();
  std::string stopped_advice;
  // An exact reduction: one run at `resolution` (or --resolution), whose error is `error`.
  struct Exact {
    double error = 0;
    std::string method;
    int resolution = 1;
  };
  std::optional<Exact> exact;
  std::string path;            // Cost::path ("fitted-grid", "closed-form", …)
};



// Optional: the order a discretisation's --resolution estimate (one halving) assumes on a
// given scene, where it is below the declared one (fd on a string with ends).
template <class D>
concept HasHalvingOrder = requires(const D d, const Scene& scene) {
  { d.halving_order(scene) } -> std::convertible_to<double>;
};
template <class D>
concept HasSettings = requires(const D d, const Scene& scene, const SolverOptions& opt) {
  { d.settings(scene, opt) } -> std::same_as<DriverSettings>;
};

// The default policy: today's for a discretisation that declares only its traits. Levels
// doubling from start_resolution, the traits' exponents (or p, p+1, p+2), a rounding floor of
// 2e-15 a step, three levels or fewer × 3, safety 2 (stalled: 4), the next level's cost from
// the work model.
template <class D>
DriverSettings default_settings(const D& d, const Scene& scene, const SolverOptions& opt) {
  const SolverTraits traits = D::traits();
  const double p = traits.order.value_or(2);
  DriverSettings s;
  s.extrapolate = traits.extrapolate;
  s.halving_order = p;
  if constexpr (HasHalvingOrder<D>) s.halving_order = std::min(p, static_cast<double>(d.halving_order(scene)));
  LevelSettings& set = s.levels;
  set.exponents = traits.error_exponents.empty() ? std::vector<double>{p, p + 1, p + 2}
                                                 : traits.error_exponents;
  set.n_start = d.start_resolution(scene);
  set.rounding_per_step = 2e-15;  // rounding accumulates along a run (levels.hpp)
  set.short_table_factor = 3;     // little evidence of the asymptotic range with ≤ 3 levels
  const WorkModel model = d.work_model(scene);
  set.max_work = model.limit;
  // The next level's cost from the model, not a fixed growth: stop before a run that would
  // not fit (the best level so far stands, its estimate said).
  const double t_lb = run_length_lower_bound(scene, opt.record_trace && !scene.output.snapshot_times.empty());
  set.work_growth = model.work(2 * set.n_start, t_lb) / std::max(1.0, model.work(set.n_start, t_lb));
  return s;
}

// ---- The solve context --------------------------------------------------------------------
// What a run is for: a --tol level, the --resolution check at N/2 (RunRequest::fine_n = N),
// the answer (--resolution N, or an exact run), a side level (later contacts), or the output
// rerun at the chosen resolution (its observer records).
enum class RunRole { level, check, answer, side, output };
struct RunRequest {
  int n = 0;
  RunRole role = RunRole::level;
  RunObserver& observer;
  int fine_n = 0;
};

// A context C has
//   RunResult run(const RunRequest&);
//   WorkModel work_model() const;               for the refusal before the first run
// and optionally (each detected; absent: the default in brackets)
//   void preflight();                           more refusals before the first run [none]
//   void begin_levels();                        before each attempt at the levels [none]
//   bool retry(const SolverError&, LevelSettings&);
//                                               a level failed before any estimate: change
//                                               the context (and the settings) and return
//                                               true to start the levels again [rethrow]
//   long long retry_work() const;               the work the failed runs spent [0]
//   bool revise(const LevelSummary&);           true: run the levels again [false]
//   std::optional<double> side_estimate(int n); the side quantities extrapolated over the
//                                               levels up to n, their worst estimate [none]
//   void side_accept(const RunResult&);         a side level that improved on the estimate
//   void finish(const LevelSummary*, Outcome&); contacts, diagnostics, notes from the
//                                               context's records (levels: null with
//                                               --resolution or an exact run) [none]
//   std::string method_note() const;            appended to accuracy.method, after finish [""]
template <class C>
concept SolveContext = requires(C c, const C cc, const RunRequest& req) {
  { c.run(req) } -> std::same_as<RunResult>;
  { cc.work_model() } -> std::same_as<WorkModel>;
};

// The context of a discretisation that keeps no state between runs: D::run.
template <class D>
class PlainContext {
 public:
  PlainContext(const D& d, const Scene& scene) : d_(d), scene_(scene) {}
  RunResult run(const RunRequest& r) { return d_.run(scene_, r.n, r.observer); }
  WorkModel work_model() const { return d_.work_model(scene_); }

 private:
  const D& d_;
  const Scene& scene_;
};

template <class D>
concept HasPrepare = requires(const D d, const Scene& scene, const SolverOptions& opt,
                              DriverSettings& s) {
  { d.prepare(scene, opt, s) } -> SolveContext;
};

template <class D>
auto make_context(const D& d, const Scene& scene, const SolverOptions& opt, DriverSettings& s) {
  if constexpr (HasPrepare<D>) return d.prepare(scene, opt, s);
  else return PlainContext<D>(d, scene);
}

// A discretisation: its traits, supports, first level and work model, and either run() (the
// plain context) or prepare() (a context of its own).
template <class D>
concept Discretisation =
    requires(const D d, const Scene& scene) {
      { D::name } -> std::convertible_to<std::string_view>;
      { D::traits() } -> std::same_as<SolverTraits>;
      { d.supports(scene) } -> std::same_as<Support>;
      { d.start_resolution(scene) } -> std::convertible_to<int>;
      { d.work_model(scene) } -> std::same_as<WorkModel>;
    } &&
    (HasPrepare<D> || requires(const D d, const Scene& scene, int n, RunObserver& obs) {
      { d.run(scene, n, obs) } -> std::same_as<RunResult>;
    });

namespace detail {

inline LevelRun as_level(const RunResult& r) {
  return LevelRun{r.ended, r.end, r.work, r.steps, r.event_class, r.floor, r.resolution,
                  r.settled};
}

// "richardson (error exponents 2, 4, 6, ...)": the one wording of the extrapolated method.
inline std::string richardson_method(const std::vector<double>& exponents) {
  std::string m = "richardson (error exponents";
  for (std::size_t k = 0; k < std::min<std::size_t>(3, exponents.size()); ++k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %g,", exponents[k]);
    m += buf;
  }
  m += " ...)";
  return m;
}

template <class C>
void preflight(C& ctx) {
  if constexpr (requires { ctx.preflight(); }) ctx.preflight();
}
template <class C>
void begin_levels(C& ctx) {
  if constexpr (requires { ctx.begin_levels(); }) ctx.begin_levels();
}
template <class C>
bool retry(C& ctx, const SolverError& e, LevelSettings& set, long long& work) {
  if constexpr (requires { ctx.retry(e, set); }) {
    const bool again = ctx.retry(e, set);
    if constexpr (requires { ctx.retry_work(); }) work += ctx.retry_work();
    return again;
  } else {
    return false;
  }
}
template <class C>
bool revise(C& ctx, const LevelSummary& sum) {
  if constexpr (requires { ctx.revise(sum); }) return ctx.revise(sum);
  else return false;
}
template <class C>
void finish(C& ctx, const LevelSummary* sum, Outcome& o) {
  if constexpr (requires { ctx.finish(sum, o); }) ctx.finish(sum, o);
}
template <class C>
std::string method_note(const C& ctx) {
  if constexpr (requires { ctx.method_note(); }) return ctx.method_note();
  else return {};
}

// More levels for the side quantities while their estimate is above the tolerance, until they
// stall (Stall); the estimate left at the best of them.
template <class C>
void side_levels(C& ctx, const DriverSettings& S, int n_last, long long last_work,
                 long long& work) {
  if constexpr (requires(int n) { ctx.side_estimate(n); }) {
    const std::optional<double> first = ctx.side_estimate(n_last);
    if (!first) return;
    double worst = *first;
    const LevelSettings& set = S.levels;
    Stall stall(set.patience, worst);
    RunObserver quiet;
    int n = n_last, best_n = n_last;
    for (int extra = 0; extra < S.side.max_levels && worst > set.tol; ++extra) {
      if (static_cast<double>(last_work) * 4 > S.side.work_share * set.max_work) break;
      n *= 2;
      const RunResult r = ctx.run({n, RunRole::side, quiet});
      work += r.work;
      last_work = r.work;
      const double w = ctx.side_estimate(n).value_or(worst);
      if (stall.stops(w, worst)) break;  // no longer improving
      if (w > worst) continue;
      worst = w;
      best_n = n;
      ctx.side_accept(r);
    }
    ctx.side_estimate(best_n);
  }
}

}  // namespace detail

// --tol, extrapolated: the levels (retried, revised), the refusals, the side levels. Returns
// the summary; `fin` is the last level's run, `n_last` its resolution.
template <class C>
LevelSummary tolerance_levels(C& ctx, DriverSettings& S, RunResult& fin, int& n_last,
                              long long& work) {
  LevelSettings& set = S.levels;
  RunObserver quiet;
  LevelSummary sum;
  for (int pass = 0; pass < S.passes; ++pass) {
    for (;;) {
      detail::begin_levels(ctx);
      try {
        sum = extrapolate_levels(set, [&](int n) {
          fin = ctx.run({n, RunRole::level, quiet});
          work += fin.work;
          n_last = n;
          return detail::as_level(fin);
        });
        break;
      } catch (const SolverError& e) {
        if (!detail::retry(ctx, e, set, work)) throw;
      }
    }
    if (!detail::revise(ctx, sum)) break;
  }
  if (S.need_estimate && !std::isfinite(sum.error))
    throw SolverError(std::string(set.solver) +
                      ": no error estimate: the run's events (the contact's end, a wave's "
                      "arrival at the point) differed at every level up to resolution " +
                      std::to_string(sum.n) + "; try --resolution, or another solver");
  if (!(sum.error <= S.max_stopped_estimate) && !(sum.error <= set.tol))
    throw SolverError(std::string(set.solver) + ": refused: " +
                      (sum.stopped_by.empty() ? std::string("the levels stopped improving")
                                              : sum.stopped_by) +
                      ", and the levels run are too far apart to trust (estimate " +
                      detail::sci(sum.error) + ", above " + detail::sci(S.max_stopped_estimate) +
                      ")" + (S.stopped_advice.empty() ? "" : ": " + S.stopped_advice));
  detail::side_levels(ctx, S, n_last, fin.work, work);
  return sum;
}

template <Discretisation D>
DriverSettings settings_of(const D& d, const Scene& scene, const SolverOptions& opt) {
  if constexpr (HasSettings<D>) return d.settings(scene, opt);
  else return default_settings(d, scene, opt);
}

namespace detail {

// What a solve's branches fill in, and the drive() they share.
struct Solve {
  const Scene& scene;
  const SolverOptions& opt;
  DriverSettings& S;
  Recorder& rec;
  double t_lb;                   // the shortest time any run covers
  Outcome o;
  RunResult fin;                 // the run whose diagnostics (and trace, snapshots) are reported
  long long work = 0;
  int n_used = 0;
  std::optional<LevelSummary> levels;  // --tol, extrapolated
  // The run that recorded (the trace and snapshots): its resolution and, in words, which it
  // is (Outcome::trace_level). 0: none recorded.
  int trace_n = 0;
  std::string trace_description;
};

// An exact reduction: one run, its error declared. Its resolution is --resolution where the
// reduction has one (settings: exact.resolution > 0), else the declared one.
template <class C>
void exact_answer(C& ctx, Solve& s) {
  const DriverSettings::Exact& x = *s.S.exact;
  const int N = x.resolution > 0 && s.opt.resolution ? *s.opt.resolution : x.resolution;
  s.fin = ctx.run({N, RunRole::answer, s.rec});
  s.trace_n = N;
  s.trace_description = "the answer's run (an exact solver: the summary is this run)";
  s.work = s.fin.work;
  s.o.contact = summarize(s.scene, s.fin.end, s.fin.ended);
  s.o.accuracy.error_estimate = x.error;
  s.o.accuracy.method = x.method;
  s.n_used = N;
  s.o.cost.levels = 1;
}

// --resolution N: the check at N/2 first, then the answer at N; the error by step halving.
template <class C>
void halving_answer(C& ctx, Solve& s) {
  const int N = *s.opt.resolution;
  const int Nc = std::max(1, N / 2);
  const WorkModel model = ctx.work_model();
  WorkModel both = model;  // the run at N and its check at N/2
  both.work = [&model, N, Nc](double n, double t) {
    return model.work(n, t) * (1 + (static_cast<double>(Nc) / N) * (static_cast<double>(Nc) / N));
  };
  refuse_over_work(s.scene, s.opt, both, N, s.t_lb);
  RunObserver quiet;
  const RunResult coarse = ctx.run({Nc, RunRole::check, quiet, N});
  s.fin = ctx.run({N, RunRole::answer, s.rec});
  s.trace_n = N;
  s.trace_description = "the answer's run at --resolution " + std::to_string(N) +
                        ", not extrapolated (the summary is this run)";
  s.work = coarse.work + s.fin.work;
  const double rc = coarse.resolution > 0 ? coarse.resolution : Nc;
  const double rf = s.fin.resolution > 0 ? s.fin.resolution : N;
  const double r = rf / rc, ph = s.S.halving_order;
  const LevelSettings& set = s.S.levels;
  double err = rf == rc ? std::numeric_limits<double>::infinity()
                        : step_halving_error(as_level(coarse), as_level(s.fin), set.mu, set.V0,
                                             ph) *
                              (std::pow(2.0, ph) - 1) / (std::pow(r, ph) - 1);
  err = std::max(err, s.S.halving_floor_per_step * s.fin.steps);
  s.o.contact = summarize(s.scene, s.fin.end, s.fin.ended);
  s.o.accuracy.error_estimate = err;
  s.o.accuracy.method = "step-halving (order " + sci(ph) + ", not extrapolated)";
  s.n_used = static_cast<int>(rf);
  s.o.cost.levels = 1;
}

// --tol without extrapolation: plain levels, then the output rerun if it records.
template <class C>
void plain_answer(C& ctx, Solve& s, double p) {
  const LevelSettings& set = s.S.levels;
  refuse_over_work(s.scene, s.opt, ctx.work_model(), set.n_start, s.t_lb);
  preflight(ctx);
  const WorkModel model = ctx.work_model();
  const auto growth = [&](int n) {  // the next level's work over this one's, from the model
    return model.work(2.0 * n, s.t_lb) / std::max(1.0, model.work(n, s.t_lb));
  };
  RunObserver quiet;
  const PlainLevels pl = plain_levels(set, s.opt.effective_tol(), p, growth, [&](int n) {
    s.fin = ctx.run({n, RunRole::level, quiet});
    return as_level(s.fin);
  });
  s.work = pl.work;
  s.o.contact = summarize(s.scene, s.fin.end, s.fin.ended);
  s.o.accuracy.error_estimate = std::max(pl.error, set.rounding_per_step * s.fin.steps);
  s.o.accuracy.method = "level differences (order " + sci(p) + ", not extrapolated)";
  s.n_used = pl.n;
  s.o.cost.levels = pl.levels;
  if (s.rec.active()) {
    s.fin = ctx.run({pl.n, RunRole::output, s.rec});
    s.work += s.fin.work;
    s.trace_n = pl.n;
    s.trace_description =
        "the finest level, not extrapolated (the summary is this level; --tol without "
        "extrapolation)";
  }
}

// --tol, extrapolated: the levels (tolerance_levels), the estimate with its safety factors,
// then one more run at the chosen resolution for the trace and snapshots (and for the
// diagnostics, if the best level was not the last).
template <class C>
void richardson_answer(C& ctx, Solve& s) {
  const LevelSettings& set = s.S.levels;
  refuse_over_work(s.scene, s.opt, ctx.work_model(), set.n_start, s.t_lb);
  preflight(ctx);
  int n_last = 0;
  s.levels = tolerance_levels(ctx, s.S, s.fin, n_last, s.work);
  const LevelSummary& sum = *s.levels;
  s.o.contact = summarize(s.scene, sum.best, sum.ended);
  s.o.accuracy.error_estimate =
      s.S.safety * (sum.error <= set.tol ? sum.error : s.S.stalled_safety * sum.error);
  s.o.accuracy.method = richardson_method(set.exponents);
  s.n_used = sum.n;
  s.o.cost.levels = sum.levels;
  if (s.rec.active() || sum.n != n_last) {
    s.fin = ctx.run({sum.n, RunRole::output, s.rec});
    s.work += s.fin.work;
    s.trace_n = sum.n;
    s.trace_description =
        "the best level, not extrapolated (the summary is extrapolated over " +
        std::to_string(sum.levels) + " levels)";
  }
}

// Which run recorded (Outcome::trace_level), after the summary is final: its resolution (the
// one it used, where not the one asked for), and how far its end of the first contact is
// from the summary's, relative as the levels compare them.
inline TraceLevel trace_level_of(const Solve& s) {
  TraceLevel t;
  t.resolution = s.fin.resolution > 0 ? std::llround(s.fin.resolution) : s.trace_n;
  t.description = s.trace_description;
  const PointState rec = end_state(summarize(s.scene, s.fin.end, s.fin.ended));
  t.difference_from_summary =
      s.fin.ended != s.o.contact.ended
          ? 1.0
          : state_distance(rec, end_state(s.o.contact), s.S.levels.mu, s.S.levels.V0);
  return t;
}

// The outcome's contacts, diagnostics (then the context's), notes, trace and snapshots.
template <class C>
void finish_outcome(C& ctx, Solve& s) {
  Outcome& o = s.o;
  if (!s.fin.contacts.empty()) set_contacts(o, s.fin.contacts, s.fin.contacts_complete);
  o.diagnostics = s.fin.diagnostics;
  finish(ctx, s.levels ? &*s.levels : nullptr, o);
  if (const std::string note = method_note(ctx); !note.empty()) o.accuracy.method += note;
  if (s.levels && !s.levels->stopped_by.empty())
    o.accuracy.method += "; stopped at the best level: " + s.levels->stopped_by;
  if (s.opt.record_trace) {
    const bool whole = s.rec.whole();
    o.trace = s.rec.take_trace();
    // A run that follows one contact records a few nodes past its end (for the end's
    // interpolation): cut there and close with the end state.
    if (!whole && s.fin.contacts.empty() && !o.trace.empty())
      finish_trace(o.trace, s.scene, s.fin.end, s.fin.ended);
    o.snapshots = s.rec.take_snapshots();
    o.trace_level = trace_level_of(s);
  }
  o.cost.resolution = s.n_used;
  o.cost.work = s.work;
}

}  // namespace detail

template <Discretisation D>
Outcome drive(const D& d, const Scene& scene, const SolverOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  if (const Support s = d.supports(scene); !s) throw SolverError(s.reason);
  const SolverTraits traits = D::traits();
  DriverSettings S = settings_of(d, scene, opt);
  LevelSettings& set = S.levels;
  set.solver = D::name.data();
  set.mu = scene.time_unit();  // μ; a massless moving force's own unit (Scene::time_unit)
  set.V0 = scene.speed_scale();
  set.progress = opt.progress;
  set.tol = opt.effective_tol() / S.safety;
  auto ctx = make_context(d, scene, opt, S);
  Recorder rec(scene, opt.record_trace, opt.record_trace);
  const bool want_field = opt.record_trace && !scene.output.snapshot_times.empty();
  detail::Solve s{scene, opt, S, rec, run_length_lower_bound(scene, want_field), {}, {}, 0, 0, {}, 0, {}};
  s.o.solver = traits.name;
  s.o.cost.path = S.path;
  if (S.exact) detail::exact_answer(ctx, s);
  else if (opt.resolution) detail::halving_answer(ctx, s);
  // Plain levels estimate at the halving order where the discretisation declares a lower one
  // for this scene (fd on a string with ends: 0.5), as --resolution does.
  else if (!S.extrapolate)
    detail::plain_answer(ctx, s, std::min(traits.order.value_or(2), S.halving_order));
  else detail::richardson_answer(ctx, s);
  detail::finish_outcome(ctx, s);
  s.o.cost.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::move(s.o);
}

// A discretisation as a Solver (core/solver.hpp), for the registry: make_entry<Driven<D>>().
template <Discretisation D>
struct Driven {
  static constexpr std::string_view name = D::name;
  static SolverTraits traits() { return D::traits(); }
  D discretisation{};
  Support supports(const Scene& scene) const { return discretisation.supports(scene); }
  // The policy drive() runs it with on `scene` (what `solvers --json` shows).
  DriverSettings settings(const Scene& scene, const SolverOptions& opt) const {
    return settings_of(discretisation, scene, opt);
  }
  Outcome solve(const Scene& scene, const SolverOptions& opt) const {
    return drive(discretisation, scene, opt);
  }
};

}  // namespace stringimpact
