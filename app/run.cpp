// app/run.cpp — `stringimpact run`: one scene, one solver (by name or --solver auto); the
// record as a table or JSON on stdout, and with --output the run's files (app/output.hpp).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/output.hpp"
#include "app/plugins.hpp"
#include "app/registry.hpp"
#include "core/report.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace si = stringimpact;

namespace stringimpact::cli {

namespace {

struct RunArgs {
  std::string scene_path;
  std::string solver = std::string(si::auto_solver_name);
  std::vector<std::string> sets;
  double tol = 0;
  int resolution = 0;
  bool json = false;
  std::string output;
  std::string plot_format = "png";
  bool force = false;
  bool progress = false;
  bool strict = false;
  CLI::Option* tol_opt = nullptr;
  CLI::Option* res_opt = nullptr;
};

// The solvers that support every one of `scenes`, but `except`.
std::vector<const si::SolverEntry*> able_for(const std::vector<si::Scene>& scenes,
                                             const si::SolverEntry* except) {
  std::vector<const si::SolverEntry*> able;
  for (const auto* e : si::auto_order()) {
    if (e == except) continue;
    bool ok = true;
    for (const auto& sc : scenes) ok = ok && ask_support(*e, sc);
    if (ok) able.push_back(e);
  }
  return able;
}

// What a solver failure says when auto chose the solver: the others that would do.
std::string auto_failure_note(const std::string& choice, const std::vector<si::Scene>& scenes,
                              const si::SolverEntry* entry) {
  if (choice != "auto") return "";
  const auto able = able_for(scenes, entry);
  return "\n  (" + entry->name + " was chosen by --solver auto" +
         (able.empty() ? "; no other solver supports the scene)"
                       : "; others that support the scene: " + names_of(able) +
                             ", use --solver NAME)");
}

int run(const RunArgs& a) {
  // 1. Everything that can be checked is checked before the solver runs.
  si::SolverOptions opt;
  if (a.tol_opt->count()) {
    if (!(std::isfinite(a.tol) && a.tol > 0 && a.tol < 1))
      return fail(exit_input, "--tol must be a finite number in (0, 1), got " + num(a.tol));
    opt.tol = a.tol;
  }
  if (a.res_opt->count()) {
    if (a.resolution < 1)
      return fail(exit_input, "--resolution must be >= 1, got " + std::to_string(a.resolution));
    opt.resolution = a.resolution;
  }
  opt.record_trace = !a.output.empty();
  opt.progress = a.progress;

  const std::optional<si::PlotFormat> plot_format = si::parse_plot_format(a.plot_format);
  if (!plot_format) return fail(exit_input, si::plot_format_error(a.plot_format));

  si::Scene scene;
  try {
    scene = load_scene(a.scene_path, a.sets);
    if (!a.output.empty()) si::check_output_dir(a.output, a.force);  // a printable path too
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }

  // Auto at the --tol asked for (none with --resolution): registry.hpp, choose_solver.
  const si::ResolvedSolver resolved =
      si::resolve_solver(a.solver, {scene}, opt.resolution ? std::nullopt : opt.tol);
  if (!resolved.entry) return fail(exit_input, resolved.error);
  const si::SolverEntry* entry = resolved.entry;
  const std::string& choice = resolved.choice;
  const std::string& choice_note = resolved.note;
  if (const si::Support s = ask_support(*entry, scene); !s) {
    std::vector<const si::SolverEntry*> able;
    for (const auto* e : all_solvers())
      if (e != entry && ask_support(*e, scene)) able.push_back(e);
    std::string msg = "solver '" + entry->name + "' does not support this scene: " + s.reason;
    msg += able.empty() ? "\n  no other solver supports it either (registered: " +
                              names_of(all_solvers()) + ")"
                        : "\n  solvers that do: " + names_of(able) + " (use --solver NAME)";
    return fail(exit_input, msg);
  }

  // 2. Solve.
  si::Outcome outcome;
  try {
    const auto t0 = std::chrono::steady_clock::now();
    outcome = entry->solve(scene, opt);
    const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
    if (outcome.cost.wall_seconds == 0) outcome.cost.wall_seconds = dt.count();
  } catch (const si::SolverError& e) {
    return fail(exit_solver, "solver '" + entry->name + "' failed: " + e.what() +
                                 auto_failure_note(choice, {scene}, entry));
  }
  if (outcome.solver.empty()) outcome.solver = entry->name;
  outcome.solver_choice = choice;
  outcome.solver_choice_note = choice_note;
  outcome.plugin = si::outcome_plugin(*entry);
  si::settle_tolerance(outcome, opt);
  if (a.progress) std::cerr << si::done_line(outcome) << "\n";
  const std::string unmet = si::tolerance_warning(outcome);
  if (!unmet.empty()) std::cerr << "stringimpact: warning: " << unmet << "\n" << std::flush;
  // A contact that had not ended by run.t_max: said, exit 0 (a state, not an error; --strict
  // is about the tolerance only).
  if (const std::string open = si::contact_warning(scene, outcome); !open.empty())
    std::cerr << "stringimpact: warning: " << open << "\n" << std::flush;

  // 3. Report. A non-finite number in the outcome is a SolverError from the record's writer
  // (outcome_to_json), made for the summary too so that it is exit 3 there as well. An
  // unmet tolerance with --strict: the record is printed and written all the same, exit 3.
  const int rc = report_guarded(*entry, [&] {
    std::vector<std::filesystem::path> written;
    std::vector<std::string> messages;
    const nlohmann::json record = si::outcome_to_json(scene, outcome);
    const std::string text =
        a.json ? record.dump(2) + "\n" : si::outcome_summary(scene, outcome);
    if (!a.output.empty())
      written = si::write_outputs(a.output, a.force, scene, outcome, &messages, *plot_format);
    std::cout << text << std::flush;
    for (const auto& m : messages) std::cerr << m << "\n";
    for (const auto& p : written) std::cerr << "wrote " << p.string() << "\n";
  });
  if (rc == exit_ok && a.strict && !unmet.empty())
    return fail(exit_solver, "--strict: the tolerance was not met");
  return rc;
}

}  // namespace

Verb add_run(CLI::App& app) {
  auto ra = std::make_shared<RunArgs>();
  CLI::App* run_cmd = app.add_subcommand("run", "run a scene with one solver");
  run_cmd->add_option("scene", ra->scene_path, "scene file (TOML); default: the built-in scene");
  run_cmd->add_option("--solver", ra->solver, "solver name (see `stringimpact solvers`)")
      ->capture_default_str();
  run_cmd->add_option("--set", ra->sets, "override a scene key: section.key=value (repeatable)")
      ->allow_extra_args(false);
  ra->tol_opt = run_cmd->add_option("--tol", ra->tol, "target relative accuracy, in (0, 1)");
  ra->res_opt = run_cmd->add_option("--resolution", ra->resolution,
                                   "raw resolution (solver's unit), no extrapolation");
  ra->tol_opt->excludes(ra->res_opt);
  run_cmd->add_flag("--json", ra->json, "print one JSON object on stdout");
  CLI::Option* out_opt =
      run_cmd->add_option("--output", ra->output, "write time series, snapshots, plots to DIR");
  run_cmd->add_flag("--force", ra->force, "allow --output into a non-empty directory")
      ->needs(out_opt);
  add_plot_format_option(run_cmd, ra->plot_format);
  run_cmd->add_flag("--progress", ra->progress, "report progress on stderr");
  run_cmd->add_flag("--strict", ra->strict, "exit 3 if the tolerance was not met");
  return {run_cmd, [ra] { return run(*ra); }};
}

}  // namespace stringimpact::cli
