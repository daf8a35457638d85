// python/module.cpp — the C++ half of the Python module `stringimpact`.
//
// A thin pybind11 layer over the libraries the CLI uses: the scene (parsed from TOML text, with
// `--set` overrides: the same parser and validation as the CLI), a run (what `stringimpact run`
// does: the solver choice, the solve, settle_tolerance, and the JSON record of core/report),
// the solvers' traits (solvers_json), critical (find_jumps) and the points of a sweep. The
// pure-Python package (python/stringimpact/__init__.py) builds the public API on it: sweeps
// (locally or over Dask), structured arrays, pandas. A sweep's point is solved here and
// returned as its journal line (app/points.hpp: round-trip exact text), so that a point can
// travel between processes and the finished sweep is the CLI's sweep.csv, byte for byte.
//
// Every solve releases the GIL (py::gil_scoped_release): threads solve in parallel. Every use
// of the registry (find a solver, list them, load a plugin into it) holds the GIL, so that a
// plugin loaded while other threads solve never races with a look-up (app/plugins.hpp: load
// before the registry is used from several threads); a solve only uses its own entry.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include "app/critical.hpp"
#include "app/plugins.hpp"
#include "app/points.hpp"
#include "app/registry.hpp"
#include "app/sweep.hpp"
#include "core/report.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

// The project's version (the top-level CMakeLists.txt's project(... VERSION ...), as the CLI's
// --version): python/CMakeLists.txt defines it.
#ifndef STRINGIMPACT_VERSION
#define STRINGIMPACT_VERSION "unknown"
#endif

namespace py = pybind11;
namespace si = stringimpact;

namespace {

// A scene and the text it was parsed from (TOML + overrides), so that it can be re-parsed
// with more overrides (with_) and pickled (the text travels, not the struct).
struct PyScene {
  std::string toml;
  std::vector<std::string> overrides;
  std::string source;
  si::Scene scene;
};

// SceneError → ValueError (its message names the key); SolverError → stringimpact.SolverError.
PyScene make_scene(std::string toml, std::vector<std::string> overrides, std::string source) {
  PyScene s{std::move(toml), std::move(overrides), std::move(source), {}};
  s.scene = si::parse_scene(s.toml, s.overrides, s.source);
  return s;
}

py::object json_to_py(const nlohmann::json& j) {
  // dump() writes doubles round-trip exact, and json.loads reads them back exactly: the
  // values equal the CLI's JSON record's as Python parses them.
  return py::module_::import("json").attr("loads")(j.dump());
}

std::string g17(double x) { return si::format_g17(x); }

// A std::vector<double> moved into a NumPy array that owns it (no copy).
py::array_t<double> as_array(std::vector<double>&& v) {
  auto* owned = new std::vector<double>(std::move(v));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  return py::array_t<double>({static_cast<py::ssize_t>(owned->size())}, {sizeof(double)},
                             owned->data(), free_when_done);
}

// A solver by name (the plans have resolved "auto" already: with no scenes it is no name).
const si::SolverEntry& entry_named(const std::string& name) {
  const si::ResolvedSolver r = si::resolve_solver(name, {}, std::nullopt);
  if (!r.entry) throw py::value_error(r.error);
  return *r.entry;
}

si::SolverOptions make_options(std::optional<double> tol, std::optional<int> resolution) {
  si::SolverOptions opt;
  if (tol) {
    if (!(std::isfinite(*tol) && *tol > 0 && *tol < 1))
      throw py::value_error("tol must be a finite number in (0, 1), got " + g17(*tol));
    opt.tol = *tol;
  }
  if (resolution) {
    if (*resolution < 1)
      throw py::value_error("resolution must be >= 1, got " + std::to_string(*resolution));
    opt.resolution = *resolution;
  }
  return opt;
}

// The solver for `scenes` as the CLI chooses it ("auto": one for all, at tol), and its
// support at every scene; ValueError otherwise (the CLI's exit 2).
si::ResolvedSolver choose(const std::string& solver, const std::vector<si::Scene>& scenes,
                          const std::string& where, std::optional<double> tol = std::nullopt) {
  const si::ResolvedSolver c = si::resolve_solver(solver, scenes, tol, "solver");
  if (!c.entry) throw py::value_error(c.error);
  for (std::size_t i = 0; i < scenes.size(); ++i)
    if (const si::Support s = si::support_of(*c.entry, scenes[i]); !s)
      throw py::value_error("solver '" + c.entry->name + "' does not support this scene" +
                            (scenes.size() > 1 ? " at " + where + " #" + std::to_string(i) : "") +
                            ": " + s.reason);
  return c;
}

// The result of run(): the outcome and the JSON record (made once, in run()).
struct PyResult {
  si::Scene scene;
  si::Outcome outcome;
  nlohmann::json record;
};

PyResult run(const PyScene& ps, const std::string& solver, std::optional<double> tol,
             std::optional<int> resolution, bool trace) {
  si::SolverOptions opt = make_options(tol, resolution);
  opt.record_trace = trace;
  const si::ResolvedSolver c = choose(solver, {ps.scene}, "", resolution ? std::nullopt : tol);
  PyResult r{ps.scene, {}, {}};
  {
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    r.outcome = c.entry->solve(ps.scene, opt);  // a plugin's: any throw is a SolverError (app/plugins.cpp)
    const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
    if (r.outcome.cost.wall_seconds == 0) r.outcome.cost.wall_seconds = dt.count();
  }
  if (r.outcome.solver.empty()) r.outcome.solver = c.entry->name;
  r.outcome.solver_choice = c.choice;
  r.outcome.solver_choice_note = c.note;
  r.outcome.plugin = si::outcome_plugin(*c.entry);  // the record's "plugin" (app/run.cpp)
  si::settle_tolerance(r.outcome, opt);
  // A non-finite number in the outcome is the solver's fault: a SolverError from the record's
  // writer, worded as the CLI's exit 3 (app/cli.hpp, report_guarded).
  try {
    r.record = si::outcome_to_json(r.scene, r.outcome);
  } catch (const si::SolverError& e) {
    throw si::SolverError("solver '" + c.entry->name + "' produced a bad outcome: " + e.what());
  }
  return r;
}

// One point of a scan, as the CLI's sweep and critical solve it (app/vary.cpp, solve_point): a
// contact that had not ended by t_max is a failure, except at a grid's point on a scene where
// it never ends (h = 0 on an infinite string; NotEnded::keep_if_never_ends, as
// app/sweep_verb.cpp passes for --grid): that point is its state at t_max.
si::Outcome solve_point(const si::SolverEntry& entry, const si::Scene& sc,
                        const si::SolverOptions& opt, const std::string& where,
                        si::NotEnded not_ended = si::NotEnded::fail) {
  try {
    return si::solve_scan_point(entry, sc, opt, not_ended);
  } catch (const si::SolverError& e) {
    throw si::SolverError("solver '" + entry.name + "' failed at " + where + ": " + e.what());
  }
}

std::string at_value(const std::string& key, double x) { return key + " = " + g17(x); }

si::Scene grid_scene(const si::Scene& base, const std::vector<std::string>& keys,
                     const std::vector<double>& v) {
  si::Scene sc = base;
  for (std::size_t k = 0; k < v.size(); ++k) sc = si::with_value(sc, keys[k], v[k]);
  return sc;
}
std::string grid_where(const std::vector<std::string>& keys, const std::vector<double>& v) {
  std::string out;
  for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + at_value(keys[k], v[k]);
  return out;
}

// A point of a sweep (one value per key), solved: its journal line (round-trip exact). `grid`:
// a point of a grid sweep (NotEnded::keep_if_never_ends), else of a one-key sweep.
std::string solve_point_line(const PyScene& ps, const std::vector<std::string>& keys,
                             const std::vector<double>& values, std::size_t index,
                             const std::string& solver, std::optional<double> tol, bool grid) {
  const si::SolverOptions opt = make_options(tol, std::nullopt);
  const si::SolverEntry& e = entry_named(solver);
  const si::Scene sc = grid_scene(ps.scene, keys, values);
  py::gil_scoped_release release;
  const auto t0 = std::chrono::steady_clock::now();
  const si::Outcome o =
      solve_point(e, sc, opt, grid_where(keys, values),
                  grid ? si::NotEnded::keep_if_never_ends : si::NotEnded::fail);
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  std::string line = si::journal_line(si::record_of(index, o, dt.count()));
  line.pop_back();  // the newline
  return line;
}

std::vector<si::PointRecord> parse_lines(const std::vector<std::string>& lines) {
  std::vector<si::PointRecord> out;
  for (const auto& l : lines) {
    auto r = si::parse_journal_line(l);
    if (!r) throw py::value_error("not a point's record: " + l.substr(0, 80));
    out.push_back(std::move(*r));
  }
  return out;
}

si::CriticalOptions critical_options(std::optional<double> tol, std::optional<double> xtol,
                                     std::optional<double> min_jump) {
  si::CriticalOptions copt;
  copt.noise = make_options(tol, std::nullopt).effective_tol();
  copt.xtol = copt.noise;
  if (xtol) {
    if (!(std::isfinite(*xtol) && *xtol > 0 && *xtol < 1))
      throw py::value_error("xtol must be a finite number in (0, 1), got " + g17(*xtol));
    copt.xtol = *xtol;
  }
  if (min_jump) {
    if (!(std::isfinite(*min_jump) && *min_jump > 0))
      throw py::value_error("min_jump must be a finite number > 0, got " + g17(*min_jump));
    copt.min_jump = *min_jump;
  }
  return copt;
}

// The plan of a one-key sweep: its scan values and its solver (checked at every value).
py::dict vary_plan(const PyScene& ps, const std::string& key, double from, double to, int points,
                   const std::string& solver) {
  if (points < 2) throw py::value_error("points must be >= 2, got " + std::to_string(points));
  const std::vector<double> xs = si::scan_values(ps.scene, key, from, to, points);
  std::vector<si::Scene> scenes;
  for (double x : xs) scenes.push_back(si::with_value(ps.scene, key, x));
  const si::ResolvedSolver c = choose(solver, scenes, key);
  py::dict d;
  d["values"] = xs;
  d["solver"] = c.entry->name;
  d["solver_choice"] = c.choice;
  d["solver_choice_note"] = c.note;
  return d;
}

// A one-key sweep finished from its points' lines (by index): the jumps (bisections solved
// here) and sweep.csv's text, as the CLI writes it.
std::string vary_finish(const PyScene& ps, const std::string& key, double from, double to,
                        int points, const std::string& solver, const std::string& choice,
                        const std::string& note, std::optional<double> tol,
                        const std::vector<std::string>& lines) {
  const si::SolverOptions opt = make_options(tol, std::nullopt);
  const si::SolverEntry& e = entry_named(solver);
  si::ScanStats stats;
  const std::vector<double> xs = si::scan_values(ps.scene, key, from, to, points, &stats);
  const std::vector<si::PointRecord> recs = parse_lines(lines);
  if (recs.size() != xs.size()) throw py::value_error("one record per scan value expected");
  si::SweepOptions wopt;
  wopt.points = points;
  wopt.critical = critical_options(tol, std::nullopt, std::nullopt);
  wopt.solver_choice = choice;
  wopt.solver_choice_note = note;
  py::gil_scoped_release release;
  std::vector<si::Outcome> scan;
  for (const auto& r : recs) scan.push_back(si::outcome_of(r, e.name));
  const si::SweepResult r = si::finish_sweep(
      ps.scene, key, xs, stats, scan,
      [&](const si::Scene& sc) {
        const si::Outcome o = solve_point(e, sc, opt, at_value(key, si::value_of(sc, key)));
        return si::outcome_of(si::record_of(0, o, 0), e.name);
      },
      wopt);
  return si::sweep_csv(r, wopt, e.name);
}

// The plan of a grid sweep: every point's values (row-major) and the solver.
py::dict grid_plan(const PyScene& ps, const std::vector<std::string>& specs,
                   const std::string& solver) {
  std::vector<si::GridAxis> axes;
  for (const auto& g : specs) axes.push_back(si::parse_grid_axis(g));
  const si::Grid grid = si::make_grid(std::move(axes));
  const std::vector<std::string> keys = grid.keys();
  std::vector<std::vector<double>> pts;
  std::vector<si::Scene> scenes;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    pts.push_back(grid.point(i));
    scenes.push_back(grid_scene(ps.scene, keys, pts.back()));
  }
  const si::ResolvedSolver c = choose(solver, scenes, "grid point");
  // sweep.csv's first line, as the CLI writes it.
  const std::string heading = si::grid_heading(grid, c.entry->name, c.choice, c.note);
  py::dict d;
  d["keys"] = keys;
  d["points"] = pts;
  d["solver"] = c.entry->name;
  d["solver_choice"] = c.choice;
  d["solver_choice_note"] = c.note;
  d["heading"] = heading;
  return d;
}

std::string grid_finish(const PyScene& ps, const std::vector<std::string>& specs,
                        const std::string& solver, const std::string& heading,
                        std::optional<double> tol, const std::vector<std::string>& lines,
                        int jobs) {
  const si::SolverOptions opt = make_options(tol, std::nullopt);
  const si::SolverEntry& e = entry_named(solver);
  std::vector<si::GridAxis> axes;
  for (const auto& g : specs) axes.push_back(si::parse_grid_axis(g));
  si::GridSweep g;
  g.grid = si::make_grid(std::move(axes));
  g.records = parse_lines(lines);
  if (g.records.size() != g.grid.size()) throw py::value_error("one record per point expected");
  const std::vector<std::string> keys = g.grid.keys();
  const si::CriticalOptions copt = critical_options(tol, std::nullopt, std::nullopt);
  py::gil_scoped_release release;
  g.jumps = si::grid_jumps(
      g.grid, g.records,
      [&](const std::vector<double>& v) {
        const si::Outcome o = solve_point(e, grid_scene(ps.scene, keys, v), opt, grid_where(keys, v));
        si::PointRecord r = si::record_of(0, o, 0);
        r.at = v;
        return r;
      },
      copt, std::max(1, jobs), &g.stats);
  return si::grid_csv(g, heading);
}

// critical: the CLI's `critical --json` list.
py::object critical(const PyScene& ps, const std::string& key, double from, double to,
                    const std::string& solver, std::optional<double> tol, std::optional<double> xtol,
                    int samples, std::optional<double> min_jump) {
  if (samples < 5) throw py::value_error("samples must be >= 5, got " + std::to_string(samples));
  si::SolverOptions opt = make_options(tol, std::nullopt);
  opt.first_contact_only = true;  // only the first contact's duration is compared
  si::CriticalOptions copt = critical_options(tol, xtol, min_jump);
  copt.samples = samples;
  const std::vector<double> xs = si::scan_values(ps.scene, key, from, to, samples);
  std::vector<si::Scene> scenes;
  for (double x : xs) scenes.push_back(si::with_value(ps.scene, key, x));
  const si::ResolvedSolver c = choose(solver, scenes, key, tol);
  std::vector<si::Jump> jumps;
  {
    py::gil_scoped_release release;
    jumps = si::find_jumps(
        ps.scene, key, from, to,
        [&](const si::Scene& sc) {
          return solve_point(*c.entry, sc, opt, at_value(key, si::value_of(sc, key)))
              .contact.duration;
        },
        copt);
  }
  return json_to_py(si::jumps_to_json(jumps, key, c.entry->name, c.choice));
}

// ---- plugins (app/plugins.hpp) ----------------------------------------------------------

// plugin_json (name, version, digest, file, stringimpact) and the names of its solvers.
py::object plugin_info(const si::LoadedPlugin& p) {
  nlohmann::json j = si::plugin_json(p);
  j["solvers"] = p.solvers;
  return json_to_py(j);
}

// load_plugin, idempotent: a file already loaded (the same absolute path) is the plugin loaded
// from it, if its bytes are still the ones loaded (the same digest); a process cannot load
// another build over a loaded plugin (its solvers' names are taken, its code stays), so
// changed bytes are a PluginError. With `digest` (a Dask worker: the digest of the plugin the
// sweep's caller loaded), the plugin at `path` must be that build: one already loaded here
// must have it, a file not yet loaded must have it before it is loaded.
py::object load_plugin(const std::string& path, std::optional<std::string> digest) {
  if (const si::LoadedPlugin* p = si::find_loaded_plugin(path)) {
    if (digest) {
      if (p->digest != *digest)
        throw si::PluginError(path, "the plugin loaded here from this file has digest " +
                                        p->digest + ", not " + *digest +
                                        " (the one loaded where the sweep started): put the "
                                        "same build at this path on every worker");
      return plugin_info(*p);
    }
    const std::string now = si::file_digest(path);
    if (now != p->digest)
      throw si::PluginError(path, "its bytes changed since it was loaded from this file (digest " +
                                      p->digest + " then, " + now + " now): a process cannot "
                                      "load another build of a loaded plugin; start a new "
                                      "Python process to use it");
    return plugin_info(*p);
  }
  std::error_code ec;
  if (digest && std::filesystem::is_regular_file(path, ec)) {  // else load_plugin says why not
    const std::string here = si::file_digest(path);
    if (here != *digest)
      throw si::PluginError(path, "the file here has digest " + here + ", not " + *digest +
                                      " (the one loaded where the sweep started): put the same "
                                      "build at this path on every worker");
  }
  const si::LoadedPlugin& p = si::load_plugin(path);
  if (digest && p.digest != *digest)  // the file changed between the check and the load
    throw si::PluginError(path, "the file changed while it was loaded (digest " + p.digest +
                                    ", not " + *digest + ")");
  return plugin_info(p);
}

py::list plugins() {
  py::list out;
  for (const si::LoadedPlugin& p : si::loaded_plugins()) out.append(plugin_info(p));
  return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The C++ core of stringimpact (use the package `stringimpact`).";
  m.attr("__version__") = STRINGIMPACT_VERSION;

  py::register_exception<si::SolverError>(m, "SolverError", PyExc_RuntimeError);
  // "plugin 'PATH': REASON" (app/plugins.hpp), a ValueError: bad input, as the CLI's exit 2.
  py::register_exception<si::PluginError>(m, "PluginError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const si::SceneError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<PyScene>(m, "Scene")
      .def(py::init([] { return make_scene(si::default_scene_toml(), {}, "<default scene>"); }))
      .def_static(
          "from_toml_text",
          [](const std::string& text, const std::vector<std::string>& overrides,
             const std::string& source) { return make_scene(text, overrides, source); },
          py::arg("text"), py::arg("overrides") = std::vector<std::string>{},
          py::arg("source") = "<scene>")
      .def_static("from_file",
                  [](const std::string& path) {
                    // The CLI's reader (size limit, unreadable file: SceneError naming the
                    // path); the text is kept for with_ and pickling.
                    PyScene s{"", {}, path, si::parse_scene_file(path)};
                    std::ifstream in(path, std::ios::binary);
                    std::ostringstream text;
                    text << in.rdbuf();
                    s.toml = text.str();
                    return s;
                  })
      .def("with_overrides",
           [](const PyScene& s, const std::vector<std::string>& more) {
             std::vector<std::string> o = s.overrides;
             o.insert(o.end(), more.begin(), more.end());
             return make_scene(s.toml, o, s.source);
           })
      .def_readonly("toml_text", &PyScene::toml)
      .def_readonly("overrides", &PyScene::overrides)
      .def_readonly("source", &PyScene::source)
      .def("to_dict", [](const PyScene& s) { return json_to_py(si::scene_to_json(s.scene)); })
      .def("value", [](const PyScene& s, const std::string& key) { return si::value_of(s.scene, key); })
      .def_property_readonly("beta", [](const PyScene& s) { return s.scene.beta(); })
      .def_property_readonly("mass_ratio_time",
                             [](const PyScene& s) { return s.scene.mass_ratio_time(); });

  py::class_<PyResult>(m, "Result")
      .def("to_dict", [](const PyResult& r) { return json_to_py(r.record); })
      .def("take_trace",
           [](PyResult& r) {
             si::Trace& t = r.outcome.trace;
             py::dict d;
             d["t"] = as_array(std::move(t.t));
             d["u0"] = as_array(std::move(t.u0));
             d["u0_dot"] = as_array(std::move(t.u0_dot));
             d["l"] = as_array(std::move(t.l));
             d["l_dot"] = as_array(std::move(t.l_dot));
             d["contact_force"] = as_array(std::move(t.contact_force));
             d["string_energy"] = as_array(std::move(t.string_energy));
             d["point_energy"] = as_array(std::move(t.point_energy));
             // A compliant head's compression δ (timeseries.csv's last column then).
             if (!t.compression.empty()) d["compression"] = as_array(std::move(t.compression));
             t = si::Trace{};
             return d;
           })
      .def("take_snapshots",
           [](PyResult& r) {
             py::list out;
             for (auto& s : r.outcome.snapshots) {
               py::dict d;
               d["t"] = s.t;
               d["x"] = as_array(std::move(s.x));
               d["u"] = as_array(std::move(s.u));
               out.append(d);
             }
             r.outcome.snapshots.clear();
             return out;
           })
      .def("tolerance_warning", [](const PyResult& r) { return si::tolerance_warning(r.outcome); })
      .def("contact_warning",
           [](const PyResult& r) { return si::contact_warning(r.scene, r.outcome); })
      .def("summary", [](const PyResult& r) { return si::outcome_summary(r.scene, r.outcome); });

  m.def("run", &run, py::arg("scene"), py::arg("solver"), py::arg("tol"), py::arg("resolution"),
        py::arg("trace"));
  m.def("solvers_json",
        [](const PyScene& s) { return json_to_py(si::solvers_json(s.scene)); });
  m.def("supports", [](const std::string& name, const PyScene& s) {
    const si::Support sup = si::support_of(entry_named(name), s.scene);
    return std::make_pair(sup.ok, sup.reason);
  });
  m.def("variable_keys", [] { return si::variable_keys(); });
  m.def("critical", &critical);
  m.def("vary_plan", &vary_plan);
  m.def("vary_finish", &vary_finish);
  m.def("grid_plan", &grid_plan);
  m.def("grid_finish", &grid_finish);
  m.def("solve_point", &solve_point_line, py::arg("scene"), py::arg("keys"), py::arg("values"),
        py::arg("index"), py::arg("solver"), py::arg("tol"), py::arg("grid") = false);
  m.def("load_plugin", &load_plugin, py::arg("path"), py::arg("digest") = std::nullopt);
  m.def("plugins", &plugins);
  // The plugin that registered the solver `name` (plugin_info), or None for a built-in's.
  m.def("solver_plugin", [](const std::string& name) -> py::object {
    const si::LoadedPlugin* p = si::plugin_of(entry_named(name));
    return p ? plugin_info(*p) : py::none();
  });
  m.def("plugin_path_list", [](const std::string& value) { return si::plugin_path_list(value); });
}
