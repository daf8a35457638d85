// app/validate.cpp — `stringimpact validate` (see the header).
#include "app/validate.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/output.hpp"
#include "app/plots.hpp"
#include "core/scene.hpp"

namespace stringimpact {

namespace fs = std::filesystem;
using conformance::CaseResult;

namespace {

constexpr int exit_ok = 0, exit_input = 2, exit_failed = 3;

const char* const kVerdicts[] = {"pass", "fail", "known-failure", "skip"};

std::string g17(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

// The solvers in the order they were run, each once.
std::vector<std::string> solvers_of(const std::vector<CaseResult>& rows) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const CaseResult& r : rows)
    if (seen.insert(r.solver).second) out.push_back(r.solver);
  return out;
}

// The measured orders, one line a solver that has one: index (the x of the plot), solver,
// observed (the smaller of the two halvings), declared, margin.
std::string orders_csv(const std::vector<CaseResult>& rows, int& count) {
  std::string out = "index,solver,observed,declared,margin,verdict\n";
  count = 0;
  for (const CaseResult& r : rows)
    if (r.case_name == "order" && r.quantity == "order" && r.verdict != "skip" &&
        std::isfinite(r.value) && std::isfinite(r.reference)) {
      out += std::to_string(++count) + "," + csv_field(r.solver) + "," + g17(r.value) + "," +
             g17(r.reference) + "," + g17(r.estimate) + "," + r.verdict + "\n";
    }
  return out;
}

// The rows the error plot shows: a measured error against a claimed estimate, both > 0 and
// finite (the order verdict and supports-honest's solved/refused rows carry none).
int error_points(const std::vector<CaseResult>& rows) {
  int n = 0;
  for (const CaseResult& r : rows)
    if (r.verdict != "skip" && r.case_name != "supports-honest" && r.quantity != "order" &&
        std::isfinite(r.error) && std::isfinite(r.estimate) && r.estimate > 0)
      ++n;
  return n;
}

// After plot_head: fixed text. Data: validate.csv in the working directory (columns: case,
// solver, quantity, value, reference, error, estimate, verdict, detail); ARG1 the output, ARG2
// the solvers (space separated), ARG3 the title: strings, never code. One filled marker shape
// and colour a solver; a failure ringed in red, a known failure boxed in orange; the key
// outside the axes.
const char* const errors_body = R"GP(
set output ARG1
set datafile separator ','
set logscale xy
set format x '10^{%L}'
set format y '10^{%L}'
set grid
set key outside right top vertical
set title ARG3 noenhanced
set xlabel 'claimed error estimate, accuracy.error_estimate (relative, dimensionless)' noenhanced
set ylabel 'measured error (relative, dimensionless; below 10^{-17} drawn at 10^{-17})'
lo = 1e-17
fl(x) = x > lo ? x : lo
shown(i) = strcol(2) eq word(ARG2, i) && strcol(8) ne 'skip' && strcol(1) ne 'supports-honest' && strcol(3) ne 'order' && $7 > 0
filled(i) = word('7 5 9 11 13 15 3 2', (i - 1) % 8 + 1) + 0
plot for [i=1:words(ARG2)] 'validate.csv' skip 1 using (shown(i) ? fl($7) : NaN):(fl($6)) \
       with points lt i pt filled(i) ps 1.3 title word(ARG2, i), \
     'validate.csv' skip 1 using (strcol(8) eq 'fail' && $7 > 0 ? fl($7) : NaN):(fl($6)) \
       with points pt 6 ps 3 lw 2 lc rgb '#d62728' title 'fail (ringed)', \
     'validate.csv' skip 1 using (strcol(8) eq 'known-failure' && $7 > 0 ? fl($7) : NaN):(fl($6)) \
       with points pt 4 ps 3 lw 2 lc rgb '#E69F00' title 'known failure (boxed)', \
     x with lines dt 2 lw 2 lc rgb 'black' title 'error = estimate (above: fail)'
set output
)GP";

// After plot_head. Data: validate-orders.csv (index, solver, observed, declared, margin,
// verdict); ARG1 the output, ARG2 the title.
const char* const orders_body = R"GP(
set output ARG1
set datafile separator ','
set grid ytics
set key below horizontal
set title ARG2 noenhanced
set ylabel 'order p of convergence (error ∝ n^{-p}, n the resolution)'
stats 'validate-orders.csv' skip 1 using 1 nooutput
set xrange [0.5:STATS_max + 0.5]
set yrange [0:*]
set offsets 0, 0, graph 0.12, 0
plot 'validate-orders.csv' skip 1 using 1:4:xtic(2) with points pt 5 ps 2.5 lc rgb 'black' title 'declared', \
     '' skip 1 using 1:($4 - $5) with points pt 1 ps 2.5 lw 2 lc rgb '#777777' title 'declared − margin (the pass line)', \
     '' skip 1 using 1:3 with points pt 7 ps 2 lt 1 title 'observed (the smaller of two halvings)'
set output
)GP";

std::string counts_line(const std::vector<CaseResult>& rows) {
  std::map<std::string, int> n;
  for (const CaseResult& r : rows) ++n[r.verdict];
  std::string out;
  for (const char* v : kVerdicts) out += (out.empty() ? "" : ", ") + std::to_string(n[v]) + " " + v;
  return out;
}

}  // namespace

std::vector<CaseResult> run_validation(const std::vector<const SolverEntry*>& solvers, bool quick,
                                       const ValidateProgress& progress) {
  std::vector<CaseResult> out;
  const std::vector<std::string> cases = conformance::case_names();
  // The suite takes the solvers as an argument: each one run, and every registered solver
  // for the cross-check.
  const std::vector<conformance::ConformanceSolver> all =
      conformance::solvers_from(solver_registry());
  std::size_t step = 0;
  for (const SolverEntry* e : solvers) {
    const conformance::ConformanceSolver mine = conformance::as_solver(*e);
    for (const std::string& c : cases) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<CaseResult> rows = conformance::run_case(mine, all, c, quick);
      const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
      ++step;
      if (progress) {
        char head[160];
        std::snprintf(head, sizeof head, "validate: %2zu/%zu %-9s %-17s %-5s ", step,
                      solvers.size() * cases.size(), e->name.c_str(), c.c_str(),
                      conformance::case_verdict(rows).c_str());
        char tail[40];
        std::snprintf(tail, sizeof tail, " (%.2f s)", dt.count());
        progress(head + counts_line(rows) + tail);
      }
      out.insert(out.end(), rows.begin(), rows.end());
    }
  }
  return out;
}

nlohmann::json validation_to_json(const std::vector<CaseResult>& rows) {
  nlohmann::json list = nlohmann::json::array();
  for (const CaseResult& r : rows)
    list.push_back({{"case", r.case_name},
                    {"solver", r.solver},
                    {"quantity", r.quantity},
                    {"value", number_or_null(r.value)},
                    {"reference", number_or_null(r.reference)},
                    {"error", number_or_null(r.error)},
                    {"estimate", number_or_null(r.estimate)},
                    {"verdict", r.verdict},
                    {"detail", r.detail}});
  return list;
}

std::string validation_csv(const std::vector<CaseResult>& rows) {
  std::string out = "case,solver,quantity,value,reference,error,estimate,verdict,detail\n";
  for (const CaseResult& r : rows)
    out += csv_field(r.case_name) + "," + csv_field(r.solver) + "," + csv_field(r.quantity) + "," +
           g17(r.value) + "," + g17(r.reference) + "," + g17(r.error) + "," + g17(r.estimate) +
           "," + csv_field(r.verdict) + "," + csv_field(r.detail) + "\n";
  return out;
}

std::string validation_table(const std::vector<CaseResult>& rows) {
  std::string out = conformance::format_table(rows);
  out += "\nverdicts per solver:\n";
  for (const std::string& s : solvers_of(rows)) {
    std::vector<CaseResult> mine;
    for (const CaseResult& r : rows)
      if (r.solver == s) mine.push_back(r);
    char head[32];
    std::snprintf(head, sizeof head, "  %-9s ", s.c_str());
    out += head + counts_line(mine) + "\n";
  }
  return out;
}

std::vector<CaseResult> failing_rows(const std::vector<CaseResult>& rows) {
  std::vector<CaseResult> out;
  for (const CaseResult& r : rows)
    if (r.verdict == "fail") out.push_back(r);
  return out;
}

std::vector<fs::path> write_validation(const fs::path& dir, bool force,
                                       const std::vector<CaseResult>& rows,
                                       std::vector<std::string>& messages, PlotFormat format) {
  check_output_dir(dir, force);
  const std::string csv = validation_csv(rows);
  int orders = 0;
  const std::string ocsv = orders_csv(rows, orders);
  const std::string json = validation_to_json(rows).dump(2) + "\n";
  std::string names;
  for (const std::string& s : solvers_of(rows)) names += (names.empty() ? "" : " ") + s;

  OutputDir out(dir);
  out.remove_previous();  // validate.json (the marker) first
  std::vector<fs::path> written;
  out.write("validate.csv", csv);
  written.push_back(dir / "validate.csv");
  out.write("validate-orders.csv", ocsv);
  written.push_back(dir / "validate-orders.csv");
  const std::string errors_png = plot_file("validate-errors", format);
  const std::string orders_png = plot_file("validate-orders", format);
  const auto plot = [&](const std::string& png, const std::string& script,
                        const std::vector<std::string>& args) {
    std::string msg;
    if (out.plot(png, script, args, msg) == PlotStatus::written)
      written.push_back(dir / png);
    else
      messages.push_back("stringimpact: " + msg);
  };
  if (error_points(rows) > 0)
    plot(errors_png, plot_head(format, 1200, 800) + errors_body,
         {names, "stringimpact validate: measured error against claimed estimate (" +
                     std::to_string(error_points(rows)) + " rows)"});
  else
    messages.push_back("stringimpact: note: no row with a measured error and an estimate; " +
                       errors_png + " not written");
  if (orders > 0)
    plot(orders_png, plot_head(format, 900, 600) + orders_body,
         {"stringimpact validate: observed order (halving) against the declared one"});
  else
    messages.push_back("stringimpact: note: no measured order; " + orders_png + " not written");
  out.write("validate.json", json);  // last: its presence means the set is complete
  written.push_back(dir / "validate.json");
  out.sync();
  return written;
}

int validate_verb(const ValidateArgs& a) {
  const auto fail = [](int code, const std::string& msg) {
    std::cerr << "stringimpact: error: " << msg << "\n";
    return code;
  };
  // 1. Every check before anything runs.
  std::vector<const SolverEntry*> solvers;
  if (a.solvers.empty()) {
    for (const SolverEntry& e : solver_registry()) solvers.push_back(&e);
  } else {
    for (const std::string& n : a.solvers) {
      const SolverEntry* e = find_solver(n);
      if (!e) {
        std::string known;
        for (const SolverEntry& x : solver_registry()) known += (known.empty() ? "" : ", ") + x.name;
        return fail(exit_input, "validate: unknown solver '" + n + "'; available: " + known +
                                    (n == auto_solver_name ? " (auto chooses per scene; validate "
                                                             "runs named solvers)"
                                                           : ""));
      }
      bool dup = false;
      for (const SolverEntry* s : solvers) dup = dup || s == e;
      if (!dup) solvers.push_back(e);
    }
  }
  const std::optional<PlotFormat> plot_format = parse_plot_format(a.plot_format);
  if (!plot_format) return fail(exit_input, plot_format_error(a.plot_format));
  if (!a.output.empty()) {
    try {
      check_output_dir(a.output, a.force);
    } catch (const SceneError& e) {
      std::string m = e.what();
      const std::string prefix = "scene key '--output': ";
      if (m.rfind(prefix, 0) == 0) m = "option '--output': " + m.substr(prefix.size());
      return fail(exit_input, m);
    }
  }

  // 2. Run.
  const auto t0 = std::chrono::steady_clock::now();
  ValidateProgress progress;
  if (a.progress) progress = [](const std::string& l) { std::cerr << l << "\n" << std::flush; };
  const std::vector<CaseResult> rows = run_validation(solvers, a.quick, progress);
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;

  // 3. Report: stdout, the files, then the failures on stderr.
  if (a.json) {
    std::cout << validation_to_json(rows).dump(2) << "\n" << std::flush;
  } else {
    std::ostringstream os;
    os << "stringimpact validate" << (a.quick ? " --quick" : "") << ": " << rows.size()
       << " rows, " << counts_line(rows) << ", in " << std::fixed;
    os.precision(1);
    os << dt.count() << " s\n";
    std::cout << validation_table(rows) << os.str() << std::flush;
  }
  if (!a.output.empty()) {
    try {
      std::vector<std::string> messages;
      const auto written = write_validation(a.output, a.force, rows, messages, *plot_format);
      for (const std::string& m : messages) std::cerr << m << "\n";
      for (const fs::path& p : written) std::cerr << "wrote " << p.string() << "\n";
    } catch (const SceneError& e) {
      return fail(exit_input, e.what());
    }
  }
  const std::vector<CaseResult> failed = failing_rows(rows);
  if (failed.empty()) return exit_ok;
  for (const CaseResult& r : failed)
  {
    std::cerr << "stringimpact: validate: FAIL " << r.case_name << " " << r.solver << " "
              << r.quantity << ": ";
    if (r.error > r.estimate) std::cerr << "error " << r.error << " > estimate " << r.estimate << ": ";
    std::cerr << r.detail << "\n";
  }
  return fail(exit_failed, "validate: " + std::to_string(failed.size()) + " of " +
                               std::to_string(rows.size()) + " rows failed (listed above)");
}

}  // namespace stringimpact
