// characteristics/grid.hpp — one run of the fitted characteristic grid (grid.cpp: the class
// MocGrid), as MocSolver (moc.cpp) drives it: the run's plan and the limits of a run and of
// a solve. The scheme is described in moc.hpp. Not part of the solver's interface.
#pragma once

#include <vector>

#include "characteristics/moc.hpp"
#include "core/scene.hpp"

namespace stringimpact::characteristics {

inline constexpr long long kMaxSteps = 2000000;  // time steps of one run
inline constexpr double kMaxCells = 1e10;         // grid-cell updates of a solve
// A solve's budget of grid-cell updates: kMaxCells, or 4× that without a support, where a
// line advances by a shift instead of the diamond recurrence (grid.cpp, start_line) and a cell
// costs about a quarter (measured: docs/notes/moc.md, "The grid's limits"): about the same
// time either way.
inline double cell_limit(const Scene& scene) {
  return scene.string.support_stiffness == 0 ? 4 * kMaxCells : kMaxCells;
}
// A guided load reaching a fixed end: the run stops at the last node that leaves at least this
// many cells between the load and the end (MocGrid::near_reached_end), t_e − t ≈ kReachCells
// (a − |v|)/(2|v|) Δt before it, and extrapolates the state to t_e (cut_at_end); moc.cpp's
// first level keeps that stretch within kReachSpan time units.
inline constexpr double kReachCells = 6;
inline constexpr double kReachSpan = 0.04;

// What one run does besides the first contact: the trace, snapshots, the later contacts.
struct RunPlan {
  bool record_trace = false;
  bool first_contact_only = false;
  // Per front reaching the point during the first contact (in order): −1 decide from this
  // run's force, 0 the contact goes on, 1 it ends as the front arrives (set by
  // ToleranceSolve::redecide, moc.cpp).
  std::vector<int> decide;
  std::vector<double> snapshot_times;
  int snapshot_points = 201;
  double max_cells = kMaxCells;  // the run's budget of grid-cell updates
};

// One run on the fitted grid on the regular nodes of `steps` (moc_run builds the plan from
// its arguments). Throws SolverError if it cannot.
MocRun grid_run(const Scene& scene, const StepMap& steps, const RunPlan& plan);

// The massless moving force above the wave speed on the infinite string (supersonic.cpp;
// moc.hpp, MOVING LOADS): the scenes grid_run hands to supersonic_run, and that run.
bool supersonic_load(const Scene& scene);
MocRun supersonic_run(const Scene& scene, const StepMap& steps, const RunPlan& plan);

}  // namespace stringimpact::characteristics
