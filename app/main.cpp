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
//                    [--force] [--progress] [--strict] [--jobs J] [--shard I/N]
//   stringimpact sweep [SCENE.toml] --grid KEY=[log:]A:B:N [--grid ...]... [--solver NAME]
//                    [--set ...] [--tol TOL] [--x-label NAME] --output DIR [--force]
//                    [--progress] [--strict] [--jobs J] [--shard I/N]
//   stringimpact merge OUTDIR PARTDIR... [--force] [--jobs J] [--progress] [--strict]
//   stringimpact validate [--solver NAME]... [--json] [--quick] [--output DIR [--force]]
//                    [--progress]
//   stringimpact --version
//
// --solver auto, the default of run, critical and sweep: an exact reduction when the scene has
// one, otherwise the fastest solver that supports it, by the solvers' traits (app/registry.hpp,
// choose_solver); for critical and sweep one solver for the whole scan. The JSON record's
// "solver" is the solver used and "solver_choice" "auto" or "user".
//
// sweep (issue 12): --jobs J threads (default: the CPUs we may use), sweep.csv the same bytes
// for every J; --shard I/N (or a Slurm job array) computes shard I into a part directory, and
// merge joins the parts into what the unsharded sweep writes; DIR keeps a manifest of the
// arguments and a journal of the finished points, so a killed sweep resumes when rerun with
// the same arguments (other arguments: refused unless --force). README, "Sweeps that scale".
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
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "app/critical.hpp"
#include "app/points.hpp"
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
  if (key == "merge" || key.rfind("SLURM_", 0) == 0) {  // not a scene key: the verb, the environment
    const std::string prefix = "scene key '" + key + "': ";
    std::string reason = e.what();
    if (reason.rfind(prefix, 0) == 0) reason.erase(0, prefix.size());
    return key + ": " + reason;
  }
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
    // At the --tol asked for (none with --resolution): registry.hpp, choose_solver.
    const si::AutoChoice c =
        si::choose_solver(scene, opt.resolution ? std::nullopt : opt.tol);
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
  // sweep only: the grid, threads, shard (issue 12). *_set: given on the command line.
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

constexpr const char* manifest_name = "sweep-manifest.json";
constexpr const char* journal_name = "sweep-points.jsonl";

bool holds_sweep_manifest(const std::string& dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(std::filesystem::path(dir) / manifest_name, ec);
}

si::Scene load_vary_scene(const VaryArgs& a) {
  if (a.scene_text)
    return si::parse_scene(*a.scene_text, a.sets, a.scene_path.empty() ? "<scene>" : a.scene_path);
  return load_scene(a.scene_path, a.sets);
}

// The common checks of critical and sweep (exit 2 on any; nothing solved, nothing written):
// the options, the scene, the key and the scan values, the solver and its support at every
// scan value. Returns 0 and fills the outputs, or the exit code.
// With --solver auto the solver is chosen once for the scan (choose_solver over every scan
// value); `choice` is "auto" or "user", `note` auto's reason.
int prepare_vary(const VaryArgs& a, const std::string& verb, int scan_points, si::Scene& base,
                 const si::SolverEntry*& entry, std::string& choice, std::string& note,
                 si::SolverOptions& sopt, si::CriticalOptions& copt) {
  if (a.tol_set) {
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
    base = load_vary_scene(a);
    if (!a.output.empty() && !holds_sweep_manifest(a.output))
      si::check_output_dir(a.output, a.force);  // a sweep's own DIR: checked with its manifest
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
    const si::AutoChoice c = si::choose_solver(scenes, sopt.tol);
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

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// "impactor.mass = 3.4566643619537363": a value of a scan, as messages name it.
std::string at_value(const std::string& key, double x) { return key + " = " + g17(x); }

// One solve; a contact that has not ended by t_max is a failure too (its "duration" would
// be t_max, a false plateau). The tolerance is settled. `where` names the point.
si::Outcome solve_point(const si::SolverEntry& entry, const si::Scene& sc,
                        const si::SolverOptions& opt, const std::string& where) {
  try {
    return si::solve_scan_point(entry, sc, opt);
  } catch (const si::SolverError& e) {
    throw ValueFailure{"solver '" + entry.name + "' failed at " + where + ": " + e.what()};
  }
}

// solve_point at one value of `key`, counted in `tally`.
si::Outcome solve_ended(const si::SolverEntry& entry, const si::Scene& sc,
                        const si::SolverOptions& opt, const std::string& key,
                        ToleranceTally& tally) {
  const std::string where = at_value(key, si::value_of(sc, key));
  si::Outcome o = solve_point(entry, sc, opt, where);
  tally.add(o, where);
  return o;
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
  const std::string unmet = tally.warning();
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

// ---- sweep: the points (--vary or --grid), threads, shards, the journal (issue 12) --------

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// What a sweep computes, checked: its points, the solver, and the manifest that names it.
struct SweepSetup {
  si::Scene base;
  const si::SolverEntry* entry = nullptr;
  si::SolverOptions sopt;
  si::SweepOptions wopt;  // points, x scale and label, critical's options, the solver choice
  bool grid_mode = false;
  std::string key;          // --vary
  std::vector<double> xs;   // --vary: the scan values
  si::ScanStats stats;      // --vary: from scan_values
  si::Grid grid;            // --grid
  std::size_t points = 0;
  std::optional<si::Shard> shard;
  int jobs = 1;
  nlohmann::json manifest;  // {"format", "args", "shard", "points", "inputs"}

  si::Scene scene(std::size_t i) const {
    return grid_mode ? grid_scene(grid.point(i)) : si::with_value(base, key, xs[i]);
  }
  si::Scene grid_scene(const std::vector<double>& v) const {
    si::Scene sc = base;
    for (std::size_t k = 0; k < v.size(); ++k) sc = si::with_value(sc, grid.axes[k].key, v[k]);
    return sc;
  }
  std::string where(std::size_t i) const {
    return grid_mode ? grid_where(grid.point(i)) : at_value(key, xs[i]);
  }
  std::string grid_where(const std::vector<double>& v) const {
    std::string out;
    for (std::size_t k = 0; k < v.size(); ++k)
      out += (k ? ", " : "") + at_value(grid.axes[k].key, v[k]);
    return out;
  }
  std::string heading() const {  // the grid's first CSV line, after "# stringimpact sweep: "
    std::string out = "grid";
    for (const auto& ax : grid.axes) {
      out += ' ';
      out += ax.spec();
    }
    out += "; solver ";
    out += entry->name;
    if (wopt.solver_choice == "auto") {
      out += " (--solver auto: ";
      out += wopt.solver_choice_note;
      out += ')';
    }
    return out;
  }
};

// The solver for every scene of a grid, and its support at each (exit 2 otherwise).
int grid_solver(const VaryArgs& a, SweepSetup& s) {
  std::vector<si::Scene> scenes;
  for (std::size_t i = 0; i < s.points; ++i) {
    try {
      scenes.push_back(s.scene(i));
    } catch (const si::SceneError& e) {
      return fail(exit_input, describe(e) + " (--grid, at " + s.where(i) + ")");
    }
  }
  s.wopt.solver_choice = "user";
  if (is_auto(a.solver)) {
    const si::AutoChoice c = si::choose_solver(
        scenes, a.tol_set ? std::optional<double>(a.tol) : std::nullopt);
    if (!c.entry)
      return fail(exit_input, "--solver auto: " + c.note + "\n  (sweep --grid: one solver for "
                              "the whole grid)");
    s.entry = c.entry;
    s.wopt.solver_choice = "auto";
    s.wopt.solver_choice_note = c.note;
  } else if (!(s.entry = si::find_solver(a.solver))) {
    return fail(exit_input, "unknown solver '" + a.solver + "'; available: " +
                                names_of(all_solvers()) + ", or auto");
  }
  for (std::size_t i = 0; i < s.points; ++i)
    if (const si::Support sup = ask_support(*s.entry, scenes[i]); !sup)
      return fail(exit_input, "solver '" + s.entry->name + "' does not support this scene at " +
                                  s.where(i) + ": " + sup.reason + "\n  (`stringimpact solvers "
                                  "--set ...` lists the solvers that do; use --solver NAME)");
  return exit_ok;
}

// --grid's checks (exit 2 on any, nothing solved or written).
int prepare_grid(const VaryArgs& a, SweepSetup& s) {
  if (a.tol_set) {
    if (!(std::isfinite(a.tol) && a.tol > 0 && a.tol < 1))
      return fail(exit_input, "--tol must be a finite number in (0, 1), got " + num(a.tol));
    s.sopt.tol = a.tol;
  }
  s.wopt.critical.noise = s.sopt.effective_tol();
  s.wopt.critical.xtol = s.wopt.critical.noise;
  try {
    std::vector<si::GridAxis> axes;
    for (const std::string& g : a.grid) axes.push_back(si::parse_grid_axis(g));
    s.grid = si::make_grid(std::move(axes));
    s.base = load_vary_scene(a);
    if (!a.output.empty() && !holds_sweep_manifest(a.output))
      si::check_output_dir(a.output, a.force);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  s.grid_mode = true;
  s.points = s.grid.size();
  return grid_solver(a, s);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The manifest: what makes two sweeps the same ("args": the scene as parsed, the solver used,
// the points, every option that changes a number written; "shard"; "points"), and the inputs
// as given, from which `merge` sets the sweep up again.
nlohmann::json sweep_manifest(const VaryArgs& a, const SweepSetup& s) {
  using nlohmann::json;
  json args = {{"version", STRINGIMPACT_VERSION},
               {"scene", si::scene_to_json(s.base)},
               {"solver", s.entry->name},
               {"solver_choice", s.wopt.solver_choice},
               {"tol", s.sopt.effective_tol()},
               {"xtol", s.wopt.critical.xtol},
               {"min_jump", s.wopt.critical.min_jump},
               {"x_label", a.x_label}};
  if (s.grid_mode) {
    json specs = json::array();
    for (const auto& ax : s.grid.axes) specs.push_back(ax.spec());
    args["grid"] = specs;
  } else {
    args["vary"] = {{"key", a.key}, {"from", a.from}, {"to", a.to}, {"points", a.points}};
    args["x_scale"] = a.x_scale;
  }
  json inputs = {{"scene_path", a.scene_path},
                 {"scene_text", a.scene_text ? json(*a.scene_text)
                                : a.scene_path.empty() ? json(nullptr)
                                                       : json(read_text(a.scene_path))},
                 {"sets", a.sets},
                 {"solver", a.solver},
                 {"tol", a.tol_set ? json(a.tol) : json(nullptr)},
                 {"grid", a.grid},
                 {"vary", a.key},
                 {"from", a.from},
                 {"to", a.to},
                 {"points", a.points},
                 {"x_scale", a.x_scale},
                 {"x_label", a.x_label}};
  return {{"format", "stringimpact sweep manifest 1"},
          {"args", args},
          {"shard", s.shard ? json{{"index", s.shard->index}, {"count", s.shard->count}}
                            : json(nullptr)},
          {"points", s.points},
          {"inputs", inputs}};
}

// "" when `there` describes the same sweep as `here`, else what differs.
std::string manifest_difference(const nlohmann::json& here, const nlohmann::json& there) {
  if (!there.is_object() || there.value("format", "") != here["format"])
    return "its manifest is not one of this version's";
  const auto shown = [](const nlohmann::json& j) {
    std::string t = j.dump();
    return t.size() > 80 ? t.substr(0, 77) + "..." : t;
  };
  const nlohmann::json& a = here["args"];
  const nlohmann::json b = there.value("args", nlohmann::json::object());
  for (auto it = a.begin(); it != a.end(); ++it)
    if (!b.contains(it.key()) || b[it.key()] != it.value())
      return it.key() + " differs (" + (b.contains(it.key()) ? shown(b[it.key()]) : "none") +
             " there, " + shown(it.value()) + " here)";
  for (auto it = b.begin(); it != b.end(); ++it)
    if (!a.contains(it.key())) return it.key() + " differs (given there, not here)";
  for (const char* k : {"shard", "points"})
    if (there.value(k, nlohmann::json()) != here[k])
      return std::string(k) + " differs (" + shown(there.value(k, nlohmann::json())) +
             " there, " + shown(here[k]) + " here)";
  return "";
}

// The sweep's checks: flags, then --vary's or --grid's, then shard and manifest.
int prepare_sweep(const VaryArgs& a, SweepSetup& s) {
  const bool grid = !a.grid.empty();
  if (grid && (!a.key.empty() || a.from_set || a.to_set || a.points_set || a.x_scale_set))
    return fail(exit_input, "--grid excludes --vary, --from, --to, --points and --x-scale "
                            "(a one-key grid is --grid KEY=A:B:N)");
  if (!grid && (a.key.empty() || !a.from_set || !a.to_set))
    return fail(exit_input, "sweep needs --vary KEY --from A --to B, or --grid KEY=A:B:N");
  if (a.jobs_set && a.jobs < 1)
    return fail(exit_input, "--jobs must be >= 1, got " + std::to_string(a.jobs));
  if (!grid && a.points < 2)
    return fail(exit_input, "--points must be >= 2, got " + std::to_string(a.points));
  if (!(std::isfinite(a.x_scale) && a.x_scale != 0))
    return fail(exit_input, "--x-scale must be a finite nonzero number, got " + num(a.x_scale));
  try {
    si::check_printable("--x-label", a.x_label);  // it reaches the plot and sweep.csv
    if (!a.shard.empty())
      s.shard = si::parse_shard(a.shard);
    else if (a.shard_from_env)
      s.shard = si::shard_from_slurm();
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  s.jobs = a.jobs_set ? a.jobs : si::default_jobs();
  s.wopt.points = a.points;
  s.wopt.x_scale = a.x_scale;
  s.wopt.x_label = a.x_label;
  if (grid) {
    if (int rc = prepare_grid(a, s); rc != exit_ok) return rc;
  } else {
    if (int rc = prepare_vary(a, "sweep", a.points, s.base, s.entry, s.wopt.solver_choice,
                              s.wopt.solver_choice_note, s.sopt, s.wopt.critical);
        rc != exit_ok)
      return rc;
    s.key = a.key;
    s.xs = si::scan_values(s.base, a.key, a.from, a.to, a.points, &s.stats);
    s.points = s.xs.size();
  }
  s.manifest = sweep_manifest(a, s);
  return exit_ok;
}

// The output directory of a sweep, opened: fresh (our previous files removed, the manifest
// written) or resumed (same manifest: the journal's valid lines kept, the marker removed).
struct SweepDir {
  std::unique_ptr<si::OutputDir> out;
  std::vector<std::optional<si::PointRecord>> records;  // by point index
  std::size_t from_journal = 0, dropped = 0;
  bool fresh = false, created = false;  // not resumed; DIR did not exist before
  std::map<std::vector<double>, si::PointRecord> bisections;  // from the journal, and new ones
};

// After a failure (exit 3) of a fresh sweep: nothing of it is left in DIR, as before the
// journal (a resumed sweep keeps its journal: the points it had are still good).
int roll_back(const std::string& output, SweepDir& d, int rc) {
  if (!d.fresh) return rc;
  namespace fs = std::filesystem;
  d.out.reset();
  std::error_code ec;
  fs::remove(fs::path(output) / journal_name, ec);
  fs::remove(fs::path(output) / manifest_name, ec);
  if (d.created) fs::remove(output, ec);  // only if empty
  return rc;
}

void open_sweep_dir(const VaryArgs& a, const SweepSetup& s, SweepDir& d) {
  namespace fs = std::filesystem;
  const fs::path dir = a.output;
  bool resume = false;
  if (holds_sweep_manifest(a.output)) {
    nlohmann::json there;
    try {
      there = nlohmann::json::parse(read_text((dir / manifest_name).string()));
    } catch (const nlohmann::json::exception&) {
    }
    const std::string diff = manifest_difference(s.manifest, there);
    resume = diff.empty();
    if (!resume && !a.force)
      throw si::SceneError("--output", "'" + a.output + "' holds a sweep with other arguments: " +
                                           diff + "; rerun with its arguments to resume it, or "
                                           "use --force to discard it");
  }
  si::check_output_dir(dir, a.force || resume);
  std::error_code ec;
  d.created = !fs::exists(dir, ec);
  d.fresh = !resume;
  d.out = std::make_unique<si::OutputDir>(dir);
  d.records.assign(s.points, std::nullopt);
  if (!resume) {
    d.out->remove_previous();
    d.out->write(manifest_name, s.manifest.dump(2) + "\n");
    d.out->write(journal_name, "");
    return;
  }
  fs::remove(dir / "jumps.json", ec);  // the marker: the set is incomplete until rewritten
  const auto keep = [&](std::size_t i) { return i < s.points && (!s.shard || s.shard->owns(i)); };
  si::JournalContents j = si::read_journal(dir / journal_name, keep);
  d.out->write(journal_name, j.text);  // atomically, without a torn line
  for (auto& r : j.records) d.records[r.index] = r;
  for (auto& r : j.bisections) d.bisections.emplace(*r.at, r);
  d.from_journal = j.records.size();
  d.dropped = j.dropped;
}

// Points done, to go, and an ETA on stderr: a live line on a terminal, else a line at every
// tenth of the work or every 10 s.
class Progress {
 public:
  Progress(bool on, std::size_t total, std::size_t done, std::size_t todo)
      : on_(on), tty_(::isatty(2) == 1), total_(total), done_(done), todo_(todo) {}
  void tick() {
    if (!on_) return;
    std::lock_guard<std::mutex> lock(m_);
    ++now_;
    const auto t = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(t - last_).count();
    const std::size_t tenth = std::max<std::size_t>(1, todo_ / 10);
    if (now_ < todo_ && (tty_ ? since < 0.25 : (now_ % tenth != 0 && since < 10))) return;
    last_ = t;
    const double el = std::chrono::duration<double>(t - start_).count();
    const double eta = el / now_ * (todo_ - now_);
    char buf[160];
    std::snprintf(buf, sizeof buf, "sweep: %zu/%zu points done, %zu to go, ETA %.0f s",
                  done_ + now_, total_, todo_ - now_, eta);
    std::cerr << (tty_ ? "\r" : "") << buf << (tty_ ? "   " : "\n") << std::flush;
  }
  ~Progress() {
    if (on_ && tty_ && now_ > 0) std::cerr << "\n" << std::flush;
  }

 private:
  bool on_, tty_;
  std::size_t total_, done_, todo_, now_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
  std::mutex m_;
};

// Solves the points of this shard that the journal does not have, `jobs` at a time, each
// appended to the journal as it finishes. A failure: exit 3 (the lowest failed point).
std::size_t solve_missing(const VaryArgs& a, const SweepSetup& s, SweepDir& d) {
  std::vector<std::size_t> todo;
  std::size_t owned = 0;
  for (std::size_t i = 0; i < s.points; ++i) {
    if (s.shard && !s.shard->owns(i)) continue;
    ++owned;
    if (!d.records[i]) todo.push_back(i);
  }
  if (a.progress && (d.from_journal || !d.bisections.empty()))
    std::cerr << "sweep: resuming: " << d.from_journal << " of " << owned
              << " points from the journal" << (d.dropped ? " (a torn line dropped)" : "")
              << (d.bisections.empty() ? ""
                                       : ", and " + std::to_string(d.bisections.size()) +
                                             " bisection points")
              << "\n";
  si::JournalWriter journal(std::filesystem::path(a.output) / journal_name);
  Progress progress(a.progress, owned, owned - todo.size(), todo.size());
  si::parallel_for(todo.size(), s.jobs, [&](std::size_t k) {
    const std::size_t i = todo[k];
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome o = solve_point(*s.entry, s.scene(i), s.sopt, s.where(i));
    const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
    si::PointRecord r = si::record_of(i, o, dt.count());
    journal.append(r);
    d.records[i] = std::move(r);
    progress.tick();
  });
  return todo.size();
}

// The bisection solves of the jump location, journaled as they finish (from any thread), so
// that a resumed sweep repeats none; counted in `tally` whether solved now or read back.
class Bisections {
 public:
  Bisections(const std::string& output, const SweepSetup& s, SweepDir& d, ToleranceTally& tally)
      : s_(s), d_(d), tally_(tally), journal_(std::filesystem::path(output) / journal_name) {}
  si::PointRecord at(const std::vector<double>& v, const si::Scene& sc, const std::string& where) {
    {
      std::lock_guard<std::mutex> lock(m_);
      if (auto it = d_.bisections.find(v); it != d_.bisections.end()) {
        tally_.add(it->second, s_.entry->name, where);
        return it->second;
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome o = solve_point(*s_.entry, sc, s_.sopt, where);
    si::PointRecord r = si::record_of(0, o, seconds_since(t0));
    r.at = v;
    journal_.append(r);
    std::lock_guard<std::mutex> lock(m_);
    tally_.add(o, where);
    d_.bisections.emplace(v, r);
    return r;
  }

 private:
  const SweepSetup& s_;
  SweepDir& d_;
  ToleranceTally& tally_;
  si::JournalWriter journal_;
  std::mutex m_;
};

// --vary: the jumps (bisection solves), sweep.csv, timings.csv, the plot, jumps.json; the
// summary on stdout.
void finish_vary(const std::string& output, const SweepSetup& s, SweepDir& d,
                 ToleranceTally& tally, std::chrono::steady_clock::time_point t0) {
  std::vector<si::Outcome> scan;
  std::string timings = s.key + ",wall_seconds\n";
  for (std::size_t i = 0; i < s.points; ++i) {
    tally.add(*d.records[i], s.entry->name, s.where(i));
    scan.push_back(si::outcome_of(*d.records[i], s.entry->name));
    timings += g17(s.xs[i]) + "," + num(d.records[i]->wall_seconds) + "\n";
  }
  Bisections bisections(output, s, d, tally);
  const si::SweepResult r = si::finish_sweep(
      s.base, s.key, s.xs, s.stats, scan,
      [&](const si::Scene& sc) {
        const double x = si::value_of(sc, s.key);
        return si::outcome_of(bisections.at({x}, sc, at_value(s.key, x)), s.entry->name);
      },
      s.wopt);
  const double seconds = seconds_since(t0);
  std::vector<std::string> messages;
  const auto written = si::write_sweep_files(*d.out, r, s.wopt, s.entry->name,
                                             {{"timings.csv", timings}}, &messages);
  std::ostringstream os;
  os << "sweep of " << s.key << " over [" << num(r.stats.first) << ", " << num(r.stats.last)
     << "] (solver " << scan_solver_label(*s.entry, s.wopt.solver_choice) << "): "
     << r.rows.size() << " rows, " << r.jumps.size() << " jump(s) of the contact duration, "
     << r.stats.evaluations << " solves in " << std::setprecision(3) << seconds << " s\n"
     << si::jumps_table(r.jumps, s.key);
  std::cout << os.str() << std::flush;
  for (const auto& m : messages) std::cerr << m << "\n";
  for (const auto& p : written) std::cerr << "wrote " << p.string() << "\n";
}

// --grid: the jumps along the last key, then the files; the summary on stdout.
void finish_grid(const std::string& output, const SweepSetup& s, SweepDir& d,
                 ToleranceTally& tally, std::chrono::steady_clock::time_point t0) {
  si::GridSweep g;
  g.grid = s.grid;
  for (std::size_t i = 0; i < s.points; ++i) {
    tally.add(*d.records[i], s.entry->name, s.where(i));
    g.records.push_back(*d.records[i]);
  }
  Bisections bisections(output, s, d, tally);
  g.jumps = si::grid_jumps(
      s.grid, g.records,
      [&](const std::vector<double>& v) {
        return bisections.at(v, s.grid_scene(v), s.grid_where(v));
      },
      s.wopt.critical, s.jobs, &g.stats);
  const double seconds = seconds_since(t0);
  std::vector<std::string> messages;
  const auto written = si::write_grid_files(*d.out, g, s.heading(), s.entry->name,
                                            s.wopt.solver_choice, s.wopt.x_label, &messages);
  std::cout << "sweep of " << s.heading() << ": " << s.points << " points, " << g.jumps.size()
            << " jump(s) of the contact duration along " << s.grid.axes.back().key << ", "
            << s.points + g.stats.evaluations << " solves in " << std::setprecision(3) << seconds
            << " s\n"
            << std::flush;
  for (const auto& m : messages) std::cerr << m << "\n";
  for (const auto& p : written) std::cerr << "wrote " << p.string() << "\n";
}

// The end of a sweep (or merge) with every point's record: the files, the warning, --strict.
int finish_sweep_dir(const VaryArgs& a, const SweepSetup& s, SweepDir& d,
                     std::chrono::steady_clock::time_point t0) {
  ToleranceTally tally;
  int written = exit_ok;
  // A solver failure at a bisection point: exit 3 (scan_guarded); a bad number in the
  // results or a file that cannot be written: report_guarded's exit code.
  const int rc = scan_guarded(*s.entry, scan_failure_note(*s.entry, s.wopt.solver_choice), [&] {
    written = report_guarded(*s.entry, [&] {
      if (s.grid_mode)
        finish_grid(a.output, s, d, tally, t0);
      else
        finish_vary(a.output, s, d, tally, t0);
    });
  });
  if (rc != exit_ok) return roll_back(a.output, d, rc);
  if (written != exit_ok) return roll_back(a.output, d, written);
  const std::string unmet = tally.warning();
  if (!unmet.empty()) std::cerr << "stringimpact: warning: " << unmet << "\n" << std::flush;
  if (a.strict && !unmet.empty()) return fail(exit_solver, "--strict: the tolerance was not met");
  return exit_ok;
}

int sweep(const VaryArgs& a) {
  SweepSetup s;
  if (int rc = prepare_sweep(a, s); rc != exit_ok) return rc;
  SweepDir d;
  try {
    open_sweep_dir(a, s, d);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t solved = 0;
  if (int rc = scan_guarded(*s.entry, scan_failure_note(*s.entry, s.wopt.solver_choice),
                            [&] { solved = solve_missing(a, s, d); });
      rc != exit_ok)
    return roll_back(a.output, d, rc);
  if (!s.shard) return finish_sweep_dir(a, s, d, t0);
  ToleranceTally tally;
  std::size_t owned = 0;
  for (std::size_t i = 0; i < s.points; ++i)
    if (s.shard->owns(i)) tally.add(*d.records[i], s.entry->name, s.where(i)), ++owned;
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  std::cout << "shard " << s.shard->text() << " of the sweep: " << owned << " of " << s.points
            << " points (" << solved << " solved now, " << owned - solved
            << " from the journal) in " << std::setprecision(3) << dt.count()
            << " s; join the parts with `stringimpact merge OUTDIR PARTDIR...`\n"
            << std::flush;
  const std::string unmet = tally.warning();
  if (!unmet.empty()) std::cerr << "stringimpact: warning: " << unmet << "\n" << std::flush;
  if (a.strict && !unmet.empty()) return fail(exit_solver, "--strict: the tolerance was not met");
  return exit_ok;
}

// ---- merge OUTDIR PARTDIR...: the shards of one sweep, joined ---------------------------

struct MergeArgs {
  std::string output;
  std::vector<std::string> parts;
  bool force = false, progress = false, strict = false;
  int jobs = 0;
  bool jobs_set = false;
};

// The sweep's arguments as the manifest's "inputs" gave them.
VaryArgs args_from_inputs(const nlohmann::json& in) {
  VaryArgs a;
  a.scene_path = in.at("scene_path").get<std::string>();
  if (!in.at("scene_text").is_null()) a.scene_text = in["scene_text"].get<std::string>();
  a.sets = in.at("sets").get<std::vector<std::string>>();
  a.solver = in.at("solver").get<std::string>();
  if (!in.at("tol").is_null()) {
    a.tol = in["tol"].get<double>();
    a.tol_set = true;
  }
  a.grid = in.at("grid").get<std::vector<std::string>>();
  a.key = in.at("vary").get<std::string>();
  a.from = in.at("from").get<double>();
  a.to = in.at("to").get<double>();
  a.points = in.at("points").get<int>();
  a.x_scale = in.at("x_scale").get<double>();
  a.x_label = in.at("x_label").get<std::string>();
  a.from_set = a.to_set = !a.key.empty();
  a.shard_from_env = false;
  return a;
}

nlohmann::json read_manifest(const std::string& dir) {
  if (!holds_sweep_manifest(dir))
    throw si::SceneError("merge", "'" + dir + "' holds no " + manifest_name +
                                      " (not the output of `sweep --shard I/N`)");
  try {
    return nlohmann::json::parse(read_text((std::filesystem::path(dir) / manifest_name).string()));
  } catch (const nlohmann::json::exception& e) {
    throw si::SceneError("merge", "'" + dir + "/" + manifest_name + "' does not parse: " + e.what());
  }
}

// Every part is a shard of the sweep `s` describes, all N shards once each, each complete:
// their records into `records`. Throws SceneError("merge", reason).
void collect_parts(const MergeArgs& m, const SweepSetup& s,
                   std::vector<std::optional<si::PointRecord>>& records) {
  std::vector<std::string> owner;
  for (const std::string& part : m.parts) {
    const nlohmann::json there = read_manifest(part);
    const nlohmann::json sh = there.value("shard", nlohmann::json());
    if (!sh.is_object())
      throw si::SceneError("merge", "'" + part + "' is a whole sweep, not a shard (run without "
                                                 "--shard or a job array)");
    const si::Shard shard{sh.at("index").get<int>(), sh.at("count").get<int>()};
    if (owner.empty()) owner.assign(static_cast<std::size_t>(shard.count), "");
    nlohmann::json here = s.manifest;
    here["shard"] = sh;
    if (const std::string diff = manifest_difference(here, there); !diff.empty())
      throw si::SceneError("merge", "'" + part + "' is not a shard of the same sweep as '" +
                                        m.parts[0] + "': " + diff);
    if (shard.count != static_cast<int>(owner.size()))
      throw si::SceneError("merge", "'" + part + "' is shard " + shard.text() + ", '" +
                                        m.parts[0] + "' one of " + std::to_string(owner.size()));
    std::string& o = owner[static_cast<std::size_t>(shard.index - 1)];
    if (!o.empty())
      throw si::SceneError("merge", "shard " + shard.text() + " is given twice: '" + o +
                                        "' and '" + part + "'");
    o = part;
    const si::JournalContents j = si::read_journal(
        std::filesystem::path(part) / journal_name,
        [&](std::size_t i) { return i < s.points && shard.owns(i); });
    std::size_t want = 0;
    for (std::size_t i = 0; i < s.points; ++i) want += shard.owns(i);
    if (j.records.size() != want)
      throw si::SceneError("merge", "'" + part + "' (shard " + shard.text() + ") has " +
                                        std::to_string(j.records.size()) + " of its " +
                                        std::to_string(want) + " points; rerun that shard "
                                        "with the same arguments to finish it");
    for (const auto& r : j.records) records[r.index] = r;
  }
  std::string missing;
  for (std::size_t k = 0; k < owner.size(); ++k)
    if (owner[k].empty())
      missing += (missing.empty() ? "" : ", ") + std::to_string(k + 1) + "/" +
                 std::to_string(owner.size());
  if (!missing.empty()) throw si::SceneError("merge", "shard(s) " + missing + " missing");
}

int merge(const MergeArgs& m) {
  VaryArgs a;
  try {
    a = args_from_inputs(read_manifest(m.parts.at(0)).at("inputs"));
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  } catch (const nlohmann::json::exception& e) {
    return fail(exit_input, "merge: the manifest of '" + m.parts[0] + "' is not complete: " +
                                e.what());
  }
  a.output = m.output;
  a.force = m.force;
  a.progress = m.progress;
  a.strict = m.strict;
  a.jobs = m.jobs;
  a.jobs_set = m.jobs_set;
  SweepSetup s;
  if (int rc = prepare_sweep(a, s); rc != exit_ok) return rc;
  std::vector<std::optional<si::PointRecord>> records(s.points);
  SweepDir d;
  try {
    collect_parts(m, s, records);
    open_sweep_dir(a, s, d);
    std::string journal;
    for (const auto& r : records) journal += si::journal_line(*r);
    for (const auto& [v, r] : d.bisections) journal += si::journal_line(r);  // a previous merge's
    d.out->write(journal_name, journal);
    d.records = std::move(records);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  } catch (const nlohmann::json::exception& e) {
    return fail(exit_input, std::string("merge: a manifest is not complete: ") + e.what());
  }
  return finish_sweep_dir(a, s, d, std::chrono::steady_clock::now());
}

// ---- the command line of critical, sweep and merge --------------------------------------

// critical and sweep share their options (sweep: --vary or --grid, so not required there).
struct VaryOpts {
  CLI::Option *from = nullptr, *to = nullptr;
};
VaryOpts add_vary_options(CLI::App* cmd, VaryArgs& v, bool required) {
  cmd->add_option("scene", v.scene_path, "scene file (TOML); default: the built-in scene");
  CLI::Option* vary = cmd->add_option("--vary", v.key, "the scene key to vary (section.key)");
  VaryOpts o;
  o.from = cmd->add_option("--from", v.from, "first value of KEY");
  o.to = cmd->add_option("--to", v.to, "last value of KEY (> --from)");
  if (required) {
    vary->required();
    o.from->required();
    o.to->required();
  }
  cmd->add_option("--solver", v.solver, "solver name (see `stringimpact solvers`)")
      ->capture_default_str();
  cmd->add_option("--set", v.sets, "override a scene key: section.key=value (repeatable)")
      ->allow_extra_args(false);
  v.tol_opt = cmd->add_option("--tol", v.tol, "solver's target relative accuracy, in (0, 1)");
  cmd->add_flag("--progress", v.progress, "report progress on stderr");
  cmd->add_flag("--strict", v.strict, "exit 3 if the tolerance was not met at some value");
  return o;
}

CLI::App* add_critical_command(CLI::App& app, VaryArgs& ca) {
  CLI::App* cmd = app.add_subcommand(
      "critical", "find the values of a scene key where the contact duration jumps");
  add_vary_options(cmd, ca, true);
  ca.xtol_opt = cmd->add_option(
      "--xtol", ca.xtol, "relative width of the final bracket on KEY; default: --tol");
  cmd->add_option("--samples", ca.samples, "coarse scan points over [A, B], >= 5")
      ->capture_default_str();
  ca.min_jump_opt = cmd->add_option(
      "--min-jump", ca.min_jump, "smallest jump reported; default: 10 * tol * max duration");
  cmd->add_flag("--json", ca.json, "print a JSON list on stdout");
  return cmd;
}

// The sweep options whose presence matters (--grid excludes some), read after parsing.
struct SweepGiven {
  CLI::Option *jobs = nullptr, *points = nullptr, *x_scale = nullptr;
  VaryOpts vary;
  void read(VaryArgs& a) const {
    a.tol_set = a.tol_opt->count() > 0;
    a.jobs_set = jobs->count() > 0;
    a.from_set = vary.from->count() > 0;
    a.to_set = vary.to->count() > 0;
    a.points_set = points->count() > 0;
    a.x_scale_set = x_scale->count() > 0;
  }
};

SweepGiven add_sweep_command(CLI::App& app, VaryArgs& wa, CLI::App*& cmd) {
  cmd = app.add_subcommand(
      "sweep", "the contact summary over a range of one scene key, or over a grid, as CSV and plot");
  SweepGiven g;
  g.vary = add_vary_options(cmd, wa, false);
  g.points = cmd->add_option("--points", wa.points, "values of KEY, equally spaced, >= 2")
                 ->capture_default_str();
  g.x_scale = cmd->add_option("--x-scale", wa.x_scale, "plot and write x = S * KEY")
                  ->capture_default_str();
  cmd->add_option("--x-label", wa.x_label, "name of x on the plot");
  cmd->add_option("--grid", wa.grid, "sweep the product: KEY=A:B:N or KEY=log:A:B:N (repeatable)")
      ->allow_extra_args(false);
  g.jobs = cmd->add_option("--jobs", wa.jobs, "threads solving points; default: all cores");
  cmd->add_option("--shard", wa.shard,
                  "compute only shard I of N (I/N); default: from a Slurm job array");
  CLI::Option* out = cmd->add_option("--output", wa.output,
                                     "write sweep.csv, timings.csv, jumps.json, sweep.png to DIR")
                         ->required();
  cmd->add_flag("--force", wa.force,
                "allow --output into a non-empty directory (discards another sweep there)")
      ->needs(out);
  return g;
}

// Returns --jobs (whether it was given matters).
CLI::Option* add_merge_command(CLI::App& app, MergeArgs& ma, CLI::App*& cmd) {
  cmd = app.add_subcommand(
      "merge", "join the shards of a sweep (the --shard I/N part directories) into OUTDIR");
  cmd->add_option("outdir", ma.output, "the output directory, as sweep --output")->required();
  cmd->add_option("parts", ma.parts, "the part directories, one per shard")->required();
  cmd->add_flag("--force", ma.force, "allow a non-empty OUTDIR");
  CLI::Option* jobs = cmd->add_option("--jobs", ma.jobs, "threads for the jumps' bisections");
  cmd->add_flag("--progress", ma.progress, "report progress on stderr");
  cmd->add_flag("--strict", ma.strict, "exit 3 if the tolerance was not met at some value");
  return jobs;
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

  VaryArgs ca, wa;
  CLI::App* crit_cmd = add_critical_command(app, ca);
  CLI::App* sweep_cmd = nullptr;
  const SweepGiven given = add_sweep_command(app, wa, sweep_cmd);
  MergeArgs ma;
  CLI::App* merge_cmd = nullptr;
  CLI::Option* merge_jobs = add_merge_command(app, ma, merge_cmd);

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
    if (*crit_cmd) {
      ca.tol_set = ca.tol_opt->count() > 0;
      ca.from_set = ca.to_set = true;
      return critical(ca);
    }
    if (*sweep_cmd) {
      given.read(wa);
      return sweep(wa);
    }
    if (*merge_cmd) {
      ma.jobs_set = merge_jobs->count() > 0;
      if (ma.jobs_set && ma.jobs < 1)
        return fail(exit_input, "--jobs must be >= 1, got " + std::to_string(ma.jobs));
      return merge(ma);
    }
    if (*val_cmd) return si::validate_verb(va);
  } catch (const std::exception& e) {
    return fail(exit_internal, std::string("internal error: ") + e.what());
  }
  return exit_internal;
}
