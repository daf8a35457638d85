// app/validate.hpp — `stringimpact validate`: every registered solver (or those
// named) on every conformance case it supports (validation/conformance/conformance.hpp: the exact
// solutions, the balance laws, the declared orders by halving, the agreement between solvers),
// as one table.
//
//   stringimpact validate [--solver NAME]... [--json] [--quick] [--output DIR [--force]]
//                         [--plot-format png|pdf|svg] [--progress]
//
// A row: case, solver, quantity, value, reference, error (measured, in the solver's relative
// scales), estimate (claimed), verdict (pass, fail, known-failure, skip), detail. The cases and
// the one rule (error <= estimate; observed order >= declared - margin) are the conformance
// library's, not a copy of them.
//
// Outputs: stdout the table (or, --json, one JSON list of rows); --output DIR writes
// validate.csv (the rows), validate-errors.png (measured error against claimed estimate, per
// solver, log-log, with the line error = estimate), validate-orders.png (observed against
// declared order, per solver; both .pdf or .svg with --plot-format) and, last, validate.json
// (the --json list): its presence means the
// set is complete. DIR as for `run --output` (core/report.hpp): empty or absent unless --force,
// files written atomically.
//
// Exit codes: 0 every row passed, is a known failure or a skip; 3 some row failed (a measured
// error above its estimate, two solvers apart by more than their estimates, an observed order
// below the declared one; each failing row is named on stderr, after the table is printed and
// the files written); 2 bad input (an unknown --solver, named: nothing is run; the output
// directory); 1 an internal error.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/output.hpp"
#include "app/registry.hpp"
#include "validation/conformance/conformance.hpp"

namespace stringimpact {

struct ValidateArgs {
  std::vector<std::string> solvers;  // empty: every registered solver
  bool json = false, quick = false, force = false, progress = false;
  std::string output;
  std::string plot_format = "png";  // --plot-format png|pdf|svg
};

// The verb: checks, runs, prints, writes; returns the exit code.
int validate_verb(const ValidateArgs& args);

// ---- the pieces, for the tests and other programs ------------------------------------------

using ValidateProgress = std::function<void(const std::string&)>;
// Every case of conformance::case_names() for each solver in turn, handed to the suite with every
// registered solver (the cross-check compares it with them). `progress` (may be empty)
// gets one line a (solver, case): its verdict counts and its wall time.
std::vector<conformance::CaseResult> run_validation(const std::vector<const SolverEntry*>& solvers,
                                                    bool quick,
                                                    const ValidateProgress& progress = {});

// One JSON list of {"case", "solver", "quantity", "value", "reference", "error", "estimate",
// "verdict", "detail"}; a non-finite number (an estimate of +inf: "not estimated") is null.
nlohmann::json validation_to_json(const std::vector<conformance::CaseResult>& rows);
// The same rows as CSV, with that header line; numbers %.17g (inf, nan as printed), a field
// with a comma, a quote or a line break quoted (RFC 4180). detail is the last column.
std::string validation_csv(const std::vector<conformance::CaseResult>& rows);
// format_table's table, then per solver the count of each verdict.
std::string validation_table(const std::vector<conformance::CaseResult>& rows);
// The rows whose verdict is "fail".
std::vector<conformance::CaseResult> failing_rows(const std::vector<conformance::CaseResult>& rows);

// Writes validate.csv, the two plots (gnuplot on PATH; a note in `messages` when it is missing
// or fails, or when a plot has no points) and validate.json last. Returns the files written.
std::vector<std::filesystem::path> write_validation(const std::filesystem::path& dir, bool force,
                                                    const std::vector<conformance::CaseResult>& rows,
                                                    std::vector<std::string>& messages,
                                                    PlotFormat format = PlotFormat::png);

}  // namespace stringimpact
