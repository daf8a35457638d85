// validation/analytic.hpp — exact references, and the `analytic` solver.
//
// Reductions with exact solutions (physics.md, "Exact results"):
//  1. h = 0, infinite string (any angle): u0' = −v1 e^{−t/μ}, u0 = μ v1 (e^{−t/μ} − 1),
//     a² ln(l'/v2) − (l'² − v2²)/2 = −(v1²/2)(1 − e^{−2t/μ}); l(t) by Boost.Odeint
//     on the reduced equation l'' = −μ u0''² l'/(a² − l'²). Contact never ends.
//  2. Central impact (v2 = 0) on the infinite Klein–Gordon string: Laplace inversion of
//     W(s) = −1/(s² + √(s²+β²)) (τ = t/μ, w = u0/(μ v1)), with √(s²+β²) taken as
//     √(s+iβ)·√(s−iβ). The Bromwich contour is folded onto the two horizontal branch cuts
//     from ±iβ plus the residues of the trapped mode at ±iω*, ω*² = (√(1+4β²) − 1)/2,
//     so it is accurate for every βτ (a fixed Talbot contour is not; see physics.md).
//     The end of contact is the first zero of the force w''(τ).
//  3. Central impact at the middle of a bounded fixed–fixed string, no support (seed 001):
//     the delay equation solved exactly by the method of steps (polynomial × e^{−αs} per
//     reflection interval); τ3 is the first zero of the force between its jumps.
#pragma once

#include <string_view>
#include <vector>

#include "core/contact.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact::validation {

// ---- 1. h = 0 -------------------------------------------------------------------
// The exact state at time t for an h = 0 infinite-string scene (any v2).
PointState h0_state(const Scene& scene, double t);
// l'(t) from the implicit closed form (Newton), for the test of the Odeint path.
double h0_tangential_velocity(const Scene& scene, double t);
// The limit v* of l'(t) as t → ∞: ln(v*/v2) = (v*² − v1² − v2²)/(2a²).
double h0_terminal_tangential_velocity(const Scene& scene);
// l(t) and l'(t) at the sorted times `ts` (ts[0] may be 0) for an h = 0 scene, by
// Boost.Odeint (dense-output Dormand–Prince, tolerance 1e-14) on the reduced law
// l'' = −μ u0''² l'/(a² − l'²), u0'' = (v1/μ) e^{−t/μ}. l includes impactor.position.
// Shared by the `analytic` solver and the h = 0 path of the `integral` solver.
void h0_integrate(const Scene& scene, const std::vector<double>& ts, std::vector<double>& l,
                  std::vector<double>& w);

// ---- 2. central impact, Klein–Gordon, infinite ------------------------------------
// Dimensionless: τ = t/μ, β = hμ, w = u0/(μ v1).
struct CentralValue {
  double w = 0, w_dot = 0, force = 0;  // w(τ), w'(τ), w''(τ)
};
CentralValue central_impact(double beta, double tau);
// The two pieces central_impact switches between (exposed for tests): the contour
// (residues + hairpins; used for τ > 0.25/max(1, β)) and the Taylor series at τ = 0
// (from the large-s expansion of the transforms; used below that).
CentralValue central_impact_contour(double beta, double tau);
CentralValue central_impact_taylor(double beta, double tau);
// w''(τ) alone (a third of the work of central_impact; the same value as its .force).
double central_force(double beta, double tau);
// The contact end: τ* (first zero of w'') and w'(τ*), so K = w'(τ*)².
struct CentralEnd {
  double tau_star = 0, w_dot = 0;
};
CentralEnd central_impact_end(double beta);
// Fixed-Talbot inversion of the force transform, for cross-checking (accurate only
// where the contour encloses ±iβ, ±iω*; see physics.md).
double central_force_talbot(double beta, double tau, int nodes = 32);

// ---- 3. central impact, bounded fixed–fixed string, no support ---------------------
// String on [−L, L], point at 0 (physics.md, "Exact results" 3, seed 001). With
// c = √(T/ρ), τ = c t/L, α = 2ρL/m, β = 1/α, and g = df/dτ (u = f(t − x/c) − f(t + x/c − 2L/c)
// on 0 ≤ x ≤ L): g'(τ) + α g(τ) = g'(τ−2) − α g(τ−2), g = 0 for τ < 0, g jumps by −V at every
// τ = 2n; u0' = g(τ) − g(τ−2). Solved exactly by the method of steps: on [2n, 2n+2),
// g = V e^{−αs} P_n(s), s = τ − 2n, with P_0 = −1,
//   P_n' = P_{n−1}' − 2α P_{n−1},  P_n(0) = e^{−2α} P_{n−1}(2) − 1,
// kept as polynomial coefficients in s (degree n), so values are exact to rounding.
// All quantities are dimensionless and per unit V.
struct BoundedCentralValue {
  double w = 0;      // u0 c/(V L) = ∫_0^τ u0'/V dτ
  double w_dot = 0;  // u0'/V
  // The contact force normalised to 1 at τ = 0+: m u0''/(2ρcV) = −(g(τ) + g(τ−2))/V, so
  // d(u0'/V)/dτ = α·force. It jumps by +2 at every τ = 2n (n ≥ 1); the value returned at
  // τ = 2n exactly is the one after the jump (right-continuous).
  double force = 0;
};
BoundedCentralValue bounded_central(double beta, double tau);
// τ3: the first τ > 0 where the force falls to zero (between jumps; a zero reached exactly
// at τ = 2n + 2, the critical β_n, counts as the end), and K = u0'(τ3)/V.
struct BoundedCentralEnd {
  double tau3, K;
};
BoundedCentralEnd bounded_central_end(double beta);

// ---- the solver ---------------------------------------------------------------------
// Covers: infinite string with h = 0 (any angle), central impact on the infinite
// Klein–Gordon string, and central impact at the middle of a bounded fixed–fixed string
// without support (3.). Refuses the rest with the reason.
struct AnalyticSolver {
  static constexpr std::string_view name = "analytic";
  Support supports(const Scene& scene) const;
  Outcome solve(const Scene& scene, const SolverOptions& opt) const;
};

}  // namespace stringimpact::validation
