// app/sweep.cpp — `stringimpact sweep` (see sweep.hpp).
#include "app/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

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

// The gnuplot script of the sweep: fixed text. Its data is 'sweep.csv' in the working
// directory (DIR), its output ARG1, the page title ARG2 and the x label ARG3 (string
// variables: never read as commands; noenhanced: no markup). `skip 3`: the two comment lines
// and the header (skip counts raw lines); the blank lines break the curves at the jumps.
const char* const sweep_script =
    "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
    "  set terminal pngcairo size 1200,1000 noenhanced\n"
    "} else {\n"
    "  set terminal png size 1200,1000 noenhanced\n"
    "}\n"
    "set output ARG1\n"
    "set datafile separator ','\n"
    "set grid\n"
    "set key left top\n"
    "set autoscale xfix\n"
    "set xlabel ARG3 noenhanced\n"
    "set multiplot layout 2,1 title ARG2 noenhanced\n"
    "set title 'duration of the first contact' noenhanced\n"
    "set ylabel 't*' noenhanced\n"
    "plot 'sweep.csv' skip 3 using 2:4 with lines lw 2 title 't*'\n"
    "set title 'at the end of the first contact' noenhanced\n"
    "set ylabel 'ratio' noenhanced\n"
    "set key right bottom\n"
    "plot 'sweep.csv' skip 3 using 2:6 with lines lw 2 title \"u0'(t*)/V0 (seed 001's K)\", "
    "'sweep.csv' skip 3 using 2:7 with lines lw 2 title 'energy ratio (restitution)'\n"
    "unset multiplot\n"
    "set output\n";

}  // namespace

SweepResult run_sweep(const Scene& base, const std::string& key, double from, double to,
                      const std::function<Outcome(const Scene&)>& solve,
                      const SweepOptions& opt) {
  SweepResult r;
  r.key = key;
  const std::vector<double> xs = scan_values(base, key, from, to, opt.points, &r.stats);
  std::map<double, Outcome> cache;
  const auto outcome_at = [&](double x) -> const Outcome& {
    auto it = cache.find(x);
    if (it == cache.end()) it = cache.emplace(x, solve(with_value(base, key, x))).first;
    return it->second;
  };
  std::vector<double> ds(xs.size());
  const std::size_t every = std::max<std::size_t>(1, xs.size() / 10);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    ds[i] = outcome_at(xs[i]).contact.duration;
    ++r.stats.evaluations;
    if (opt.critical.progress && ((i + 1) % every == 0 || i + 1 == xs.size()))
      opt.critical.progress("sweep: " + std::to_string(i + 1) + "/" + std::to_string(xs.size()) +
                            " (" + key + " = " + gfmt(xs[i]) + ")");
  }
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
         ",x,segment,duration,ended,velocity_ratio,energy_ratio,normal_velocity,"
         "tangential_velocity,slide,reflection_angle_deg,deflection,error_estimate\n";
  int segment = 0;
  for (const SweepRow& row : r.rows) {
    const ContactSummary& c = row.outcome.contact;
    const double V = row.speed;
    const std::vector<double> cols = {row.value,         opt.x_scale * row.value,
                                      c.duration,        c.normal_velocity / V,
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
    out += g17(cols[2]);
    out += c.ended ? ",1" : ",0";
    for (std::size_t k = 3; k < cols.size(); ++k) {
      out += ',';
      out += g17(cols[k]);
    }
    out += '\n';
  }
  return out;
}

std::vector<fs::path> write_sweep(const fs::path& dir, bool force, const SweepResult& r,
                                  const SweepOptions& opt, const std::string& solver,
                                  std::vector<std::string>* messages) {
  check_output_dir(dir, force);
  check_printable("--x-label", opt.x_label);
  const std::string csv = sweep_csv(r, opt, solver);
  const std::string json =
      jumps_to_json(r.jumps, r.key, solver, opt.solver_choice).dump(2) + "\n";
  OutputDir out(dir);
  out.remove_previous();  // summary.json and jumps.json first
  std::vector<fs::path> written;
  out.write("sweep.csv", csv);
  written.push_back(dir / "sweep.csv");
  if (r.rows.size() >= 2) {
    const std::string title = "stringimpact sweep (" + solver + "): " + r.key + " from " +
                              gfmt(r.stats.first, 6) + " to " + gfmt(r.stats.last, 6);
    std::string msg;
    if (out.plot("sweep.png", sweep_script, {title, x_label(r, opt)}, msg) ==
        PlotStatus::written) {
      written.push_back(dir / "sweep.png");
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

}  // namespace stringimpact
