// app/main.cpp — the command-line program.
//
//   stringimpact run [SCENE.toml] [--solver NAME] [--set section.key=value]...
//                    [--tol TOL | --resolution N] [--json] [--output DIR [--force]] [--progress]
//   stringimpact solvers [SCENE.toml] [--set ...]
//   stringimpact --version
//
// Exit codes: 0 success; 2 bad input (usage, scene, solver choice, output directory);
// 3 the solver failed; 1 an internal error. On any error nothing is written to stdout
// or to the output directory; messages go to stderr.
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/registry.hpp"
#include "core/report.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

#ifndef STRINGIMPACT_VERSION
#define STRINGIMPACT_VERSION "unknown"
#endif

namespace si = stringimpact;

namespace {

constexpr int exit_ok = 0, exit_internal = 1, exit_input = 2, exit_solver = 3;

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

int fail(int code, const std::string& msg) {
  std::cerr << "stringimpact: error: " << msg << "\n";
  return code;
}

// SceneError's message, with CLI flags ("--output") named as options, not scene keys.
std::string describe(const si::SceneError& e) {
  const std::string& key = e.key();
  if (key.rfind("--", 0) == 0) {
    const std::string prefix = "scene key '" + key + "': ";
    std::string reason = e.what();
    if (reason.rfind(prefix, 0) == 0) reason.erase(0, prefix.size());
    return "option '" + key + "': " + reason;
  }
  return e.what();
}

std::string names_of(const std::vector<const si::SolverEntry*>& list) {
  std::string out;
  for (const auto* e : list) {
    if (!out.empty()) out += ", ";
    out += e->name;
  }
  return out;
}

std::vector<const si::SolverEntry*> all_solvers() {
  std::vector<const si::SolverEntry*> out;
  for (const auto& e : si::solver_registry()) out.push_back(&e);
  return out;
}

// supports() must answer, but a stub or a bug that throws counts as "no".
si::Support ask_support(const si::SolverEntry& e, const si::Scene& scene) {
  try {
    return e.supports(scene);
  } catch (const std::exception& ex) {
    return si::Support::no(std::string("supports() failed: ") + ex.what());
  }
}

si::Scene load_scene(const std::string& path, const std::vector<std::string>& sets) {
  return path.empty() ? si::parse_scene(si::default_scene_toml(), sets, "<default scene>")
                      : si::parse_scene_file(path, sets);
}

struct RunArgs {
  std::string scene_path;
  std::string solver = std::string(si::solver_registry().front().name);
  std::vector<std::string> sets;
  double tol = 0;
  int resolution = 0;
  bool json = false;
  std::string output;
  bool force = false;
  bool progress = false;
  CLI::Option* tol_opt = nullptr;
  CLI::Option* res_opt = nullptr;
};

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

  si::Scene scene;
  try {
    scene = load_scene(a.scene_path, a.sets);
    if (!a.output.empty()) si::check_output_dir(a.output, a.force);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }

  const si::SolverEntry* entry = si::find_solver(a.solver);
  if (!entry)
    return fail(exit_input, "unknown solver '" + a.solver + "'; available: " +
                                names_of(all_solvers()));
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
    return fail(exit_solver, "solver '" + entry->name + "' failed: " + e.what());
  }
  if (outcome.solver.empty()) outcome.solver = entry->name;

  // 3. Report. A non-finite number in the outcome is a SolverError from the writers.
  try {
    std::vector<std::filesystem::path> written;
    std::string text;
    if (a.json)
      text = si::outcome_to_json(scene, outcome).dump(2) + "\n";
    else
      text = si::outcome_summary(scene, outcome);
    if (!a.output.empty()) written = si::write_outputs(a.output, a.force, scene, outcome);
    std::cout << text << std::flush;
    for (const auto& p : written) std::cerr << "wrote " << p.string() << "\n";
  } catch (const si::SolverError& e) {
    return fail(exit_solver, "solver '" + entry->name + "' produced a bad outcome: " + e.what());
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  return exit_ok;
}

int list_solvers(const std::string& scene_path, const std::vector<std::string>& sets) {
  si::Scene scene;
  try {
    scene = load_scene(scene_path, sets);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  const std::string which = scene_path.empty() ? "the default scene" : scene_path;
  bool first = true;
  for (const auto& e : si::solver_registry()) {
    const si::Support s = ask_support(e, scene);
    std::cout << e.name << (first ? " (default)" : "") << "\n"
              << "    " << e.summary << "\n"
              << "    " << which << ": " << (s ? "supported" : "not supported: " + s.reason)
              << "\n";
    first = false;
  }
  return exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stringimpact: a point mass striking a taut string", "stringimpact"};
  app.set_version_flag("--version", "stringimpact " STRINGIMPACT_VERSION);
  app.require_subcommand(1);

  RunArgs ra;
  CLI::App* run_cmd = app.add_subcommand("run", "run a scene with one solver");
  run_cmd->add_option("scene", ra.scene_path, "scene file (TOML); default: the built-in scene");
  run_cmd->add_option("--solver", ra.solver, "solver name (see `stringimpact solvers`)")
      ->capture_default_str();
  run_cmd->add_option("--set", ra.sets, "override a scene key: section.key=value (repeatable)")
      ->allow_extra_args(false);
  ra.tol_opt = run_cmd->add_option("--tol", ra.tol, "target relative accuracy, in (0, 1)");
  ra.res_opt = run_cmd->add_option("--resolution", ra.resolution,
                                   "raw resolution (solver's unit), no extrapolation");
  ra.tol_opt->excludes(ra.res_opt);
  run_cmd->add_flag("--json", ra.json, "print one JSON object on stdout");
  CLI::Option* out_opt =
      run_cmd->add_option("--output", ra.output, "write time series, snapshots, plots to DIR");
  run_cmd->add_flag("--force", ra.force, "allow --output into a non-empty directory")
      ->needs(out_opt);
  run_cmd->add_flag("--progress", ra.progress, "report progress on stderr");

  std::string ls_scene;
  std::vector<std::string> ls_sets;
  CLI::App* ls_cmd = app.add_subcommand("solvers", "list the solvers and whether they support a scene");
  ls_cmd->add_option("scene", ls_scene, "scene file (TOML); default: the built-in scene");
  ls_cmd->add_option("--set", ls_sets, "override a scene key: section.key=value (repeatable)")
      ->allow_extra_args(false);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // help and version go to stdout, errors to stderr
    return code == 0 ? exit_ok : exit_input;
  }

  try {
    if (*run_cmd) return run(ra);
    if (*ls_cmd) return list_solvers(ls_scene, ls_sets);
  } catch (const std::exception& e) {
    return fail(exit_internal, std::string("internal error: ") + e.what());
  }
  return exit_internal;
}
