// app/sweep_dir.cpp — a sweep's checks and manifest, its output directory (fresh, resumed,
// rolled back) and its end: the bisections of the jumps, the files, the summary (see
// sweep_dir.hpp).
#include "app/sweep_dir.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>

#include "app/critical.hpp"
#include "app/plugins.hpp"
#include "core/report.hpp"
#include "core/scene.hpp"

namespace stringimpact::cli {

bool holds_sweep_manifest(const std::string& dir) {
  std::error_code ec;
  return std::filesystem::is_regular_file(std::filesystem::path(dir) / manifest_name, ec);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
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

namespace {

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
  const si::ResolvedSolver resolved = si::resolve_solver(
      a.solver, scenes, a.tol_set ? std::optional<double>(a.tol) : std::nullopt);
  if (!resolved.entry)
    return fail(exit_input, resolved.error + (resolved.choice == "auto"
                                                  ? "\n  (sweep --grid: one solver for "
                                                    "the whole grid)"
                                                  : ""));
  s.entry = resolved.entry;
  s.wopt.solver_choice = resolved.choice;
  s.wopt.solver_choice_note = resolved.note;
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
  // A plugin's solver: the plugin that computes every number (name, its own version, the
  // digest of its file), so that a resume or a merge with another build of it is refused. Not
  // its file: the same plugin may sit elsewhere on another node.
  json needs = json::array();
  if (s.entry->plugin) {
    json p = si::solver_plugin_json(*s.entry);
    if (p.is_object()) {
      args["plugin"] = {{"name", p["name"]}, {"version", p["version"]}, {"digest", p["digest"]}};
      needs.push_back(p);
    }
  }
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
                 {"x_label", a.x_label},
                 {"plot_format", a.plot_format},
                 // The plugins the sweep needs ({name, version, digest, file, stringimpact}),
                 // for merge's message when one is not loaded.
                 {"plugins", needs}};
  return {{"format", "stringimpact sweep manifest 1"},
          {"args", args},
          {"shard", s.shard ? json{{"index", s.shard->index}, {"count", s.shard->count}}
                            : json(nullptr)},
          {"points", s.points},
          {"inputs", inputs}};
}

}  // namespace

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
  if (const auto f = si::parse_plot_format(a.plot_format))
    s.wopt.plot_format = *f;
  else
    return fail(exit_input, plot_format_error(a.plot_format));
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
  // The picture is drawn again at the end, in this run's --plot-format (not part of the
  // sweep's identity): one of another format would be stale.
  for (si::PlotFormat f : {si::PlotFormat::png, si::PlotFormat::pdf, si::PlotFormat::svg})
    fs::remove(dir / si::plot_file("sweep", f), ec);
  const auto keep = [&](std::size_t i) { return i < s.points && (!s.shard || s.shard->owns(i)); };
  si::JournalContents j = si::read_journal(dir / journal_name, keep);
  d.out->write(journal_name, j.text);  // atomically, without a torn line
  for (auto& r : j.records) d.records[r.index] = r;
  for (auto& r : j.bisections) d.bisections.emplace(*r.at, r);
  d.from_journal = j.records.size();
  d.dropped = j.dropped;
}

namespace {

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
                                            s.wopt.solver_choice, s.wopt.x_label, &messages,
                                            s.wopt.plot_format);
  std::cout << "sweep of " << s.heading() << ": " << s.points << " points, " << g.jumps.size()
            << " jump(s) of the contact duration along " << s.grid.axes.back().key << ", "
            << s.points + g.stats.evaluations << " solves in " << std::setprecision(3) << seconds
            << " s\n"
            << std::flush;
  for (const auto& m : messages) std::cerr << m << "\n";
  for (const auto& p : written) std::cerr << "wrote " << p.string() << "\n";
}

}  // namespace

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

}  // namespace stringimpact::cli
