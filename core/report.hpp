// core/report.hpp — what a run reports: the JSON record, the human summary, the
// files written with --output.
//
// The JSON field names are a public contract (README.md, "JSON output"):
//   {"solver", "scene", "contact", "dimensionless", "accuracy", "diagnostics", "cost"}.
// Non-finite numbers never appear: a NaN or an infinity in an Outcome is a solver bug,
// reported as SolverError rather than written.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact {

// The scene with defaults filled in, sections and keys as in the TOML file. The
// impactor carries both velocity forms (the one given and the derived one) and
// "velocity_form": "speed_angle" | "components"; infinite ends are omitted.
nlohmann::json scene_to_json(const Scene& scene);

// The full record of one run. Throws SolverError if any number is non-finite.
nlohmann::json outcome_to_json(const Scene& scene, const Outcome& outcome);

// A short aligned table for people (the default output of `stringimpact run`).
std::string outcome_summary(const Scene& scene, const Outcome& outcome);

// Checks that `dir` can be used for --output: it must not exist, or be an empty
// directory, or `force` must be set; and it must be creatable. Throws SceneError with
// key "--output". Call before the solver runs, so that nothing is written on error.
void check_output_dir(const std::filesystem::path& dir, bool force);

// Writes timeseries.csv, summary.json, snapshot_<k>.csv and (if gnuplot is on PATH)
// timeseries.png into `dir`, creating it. Runs check_output_dir first, and builds
// every file's content before creating anything. Returns the files written.
std::vector<std::filesystem::path> write_outputs(const std::filesystem::path& dir, bool force,
                                                 const Scene& scene, const Outcome& outcome);

// Small helpers for the other writers (app/sweep): "%.17g"; write a whole file (throws
// std::runtime_error naming it); gnuplot on PATH; a double-quoted gnuplot string; run a
// gnuplot script, true if it succeeded and `png` exists (SIGPIPE ignored meanwhile).
std::string format_g17(double x);
void write_text_file(const std::filesystem::path& p, const std::string& text);
bool gnuplot_available();
std::string gnuplot_quote(const std::string& s);
bool run_gnuplot(const std::string& script, const std::filesystem::path& png);

}  // namespace stringimpact
