// validation/conformance/conformance.hpp — the conformance cases every solver is held to, as a
// library: the gtest suite (validation/conformance/tests/conformance_test.cpp) and the `validate`
// verb call the same cases on the solvers they pass in.
//
// CASES (case_names(); each row of a case is a CaseResult):
//   h0-exact          h = 0, φ0 = 0°, 30°, 60° (V0 = 0.8a, t_max = 3μ): u0, u0', l, l' at t_max
//                     against validation::h0_state (l' from the implicit closed form, Newton).
//   central-infinite  central impact on the infinite Klein–Gordon string, β = 0.1, 1, 10:
//                     t*, u0'(t*) and K against validation::central_impact_end.
//   central-bounded   seed 001's canonical bounded central impact (canonical_bounded_scene),
//                     β = 0.5, 1, 5, first contact: τ3 and K = u0'/V against
//                     validation::bounded_central_end (the method of steps).
//   balance           the default scene: energy and wave-momentum drift ≤
//                     max(balance_factor × estimate, balance_floor).
//   order             the declared traits().order measured by halving: runs at --resolution
//                     n, 2n, 4n on central impact β = 1 (else h = 0 at 30°), errors against the
//                     exact reference; pass if both observed orders ≥ declared − order_margin.
//                     n is half the resolution the --tol solve of that scene settles on (so in
//                     the asymptotic range the extrapolation itself relied on). Exact solvers
//                     (no declared order) skip it.
//   supports-honest   β ∈ {0, 0.3, 3} × φ0 ∈ {0°, 40°, 75°} × {infinite, fixed ends ±1,
//                     fixed ends −1/1.5}, --tol 1e-3: a scene supports() accepts is solved
//                     with finite numbers, or refused for its work ("refused" in the message).
//   cross-check       β ∈ {0.1, 1, 10} × φ0 ∈ {0°, 45°} (infinite) and two bounded scenes (off-
//                     centre skew on a support with unequal ends; semi-infinite): the solver
//                     against every other solver of the run that supports the scene.
//   field-output      the default scene, central impact with support (β = 1, φ0 = 0°) and seed
//                     001's bounded central impact (β = 1), snapshot_times = [0.5, 2], the
//                     trace recorded, --tol 1e-2: a non-empty trace of finite numbers and
//                     exactly one snapshot per snapshot_times entry (x and u of one length,
//                     finite), or the scene refused before the work (supports() says no, or
//                     "refused" for its work), with the reason.
//   compliant-h0-exact     a compliant head ([contact] law = "hertz") in a central impact on the
//                     infinite h = 0 string: the linear spring (p = 1, K = 0.5: ζ = 0.25) against
//                     the damped oscillator in closed form (t*, u0'(t*), u0(t*)); ζ = 1 (K = 8)
//                     must not end; p = 1.5 (K = 10) and p = 2.5 with damping (K = 50, α = 0.3)
//                     against the ODE (validation::compliant_infinite_run, Odeint at 1e-13).
//   compliant-bounded-exact  the same on strings with ends, first contact, against the delay ODE
//                     with the ends' images (validation::compliant_history): seed 001's string
//                     (ends ±1, K = 50, p = 1.5) with the head at the middle (a free path:
//                     symmetry holds it at x0) and off-centre at 0.3, guided at x0
//                     (impactor.path = "prescribed"), and the piano-like case (C4-like
//                     string, K = 4.5e9, p = 2.5, SI units, guided).
//   compliant-rigid-limit  central impact with a support (β = 1), linear springs K = 1e2,
//                     316.25, 1e3: |t*_K − t*_rigid| (the exact rigid t*) must fall like 1/K (observed
//                     exponent within 1 ± 0.25), each from an answer whose estimate is below a
//                     tenth of it.
//   compliant-balance  the default scene with a Hertzian head (K = 100, p = 1.5), elastic and
//                     damped (α = 0.5): the drifts as in balance (the head's potential and the
//                     damping's loss counted), and energy_lost > 0 exactly when damped.
//   compliant-cross-check  compliant scenes with and without a support, skew and central,
//                     infinite and bounded (seed 001's string with the head at 0.3, free — it
//                     slides after the first reflection — and guided; and skew, 26.6°, with a
//                     support, β = 1): the solver against every other solver of the run that
//                     supports the scene (as cross-check).
//   moving-load-exact  moving loads on the infinite string (issue 28), solvers that declare
//                     traits().moving_load: the massless force at v/a = 0.2, 0.5, 0.9 with
//                     h t_max = 2, 20, 100 (its time unit is 1/h: u0, u0′ at t_max against the
//                     Duhamel integral,
//                     validation/exact/moving_load.hpp); the unweighted guided mass at the same
//                     v/a with β = 0.1, 1, 10 (t*, u0′, u0 against the central impact at βγ,
//                     γ = √(1 − v²/a²)); the weighted held mass at h = 0 (closed form).
//   moving-load-cross-check  the weighted mass set down on a support (held, and lifting off);
//                     the weighted held mass and the moving oscillator (bilateral linear spring,
//                     K = 10) at v/a = 0.2, 0.5, 0.9 with β = 0.1, 1, 10, and the oscillator
//                     without a support; the supersonic massless force (v/a = 1.5, 3): as
//                     cross-check.
//   moving-load-ends  the massless force on strings with fixed ends against the image sources
//                     (validation/exact/moving_load.hpp, moving_force_deflection_ends): ends ∓1
//                     from x0 = −0.6 at v/a = 0.2, 0.5, 0.9, h = 0 and 1, stopped at 0.9 of the
//                     time to the right end (u0, u0′ at t_max); the load that reaches the end
//                     (end_reason "left_span": t, u0′, u0 there); one end, the load moving
//                     towards it and away from it.
//   moving-load-ends-cross-check  the weighted mass on ends ∓1 (held at h = 0 and 1, lifting
//                     off at h = 1, and without the weight at h = 0) and the moving oscillator
//                     (K = 10, held): as cross-check (analytic's 5d among them at h = 0).
//
// THE ONE HONESTY RULE, in every row with a reference: error ≤ estimate. `error` is measured
// in the solver's own relative scales (core/numerics/levels.hpp, relative_error: t* relative to t*,
// velocities to V0, l to V0 t*, u0 to V0 μ); `estimate` is the solver's
// accuracy.error_estimate (for K = (u0'² + l'²)/V0², not a component of that vector, the bound it
// implies: (2(|u0'| + |l'|)/V0 + 2e) e; for a cross-check the sum of the two solvers'
// estimates). The exact references are good to reference_accuracy (validation/exact/analytic.hpp:
// ≈ 1e-12), which is added to the estimate: an error below that cannot be measured.
//
// VERDICTS: "pass", "fail", "known-failure" (a failing row the solver declares in
// traits().known_failures, with the reason: reported, not failed on), or "skip" (with the reason): the solver's supports() says no for
// the scene, it refuses the solve for its work, the case is in its traits().skips, or it has no
// declared order (the order case). A case whose every row is "skip" is skipped.
// Tolerance: --tol 1e-6 (quick: 1e-4) unless the case says otherwise.
//
// THE SOLVERS are an argument (ConformanceSolver below), not an include of the application's
// registry: the caller (conformance_tests, the `validate` verb) passes the registered solvers,
// and the suite holds each to the cases and compares it with the others it was given.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/solver.hpp"

namespace stringimpact::conformance {

// A solver as the suite sees it: its name and traits (order, skips, known failures), its
// supports() and its solve(). Any registry entry with these four members converts
// (solvers_from).
struct ConformanceSolver {
  std::string name;
  SolverTraits traits;
  std::function<Support(const Scene&)> supports;
  std::function<Outcome(const Scene&, const SolverOptions&)> solve;
};

// Any entry with members name, traits, supports and solve (the application's SolverEntry);
// and every entry of a range of them, in order.
template <class Entry>
ConformanceSolver as_solver(const Entry& e) {
  return {e.name, e.traits, e.supports, e.solve};
}
template <class Range>
std::vector<ConformanceSolver> solvers_from(const Range& entries) {
  std::vector<ConformanceSolver> out;
  for (const auto& e : entries) out.push_back(as_solver(e));
  return out;
}

struct CaseResult {
  std::string case_name, solver, quantity;
  double value = 0, reference = 0, error = 0, estimate = 0;
  std::string verdict;  // "pass", "fail", "known-failure", "skip"
  std::string detail;   // the scene, the reason for a skip or a failure
};

// The rule's constants (see the header).
inline constexpr double reference_accuracy = 1e-12;  // of validation/exact/analytic.hpp's references
inline constexpr double balance_factor = 100;        // drift ≤ max(factor × estimate, floor)
inline constexpr double balance_floor = 1e-6;
inline constexpr double order_margin = 0.3;          // observed ≥ declared − margin

std::vector<std::string> case_names();
// `solver` on case `name`; `solvers` are every solver of the run, the ones the cross-check
// compares `solver` with (`solver` itself among them or not: it is skipped by name).
// Throws std::invalid_argument for an unknown case name. Never throws for a solver's failure:
// that is a "fail" row. Solvers are deterministic: within one process each (solver name,
// scene, options) is solved once and the outcome reused (thread-safe); a solve that records
// a trace or snapshots is not kept.
std::vector<CaseResult> run_case(const ConformanceSolver& solver,
                                 std::span<const ConformanceSolver> solvers,
                                 const std::string& name, bool quick = false);
std::vector<CaseResult> run_all(const ConformanceSolver& solver,
                                std::span<const ConformanceSolver> solvers, bool quick = false);

// "fail" if any row fails, else "pass" if any passes, else "skip".
std::string case_verdict(const std::vector<CaseResult>& rows);
// The rows as a fixed-width table (case, solver, quantity, value, reference, error,
// estimate, verdict, detail), one line a row.
std::string format_table(const std::vector<CaseResult>& rows);

}  // namespace stringimpact::conformance
