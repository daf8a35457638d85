// spectral/spectral.hpp — Fourier modes with the exact Klein–Gordon dispersion, the point
// coupled through continuity, the kinks subtracted in closed form: complex modes on a
// periodic box for the infinite string (spectral.cpp, `PeriodicRunner`), a sine basis for a string
// with fixed ends (bounded.cpp, `SineRunner`; a semi-infinite string gets a virtual far
// end). The reasons and measurements behind each choice: docs/spectral-notes.md.
//
// EQUATIONS
//   String:  ρ (u_tt − a² u_xx + h² u) = −F(t) δ(x − l(t)),  F = m u0''  (contact force);
//            fixed ends u = 0.   Point:  u(l(t), t) = u0(t),  l'' = −u0'' ⟨u_x⟩ (physics.md).
//   Contact ends at the first zero of F; only the first contact is simulated
//   (Outcome::contacts empty, contacts_complete false).
//   Compliant head ([contact] law = "hertz", any string): below, COMPLIANT HEAD.
//
// UNKNOWNS
//   Infinite: û_n, û_n' (n = 0 … M/2) of u = Σ û_n e^{i k_n x} on a periodic box of length
//   L = 2.2 a H holding the light cone until the horizon H (1.1 a H with the start reference,
//   MOVING LOADS). Fixed ends [x_l, x_r]: b_n, b_n'
//   (n = 1 … M) of u = Σ b_n sin(nπ(x − x_l)/D). Both: the point (u0, u0', l, l'), F and l''.
//
// SCHEME
//   Each mode: û'' + ω_n² û = forcing, ω_n² = a²k_n² + h², by Duhamel over a step (free part
//   exact, forcing by 8-point Gauss with F cubic in t); (ω_max + a k_max) Δt ≤ 4. Continuity
//   is one scalar linear equation in F per step; l'' from ⟨u_x⟩, iterated to rounding. The
//   known kinks — the point's slope and u_xx jumps, the fronts', and with fixed ends the
//   images and every reflected front (tracked; a step lands on each arrival, where F jumps)
//   — are subtracted in closed form, so only a smoother remainder is truncated. A run that
//   outgrows its box is redone with the box (and the modes) doubled. End of contact: the zero
//   of a degree-7 fit of F; snapshots by an FFTW c2r (periodic) or DST-I (sine) synthesis.
//
// COMPLIANT HEAD (physics.md, "Compliant contact"; both runners, the step shared in detail.hpp)
//   δ = u(l, t) − u0, F = K δ₊^p (1 + αδ')₊, m u0'' = F; the string carries F at l(t) as in the
//   rigid case (the same point kink [u_x] = F/(ρ(a² − l'²)) and its u_xx jump subtracted, with
//   fixed ends its image too), and l'' = −(F/m)⟨u_x⟩. The rigid continuity row (⟨u_t⟩ +
//   l'⟨u_x⟩ − u0' at the point, kink tails included, affine in the block's forces) is now δ';
//   δ at the step end is δ_n + Δt Σ_j ∫ℓ_j δ'_j on the step's cubic (the same basis as F), so
//   the force law is one monotone scalar equation in the step's end force (bracketed Newton;
//   Newton on the three forces of a start block), inside the l'' iteration
//   (detail::head_block_forces, head_block_commit). Start: F = 0, δ = 0, δ' = v1 (no front
//   kinks; for p = 1 the fronts carry the constant u_xx jump of W'' = −F'(0+)/(2ρa), subtracted:
//   compliant_fronts); more modes where the head is stiff: 8 points per a·min(δ_m/v1, 6τ_r),
//   δ_m = ((p+1) m v1²/(2K))^(1/(p+1)), and τ_r = δ_s/(p v1), δ_s = (2ρa v1/K)^(1/p), the time a
//   stiff head relaxes in against the string's impedance (the step's force law is stiff there:
//   K = 1e8 "ended" spuriously at Δt ≈ 10τ_r; stable at Δt ≈ τ_r/2). End: the first zero of δ
//   (or of 1 + αδ') on the degree-7 extrapolant of the nodes before it (infinite string) or
//   on a degree-7 least-squares fit of up to 32 nodes of its segment before it (fixed ends:
//   it filters the ringing an arrival leaves; with the extrapolant t* converged irregularly
//   there, order −0.6 … 4.7, while u0' did at 3), the state on the extrapolant (F is not
//   smooth across the end; the nodes after it are not used). Energy diagnostic: string +
//   ½m|v|² + K δ^(p+1)/(p+1) + the loss ∫ K δ^p α δ'² dt (on the steps' cubic). Max F and δ: the
//   nodes', refined on their interpolant; with the loss, from the answer's level (not
//   extrapolated, not in the estimate). h = 0: the end is looked for unless
//   Scene::contact_never_ends() (p = 1, α = 0, ζ ≥ 1, infinite string).
//   Fixed ends (SineRunner): the reflected fronts carry no slope jump (F is continuous), so at
//   an arrival the force stays continuous and the fronts pass the point (nothing is reflected
//   to the order subtracted: the transmitted jumps are the arriving ones); the step still lands
//   on each arrival and a segment starts there (F's higher derivatives jump). Not subtracted:
//   with α > 0 and p = 1 the arrival of a front's u_xx jump makes F' jump, and the u_xx jumps
//   the point then emits (order 2 there, as F next to a rigid arrival). The force never ends
//   at an arrival, and the rigid branch decision (min_arrival_force) does not apply. First
//   contact only, as the rigid path: the run stops at the first zero of δ (end_reason
//   force_zero) or at t_max; a head that would strike again after a reflection is not
//   followed (contacts_complete false). Off-centre with v2 = 0 the head slides once an
//   asymmetric reflection reaches it (m l'' = −F ū_x; moc agrees): the analytic solver's and
//   fd's bounded compliant reduction hold l fixed, and differ from it there (piano case of the
//   conformance, K = 4.5e9, p = 2.5, x0 = 0.12 L: t* 1.6e-5 relative, l'(t*) = 0.009 v1).
//   Measured, error / estimate / wall (loaded 2-core machine) at --tol 1e-4, 1e-6, 1e-8:
//   infinite string (against the integral solver's compliant quadrature at --tol 1e-10/1e-11,
//   and the exact h = 0 oscillator; spectral/tests/compliant_test.cpp):
//     h = 0, central, p = 1, K = 0.5:   2.1e-11 / 6.3e-10 / 0.2 s at all three (4 levels)
//     β = 1, central, K = 1e3, p = 2.5, α = 0.2:  1.9e-8 / 4.9e-7 / 2.0 s; the same at 1e-6;
//                                       7.6e-11 / 9.0e-9 / 17 s (6 levels, M 16384)
//     default (β = 1, 45°), K = 100, p = 1.5:  2.1e-7 / 4.4e-6 / 3.3 s; 1.1e-8 / 2.4e-6 / 14 s;
//                                       5.9e-10 / 6.0e-8 / 60 s (stopped at the work limit)
//   ends ∓1, h = 0, central, K = 100, against the analytic delay ODE (4c, 1e-13; exact there):
//     p = 1.5, m = 1:  9.8e-8 / 1.4e-5 / 0.1 s; 1.5e-7 / 4.9e-7 / 0.4 s; 7.2e-10 / 3.4e-7 / 26 s
//     p = 1.5, m = 2:  8.1e-7 / 3.7e-6 / 0.1 s; 4.4e-8 / 3.5e-6 / 1.7 s; 9.1e-10 / 1.1e-7 / 27 s
//     p = 1.5, m = 4:  2.8e-6 / 3.7e-5 / 0.1 s; 7.2e-9 / 2.2e-6 / 2.2 s; 3.1e-10 / 6.6e-8 / 34 s
//     p = 1,   m = 1:  1.1e-7 / 2.8e-6 / 0.2 s; 8.7e-9 / 2.5e-7 / 0.6 s; 1.2e-10 / 9.3e-9 / 14 s
//     p = 1,   m = 2:  1.7e-7 / 2.5e-6 / 0.5 s; 6.7e-8 / 3.0e-6 / 2.2 s; 1.7e-10 / 8.3e-8 / 24 s
//     p = 1,   m = 4:  3.2e-6 / 3.8e-5 / 0.5 s; 4.3e-8 / 5.1e-6 / 20 s; the same at 1e-8
//   (where the estimate is above --tol the levels stopped at the work limit, M 8192.)
//   ends ∓1, β = 1, central, K = 100, p = 1.5 (against spectral --tol 1e-9, and fd): 1.1e-6 /
//     1.8e-5 / 0.1 s; 6.0e-8 / 5.3e-6 / 1.5 s; fd --tol 1e-6 within 8.5e-9 (its estimate 6.4e-7).
//   ends −2, 2.5, β = 1, 30°, K = 100, p = 1.5 (skew, one arrival from the left): against
//     spectral --tol 1e-9 (M 8192, estimate 2.7e-7): 8.6e-7 / 1.0e-5 / 1.5 s; 4.5e-8 / 5.4e-6 /
//     4.6 s; moc --tol 1e-6 within 6.0e-9; energy drift 1.1e-7, 2.1e-8, 3.9e-9.
//   ends ∓1, h = 0, x0 = 0.3, K = 50, p = 1.5 (the head slides: l'(t*) = −0.142): against moc
//     --tol 1e-7, t* within 4.1e-9 and u0' within 1.2e-9 at --tol 1e-8 (estimate 1.5e-7, 6.9 s).
//   semi-infinite (left end −1), default scene, K = 100: --tol 1e-6 within 2.2e-9 of moc --tol
//     1e-7 (estimate 7.1e-7, 11 s). ends ∓1, h = 0, central, p = 1, α = 0.2, K = 100 (the u_xx
//     jumps not tracked): against analytic 5.8e-8 / 8.0e-6 at 1e-4, 8.9e-8 / 9.9e-7 at 1e-6.
//   Rigid limit, ends ∓1, h = 0, central, m = 2 (analytic; spectral --tol 1e-6 within its
//   estimate): t* − t*_rigid = 1.460e-2, 1.336e-3, 1.325e-4 at K = 1e2, 1e3, 1e4, p = 1 (like
//   1/K); 0.163, 0.0470, 0.0147 at p = 1.5 (like K^-1/2).
//   The estimate (the rigid exponents 2, 3, 4, …) overstates 3–1000×: the start F ~ (v1 t)^p
//   (not smooth for non-integer p) and the fronts' (t − |x|/a)^(p+1), not subtracted, leave
//   M^-(p+1) terms that oscillate with M (the default scene converges at ≈ 2.6, the p = 2.5
//   one irregularly); p = 1 converges at 3.0 (SpectralCompliant.OrderInModes), and so does the
//   bounded spring (ends ∓1, K = 100, m = 2: 3.1–3.2 in u0'(t*) and t*,
//   SpectralCompliant.BoundedOrderInModes).

// MOVING LOADS (Scene::moving_load: impactor.force P, contact.hold, impactor.mass = 0, a
// prescribed path l = x0 + v t; physics.md, "Moving loads"; spectral/moving.cpp)
//   |v| < a, a rigid contact (SpectralSolver::solve dispatches); on the infinite string all
//   three paths below, on a string with a fixed end only the massless force ("moving-force-
//   sine-modes").
//   "fourier-kink-subtracted (in the load's rest frame …)"  a guided mass, m u0'' = F − P, held
//     (contact.hold: bilateral, F may pull, to t_max) or lifting off at the first zero of F.
//     The Klein–Gordon operator is Lorentz invariant: in x' = (x − l(t))/γ, t' = γ(t −
//     v(x − x0)/a²), γ = √(1 − v²/a²), the load stands still, the light cone of its start is
//     the same (the string at rest before t = 0 stays at rest outside it), its proper time is
//     t' = γ t and δ(x − l(t)) = δ(x')/γ: the scene is the central impact of the mass γm with
//     the weight P/γ at V0/γ over γ t_max (boosted_scene), which the periodic runner solves as
//     any central impact (the same levels, order 3, estimate), with the weight in the point
//     step (m u0'' = F − P, and u0''(0+) = (F0 − P)/m in the fronts' u_xx jumps), a held
//     contact never ending, V0 = 0 allowed when P > 0 (F(0+) = 0). Mapped back: t = t'/γ,
//     u0' = γ du0/dt', F = γ F', l = x0 + v t. With P = 0 and no hold it is the central
//     impact at βγ (the brief's identity; tests against the Laplace oracle). Records: max and
//     min F, the largest |u0| (signed) over [0, t*] on the answer's level (nodes refined on
//     their degree-7 interpolant; not extrapolated, not in the estimate); the steady state
//     from core. No snapshots (a lab-time slice is not a boosted-time slice): none are
//     returned; the trace is the boosted run's mapped back (its energies are the boosted
//     frame's). Drifts: 0 (P and the guide do work). At v = 0 the same runner, no boost.
//     Start reference (a held contact over a support, h > 0: the held mass and the moving
//     oscillator; start_reference_scene, PeriodicRunner::ref_setup). Over a stiff support the
//     fronts emitted at t = 0 chirp: their profile behind the front varies on a/(h²t), which the
//     kink functions (slope and u_xx jumps, q0 + q1 t) only expand in h²t/(ak) — at β = 10, t =
//     20 that needs a k_max ≫ 2000/a. Instead F_ref(s) = e^{−λs} Σ_k b_k s^k/k! matching F,
//     F', F'', F''' at 0+ (from the point's equations: rigid F0 = 2ρa v1, F1 = −(F0 − P)/μ,
//     F2 = h²F0/2 − F1/μ, F3 = h²F1/2 − F2/μ; the held spring F0 = 0, F1 = K v1, F2 = K(P/m −
//     F1/(2ρa)), F3 = −K(F2/(2ρa) + F1/m)), λ = max(h, 1/μ, K/(2ρa), √(K/m)), carries the fronts:
//     the velocity row's tail Σ_{|n|>M/2} û_n' is the reference's exactly (its infinite-string
//     value −(F_ref − h J1∗F_ref)/(2ρa), the convolution by 8-point Gauss on a grid of
//     0.05/max(h, λ), degree-9 interpolation, less its modes ≤ M/2 in closed form) plus the
//     point kink of F − F_ref (tail × (F − F_ref)'/(ρa²)); the front kinks are not used. F −
//     F_ref ~ s⁴: the remaining fronts are smooth, so the box is L = 1.1 a H (t_limit 0.95 L/a,
//     before the point's image arrives at L/a: half the modes for the same cut-off), the first
//     level 2 points per a/h (and 8 per μa), and what is left is the cut-off's step, O(M⁻³) at
//     once (ratios 7.9 per doubling at β = 10 from M = 512): the table's exponents 3, 4, 5, ….
//     The grid's spacing matters: at 0.25/max(h, λ) the interpolation left a bias of 6e-9 in u0
//     (β = 1) that no level removed. Measured (the issue-28 grid: ρ = T = 1, k = β², m = 2,
//     P = 1, V0 = 0.5, t_max = 20; error in the driver's scales against analytic (mass) and moc
//     --tol 1e-10 (oscillator), --tol 1e-6; every case 4 levels, M ≤ 4096):
//       held mass        β = 0.1: ≤ 1.2e-12 / est ≤ 1.2e-11;  β = 1: ≤ 3.2e-13 / ≤ 1.8e-10;
//                        β = 10: 3.8e-9, 2.3e-9, 4.1e-10 / 5.4e-7, 2.5e-7, 6.4e-8 (v/a 0.2, 0.5, 0.9)
//       oscillator K=10  β = 0.1, 1: ≤ 7.4e-12 / ≥ 1.1e-9;  β = 10: 2.4e-10, 1.9e-10, 1.1e-12 /
//                        1.2e-7, 4.2e-8, 2.4e-9  (SpectralMoving.StiffSupportHeldLoadsMeetTolerance)
//     (without it, at β = 10 the levels stopped at the work limit, M 16384, estimates 1.4e-5 …
//     5.6e-5 above --tol 1e-6, the errors 2.7e-8 and below).
//   "moving-force-mode-sum"  a massless force P: u(l(t), t) = −(P/(ρL)) Σ_n ∫₀ᵗ sin(ω_n s)
//     cos(k_n v s)/ω_n ds on the box L = 2.2 a t_max (no image reaches the load by t_max), each
//     mode in closed form in t (no time steps); the h = 0 part (ω → a|k|) summed exactly
//     (L t/(2a) − t²/2; L/(2a) − t for u0'), and for u0' also its next term in h²/(ak)
//     (Bernoulli polynomials), so only the modes' remainder is truncated. Levels N = 256, 512,
//     … modes a side until twice the change from the level before (and a quarter of the one
//     before that) is ≤ --tol, at least three; the answer the finest, not extrapolated (the
//     remainder oscillates in N; the error was measured at 1.0× the change, h = 0.1, v/a = 0.2).
//     --resolution M: M/2 a side, checked against M/4. The remainder converges once ak ≫ h²t:
//     h = 10, t = 20 takes N = 65536 a side. Largest deflection: 16 samples a period of J0(hγt)
//     on a coarser sum (N/16 a side, at least 256: they only locate it), golden section at the
//     largest on the answer's N.
//   The moving oscillator (contact.law = "hertz", p = 1, α = 0, contact.hold): the same boost,
//   the spring K/γ (F' = F/γ = (K/γ) δ, δ the same event's), the compliant runner with a held
//   law (detail::HeadLaw::held: F = K δ of either sign, the step's force linear), no end;
//   max_deflection is the string's W = u0 + δ under the load, max_compression δ's largest.
//   Against integral (its convolution, 1e-13) at v/a = 0, 0.5, 0.9, β = 1, K = 10, V0 = 1:
//   ≤ 3.4e-11 at --tol 1e-6 (estimates 2–4e-9; SpectralMoving.HeldOscillatorMatchesIntegral;
//   the start reference below).
//   "moving-force-sine-modes"  the massless force on a string with fixed ends [x_L, x_R]
//     (moving.cpp, EndsForceSum; Frýba's finite string): u = Σ q_n sin(k_n(x − x_L)), k_n =
//     nπ/L, ρ(q_n'' + ω_n² q_n) = −(2P/L) sin(k_n ξ(t)), ξ = x0 + v t − x_L, each mode by its
//     Duhamel integral in closed form (|k_n v| < ω_n: no resonance below a); u0 = Σ q_n sin k_nξ,
//     u0' = Σ (q_n' sin k_nξ + q_n k_n v cos k_nξ) (the term-by-term series converges to the
//     mean of the one-sided values, continuous along the load). Summed in closed form: the
//     quasi-static part −P G(ξ, ξ) (the Green's function of ρ(a² − v²), ρh² on the span),
//     the free part at h = 0 (Bernoulli polynomials: Σcos nφ/n², Σsin nφ/n) and its first
//     terms in h²t/(2ak) (Σsin nφ/n³ for u0, Σcos nφ/n² for u0'); h = 0 is exact with no modes.
//     The remainder over the modes is O(n⁻⁴) in u0, O(n⁻³) in u0' (oscillating factors).
//     Levels N0, 2N0, … (N0 ≥ 64 with ak ≥ 4h, h²t/(2ak) ≤ 1/2 at N0), at least three, until
//     the change from the level before (or a quarter of the one before it) is ≤ --tol; the
//     answer the finest (not extrapolated); --resolution N: N/4, N/2, N. Measured order in N
//     (ends ∓1, h = 1, v/a = 0.5, x0 0.1, t 1.7; N 64 … 1024): 3.98 in u0, 3.00 in u0'
//     (SpectralMovingEnds.OrderInModes). The load reaching an end (t_end ≤ t_max) stops the
//     run there: ended, end_reason "left_span", u0 = 0, u0' the limit along the load. One end
//     (semi-infinite): a virtual far end at 0.55 (a + |v|) t_stop from x0, beyond the reach of
//     its echoes. Largest deflection: ≥ 256 samples (16 a period of J0(hγt), 8 a crossing of
//     the span), golden section; no steady state reported, no snapshots, drifts not evaluated.
//     Against analytic's image sources (ends ∓1, x0 = 0 and 0.3, h = 0 and 1, v/a = 0.2, 0.5,
//     0.9, t_max past the first echo; --tol 1e-6): h = 0 within 4e-15 (estimate ≤ 1.5e-13,
//     rounding), h = 1 within 9.5e-9 … 2.6e-8 (estimates 4.6e-8 … 8.8e-7, 256 … 2048 modes),
//     each ≤ 0.1 s from the CLI; the largest deflection within 3e-9; left_span and
//     semi-infinite cases likewise (SpectralMovingEnds.*); also h = 2 … 10, v/a = 0 … 0.9, ends
//     ∓1 to ∓10, t ≤ 40 (up to 20 echoes): errors 5e-10 … 1.2e-7, estimates above them, ≤ 0.12
//     s. Not at an echo's arrival: u0' jumps there and the series gives the mean. Cost grows
//     like h²t·L (the first level): semi-infinite, h = 1, v/a = 0.5: t_max 40 in 0.15 s, 100 in
//     0.5 s, 300 in 4.4 s; refused before any work where 4 N0 > 4.2e6 modes or the predicted
//     terms > 2e8 (t_max = 1000 there). analytic's own u0' (moving_force_deflection_ends'
//     d_dt) is off by multiples of P/(2ρa) in some of these (and at its left_span end); the
//     tests difference its u0 there.
//   Refused: a mass or a compliant head on a string with a fixed end (weighted, held or lifting
//   off, the moving oscillator: the point is not coupled to the sine modes), a force starting
//   on or outside an end, |v| ≥ a, a free skew path with a moving-load key, a mass with V0 = 0
//   and P = 0; a compliant head other than the held linear spring (lift-off, p ≠ 1, α > 0),
//   and the held spring set down at rest (V0 = 0: its time scale is taken from V0).
//
// ORDER
//   3 in M with the kink subtraction (SpectralOrder, SpectralBounded.ThirdOrderInModes);
//   below 1 without it (and unstable). --tol extrapolates over M, 2M, 4M, … with exponents
//   2, 3, 4, 5, 6 (conservative: F is only O(M⁻²) next to an arrival); with the start
//   reference (MOVING LOADS: no arrivals, the fronts the reference's) 3, 4, 5, 6, 7. Compliant
//   head: 3 for p = 1 (infinite and fixed ends), ≈ p + 1 and irregular otherwise (COMPLIANT
//   HEAD); the same exponents.
//
// STABILITY
//   Exact propagators, no CFL. The point's coupling is weakly damped at the cut-off for the
//   phase bound 4 (it grows at 1.5; at 2 and 1 the held mass at β = 10 diverged), so Δt is
//   tied to the cut-off: over a stiff support the error left (order 3 in M, the same with and
//   without the start reference up to M = 4096 at β = 10, so taken to be the step's, hΔt =
//   0.06 there) falls only with more modes; without the kink correction it is not stable. As
//   |l'| → a: refused at |v2| ≥ a, SolverError if reached. A central impact keeps l ≡ 0 by
//   symmetry (the rebound is unstable in l). h = 0 on the infinite string: F > 0 exactly, no
//   end is looked for (a compliant head: only where Scene::contact_never_ends()). Below V0 = 1e-30 a the problem is solved in the linear limit and
//   scaled back.
//
// SUPPORTED SCENES
//   A guided point (impactor.path = "prescribed") with v2 = 0 is solved as a symmetric impact
//   (l ≡ x0, l″ not computed), rigid or compliant; v2 ≠ 0 prescribed: a moving load (MOVING
//   LOADS; rigid, |v2| < a: on the infinite string the massless force, the guided mass and
//   the held moving oscillator, the boosted scene's limits below applying; with one or two
//   fixed ends the massless force only, any h ≥ 0, |v2| < a, to t_max or the end it reaches;
//   the massless force needs no time steps and its run is cheap (≤ 0.1 s at --tol 1e-6 on
//   ends ∓1, v/a ≤ 0.9, h ≤ 1; more modes for large h²t or v → a: the first level grows like
//   h² t L and the remainder like 1/(a − |v|)).
//   Infinite, semi-infinite and fixed–fixed strings, central, off-centre and skew, any h ≥ 0,
//   with β ≤ 1e4, |v2|/a ≤ 0.9 and β|v2|/a ≤ 60 (beyond, the point step fails or the error
//   exceeds the estimate: docs/spectral-notes.md), and whose
//   coarsest level fits the limits below. A compliant head on any of them (α ≥ 0, p ∈ [1, 10],
//   first contact only), V0 ≥ 1e-30 a, whose coarsest level (the modes over a·min(δ_m/v1,
//   6τ_r)) fits the limits over the head's predicted run (WORK AND MEMORY LIMITS); the default
//   scene with p = 1.5: K = 1e3 and 1e4 are solved (1e4 at --tol 1e-6: the levels stop at the
//   work limit, t* 4.256033729, estimate 3.3e-6, 29 s), K = 1e5 and 1e8 refused by supports() (on
//   ends ∓10 too, where --tol 1e-6 refuses K = 1e4 before the work: its first two levels do
//   not fit). A linear spring (p = 1) at β = 1, central: K = 1e4 refused. SolverError (never
//   NaN) if the point reaches an end or the wave speed, or more than 256 fronts would have to
//   be tracked.
//
// RESOLUTION
//   Core's driver runs it (Driven<SpectralDiscretisation>, solve.cpp: the context).
//   --resolution M: M modes (sine modes with fixed ends); the estimate is core's step halving
//   against M/2 (order 2).
//   --tol: core's levels from M0 (8 modes per μa, per a/h and per distance to the nearer end;
//   with the start reference 8 per μa and 2 per a/h)
//   doubling, extrapolated in 1/M (at least four levels on the infinite string, three with an
//   end), until the estimate meets --tol, or the next level would not fit the limit. The box
//   is sized to the contact found on the first level; a run on a new box starts a new table.
//   FFTW wisdom is loaded from and saved to $STRINGIMPACT_FFTW_WISDOM if set.
//
// WORK AND MEMORY LIMITS (detail.hpp)
//   1e9 mode updates a solve (all levels, box growths, the trace rerun; 2.5e8 for a contact
//   that never ends, h = 0 on an infinite string, whose box grows with all of t_max) and
//   2 GiB a run, predicted before any work from the scene, the resolution and a lower bound
//   of the contact (core/contact.hpp; a compliant head with α = 0: its own time scale,
//   detail::predicted_run_length — 0.9 t_w max(1, ζ'²), t_w its contact against a wall, ζ' its
//   damping ratio against the string, capped by the rigid bound — so that a stiff head, whose
//   contact lasts as the rigid one, is refused at once rather than at the limit mid-run; core's
//   bound, a quarter of 2δ_m/v1, let K = 1e5 through): supports() refuses a scene whose coarsest level is
//   over, --tol its first two levels, --resolution N the run at N and N/2 (naming the largest
//   N that fits); between levels the driver stops before a level that would not fit (each
//   run's budget is what is left) and says so in accuracy.method. --progress: a line per level and at most one a second in a run.
//
// REFERENCES
//   Seed 000 (eqs. 1–3), seed 001 (balance laws); physics.md ("Numerical notes"); Boyd,
//   Chebyshev and Fourier Spectral Methods, ch. 2 and singularity subtraction; Eckhoff, Math.
//   Comp. 64 (1995) 671 (correcting Fourier series with known jumps).
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "core/contact.hpp"
#include "core/numerics/driver.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact::spectral {

// The start reference's convolution grid (MOVING LOADS, "start reference"), which depends on
// the scene only: one solve's runs share it (the solve's state makes one; spectral.cpp).
struct StartReferenceCache;
std::shared_ptr<StartReferenceCache> make_start_reference_cache();

// Settings of one run at one resolution (the building block the solver extrapolates).
struct SpectralSettings {
  int modes = 256;              // M: Fourier modes in the box (even); fixed ends: sine modes
  double horizon = 0;           // H: box sized so the light cone fits until t = H (fixed
                                // ends: unused; semi-infinite: places the virtual end)
  bool kink_correction = true;  // subtract the known kinks (off: plain Fourier series)
  bool start_reference = true;  // a held contact over a support: the start's tail exactly
                                // (MOVING LOADS, "start reference"; off: the front kinks)
  bool record_trace = false;
  bool want_snapshots = false;  // scene.output.snapshot_times
  double max_work = 1e9;        // work budget of the run (mode updates): SolverError beyond
  bool progress = false;        // a line on stderr at most once a second (SolverOptions)
  int level = 0;                // for the progress lines
  // Where the start reference's grid is kept between the runs of a solve (null: each run
  // computes its own).
  std::shared_ptr<StartReferenceCache> reference_cache;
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
  // bounded: how far the end's time is set by the force's noise, relative to t*: 3σ/|F'(t*)|
  // with σ the residual of the least-squares fit of F at its zero. A floor of the estimate.
  double end_floor = 0;
  PointState end;             // at the contact end (interpolated) or at t_max
  double energy_drift = 0, wave_momentum_drift = 0;
  double box_length = 0, dt = 0;  // fixed ends: box_length = 2D, the odd extension
  long long steps = 0;
  long long work = 0;  // mode updates (modes × steps × iterations)
  // A compliant head: the largest F and δ over the contact, the damping's loss ∫ K δ^p α δ'² dt
  // (to the end, or t_max).
  bool compliant = false;
  double max_force = 0, max_compression = 0, energy_lost = 0;
  // A moving load (MOVING LOADS): the smallest F and the largest |u0| (signed) over the
  // contact; max_force as above.
  bool moving = false;
  double min_force = 0, max_deflection = 0;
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

// A --tol or --resolution solve's state between the driver's runs (solve.cpp: SpectralState):
// the box (sized to the contact found on the first level, regrown when a run outgrows it),
// the work budget left to each run, the refusals before any work, and the branch decision
// near a critical mass ratio (fixed ends).
class SpectralState;
class SpectralContext {
 public:
  SpectralContext(const Scene& scene, const SolverOptions& opt, DriverSettings& s);
  ~SpectralContext();
  SpectralContext(SpectralContext&&) noexcept;
  RunResult run(const RunRequest& req);
  WorkModel work_model() const;
  void preflight();
  bool revise(const LevelSummary& sum);
  bool retry(const SolverError& e, LevelSettings& s);  // a level past the wave speed
  void finish(const LevelSummary* sum, Outcome& o);

 private:
  std::unique_ptr<SpectralState> s_;
};

// The discretisation the driver runs (core/numerics/driver.hpp).
struct SpectralDiscretisation {
  static constexpr std::string_view name = "spectral";
  static SolverTraits traits();
  Support supports(const Scene& scene) const;
  int start_resolution(const Scene& scene) const;
  WorkModel work_model(const Scene& scene) const;
  DriverSettings settings(const Scene& scene, const SolverOptions& opt) const;
  SpectralContext prepare(const Scene& scene, const SolverOptions& opt, DriverSettings& s) const;
};

// The solver: core's driver over the discretisation, and the moving loads (MOVING LOADS,
// moving.cpp): a massless force by its mode sum (the periodic box's modes on the infinite
// string, the sine modes with a fixed end), a guided mass at v != 0 by the load's rest frame
// (the discretisation's central impact, mapped back).
struct SpectralSolver : Driven<SpectralDiscretisation> {
  Outcome solve(const Scene& scene, const SolverOptions& opt) const;
};

// Moving loads (moving.cpp): what supports() accepts of them, and the load's rest frame.
Support moving_support(const Scene& scene, const SpectralDiscretisation& d);
Scene boosted_scene(const Scene& scene);

}  // namespace stringimpact::spectral
