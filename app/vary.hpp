// app/vary.hpp — what critical and sweep share: one scene key varied over [from, to] (their
// arguments and options, the checks before any solve, the solver chosen once for the scan),
// one solve per scan point, and the tally of the tolerance over a scan.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cli.hpp"
#include "app/critical.hpp"
#include "app/points.hpp"
#include "app/registry.hpp"
#include "app/sweep.hpp"
#include "core/report.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact::cli {

namespace si = stringimpact;

struct VaryArgs {
  std::string scene_path;
  std::string solver = std::string(si::auto_solver_name);
  std::vector<std::string> sets;
  std::string key;
  double from = 0, to = 0;
  double tol = 0, xtol = 0, min_jump = 0;
  int samples = si::CriticalOptions{}.samples;
  int points = si::SweepOptions{}.points;
  double x_scale = 1;
  std::string x_label;
  std::string plot_format = "png";  // sweep: --plot-format png|pdf|svg (checked by prepare_sweep)
  bool json = false, progress = false, force = false, strict = false;
  std::string output;
  CLI::Option *tol_opt = nullptr, *xtol_opt = nullptr, *min_jump_opt = nullptr;
  // sweep only: the grid, threads, shard. *_set: given on the command line.
  std::vector<std::string> grid;
  int jobs = 0;
  std::string shard;
  bool tol_set = false, jobs_set = false, from_set = false, to_set = false,
       points_set = false, x_scale_set = false;
  bool shard_from_env = true;  // merge: false (the parts were the shards)
  std::optional<std::string> scene_text;  // merge: the scene file's text from the manifest
};

// A solver failure at one value: exit 3, naming the value.
struct ValueFailure {
  std::string what;
};

// The scene of a scan: the manifest's text (merge) or the scene file (load_scene).
si::Scene load_vary_scene(const VaryArgs& a);

// The common checks of critical and sweep (exit 2 on any; nothing solved, nothing written):
// the options, the scene, the key and the scan values, the solver and its support at every
// scan value. Returns 0 and fills the outputs, or the exit code.
// With --solver auto the solver is chosen once for the scan (choose_solver over every scan
// value); `choice` is "auto" or "user", `note` auto's reason.
int prepare_vary(const VaryArgs& a, const std::string& verb, int scan_points, si::Scene& base,
                 const si::SolverEntry*& entry, std::string& choice, std::string& note,
                 si::SolverOptions& sopt, si::CriticalOptions& copt);

// Whether the tolerance was met, over the solves of a scan (settle_tolerance on each).
struct ToleranceTally {
  long long solves = 0, unmet = 0;
  double worst = 0, tol = 0;  // the largest unmet estimate, and where
  std::string worst_where, solver;

  void add(std::optional<bool> met, double e, std::optional<double> requested,
           const std::string& solver_name, const std::string& where) {
    ++solves;
    if (!met || *met) return;
    if (unmet++ == 0 || !(e <= worst)) {
      worst = e;
      worst_where = where;
    }
    tol = requested.value_or(0);
    solver = solver_name;
  }
  void add(const si::Outcome& o, const std::string& where) {
    add(o.accuracy.tolerance_met, si::tolerance_estimate(o), o.accuracy.requested_tol, o.solver,
        where);
  }
  void add(const si::PointRecord& r, const std::string& solver_name, const std::string& where) {
    add(r.tolerance_met, r.tolerance_estimate, r.requested_tol, solver_name, where);
  }
  // The one warning line of a scan, or "".
  std::string warning() const {
    if (unmet == 0) return "";
    char buf[160];
    std::snprintf(buf, sizeof buf, "largest error estimate %.2g > --tol %.3g at ", worst, tol);
    return "the tolerance was not met at " + std::to_string(unmet) + " of " +
           std::to_string(solves) + " solves: " + buf + worst_where + " (solver " + solver + ")";
  }
};

std::string g17(double x);  // "%.17g"

// "impactor.mass = 3.4566643619537363": a value of a scan, as messages name it.
std::string at_value(const std::string& key, double x);

// One solve; a contact that has not ended by t_max is a failure too (it has no duration:
// null in the run record; t_max in its place would be a false plateau). The tolerance is
// settled. `where` names the point. `not_ended`: as solve_scan_point (a grid keeps the state at
// t_max of a scene whose contact never ends).
si::Outcome solve_point(const si::SolverEntry& entry, const si::Scene& sc,
                        const si::SolverOptions& opt, const std::string& where,
                        si::NotEnded not_ended = si::NotEnded::fail);

// solve_point at one value of `key`, counted in `tally`.
si::Outcome solve_ended(const si::SolverEntry& entry, const si::Scene& sc,
                        const si::SolverOptions& opt, const std::string& key,
                        ToleranceTally& tally);

// How a scan names its solver: "moc", or "moc, chosen by --solver auto for the whole scan".
std::string scan_solver_label(const si::SolverEntry& entry, const std::string& choice);
// What follows a solver failure in a scan: auto's choice (the others, --solver NAME), or "".
std::string scan_failure_note(const si::SolverEntry& entry, const std::string& choice);

// Runs a scan over scene values; a failure at a value is exit 3 (naming the value), an
// invalid scene exit 2.
// `note` follows a solver failure (auto's choice, or "").
template <class F>
int scan_guarded(const si::SolverEntry& entry, const std::string& note, F&& scan) {
  try {
    scan();
  } catch (const ValueFailure& f) {
    return fail(exit_solver, f.what + note);
  } catch (const si::SolverError& e) {
    return fail(exit_solver, "solver '" + entry.name + "' failed: " + e.what() + note);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  return exit_ok;
}

// critical and sweep share their options (sweep: --vary or --grid, so not required there).
struct VaryOpts {
  CLI::Option *from = nullptr, *to = nullptr;
};
VaryOpts add_vary_options(CLI::App* cmd, VaryArgs& v, bool required);

}  // namespace stringimpact::cli
