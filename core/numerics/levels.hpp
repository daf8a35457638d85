// core/numerics/levels.hpp — the tolerance-driven driver shared by the grid solvers.
//
// A solver supplies `run_at(n)`: one run at resolution n (its own unit: steps per μ,
// modes, …) returning the end state. The driver refines n level by level (doubling, or the
// Bulirsch sequence: LevelSettings::fine_sequence), extrapolates the
// contact summary to zero step (core/numerics/richardson.hpp) and stops when the estimate of the
// relative error meets the tolerance — or when more levels no longer help: two levels
// without improvement, or an estimate that jumps while already near the rounding floor.
// It keeps the best level's result, and never reports an estimate below that floor.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/contact.hpp"
#include "core/numerics/richardson.hpp"
#include "core/solver.hpp"

namespace stringimpact {

// The quantities extrapolated and compared: t*, u0'(t*), l'(t*), l(t*), u0(t*).
inline std::array<double, 5> summary_vector(const PointState& e) {
  return {e.t, e.v, e.w, e.l, e.u0};
}
inline PointState from_summary_vector(const std::array<double, 5>& q) {
  PointState e;
  // (+ 0.0: an extrapolated zero, the central impact's l' and slide, can come out as −0)
  e.t = q[0]; e.v = q[1]; e.w = q[2] + 0.0; e.l = q[3] + 0.0; e.u0 = q[4];
  return e;
}
// The end state a contact summary reports (t*, u0', l', the slide, u0): what two solves are
// compared by.
inline PointState end_state(const ContactSummary& c) {
  PointState e;
  e.t = c.duration;
  e.v = c.normal_velocity;
  e.w = c.tangential_velocity;
  e.l = c.slide;
  e.u0 = c.deflection;
  return e;
}
// Their scales for relative errors: the duration, V0, V0, V0 t*, V0 μ.
inline std::array<double, 5> summary_scales(const PointState& e, double mu, double V0) {
  const double ts = std::max(e.t, mu * 1e-3);
  return {ts, V0, V0, V0 * ts, V0 * mu};
}
inline double relative_error(const std::array<double, 5>& diff, const PointState& e, double mu,
                             double V0) {
  const auto sc = summary_scales(e, mu, V0);
  double err = 0;
  for (int q = 0; q < 5; ++q) err = std::max(err, std::abs(diff[q]) / sc[q]);
  return err;
}
// How far the end state a is from b, relative in b's scales: what the levels compare runs
// (and the trace with the summary) by.
inline double state_distance(const PointState& a, const PointState& b, double mu, double V0) {
  const auto x = summary_vector(a), y = summary_vector(b);
  std::array<double, 5> d{};
  for (int q = 0; q < 5; ++q) d[q] = x[q] - y[q];
  return relative_error(d, b, mu, V0);
}

// One run's result as the driver sees it.
struct LevelRun {
  bool ended = false;
  PointState end;
  long long work = 0;
  double steps = 0;  // time steps of the run (for the rounding floor)
  // Which piece of the solution the end fell in (e.g. how many reflected waves reached the
  // point before it). Levels that disagree cannot be extrapolated together.
  int event_class = 0;
  double floor = 0;  // the run's own rounding floor of the summary, relative (if it knows it)
  double resolution = 0;  // the resolution the run used, where not the one asked for (0: n)
  // false: the run's answer is not settled yet (a branch its discretisation cannot decide at
  // this resolution): the levels do not stop at it for meeting the tolerance.
  bool settled = true;
};

struct LevelSettings {
  const char* solver = "";            // for progress lines and messages
  std::vector<double> exponents;      // error expansion in the step
  int n_start = 8;                    // resolution of level 0
  double tol = SolverOptions::default_tol;
  double mu = 1, V0 = 1;              // scales of the summary
  int max_levels = 10;                // n_start · 2^9 at most (either sequence)
  double rounding_per_step = 0;       // floor of the estimate: this × steps of the finest
  double short_table_factor = 1;      // estimate × this while the table has ≤ 3 levels
  double work_growth = 4;             // the next level costs this × the last (n doubled)
  // The resolutions: n_start · 2^k (false), or n_start · 1, 3/2, 2, 3, 4, 6, … (true; the
  // Bulirsch sequence, n_start even): the same extrapolated accuracy from a finest level
  // 1.5× to 2× coarser, where the error expands smoothly in 1/n.
  bool fine_sequence = false;
  // The estimate × this where the window's levels converge irregularly
  // (window_is_irregular: an error component Richardson does not remove). 1: off.
  double irregular_factor = 1;
  // The same, applied to the answer's estimate only, after the levels stopped (they stop
  // where the table's own estimate met the tolerance). 1: off.
  double irregular_answer_factor = 1;
  double max_work = 4e10;             // stop (keep the best) before exceeding this …
  bool throw_over_work = false;       // … or refuse with a SolverError
  // A level that throws a SolverError after an earlier level gave an estimate: stop there and
  // keep the best (LevelSummary::stopped_by says why), instead of failing the solve.
  bool stop_on_level_failure = false;
  // Levels without improvement before the driver stops (2; moc on a refined map, whose
  // coarsest levels do not resolve the refinement's edges: 3).
  int patience = 2;
  // The fewest levels in the table before the levels may stop for meeting the tolerance (both
  // err < tol and err < tol/10); 0: three for err < tol, two for err < tol/10.
  int min_levels = 0;
  // The rate estimate (rate_estimate below): > 0 turns it on, the factor G on the observed
  // convergence ratio; with it the levels stop for meeting the tolerance only at four levels or
  // more (a table of three has one ratio, and that one compares a raw level: no rate).
  double rate_safety = 0;
  // The smallest ratio ρ̂ the rate estimate takes (0: none): the answer's error is then taken as
  // at least rate_floor × the table's estimate (its distance to the previous best), for a
  // discretisation whose bests' ratios jump after the first levels (integral's skew path).
  double rate_floor = 0;
  // The fewest levels before the levels stop for err < tol (tenth: for err < tol/10): min_levels,
  // else four with the rate estimate, else three (two for err < tol/10).
  std::size_t least_levels(bool tenth) const {
    if (min_levels > 0) return static_cast<std::size_t>(min_levels);
    return rate_safety > 0 ? 4 : tenth ? 2 : 3;
  }
  // true: the answer is the finest level's table, its estimate as it stands, not the level with
  // the smallest estimate (a discretisation whose coarse tables' estimates are not to be
  // preferred to a finer table's: spectral, whose convergence in M is irregular).
  bool keep_finest = false;
  // The estimate is at least this × the distance between the last two levels' raw (not
  // extrapolated) results (0: off), for a discretisation whose levels carry a component that
  // does not expand smoothly and shows only at finer levels than those that met the tolerance
  // (moc on a map refined after the kicks of reflected fronts: 0.25, docs/notes/moc.md).
  double raw_floor = 0;
  bool progress = false;
};

// When more levels buy nothing: after `patience` levels in a row that improve neither on the
// best estimate nor on the level before. A level still improving on the one before does not
// stall: two coarse levels can agree by chance, and counting every level worse than the best
// would stop the levels long before they converge.
class Stall {
 public:
  // `first`: an estimate the levels start from (none: every level improves on the one before).
  explicit Stall(int patience, double first = std::numeric_limits<double>::infinity())
      : patience_(patience), prev_(first) {}
  // A level's estimate `err` against the best so far: true when the levels should stop.
  bool stops(double err, double best) {
    stalled_ = err <= best || err < prev_ ? 0 : stalled_ + 1;
    prev_ = err;
    return stalled_ >= patience_;
  }
  void restart() { prev_ = std::numeric_limits<double>::infinity(); }  // a new table

 private:
  int patience_, stalled_ = 0;
  double prev_;
};

struct LevelSummary {
  PointState best;      // extrapolated end state
  bool ended = false;
  double error = std::numeric_limits<double>::infinity();
  int n = 0;            // resolution of the best level
  int levels = 0;       // levels in its fit
  long long work = 0;   // total over all levels run
  std::string stopped_by;  // why the levels stopped before the tolerance: a failed level
                           // (set.stop_on_level_failure) or the work limit (not throw_over_work)
};

// Whether the window's levels converge irregularly. For each triple of consecutive levels
// the differences shrink by a ratio whose relative departure δ from the leading term's,
// (h₀ᵖ − h₁ᵖ)/(h₁ᵖ − h₂ᵖ), falls steadily as the levels enter the asymptotic range; irregular:
// in some quantity whose differences stand well above the rounding floor (relative
// `floor`), |δ| grows by more than 0.02 from one triple to the next (docs/notes/moc.md: the
// sliding point between unequal ends whose window agreed with itself and was 4e-7 off).
template <std::size_t K>
bool window_is_irregular(const Extrapolation<K>& table, const LevelSettings& set,
                         const PointState& e, double floor) {
  const std::size_t w = table.window_size();
  if (w < 4 || set.exponents.empty()) return false;
  const double p = set.exponents.front();
  const auto sc = summary_scales(e, set.mu, set.V0);
  const double noise = std::max(1e3 * floor, 1e-12);
  for (std::size_t q = 0; q < K; ++q) {
    double last = -1;  // |δ| of the previous triple (−1: none usable)
    for (std::size_t k = 0; k + 2 < w; ++k) {
      const double h0 = std::pow(table.step(k), p), h1 = std::pow(table.step(k + 1), p),
                   h2 = std::pow(table.step(k + 2), p);
      const double d1 = table.value(k + 1)[q] - table.value(k)[q],
                   d2 = table.value(k + 2)[q] - table.value(k + 1)[q];
      if (!(std::abs(d2) > noise * sc[q]) || !(std::abs(d1) > noise * sc[q])) {
        last = -1;
        continue;
      }
      const double delta = std::abs((d1 / d2) / ((h0 - h1) / (h1 - h2)) - 1);
      if (last >= 0 && delta > last + 0.02) return true;
      last = delta;
    }
  }
  return false;
}

// The error of the best value from the rate at which the best values converge. The table's
// estimate e (Extrapolation::error) is the distance to the previous best: the error of that
// one, not of the best. With d_k the relative distance of the best at level k to the best
// before it, the bests converge by ρ_k = d_k / d_{k−1} a level, and the best's own error is
// about d_k ρ_{k+1}. The next ratio is not known, and ρ grows from level to level while the
// window fills (on moc's central impacts 1e-4, 1e-2, 0.05, 0.13: docs/notes/estimates.md). It is
// taken as ρ̂ = S·max(ρ_k, ρ_{k−1})·max(1, ρ_k/ρ_{k−1}): the larger of the last two ratios,
// grown by as much again as the last growth, × S = set.rate_safety. Returned: e × min(1, ρ̂),
// but never below min(e, max(kRateNoiseFloor, 8 × the level's rounding floor)): near the
// floor the distances are the levels' rounding, not the expansion (moc's skew β = 0.01: an
// error of 1.1e-10 at a floor of 4.6e-11; the integral's central β = 0.01: 4.4e-14 at 12,000
// steps). Needs the bests of four levels of one table.
inline constexpr double kRateNoiseFloor = 1e-13;
inline double rate_estimate(double e, const std::vector<std::array<double, 5>>& bests,
                            const PointState& end, const LevelSettings& set, double floor) {
  const std::size_t n = bests.size();
  if (set.rate_safety <= 0 || n < 4) return e;
  std::array<double, 3> d{};  // d_{k−2}, d_{k−1}, d_k
  for (std::size_t j = 0; j < 3; ++j) {
    std::array<double, 5> diff{};
    for (int q = 0; q < 5; ++q) diff[q] = bests[n - 3 + j][q] - bests[n - 4 + j][q];
    d[j] = relative_error(diff, end, set.mu, set.V0);
  }
  if (!(d[0] > 0 && d[1] > 0)) return e;
  const double r1 = d[1] / d[0], r2 = d[2] / d[1];
  const double rho = std::max(set.rate_floor,
                              set.rate_safety * std::max(r1, r2) * std::max(1.0, r2 / r1));
  return std::max(e * std::min(1.0, rho), std::min(e, std::max(kRateNoiseFloor, 8 * floor)));
}

// Balance residuals (energy, momentum) at the contact's end, extrapolated over an answer's
// levels like the answer (moc on an infinite string, integral): `ns` holds the resolutions
// of the levels run, in order; the window ends at the last level of resolution n_best and
// spans at most `used` levels; residual(k, last) gives level k's pair (last: the window's
// last level, to check k against), or nullopt where it has none (then nothing is
// extrapolated: nullopt).
template <class Residual>
std::optional<std::array<double, 2>> extrapolate_residuals(const std::vector<int>& ns, int n_best,
                                                           int used,
                                                           const std::vector<double>& exponents,
                                                           Residual&& residual) {
  int last = static_cast<int>(ns.size()) - 1;
  while (last >= 0 && ns[last] != n_best) --last;
  if (last < 0) return std::nullopt;
  used = std::clamp(used, 1, last + 1);
  Extrapolation<2> table(exponents);
  for (int k = last - used + 1; k <= last; ++k) {
    const std::optional<std::array<double, 2>> r = residual(k, last);
    if (!r) return std::nullopt;
    table.add(1.0 / ns[k], *r);
  }
  return table.best();
}

// --progress: one line a level, as soon as its estimate is known (the last level's included).
inline void progress_line(const LevelSettings& set, int level, int n, double err, long long work,
                          long long total) {
  std::fprintf(stderr, "%s: level %d, resolution %d, error estimate %.2e, work %.3g (%.3g in all)\n",
               set.solver, level, n, err, static_cast<double>(work), static_cast<double>(total));
}

template <class RunAt>
LevelSummary extrapolate_levels(const LevelSettings& set, RunAt&& run_at) {
  Extrapolation<5> table(set.exponents);
  std::vector<std::array<double, 5>> bests;  // the table's best after each of its levels
  LevelSummary out;
  bool out_irregular = false;  // the best level's window converged irregularly
  bool have_prev = false, prev_ended = false;
  int prev_class = 0;
  int n = set.n_start;
  Stall stall(set.patience);
  double prev_floor = 0;  // the level before's (a floor that falls is not rounding's)
  // The last level's extrapolated summary (for the check after the loop).
  std::array<double, 5> last{};
  int last_n = 0;
  double last_floor = 0;
  PointState prev_raw{};  // the level before's raw result (raw_floor)
  bool have_raw = false;
  // max_levels counts doublings: the fine sequence takes two levels for each.
  const int max_levels = set.fine_sequence ? 2 * set.max_levels - 1 : set.max_levels;
  for (int level = 0; level < max_levels; ++level) {
    LevelRun r;
    try {
      r = run_at(n);
    } catch (const SolverError& e) {
      if (!set.stop_on_level_failure || !std::isfinite(out.error)) throw;
      out.stopped_by = "the level at resolution " + std::to_string(n) + " failed (" + e.what() +
                       ")";
      if (set.progress) std::fprintf(stderr, "%s: %s\n", set.solver, out.stopped_by.c_str());
      break;
    }
    out.work += r.work;
    if (r.resolution > 0) n = static_cast<int>(r.resolution);
    if (have_prev && (r.ended != prev_ended || r.event_class != prev_class)) {
      // The event structure changed (an end near t_max, or near a wave's arrival): restart.
      table.clear();
      bests.clear();
      have_raw = false;
      out.error = std::numeric_limits<double>::infinity();
      stall.restart();
    }
    have_prev = true;
    prev_ended = r.ended;
    prev_class = r.event_class;
    table.add(1.0 / n, summary_vector(r.end));
    last = table.best();
    bests.push_back(last);
    last_n = n;
    const double floor = std::max(set.rounding_per_step * r.steps, r.floor);
    prev_floor = last_floor;
    last_floor = floor;
    double err = std::numeric_limits<double>::infinity();
    if (table.size() >= 2) {
      err = relative_error(table.error(), r.end, set.mu, set.V0);
      if (table.size() <= 3) err *= set.short_table_factor;
      const bool irregular = (set.irregular_factor != 1 || set.irregular_answer_factor != 1) &&
                             window_is_irregular(table, set, r.end, floor);
      if (irregular)
        err *= set.irregular_factor;
      else
        err = rate_estimate(err, bests, r.end, set, floor);
      err = std::max(err, floor);
      if (set.raw_floor > 0 && have_raw)
        err = std::max(err, set.raw_floor * state_distance(r.end, prev_raw, set.mu, set.V0));
      if (set.progress) progress_line(set, level, n, err, r.work, out.work);
      // Past the rounding floor: the estimate jumped well above the best, which lies near a
      // floor that is rounding's. A measured floor that fell 4x or more since the last level
      // is the samples' smooth part, not rounding (rounding does not fall as the steps
      // shrink; docs/notes/moc.md has the bounded skew scene where a coarse level's floor
      // read 5.6e-4).
      const bool floor_is_rounding = !(floor < 0.25 * prev_floor);
      if (err > 10 * out.error && out.error < 100 * floor && floor_is_rounding) {
        if (out.error > set.tol) {
          char note[200];
          std::snprintf(note, sizeof note,
                        "the level at resolution %d jumped to %.2g, at the rounding floor "
                        "(%.2g relative)",
                        n, err, floor);
          out.stopped_by = note;
        }
        break;
      }
      if (stall.stops(err, out.error)) {
        if (out.error > set.tol) {
          char note[160];
          std::snprintf(note, sizeof note,
                        "%d levels up to resolution %d did not improve on the estimate",
                        set.patience, n);
          out.stopped_by = note;
        }
        break;
      }
      if (err <= out.error || set.keep_finest) {
        out.error = err;
        out.best = from_summary_vector(table.best());
        out.ended = r.ended;
        out.n = n;
        out.levels = static_cast<int>(std::min<std::size_t>(table.size(), 6));
        out_irregular = irregular;
      }
      if (r.settled && err < set.tol && table.size() >= set.least_levels(false)) break;
      if (r.settled && err < 0.1 * set.tol && table.size() >= set.least_levels(true)) break;
    } else {
      if (set.progress) progress_line(set, level, n, err, r.work, out.work);
      if (level == 0) {
        out.best = r.end;  // a single level: the plain result, error unknown
        out.ended = r.ended;
        out.n = n;
        out.levels = 1;
      }
    }
    prev_raw = r.end;
    have_raw = true;
    const bool up_half = set.fine_sequence && level % 2 == 0;  // × 3/2 (else × 4/3 or × 2)
    const double ratio = !set.fine_sequence ? 2.0 : up_half ? 1.5 : 4.0 / 3.0;
    const double n_next = ratio * n;
    const double predicted =
        static_cast<double>(r.work) * std::pow(set.work_growth, std::log2(ratio));
    if (predicted > set.max_work) {
      if (!set.throw_over_work) {
        // (a table that met the tolerance but has fewer levels than least_levels asks for
        // stops here without a note: its estimate stands as the table's)
        if (!(out.error <= set.tol)) {
          char note[200];
          std::snprintf(note, sizeof note,
                        "the next level, resolution %.0f, was predicted at ~%.2g units of work, "
                        "over the limit of %.2g a level",
                        n_next, predicted, set.max_work);
          out.stopped_by = note;
        }
        break;
      }
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "%s: refused before level %d: reaching --tol %.3g needs the next level, "
                    "resolution %.0f, predicted at ~%.2g units of work (the limit is %.2g a "
                    "level); the error estimate so far is %.2g: loosen --tol to at least that",
                    set.solver, level + 1, set.tol, n_next, predicted, set.max_work, err);
      throw SolverError(buf);
    }
    if (n > std::numeric_limits<int>::max() / 2) break;  // the resolution is an int
    if (level + 1 == max_levels && out.error > set.tol && out.stopped_by.empty())
      out.stopped_by = "the levels reached their most, " + std::to_string(max_levels) +
                       " (resolution " + std::to_string(n) + ")";
    n = !set.fine_sequence ? 2 * n : up_half ? n / 2 * 3 : n / 3 * 4;
  }
  // Stopped at a best level before the last one run: the levels after it disagreed with the
  // best estimate's expansion, so the best answer is only as good as its distance to the
  // last level's, less that level's own rounding floor. The last level's value has an error
  // of its own: twice the distance (docs/notes/moc.md has the two cases behind this rule).
  if (out_irregular) out.error *= set.irregular_answer_factor;
  if (last_n > 0 && last_n != out.n && std::isfinite(out.error) && out.levels > 1) {
    out.error = std::max(out.error, 2 * state_distance(from_summary_vector(last), out.best,
                                                       set.mu, set.V0) -
                                        last_floor);
  }
  return out;
}

// --tol without extrapolation, for a discretisation whose levels converge unevenly
// (DriverSettings::extrapolate = false): n doubles from set.n_start until the estimate of the
// finest level, 2 max(|d_k|, |d_{k−1}|)/(2^p − 1) with d_k the relative difference of the
// summaries at n_k and n_{k−1} (more where the differences shrink slower than 2^−p), is at
// most `tol`, or the next level would pass set.max_work (growth(n): the next level's work over
// this one's; then the finest so far stands, its estimate said). Never the level with the
// smallest estimate: among uneven estimates the smallest understates.
struct PlainLevels {
  double error = std::numeric_limits<double>::infinity();
  int n = 0, levels = 0;
  long long work = 0;
};
template <class Growth, class RunAt>
PlainLevels plain_levels(const LevelSettings& set, double tol, double p, Growth&& growth,
                         RunAt&& run_at) {
  const double factor = 2 / (std::pow(2.0, p) - 1);
  PlainLevels out;
  int n = set.n_start;
  LevelRun prev, fin;
  double d_prev = std::numeric_limits<double>::infinity();
  for (int level = 0; level < 24; ++level) {
    fin = run_at(n);
    out.work += fin.work;
    out.n = n;
    out.levels = level + 1;
    if (level > 0) {
      double dk = 1;  // runs that disagree on the ending (or the event structure) say nothing
      if (fin.ended == prev.ended && fin.event_class == prev.event_class) {
        dk = state_distance(prev.end, fin.end, set.mu, set.V0);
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
    if (set.progress)
      std::fprintf(stderr, "%s: level %d, resolution %d, error estimate %.2e\n", set.solver,
                   level, n, out.error);
    if (level >= 2 && out.error <= tol) break;
    // The next level's work: this one's, measured, times the model's growth (the model alone
    // knows only a lower bound of the run's length).
    if (n > std::numeric_limits<int>::max() / 2 ||
        static_cast<double>(fin.work) * growth(n) > set.max_work)
      break;
    prev = fin;
    n *= 2;
  }
  return out;
}

// The raw knob: the error of a run at n estimated from one at n/2, for order p. The
// asymptotic estimate |f − c|/(2^p − 1) is exact only in the limit: before it, the next
// term of the expansion makes it understate by a little (the conformance suite's order case
// sees it), so the estimate is twice it: still below the unextrapolated difference |f − c|
// for p ≥ 2.
inline constexpr double step_halving_safety = 2;
inline double step_halving_error(const LevelRun& coarse, const LevelRun& fine, double mu,
                                 double V0, double p = 2) {
  if (coarse.ended != fine.ended) return 1;
  std::array<double, 5> d{};
  const auto a = summary_vector(coarse.end), b = summary_vector(fine.end);
  for (int q = 0; q < 5; ++q) d[q] = step_halving_safety * (b[q] - a[q]) / (std::pow(2.0, p) - 1);
  return relative_error(d, fine.end, mu, V0);
}

}  // namespace stringimpact
