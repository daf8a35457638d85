// app/vary.cpp — critical's and sweep's common part (see vary.hpp).
#include "app/vary.hpp"

#include <cmath>
#include <iostream>

#include "app/output.hpp"
#include "app/sweep_dir.hpp"

namespace stringimpact::cli {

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
  std::vector<si::Scene> scenes;  // every scan value is a valid scene (scan_values)
  for (double x : xs) scenes.push_back(si::with_value(base, a.key, x));
  const si::ResolvedSolver resolved = si::resolve_solver(a.solver, scenes, sopt.tol);
  if (!resolved.entry)
    return fail(exit_input, resolved.error + (resolved.choice == "auto"
                                                  ? "\n  (" + verb + " --vary " + a.key +
                                                        " over [" + num(a.from) + ", " +
                                                        num(a.to) +
                                                        "]: one solver for the whole scan)"
                                                  : std::string()));
  entry = resolved.entry;
  choice = resolved.choice;
  note = resolved.note;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double x = xs[i];
    const si::Scene& sc = scenes[i];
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

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string at_value(const std::string& key, double x) { return key + " = " + g17(x); }

si::Outcome solve_point(const si::SolverEntry& entry, const si::Scene& sc,
                        const si::SolverOptions& opt, const std::string& where,
                        si::NotEnded not_ended) {
  try {
    return si::solve_scan_point(entry, sc, opt, not_ended);
  } catch (const si::SolverError& e) {
    throw ValueFailure{"solver '" + entry.name + "' failed at " + where + ": " + e.what()};
  }
}

si::Outcome solve_ended(const si::SolverEntry& entry, const si::Scene& sc,
                        const si::SolverOptions& opt, const std::string& key,
                        ToleranceTally& tally) {
  const std::string where = at_value(key, si::value_of(sc, key));
  si::Outcome o = solve_point(entry, sc, opt, where);
  tally.add(o, where);
  return o;
}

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

}  // namespace stringimpact::cli
