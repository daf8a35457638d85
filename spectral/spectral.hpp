// spectral/spectral.hpp — Fourier modes with the exact Klein–Gordon dispersion, the point
// coupled through continuity, the kinks subtracted in closed form: complex modes on a
// periodic box for the infinite string (spectral.cpp), a sine basis for a string with fixed
// ends (bounded.cpp; a semi-infinite string gets a virtual far end).
//
// EQUATIONS
//   String:  ρ (u_tt − a² u_xx + h² u) = −F(t) δ(x − l(t)),  F = m u0''  (contact force)
//            fixed ends: u(left_end, t) = u(right_end, t) = 0
//   Point:   u(l(t), t) = u0(t)                              (continuity; determines F)
//            l'' = −u0'' ⟨u_x⟩     (⟨u_x⟩: mean of the one-sided slopes, physics.md)
//   Contact ends at the first zero of F (only the first contact is simulated:
//   Outcome::contacts stays empty, contacts_complete false).
//
// UNKNOWNS
//   Infinite: û_n(t), û_n'(t), n = 0 … M/2, of u = Σ û_n e^{i k_n x}, k_n = 2πn/L, on the
//   periodic box [x0 − L/2, x0 + L/2]. Fixed ends [x_l, x_r], D = x_r − x_l: b_n(t), b_n'(t),
//   n = 1 … M, of u = Σ b_n sin(k_n (x − x_l)), k_n = nπ/D. Both: the point (u0, u0', l, l');
//   F and l'' at the time nodes.
//
// SCHEME (infinite string)
//   Box. L = 2.2 a H for a horizon H; the light cone |x − x0| ≤ a t (outside it u ≡ 0) stays
//   10 % inside the box for t ≤ H, so nothing wraps round. The run refuses to step past H
//   (box_exceeded); the solver sizes H from the contact time (first level) or t_max, and
//   restarts with a larger box when a level reaches H before the contact ends.
//   Modes. Each mode obeys û'' + ω_n² û = −F(t) e^{−i k_n l(t)}/(ρL), ω_n² = a²k_n² + h²,
//   integrated by Duhamel's formula over each step: the free part exactly (cos, sin ω_n Δt),
//   the forcing integral by 8-point Gauss–Legendre on the step, with F(t) the cubic
//   Lagrange polynomial through the nodes t_{n−2} … t_{n+1} and l(t) integrated from the
//   same polynomial for l''. Δt is tied to M so that the phase (ω_n + |k_n| a) Δt of every
//   mode over a step is ≤ 4: the Gauss rule is then exact to ~1e-13 relative.
//   Coupling. With l(t) on the step fixed, û_n(t_{n+1}) is affine in the unknown F_{n+1};
//   so are u(l_{n+1}) and u0_{n+1}: continuity is one scalar linear equation per step. l''
//   at t_{n+1} then follows from ⟨u_x⟩, and the two are iterated to rounding. The first
//   four steps are one block (nodes t_0 … t_4, 4 × 4 linear system), so the order holds
//   from t = 0. Evaluation at the point: direct sums over the modes at x = l, O(M) per
//   step (phases by recurrence), no FFT in the time loop.
//   Kink correction. u has known slope jumps: [u_x] = F/(ρ(a² − l'²)) at the point, constant
//   jumps −v1/(a ∓ v2) at the fronts x0 ± at, and [u_xx] = −(l''[u_x] + 2l'[u_x]')/(a² − l'²)
//   at the point. The fronts also carry u_xx jumps, known in closed form and linear in t:
//   [u_xx] = −f''(0)/a² + h² j_R t/(2a) at the right front (f the d'Alembert wave emitted at
//   t = 0, f'' = (u0'' + f' l''/a)/(1 − v2/a)², j_R its slope jump), mirrored on the left.
//   The tails Σ_{|n|>M/2} of the periodic kink functions (Bernoulli B2, B3) with these
//   jumps are added in closed form to the continuity equation (u_t + l' u_x at x = l) and
//   ⟨u_x⟩ (and to snapshots; the energy and the wave momentum get the slope-jump tails with
//   all cross terms): only the smoother remainder is truncated. Without the front u_xx
//   terms the truncated sums ring at the cut-off frequency a k_max (an O(M⁻²) error at the
//   point that oscillates with M and spoiled Richardson; measured).
//   Snapshots: the remainder's modes → c2r FFT on a 4× padded grid → degree-7 interpolation
//   to the requested points, plus the kink functions in closed form.
//
// SCHEME (fixed ends: sine basis, bounded.cpp)
//   Modes. u = Σ_{n=1}^{M} b_n sin(k_n y), y = x − x_l, k_n = nπ/D: the odd 2D-periodic
//   extension of the string, so u = 0 at both ends for every truncation. Each mode obeys
//   b_n'' + ω_n² b_n = −(2/(ρD)) F(t) sin(k_n y_l(t)), ω_n² = a²k_n² + h² (the exact
//   Klein–Gordon dispersion), integrated exactly as on the infinite string (Duhamel, free
//   part exact, 8-point Gauss on the step, F and l'' cubic in t); Δt = 4/(ω_max + a k_max),
//   k_max = Mπ/D, also ≤ μ/8, and rounded down to divide the round trip 2d/a to the nearer
//   end (a point at rest, e.g. a central impact, meets the first reflections on a node).
//   Coupling: as on the infinite string (continuity in velocity form, one linear equation
//   per node, l'' iterated; the first kDeg steps of every segment one implicit block).
//   Fronts and reflections. In the odd extension (the circle of length 2D) an end needs no
//   bookkeeping: every front has an image (−[u_x], same [u_xx], opposite velocity), and a
//   front reflects by its image taking over. The solver tracks the fronts on the circle
//   (position, slope jump, u_xx jump A + B t with the Klein–Gordon transport B = ±h²[u_x]/(2a))
//   and the point's own kink with its image at −y_l. When a front meets the point (an
//   "arrival": predicted from the point's motion, the step shortened so that it ends exactly
//   there, checked after the step and redone if one was missed), the force jumps: the massive
//   point reflects a slope kink totally, ΔF = 2ρa(a ∓ l')J for a front of jump J arriving
//   from the left/right, and ⟨u_x⟩ and l'' jump with it. The point emits a new front each way;
//   their slope and u_xx jumps follow from continuity along the path, written with the
//   outgoing/incoming local waves on each side (u = f(t − x/a) + g(t + x/a) on the right,
//   mirrored on the left: the jump algebra across a characteristic is the same for h > 0):
//   f'(1 − r) + g'(1 + r) = u0', f''(1 − r)² − f'l''/a + g''(1 + r)² + g'l''/a = u0'', r = l'/a.
//   Only values before the arrival and l''_+ enter (no iteration; an earlier version took
//   [u_xx] from the point-source formula (1/2ρa)(ΔF'/(a ∓ l')² ± Δ(F l'')/(a ∓ l')³), which
//   needs F'_+ and converged only at first order through it, measured). The arriving front
//   goes on and merges with the new one on its path. The arrival node is doubled: the old
//   values end a segment, the new ones start the next, and no polynomial (F, l'', the end
//   interpolation) reaches across it. If the force jumps to ≤ 0 the contact ends there.
//   Kink correction: the tails Σ_{n>M} of the point's kink (self, as on the infinite string),
//   of its image (slope jump −[u_x] at distance 2y_l, moving at −l', through F and F' in the
//   unknowns) and of every front (on the side of the point it is on) enter the continuity
//   equation and ⟨u_x⟩; the energy gets the slope-jump tails with all cross terms.
//   End of contact: the zero of a degree-7 least-squares polynomial through 32 nodes of F in
//   the segment (F after an arrival rings at the cut-off frequency, period ≈ π steps, at
//   O(M⁻³); interpolating 8 nodes made τ* converge irregularly: skew off-centre case below,
//   τ* errors 1.1e-4, −1.9e-4, −6.6e-6, 1.1e-6 at M = 256 … 2048 with interpolation, −3.9e-5,
//   −1.3e-5, −3.1e-7, 1.4e-7 with the fit; u0', which integrates F, never saw the ringing).
//   Snapshots: the modes advanced to the time, the kinks' sine coefficients subtracted, the
//   remainder synthesised by FFTW's DST-I (FFTW_RODFT00) on a 4× padded grid, degree-7
//   interpolation (odd reflection at the ends), the kinks added back in closed form; on
//   max(left_end, x0 − at) … min(right_end, x0 + at); none after the contact ends (within
//   3e-10 of the exact d'Alembert field, central h = 0, M = 1024, also at an arrival).
//   Semi-infinite string: the same on [end, virtual end], the virtual end 1.1 a H beyond the
//   impact point; the run stops (box_exceeded) before anything reflected from it could reach
//   the point, and the solver moves it out, as the infinite string's box.
//
// ORDER
//   In M (measured, spectral_tests SpectralOrder, h = 0 at 30°, M = 256 … 2048): without the
//   correction l' (through ⟨u_x⟩) converges like 1/M (order 0.91 … 0.97) and u0 at order
//   < 2; with it u0 and l' converge at order 3.0 (the next uncorrected jumps, u_xxx at the
//   point and u_xxx at the fronts). Central impacts (β = 100, 1, 0.1) converge at ~3rd order
//   in τ* and K; the energy and momentum balances at 3rd order. Time discretisation error
//   O(Δt⁴) ~ O(M⁻⁴). --tol extrapolates over M, 2M, 4M, … with exponents 2, 3, 4, …
//   (conservative: the leading term is M⁻³).
//   Fixed ends: 3 in M (spectral_tests SpectralBounded.ThirdOrderInModes: central β = 1, one
//   arrival before the end, K errors 8.7e-8, 1.06e-8, 1.28e-9, 1.60e-10 at M = 128 … 1024,
//   orders 3.04, 3.05, 3.00). Skew impacts leave ringing after an arrival at O(M⁻³) with a
//   large constant (the u_xxx jumps of the new fronts are not subtracted): u0' and l'
//   converge at order ~3.3, τ* less regularly (see the end of contact). Energy balance at
//   order ~2.5.
//   F itself is only O(M⁻²) within a few steps of an arrival and of t = 0 (the approaching
//   fronts' u_xxx jumps act at grid distance: e.g. F before the arrival at τ = 4, β = 1.7283:
//   5.2e-6, 1.3e-6, 3.2e-7 at M = 256 … 1024), which τ* inherits when the end is that close
//   to an arrival: --tol therefore extrapolates with exponents 2, 3, 4, … (conservative, as
//   on the infinite string) and needs three levels; levels that saw a different number of
//   arrivals are not extrapolated together. Near a critical mass ratio (the force reaches 0
//   at an arrival) the answer jumps between branches: the force just before each arrival is
//   compared between levels, and --tol refines until its sign is settled (β1 ± 1e-5: 0.1 s,
//   0.5 s; ± 1e-7: 5.5 s, 29 s), or fails with the reason at the work limit. --resolution
//   reports an estimate of 1 when the branch is not settled between M/2 and M.
//
// STABILITY
//   None needed for the modes (exact propagators). The coupling of the point to the
//   truncated series is weakly damped at the cut-off frequency: with the phase bound 1.5
//   instead of 4 it grows (measured), at 3 it rings at ~1e-4 of the force (β = 1, M = 1024),
//   at 4 it stays at ~1e-8. Without the kink correction (kink_correction = false, a test
//   setting) the scheme is NOT stable at 4: on the infinite and on the bounded string alike
//   the force is wrong within ~5 steps and the contact "ends" spuriously (measured at h = 0,
//   30° and central β = 0, 1: t* ≈ 0.04 … 0.1 for M = 256, 512; at h = 0 on the infinite
//   string no end is looked for any more, the force is as wrong).
//   The implicit point step is an iteration on l'' that contracts like Δt²; it stops with
//   SolverError if it does not converge. As |l'| → a the factor a² − l'² → 0: refused at
//   |v2| ≥ a, SolverError if reached.
//   The rebound (u0' > 0) is unstable in l: l'' ≈ (F/m) u0' l'/a² grows at a rate up to
//   (v1/a)²/μ. For a central impact (v2 = 0; on a bounded string with the point in the
//   middle) l ≡ 0 exactly by symmetry and ⟨u_x⟩ is set to 0 (its computed value is rounding
//   noise, which this instability drove to the wave speed at v1 = 30a); central impacts are
//   then linear in v1 at any speed. A skew impact with v1 ≫ a is physically driven to the
//   wave speed (v1 = 10a at 2.8°: SolverError, as moc).
//   h = 0 on the infinite string: the force is 2ρa·v1·e^{−t/μ} > 0 (physics.md, exact result
//   1), so no end is looked for (a computed sign change once it has decayed to the truncation
//   error ended the contact spuriously at t ≈ 1 … 11 for M = 512 … 8192, t_max = 100). On
//   h > 0 and bounded strings a sign change at rounding level (≤ 1e-12·2ρa v1) is not an end.
//   The point step's 2-cycle test ("the change stopped decreasing") accepts below 1e-9 Gscale
//   on both strings (the mode sums' rounding reached 2.5e-11 Gscale at β = 100, M = 8192).
//   Tiny speeds: below V0 = 1e-30 a the problem is linear to rounding (the nonlinear terms are
//   V0/a smaller); it is solved at 1e-30 a and scaled back, so that no squared speed
//   underflows (V0 = 1e-200 a gave E0 = 0 and K = 0/0). The bounded runner keeps the slide
//   l − x0 apart from the box coordinate (at V0 = 1e-18 a the rounding of the coordinate was
//   90 × the slide: an estimate of 92).
//
// SUPPORTED SCENES
//   Infinite string, any 0 ≤ β ≤ 1e4 (β = h m/(2ρa)), with |v2|/a ≤ 0.9 and β |v2|/a ≤ 60,
//   and whose coarsest level fits the work and memory limits (WORK AND MEMORY LIMITS).
//   Refused with the reason (measured, --tol 1e-6 vs moc, V0 = a): |v2|/a = 0.94 (φ0 = 70°)
//   fails at once at β = 0.1 and 1 ("reached the wave speed") and at β = 10 is off by 1.3e-6
//   in τ* (5× its estimate); β = 100 at φ0 = 45°, 70°, 85° fails ("the implicit point step did
//   not converge") after 10–25 s, while β = 100 at 30° (β |v2|/a = 50), β = 30 at 30°, β = 10
//   at 60° agree with moc to 1e-7. (That failure was the point step's 2-cycle test, whose
//   floor 1e-11 Gscale lay below the rounding of the mode sums at large M and force; with the
//   floor at 1e-9, as on the bounded string, β = 100 at 45° and 70° converge and agree with moc
//   to 1e-9 and 1e-8 relative in τ* at M = 16384 — the limits on |v2|/a and β|v2|/a stand until
//   they are re-measured.)
//   Stiff supports (central impact against analytic, --tol 1e-6, the work limit 1e9; wall
//   times on the shared 2-core machine): the modes must resolve a/h over a box that holds the
//   contact (≈ π/√β μ), so M ∝ √β, the steps ∝ √β and the work ∝ β. τ* relative and K
//   errors: β = 100: +1.6e-8, −8.6e-11 (estimate 3.6e-8, M = 6400, 0.8 s); 1000: +8.4e-9,
//   +1.4e-12 (1.4e-8, 13 s); 2000: −3.1e-8, +1.2e-10 (1.7e-7, 16 s); 5000: +4.7e-9, −1.9e-10
//   (4.3e-7, 3 levels, 16 s); 1e4: −2.5e-7, −2e-13 (3.1e-7, 2 levels, 19 s); 2e4: −5.9e-7,
//   −7e-11 (8.2e-7, 2 levels, 15 s); 1e5: the first two levels need 2e9 (refused at once);
//   1e6: the coarsest level alone 1.1e12. β > 1e4 is refused in supports() (kMaxBeta,
//   spectral.cpp): from 1e4 the estimate rests on two levels, beyond 2e4 soon on none.
//   Soft supports (long contacts, τ* ≈ 1.84/β μ; the box ∝ τ*, so the work ∝ τ*²): central,
//   t_max = 1e4, against analytic: β = 0.1: τ* −4.4e-9 (estimate 1.2e-7, 4.7 s); β = 0.03:
//   −2.1e-7 (3.6e-6, stopped at the work limit, 9.5 s); β = 0.01: −4.5e-5 (3.7e-4, stopped,
//   5.8 s); β = 0.003: +3.9e-4 (4.1e-4, two levels, 24 s); β = 0.001: the coarsest level
//   alone is over the limit, refused by supports(). At 30°, β = 0.003: the first two levels
//   need 2.5e9, refused at once.
//   Fixed ends (both, or one: semi-infinite), central, off-centre and skew, any h ≥ 0, with
//   the same limits on β, |v2|/a and β|v2|/a (measured on the infinite string, not re-measured
//   here). Measured: the central oracle (validation::bounded_central_end) at β = 0.5 … 10
//   at --tol 1e-7: τ3 within 4.6e-9, K within 5.6e-10 (0.9 s for all five); skew off-centre
//   on a support ([−1, 1.5], x0 = 0.2, β = 1, 30°) against moc at --tol 1e-9: --tol 1e-4 →
//   0.5 s, τ* off by 6.1e-7, u0' 1.8e-7; --tol 1e-6 → 1.2 s (M = 2048), τ* 6.4e-7 (estimate
//   3.3e-7 relative = 9.7e-7), u0', l' 1.1e-8; semi-infinite ([−1, ∞), β = 0.5, 20°)
//   against moc (both --tol 1e-8): τ* within 1.1e-8, u0', l' 2e-9 (5.7 s; --tol 1e-6:
//   0.4 s). Only the first contact. Fails with SolverError (never a NaN) if the point
//   reaches an end or the wave speed, if more than 256 fronts would have to be tracked (many
//   arrivals off-centre: each adds one), or at a run's work budget (the contact time is not
//   known ahead; the predictions use a lower bound of it).
//   A string much longer than μa (a light point, m ≪ ρ × the string) needs 8 modes per μa
//   over the whole string: bounded_canonical with density 1e9 (1.7e10 modes) or mass 1e-6 is
//   refused by supports() ("no run.t_max makes it fit"); analytic takes the central ones.
//   Not evaluated on a string with an end: the wave momentum (not conserved there: the ends
//   take it up; wave_momentum_drift is reported 0).
//   Slow, and stopped at the work limit at --tol 1e-6 (errors against moc --tol 1e-9): β = 1
//   at 55°: 17 s, estimate 1.3e-6 (τ* off by 1.4e-7 relative); β = 0.1 at 30°: 10 s, estimate
//   9.7e-6 (6.2e-7); at 45°: 13 s, estimate 1.2e-5 (1.0e-5). The default scene (β = 1, 45°)
//   meets 1e-6: 4.3 s (M = 8192, τ* 3e-8 relative from moc). h = 0 at 45° with t_max = 100
//   (the contact never ends; the box holds the light cone up to t_max): --tol 1e-4 meets it in
//   12 s (M = 16384, work 5.3e8; K within 2.4e-7, z* within 5e-7 of analytic); --tol 1e-6
//   stops there at the work limit (estimate 1.7e-5).
//
// RESOLUTION
//   --resolution M: M Fourier modes (M/2 + 1 complex coefficients) on the box sized for the
//   contact; Δt = 4/(ω_max + a k_max), k_max = πM/L (also ≤ μ/8 and ≤ H/48). The error
//   estimate compares with M/2. --tol TOL: M0, 2M0, 4M0, … (M0 resolves μ a and a/h with 8
//   points) until the extrapolated estimate is below TOL, or the next level would not fit
//   the work limit.
//   Fixed ends: --resolution M: M sine modes on [left_end, right_end] (semi-infinite: on the
//   string up to the virtual end); the estimate compares with M/2 (difference / 3, order 2:
//   conservative, see ORDER).
//   --tol: M0 resolves μa, a/h and the distance to the nearer end with 8 modes each.
//   FFTW wisdom is loaded from and saved to $STRINGIMPACT_FFTW_WISDOM if set.
//
// WORK AND MEMORY LIMITS (detail.hpp)
//   Work is counted in mode updates (one mode coefficient advanced over one step for one
//   right-hand side; Outcome::cost.work): the time loop is O(M) per step and iteration (direct
//   sums at the point, no FFT: not M log M), so a run costs ≈ (coefficients) × 2 ×
//   (point-step iterations: 3, or 1 for a symmetric impact) × (steps), with steps ≈ T/Δt ∝ M. Limit: 1e9 per solve (every level, every box growth, the
//   trace rerun) — ~25 s on one core (4e7 updates/s measured on a skew scene; central ones
//   take one point-step pass a step instead of ~3, so the limit then covers 3× the steps).
//   Memory: 576 bytes per mode coefficient (the mode arrays, step tables, a snapshot's padded
//   grid) plus 64 per step (the nodal history; 64 more with a trace); limit 2 GiB per run.
//   Predicted before the work, from the scene and the resolution, with the run's length T =
//   contact_duration_lower_bound(scene) (core/contact.hpp; t_max at most), the box growth of
//   a run that outlives its box included (each costs its full box, then the box and the
//   modes double). T is a lower bound, so the predictions are too (the contact, e.g. 4.24
//   for the default scene against T = 2.83): a refusal never turns away a run that fits.
//   - supports(): the coarsest --tol level alone. Over: "no", with the largest run.t_max (in
//     μ) that would fit, or that none does.
//   - --tol: the first two levels (the least that estimates an error), the box resized to the
//     contact after the first, and the trace rerun if asked for. Over: SolverError at once.
//   - --resolution N: the run at N and the one at N/2. Over: SolverError at once, naming the
//     largest N that fits (e.g. the default scene: 24940; --resolution 1e6 or 2147483647 are
//     refused in < 0.1 s).
//   - Between levels: the next level's cost is predicted (the prediction at 2M calibrated by
//     the measured work of the level at M); if it (twice, with a trace rerun) would take the
//     total over the limit, the driver stops and returns the best table, its estimate
//     standing (accuracy.method ends with "stopped at the work limit, …" and the reason), or
//     refuses if fewer than two levels ran.
//   - During a run: a budget (what is left of the limit) and the history's memory are
//     checked every step (SolverError if over: a prediction that fell short).
//   --progress: a line per level ("spectral: level 2, 4096 modes, t = 100 of 100, error
//   estimate 1.0e-04, work 1.0e+08 (total 1.4e+08 of the limit 1e+09)") and, during a run,
//   at most one a second ("spectral: level 3, 16384 modes, t = 37.5 of 100").
//
// REFERENCES
//   Seed 000 (eqs. 1–3), seed 001 (balance laws); physics.md ("Numerical notes": Fourier
//   series and kink subtraction); Boyd, Chebyshev and Fourier Spectral Methods, ch. 2
//   (coefficient decay at kinks) and the "singularity subtraction" device; Eckhoff, Math.
//   Comp. 64 (1995) 671 (correcting Fourier series with known jumps).
#pragma once

#include <string_view>
#include <vector>

#include "core/contact.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact::spectral {

// Settings of one run at one resolution (the building block the solver extrapolates).
struct SpectralSettings {
  int modes = 256;              // M: Fourier modes in the box (even); fixed ends: sine modes
  double horizon = 0;           // H: box sized so the light cone fits until t = H (fixed
                                // ends: unused; semi-infinite: places the virtual end)
  bool kink_correction = true;  // subtract the known kinks (off: plain Fourier series)
  bool record_trace = false;
  bool want_snapshots = false;  // scene.output.snapshot_times
  double max_work = 1e9;        // work budget of the run (mode updates): SolverError beyond
  bool progress = false;        // a line on stderr at most once a second (SolverOptions)
  int level = 0;                // for the progress lines
};

struct SpectralRun {
  bool ended = false;
  bool box_exceeded = false;  // stopped at the horizon before the contact ended (< t_max)
  int events = 0;               // bounded: reflected fronts' arrivals at the point processed
  bool ended_at_event = false;  // bounded: the force fell to ≤ 0 at an arrival
  // bounded: the least force just before an arrival (processed, or the one that stopped the
  // run after the end), relative to 2ρa v1; +inf without arrivals. Its sign decides which
  // branch the contact is on near a critical mass ratio.
  double min_arrival_force = 1e300;
  PointState end;             // at the contact end (interpolated) or at t_max
  double energy_drift = 0, wave_momentum_drift = 0;
  double box_length = 0, dt = 0;  // fixed ends: box_length = 2D, the odd extension
  long long steps = 0;
  long long work = 0;  // mode updates (modes × steps × iterations)
  Trace trace;
  std::vector<Snapshot> snapshots;
};

// Throws SolverError if it cannot (work limit, divergence, |l'| → a). Dispatches on the
// scene: the periodic box for an infinite string, the sine basis for one with a fixed end.
SpectralRun spectral_run(const Scene& scene, const SpectralSettings& settings);

// The periodic kink function with unit jump of its (p−1)-th derivative at 0 (p = 2: a
// slope jump), box L: Σ_{n≠0} e^{ik_n x}/(L (ik_n)^p) = −L^{p−1} B_p(frac(x/L))/p!.
// Exposed for the tests (checked against an r2c FFT of its samples).
double kink_function(int p, double x, double L);

struct SpectralSolver {
  static constexpr std::string_view name = "spectral";
  static SolverTraits traits();
  Support supports(const Scene& scene) const;
  Outcome solve(const Scene& scene, const SolverOptions& opt) const;
};

}  // namespace stringimpact::spectral
