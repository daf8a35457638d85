// app/sweep.cpp — `stringimpact sweep` (see sweep.hpp).
#include "app/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "app/plots.hpp"
#include "core/report.hpp"

namespace stringimpact {

namespace fs = std::filesystem;

namespace {

std::string g17(double x) { return format_g17(x); }

std::string gfmt(double x, int digits = 10) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string x_label(const SweepResult& r, const SweepOptions& opt) {
  if (!opt.x_label.empty()) return opt.x_label;
  return opt.x_scale == 1 ? r.key : gfmt(opt.x_scale) + " * " + r.key;
}

// The x label of the plot: the user's --x-label as given, else the key with its unit in the
// scene's units (times the scale).
std::string plot_x_label(const SweepResult& r, const SweepOptions& opt) {
  if (!opt.x_label.empty()) return opt.x_label;
  return opt.x_scale == 1 ? key_axis_label(r.key) : gfmt(opt.x_scale) + " × " + key_axis_label(r.key);
}

// The gnuplot script of the sweep, after plot_head: fixed text. Its data is 'sweep.csv' in the
// working directory (DIR), its output ARG1, the page title ARG2 and the x label ARG3 (string
// variables: never read as commands; noenhanced: shown as given), ARG4 the note on the units.
// `skip 3`: the two comment lines and the header (skip counts raw lines); the blank lines break
// the curves at the jumps. The keys sit above the panels, never on the curves.
const char* const sweep_body = R"GP(
set output ARG1
set datafile separator ','
set grid
set autoscale xfix
set xlabel ARG3 noenhanced
set multiplot layout 2,1 title ARG2 noenhanced font ',13'
set title 'duration of the first contact'
set ylabel 't^* [T]'
set key off
plot 'sweep.csv' skip 3 using 2:4 with lines lt 1 title 't^*'
set title 'at the end of the first contact'
set ylabel 'ratio (dimensionless)'
set key above horizontal
set label 1 ARG4 noenhanced at screen 0.99, screen 0.015 right font ',9' tc rgb '#555555'
plot 'sweep.csv' skip 3 using 2:6 with lines lt 1 title "velocity ratio u_0'(t^*)/V_0", \
     'sweep.csv' skip 3 using 2:7 with lines lt 2 title "energy restitution K = (l'^2 + u_0'^2)/V_0^2"
unset multiplot
set output
)GP";

// The picture of a moving-load sweep (the record's max_deflection is filled): the largest
// deflection under the load against x, with the steady state -P/(2 sqrt(kT(1 - v^2/a^2)))
// where it exists (the critical-speed resonance curve when x is v/a), and the force's range.
// Columns as sweep_csv writes them: 14 max_deflection, 15 steady_state_deflection,
// 16 max_force, 17 min_force (empty cells where absent: gnuplot skips them).
const char* const moving_body = R"GP(
set output ARG1
set datafile separator ','
set grid
set autoscale xfix
set xlabel ARG3 noenhanced
set multiplot layout 2,1 title ARG2 noenhanced font ',13'
set title 'deflection under the load'
set ylabel 'u(l(t), t) [L]'
set key above horizontal
plot 'sweep.csv' skip 3 using 2:14 with lines lt 1 lw 2 title 'largest deflection over the run', \
     'sweep.csv' skip 3 using 2:15 with lines lt 2 dt 2 title 'steady state -P/(2 (kT(1 - v^2/a^2))^{1/2})', \
     'sweep.csv' skip 3 using 2:12 with lines lt 3 title 'at the end of the run'
set title 'contact force'
set ylabel 'F [M L/T^2]'
set label 1 ARG4 noenhanced at screen 0.99, screen 0.015 right font ',9' tc rgb '#555555'
plot 'sweep.csv' skip 3 using 2:16 with lines lt 1 title 'largest', \
     'sweep.csv' skip 3 using 2:17 with lines lt 2 title 'smallest'
unset multiplot
set output
)GP";

// A moving-load sweep: the rows' records carry the moving load's extremes.
bool moving_load_sweep(const SweepResult& r) {
  return std::any_of(r.rows.begin(), r.rows.end(), [](const SweepRow& row) {
    return row.outcome.contact.max_deflection.has_value();
  });
}

}  // namespace

SweepResult run_sweep(const Scene& base, const std::string& key, double from, double to,
                      const std::function<Outcome(const Scene&)>& solve,
                      const SweepOptions& opt) {
  ScanStats stats;
  const std::vector<double> xs = scan_values(base, key, from, to, opt.points, &stats);
  std::vector<Outcome> scan;
  const std::size_t every = std::max<std::size_t>(1, xs.size() / 10);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    scan.push_back(solve(with_value(base, key, xs[i])));
    if (opt.critical.progress && ((i + 1) % every == 0 || i + 1 == xs.size()))
      opt.critical.progress("sweep: " + std::to_string(i + 1) + "/" + std::to_string(xs.size()) +
                            " (" + key + " = " + gfmt(xs[i]) + ")");
  }
  return finish_sweep(base, key, xs, stats, scan, solve, opt);
}

SweepResult finish_sweep(const Scene& base, const std::string& key, const std::vector<double>& xs,
                         const ScanStats& stats, const std::vector<Outcome>& scan,
                         const std::function<Outcome(const Scene&)>& solve,
                         const SweepOptions& opt) {
  SweepResult r;
  r.key = key;
  r.stats = stats;
  r.stats.evaluations += xs.size();
  std::map<double, Outcome> cache;
  std::vector<double> ds(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    cache.emplace(xs[i], scan[i]);
    ds[i] = scan[i].contact.duration;
  }
  const auto outcome_at = [&](double x) -> const Outcome& {
    auto it = cache.find(x);
    if (it == cache.end()) it = cache.emplace(x, solve(with_value(base, key, x))).first;
    return it->second;
  };
  r.jumps = locate_jumps(
      xs, ds, [&](double x) { return outcome_at(x).contact.duration; }, opt.critical,
      &r.stats);
  // The rows: the scan values and both ends of every bracket, segments split at the jumps.
  std::vector<double> values = xs;
  for (const Jump& j : r.jumps) {
    values.push_back(j.value_below);
    values.push_back(j.value_above);
  }
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  std::size_t next_jump = 0;
  int segment = 0;
  for (double v : values) {
    while (next_jump < r.jumps.size() && v >= r.jumps[next_jump].value_above) {
      ++segment;
      ++next_jump;
    }
    r.rows.push_back({v, segment, with_value(base, key, v).impactor.speed(), outcome_at(v)});
  }
  return r;
}

std::string sweep_csv(const SweepResult& r, const SweepOptions& opt, const std::string& solver) {
  std::string out = "# stringimpact sweep: " + r.key + " from " + g17(r.stats.first) + " to " +
                    g17(r.stats.last) + ", solver " + solver +
                    (opt.solver_choice == "auto" ? " (--solver auto: " + opt.solver_choice_note + ")"
                                                 : "") +
                    "; x = " + g17(opt.x_scale) +
                    " * " + r.key + " (" + x_label(r, opt) + ")\n";
  out += "# " + std::to_string(r.jumps.size()) +
         " jump(s) of the duration; a blank line separates the branches\n";
  out += r.key +
         ",x,segment,duration,ended,velocity_ratio,restitution,normal_velocity,"
         "tangential_velocity,slide,reflection_angle_deg,deflection,error_estimate";
  // A moving load adds its extremes and its steady state (empty cells where absent).
  const bool moving = moving_load_sweep(r);
  out += moving ? ",max_deflection,steady_state_deflection,max_force,min_force\n" : "\n";
  int segment = 0;
  for (const SweepRow& row : r.rows) {
    const ContactSummary& c = row.outcome.contact;
    const double V = row.speed;
    const std::vector<double> cols = {row.value,         opt.x_scale * row.value,
                                      c.duration,        V > 0 ? c.normal_velocity / V : 0.0,
                                      c.restitution,     c.normal_velocity,
                                      c.tangential_velocity, c.slide,
                                      c.reflection_angle_deg, c.deflection,
                                      row.outcome.accuracy.error_estimate};
    for (double v : cols)
      if (!std::isfinite(v))
        throw SolverError("non-finite value in the sweep at " + r.key + " = " + g17(row.value));
    if (row.segment != segment) {
      out += "\n";
      segment = row.segment;
    }
    out += g17(cols[0]);
    out += ',';
    out += g17(cols[1]);
    out += ',';
    out += std::to_string(row.segment);
    out += ',';
    if (c.ended) out += g17(cols[2]);  // no t* when the contact had not ended: an empty cell
    out += c.ended ? ",1" : ",0";
    for (std::size_t k = 3; k < cols.size(); ++k) {
      out += ',';
      out += g17(cols[k]);
    }
    if (moving)
      for (const std::optional<double>& x :
           {c.max_deflection, c.steady_state_deflection, c.max_force, c.min_force}) {
        out += ',';
        if (x && std::isfinite(*x)) out += g17(*x);
      }
    out += '\n';
  }
  return out;
}

std::vector<fs::path> write_sweep_files(OutputDir& out, const SweepResult& r,
                                        const SweepOptions& opt, const std::string& solver,
                                        const std::vector<std::pair<std::string, std::string>>& extra,
                                        std::vector<std::string>* messages) {
  check_printable("--x-label", opt.x_label);
  const std::string csv = sweep_csv(r, opt, solver);
  const std::string json =
      jumps_to_json(r.jumps, r.key, solver, opt.solver_choice).dump(2) + "\n";
  const fs::path& dir = out.path();
  std::vector<fs::path> written;
  out.write("sweep.csv", csv);
  written.push_back(dir / "sweep.csv");
  for (const auto& [name, text] : extra) {
    out.write(name, text);
    written.push_back(dir / name);
  }
  if (r.rows.size() >= 2) {
    const std::string title = "stringimpact sweep (" + solver + "): " + r.key + " from " +
                              gfmt(r.stats.first, 6) + " to " + gfmt(r.stats.last, 6);
    std::string msg;
    const std::string name = plot_file("sweep", opt.plot_format);
    if (out.plot(name, plot_head(opt.plot_format, 1200, 1000) +
                           (moving_load_sweep(r) ? moving_body : sweep_body),
                 {title, plot_x_label(r, opt), scene_units_note}, msg) == PlotStatus::written) {
      written.push_back(dir / name);
    } else if (messages) {
      messages->push_back("stringimpact: " + msg);
    } else {
      std::fprintf(stderr, "stringimpact: %s\n", msg.c_str());
    }
  }
  out.write("jumps.json", json);  // last: its presence means the set is complete
  written.push_back(dir / "jumps.json");
  out.sync();
  return written;
}

std::vector<fs::path> write_sweep(const fs::path& dir, bool force, const SweepResult& r,
                                  const SweepOptions& opt, const std::string& solver,
                                  std::vector<std::string>* messages) {
  check_output_dir(dir, force);
  check_printable("--x-label", opt.x_label);
  (void)sweep_csv(r, opt, solver);  // a non-finite number fails here, before anything is removed
  OutputDir out(dir);
  out.remove_previous();  // summary.json and jumps.json first
  return write_sweep_files(out, r, opt, solver, {}, messages);
}

// ---- --grid ---------------------------------------------------------------------------------

namespace {

// The gnuplot script of a grid, after plot_head: the duration and the energy restitution
// against the last key, one curve a line of the grid (the other keys fixed), coloured by the
// first key's value on a colour bar (a one-key grid: one curve). ARG1 the output, ARG2 the
// title, ARG3 the x label (noenhanced: as given), ARG4 four numbers: the x column, the
// duration's column, the points a line, the lines; ARG5 two words, "log" or "linear": the x
// axis, the colour axis; ARG6 the colour bar's label, ARG7 the note on the units (all strings:
// never read as commands; gnuplot 5.4 has ARG1 to ARG9). `skip 2`: the comment line and the
// header; the rows are one block, a line of the grid `every ::first::last` of it.
const char* const grid_body = R"GP(
set output ARG1
set datafile separator ','
set grid
set key off
xc = word(ARG4, 1) + 0
dc = word(ARG4, 2) + 0
n = word(ARG4, 3) + 0
nl = word(ARG4, 4) + 0
if (word(ARG5, 1) eq 'log') { set logscale x }
if (word(ARG5, 2) eq 'log') { set logscale cb }
set autoscale xfix
set xlabel ARG3 noenhanced
set cblabel ARG6 noenhanced
set label 1 ARG7 noenhanced at screen 0.99, screen 0.015 right font ',9' tc rgb '#555555'
set multiplot layout 2,1 title ARG2 noenhanced font ',13'
set title 'duration of the first contact'.(nl > 1 ? ', one curve a value of the colour bar' : '')
set ylabel 't^* [T]'
if (nl > 1) {
  plot for [l=0:nl-1] 'sweep.csv' skip 2 every ::(l*n)::(l*n+n-1) \
    using (column(xc)):(column(dc)):(column(1)) with linespoints lw 2 pt 7 ps 0.5 lc palette
} else {
  plot 'sweep.csv' skip 2 using (column(xc)):(column(dc)) with linespoints lt 1 pt 7 ps 0.5
}
set title "energy restitution K = (l'^2 + u_0'^2)/V_0^2 at t^*"
set ylabel 'energy restitution (dimensionless)'
if (nl > 1) {
  plot for [l=0:nl-1] 'sweep.csv' skip 2 every ::(l*n)::(l*n+n-1) \
    using (column(xc)):(column(dc+4)):(column(1)) with linespoints lw 2 pt 7 ps 0.5 lc palette
} else {
  plot 'sweep.csv' skip 2 using (column(xc)):(column(dc+4)) with linespoints lt 1 pt 7 ps 0.5
}
unset multiplot
set output
)GP";

std::vector<double> line_values(const Grid& g, std::size_t line, double last) {
  std::vector<double> p = g.point(line * g.values.back().size());
  p.back() = last;
  return p;
}

}  // namespace

std::vector<GridJump> grid_jumps(const Grid& grid, const std::vector<PointRecord>& records,
                                 const std::function<PointRecord(const std::vector<double>&)>& solve,
                                 const CriticalOptions& opt, int jobs, ScanStats* stats) {
  const std::vector<double>& xs = grid.values.back();
  const std::size_t lines = grid.size() / xs.size();
  std::vector<std::vector<GridJump>> found(lines);
  std::vector<ScanStats> st(lines);
  CriticalOptions quiet = opt;
  quiet.progress = nullptr;  // lines run on several threads
  parallel_for(lines, jobs, [&](std::size_t l) {
    std::vector<double> ds(xs.size());
    for (std::size_t k = 0; k < xs.size(); ++k) {
      // A point whose contact never ends (kept by the grid): no duration, no jumps on its line.
      if (!records[l * xs.size() + k].contact.ended) return;
      ds[k] = records[l * xs.size() + k].contact.duration;
    }
    const auto f = [&](double x) { return solve(line_values(grid, l, x)).contact.duration; };
    for (const Jump& j : locate_jumps(xs, ds, f, quiet, &st[l])) {
      std::vector<double> at = line_values(grid, l, 0);
      at.pop_back();
      found[l].push_back({at, j});
    }
  });
  std::vector<GridJump> out;
  for (std::size_t l = 0; l < lines; ++l) {
    out.insert(out.end(), found[l].begin(), found[l].end());
    if (stats) {
      stats->evaluations += st[l].evaluations;
      stats->candidates += st[l].candidates;
      stats->rejected += st[l].rejected;
      stats->floor = std::max(stats->floor, st[l].floor);
    }
  }
  return out;
}

// Appended piecewise (gcc 12 warns, falsely, on " " + std::string).
std::string grid_heading(const Grid& grid, const std::string& solver, const std::string& choice,
                         const std::string& note) {
  std::string out = "grid";
  for (const auto& ax : grid.axes) {
    out += ' ';
    out += ax.spec();
  }
  out += "; solver ";
  out += solver;
  if (choice == "auto") {
    out += " (--solver auto: ";
    out += note;
    out += ')';
  }
  return out;
}

std::string grid_csv(const GridSweep& g, const std::string& heading) {
  std::string out = "# stringimpact sweep: ";
  out += heading;
  out += '\n';
  for (const std::string& k : g.grid.keys()) out += k + ",";
  out += "ended,end_reason,duration,normal_velocity,tangential_velocity,slide,restitution,"
         "reflection_angle_deg,deflection,error_estimate,tolerance_met\n";
  for (std::size_t i = 0; i < g.records.size(); ++i) {
    const PointRecord& r = g.records[i];
    const ContactSummary& c = r.contact;
    std::string row;
    for (double v : g.grid.point(i)) row += g17(v) + ",";
    row += c.ended ? "1," : "0,";
    row += c.end_reason;
    const auto cell = [&](double v) {
      if (!std::isfinite(v))
        throw SolverError("non-finite value in the sweep at point " + std::to_string(i));
      std::string text(1, ',');
      text += g17(v);
      return text;
    };
    const std::string duration = cell(c.duration);
    row += c.ended ? duration : ",";  // no t* when the contact had not ended: an empty cell
    for (double v : {c.normal_velocity, c.tangential_velocity, c.slide, c.restitution,
                     c.reflection_angle_deg, c.deflection, r.error_estimate})
      row += cell(v);
    row += !r.tolerance_met ? "," : *r.tolerance_met ? ",1" : ",0";
    out += row + "\n";
  }
  return out;
}

std::string grid_timings_csv(const GridSweep& g) {
  std::string out;
  for (const std::string& k : g.grid.keys()) out += k + ",";
  out += "wall_seconds\n";
  for (std::size_t i = 0; i < g.records.size(); ++i) {
    for (double v : g.grid.point(i)) out += g17(v) + ",";
    out += gfmt(g.records[i].wall_seconds, 6) + "\n";
  }
  return out;
}

nlohmann::ordered_json grid_jumps_json(const GridSweep& g, const std::string& solver,
                                       const std::string& solver_choice) {
  const std::vector<std::string> keys = g.grid.keys();
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const GridJump& gj : g.jumps) {
    nlohmann::ordered_json j = jumps_to_json({gj.jump}, keys.back(), solver, solver_choice)[0];
    if (!gj.at.empty()) {
      nlohmann::ordered_json at = nlohmann::ordered_json::object();
      for (std::size_t k = 0; k < gj.at.size(); ++k) at[keys[k]] = gj.at[k];
      j["at"] = at;
    }
    list.push_back(j);
  }
  return list;
}

std::vector<fs::path> write_grid_files(OutputDir& out, const GridSweep& g,
                                       const std::string& heading, const std::string& solver,
                                       const std::string& solver_choice,
                                       const std::string& x_label,
                                       std::vector<std::string>* messages, PlotFormat format) {
  const std::string csv = grid_csv(g, heading);
  const std::string times = grid_timings_csv(g);
  const std::string json = grid_jumps_json(g, solver, solver_choice).dump(2) + "\n";
  const fs::path& dir = out.path();
  std::vector<fs::path> written;
  out.write("sweep.csv", csv);
  written.push_back(dir / "sweep.csv");
  out.write("timings.csv", times);
  written.push_back(dir / "timings.csv");
  const bool any_ended = std::any_of(g.records.begin(), g.records.end(),
                                     [](const PointRecord& r) { return r.contact.ended; });
  if (g.records.size() >= 2 && !any_ended && messages)
    messages->push_back("stringimpact: note: no contact ended (the contact never ends on these "
                        "scenes): no durations to plot; " + plot_file("sweep", format) +
                        " not written (sweep.csv has the state at run.t_max)");
  if (g.records.size() >= 2 && any_ended) {
    const std::size_t nk = g.grid.axes.size();
    const std::string title =
        "stringimpact sweep (" + solver + "): " + heading.substr(0, heading.find(';'));
    const std::size_t n = g.grid.values.back().size();
    const std::string name = plot_file("sweep", format);
    std::string msg;
    if (out.plot(name, plot_head(format, 1200, 1100) + grid_body,
                 {title, x_label.empty() ? key_axis_label(g.grid.axes.back().key) : x_label,
                  std::to_string(nk) + " " + std::to_string(nk + 3) + " " + std::to_string(n) +
                      " " + std::to_string(g.records.size() / n),
                  std::string(g.grid.axes.back().log ? "log" : "linear") +
                      (g.grid.axes.front().log ? " log" : " linear"),
                  key_axis_label(g.grid.axes.front().key), scene_units_note},
                 msg) == PlotStatus::written)
      written.push_back(dir / name);
    else if (messages)
      messages->push_back("stringimpact: " + msg);
  }
  out.write("jumps.json", json);  // last: its presence means the set is complete
  written.push_back(dir / "jumps.json");
  out.sync();
  return written;
}

}  // namespace stringimpact
