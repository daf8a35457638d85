// spectral/solve.cpp — SpectralDiscretisation: the solve as core's driver runs it
// (core/numerics/driver.hpp). The driver owns the levels (M, 2M, 4M, … extrapolated in 1/M),
// the --resolution estimate (step halving), the output rerun and accuracy.method; the context
// here owns what is spectral's between the runs:
//   - the box: sized to the contact found on the first level (and again whenever a run
//     outgrew its box and was redone on a grown one, run_sized); a run on a new box starts a
//     new table (RunResult::event_class) and reports the modes it used (RunResult::resolution);
//   - the budget: each run may spend what is left of max_work(scene) (kMaxWork, a quarter of
//     it for a contact that never ends); before a level the driver
//     stops if the next one (with its trace rerun) would not fit (LevelSettings::max_work and
//     work_growth, set here after every level from the calibrated prediction);
//   - the refusals before any work: the first two --tol levels (check_first_levels), the run
//     at N and its check at N/2 (check_resolution);
//   - fixed ends: the branch near a critical mass ratio (the force just before an arrival
//     within its resolution of 0): such a level is not settled (RunResult::settled), and a
//     solve whose last level is still unsettled is refused;
//   - very slow impacts (V0 < kLinearSpeed a): solved at kLinearSpeed a, each run's end state,
//     trace and snapshots scaled back (the problem is linear there: lengths and velocities
//     ∝ V0, times unchanged).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/contact.hpp"
#include "core/numerics/driver.hpp"
#include "spectral/detail.hpp"
#include "spectral/spectral.hpp"

namespace stringimpact::spectral {

using namespace detail;

namespace {

// Below this speed (relative to a) the problem is linear to rounding: the nonlinear terms
// (l'' ∝ V0², the factor a² − l'²) are V0/a smaller than the linear ones. Slower impacts are
// solved at this speed and scaled back, so that no square of a speed underflows (V0 = 1e-200
// a: E0 = 0 and K = 0/0).
constexpr double kLinearSpeed = 1e-30;

// The scene the runs solve, and the factor its speeds carry over the given one's.
Scene solved_scene(const Scene& scene, double& s) {
  const double a = scene.string.wave_speed(), V0 = scene.impactor.speed();
  s = 1;
  // (A weight P does not scale with V0: a moving load is solved as given, V0 = 0 included.)
  if (!(V0 < kLinearSpeed * a) || scene.impactor.force > 0) return scene;
  Scene fast = scene;
  s = kLinearSpeed * a / V0;
  fast.impactor.normal_speed *= s;
  fast.impactor.tangential_speed *= s;
  return fast;
}

Geometry geometry(const Scene& scene) {
  return scene.string.infinite() ? periodic_geometry(scene) : sine_geometry(scene);
}

// A run of the solved scene back in the given one's units (speed factor s).
void scale_back(SpectralRun& r, double x0, double s) {
  if (s == 1) return;
  const double k = 1 / s;
  r.end.v *= k;
  r.end.w *= k;
  r.end.u0 *= k;
  r.end.l = x0 + (r.end.l - x0) * k;
  auto& tr = r.trace;
  for (double& x : tr.u0) x *= k;
  for (double& x : tr.u0_dot) x *= k;
  for (double& x : tr.l) x = x0 + (x - x0) * k;
  for (double& x : tr.l_dot) x *= k;
  for (double& x : tr.contact_force) x *= k;
  for (double& x : tr.string_energy) x *= k * k;
  for (double& x : tr.point_energy) x *= k * k;
  for (auto& snap : r.snapshots)
    for (double& u : snap.u) u *= k;
}

WorkModel work_model_of(const Scene& scene, const Geometry& g, double limit) {
  WorkModel m;
  m.solver = "spectral";
  m.unit = "mode updates";
  m.limit = limit;
  m.work = [scene, g](double n, double t) {
    const RunCost c = g.predict(scene, n, g.plan.H0, t, false);
    return c.bytes > kMaxBytes ? std::numeric_limits<double>::infinity() : c.work;
  };
  return m;
}

}  // namespace

class SpectralState {
 public:
  SpectralState(const Scene& scene, const SolverOptions& opt, DriverSettings& S)
      : given_(scene), scene_(solved_scene(scene, speed_)), opt_(opt), set_(S.levels),
        g_(geometry(scene_)) {
    st_.horizon = g_.plan.H0;
    st_.progress = opt.progress;
    st_.reference_cache = make_start_reference_cache();
  }
  RunResult run(const RunRequest& req);
  // --resolution: the refusal is check_resolution's, at the first run (it names the largest
  // --resolution that fits); --tol: the first level's prediction.
  WorkModel work_model() const {
    return work_model_of(scene_, g_, opt_.resolution ? std::numeric_limits<double>::infinity()
                                                     : max_work(scene_));
  }
  void preflight() {
    check_first_levels(scene_, opt_, g_.plan, g_.resize, opt_.record_trace, g_.predict,
                       g_.resized);
  }
  bool revise(const LevelSummary& sum) {
    if (branch_uncertain()) throw SolverError(uncertain_reason(sum));
    return false;
  }
  bool retry(const SolverError& e, LevelSettings& s);
  void finish(const LevelSummary* sum, Outcome& o);

 private:
  int modes_for(const RunRequest& req);
  SpectralRun sized(int modes, bool trace, bool snaps, bool& grew);
  void size_to_contact(SpectralRun& r, bool trace, bool snaps, long long& work, bool& changed);
  void after_level(const SpectralRun& r, long long work);
  int event_class(const SpectralRun& r) const {
    return g_.events ? 2 * r.events + (r.ended_at_event ? 1 : 0) : 0;
  }
  bool branch_uncertain() const;
  std::string uncertain_reason(const LevelSummary& sum) const;

  const Scene& given_;
  double speed_ = 1;  // the solved scene's speeds over the given one's
  Scene scene_;
  const SolverOptions& opt_;
  LevelSettings& set_;
  Geometry g_;
  SpectralSettings st_;
  double spent_ = 0;       // mode updates of every run so far
  int levels_run_ = 0;
  int retries_ = 0;        // starts of the levels made finer (retry)
  int box_ = 0;            // boxes since the first level (a new box: a new table)
  double box_scale_ = 1;   // --resolution: the check's growth, carried to the answer
  std::vector<double> arrival_force_;  // min_arrival_force of every level
  SpectralRun check_, answer_;         // --resolution: their event data (no fields)
  // A compliant head: the largest force and compression and the loss of each level (by its
  // resolution) and of the last run that was not a check.
  struct Head {
    double force = 0, compression = 0, lost = 0;
  };
  std::map<int, Head> head_levels_;
  std::optional<Head> head_last_;
  // A moving load: the largest and smallest force and the largest deflection, likewise.
  struct Moving {
    double fmax = 0, fmin = 0, umax = 0;
  };
  std::map<int, Moving> moving_levels_;
  std::optional<Moving> moving_last_;
};

int SpectralState::modes_for(const RunRequest& req) {
  if (req.role == RunRole::check) {
    const long long R = req.fine_n, Mreq = static_cast<long long>(g_.answer_modes(double(R)));
    check_resolution(scene_, R, Mreq, g_.plan.H0, g_.plan.T, opt_.record_trace,
                     [this](const Scene& sc, double m, double H, double T, bool tr) {
                       return g_.predict(sc, g_.answer_modes(m), H, T, tr);
                     },
                     g_.coarse_modes);
    return static_cast<int>(g_.coarse_modes(double(Mreq)));
  }
  if (req.role == RunRole::answer && opt_.resolution)
    return static_cast<int>(g_.answer_modes(std::ceil(g_.answer_modes(req.n) * box_scale_)));
  return req.n;
}

SpectralRun SpectralState::sized(int modes, bool trace, bool snaps, bool& grew) {
  st_.max_work = max_work(scene_) - spent_;
  st_.level = levels_run_;
  auto [r, g] = run_sized(
      st_, modes, trace, snaps, scene_.run.t_max,
      [this](const SpectralSettings& s) { return g_.run(scene_, s); }, g_.grown, g_.grow_failure);
  spent_ += static_cast<double>(r.work);
  grew = g;
  return std::move(r);
}

// A level failed on the point passing the wave speed before any estimate (the driver stops
// at the best level on a failure after one: stop_on_level_failure): a front kicking a point
// that slides towards an end moves l' by more than a coarse step follows (on the random
// bounded family's x0 = 0.664, m = 3.58, φ0 = 41°, k = 1, --resolution 64 … 256 fail that way
// and 512 on answer). A finer level resolves the kick, so the levels start again twice as
// fine (the levels' records cleared; the box found is kept, and the work spent counts
// against the limit), at most kWaveSpeedRetries times, each new start refused at once
// (check_first_levels) when its first two levels would pass the work limit. Any other
// failure is the solve's.
constexpr int kWaveSpeedRetries = 5;
bool SpectralState::retry(const SolverError& e, LevelSettings& s) {
  if (!dynamic_cast<const WaveSpeedError*>(&e) || retries_ >= kWaveSpeedRetries)
    return false;
  ++retries_;
  levels_run_ = 0;
  box_ = 0;
  arrival_force_.clear();
  head_levels_.clear();
  moving_levels_.clear();
  s.n_start *= 2;
  Plan p = g_.plan;
  p.M0 = s.n_start;
  check_first_levels(scene_, opt_, p, g_.resize, opt_.record_trace, g_.predict, g_.resized);
  if (s.progress)
    std::fprintf(stderr,
                 "spectral: a level failed before any estimate (%s); starting at resolution %d\n",
                 e.what(), s.n_start);
  return true;
}

// The box sized to the contact the run found (plus a margin), and the run redone on it.
void SpectralState::size_to_contact(SpectralRun& r, bool trace, bool snaps, long long& work,
                                    bool& changed) {
  const double t_max = scene_.run.t_max;
  const double need = r.ended ? std::min(t_max, 1.15 * r.end.t + 8 * r.dt) : st_.horizon;
  if (!(need < 0.8 * st_.horizon)) return;
  const double old = st_.horizon;
  st_.horizon = need;
  const int M = static_cast<int>(g_.resized(st_.modes, old, need));
  bool grew = false;
  r = sized(M, trace, snaps, grew);
  work += r.work;
  changed = true;
}

// The next level's budget and predicted cost (the driver stops before it if it would not fit,
// with its trace rerun).
void SpectralState::after_level(const SpectralRun& r, long long work) {
  const RunCost nx = next_level_cost(scene_, g_.predict, st_.modes, st_.horizon, r,
                                     opt_.record_trace);
  set_.max_work = (max_work(scene_) - spent_) / (opt_.record_trace ? 2 : 1);
  set_.work_growth = nx.bytes > kMaxBytes
                         ? std::numeric_limits<double>::infinity()
                         : nx.work / std::max(1.0, static_cast<double>(work));
  if (g_.events) arrival_force_.push_back(r.min_arrival_force);
}

RunResult SpectralState::run(const RunRequest& req) {
  const bool trace = req.observer.wants_trace();
  const bool snaps = req.observer.active() && !req.observer.field_times().empty();
  const int modes = modes_for(req);
  bool grew = false;
  SpectralRun r = sized(modes, trace, snaps, grew);
  long long work = r.work;
  bool changed = grew;
  if (req.role == RunRole::level && g_.resize && (levels_run_ == 0 || grew))
    size_to_contact(r, trace, snaps, work, changed);
  if (req.role == RunRole::check) box_scale_ = double(st_.modes) / modes;
  if (r.compliant && req.role != RunRole::check) {
    const Head h{r.max_force, r.max_compression, r.energy_lost};
    head_last_ = h;
    if (req.role == RunRole::level) head_levels_[req.n] = h;
  }
  if (r.moving && req.role != RunRole::check) {
    const Moving mv{r.max_force, r.min_force, r.max_deflection};
    moving_last_ = mv;
    if (req.role == RunRole::level) moving_levels_[req.n] = mv;
  }
  if (req.role == RunRole::level) {
    if (changed && levels_run_ > 0) ++box_;
    after_level(r, work);
    ++levels_run_;
  }
  scale_back(r, given_.impactor.position, speed_);
  RunResult out;
  out.ended = r.ended;
  out.end = r.end;
  out.work = work;
  out.steps = static_cast<double>(r.steps);
  out.event_class = box_ * (1 << 20) + event_class(r);
  out.floor = r.end_floor;
  out.resolution = st_.modes;
  out.settled = req.role != RunRole::level || !branch_uncertain();
  out.diagnostics.energy_drift = r.energy_drift;
  // With a fixed end the wave momentum is not conserved (the ends take it up): reported 0.
  out.diagnostics.wave_momentum_drift = g_.momentum ? r.wave_momentum_drift : 0;
  if (trace) req.observer.points(std::move(r.trace));
  if (snaps) req.observer.fields(std::move(r.snapshots));
  if (req.role == RunRole::check) check_ = std::move(r);
  if (req.role == RunRole::answer) answer_ = std::move(r);
  return out;
}

// Near a critical mass ratio the force just before an arrival is near zero, and its error
// (O(M⁻²) there: the approaching fronts' u_xxx jumps are not subtracted) decides whether the
// contact ends before the arrival or goes on: all levels can agree on the wrong branch. Until
// that force is clearly larger than its change between the last two levels, it is uncertain.
bool SpectralState::branch_uncertain() const {
  const std::size_t k = arrival_force_.size();
  if (k < 2) return false;
  const double a = arrival_force_[k - 1], b = arrival_force_[k - 2];
  if (!(a < 1e299) || !(b < 1e299)) return false;
  // Forces at rounding level have no sign to settle (the exact one is positive there).
  if (std::max(std::abs(a), std::abs(b)) < 1e-10) return false;
  return std::abs(a) < 2 * std::abs(a - b);
}

std::string SpectralState::uncertain_reason(const LevelSummary& sum) const {
  const std::size_t k = arrival_force_.size();
  const std::string last = stringimpact::detail::sci(arrival_force_[k - 1]);
  const std::string before = stringimpact::detail::sci(arrival_force_[k - 2]);
  return "spectral: refused: the force just before a reflected front's arrival is " + last +
         " × 2ρa·v1 at the last level and " + before +
         " at the one before: it changes by more than its own size, so the levels run (up to "
         "resolution " + std::to_string(sum.n) +
         ") do not settle whether the contact ends before that arrival or goes on (a force "
         "near 0 there: a critical mass ratio; a larger one: levels not yet converged); try "
         "--solver moc, or --resolution with a larger N";
}

// --resolution with fixed ends: the end's noise floor, and no estimate (1) where the check
// and the answer are different pieces of the solution or its branch is not settled.
void SpectralState::finish(const LevelSummary* sum, Outcome& o) {
  if (head_last_) {  // the answer's level (not extrapolated: outside the estimate)
    Head h = *head_last_;
    if (sum && head_levels_.count(sum->n)) h = head_levels_.at(sum->n);
    o.contact.max_force = h.force;
    o.contact.max_compression = h.compression;
    o.contact.energy_lost = h.lost;
  }
  if (moving_last_) {  // the answer's level (not extrapolated: outside the estimate)
    Moving mv = *moving_last_;
    if (sum && moving_levels_.count(sum->n)) mv = moving_levels_.at(sum->n);
    o.contact.max_force = mv.fmax;
    o.contact.min_force = mv.fmin;
    o.contact.max_deflection = mv.umax;
    o.contact.steady_state_deflection = moving_load_steady_deflection(given_);
  }
  if (sum || !opt_.resolution || !g_.events) return;
  double& err = o.accuracy.error_estimate;
  err = std::max(err, answer_.end_floor);
  if (event_class(check_) != event_class(answer_)) err = 1;
  const double a = answer_.min_arrival_force, b = check_.min_arrival_force;
  if (a < 1e299 && b < 1e299 && std::abs(a) < 2 * std::abs(a - b)) err = 1;
}

SpectralContext::SpectralContext(const Scene& scene, const SolverOptions& opt, DriverSettings& s)
    : s_(std::make_unique<SpectralState>(scene, opt, s)) {}
SpectralContext::~SpectralContext() = default;
SpectralContext::SpectralContext(SpectralContext&&) noexcept = default;
RunResult SpectralContext::run(const RunRequest& req) { return s_->run(req); }
WorkModel SpectralContext::work_model() const { return s_->work_model(); }
void SpectralContext::preflight() { s_->preflight(); }
bool SpectralContext::revise(const LevelSummary& sum) { return s_->revise(sum); }
bool SpectralContext::retry(const SolverError& e, LevelSettings& s) { return s_->retry(e, s); }
void SpectralContext::finish(const LevelSummary* sum, Outcome& o) { s_->finish(sum, o); }

int SpectralDiscretisation::start_resolution(const Scene& scene) const {
  double s = 1;
  const double M0 = geometry(solved_scene(scene, s)).plan.M0;
  return static_cast<int>(std::min(M0, double(std::numeric_limits<int>::max() / 2)));
}

WorkModel SpectralDiscretisation::work_model(const Scene& scene) const {
  double s = 1;
  const Scene solved = solved_scene(scene, s);
  return work_model_of(solved, geometry(solved), max_work(solved));
}

// The policy (core/numerics/driver.hpp). Levels M0 · 2^k (at most 14), extrapolated in 1/M
// with the traits' exponents; the estimate is the table's (safety 1; stalled levels × 2), the
// run's floor the end's noise (bounded); no stop before four levels on the infinite string
// (its convergence in M is irregular on skew scenes below M ≈ 4096: with three, estimates fell
// short of the error) and three with an end; the answer the finest table's (a coarser table's
// smaller estimate is not the better answer there); a level that fails after an estimate (the work
// budget reached mid-run) stops the levels at the best. --resolution: step halving, order 2
// (F is only O(M⁻²) next to an arrival).
DriverSettings SpectralDiscretisation::settings(const Scene& scene, const SolverOptions&) const {
  double s = 1;
  const Scene solved = solved_scene(scene, s);
  DriverSettings S;
  S.path = geometry(solved).path;
  S.safety = 1;
  S.stalled_safety = 2;
  S.halving_order = 2;
  S.halving_floor_per_step = 0;
  S.need_estimate = true;
  LevelSettings& set = S.levels;
  set.exponents = traits().error_exponents;
  // The start reference (MOVING LOADS): no arrival, the fronts' chirp taken by the reference;
  // the error is the cut-off's step, O(M⁻³) from the first level (ratios 7.9 per doubling at
  // β = 10): the table starts at 3.
  if (start_reference_scene(solved)) set.exponents = {3, 4, 5, 6, 7};
  set.n_start = start_resolution(scene);
  set.max_levels = 14;
  set.rounding_per_step = 0;
  set.short_table_factor = 1;
  // Levels that converge irregularly: the answer's estimate × 3, after the levels (they stop
  // where they did; the cross-check's β = 10, φ0 = 20° at --tol 1e-6: error 6.7e-9 against a
  // table estimate of 2.5e-9).
  set.irregular_answer_factor = 3;
  set.max_work = max_work(scene);
  set.stop_on_level_failure = true;
  set.min_levels = scene.string.infinite() ? 4 : 3;
  set.keep_finest = true;
  return S;
}

SpectralContext SpectralDiscretisation::prepare(const Scene& scene, const SolverOptions& opt,
                                                DriverSettings& s) const {
  return SpectralContext(scene, opt, s);
}

}  // namespace stringimpact::spectral
