// app/main.cpp — the command-line program.
//
//   stringimpact run [SCENE.toml] [--solver NAME|auto] [--set section.key=value]...
//                    [--tol TOL | --resolution N] [--json] [--output DIR [--force]] [--progress]
//                    [--strict]
//   stringimpact solvers [SCENE.toml] [--set ...] [--json | --markdown]
//   stringimpact critical [SCENE.toml] --vary KEY --from A --to B [--solver NAME] [--set ...]
//                    [--tol TOL] [--xtol XTOL] [--samples N] [--min-jump J] [--json] [--progress]
//                    [--strict]
//   stringimpact sweep [SCENE.toml] --vary KEY --from A --to B [--points N] [--solver NAME]
//                    [--set ...] [--tol TOL] [--x-scale S] [--x-label NAME] --output DIR
//                    [--force] [--progress] [--strict]
//   stringimpact validate [--solver NAME]... [--json] [--quick] [--output DIR [--force]]
//                    [--progress]
//   stringimpact --version
//
// --solver auto, the default of run, critical and sweep: an exact reduction when the scene has
// one, otherwise the fastest solver that supports it, by the solvers' traits (app/registry.hpp,
// choose_solver); for critical and sweep one solver for the whole scan. The JSON record's
// "solver" is the solver used and "solver_choice" "auto" or "user".
//
// Exit codes: 0 success; 2 bad input (usage, scene, solver choice, output directory);
// 3 the solver failed, or (--strict) the tolerance was not met; 1 an internal error. On any
// error but the last nothing is written to stdout or to the output directory; messages go to
// stderr. With --strict an unmet tolerance prints its warning, prints and writes the results
// as without --strict, and exits 3. validate (app/validate.hpp) exits 3 when a conformance row
// fails (named on stderr, after the table and the files), 2 on an unknown --solver.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/critical.hpp"
#include "app/registry.hpp"
#include "app/sweep.hpp"
#include "app/validate.hpp"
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
  return si::support_of(e, scene);
}

bool is_auto(const std::string& solver) { return solver == si::auto_solver_name; }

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

si::Scene load_scene(const std::string& path, const std::vector<std::string>& sets) {
  return path.empty() ? si::parse_scene(si::default_scene_toml(), sets, "<default scene>")
                      : si::parse_scene_file(path, sets);
}

struct RunArgs {
  std::string scene_path;
  std::string solver = std::string(si::auto_solver_name);
  std::vector<std::string> sets;
  double tol = 0;
  int resolution = 0;
  bool json = false;
  std::string output;
  bool force = false;
  bool progress = false;
  bool strict = false;
  CLI::Option* tol_opt = nullptr;
  CLI::Option* res_opt = nullptr;
};

// Writes a verb's results; a non-finite number in them is the solver's fault (exit 3), a
// bad output directory bad input (exit 2).
template <class F>
int report_guarded(const si::SolverEntry& entry, F&& report) {
  try {
    report();
  } catch (const si::SolverError& e) {
    return fail(exit_solver, "solver '" + entry.name + "' produced a bad outcome: " + e.what());
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  return exit_ok;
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

  si::Scene scene;
  try {
    scene = load_scene(a.scene_path, a.sets);
    if (!a.output.empty()) si::check_output_dir(a.output, a.force);  // a printable path too
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }

  const si::SolverEntry* entry = nullptr;
  std::string choice = "user", choice_note;
  if (is_auto(a.solver)) {
    const si::AutoChoice c = si::choose_solver(scene);
    if (!c.entry) return fail(exit_input, "--solver auto: " + c.note);
    entry = c.entry;
    choice = "auto";
    choice_note = c.note;
  } else if (!(entry = si::find_solver(a.solver))) {
    return fail(exit_input, "unknown solver '" + a.solver + "'; available: " +
                                names_of(all_solvers()) + ", or auto");
  }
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
  si::settle_tolerance(outcome, opt);
  if (a.progress) std::cerr << si::done_line(outcome) << "\n";
  const std::string unmet = si::tolerance_warning(outcome);
  if (!unmet.empty()) std::cerr << "stringimpact: warning: " << unmet << "\n" << std::flush;

  // 3. Report. A non-finite number in the outcome is a SolverError from the writers. An
  // unmet tolerance with --strict: the record is printed and written all the same, exit 3.
  const int rc = report_guarded(*entry, [&] {
    std::vector<std::filesystem::path> written;
    std::vector<std::string> messages;
    std::string text;
    if (a.json)
      text = si::outcome_to_json(scene, outcome).dump(2) + "\n";
    else
      text = si::outcome_summary(scene, outcome);
    if (!a.output.empty())
      written = si::write_outputs(a.output, a.force, scene, outcome, &messages);
    std::cout << text << std::flush;
    for (const auto& m : messages) std::cerr << m << "\n";
    for (const auto& p : written) std::cerr << "wrote " << p.string() << "\n";
  });
  if (rc == exit_ok && a.strict && !unmet.empty())
    return fail(exit_solver, "--strict: the tolerance was not met");
  return rc;
}

int list_solvers(const std::string& scene_path, const std::vector<std::string>& sets, bool json,
                 bool markdown) {
  if (markdown) {
    std::cout << si::solvers_markdown() << std::flush;
    return exit_ok;
  }
  si::Scene scene;
  try {
    scene = load_scene(scene_path, sets);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  if (json) {
    std::cout << si::solvers_json(scene).dump(2) << "\n" << std::flush;
    return exit_ok;
  }
  const std::string which = scene_path.empty() ? "the default scene" : scene_path;
  const si::AutoChoice c = si::choose_solver(scene);
  for (const auto& e : si::solver_registry()) {
    const si::Support s = ask_support(e, scene);
    std::cout << e.name << (&e == c.entry ? " (default: --solver auto takes it here)" : "")
              << "\n"
              << "    " << e.summary << "\n"
              << "    " << which << ": " << (s ? "supported" : "not supported: " + s.reason)
              << "\n";
  }
  std::cout << "auto (the default)\n    " << which << ": "
            << (c.entry ? c.entry->name + " (" + c.note + ")" : c.note) << "\n";
  return exit_ok;
}


// ---- critical and sweep: one scene key varied over [from, to] ----------------------------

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
  bool json = false, progress = false, force = false, strict = false;
  std::string output;
  CLI::Option *tol_opt = nullptr, *xtol_opt = nullptr, *min_jump_opt = nullptr;
};

// A solver failure at one value: exit 3, naming the value.
struct ValueFailure {
  std::string what;
};

// The common checks of critical and sweep (exit 2 on any; nothing solved, nothing written):
// the options, the scene, the key and the scan values, the solver and its support at every
// scan value. Returns 0 and fills the outputs, or the exit code.
// With --solver auto the solver is chosen once for the scan (choose_solver over every scan
// value); `choice` is "auto" or "user", `note` auto's reason.
int prepare_vary(const VaryArgs& a, const std::string& verb, int scan_points, si::Scene& base,
                 const si::SolverEntry*& entry, std::string& choice, std::string& note,
                 si::SolverOptions& sopt, si::CriticalOptions& copt) {
  if (a.tol_opt->count()) {
    if (!(std::isfinite(a.tol) && a.tol > 0 && a.tol < 1))
      return fail(exit_input, "--tol must be a finite number in (0, 1), got " + num(a.tol));
    sopt.tol = a.tol;
  }
  copt.noise = sopt.effective_tol();
  copt.xtol = copt.noise;
  if (a.xtol_opt && a.xtol_opt->count()) {
    if (!(std::isfinite(a.xtol) && a.xtol > 0 && a.xtol < 1))
      return fail(exit_input, "--xtol must be a finite number in (0, 1), got " + num(a.xtol));
    copt.xtol = a.xtol;
  }
  if (a.min_jump_opt && a.min_jump_opt->count()) {
    if (!(std::isfinite(a.min_jump) && a.min_jump > 0))
      return fail(exit_input, "--min-jump must be a finite number > 0, got " + num(a.min_jump));
    copt.min_jump = a.min_jump;
  }
  if (a.progress)
    copt.progress = [](const std::string& msg) { std::cerr << msg << "\n" << std::flush; };
  try {
    base = load_scene(a.scene_path, a.sets);
    if (!a.output.empty()) si::check_output_dir(a.output, a.force);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  std::vector<double> xs;
  si::ScanStats st;
  try {
    xs = si::scan_values(base, a.key, a.from, a.to, scan_points, &st);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e) + (e.key() == a.key ? " (" + verb + " --vary " + a.key +
                                                                   " over [--from, --to])"
                                                             : ""));
  }
  choice = "user";
  if (is_auto(a.solver)) {
    std::vector<si::Scene> scenes;
    for (double x : xs) scenes.push_back(si::with_value(base, a.key, x));
    const si::AutoChoice c = si::choose_solver(scenes);
    if (!c.entry)
      return fail(exit_input, "--solver auto: " + c.note + "\n  (" + verb + " --vary " + a.key +
                                  " over [" + num(a.from) + ", " + num(a.to) +
                                  "]: one solver for the whole scan)");
    entry = c.entry;
    choice = "auto";
    note = c.note;
  } else if (!(entry = si::find_solver(a.solver))) {
    return fail(exit_input, "unknown solver '" + a.solver + "'; available: " +
                                names_of(all_solvers()) + ", or auto");
  }
  for (double x : xs) {
    const si::Scene sc = si::with_value(base, a.key, x);
    if (const si::Support s = ask_support(*entry, sc); !s) {
      std::vector<const si::SolverEntry*> able;
      for (const auto* e : all_solvers())
        if (e != entry && ask_support(*e, sc)) able.push_back(e);
      std::string msg = "solver '" + entry->name + "' does not support this scene at " + a.key +
                        " = " + num(x) + ": " + s.reason;
      msg += able.empty() ? "\n  no other solver supports it either (registered: " +
                                names_of(all_solvers()) + ")"
                          : "\n  solvers that do: " + names_of(able) + " (use --solver NAME)";
      return fail(exit_input, msg);
    }
  }
  if (st.open_from)
    std::cerr << "stringimpact: note: " << a.key << " = " << num(a.from)
              << " is not a valid scene; the scan starts half a step inside, at "
              << num(st.first) << "\n";
  if (st.open_to)
    std::cerr << "stringimpact: note: " << a.key << " = " << num(a.to)
              << " is not a valid scene; the scan ends half a step inside, at "
              << num(st.last) << "\n";
  return exit_ok;
}

// Whether the tolerance was met, over the solves of a scan (settle_tolerance on each).
struct ToleranceTally {
  long long solves = 0, unmet = 0;
  double worst = 0, worst_value = 0, tol = 0;  // the largest unmet estimate, and where
  std::string solver;

  void add(const si::Outcome& o, double value) {
    ++solves;
    if (!o.accuracy.tolerance_met || *o.accuracy.tolerance_met) return;
    const double e = si::tolerance_estimate(o);
    if (unmet++ == 0 || !(e <= worst)) {
      worst = e;
      worst_value = value;
    }
    tol = o.accuracy.requested_tol.value_or(0);
    solver = o.solver;
  }
  // The one warning line of a scan, or "".
  std::string warning(const std::string& key) const {
    if (unmet == 0) return "";
    char buf[160];
    std::snprintf(buf, sizeof buf, "largest error estimate %.2g > --tol %.3g at %s = %.17g",
                  worst, tol, key.c_str(), worst_value);
    return "the tolerance was not met at " + std::to_string(unmet) + " of " +
           std::to_string(solves) + " solves: " + buf + " (solver " + solver + ")";
  }
};

// One solve; a contact that has not ended by t_max is a failure too (its "duration" would
// be t_max, a false plateau). The tolerance is settled and counted in `tally`.
si::Outcome solve_ended(const si::SolverEntry& entry, const si::Scene& sc,
                        const si::SolverOptions& opt, const std::string& key,
                        ToleranceTally& tally) {
  const double x = si::value_of(sc, key);
  try {
    si::Outcome o = entry.solve(sc, opt);
    if (o.solver.empty()) o.solver = entry.name;
    si::settle_tolerance(o, opt);
    tally.add(o, x);
    if (!o.contact.ended)
      throw si::SolverError("the contact had not ended by run.t_max = " + num(sc.run.t_max) +
                            " (raise it, e.g. --set run.t_max=" + num(4 * sc.run.t_max) + ")");
    if (!std::isfinite(o.contact.duration))
      throw si::SolverError("non-finite contact duration");
    return o;
  } catch (const si::SolverError& e) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    throw ValueFailure{"solver '" + entry.name + "' failed at " + key + " = " + buf + ": " +
                       e.what()};
  }
}

// How a scan names its solver: "moc", or "moc, chosen by --solver auto for the whole scan".
std::string scan_solver_label(const si::SolverEntry& entry, const std::string& choice) {
  return choice == "auto" ? entry.name + ", chosen by --solver auto for the whole scan"
                          : entry.name;
}
std::string scan_failure_note(const si::SolverEntry& entry, const std::string& choice) {
  return choice == "auto" ? "\n  (" + entry.name +
                                " was chosen by --solver auto for the whole scan; "
                                "`stringimpact solvers` lists the others, use --solver NAME)"
                          : "";
}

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

int critical(const VaryArgs& a) {
  si::Scene base;
  const si::SolverEntry* entry = nullptr;
  si::SolverOptions sopt;
  sopt.first_contact_only = true;  // only the first contact's duration is compared
  si::CriticalOptions copt;
  if (a.samples < 5)
    return fail(exit_input, "--samples must be >= 5, got " + std::to_string(a.samples));
  copt.samples = a.samples;
  std::string choice, note;
  if (int rc = prepare_vary(a, "critical", a.samples, base, entry, choice, note, sopt, copt);
      rc != exit_ok)
    return rc;

  std::vector<si::Jump> jumps;
  si::ScanStats st;
  ToleranceTally tally;
  const auto t0 = std::chrono::steady_clock::now();
  if (int rc = scan_guarded(*entry, scan_failure_note(*entry, choice), [&] {
        jumps = si::find_jumps(
            base, a.key, a.from, a.to,
            [&](const si::Scene& sc) {
              return solve_ended(*entry, sc, sopt, a.key, tally).contact.duration;
            },
            copt, &st);
      });
      rc != exit_ok)
    return rc;
  const std::string unmet = tally.warning(a.key);
  if (!unmet.empty()) std::cerr << "stringimpact: warning: " << unmet << "\n" << std::flush;
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  std::string text;
  try {
    if (a.json) {
      text = si::jumps_to_json(jumps, a.key, entry->name, choice).dump(2) + "\n";
    } else {
      text = "jumps of the contact duration in " + a.key + " over [" + num(st.first) + ", " +
             num(st.last) + "] (solver " + scan_solver_label(*entry, choice) + ", " +
             std::to_string(a.samples) +
             " samples, bracket <= " + num(copt.xtol) + " relative, smallest jump " +
             num(st.floor) + ")\n";
      text += si::jumps_table(jumps, a.key);
      std::ostringstream os;
      os << "  " << jumps.size() << " jump(s); " << st.evaluations << " solves ("
         << st.candidates << " intervals refined, " << st.rejected << " found smooth) in "
         << std::setprecision(3) << dt.count() << " s\n";
      text += os.str();
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(exit_solver, std::string("bad number in the result: ") + e.what());
  }
  std::cout << text << std::flush;
  if (a.strict && !unmet.empty())
    return fail(exit_solver, "--strict: the tolerance was not met");
  return exit_ok;
}

int sweep(const VaryArgs& a) {
  si::Scene base;
  const si::SolverEntry* entry = nullptr;
  si::SolverOptions sopt;
  sopt.first_contact_only = true;  // the sweep reports the first contact
  si::SweepOptions wopt;
  if (a.points < 2)
    return fail(exit_input, "--points must be >= 2, got " + std::to_string(a.points));
  if (!(std::isfinite(a.x_scale) && a.x_scale != 0))
    return fail(exit_input, "--x-scale must be a finite nonzero number, got " + num(a.x_scale));
  try {
    si::check_printable("--x-label", a.x_label);  // it reaches the plot and sweep.csv
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  wopt.points = a.points;
  wopt.x_scale = a.x_scale;
  wopt.x_label = a.x_label;
  if (int rc = prepare_vary(a, "sweep", a.points, base, entry, wopt.solver_choice,
                            wopt.solver_choice_note, sopt, wopt.critical);
      rc != exit_ok)
    return rc;
  const std::string& choice = wopt.solver_choice;

  si::SweepResult r;
  ToleranceTally tally;
  const auto t0 = std::chrono::steady_clock::now();
  if (int rc = scan_guarded(*entry, scan_failure_note(*entry, choice), [&] {
        r = si::run_sweep(
            base, a.key, a.from, a.to,
            [&](const si::Scene& sc) { return solve_ended(*entry, sc, sopt, a.key, tally); },
            wopt);
      });
      rc != exit_ok)
    return rc;
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  const std::string unmet = tally.warning(a.key);
  if (!unmet.empty()) std::cerr << "stringimpact: warning: " << unmet << "\n" << std::flush;
  const int rc = report_guarded(*entry, [&] {
    std::vector<std::string> messages;
    const auto written = si::write_sweep(a.output, a.force, r, wopt, entry->name, &messages);
    std::ostringstream os;
    os << "sweep of " << a.key << " over [" << num(r.stats.first) << ", " << num(r.stats.last)
       << "] (solver " << scan_solver_label(*entry, choice) << "): " << r.rows.size()
       << " rows, " << r.jumps.size()
       << " jump(s) of the contact duration, " << r.stats.evaluations << " solves in "
       << std::setprecision(3) << dt.count() << " s\n"
       << si::jumps_table(r.jumps, a.key);
    std::cout << os.str() << std::flush;
    for (const auto& m : messages) std::cerr << m << "\n";
    for (const auto& p : written) std::cerr << "wrote " << p.string() << "\n";
  });
  if (rc == exit_ok && a.strict && !unmet.empty())
    return fail(exit_solver, "--strict: the tolerance was not met");
  return rc;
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
  run_cmd->add_flag("--strict", ra.strict, "exit 3 if the tolerance was not met");

  std::string ls_scene;
  std::vector<std::string> ls_sets;
  CLI::App* ls_cmd = app.add_subcommand("solvers", "list the solvers and whether they support a scene");
  ls_cmd->add_option("scene", ls_scene, "scene file (TOML); default: the built-in scene");
  bool ls_json = false, ls_markdown = false;
  ls_cmd->add_flag("--json", ls_json, "print the solvers as one JSON list (traits, and support for the scene)");
  ls_cmd->add_flag("--markdown", ls_markdown, "print the README's solver table")
      ->excludes(ls_cmd->get_option("--json"));
  ls_cmd->add_option("--set", ls_sets, "override a scene key: section.key=value (repeatable)")
      ->allow_extra_args(false);

  // critical and sweep share their options.
  VaryArgs ca, wa;
  const auto vary_options = [](CLI::App* cmd, VaryArgs& v) {
    cmd->add_option("scene", v.scene_path, "scene file (TOML); default: the built-in scene");
    cmd->add_option("--vary", v.key, "the scene key to vary (section.key)")->required();
    cmd->add_option("--from", v.from, "first value of KEY")->required();
    cmd->add_option("--to", v.to, "last value of KEY (> --from)")->required();
    cmd->add_option("--solver", v.solver, "solver name (see `stringimpact solvers`)")
        ->capture_default_str();
    cmd->add_option("--set", v.sets, "override a scene key: section.key=value (repeatable)")
        ->allow_extra_args(false);
    v.tol_opt = cmd->add_option("--tol", v.tol, "solver's target relative accuracy, in (0, 1)");
    cmd->add_flag("--progress", v.progress, "report progress on stderr");
    cmd->add_flag("--strict", v.strict, "exit 3 if the tolerance was not met at some value");
  };
  CLI::App* crit_cmd = app.add_subcommand(
      "critical", "find the values of a scene key where the contact duration jumps");
  vary_options(crit_cmd, ca);
  ca.xtol_opt = crit_cmd->add_option(
      "--xtol", ca.xtol, "relative width of the final bracket on KEY; default: --tol");
  crit_cmd->add_option("--samples", ca.samples, "coarse scan points over [A, B], >= 5")
      ->capture_default_str();
  ca.min_jump_opt = crit_cmd->add_option(
      "--min-jump", ca.min_jump, "smallest jump reported; default: 10 * tol * max duration");
  crit_cmd->add_flag("--json", ca.json, "print a JSON list on stdout");

  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep", "the contact summary over a range of one scene key, as CSV and plot");
  vary_options(sweep_cmd, wa);
  sweep_cmd->add_option("--points", wa.points, "values of KEY, equally spaced, >= 2")
      ->capture_default_str();
  sweep_cmd->add_option("--x-scale", wa.x_scale, "plot and write x = S * KEY")
      ->capture_default_str();
  sweep_cmd->add_option("--x-label", wa.x_label, "name of x on the plot");
  CLI::Option* sweep_out =
      sweep_cmd->add_option("--output", wa.output, "write sweep.csv, jumps.json, sweep.png to DIR")
          ->required();
  sweep_cmd->add_flag("--force", wa.force, "allow --output into a non-empty directory")
      ->needs(sweep_out);

  si::ValidateArgs va;
  CLI::App* val_cmd = app.add_subcommand(
      "validate", "every solver on every conformance case it supports, as one table");
  val_cmd->add_option("--solver", va.solvers, "a solver to validate (repeatable); default: all")
      ->allow_extra_args(false);
  val_cmd->add_flag("--json", va.json, "print the rows as one JSON list on stdout");
  val_cmd->add_flag("--quick", va.quick, "the quick variant: fewer scenes, --tol 1e-4");
  CLI::Option* val_out = val_cmd->add_option(
      "--output", va.output, "also write validate.csv, validate.json and plots to DIR");
  val_cmd->add_flag("--force", va.force, "allow --output into a non-empty directory")
      ->needs(val_out);
  val_cmd->add_flag("--progress", va.progress, "one line a (solver, case) on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // help and version go to stdout, errors to stderr
    return code == 0 ? exit_ok : exit_input;
  }

  try {
    if (*run_cmd) return run(ra);
    if (*ls_cmd) return list_solvers(ls_scene, ls_sets, ls_json, ls_markdown);
    if (*crit_cmd) return critical(ca);
    if (*sweep_cmd) return sweep(wa);
    if (*val_cmd) return si::validate_verb(va);
  } catch (const std::exception& e) {
    return fail(exit_internal, std::string("internal error: ") + e.what());
  }
  return exit_internal;
}
