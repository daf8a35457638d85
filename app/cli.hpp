// app/cli.hpp — what the verbs of the command-line program share: the exit codes, the error
// line, SceneError's wording for a flag, the scene a verb starts from, the solver names in
// messages; and, per verb, the function that adds its subcommand to the CLI11 app (defined in
// app/run.cpp, solvers_verb.cpp, critical_verb.cpp, sweep_verb.cpp, merge.cpp, validate_verb.cpp).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/registry.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

#ifndef STRINGIMPACT_VERSION
#define STRINGIMPACT_VERSION "unknown"
#endif

namespace stringimpact::cli {

// 0 success; 1 an internal error; 2 bad input; 3 the solver failed, or (--strict) the
// tolerance was not met.
constexpr int exit_ok = 0, exit_internal = 1, exit_input = 2, exit_solver = 3;

std::string num(double x);  // as an ostream prints it

// "stringimpact: error: MSG" on stderr; returns `code`.
int fail(int code, const std::string& msg);

// SceneError's message, with CLI flags ("--output") named as options, not scene keys.
std::string describe(const SceneError& e);

std::string names_of(const std::vector<const SolverEntry*>& list);  // "moc, spectral, …"
std::vector<const SolverEntry*> all_solvers();                      // in registration order

// supports() must answer, but a stub or a bug that throws counts as "no".
Support ask_support(const SolverEntry& e, const Scene& scene);

// The scene file at `path` (empty: the built-in default scene) with the --set overrides.
Scene load_scene(const std::string& path, const std::vector<std::string>& sets);

// Writes a verb's results; a non-finite number in them is the solver's fault (exit 3), a
// bad output directory bad input (exit 2).
template <class F>
int report_guarded(const SolverEntry& entry, F&& report) {
  try {
    report();
  } catch (const SolverError& e) {
    return fail(exit_solver, "solver '" + entry.name + "' produced a bad outcome: " + e.what());
  } catch (const SceneError& e) {
    return fail(exit_input, describe(e));
  }
  return exit_ok;
}

// --plot-format png|pdf|svg (default png) on `cmd`, into `format`: checked by the verb
// (parse_plot_format, app/output.hpp) before anything runs; an unknown one is exit 2.
void add_plot_format_option(CLI::App* cmd, std::string& format);

// A verb: its subcommand, and what runs when it was the one given (after parsing).
struct Verb {
  CLI::App* command = nullptr;
  std::function<int()> run;
};

// Each adds its subcommand, with its options, to `app`; main adds them in this order (the
// order of --help).
Verb add_run(CLI::App& app);
Verb add_solvers(CLI::App& app);
Verb add_critical(CLI::App& app);
Verb add_sweep(CLI::App& app);
Verb add_merge(CLI::App& app);
Verb add_validate(CLI::App& app);

}  // namespace stringimpact::cli
