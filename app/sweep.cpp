// app/sweep.cpp — `stringimpact sweep` (see sweep.hpp).
#include "app/sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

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

bool plot_sweep(const fs::path& csv, const fs::path& png, const std::string& title,
                const std::string& xlabel) {
  if (!gnuplot_available()) return false;
  const std::string f = gnuplot_quote(fs::absolute(csv).string());
  // `skip 3`: the two comment lines and the header (skip counts raw lines); the blank
  // lines break the curves at the jumps.
  const std::string script =
      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
      "  set terminal pngcairo size 1200,1000 noenhanced\n"
      "} else {\n"
      "  set terminal png size 1200,1000 noenhanced\n"
      "}\n"
      "set output " + gnuplot_quote(fs::absolute(png).string()) + "\n"
      "set datafile separator ','\n"
      "set grid\n"
      "set key left top\n"
      "set autoscale xfix\n"
      "set xlabel " + gnuplot_quote(xlabel) + "\n"
      "set multiplot layout 2,1 title " + gnuplot_quote(title) + "\n"
      "set title 'duration of the first contact'\n"
      "set ylabel 't*'\n"
      "plot " + f + " skip 3 using 2:4 with lines lw 2 title 't*'\n"
      "set title 'at the end of the first contact'\n"
      "set ylabel 'ratio'\n"
      "set key right bottom\n"
      "plot " + f + " skip 3 using 2:6 with lines lw 2 title \"u0'(t*)/V0 (seed 001's K)\", " +
      f + " skip 3 using 2:7 with lines lw 2 title 'energy ratio (restitution)'\n"
      "unset multiplot\n"
      "set output\n";
  return run_gnuplot(script, png);
}

void write_file(const fs::path& p, const std::string& text) { write_text_file(p, text); }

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
                    g17(r.stats.last) + ", solver " + solver + "; x = " + g17(opt.x_scale) +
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
                                  const SweepOptions& opt, const std::string& solver) {
  check_output_dir(dir, force);
  const std::string csv = sweep_csv(r, opt, solver);
  const std::string json = jumps_to_json(r.jumps, r.key, solver).dump(2) + "\n";
  fs::create_directories(dir);
  std::vector<fs::path> written;
  write_file(dir / "sweep.csv", csv);
  written.push_back(dir / "sweep.csv");
  write_file(dir / "jumps.json", json);
  written.push_back(dir / "jumps.json");
  const std::string title = "stringimpact sweep (" + solver + "): " + r.key + " from " +
                            gfmt(r.stats.first, 6) + " to " + gfmt(r.stats.last, 6);
  if (r.rows.size() >= 2 && plot_sweep(dir / "sweep.csv", dir / "sweep.png", title,
                                        x_label(r, opt)))
    written.push_back(dir / "sweep.png");
  return written;
}

}  // namespace stringimpact
