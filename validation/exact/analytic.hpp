// validation/exact/analytic.hpp — exact references, and the `analytic` discretisation.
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
//     reflection interval); τ3 is the first zero of the force between its jumps. After the
//     first separation the point and the string are followed through every later contact
//     (3b., bounded_central_history).
//  4. A compliant head ([contact] law = "hertz"; physics.md, "Compliant contact") in a central
//     impact (v2 = 0) on a string without support (h = 0), infinite or with fixed ends at any
//     position with the head held at x0 (impactor.path = "prescribed", or ends symmetric about
//     it: a free head slides, m l″ = −F ū_x, once a reflection reaches it from one side only,
//     which this reduction does not follow). The model, exactly: the compression δ(t) = w(t) − u0(t), w the string's
//     displacement under the point, u0 the head's; the force F = K δ₊^p (1 + α δ′)₊ ≥ 0; the
//     head m u0″ = F; u0(0) = 0, u0′(0) = −v1, w(0) = 0. The string carries the point force −F
//     at x0, so (d'Alembert, impedance 2ρa, with the image sources of the fixed ends)
//       w′(t) = −(1/2ρa) [F(t) + G(t)],   G(t) = Σ_images σ_i F(t − d_i),  F = 0 for t < 0,
//     the images at x0 + 2nL (σ = +1, n ≠ 0; two share each delay 2|n|L/a) and at
//     2 x_L − x0 + 2nL (σ = −1), L = x_R − x_L, d_i = |x0 − X_i|/a (one end: its single image
//     2 x_end − x0; none: G = 0).
//     δ′ = −(F + G)/(2ρa) − u0′ holds F on both sides of the law; solved in closed form,
//       F = K δ^p (1 − α (u0′ + G/(2ρa))) / (1 + α K δ^p/(2ρa))   (0 where δ ≤ 0 or that is < 0).
//     4a. infinite string, p = 1, α = 0: the damped oscillator m δ″ + (mK/2ρa) δ′ + K δ = 0,
//         δ(0) = 0, δ′(0) = v1; ω0² = K/m, ζ = √(Km)/(4ρa); the contact lasts π/ω_d,
//         ω_d = ω0 √(1 − ζ²), and never ends for ζ ≥ 1 (closed form; linear_spring_*).
//     4b. infinite string, any p ≥ 1, α ≥ 0: the ODE in (δ, u0′, u0) by Boost.Odeint
//         (controlled Runge–Kutta–Fehlberg 7(8), tolerance 1e-13 on variables scaled by the
//         compression, v1 and ½ m v1²). F ~ (t − ts)^p is not smooth at a contact's start nor
//         at its end for a non-integer p, where the stepper's error estimate understates its
//         error (measured 5e-11 in δ, 1e-9 in t*): the state is integrated in σ = √(t − ts)
//         just after a start and in ξ = √δ (t a component) into a compression end, which is
//         then ξ = 0 exactly; a damping end (1 + αδ′ = 0, F smooth there) by TOMS 748 on states
//         re-integrated from the last accepted step (compliant_infinite_run).
//     4c. fixed ends: the delay ODE by the method of steps (compliant_history): panels never
//         longer than the shortest delay and stopping at every breakpoint (t = 0, each contact
//         start and end, and those shifted by sums of up to 16 delays), integrated by the same
//         stepper node to node at 24 Chebyshev points; F (and δ, u0′, u0, the energies) kept
//         as a Chebyshev series per panel, halved until the series' tail is below
//         max(tolerance, 2e-14) of the force and compression scales, so that the delayed values
//         are as accurate as the integration (measured: 1e-14 against 4b before the first
//         reflection). Every contact up to t_max (the head flies at constant u0′ between them),
//         or until no further contact is possible (the head moving away beyond the largest |w|
//         the string's energy allows: w² ≤ 2 E_string/(T (1/d_L + 1/d_R))).
//  5. Moving loads (impactor.force, contact.hold, a massless load, a
//     guided path; physics.md, "Moving loads"), each held or run to t_max:
//     5a. a massless force P on l = x0 + v t, any h ≥ 0, below or above the wave speed:
//         Duhamel's integral (validation/exact/moving_load.hpp); path "moving-force-duhamel".
//         With fixed ends (below the wave speed) by the image sources of the ends
//         (moving_force_field_ends); the run stops where the load reaches an end, end_reason
//         "left_span". Also a rigid mass guided above the wave speed with v1 = 0: continuity with the string
//         at rest ahead pins it (u0 = u(l, t) = 0, so u0″ = 0 and F = P), so it is the moving
//         force with its kinetic energy ½ m v² idle (v1 > 0 is refused: it would have to vanish
//         at once, an impulse the attached contact has no law for);
//     5b. a rigid mass guided at |v| < a, any h ≥ 0, with the weight P and v1 ≥ 0, held or
//         lifting off where F = 0: the central impact (2.) at β γ, γ = √(1 − v²/a²), since under
//         the load the impulse response is J0(hγs)/(2ρa); the weight's response is the
//         integral of v1's; path "moving-mass-central-contour";
//     5c. the moving oscillator at h = 0: a held linear spring (p = 1, α = 0) between the mass
//         and the string, any |v| < a (w′ = −F/(2ρa) whatever v): a linear ODE by Odeint;
//         path "moving-oscillator-h0-odeint";
//     5d. a rigid mass guided at |v| < a on a string with fixed ends and no support (h = 0),
//         with P and v1 ≥ 0, held or lifting off: the image sources turn u(l(t), t) into the
//         force's integral at the retarded times of the images, and the mass's equation into a
//         retarded ODE solved by the method of steps on Chebyshev panels
//         (validation/exact/moving_mass_ends.hpp; path "moving-mass-ends-method-of-steps").
//         Refused where the mass reaches an end by t_max: the singular case (the reflections
//         bounce back shorter and stronger by (a + |v|)/(a − |v|); the deflection tends to a
//         nonzero limit, u0′ grows like log(t_e − t) and F like 1/(t_e − t); measured in
//         moving_mass_ends_test).
//     The record adds max_force, min_force, max_deflection (on the scan's nodes refined by a
//     parabola: not covered by the estimate) and steady_state_deflection. 5b and 5c's trace
//     gives the string's energy as E0 − P u0 − the head's energies, which leaves out the
//     guide's work at v ≠ 0 (not computed); 5a's is exact (the force's work). No snapshots of
//     5b and 5c (refused).
// ACCURACY AND LIMITS (the `analytic` solver's supports())
//   Exact to ~1e-12 (quadrature and root tolerances). Reduction 2 is checked for β in
//   [1e-14, 1e6] (τ*β → 1.8411837813 as β → 0; against `integral` up to 1e6): outside it
//   the scene is refused. Reduction 3 for seed 001's β = m/(2ρL) ≥ 1e-20.
//   Reduction 4: 4a to rounding; 4b and 4c to the integration tolerance (measured against 4a
//   and against runs at 1e-15: ≤ 3e-12 in t*, mostly ~1e-13); each run is repeated at a 1000
//   times looser tolerance (1e-10) and the difference is its error estimate (10-1000 times the
//   measured error, never below it in the tests). A stiff head costs steps: ~(K/2ρa) t* of them
//   (0.3 s for K = 1e5 in canonical units). A compliant head on a supported string (h > 0) or
//   in a skew impact is refused (no exact reduction). A compression that decays to the
//   integration's noise without ending (an overdamped head, 4b): with p = 1 and ζ ≥ 1 (any α:
//   the linearisation at rest is 4a's) the contact never ends and the state at t_max is
//   reported; otherwise its end is not resolved (SolverError).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/contact.hpp"
#include "core/scene.hpp"
#include "core/numerics/driver.hpp"
#include "core/solver.hpp"
#include "validation/exact/h0.hpp"

namespace stringimpact::validation {

// ---- 1. h = 0: validation/exact/h0.hpp (h0_state, h0_point, h0_integrate, …) -------------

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

// ---- 3b. every contact on the bounded string ------------------------------------------------
// The same string, followed past the first separation: the point flies freely, the string
// rings, and the string may catch the point again. Dimensionless as above (τ = c t/L,
// velocities per V, displacements per V L/c, energies per ρ L V²; the point's mass is 2β).
//
// Equations. On 0 ≤ x ≤ L every solution with u(L) = 0 is u = f(t − x/c) − f(t + x/c − 2L/c),
// and by symmetry u(−x) = u(x); g = df/dτ is the wave leaving the middle, g(τ − 2) the one
// arriving there (reflected, with its sign flipped, by the end). At the middle
//   ∂u(0, τ)/∂τ = g(τ) − g(τ − 2),   force m u0''/(2ρcV) = −(g(τ) + g(τ − 2)) = c u_x(0+)/V
// (m u0'' = T [u_x] = 2T u_x(0+)).
//  - In contact (u0 = u(0, τ), force ≥ 0): with v = u0'/V, v' = α·force and g = v + g(τ − 2),
//    so v' = −α(v + 2 g(τ − 2)) (the delay equation of above, written for v).
//  - In flight (force 0, so u_x(0±) = 0): g(τ) = −g(τ − 2) (the outgoing wave is the one that
//    came through from the other half), the point moves on a line, u0' = v constant, and the
//    string's middle moves by u_s' = g − g(τ − 2) = −2 g(τ − 2).
// Representation. Every jump or kink of g is at an event (contact start, separation) or at an
// earlier one plus 2k, so on each reflection interval [2n, 2n + 2), s = τ − 2n, g is piecewise
// g = e^{−αs} p(s) with polynomials p on sub-intervals whose ends are the previous interval's
// ends plus this interval's events (the first contact is the single piece P_n of above on each
// interval). On a sub-interval where g(τ − 2) = e^{−αs} q(s):
//  - contact: v = e^{−αs} d(s), d(s) = e^{α s0} v(s0) − 2α (Q(s) − Q(s0)), Q' = q; p = d + q;
//    force = e^{−αs} (d − 2p)(s) = −e^{−αs}(d + 2q)(s); u0 grows by ∫ e^{−αs} d.
//  - flight: p = −q; u_s grows by 2 ∫ e^{−αs} p; the gap u0 − u_s has
//    gap' = v − 2 e^{−αs} p(s), gap'' = −2 e^{−αs} (p' − α p)(s).
//  Integrals ∫_0^s e^{−ασ} σ^k dσ = s^{k+1} φ_k(αs), φ_k(z) = ∫_0^1 e^{−zt} t^k dt, by the
//  stable directions of φ_k = (k φ_{k−1} − e^{−z})/z (upward for k ≤ z; downward from the
//  positive series e^{−z} Σ_j z^j/((k+1)…(k+1+j)) above), so every value is exact to rounding.
// Events (the same force and gap definitions, on each sub-interval):
//  - separation: the first zero of the force polynomial d − 2p after the start (a zero exactly at
//    the sub-interval's end counts, as for τ3; a force ≤ 0 right after a jump of g(τ − 2) ends
//    the contact there). v and u0 are continuous; the flight starts with gap = gap' = 0.
//  - contact: the first τ where the gap falls from > 0 to ≤ 0. The roots of the polynomial
//    p' − αp split the sub-interval where gap' is monotone; their roots of gap' (bracketed,
//    TOMS 748 to full precision) split it where the gap is monotone, so each piece has at most
//    one root, bracketed the same way. A new contact starts with v continuous, g jumping by the
//    approach speed u_s' − u0' (= the force right after the start, > 0). gap' jumps only at
//    sub-interval starts; there a gap within rounding of 0 (exactly 0 right after a
//    separation, ~1e-16 after a flight too short to open it just below a critical β_n) with
//    gap' < 0 starts the contact at once (the true root is within gap/|gap'| of it).
//  - A contact whose force is ≤ 0 at the instant it starts (a graze at rounding level) is not
//    listed (BoundedHistory::grazes). Near-grazes of positive length are listed: at the lower
//    edge of a window below, the second contact shrinks continuously to a touch.
// Stops: at τ_max; or, with the point moving away (v > 0), once u0 exceeds the bound
// |u(0, τ)| ≤ √(E_string·L/T) = √(β (1 − v²)) (dimensionless; ½T∫u_x² ≥ ½T u(0)²(1/d_L + 1/d_R)
// with d_L = d_R = L, and E_string = E_total − the point's kinetic energy): no contact is then
// possible any more (escaped = true). Limits (SolverError, never a hang): 4096 reflection
// intervals, 100000 contacts, 200000 sub-intervals per interval, polynomial degree 1000, and a
// rounding bound (eps × Horner amplification of g) above 1e-6.
// What holds (checked by validation/exact/tests, BoundedContacts.*): for β in (0, 28] and τ ≤ 100 there are one
// or two contacts, and the run always stops by the bound (τ_stop < 17.4). Two in the windows
// β ∈ (0.98941, β_1), (3.05450, β_2), (5.90116, β_3), (9.55205, β_4), (14.01146, 16.25293),
// (19.28062, 21.91418), (25.36000, 28] with β_1 = 1.72833, β_2 = 4.15116, β_3 = 7.37137,
// β_4 = 11.40510 the critical ratios: the first contact ends before the reflection arriving at
// τ = 2n + 2, which catches the point soon after (just below β_n: at once, with approach 2,
// and the two contacts together end where the single one does just above β_n). Checks: energy
// β u0'² + 2∫_{τ−2}^{τ} g² = β to 1.4e-15; the string's middle against a direct image-source
// sum to 8.5e-14; re-contact times against the image sum to 8.2e-14; long double to 1.1e-14.
struct BoundedContactEvent {
  double start = 0, end = 0;  // τ; end = τ_max when !ended
  bool ended = false;
  double v_start = 0;   // u0'/V at the start (continuous; −1 for the first contact)
  double approach = 0;  // u_s' − u0' at the start (> 0): the relative speed of the impact
  double v_end = 0;     // u0'/V at the end (or at τ_max)
  double w_start = 0, w_end = 0;  // u0 c/(V L) there
};
struct BoundedPointState {
  double w = 0, w_dot = 0;  // the point: u0 c/(V L), u0'/V
  double force = 0;         // m u0''/(2ρcV) (0 in flight)
  double string_w = 0;      // u(0, τ) c/(V L) (= w in contact)
  bool contact = false;
};
class BoundedHistory {
 public:
  double beta = 0, tau_max = 0;
  std::vector<BoundedContactEvent> contacts;  // in order; contacts[0] is bounded_central_end
  bool escaped = false;   // stopped because no further contact is possible
  double tau_stop = 0;    // where the march stopped: τ_max, or where u0 passed the bound
  int grazes = 0;         // zero-length touches not listed
  double rounding_bound = 0;  // max over pieces of eps·(deg + 1)·e^{−αs} Σ|p_k| s^k
  std::size_t pieces() const;
  // The outgoing wave g(τ) per V (0 for τ < 0), and the point and string middle, for
  // 0 ≤ τ ≤ tau_stop: right-continuous at events and reflections; `left` gives the limit from
  // below. Beyond tau_stop: SolverError.
  double g(double tau, bool left = false) const;
  BoundedPointState at(double tau, bool left = false) const;
  // Every sub-interval end in (0, tau_stop), ascending (where g may jump or kink).
  std::vector<double> breakpoints() const;

  struct Piece {  // on [s0, s1) of one interval: g = e^{−αs} p(s); contact: u0'/V = e^{−αs} d(s)
    double s0 = 0, s1 = 0;
    bool contact = false;
    std::vector<double> p, d;
    double w0 = 0, us0 = 0, v0 = 0;  // at s0: point, string middle, flight velocity
    double tau0 = 0;                 // 2n + s0 as the event times were computed
  };
  std::vector<std::vector<Piece>> intervals;  // intervals[n] covers [2n, 2n + 2)
  double alpha = 0;
};
// max_intervals (at most 4096) lowers the interval limit, for tests of the limit.
BoundedHistory bounded_central_history(double beta, double tau_max,
                                       std::size_t max_intervals = 4096);
// Every contact in [0, τ_max] (dimensionless: start/end in τ, normal_velocity = u0'/V at the
// end, tangential_velocity = 0, restitution = (u0'/V)² at the end). contacts[0] has
// end = bounded_central_end(beta).tau3 and normal_velocity = .K, bit for bit.
std::vector<ContactRecord> bounded_central_contacts(double beta, double tau_max);
// The same computed in long double arithmetic (a rounding check for the tests).
std::vector<ContactRecord> bounded_central_contacts_long_double(double beta, double tau_max);

// ---- 4. a compliant head (central impact, h = 0) --------------------------------------------
// In the scene's own units (ρ, a, m, K, α as given; the solver calls these on the canonical
// scene). Every function below needs a compliant scene with h = 0 and v2 = 0
// (compliant_refusal() empty); SolverError otherwise.

// The point, the head and the energies at one time.
struct CompliantState {
  double t = 0;
  double u0 = 0, v = 0;        // the head: u0, u0′
  double delta = 0;            // the compression δ = w − u0 (w: the string under the point)
  double delta_dot = 0;        // δ′
  double force = 0;            // F ≥ 0
  double string_energy = 0;    // ∫ F (−w′) dt: the work done on the string (it keeps all of it)
  double energy_lost = 0;      // ∫ δ′ (F − K δ₊^p) dt (= ∫ K δ^p α δ′² dt while F > 0)
  bool contact = false;        // F > 0 (or the contact just started)
  double w() const { return u0 + delta; }
};
// K δ₊^(p+1)/(p+1): the head's potential energy.
double compliant_potential(const ContactParams& c, double delta);

// One contact: from its start (δ = 0 rising; t = 0 for the first) to F = 0 again.
struct CompliantContact {
  double start = 0, end = 0;  // end = the time the run stopped at if !ended
  bool ended = false;
  // Why it ended: "compression" (δ = 0) or "damping" (1 + αδ′ = 0 with δ > 0); "" if not.
  std::string end_cause;
  CompliantState at_start, at_end;
  double max_force = 0, t_max_force = 0;              // over [start, end]
  double max_compression = 0, t_max_compression = 0;
  double energy_lost = 0;     // ∫ K δ^p α δ′² dt over the contact
};

// 4a. Infinite string, p = 1, α = 0: the damped oscillator (closed form). The state at any
// t ≥ 0 of the first contact (t ≤ the end; beyond it the state at the end), and the contact
// up to run.t_max (not ended there, or ever for ζ ≥ 1: the state at t_max).
CompliantState linear_spring_state(const Scene& scene, double t);
CompliantContact linear_spring_contact(const Scene& scene);

// 4b. Infinite string, any p, α: the first (and only) contact by Boost.Odeint, up to
// run.t_max; `tol` the stepper's relative and absolute tolerance on the scaled state (δ per
// the compression scale, u0′ per v1, energies per ½ m v1²).
struct CompliantRun {
  CompliantContact contact;
  long long steps = 0;        // accepted Odeint steps (the root and maximum searches apart)
  // The state at any t ≥ 0: re-integrated from the accepted step before t (to the tolerance);
  // after the end, the head's free flight (the string under it stays: G = 0).
  std::function<CompliantState(double)> state;
};
CompliantRun compliant_infinite_run(const Scene& scene, double tol = 1e-13);

// 4c. Any string with h = 0 (infinite, one or two fixed ends): the image delays and the method
// of steps. The delays d_i (ascending, equal ones merged: sign = the sum of their σ) of the
// images within a t_last of the point.
struct StringImage {
  double delay = 0;
  double sign = 0;
};
std::vector<StringImage> compliant_images(const Scene& scene, double t_last);

class CompliantHistory {
 public:
  std::vector<CompliantContact> contacts;  // contacts[0] starts at 0
  bool escaped = false;   // stopped because no further contact is possible
  double t_stop = 0;      // where the march stopped: t_end, the escape, or the first end
  std::vector<StringImage> images;
  // Cost and accuracy: panels accepted and rejected (halved), accepted Odeint steps, the
  // largest Chebyshev tail of an accepted panel (|c_{N−2}| + |c_{N−1}| of F per the force
  // scale, and of δ per the compression scale), the breakpoints the march stopped at.
  std::size_t rejected = 0, breakpoints = 0;
  int grazes = 0;         // touches of zero length (not listed)
  long long steps = 0;
  double max_tail = 0;
  std::size_t panels() const { return panel_list.size(); }
  // The state at 0 ≤ t ≤ t_stop (Chebyshev interpolation on the panel holding t; beyond
  // t_stop after an escape the head's free flight and the string's last contact).
  CompliantState at(double t) const;
  double force(double t) const;    // F(t); 0 for t < 0 and after an escape
  double impulse(double t) const;  // ∫_0^t F = m (u0′(t) + v1)
  // The string's displacement u(x, t) = −(1/2ρa) Σ_{x0 and its images X} σ I(t − |x − X|/a).
  double displacement(double x, double t) const;

  // What the interpolation reads (one Chebyshev series per quantity and panel).
  struct Panel {
    double a = 0, b = 0;
    bool contact = false;
    std::vector<double> F, delta, v, u0, Es, El;  // Chebyshev coefficients on [a, b]
  };
  std::vector<Panel> panel_list;
  struct Model {
    double rho = 0, a = 0, m = 0, K = 0, p = 1, alpha = 0, v1 = 0, x0 = 0;
    bool left = false, right = false;
    double x_left = 0, x_right = 0;
  } model;
};
// The march from t = 0 to t_end (t_max: also a breakpoint, so the state there is a node), or
// until no further contact is possible; `first_contact_only` stops at the first end.
CompliantHistory compliant_history(const Scene& scene, double t_end, double tol = 1e-13,
                                   bool first_contact_only = false,
                                   std::vector<double> extra_breakpoints = {});

// Empty when the analytic solver covers this compliant scene, else why not.
std::string compliant_refusal(const Scene& scene);

// ---- the solver ---------------------------------------------------------------------
// Covers: infinite string with h = 0 (any angle), central impact on the infinite
// Klein–Gordon string, and central impact at the middle of a bounded fixed–fixed string
// without support (3.). Refuses the rest with the reason. A discretisation on core's driver
// (core/numerics/driver.hpp), through its exact branch: one run, error 1e-12, accuracy.method
// "exact" (1., 3.) or "laplace-contour" (2.). On the bounded string it also lists every
// contact in [0, t_max] (Outcome::contacts, from bounded_central_history, with
// contacts_complete = true; the trace still covers the first contact only); elsewhere only
// the first contact is simulated (contacts empty). Outcome::contact is always the first.
// The trace (200 intervals over the first contact, or up to t_max) and one snapshot per
// output.snapshot_times entry leave through the observer. A snapshot holds u(x, t) at
// output.snapshot_points points across the light cone |x − x0| ≤ a t (cut at the fixed
// ends), from
//   1.  u(x, t) = u0(s*), a (t − s*) = |x − l(s*)| (d'Alembert: the retarded time s*);
//   2.  u(x, t) = −μ v1 ∫_0^{min(τ − ξ, τ*)} w''(σ) J0(β √((τ − σ)² − ξ²)) dσ, ξ = |x − x0|/(aμ)
//       (the Green's function convolution of the force, eq. (4) of the first paper; the
//       force 0 after τ*: no later contact is followed);
//   3.  u = f(τ − ξ) − f(τ + ξ − 2), ξ = |x − x0|/L, f(τ) = Σ_k u(x0, τ − 2k) from the
//       method of steps (every contact; past the last one, g(τ) = −g(τ − 2)).
// A compliant head (4., [contact] law = "hertz"): covered in a central impact on a string
// without support, infinite, at the middle of a fixed–fixed string, or with one or two fixed
// ends anywhere when a guide holds the head at x0 (impactor.path = "prescribed"; a free head
// slides once a reflection reaches it from one side; compliant_refusal says why not otherwise). Paths "compliant-spring-closed-form" (4a, accuracy.method "exact", 1e-12),
// "compliant-infinite-odeint" (4b) and "compliant-images-method-of-steps" (4c): these run twice,
// at tolerance 1e-13 (the answer) and 1e-10 (the check), and report the larger of 1e-12, the
// difference of the two first contacts (t* per t*, u0′ per v1, u0 per v1 μ, the maxima per
// themselves, the loss per E0) and the history's Chebyshev tail as the error estimate
// (each later contact's: its difference between the two runs). ContactSummary's max_force,
// max_compression and energy_lost are the first contact's; diagnostics.energy_drift is the
// energy balance at its end; the trace has the `compression` column, and string_energy is
// E0 − ½ m u0′² − K δ^(p+1)/(p+1) − the energy lost. 4c lists every contact up to t_max
// (contacts_complete; none listed with SolverOptions::first_contact_only, which stops the
// march at the first end). The snapshots: 4a, 4b u(x, t) = w(t − |x − x0|/a); 4c the image
// sum CompliantHistory::displacement (marched on past t_max for a later snapshot).
class AnalyticContext {
 public:
  // compliant_*: 4a (spring), 4b (infinite), 4c (a string with fixed ends).
  enum class Reduction {
    bounded, h0, central, compliant_spring, compliant_infinite, compliant_bounded,
    moving_force, moving_mass, moving_oscillator, moving_mass_ends  // 5a, 5b, 5c, 5d
  };
  explicit AnalyticContext(const Scene& scene, bool first_contact_only = false);
  RunResult run(const RunRequest& req);
  WorkModel work_model() const;
  void finish(const LevelSummary*, Outcome& o) const;

  // What a compliant run leaves for finish(): the first contact's maxima and loss, the error
  // estimate measured (the difference from the run at the check tolerance), every contact.
  struct CompliantSummary {
    double max_force = 0, max_compression = 0, energy_lost = 0;
    double error = 0;
    std::vector<ContactRecord> contacts;  // fixed ends (4c) only
  };
  // What a moving-load run (5.) leaves for finish(): the force's and the deflection's extremes,
  // the steady state.
  struct MovingSummary {
    double max_force = 0, min_force = 0, max_deflection = 0;
    std::optional<double> steady;
  };

 private:
  const Scene& scene_;
  Reduction red_;
  bool first_contact_only_ = false;
  std::vector<ContactRecord> contacts_;  // the bounded string's, from the last run
  CompliantSummary compliant_;
  MovingSummary moving_;
  double moving_error_ = 0;        // 5c's measured estimate
  bool moving_left_span_ = false;  // 5a with ends: the load reached an end before t_max
};

struct AnalyticDiscretisation {
  static constexpr std::string_view name = "analytic";
  static SolverTraits traits();
  Support supports(const Scene& scene) const;
  int start_resolution(const Scene&) const { return 0; }
  WorkModel work_model(const Scene& scene) const;
  DriverSettings settings(const Scene& scene, const SolverOptions& opt) const;
  AnalyticContext prepare(const Scene& scene, const SolverOptions& opt, DriverSettings& s) const;
};

using AnalyticSolver = Driven<AnalyticDiscretisation>;

}  // namespace stringimpact::validation
