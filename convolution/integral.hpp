// convolution/integral.hpp — the convolution-integral solver: seed 000, eqs. (4) and (8).
//
// EQUATIONS
//   The string's deflection is the retarded convolution of the point's force history,
//     u(x,t) = −μ ∫₀ᵗ u0''(s) J0(h √((t−s)² − (x−l(s))²/a²)) θ(a(t−s) − |x−l(s)|) ds,
//   μ = m/(2ρa), h = √(k/ρ)                                                     (eq. 4)
//   and continuity u(l(t),t) = u0(t) with the tangential jump condition gives system (8).
//   Solved here in the nonsingular second-kind form of physics.md ("Integral form"),
//   y = √((t−s)² − (l(t)−l(s))²/a²), G(y) = J1(hy)/y (→ h/2 as y → 0):
//     u0''(t) = −u0'(t)/μ + h ∫₀ᵗ u0''(s) G(y) [(t−s) − (l(t)−l(s)) l'(t)/a²] ds
//     l''(t)  = −μ u0'' [ u0'' l'/(a² − l'²) − (h/a²) ∫₀ᵗ u0''(s) G(y) (l(t)−l(s)) ds ]
//   with u0' = −v1 + ∫ u0'', u0 = ∫ u0', l fully coupled (the kernel depends on l).
//   Contact ends at the first zero of the contact force m u0''.
//
// UNKNOWNS
//   Nodal values on t_n = nΔt: f_n = u0''(t_n), u0'_n, u0_n, l_n, l'_n, l''_n. Memory is
//   one-dimensional (the point's history); the field is never stored.
//
// SCHEME
//   Trapezoidal rule for both integrals (the kernel vanishes at s = t, so f_n enters only
//   through u0'_n) and for the ODEs u0' = ∫f, l'' → l', l. Each step is implicit in
//   (f_n, l_n, l'_n): for a trial l_n the two kernel sums over the history are formed
//   (O(n) Bessel evaluations), (f_n, l'_n) follow from a scalar fixed point (where it does
//   not contract, a grazing point with l'' ∝ 1/(a² − l'²): the bracketed root of the step's
//   equation inside |l'| < a, which always has one there), and l_n is updated by the
//   trapezoid until it no longer changes (rounding level; 2–3 rounds).
//   Paths, chosen from the scene (reported in Outcome::cost.path):
//     "fast-convolution"  v2 = 0 ⇒ l ≡ 0 and the kernel is J1(h(t−s)), a convolution;
//                         the history sum is done online by divide and conquer with FFTW
//                         products (Hairer–Lubich–Schlichte), O(N log² N).
//     "direct-quadrature" v2 ≠ 0, h > 0: O(N²) kernel evaluations.
//     "compliant-quadrature"  [contact] law = "hertz" (any h ≥ 0, any angle): below.
//     "moving-load-convolution", "moving-force-quadrature", "moving-mass-panels"  moving
//                         loads (MOVING LOADS).
//     "h0-ode"            h = 0: the kernel vanishes, u0' = −v1 e^{−t/μ} exactly and
//                         l'' = −μ u0''² l'/(a² − l'²) is integrated by Boost.Odeint
//                         (validation::h0_integrate, shared with `analytic`). No end.
//   Contact end: the nodal force is interpolated by a degree-7 polynomial and its zero
//   found by regula falsi (not rounded to the grid); the state there is interpolated
//   likewise (error O(Δt⁸)). Bessel functions: glibc j0/j1 (bench_integral compares
//   them with Boost.Math in accuracy and speed).
//
// COMPLIANT HEAD ([contact] law = "hertz"; physics.md, "Compliant contact")
//   The head no longer rides the string: δ = W − u0 with W(t) = u(l(t), t) the string under
//   it, F = K δ₊^p (1 + α δ′)₊, m u0'' = F, and the string carries the point force F, so eq. (4)
//   holds with f = F/m in place of u0'' and (differentiating it along the path)
//     W′(t) = −μ f(t) + μ h ∫₀ᵗ f(s) G(y) [(t−s) − (l(t)−l(s)) l′(t)/a²] ds,
//     l''(t) = −f ū_x = −μ f [ f l′/(a² − l′²) − (h/a²) ∫₀ᵗ f(s) G(y) (l(t)−l(s)) ds ]
//   (the mean slope ū_x of the field of any force history; the rigid l'' is this with f = u0'').
//   Unknowns f_n, u0′_n, u0_n, W_n, W′_n, l_n, l′_n; W, u0′, u0 by the trapezoid in t, the history
//   sums as on the direct path. Each step solves the force law for f_n (δ_n and δ′_n are affine
//   in f_n: a monotone scalar equation, bracketed Newton) inside the fixed points in l′_n and
//   l_n. The contact starts with δ = 0, δ′ = v1 and ends at the first zero of F (δ = 0, or
//   1 + αδ′ = 0): found on the degree-7 extrapolant of the nodes before it (F is smooth up to
//   the end from the left, not across it), the state there likewise. Energy: the string's
//   (from the field), ½m|v|², K δ^(p+1)/(p+1) and the damping's loss ∫ K δ^p α δ′² dt. Order 2;
//   F ~ (v1 t)^p at the start is not smooth for a non-integer p, so the error expansion has
//   the exponents k p + 1 + j (k ≥ 1, j ≥ 0) beside the even ones (Navot's expansion of the
//   trapezoid on t^p), and Richardson uses them all (core/contact.hpp, compliant_error_exponents). At the end
//   F ~ (t* − t)^p as well, and on a uniform grid that error depends irregularly on where t*
//   falls between nodes: for a non-integer p the --tol levels fit their steps to t* (a node on
//   the end of a probe, then on the answer's, refitted until it lands within 1e-3 of a step).
//
// MOVING LOADS (Scene::moving_load: impactor.force P, contact.hold, impactor.mass = 0, a
// prescribed path; physics.md, "Moving loads")
//   On the infinite string below the wave speed, on the path l = x0 + v t (prescribed, or free
//   with v = 0: fixed by symmetry), l(t) − l(s) = v (t − s), so the string under the load is a
//   convolution of its force F: W(t) = u(l(t), t) = −(1/(2ρa)) ∫₀ᵗ J0(hγ(t − s)) F(s) ds,
//   γ = √(1 − v²/a²) (eq. 4 at x = l(t)).
//     "moving-load-convolution"  a rigid mass, m u0'' = F − P, u0 = W: with f = u0'' (F = m f + P)
//         f(t) = −u0'(t)/μ + hγ ∫₀ᵗ J1(hγ(t − s)) f(s) ds − (P/m) J0(hγ t),  f(0) = v1/μ − P/m,
//       the central impact's equation with h → hγ and the weight's forcing, on the fast
//       convolution's machinery (the same trapezoid, the FFT history sums; h = 0 too, where the
//       kernel vanishes: u0' = −Pμ/m + (−v1 + Pμ/m) e^{−t/μ}). hold = false: the contact ends
//       at the first zero of F (regula falsi on its degree-7 interpolant, as above), "force_zero";
//       hold = true: it runs to t_max ("t_max", F may go negative). With P = 0 and no hold it is
//       exactly the central impact with βγ (tests: the Laplace oracle at βγ).
//     "moving-force-quadrature"  a massless force (m = 0; time unit 1/h, or the scene's own at
//       k = 0): the string carries F = P, u0 := W = −(P/(2ρa)) ∫₀ᵗ J0(hγ s) ds by the trapezoid
//       (W' = −(P/(2ρa)) J0(hγ t) exact at the nodes), the state at t_max interpolated (degree 7).
//       Never ends on the infinite string.
//     the massless force on a string with fixed ends (u = 0 at x_L and/or x_R; issue 28), also
//       "moving-force-quadrature": the image sources. The images of the path x0 + v s are
//       x0 + 2nL + v s (σ = +1) and 2x_L − x0 + 2nL − v s (σ = −1), L = x_R − x_L, every integer
//       n (one end: the load and its mirror across it, σ = −1); those whose front reaches the
//       load by the end are summed: W(t) = −(P/(2ρa)) Σ σ ∫₀^{sc} J0(h √q) ds, q = (t − s)² −
//       (l(t) − ξ(s))²/a². A subsonic image's past inside the load's backward cone is [0, sc],
//       sc(t) = min(t, (at − D)/(a − V), (at + D)/(a + V)) in closed form (D = l(t) − X, the
//       image X + V s), so the jump of the kernel where the image's front arrives is an end of
//       the interval, never inside it: the integrand is entire in q on [0, sc], and the
//       trapezoid with M = ⌈t_stop/unit⌉·(unit/Δt) panels (doubling exactly with the levels, at
//       most Δt wide) has the even-power expansion; W' = −(P/(2ρa)) Σ σ (sc' + ∫ ∂_t J0) by the
//       same rule (sc' the binding cone line's rate, from the left). The end state is computed
//       at t_stop itself, no interpolation: t_max, or where the load reaches an end (ended,
//       end_reason "left_span", as analytic; W = 0 there to rounding: the mirror's interval
//       and integrand equal the load's). That end is not singular for a force: measured over
//       ends ∓1 and one end, h = 0 and 1, v/a = 0.2, 0.5, 0.9 (48 solves at --tol 1e-6, the
//       test MasslessForceMatchesTheImageSources): |W − analytic| ≤ 4.4e-16 (relative to the
//       time unit), estimates 0 (h = 0: the rule is exact) to 1e-13, ≤ 0.011 s each; W' to
//       1e-7 of a difference of analytic's W, and the raw order 2.000 in W and W'. Many
//       reflections: ends ∓0.2, v = 0.01, h = 1, t_max = 19 (~50 images): 1.1 s at --tol 1e-6,
//       1.8e-15 from analytic (its 8.8 s); ends ∓1, x0 = −0.999, v = 0.05, t_max = 39: h = 1
//       2.3 s, h = 0 0.11 s (1.8e-15 from analytic, estimate 4e-14). W has a kink where each image's front arrives: the largest deflection
//       (not covered by the estimate) takes the nodes' and the arrival times' values and a
//       golden section between the kinks. The history (trace, the scan) is every k-th node,
//       16 a time unit once Δt is finer (k = ⌊unit/(16Δt)⌋), with panels ≤ Δt, its W' the
//       nodes' difference (a trace column). Work ~ nodes × panels × images, ×4 a level:
//       counted before each run (check_work), and a --tol solve whose second level is over
//       the levels' limit is refused before it starts (k = 100, ends ∓0.2, v = 0.01, t_max =
//       19: predicted 5e8 > 4e8, refused in 0.01 s). Snapshots: each image's field by
//       adaptive Gauss–Kronrod, u = 0 outside the span (u only: reconstruct_field's u_x, u_t
//       are NaN with ends). A head on a string with ends is refused; a rigid mass is
//       answered below.
//     "moving-mass-panels"  a rigid mass guided below the wave speed on a string with one or two
//       fixed ends, any h ≥ 0, weight P, v1 ≥ 0, held or lifting off (convolution/mass_ends.hpp;
//       issue 28). With Z = 2ρa, μ = m/Z, G = ∫_0^t F, the images i ≠ 0 (σ_i, s_i(t) = c_i t +
//       d_i as above: the binding cone line), u0′ = −v1 + (G − P t)/m differentiated along the
//       path gives the retarded second-kind equation
//         F(t) = Z v1 + (P t − G)/μ − Σ σ_i c_i F(s_i(t)) + h Σ σ_i ∫_0^{s_i} J1(hy)/y [(t − s)
//                − D_i v/a²] F ds + hγ ∫_0^t J1(hγ(t − s)) F ds,   D_i = l(t) − x_i(s),
//       (h = 0: analytic's 5d). F jumps where a reflected front returns: at the breakpoints, 0
//       and every s_i⁻¹ of an earlier one (the set analytic's 5d builds, closed under every
//       s_i⁻¹, so s_i maps each breakpoint interval into an earlier one). SCHEME: the method of
//       steps on Chebyshev panels, never straddling a breakpoint (each interval cut in panels
//       ≤ min(μ/2, 2/h), halved until the Chebyshev tail of F is below 2e-15 of its scale, as
//       5d): F at N = 24 first-kind points by collocation, the past explicit (F(s_i) and the
//       image integrals on the finished panels by Gauss–Legendre, 30 points a panel, the panel
//       holding s_i cut there), the panel's own ∫_α^t (G and the J1 term) by exact integration
//       matrices of the interpolant: a 24 × 24 linear solve a panel. G and H = ∫G are the
//       series' antiderivatives; u0 = −v1 t + (H − P t²/2)/m, u0′ = −v1 + (G − P t)/m at any t
//       (the end state at t_max or at the lift-off itself, no grid). ORDER: spectral; with N
//       points a panel the error falls like (panel width)^N (measured: N = 6, widths 1 … 1/16,
//       least-squares order 6.3 at h = 0, 6.2 at h = 1; IntegralMassEnds.ObservedOrder…). No
//       levels: one run (the driver's exact branch), whose ESTIMATE is its own, the largest of
//       (relative, the levels' scales: u0′ per V, u0 per Vμ, t* per itself) the difference from
//       a check march (20 points, Gauss–Legendre 26), 100 × the largest accepted tail, the gap
//       between the mass's u0 and the string's u(l, t) by the image sum at the end (an
//       independent check that the history solves the equation), and 1e-13. Measured (ends ∓1,
//       x0 = −0.6, v/a = 0.2, 0.5, 0.9, t_max = 0.9 of the time to the end, held and lift-off):
//       h = 0 within 9e-14 of analytic's 5d (estimates 2e-13 to 2e-12); h = 0.3 … 2 within
//       1.3e-14 of a 32-point march (estimates 1.4e-13 to 1.7e-12) and within moc's estimate of
//       moc (moc at --tol 1e-8 … 1e-10: 8e-15 to 8e-10 apart); nearing the end, t_max = 0.9999
//       t_e (F ~ 7e3): 1e-12 from analytic, 4e-14 from the finer march, estimates 3e-11
//       (IntegralMassEnds.*); 0.001-0.25 s a solve at --tol 1e-6
//       (--tol is met or not by this one run: the answer is the same whatever --tol). Lift-off
//       (hold = false): the first zero of F (toms748 on the panel's series, or a panel start
//       where a front drives F below zero), "force_zero", as the infinite string's. Extremes:
//       96 samples a panel, a smooth extreme of u0 refined to the zero of u0′ (max_force: F's
//       right limit at a jump). Trace: ≥ 16 points per μ, F the march's. STABILITY/LIMITS: the
//       collocation is implicit in the panel (stiff μ is fine: m = 0.2 … 20 measured); the
//       work is ~ N·Q·Σ_panels (the finished panels below every s_i), predicted from the panels
//       before it starts and refused over 1e8 kernel evaluations a march ("refused before
//       starting": ends ∓1, x0 = 0, v = 0.05, h = 1, t_max = 15: 1.5e8; t_max = 10 runs in
//       0.75 s); more than 1e5 breakpoints refused (ends ∓0.2, v = 0.01, t_max = 19). The
//       mass reaching an end by t_max (t_max ≥ t_e) is the singular case and refused with
//       analytic's reason (supports()). Snapshots are refused (the field's image sums are the
//       massless force's only).
//     a compliant head (contact.law = "hertz"; the moving oscillator), also on
//       "moving-load-convolution": the head m u0'' = F − P, the string under it
//       W' = −F/(2ρa) + (hγ/(2ρa)) ∫₀ᵗ J1(hγ(t − s)) F(s) ds, δ = W − u0, δ(0) = 0, δ'(0) = v1;
//       W, u0', u0 by the trapezoid, so the step's δ and δ' are affine in its F. hold = true (the
//       held linear spring, p = 1, α = 0): F = K δ of either sign, in closed form, to t_max.
//       hold = false, an integer p, any α: F = K δ₊^p (1 + αδ')₊ by the compliant path's
//       bracketed Newton (step_force), the end at the first zero of δ (or of 1 + αδ') on the
//       degree-7 extrapolant of the nodes before it (as COMPLIANT HEAD). With P = 0 it is the
//       central compliant impact at βγ (tests: against the compliant quadrature, end included).
//       max_compression and energy_lost as the compliant path's (extrapolated over the levels).
//       Start resolution: also eight steps per √(m/k_eff), k_eff the spring's stiffness at
//       the static compression under P (K for p = 1).
//   Both are the trapezoid on smooth integrands: even powers of Δt, Richardson as below (orders
//   measured in the tests). Records: max_force and min_force (F over the contact) and
//   max_deflection (the signed u(l(t), t) of largest magnitude: u0, or the oscillator's W) on the degree-7 interpolant of each
//   level (golden section at the extreme node), extrapolated over (at most four of) the answer's
//   levels like the answer, not covered by the error estimate; steady_state_deflection from
//   core (moving_load_steady_deflection). Trace: F, l = x0 + v t, l' = v. Snapshots: eq. (4)
//   with F/(2ρa) for μ u0''. The balance laws are not checked (P and the guide do work): the
//   drifts are not checked (Diagnostics::balance_checked = false: null in the record).
//   Refused (supports()): a compliant head with a non-integer p that may lift off (its end
//   would need the compliant path's fitted steps), a held head other than the linear spring, a free
//   skew path (v ≠ 0) with a force or a hold, |v| ≥ a, a head on a string with ends, a mass
//   there reaching an end by t_max (the singular case) or with snapshots (the massless force
//   and the mass are answered there, above). A held contact over
//   many trapped-mode periods (ω* t_max ≳ 1e3, β ≳ 10 and t_max ≳ 1000 μ) needs levels past
//   the work limit (the trapezoid's phase error grows like ω*³ Δt² t): refused by the levels.
//
// ORDER
//   Second order, with an error expansion in even powers of Δt (trapezoid on smooth
//   integrands: the kernel is entire in y²). Richardson extrapolation over Δt, Δt/2, …
//   (core/numerics/richardson.hpp, exponents 2, 4, 6, …) raises it by two per level; the tests
//   measure both. Except "moving-mass-panels": spectral, one run, its own estimate (MOVING LOADS).
//
// STABILITY
//   The trapezoidal Volterra step is A-stable for this equation; accuracy needs hΔt ≲ 1
//   and Δt ≲ μ, so Δt ≤ min(μ, 1/h, π/√(hμ)·μ)/n as for moc. As l' → a the factor
//   a² − l'² → 0: the solver refuses |v2| ≥ a, and its step keeps |l'| < a. Near a the
//   start is singular (a − l' grows like √t over the first steps) and uniform steps converge
//   unevenly: (v1, v2) = (a, 0.99a) at β = 1 is answered (4.1268123 at --tol 1e-4, 4.0e-6
//   from moc), 0.999a and closer are refused after the first levels ("the levels run are
//   too far apart", or the step in l does not converge): use moc there.
//   Work is guarded: more than `max_work` Bessel evaluations (or FFT work of that size) a
//   level is a SolverError with the reason, never a hang; the first run's work is predicted
//   (direct N²/2, fast N log₂² N/2, N the steps over a lower bound of the contact) and
//   refused before it starts. On the skew path a probe at a quarter of the first level's
//   resolution (1/64 of the limit) measures the contact's length and work, and the levels
//   every --tol solve needs (two; three for --tol ≤ 1e-5) are predicted from it and refused
//   up front when over the limit; so is a nearly grazing start whose levels cannot reach
//   2·3/θ steps per μ within the limit a level (θ = arccos(|v2|/a); below ~3/θ the levels
//   are pre-asymptotic and end "too far apart": β = 0.01 at 85°-89.99° was refused so
//   after 1.8-6.1 s). β ≤ 1e6 (supports()).
//
// SUPPORTED SCENES
//   Infinite string, any h ≥ 0, any angle with |v2| < a; the rigid or the compliant contact; a
//   rigid mass or a massless force as a moving load below the wave speed (MOVING LOADS). On a
//   string with one or two fixed ends: the massless moving force below the wave speed (image
//   sources, to the end of the span, "left_span"), and a rigid guided mass below the wave speed
//   up to t_max < t_e ("moving-mass-panels"; MOVING LOADS). Other scenes on bounded strings
//   are refused (impacts: image sources not implemented; a head under a moving load). Re-contact after the end is not modelled.
//
// RESOLUTION
//   --resolution N: N time steps per μ = m/(2ρa); error estimated from N/2 (order 2).
//   --tol TOL: levels are added (doubling N) until the Richardson estimate of the relative
//   error of the contact summary (t*, u0', l', l, u0; scales as moc) is below TOL. The
//   estimate is the rate estimate (core/numerics/levels.hpp: the bests' convergence ratio,
//   from four levels on); a sliding rigid point takes it as at least half the distance to the
//   previous best (its ratios jump after the first levels; docs/notes/estimates.md), and a
//   central rigid impact at TOL ≥ 1e-7 starts 2x coarser (settings in integral.cpp).
//
// FIELD AND DIAGNOSTICS
//   u(x,t) (and u_x, u_t, by differentiating (4), boundary term included) is evaluated on
//   request by composite Gauss–Legendre over [0, τ(x,t)], τ the retarded time
//   a(t−τ) = |x − l(τ)|, with the nodal force interpolated (degree 7). For t beyond the
//   end of contact the string rings freely: the same formula with the force cut at t*.
//   Snapshots (scene [output] snapshot_times) are taken across the light cone |x−x0| ≤ at.
//   Diagnostics: the string's energy ∫½ρ(u_t² + a²u_x² + h²u²) and wave momentum
//   −ρ∫u_t u_x at the end time, integrated from the reconstructed field (string_balance:
//   adaptive Gauss–Kronrod in the retarded time s of the string's points, x = l(s) ± a(t − s),
//   the inner integrals of eq. (4) adaptive too), are compared with E0 − ½m|v|² and
//   m v2 − m l'. Each level's residual is O(Δt²), like its answer; with --tol the residuals
//   of the answer's last (≤ 3) levels are extrapolated in the same even powers, so the drift
//   is computed to about the answer's accuracy (default scene, --tol 1e-6: 2.3e-8 with the
//   estimate 1.1e-8). The quadrature's own error estimate is added to the drift, so where
//   its interval caps bind (β ≳ 1e5, thousands of Klein–Gordon oscillations) the drift is a
//   loose bound, not a flattering number. Trace: the string energy column is
//   E0 − point energy (the field is not reconstructed at every step).
//
// REFERENCES
//   Seed 000, eqs. (4), (7), (8); physics.md ("Integral form", "Balance laws");
//   E. Hairer, Ch. Lubich, M. Schlichte, SIAM J. Sci. Stat. Comput. 6 (1985) 532–541
//   (fast numerical solution of nonlinear Volterra convolution equations);
//   P. Linz, Analytical and Numerical Methods for Volterra Equations (SIAM 1985), ch. 7.
#pragma once

#include <string_view>
#include <memory>
#include <vector>

#include "core/contact.hpp"
#include "core/numerics/driver.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact::convolution {

enum class IntegralPath {
  Auto, FastConvolution, DirectQuadrature, H0Ode, Compliant,
  MovingLoad,   // a rigid mass under a moving load (MOVING LOADS)
  MovingForce,  // a massless moving force (MOVING LOADS)
  MovingMassEnds  // a rigid mass under a moving load on a string with ends (MOVING LOADS)
};
std::string_view path_name(IntegralPath p);  // "fast-convolution", …
// The path Auto resolves to for this scene.
IntegralPath choose_path(const Scene& scene);

// One run on one grid (Δt fixed): the building block the solver extrapolates.
struct IntegralRun {
  IntegralPath path = IntegralPath::Auto;
  bool ended = false;
  PointState end;             // state at the contact end (interpolated) or at t_max
  double dt = 0;              // grid step of the history below (a force on a string with
                              // ends: the history's stride kΔt; a mass there: the trace's
                              // sampling, ≥ 16 a μ; MOVING LOADS)
  // Nodal history (t_n = nΔt), l measured from impactor.position; a few nodes past the end.
  std::vector<double> f, v, u0, l, w;
  long long kernel_evals = 0; // Bessel evaluations (direct) or kernel samples (fast)
  long long fft_work = 0;     // Σ FFT sizes × log2 (fast path)
  // The compliant path only: compression δ, its rate δ′ and the energy the damping took,
  // at every node; the first contact's largest force and compression and its loss.
  std::vector<double> delta, delta_dot, lost;
  double max_force = 0, max_compression = 0, energy_lost = 0;
  // A moving load only: the contact force F at every node (f = u0'' = (F − P)/m there), its
  // smallest value over the contact and the deflection under the load of largest magnitude
  // (signed; max_force is F's largest).
  std::vector<double> force;
  double min_force = 0, max_deflection = 0;
  // A mass on a string with ends (moving-mass-panels): F at the end (its jumps make the
  // history's interpolant wrong there), the run's own error estimate (relative, as the
  // levels'), panels and images.
  double end_force = 0, estimate = 0;
  long long panels = 0, images = 0;
};

// Runs one grid. `max_work` bounds kernel evaluations + FFT work (SolverError beyond).
IntegralRun integral_run(const Scene& scene, double dt, IntegralPath path = IntegralPath::Auto,
                         long long max_work = 1'000'000'000);

// The reconstructed field at (x, t) (absolute x) from a run's history, eq. (4).
struct FieldValue {
  double u = 0, u_x = 0, u_t = 0;
};
FieldValue reconstruct_field(const Scene& scene, const IntegralRun& run, double x, double t);
// String energy and wave momentum (−ρ∫u_t u_x) at time t, integrated from the field by
// adaptive Gauss–Kronrod (in the retarded time s of the string's points, x = l(s) ± a(t − s),
// and, after the contact, in x between the characteristics from its end) to the relative
// tolerance `rel`; the quadrature's own error estimates with them.
struct StringBalance {
  double energy = 0, momentum = 0;
  double energy_error = 0, momentum_error = 0;  // of the quadrature (not of the history)
  bool converged = true;                        // every adaptive rule met `rel`
  long long evaluations = 0;                    // integrand evaluations (inner ones included)
};
StringBalance string_balance(const Scene& scene, const IntegralRun& run, double t,
                             double rel = 1e-10);

// A solve's state between the driver's runs (integral.cpp: IntegralState).
class IntegralState;
class IntegralContext {
 public:
  IntegralContext(const Scene& scene, const SolverOptions& opt, const LevelSettings& set,
                  IntegralPath path, long long max_work);
  ~IntegralContext();
  IntegralContext(IntegralContext&&) noexcept;
  RunResult run(const RunRequest& req);
  WorkModel work_model() const;
  void preflight();
  void finish(const LevelSummary* sum, Outcome& o);
  bool revise(const LevelSummary& sum);  // the compliant end's fitted steps (integral.cpp)

 private:
  std::unique_ptr<IntegralState> s_;
};

// The discretisation the driver runs (core/numerics/driver.hpp).
struct IntegralDiscretisation {
  static constexpr std::string_view name = "integral";
  static SolverTraits traits();
  IntegralPath path = IntegralPath::Auto;       // force a path (tests, bench)
  long long max_work = 1'000'000'000;           // per level; see STABILITY
  Support supports(const Scene& scene) const;
  IntegralPath chosen(const Scene& scene) const;  // the path Auto resolves to
  int start_resolution(const Scene& scene) const;
  WorkModel work_model(const Scene& scene) const;
  DriverSettings settings(const Scene& scene, const SolverOptions& opt) const;
  IntegralContext prepare(const Scene& scene, const SolverOptions& opt, DriverSettings& s) const;
};

using IntegralSolver = Driven<IntegralDiscretisation>;

}  // namespace stringimpact::convolution
