// core/tests/fixtures.hpp — what the record's tests (core/tests/report_test, scene_test) and the
// output directory's (app/tests/output_test) share: outcomes made by hand, and the strings a
// user could try on a plot or a label (printable, but full of gnuplot and shell syntax:
// check_printable passes them, gnuplot receives them as arguments, never as code).
#pragma once

#include "core/solver.hpp"

namespace stringimpact::test {

// A finished first contact with a two-node trace and the given error estimate.
inline Outcome outcome_with(double estimate) {
  Outcome o;
  o.solver = "fake";
  o.contact = {true, 4.0, 0.3, 0.5, 2.0, -0.5, 0.34, 59.0, ""};
  o.accuracy.error_estimate = estimate;
  o.accuracy.method = "richardson";
  o.cost.resolution = 128;
  o.cost.levels = 4;
  o.cost.wall_seconds = 0.0031;
  o.trace.push(0, 0, -1, 0, 0.5, 0, 0, 1);
  o.trace.push(1, -0.5, 0, 0.4, 0.45, 1, 0.6, 0.4);
  return o;
}

// An exact outcome with a trace and one snapshot.
inline Outcome fake_outcome() {
  Outcome o;
  o.solver = "fake";
  o.contact = {true, 4.0, 0.3, 0.5, 2.0, -0.5, 0.34, 59.0, ""};
  o.accuracy = {1e-7, "exact"};
  o.cost.resolution = 10;
  o.trace.push(0, 0, -1, 0, 0.5, 0, 0, 1);
  o.trace.push(1, -0.5, 0, 0.4, 0.45, 1, 0.6, 0.4);
  o.snapshots.push_back({1.0, {-1, 0, 1}, {0, -0.5, 0}});
  return o;
}

inline const char* const hostile_strings[] = {
    "x'",
    "x\"",
    "a'b\"c",
    "; system 'touch PWNED_unit'",
    "`touch PWNED_unit`",
    "$(touch PWNED_unit)",
    "system 'touch PWNED_unit'",
    "\\\"; print 1; \"",
    "@macro {x} # comment",
    "beta = m/(2 rho L) é β",
};

}  // namespace stringimpact::test
