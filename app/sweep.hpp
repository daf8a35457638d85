// app/sweep.hpp — `stringimpact sweep`: one scene key over a range, the contact summary at
// every point, written as sweep.csv (+ sweep.png with gnuplot) and, last, jumps.json.
//
// The jumps of the contact duration are located as `critical` does (app/critical.hpp) on the
// sweep's own points; the two ends of each final bracket are added as rows, and a blank line
// separates the branches, so that a plot with lines does not join them across a jump.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "app/critical.hpp"
#include "app/output.hpp"
#include "app/points.hpp"
#include "core/report.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact {

struct SweepOptions {
  int points = 201;          // equally spaced values of [from, to] (open ends as in critical)
  double x_scale = 1;        // the plotted abscissa x = x_scale · value
  std::string x_label;       // its name on the plot (printable: check_printable); default:
                             // the key (times the scale)
  CriticalOptions critical;  // xtol, noise, min_jump, progress for the jump location
  // How the solver was chosen ("auto", "user"; "" unsaid) and auto's reason: said in
  // sweep.csv's first line and as "solver_choice" in jumps.json.
  std::string solver_choice;
  std::string solver_choice_note;
  PlotFormat plot_format = PlotFormat::png;  // sweep.png, sweep.pdf or sweep.svg
};

struct SweepRow {
  double value = 0;
  int segment = 0;           // branch index: increments across each jump
  double speed = 0;          // V0 of the scene at this value
  Outcome outcome;
};

struct SweepResult {
  std::string key;
  std::vector<SweepRow> rows;  // ascending in value
  std::vector<Jump> jumps;
  ScanStats stats;
};

// `solve` gives the outcome for a scene (it should throw SolverError for a failure).
// run_sweep = scan_values, `solve` at each, finish_sweep.
SweepResult run_sweep(const Scene& base, const std::string& key, double from, double to,
                      const std::function<Outcome(const Scene&)>& solve,
                      const SweepOptions& opt);

// The jumps and the rows from the scan's outcomes (`scan[i]` at xs[i]; `stats` from
// scan_values): `solve` is called for the bisection points only.
SweepResult finish_sweep(const Scene& base, const std::string& key, const std::vector<double>& xs,
                         const ScanStats& stats, const std::vector<Outcome>& scan,
                         const std::function<Outcome(const Scene&)>& solve,
                         const SweepOptions& opt);

// sweep.csv: two `#` comment lines, then the header
//   KEY,x,segment,duration,ended,velocity_ratio,restitution,normal_velocity,
//   tangential_velocity,slide,reflection_angle_deg,deflection,error_estimate
// velocity_ratio = u0'(t*)/V0 (the velocity ratio u0'/V; seed 001 calls it K),
// restitution = the run record's contact.restitution, the energy restitution K =
// (l'² + u0'²)/V0² (seed 000's K; the column was "energy_ratio" before). The other contact
// columns are named as in the run record's "contact". `duration` is an empty cell where the
// contact had not ended by run.t_max (no t*; a scan stops with a failure there, so only a
// hand-made result has one). A blank line between segments. Throws SolverError on a
// non-finite number.
std::string sweep_csv(const SweepResult& r, const SweepOptions& opt, const std::string& solver);

// Writes sweep.csv, sweep.png (gnuplot on PATH) and, last, jumps.json into `dir` (checked
// with check_output_dir first, and opt.x_label with check_printable; all content built before
// anything is created), each file atomically (app/output.hpp, OutputDir); our files of a
// previous run are removed first (jumps.json and summary.json before the others). Returns
// the files written. A note or warning about the plot is appended to `messages` as a whole
// line, or printed on stderr if it is null.
// The same files into an OutputDir already prepared (nothing removed): sweep.csv, then
// `extra` (name, text) in order (timings.csv), sweep.png, and jumps.json last.
std::vector<std::filesystem::path> write_sweep_files(
    OutputDir& out, const SweepResult& r, const SweepOptions& opt, const std::string& solver,
    const std::vector<std::pair<std::string, std::string>>& extra,
    std::vector<std::string>* messages);

std::vector<std::filesystem::path> write_sweep(const std::filesystem::path& dir, bool force,
                                               const SweepResult& r, const SweepOptions& opt,
                                               const std::string& solver,
                                               std::vector<std::string>* messages = nullptr);

// ---- --grid: the product of several axes (app/points.hpp) ---------------------------------
//
// sweep.csv: one `#` line, then the header
//   KEY1,...,KEYk,ended,end_reason,duration,normal_velocity,tangential_velocity,slide,
//   restitution,reflection_angle_deg,deflection,error_estimate,tolerance_met
// (the contact fields as in the run record's "contact"; `duration` an empty cell where the
// contact had not ended, as in sweep_csv), one row per point in row-major order
// (the first key slowest). Deterministic: the solve times are in timings.csv
// (KEY1,...,KEYk,wall_seconds, the same rows in the same order). jumps.json: the jumps of the
// duration along the last key, on each line of the grid (the other keys fixed), located as
// critical does on the line's points (none when the last axis has fewer than 4 points); each
// is critical's JSON object with "at": {KEY: value} for the other keys.

struct GridJump {
  std::vector<double> at;  // the values of the other keys (all but the last)
  Jump jump;
};

struct GridSweep {
  Grid grid;
  std::vector<PointRecord> records;  // by point index
  std::vector<GridJump> jumps;       // by line, then value
  ScanStats stats;                   // evaluations (grid points + bisections), candidates …
};

// The jumps along the last key on each line, `jobs` lines at a time. `solve` solves a point
// (values for every key) from any thread; it is called for the bisection points only.
std::vector<GridJump> grid_jumps(const Grid& grid, const std::vector<PointRecord>& records,
                                 const std::function<PointRecord(const std::vector<double>&)>& solve,
                                 const CriticalOptions& opt, int jobs, ScanStats* stats);

// The grid's heading, the text of sweep.csv's first line after "# stringimpact sweep: ":
// "grid KEY1=A:B:N …; solver NAME", and with `choice` "auto" " (--solver auto: NOTE)" (the CLI
// and the Python module write the same line).
std::string grid_heading(const Grid& grid, const std::string& solver, const std::string& choice,
                         const std::string& note);

// `heading`: the text of the first line after "# stringimpact sweep: ". Throws SolverError
// on a non-finite number.
std::string grid_csv(const GridSweep& g, const std::string& heading);
std::string grid_timings_csv(const GridSweep& g);
nlohmann::ordered_json grid_jumps_json(const GridSweep& g, const std::string& solver,
                                       const std::string& solver_choice);
// sweep.csv, timings.csv, sweep.EXT (the duration and the energy restitution against the
// last key, one curve a line of the grid coloured by the first key's value; log x for a log:
// axis; `x_label` default the last key with its unit), jumps.json last, into a prepared
// OutputDir.
std::vector<std::filesystem::path> write_grid_files(OutputDir& out, const GridSweep& g,
                                                    const std::string& heading,
                                                    const std::string& solver,
                                                    const std::string& solver_choice,
                                                    const std::string& x_label,
                                                    std::vector<std::string>* messages,
                                                    PlotFormat format = PlotFormat::png);

}  // namespace stringimpact
