// core/report.hpp — what a run reports: the JSON record, the human summary, the CSV texts of
// its time series and snapshots, and whether the tolerance was met. (The output directory
// these are written to, and the plots, are the application's: app/output.hpp, app/plots.hpp.)
//
// The JSON field names are a public contract (docs/outputs.md, "The JSON record"):
//   {"solver", "solver_choice", "scene", "contact", "dimensionless", "accuracy", "diagnostics", "cost",
//    "contacts", "contacts_complete", "contacts_note" (only when not empty), "trace_level"}.
//   contact: {"ended", "end_reason", "duration", "normal_velocity", "tangential_velocity",
//             "slide", "restitution", "reflection_angle_deg", "deflection", "state_at_t_max"}
//   dimensionless: {"beta", "tau_star", "tau_at_t_max", "z_star", "impact_angle_deg"}
// A contact that had not ended by run.t_max (contact.ended false, end_reason "t_max") has no
// t*: contact.duration and dimensionless.tau_star are null, and the state at t_max is
// contact.state_at_t_max = {"time", "normal_velocity", "tangential_velocity", "slide",
// "restitution", "reflection_angle_deg", "deflection"} (the time reached, ≈ t_max) and
// dimensionless.tau_at_t_max = 2ρa·time/m; the other contact fields (and z_star) hold that
// state too, as before. When the contact ended, state_at_t_max and tau_at_t_max are null.
// "trace_level" (null unless the trace was recorded: `run --output`, Python trace=True) says
// which run the trace and snapshots are: {"resolution" (that run's, the solver's unit),
// "extrapolated" (false: a trace is one run), "description" (which run, in words),
// "difference_from_summary" (how far that run's end of the first contact is from the summary,
// relative as the levels compare them: about the level's own error; 0 where the summary is
// that run)}. With --tol (extrapolated) the trace is the best level, not extrapolated: at the
// default tolerance its end differs from the summary by ~1e-5.
// Non-finite numbers never appear: a NaN or an infinity in an Outcome is a solver bug,
// reported as SolverError rather than written.
#pragma once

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

// "the contact had not ended at t_max = 0.5 (run.t_max; tau = 2 rho a t/m = 0.5): no t* or
// tau* (null in the record), …" when the first contact had not ended by run.t_max
// (times as %.6g, tau = 2ρa t/m at the time reached); empty when it ended. `run` prints it on
// stderr after "stringimpact: warning: " (exit 0: a state, not an error); the Python module
// issues it as a StringImpactWarning.
std::string contact_warning(const Scene& scene, const Outcome& outcome);

// The --progress line after a solve: "moc: done: resolution 128, 4 levels, error estimate
// 5.8e-10 (tolerance 1e-08 met), 0.0031 s".
std::string done_line(const Outcome& outcome);

// ---- the record ---------------------------------------------------------------------------

// The scene with defaults filled in, sections and keys as in the TOML file. The
// impactor carries both velocity forms (the one given and the derived one) and
// "velocity_form": "speed_angle" | "components"; infinite ends are omitted.
nlohmann::json scene_to_json(const Scene& scene);

// The full record of one run. Throws SolverError if any number is non-finite.
// accuracy.requested_tol / tolerance_met are null unless settle_tolerance filled them;
// contact.duration and dimensionless.tau_star null when the contact had not ended (above).
nlohmann::json outcome_to_json(const Scene& scene, const Outcome& outcome);

// A short aligned table for people (the default output of `stringimpact run`). A contact
// that had not ended says so on "contact ended" (no …) and "tau*" ("- (contact had not ended
// at t_max; tau at t_max = …)"), and the end-state rows end in "(at t_max)". With a trace,
// a "trace" row names its level.
std::string outcome_summary(const Scene& scene, const Outcome& outcome);

// ---- the CSV files of a run ---------------------------------------------------------------

// timeseries.csv: the header t,u0,u0_dot,l,l_dot,contact_force,string_energy,point_energy, then
// one row per trace entry ("%.17g"). Throws SolverError on a non-finite value or columns of
// different lengths.
std::string timeseries_csv(const Trace& trace);
// snapshot_<k>.csv: "# t = T", the header x,u, one row per point. Throws SolverError on a
// non-finite value or x and u of different lengths.
std::string snapshot_csv(const Snapshot& snapshot);

// A small helper for the other writers (app/sweep, the Python module): "%.17g".
std::string format_g17(double x);

}  // namespace stringimpact
