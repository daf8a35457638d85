// core/report.cpp — JSON record, human summary, --output files.
#include "core/report.hpp"

#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "core/contact.hpp"

namespace stringimpact {

namespace fs = std::filesystem;

namespace {

// A NaN or an infinity in the output is a solver bug: say where, never print it.
void check_finite(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>()))
      throw SolverError("non-finite value in the outcome: " + path + " = " +
                        std::to_string(j.get<double>()));
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      check_finite(it.value(), path.empty() ? it.key() : path + "." + it.key());
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      check_finite(j[i], path + "[" + std::to_string(i) + "]");
  }
}

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string g(double x, int digits = 10) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string csv_timeseries(const Trace& tr) {
  const std::size_t n = tr.t.size();
  const std::vector<const std::vector<double>*> cols = {
      &tr.t, &tr.u0, &tr.u0_dot, &tr.l, &tr.l_dot, &tr.contact_force, &tr.string_energy,
      &tr.point_energy};
  for (const auto* c : cols)
    if (c->size() != n) throw SolverError("trace columns have inconsistent lengths");
  std::string out = "t,u0,u0_dot,l,l_dot,contact_force,string_energy,point_energy\n";
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const double x = (*cols[c])[i];
      if (!std::isfinite(x)) throw SolverError("non-finite value in the trace at row " +
                                               std::to_string(i));
      if (c) out += ',';
      out += g17(x);
    }
    out += '\n';
  }
  return out;
}

std::string csv_snapshot(const Snapshot& s) {
  if (s.x.size() != s.u.size()) throw SolverError("snapshot x and u have different lengths");
  std::string out = "# t = " + g17(s.t) + "\nx,u\n";
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.u[i]))
      throw SolverError("non-finite value in the snapshot at t = " + g17(s.t));
    out += g17(s.x[i]) + "," + g17(s.u[i]) + "\n";
  }
  return out;
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

bool on_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / exe;
    if (::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

// A double-quoted gnuplot string (gnuplot expands backslash escapes inside these).
std::string gp_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string format_g17(double x) { return g17(x); }
void write_text_file(const fs::path& p, const std::string& text) { write_file(p, text); }
bool gnuplot_available() { return on_path("gnuplot"); }
std::string gnuplot_quote(const std::string& s) { return gp_quote(s); }
bool run_gnuplot(const std::string& script, const fs::path& png) {
  if (!gnuplot_available()) return false;
  // A gnuplot that dies early must not kill us with SIGPIPE.
  auto* old = std::signal(SIGPIPE, SIG_IGN);
  FILE* pipe = ::popen("gnuplot >/dev/null 2>&1", "w");
  bool ok = false;
  if (pipe) {
    std::fputs(script.c_str(), pipe);
    ok = ::pclose(pipe) == 0;
  }
  std::signal(SIGPIPE, old);
  return ok && fs::exists(png);
}

namespace {

// Plots the time series with gnuplot if it is installed; false if it did not work.
bool plot_timeseries(const fs::path& csv, const fs::path& png, const std::string& title) {
  if (!on_path("gnuplot")) return false;
  const std::string f = gp_quote(fs::absolute(csv).string());
  std::string script =
      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
      "  set terminal pngcairo size 1400,1000 noenhanced\n"
      "} else {\n"
      "  set terminal png size 1400,1000 noenhanced\n"
      "}\n"
      "set output " + gp_quote(fs::absolute(png).string()) + "\n"
      "set datafile separator ','\n"
      "set grid\n"
      "set xlabel 't'\n"
      "set multiplot layout 2,2 title " + gp_quote(title) + "\n"
      "set title 'deflection of the point'\n"
      "plot " + f + " skip 1 using 1:2 with lines title 'u0'\n"
      "set title 'velocities'\n"
      "plot " + f + " skip 1 using 1:3 with lines title \"u0'\", " +
      f + " skip 1 using 1:5 with lines title \"l'\"\n"
      "set title 'contact force'\n"
      "plot " + f + " skip 1 using 1:6 with lines title \"m u0''\"\n"
      "set title 'energy'\n"
      "plot " + f + " skip 1 using 1:7 with lines title 'string', " +
      f + " skip 1 using 1:8 with lines title 'point', " +
      f + " skip 1 using 1:($7+$8) with lines title 'total'\n"
      "unset multiplot\n"
      "set output\n";
  return run_gnuplot(script, png);
}

}  // namespace

nlohmann::json scene_to_json(const Scene& sc) {
  using nlohmann::json;
  json str = {{"density", sc.string.density},
              {"tension", sc.string.tension},
              {"support_stiffness", sc.string.support_stiffness}};
  if (sc.string.left_end) str["left_end"] = *sc.string.left_end;
  if (sc.string.right_end) str["right_end"] = *sc.string.right_end;
  const ImpactorParams& p = sc.impactor;
  json imp = {{"mass", p.mass},
              {"position", p.position},
              {"normal_speed", p.normal_speed},
              {"tangential_speed", p.tangential_speed},
              {"speed", p.speed()},
              {"angle_deg", p.angle_deg()},
              {"velocity_form",
               p.form == VelocityForm::SpeedAngle ? "speed_angle" : "components"}};
  return {{"string", str},
          {"impactor", imp},
          {"run", {{"t_max", sc.run.t_max}}},
          {"output",
           {{"snapshot_times", sc.output.snapshot_times},
            {"snapshot_points", sc.output.snapshot_points}}}};
}

nlohmann::json outcome_to_json(const Scene& sc, const Outcome& o) {
  using nlohmann::json;
  const ContactSummary& c = o.contact;
  const Dimensionless d = dimensionless(sc, c);
  json j = {
      {"solver", o.solver},
      {"scene", scene_to_json(sc)},
      {"contact",
       {{"ended", c.ended},
        {"duration", c.duration},
        {"normal_velocity", c.normal_velocity},
        {"tangential_velocity", c.tangential_velocity},
        {"slide", c.slide},
        {"restitution", c.restitution},
        {"reflection_angle_deg", c.reflection_angle_deg},
        {"deflection", c.deflection}}},
      {"dimensionless",
       {{"beta", d.beta},
        {"tau_star", d.tau_star},
        {"z_star", d.z_star},
        {"impact_angle_deg", d.impact_angle_deg}}},
      {"accuracy",
       {{"error_estimate", o.accuracy.error_estimate}, {"method", o.accuracy.method}}},
      {"diagnostics",
       {{"energy_drift", o.diagnostics.energy_drift},
        {"wave_momentum_drift", o.diagnostics.wave_momentum_drift}}},
      {"cost",
       {{"wall_seconds", o.cost.wall_seconds},
        {"resolution", o.cost.resolution},
        {"work", o.cost.work},
        {"levels", o.cost.levels},
        {"path", o.cost.path}}},
  };
  // Every contact; a solver that simulated only the first lists it alone.
  json list = json::array();
  if (o.contacts.empty()) {
    list.push_back({{"start", 0.0}, {"end", c.duration}, {"ended", c.ended},
                    {"normal_velocity", c.normal_velocity},
                    {"tangential_velocity", c.tangential_velocity},
                    {"restitution", c.restitution},
                    {"error_estimate", o.accuracy.error_estimate}});
  } else {
    for (const ContactRecord& r : o.contacts)
      list.push_back({{"start", r.start}, {"end", r.end}, {"ended", r.ended},
                      {"normal_velocity", r.normal_velocity},
                      {"tangential_velocity", r.tangential_velocity},
                      {"restitution", r.restitution},
                      {"error_estimate", std::isfinite(r.error_estimate) ? r.error_estimate : -1.0}});
  }
  j["contacts"] = std::move(list);
  j["contacts_complete"] = o.contacts_complete;
  check_finite(j, "");
  return j;
}

std::string outcome_summary(const Scene& sc, const Outcome& o) {
  const ContactSummary& c = o.contact;
  const Dimensionless d = dimensionless(sc, c);
  std::vector<std::pair<std::string, std::string>> rows = {
      {"solver", o.solver},
      {"beta = h m/(2 rho a)", g(d.beta)},
      {"phi0 (impact angle)", g(d.impact_angle_deg) + " deg"},
      {"contact ended", c.ended ? "yes" : "no (state at t_max)"},
      {"tau* = 2 rho a t*/m", g(d.tau_star)},
      {"K (energy restitution)", g(c.restitution)},
      {"phi* (reflection angle)", g(c.reflection_angle_deg) + " deg"},
      {"z* = 2 rho l(t*)/m", g(d.z_star)},
      {"u0'(t*)", g(c.normal_velocity)},
      {"l'(t*)", g(c.tangential_velocity)},
      {"contacts", o.contacts.empty() ? std::string("1 (only the first simulated)")
                                      : std::to_string(o.contacts.size()) +
                                            (o.contacts_complete ? "" : " (more may follow)")},
      {"error estimate", g(o.accuracy.error_estimate, 3) +
                             (o.accuracy.method.empty() ? "" : " (" + o.accuracy.method + ")")},
      {"energy drift", g(o.diagnostics.energy_drift, 3)},
      {"wave-momentum drift", g(o.diagnostics.wave_momentum_drift, 3)},
      {"wall time", g(o.cost.wall_seconds, 3) + " s"},
      {"resolution / path", std::to_string(o.cost.resolution) + " / " +
                                (o.cost.path.empty() ? "-" : o.cost.path) + " (" +
                                std::to_string(o.cost.levels) + " level" +
                                (o.cost.levels == 1 ? "" : "s") + ", work " +
                                std::to_string(o.cost.work) + ")"},
  };
  std::size_t w = 0;
  for (const auto& r : rows) w = std::max(w, r.first.size());
  std::string out;
  for (const auto& [k, v] : rows) out += "  " + k + std::string(w - k.size() + 2, ' ') + v + "\n";
  return out;
}

void check_output_dir(const fs::path& dir, bool force) {
  const auto fail = [](const std::string& why) { return SceneError("--output", why); };
  if (dir.empty()) throw fail("empty path");
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw fail("'" + dir.string() + "' exists and is not a directory");
    if (!fs::is_empty(dir, ec) && !force)
      throw fail("directory exists and is not empty; use --force");
    if (::access(dir.c_str(), W_OK) != 0)
      throw fail("directory '" + dir.string() + "' is not writable");
    return;
  }
  // It will be created: its nearest existing ancestor must be a writable directory.
  fs::path up = fs::absolute(dir, ec).parent_path();
  while (!up.empty() && !fs::exists(up, ec) && up != up.root_path()) up = up.parent_path();
  if (up.empty() || !fs::is_directory(up, ec) || ::access(up.c_str(), W_OK) != 0)
    throw fail("cannot create '" + dir.string() + "': '" + up.string() +
               "' is not a writable directory");
}

std::vector<fs::path> write_outputs(const fs::path& dir, bool force, const Scene& sc,
                                    const Outcome& o) {
  check_output_dir(dir, force);
  // Everything that can fail on the outcome's side fails here, before anything is written.
  std::vector<std::pair<fs::path, std::string>> files;
  files.emplace_back(dir / "summary.json", outcome_to_json(sc, o).dump(2) + "\n");
  files.emplace_back(dir / "timeseries.csv", csv_timeseries(o.trace));
  for (std::size_t k = 0; k < o.snapshots.size(); ++k)
    files.emplace_back(dir / ("snapshot_" + std::to_string(k) + ".csv"),
                       csv_snapshot(o.snapshots[k]));

  fs::create_directories(dir);
  std::vector<fs::path> written;
  for (const auto& [p, text] : files) {
    write_file(p, text);
    written.push_back(p);
  }
  if (o.trace.t.size() >= 2) {
    const fs::path png = dir / "timeseries.png";
    const std::string title = "stringimpact " + o.solver + ": beta = " + g(sc.beta(), 6) +
                              ", phi0 = " + g(sc.impactor.angle_deg(), 6) + " deg";
    if (plot_timeseries(dir / "timeseries.csv", png, title)) written.push_back(png);
  }
  return written;
}

}  // namespace stringimpact
