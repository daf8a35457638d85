// core/report.hpp — what a run reports: the JSON record, the human summary, the
// files written with --output, and whether the tolerance was met.
//
// The JSON field names are a public contract (README.md, "JSON record"):
//   {"solver", "solver_choice", "scene", "contact", "dimensionless", "accuracy", "diagnostics", "cost",
//    "contacts", "contacts_complete"}.
// Non-finite numbers never appear: a NaN or an infinity in an Outcome is a solver bug,
// reported as SolverError rather than written.
//
// Output directories (OutputDir): every file is written to a temporary name in DIR
// (".NAME.tmp-PID", created with O_CREAT|O_EXCL|O_NOFOLLOW), fsync'd and renamed into
// place, so that no file under its final name is ever cut short; the file that marks a set
// complete (summary.json for run, jumps.json for sweep, validate.json for validate) is renamed last. --force first
// removes our files of a previous run (unlink: a link is removed, never followed), the
// marker first. gnuplot runs without a shell, in DIR, on a script of fixed text; every
// string it shows that came from the user (labels, titles) is a script argument (ARG2…),
// never script text.
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact {

// ---- strings from the user that reach a plot or a file name ------------------------------

// Throws SceneError(flag, …) if `s` contains a control character (a byte < 0x20 or 0x7f:
// newline, tab, escape, …), naming the first one and its position. Labels, titles and the
// --output path go through this before anything runs.
void check_printable(const std::string& flag, const std::string& s);

// ---- the tolerance ------------------------------------------------------------------------

// The largest error estimate that the tolerance is compared with: accuracy.error_estimate
// and every finite contacts[].error_estimate. NaN if accuracy.error_estimate is NaN.
double tolerance_estimate(const Outcome& outcome);

// Fills outcome.accuracy.requested_tol and .tolerance_met: with a tolerance (opt.tol or the
// default), requested_tol = tol and tolerance_met = tolerance_estimate(outcome) <= tol; with
// opt.resolution both are empty (JSON null: no tolerance was asked for). The CLI calls it
// after every solve.
void settle_tolerance(Outcome& outcome, const SolverOptions& opt);

// "the tolerance was not met: error estimate 4.8e-09 > --tol 1e-10 (solver moc)"; empty when
// the tolerance was met or none was asked for.
std::string tolerance_warning(const Outcome& outcome);

// The --progress line after a solve: "moc: done: resolution 128, 4 levels, error estimate
// 5.8e-10 (tolerance 1e-08 met), 0.0031 s".
std::string done_line(const Outcome& outcome);

// ---- the record ---------------------------------------------------------------------------

// The scene with defaults filled in, sections and keys as in the TOML file. The
// impactor carries both velocity forms (the one given and the derived one) and
// "velocity_form": "speed_angle" | "components"; infinite ends are omitted.
nlohmann::json scene_to_json(const Scene& scene);

// The full record of one run. Throws SolverError if any number is non-finite.
// accuracy.requested_tol / tolerance_met are null unless settle_tolerance filled them.
nlohmann::json outcome_to_json(const Scene& scene, const Outcome& outcome);

// A short aligned table for people (the default output of `stringimpact run`).
std::string outcome_summary(const Scene& scene, const Outcome& outcome);

// ---- output directories -------------------------------------------------------------------

// The names our writers produce (the final names; temporaries are ".NAME.tmp-PID"):
// summary.json, timeseries.csv, timeseries.png, snapshot_<k>.csv, sweep.csv, sweep.png,
// jumps.json, a sweep's timings.csv, sweep-manifest.json, sweep-points.jsonl (its journal);
// validate's validate.csv, validate-orders.csv, validate-errors.png, validate-orders.png,
// validate.json. Files with other names in DIR are never touched.
bool is_output_name(const std::string& name);
// One of ours or a temporary one of ours left behind (".NAME.tmp-DIGITS", ".plot.gp.tmp-…").
bool is_output_or_temporary_name(const std::string& name);

// Checks that `dir` can be used for --output: a printable path; it must not exist, or be an
// empty directory, or `force` must be set (and then none of our names in it may be a
// directory); and it must be creatable. Throws SceneError with key "--output". Call before
// the solver runs, so that nothing is written on error.
void check_output_dir(const std::filesystem::path& dir, bool force);

enum class PlotStatus { written, no_gnuplot, failed };

// An output directory, opened once (every file is made relative to that descriptor).
class OutputDir {
 public:
  // Creates `dir` (and its parents) if needed and opens it. Throws SceneError("--output").
  explicit OutputDir(const std::filesystem::path& dir);
  ~OutputDir();  // removes this process's temporaries (a write that failed)
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // Removes our files of a previous run (summary.json, then jumps.json and validate.json, then the others
  // and leftover temporaries), with unlink: a symbolic link is removed, never followed.
  // Returns the names removed.
  std::vector<std::string> remove_previous();

  // Writes `name` atomically: ".NAME.tmp-PID" (O_CREAT|O_EXCL|O_NOFOLLOW, 0644), written,
  // fsync'd, renamed onto `name` (replacing a link, never writing through it). Throws
  // SceneError("--output", …) naming the file on any failure, the temporary removed.
  void write(const std::string& name, const std::string& text);

  // Runs gnuplot (found on PATH; no shell) in this directory: `gnuplot -c SCRIPT OUT ARGS…`
  // with SCRIPT a temporary file holding `script` (fixed text: it must reference its data by
  // fixed relative names, its output as ARG1, and show ARG2… as strings), OUT a temporary
  // name renamed onto `png` when gnuplot succeeded and wrote a PNG. `message` gets one line
  // (without the "stringimpact: " prefix) when gnuplot is missing or failed.
  PlotStatus plot(const std::string& png, const std::string& script,
                  const std::vector<std::string>& args, std::string& message);

  void sync();  // fsync the directory (the renames)
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::set<std::string> temporaries_;  // ours, not yet renamed or removed
  std::string temporary_name(const std::string& name) const;
  int create_temporary(const std::string& tmp);  // fd; records it in temporaries_
  void drop_temporary(const std::string& tmp);
};

// Writes timeseries.csv, snapshot_<k>.csv, timeseries.png (gnuplot on PATH) and, last,
// summary.json into `dir`, creating it; with `force`, our files of a previous run are removed
// first. Runs check_output_dir first, and builds every file's content before creating
// anything. Returns the files written. Warnings and notes (gnuplot missing or failed) are
// appended to `messages` as whole lines ("stringimpact: warning: …"), or printed on stderr if
// it is null.
std::vector<std::filesystem::path> write_outputs(const std::filesystem::path& dir, bool force,
                                                 const Scene& scene, const Outcome& outcome,
                                                 std::vector<std::string>* messages = nullptr);

// Small helpers for the other writers (app/sweep): "%.17g"; is gnuplot on PATH (its path).
std::string format_g17(double x);
std::optional<std::filesystem::path> find_gnuplot();

}  // namespace stringimpact
