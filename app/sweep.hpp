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
#include <vector>

#include "app/critical.hpp"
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
SweepResult run_sweep(const Scene& base, const std::string& key, double from, double to,
                      const std::function<Outcome(const Scene&)>& solve,
                      const SweepOptions& opt);

// sweep.csv: two `#` comment lines, then the header
//   KEY,x,segment,duration,ended,velocity_ratio,energy_ratio,normal_velocity,
//   tangential_velocity,slide,reflection_angle_deg,deflection,error_estimate
// velocity_ratio = u0'(t*)/V0 (seed 001's K), energy_ratio = contact.restitution (seed 000's
// K). A blank line between segments. Throws SolverError on a non-finite number.
std::string sweep_csv(const SweepResult& r, const SweepOptions& opt, const std::string& solver);

// Writes sweep.csv, sweep.png (gnuplot on PATH) and, last, jumps.json into `dir` (checked
// with check_output_dir first, and opt.x_label with check_printable; all content built before
// anything is created), each file atomically (core/report.hpp, OutputDir); our files of a
// previous run are removed first (jumps.json and summary.json before the others). Returns
// the files written. A note or warning about the plot is appended to `messages` as a whole
// line, or printed on stderr if it is null.
std::vector<std::filesystem::path> write_sweep(const std::filesystem::path& dir, bool force,
                                               const SweepResult& r, const SweepOptions& opt,
                                               const std::string& solver,
                                               std::vector<std::string>* messages = nullptr);

}  // namespace stringimpact
