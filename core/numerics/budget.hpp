// core/numerics/budget.hpp — refuse before working: a solve's work predicted from the scene and the
// resolution, and a refusal that says what the user can change.
//
// A solver describes its cost by `work(n, t_run)`: the work (its own unit) of the runs it
// must make at resolution n to cover [0, t_run], infinite where a run is impossible (too
// many steps, too much memory). Before starting, it calls refuse_over_work with the
// resolution of its first run and the shortest time any run must cover
// (run_length_lower_bound). Over the limit, SolverError names the predicted work and the
// limit and, fitting what the user gave, the largest --resolution that fits, or the run.t_max
// that would fit when even the coarsest --tol level is over.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "core/contact.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact {

struct WorkModel {
  std::string solver;                               // "moc"
  std::string unit;                                 // "grid-cell updates"
  double limit = 1e10;                              // in that unit
  std::string limit_note;                           // e.g. "a level": what the limit is per
  std::function<double(double n, double t_run)> work;
  // Optionally, the time steps of the longest run and their limit (moc: 2e6 a run).
  std::function<double(double n, double t_run)> steps;
  double max_steps = 0;
  bool fits(double n, double t_run) const {
    return work(n, t_run) <= limit && (!steps || steps(n, t_run) <= max_steps);
  }
};

// What every run of a solve covers at least: the first contact (core/contact.hpp) and, when
// the field is sampled, up to the last snapshot time (the run goes on to it).
inline double run_length_lower_bound(const Scene& scene, bool snapshots) {
  double t = contact_duration_lower_bound(scene);
  if (snapshots)
    for (double ts : scene.output.snapshot_times) t = std::max(t, std::min(ts, scene.run.t_max));
  return t;
}

namespace detail {
// A predicted figure for a message, to `digits` significant digits (%g); one past double range
// reads "over 1.8e+308", never "inf" or "nan". (The solvers' refusals: sci below, spectral's g3.)
inline std::string prediction_text(double x, int digits) {
  if (std::isinf(x)) return x > 0 ? "over 1.8e+308" : "under -1.8e+308";
  if (std::isnan(x)) return "(not defined)";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}
inline std::string sci(double x) { return prediction_text(x, 2); }
}  // namespace detail

// Throws SolverError unless model.work(n, t_run) <= model.limit. `n` is the resolution of the
// solve's first run (--resolution N, or the first --tol level); times are in the scene's unit
// and are also given in μ = m/(2ρa).
inline void refuse_over_work(const Scene& scene, const SolverOptions& opt, const WorkModel& model,
                             double n, double t_run) {
  if (model.fits(n, t_run)) return;
  const double work = model.work(n, t_run);
  using detail::sci;
  const double mu = scene.time_unit();
  const auto res = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", x);
    return std::string(buf);
  };
  std::string msg = model.solver + ": refused before starting: the run must cover at least " +
                    sci(t_run / mu) + " mu (mu = m/(2 rho a); ";
  msg += t_run >= scene.run.t_max ? std::string("run.t_max")
                                  : std::string("the first contact lasts at least that long");
  const double beta = scene.beta();
  if (beta > 0 && beta < 0.1 && t_run < scene.run.t_max)
    msg += ", ~1.84/beta mu on a soft support, beta = " + sci(beta);
  msg += "), which at resolution " + res(n) + " needs ~" + sci(work) + " " + model.unit;
  if (model.steps) msg += " over ~" + sci(model.steps(n, t_run)) + " time steps";
  msg += "; the limit is " + sci(model.limit) + " " + model.unit;
  if (model.steps) msg += " and " + sci(model.max_steps) + " time steps a run";
  if (!model.limit_note.empty()) msg += " (" + model.limit_note + ")";
  if (opt.resolution) {
    if (!model.fits(1, t_run)) {
      msg += "; no --resolution fits: lower run.t_max";
    } else {
      double lo = 1, hi = n;  // the largest resolution that fits
      while (hi - lo > 1) {
        const double mid = std::floor(lo + (hi - lo) / 2);
        (model.fits(mid, t_run) ? lo : hi) = mid;
      }
      msg += "; the largest --resolution that fits is " + res(lo);
    }
  } else {
    double lo = 0, hi = t_run;  // the longest run that fits at this resolution
    while (hi > 1e-300 && !model.fits(n, 0.5 * hi)) hi *= 0.5;
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      (model.fits(n, mid) ? lo : hi) = mid;
    }
    msg += "; even the coarsest level is over, whatever --tol: lower run.t_max to at most ~" +
           sci(lo / mu) + " mu (the state there is reported, the contact not ended)";
  }
  throw SolverError(msg);
}

}  // namespace stringimpact
