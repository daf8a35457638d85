// characteristics/moc.hpp — method of characteristics on a grid fitted to the point.
//
// EQUATIONS
//   String, away from the point:  u_tt − a² u_xx + h² u = 0            (Klein–Gordon)
//   Point, while in contact:      u(l(t), t) = u0(t)
//                                 m u0'' = ρ (a² − l'²) [u_x]
//                                 m l''  = −m u0'' ⟨u_x⟩    (⟨u_x⟩: mean of the one-sided slopes)
//   Contact ends at the first zero of the contact force m u0''.
//   (A compliant head, [contact] law = "hertz": COMPLIANT HEAD below; any string.)
//
// UNKNOWNS AND GRID
//   Characteristic coordinates α = t + x/a, β = t − x/a turn the equation into
//   u_αβ = −(h²/4) u. The point moves on a timelike curve; at each time step t_n it
//   emits the characteristics α = α_n = t_n + l_n/a and β = β_n = t_n − l_n/a. The grid
//   is the tensor product {α_i} × {β_j}: node (i, i) is the point P_i, nodes (i, j < i)
//   lie right of it, (i < j, j) left of it, and α = 0, β = 0 are the fronts x = ∓at.
//   So the slope jump at the point, and the kinks at the fronts, lie on grid lines: every
//   cell is a rectangle in (α, β) on which u is smooth, and the error expands smoothly in
//   the step (the property Richardson extrapolation needs). Only the light cone is covered;
//   storage is the last row and column, O(N), unless snapshots are asked for.
//
// SCHEME
//   Regular cells: the diamond rule u_N = u_E + u_W − u_S − (h²/4) A B (u_E + u_W)/2.
//   The cell D_n crossed by the point (corners P_n, E, W, P_{n+1}): integrating the
//   equation over the two halves of D_n turns the jump condition into the exact identity
//     m (u0'(t_{n+1}) − u0'(t_n)) = 2ρa [u_E + u_W − u0_n − u0_{n+1} − (h²/4) ∫∫_{D_n} u],
//   i.e. the impulse on the point is the diamond rule's defect in its own cell. The
//   integral is taken by the two-triangle rule (exact for piecewise-linear u) plus
//   (h²/4) A²B²u/6 a triangle: the triangles then err like the regular cells around them
//   (the same error density), so that no Δt³ term arises from the strip of triangles along
//   the point's path (grid.cpp, point_map). The
//   incoming one-sided slopes, averaged over the step, follow from the same identity on
//   each half and give ⟨u_x⟩ at the midpoint; u0 and l advance by the trapezoidal rule.
//   The step is implicit in (u0, u0', l, l') and is solved by fixed-point iteration to
//   rounding, started from the quadratic through the last three nodes and accelerated by
//   Aitken's Δ² (3.5 evaluations a step on the default scene), and where it does not
//   contract (grazing) by bracketed regula falsi in l'(t_{n+1}). The new row's and column's dependence on the still-unknown cell sizes is
//   carried to first order by forward differentiation, then corrected.
//   Contact end: the force sequence is interpolated by a degree-7 polynomial and its zero
//   found; the state there is interpolated likewise (error O(Δt⁸), far below the scheme's).
//
// ORDER
//   Second order in Δt (moc_test measures it: MocOrder). The error expands smoothly in Δt —
//   the fitted grid keeps the kink on grid lines — and on an infinite string in even powers:
//   every piece of the step is symmetric in time, and the point's triangles carry the cells'
//   error density (SCHEME; MocOrder.NoThirdOrderTermOnAnInfiniteString fits the Δt³ term).
//   Richardson extrapolation uses the exponents 2, 4, 6, … on an infinite string (two orders
//   per level) and 2, 3, 4, … with an end (the reflections and the end cells are not clean
//   in Δt). For h = 0 the field part is exact (u_E = u_W = u0_n) and only the trapezoidal
//   error of the point remains.
//
// STABILITY
//   Characteristic marching has no CFL limit (cells follow the characteristics). The
//   resolution must resolve the support frequency: the scheme needs h Δt ≲ 1, and the
//   solver chooses Δt ≤ min(μ, 1/h, t*)/n. As l' → a the left cells shrink like (1 − l'/a);
//   the solver refuses scenes with |v2| ≥ a and stops with an error if the iteration
//   fails to converge (never NaN).
//   Limits, refused before any work (core/numerics/budget.hpp): β = 0 or 1e-9 ≤ β ≤ 1e6 (below
//   1e-9 the soft support's force sinks into the rounding; measured, moc.cpp kMinBeta), fixed ends no closer
//   than 1e-6 aμ (supports()); at most 1e10 grid-cell updates a solve (4e10 without a
//   support, where a cell costs about a quarter: grid.hpp, cell_limit) and 2e6 steps a run,
//   predicted from a lower bound of the contact's duration and, near the limit, a probe at a
//   quarter of the first level's resolution (--resolution N: the run at N/2 goes first).
//
// GRADED STEPS (infinite strings, 0 < β < 0.1)
//   On a soft support the motion has a fast phase (scale μ: u0' relaxes like e^{−t/μ}) and a
//   slow one (scale 1/h = μ/β). The regular nodes are then t_k = T(kΔσ) (StepMap): Δσ = μ/n
//   at the start, the step growing on the scale L = 4μ (dt/dσ = yW/(y + W), y = 1 + t/L) up to
//   W = 1/β times that, i.e. n steps per 1/h. The map is fixed for a solve and only Δσ halves
//   between levels, so the error still expands smoothly in Δσ (measured order 2.00 on
//   central impact at β = 1e-3; moc_graded_test) and Richardson applies as before. A contact
//   of τ* costs ~n(L ln(τ*/L) + βτ*) steps instead of nτ*/μ. L = 4μ keeps the step below ~1.4μ
//   until the fast transient has decayed below rounding (t ≈ 40μ); past that the trapezoidal
//   point step's factor (1 − Δt/2μ)/(1 + Δt/2μ) is near −1 and the transient's rounding-level
//   residue alternates from step to step. That residue, and the rounding the field carries,
//   are the floor of such runs: the end of a long contact is the zero of a force falling
//   slowly (at β = 1e-3 by 1e-9 of m V0/μ per μ), so the run measures the force's noise (its
//   sixth differences around the zero) and reports δτ = 3σ/|f'| as the floor of its estimate
//   (the levels stop there: ~4e-9 at β = 1e-3, ~4e-8 at β = 1e-5, said as "tolerance not met"
//   below). The force's noise level on graded steps is its own (100 ε 2ρa|u0|/Δt), not the
//   uniform runs' 1e-12 m V0/μ, which at grazing (φ0 = 89.99°) hid a contact's end.
//
// REFINED STEPS (strings with an end, a point sliding close to it)
//   A point sliding towards a fixed end sees its own fronts come back from the end ever
//   faster (the gap shrinks by (a − l')/(a + l') a round trip) until the slope ahead, u0 over
//   the gap, throws it back; a uniform grid must put two cells into the gap where it turns
//   (V0 = a/2 at φ0 = 80° from x0 = 0.5 on ends ∓1, β = 1: 0.0048 aμ, first resolved at 1024
//   steps per μ). Where a --tol solve's coarsest level comes within two grid cells of an end
//   (EndGapError) before any estimate, the steps are refined there and the levels start
//   again: the k-th retry adds the stretch e.t ± 0.2μ/4^k with the step 4^(k+1)× smaller
//   (StepMap::refine; edges of half that width), at most 4096×, so the refinement narrows
//   onto the turn as the gap there falls. The map is then fixed for the solve and only Δσ
//   halves between levels, as on graded steps: measured order 2.00 on a refined map
//   (moc_graded_test, MocRefinedOrder). The coarsest levels do not resolve the stretches'
//   edges, so the driver allows three levels in a row without improvement instead of two.
//   The point never reaches the end there: the segment ahead stores at least T u0²/(2 gap) of
//   the energy E, so a point can reach an end only with u0 → 0 (docs/notes/moc.md: the
//   V0 = a/2 slide at 60°–89°, its times and its agreement with uniform runs). A point that still
//   comes within two cells at 4096× ends the solve with the end-gap error.
//
// KICKED STEPS (strings with an end, a sliding point)
//   A front that comes back off a near end reaches a point sliding towards it compressed by
//   the Doppler factors of its two passages, and kicks it: the force jumps (27-fold, to 30 m
//   V0/μ, on a scene of the random family) and the slide relaxes on a time τ far below μ
//   (0.002 μ there), shorter at each round trip. Uniform steps resolve that transient only at
//   resolutions where the levels' error is no longer smooth in Δt (the landing fraction at the
//   kick enters it; measured: the raw differences of t* fell by 3.44, 3.20, 2.88 a doubling at
//   n = 4096…16384, docs/notes/moc.md). Before the levels, probes at the first level's
//   resolution find the fronts arriving in contact, and the later contacts' starts, where the
//   force jumps by more than half the forces around it and l' moves by more than 0.01a within
//   0.05 μ; each such kick gets a stretch [t − 2τ, t + 12τ] (edges τ wide) with steps R times
//   finer, R the power of 2 that puts 4 first-level steps into the force's e-folding time τ.
//   A probe that does not resolve τ (under 4 local steps) refines 8× there and measures again
//   (at most 6 probes). The map is then fixed for the solve (the stretches add to those near
//   an end), so the error expands smoothly in Δσ again: measured ratios 4.007, 4.017 at n =
//   1024…8192 on that scene (moc_bounded_test, MocBoundedKicks). A central impact (l' ≡ 0,
//   fronts on nodes) gets no stretch. On a kicked map the levels' error still carries a part
//   that is not smooth and shows only at finer levels (the raw distances' ratios wobble by up to
//   a quarter), so the estimate is at least 0.25 × the last two levels' raw distance
//   (LevelSettings::raw_floor; moc_kicked_honesty): a tight --tol there takes more levels.
//
// COMPLIANT HEAD ([contact] law = "hertz"; any string)
//   Model (physics.md, "Compliant contact"): δ = W − u0, W(t) = u(l(t), t) the string under
//   the point; F = K δ₊^p (1 + α δ′)₊; m u0'' = F; the string carries the point force F at
//   l(t), ρ(a² − l'²)[u_x] = F, and stays continuous there (its value W at the point node is
//   no longer u0); m l'' = −F ū_x. The contact starts with F = 0 and ends at the first zero
//   of F (δ = 0, or 1 + αδ′ = 0).
//   Step (grid.cpp, point_map_compliant): the node's string value Zs and the head's u0 are
//   separate unknowns. The diamond defect of D_n is the impulse on the string,
//   2ρa [u_E + u_W − W_n − Zs − (h²/4)∫∫u] = I (the rigid identity with the string's node
//   values), the head takes it, m Δu0' = I, and I = Δt F(δ_{n+½}, δ′_{n+½}) with
//   δ_{n+½} = (W_n + Zs)/2 − (u0_n + u0_{n+1})/2, δ′_{n+½} = (Zs − W_n)/Δt − (u0'_n +
//   u0'_{n+1})/2 (implicit midpoint: the step stays symmetric in time). Everything but the
//   force law is linear in I: one scalar root a step (bracketed Newton, head_impulse), inside
//   the same fixed-point iteration in l'(t_{n+1}); ū_x as in the rigid step with the string's
//   velocity along the path, (Zs − W_n)/Δt. For h = 0 the field part is exact and the step is
//   the implicit midpoint rule on the head's ODE.
//   End: the zero of the indicator δ(1 + αδ′) at the mid-steps (smooth, a simple zero where F
//   vanishes, unlike F ~ (t* − t)^p), on the one-sided degree-7 extrapolant of the samples
//   before it; the state there one-sided from the nodes before it (the step past the zero is
//   taken without force). max_force, max_compression: the largest samples refined on the
//   interpolant around them; energy_lost: Σ Δt K δ^p α δ′² at the mid-steps, extrapolated to
//   t*; a --tol solve extrapolates the three over (at most four of) the answer's levels, as
//   integral does (not covered by the error estimate). The energy balance adds K δ^(p+1)/(p+1)
//   at the node and the loss so far (exact to rounding for h = 0, p = 1, α = 0: the implicit
//   midpoint conserves it); its residuals at the end come from the (at most three) nodes
//   before the zero with δ > 0 (the node past it has its potential cut to 0 after a step with
//   force), extrapolated over the levels as for the rigid point; trace.compression is δ at the
//   nodes and trace.string_energy the string's own (the staircase).
//   Order: 2. The smooth part of the error expands in Δt², Δt⁴, …; a non-integer p makes
//   F ~ (v1 t)^p at the start, which adds the powers k p + 1 + j (the Richardson exponents,
//   as integral's compliant path). Measured: MocCompliant.ConvergesAtSecondOrder (p = 2,
//   default scene, K = 100: the differences of t*, u0', l' at n = 32, 64, 128 give orders
//   2.001, 2.001, 2.004).
//   Fitted end (non-integer p): F ~ (t* − t)^p at the end too, so the nodes' error there is
//   Δt^(p+1) Φ(θ), θ the end's offset from the last node: irregular in Δt (default scene,
//   p = 1.5, uniform steps: ratios of the t* errors a doubling 3.53, 3.69, 4.00, 3.76, 3.91;
//   Richardson stalled at an estimate of 6e-5). A --tol solve therefore puts a node on the end:
//   the map's step is σ(t_ref)/(k n), k the whole number of μ nearest σ(t_ref), t_ref from two
//   probes (n0, 2 n0; order 2) and, after the levels, from their answer where it lies more than
//   1e-3 of a step from t_ref (the levels are then run again, at most three times; moc.cpp,
//   probe_end, refit_end). With the end on a node the ratios are 3.51, 3.69, 3.80, 3.86, 3.91
//   (the Δt^2.5 term, regular) and --tol 1e-8 gives 8.9e-11 (estimate 3.5e-10). --resolution
//   steps uniformly (its step-halving estimate covers the irregular term only roughly).
//   Stability: the point step is implicit in I (any K): none measured beyond the rigid
//   step's; the first level resolves the head's time scale δ_m/v1 with 8 steps (δ_m =
//   ((p+1) m v1²/(2K))^(1/(p+1))), as integral. Measured against integral (default scene
//   unless said, --tol 1e-6/1e-7, agreement within both estimates): K = 0.05 … 1e6 (K = 1e6:
//   5200 steps per μ, 13 s; the cost grows like K^(2/(p+1)) through that first level), p = 1
//   … 10, α up to 5, φ0 = 85° (l' → 0.94a; the fixed point still contracts), β = 0.01 on
//   graded steps (p = 3.5), h = 0. A --tol solve with a compliant head reports twice the
//   table's estimate (settings(): the dense exponents of a non-integer p; φ0 = 85° at --tol
//   1e-8 had the table's 4.3e-9 against an error of 4.9e-9).
//   Strings with an end (bounded, semi-infinite). The grid, its ends and its kinks are the
//   rigid point's (FIXED ENDS); what differs is what a kink does at the head. The rigid point
//   is a constraint u = u0: it reflects a kink (same order, other family) and passes it one
//   order smoother. Through a compliant head the string is continuous and only carries the
//   point force F(δ, δ′), continuous in time while α = 0: a jump in ∂ⁿu arriving passes
//   through unchanged (same family, same order; in the h = 0 picture the head does not see it
//   at the instant), and the force, whose derivative jumps with δ′ (W′ jumps, W the string
//   under the head), emits a line one order smoother into both families; with damping
//   (α > 0) F jumps with δ′ and the emitted lines keep the order (grid.cpp, arrive_kinks).
//   The steps land on the incoming kinks as for the rigid point (the cell D_n is then smooth
//   and point_map_compliant needs nothing new); the node is a break of the point's history
//   (the indicator δ(1 + αδ′) kinks there, or jumps with α > 0), so the end's extrapolant
//   uses the piece after it, and a zero of the indicator in the half step past a front is
//   the linear one from the node's δ (compliant_zero). No decision at a front (the rigid
//   point's "the force jumps below zero as the front arrives"): the force does not jump
//   for α = 0, and no kick stretches (KICKED STEPS): the force does not jump there.
//   Repeated contacts (REPEATED CONTACTS): the head that leaves with F = 0 flies freely; a
//   new contact starts where the string rises to it (δ = 0: the gap's crossing, as for the
//   rigid point, but the head keeps its own u0 and the force starts from 0), and ends at the
//   indicator's zero as the first does (rewinding to the node before it). Measured against
//   analytic's delay ODE (seed 001's scene, K = 100, t_max = 30; the worst of start, end
//   (relative to the end) and u0' of each contact; estimate): p = 1, m = 0.1 (second
//   contact 2.034–2.106): 3.7e-9 (est 1.3e-8) at --tol 1e-6, 2.7e-10 (2.2e-9) at 1e-8;
//   p = 1, m = 3 (4.069–4.555): 1.1e-8 (2.3e-7), 2.4e-10 (9.7e-10); p = 1.5, m = 3
//   (4.181–4.752): 2.4e-7 (2.3e-6) at 1e-4, 1.1e-8 (8.3e-8) at 1e-6, 4.4e-11 (5.8e-11) at
//   1e-8 (17 s: every level follows both contacts); every first contact within its estimate
//   (MocCompliantBounded.FollowsTheRepeatedContacts). Skew, off-centre (ends −1, 1.5, x0 =
//   0.2, φ0 = 30°, β = 1, p = 1.5; contacts 0–3.017 and 3.153–3.580): --tol 1e-5 / 1e-6
//   against 1e-8: first t* 3.2e-7 / 8.1e-10 (est 6.6e-6 / 2.1e-8), second end 1.2e-7 /
//   1.4e-9 (est 6.7e-7 / 7.3e-9).
//   Steps: as the rigid point's on a bounded string (Δt divides 2d/a, doubling levels); the
//   end t* is not fitted to a node (that would put the reflections between nodes): with a
//   non-integer p its Δt^(p+1) Φ(θ) term stays irregular in Δt, and the estimate carries
//   safety 4 instead of 2 there (settings()). Richardson exponents: the compliant ones plus
//   every whole power (as the rigid bounded point: the end cells, the reflections).
//   Order 2, measured: central on a support (ends ∓1, h = 1, m = 1, K = 100, p = 2, t* = 2.55:
//   the reflections arrive at t = 2) orders of t* 2.014, u0' 2.001 at n = 32…128
//   (MocCompliantBounded.ConvergesAtSecondOrderThroughTheReflections); skew φ0 = 30° (β = 1,
//   p = 2; the head slides, the reflections land between regular nodes) 1.845, 1.983, 1.993,
//   1.987, 2.000, 2.000 a doubling from n = 32 (u0': 2.142, 2.021, 2.006, …; from n = 64 in
//   the test); p = 1.5 (h = 1) the raw t* orders 1.31, 1.76, 2.08, 1.94 (the end's term),
//   u0' 1.96, 1.99, 2.02, 2.00.
//   Measured against analytic's delay ODE (h = 0, central, ends ∓1, K = 100; relative error of
//   t*, error of u0'(t*)/V0; estimate): p = 1.5, m = 1 (t* = 2.678, after the reflections):
//   --tol 1e-4: 2.0e-7, 7.3e-8, est 2.6e-5; 1e-6: 8.2e-9, 4.7e-9, est 4.5e-8; 1e-8: 1.4e-10,
//   2.5e-11, est 4.3e-9. p = 1.5, m = 0.3 (t* = 0.584, before them): 3.4e-7 / 1.4e-8 / 4.7e-10,
//   est 7.5e-6 / 1.2e-7 / 7.3e-9. p = 1 (m = 1, 0.3): ≤ 1.2e-12 at every --tol, est ≥ 3.7e-11.
//   With damping α = 0.3 (p = 1.5, m = 1): 6.4e-9 at --tol 1e-4 and 1e-6 (est 1.2e-8); at
//   1e-8 the levels do not converge regularly (raw t* ratios 3.67, 3.77, 4.04, 3.80, 3.94)
//   and the tolerance is not met (est 2.3e-6, error still 6.4e-9). p = 2.5, α = 0.3: ≤ 3.6e-9,
//   est ≥ 6.4e-8 (1e-4), 8.6e-12 est 1.5e-9 (1e-8). MocCompliantBounded.MatchesTheDelayOdeAtH0.
//   Off-centre (x0 = 0.3): the head slides (l'' = −F ū_x/m, ū_x ≠ 0 once the near end's
//   reflection is back), which analytic's (and fd's) image ODE leaves out (they pin the head
//   at x0): moc differs from them by 7e-3 in t* (p = 1.5, m = 1; l'(t*) = −0.26). With the
//   slide switched off (a local diagnostic build) moc matched analytic there to 1.1e-10
//   (p = 1.5, --tol 1e-8) and 2.3e-13 (p = 1). With the slide: self-convergence, --tol 1e-6
//   against 1e-10: 6.9e-9 in t* (est 8.9e-7), 1e-8: 2.1e-10 (est 1.7e-9); 1e-10 itself is not
//   met (est 5.9e-9 at 12288 steps per μ).
//   h = 1 (central, ends ∓1, m = 1, K = 100, p = 1.5) against fd at --tol 1e-6 (estimate
//   3.7e-7): 5.9e-9 in t*, 1.6e-8 in u0'; moc's --tol 1e-4 / 1e-6 against its 1e-8: 1.9e-7 /
//   5.4e-9 in t*, 5.9e-8 / 3.5e-9 in u0' (est 6.5e-6 / 4.2e-7); --tol 1e-8 costs 5e9 cells
//   (13 s), and 1e-10 is not met (the work limit; est 5.7e-9).
//   Skew (φ0 = 30°, β = 1, ends ∓1, K = 100, p = 1.5; t* = 3.009, slide 0.355): --tol 1e-4 /
//   1e-6 against 1e-8: t* 1.3e-6 / 6.9e-9, l' 1.4e-6 / 3.4e-9 (est 3.9e-5 / 8.5e-7; 1e-8:
//   est 1.9e-9); energy drift (the best level's run, not extrapolated) 4.1e-5, 6.4e-7, 4.0e-8
//   (second order); no second contact (contacts_complete).
//   Not measured: an end closer than the head's compression time, grazing heads near an end.
//
// SUPPORTED SCENES
//   Infinite, semi-infinite and bounded strings (fixed ends), any h ≥ 0, any impact angle
//   with |v2| < a (|v2| ≤ 0.9a with an end), any impact position between the ends; a
//   compliant head on all of them, with its repeated contacts on a string with an end
//   (COMPLIANT HEAD). A guided point (impactor.path = "prescribed") with v2 = 0, rigid or
//   compliant: the point map keeps l′ = 0 (the guide takes the tangential force, and does no
//   work). Moving loads on an infinite string below the wave speed, and the massless force
//   above it; on a string with one or two fixed ends the guided loads below the wave speed
//   (|v2| ≤ 0.9a): the massless force, to t_max or to the end it reaches (end_reason
//   "left_span"), the rigid mass with or without weight (held, or free to lift off) and the held
//   moving oscillator, these two only to a t_max before they reach an end (MOVING LOADS).
//
// MOVING LOADS (issue 28; physics.md "Moving loads"; infinite string, |v2| < a; a massless
//   force also |v2| > a; guided loads with fixed ends below, "With fixed ends")
//   Keys: a guided point moving at v2 ≠ 0 (impactor.path = "prescribed": l = x0 + v2 t, l′ ≡ v2,
//   the guide takes the tangential force G = F ū_x and works at G v2); a constant force P on
//   the point (impactor.force: m u0″ = F − P, F the string's force on it); a massless moving
//   force (impactor.mass = 0: the string carries F = P at l(t), u0 := u(l(t), t)); a held
//   contact (contact.hold: no lift-off, F may pull, the run goes to t_max; with a compliant head
//   only the linear spring, p = 1, α = 0, F = K δ for either sign: the moving oscillator).
//   P and hold also apply to a free path (m l″ = −F ū_x with the string's F).
//   Step: the grid and the cell are the rigid (or compliant) point's; only the point's equation
//   changes. Rigid: m Δu0′ = 2ρa [defect] − P Δt. Massless: the defect identity with the
//   impulse fixed, 2ρa (X − cc U) = P Δt, gives U directly (the field part is exact for h = 0:
//   u0 = −P t/(2ρa) to rounding); u0′ at the nodes, which no equation gives there, is the
//   extrapolant (≤ cubic) of the symmetric mid-step differences (U_{n+1} − U_n)/Δt, started
//   from u0′(0+) = −P/(2ρa) (a recursion through the trapezoidal rule would carry a (−1)^n mode).
//   Compliant: m Δu0′ = I − P Δt in the implicit-midpoint step (the mid-step δ, δ′ shift by
//   P Δt²/(4m), P Δt/(2m)); a held spring's impulse is the linear root I = Δt K dA/(1 + Δt K dB).
//   The error still expands in Δt², Δt⁴, … (measured: the massless force at h = 1, v = 0.5,
//   orders 2.000, 2.000, 2.000 at n = 32…128; moc_moving_test).
//   Time unit: μ = m/(2ρa) for a mass, the scene's time_unit() (1/h, or 1) for a massless
//   force; the driver's speed scale is Scene::speed_scale() = max(V0, P/(2ρa)), which also
//   replaces V0 in the point iteration's convergence tests (equal to V0 without a force).
//   Record: min_force, max_force (the rigid point's and the massless force's too) and
//   max_deflection (the signed u(l(t), t) of largest magnitude) are the samples of each level
//   (the force at the mid-steps with F(0+) = 2ρa v1, P or 0 and the value at the end; u at the
//   nodes), the largest refined on their interpolant, extrapolated over (at most four of) the
//   answer's levels as the compliant head's extremes (not covered by the estimate);
//   steady_state_deflection is core's moving_load_steady_deflection. A lift-off's min_force
//   is 0 (the samples before the zero). restitution: core's (0 when V0 = 0).
//   Energy: for a moving load energy_drift is (E_string + E_point + K δ²/2 (a compliant head)
//   − E0 − W)/E_s with W = −P (u0(t) − u0(0)) + v2 Σ I_s ū_x the work of P and of the guide
//   (I_s the string's impulse on the point over a step, ū_x the step's mean slope; massless:
//   this is −P ∫ ū_t dt, the power delivered to the string) and E_s = max(E0, |E_string| +
//   |E_point| + K δ²/2 + |W|), the largest so far over the run (with ends those terms can all
//   vanish at once: a massless force at rest, h = 0, at a whole period 2L/a); wave_momentum_drift likewise subtracts the guide's impulse
//   Σ I_s ū_x. Both are second order (moc_moving_test) and never NaN. A held contact (and a
//   massless force) has no end, so a --tol solve reports the largest residual of the answer's
//   level over the run (not extrapolated): ~1e-5 at --tol 1e-6 on the default string.
//   u0′ of a massless force at t_max is the derivative of u0's degree-7 interpolant there (the
//   run goes four steps past t_max), not the nodes' extrapolant: that one carries one-sided
//   Δt⁴, Δt⁵, … terms the even exponents do not model (7× the estimate at h t = 100). Even so a
//   four-level table's estimate fell to half the error (1.2e-10 against 5.8e-11 at v = 0.5,
//   h t = 100): a massless force's estimate carries a safety of 3, the other moving loads' 2
//   (settings()).
//   Measured (moc_moving_test, --tol 1e-6 unless said; every error within the estimate, each
//   solve under 0.06 s): the massless force against validation/exact/moving_load.hpp (u0 and
//   u0′ = −(P/2ρa) J0(hγt)) at v/a = 0.2, 0.5, 0.9 and h t_max = 1, 10, 100: errors 7e-13 …
//   1.9e-10 (estimates 1.7e-12 … 1.2e-8; the narrowest 1.20e-10 against 1.73e-10);
//   the guided mass at v = 0.3, 0.6, 0.9 (β = 1, --tol 1e-8) equals the central impact at β γ
//   to 1e-12 and analytic's central_impact_end(βγ) to 1.3e-10 in t* (estimate 2e-9); the
//   weighted mass at h = 0 against the closed form to 3e-15; the moving oscillator at h = 0
//   against Boost.Odeint to 1e-14; on a support (β = 1, v = 0.5, t_max = 20) the weighted mass
//   set down and held, the weighted mass free to lift off and the oscillator (K = 10) against
//   moc at --tol 1e-10: 7.5e-11, 3.6e-10, 2.5e-12 (estimates 2.1e-8, 3.8e-9, 3.5e-10).
//   Refused (supports()): a prescribed path at or above the wave speed (no fitted grid: the load
//   outruns its characteristics), except the massless force above it on an infinite string
//   (below); with a fixed end what "With fixed ends" lists. v = a is resonant (refused by the
//   scene's validation).
//
//   With fixed ends (guided loads, |v2| ≤ 0.9a; moc_moving_bounded_test). The grid, the ends'
//   cells and the kinks are the bounded rigid point's (FIXED ENDS); the reflections reach the
//   load between regular nodes and the steps land on them. A massless force is transparent: a
//   kink reaching it passes on unchanged (same family and order; F = P emits nothing), and its
//   u0′ extrapolant restarts after it; a rigid mass reflects it (and passes it one order
//   smoother), a held head passes it and emits one order smoother (COMPLIANT HEAD). A front
//   reaching a held contact never ends it. A weight acts in flight too (m u0″ = −P, exact), and
//   a weighted point in flight is never "unable to come back" (no_further_contact). No kick
//   stretches on a guided point (l′ fixed).
//   Reaching an end (t_e = d/|v2|, d its distance). The gap between the load and the end, 2(d −
//   l)/a in β, shrinks by 2|v|/(a − |v|) cells a step and the ends' cells need two nodes inside,
//   so the run stops at the last node that leaves kReachCells = 6 cells there (t_e − t ≈ 3(a −
//   |v|)/|v| Δt, grid.hpp) and the state at t_e comes from that node's smooth piece (degree ≤ 7
//   on every k-th node, k putting the spacing at about half the distance left): for a massless
//   force u0(t_e) = 0 exactly (u = 0 at the end) and u0′ is the derivative of the interpolant
//   through the nodes and (t_e, 0); t_e, l = d, l′ = v2 exact; ended true, end_reason
//   "left_span" (like analytic's run_moving_force_ends); max/min_force = P. The first level
//   keeps that last stretch within kReachSpan = 0.04 time units (n ≥ 6(a − |v|)/(0.08|v|) steps
//   a unit: 300 at v/a = 0.2; above it the levels were irregular: raw u0′ errors −6.1e-6,
//   2.1e-7, 5.4e-8, 1.3e-8 at n = 64…512, v = 0.2, regular from n = 256, where the stretch is
//   0.047); a t_max just before t_e keeps it within half the time left. Snapshots after t_e are refused. Measured (h = 0 and 1, v/a = 0.2, 0.5, 0.9, x0
//   = 0.2 on ends ∓1, on the right end only, towards the left end, and away from a left end
//   only; --tol 1e-6, against moving_force_deflection_ends and its derivative taken on 7 nodes
//   of the exact deflection): h = 1 errors 1.2e-12 … 4.3e-8 (estimates 1.1e-10 … 7.4e-7; the
//   narrowest 4.9e-11 against 1.1e-10, v = −0.5 to the left end, and 1.7e-8 against
//   3.5e-8); h = 0 exact to rounding (≤ 2.6e-9 at v = −0.2, estimate 7.7e-9; the others ≤ 7e-12); the raw order 1.987,
//   2.000, 2.000 (u0 at t_max = 1.5) and 1.987, 2.000, 1.991 (u0′ at the end t_e = 1.6) at n =
//   256…1024 (h = 1, v = 0.5); energy drift ≤ 4.3e-6; CLI (stringimpact run --solver moc --tol
//   1e-6) 0.01–0.72 s wall each (the slowest v = −0.2 to the left end, t_e = 6, h = 1; up to
//   2.0 s at a load average of 6 on two cores); the masses and the oscillator ≤ 0.24 s.
//   The guided rigid mass (m = 2, P = 1, h = 1, x0 = 0.2, ends ∓1; held set down at rest, or
//   free to lift off from v1 = 1) and the held oscillator (K = 10, v1 = 0.5), v = 0.2 and 0.5,
//   t_max after the near end's reflection is back (3.6, 1.44): --tol 1e-6 against --tol 1e-8
//   within the estimate (9.6e-10 … 1.7e-7, estimates 3.6e-8 … 6.0e-7); energy residual (with the
//   work of P and of the guide) ≤ 1.0e-5 and second order (raw orders 1.86 … 2.56 at n =
//   128…512; the oscillator's 2.26–2.56 irregular). At h = 0 against analytic's delay ODE
//   (reduction 5d; x0 = −0.6, v = 0.5, t_max = 2.88, --tol 1e-8): the weighted held mass and the
//   mass lifting off without a weight within 2.4e-10 and 1.1e-10. A mass with an end carries
//   three times the safety (settings(): the table's estimate had 0.64 of the error on the
//   oscillator at v = 0.5, 0.97 on the held mass at h = 0).
//   The singular case: a rigid mass reaching an end. u = 0 there, but the mass does not follow:
//   its deflection stays finite while the gap closes, so the string's slope between them and
//   its force on the mass grow like 1/ε (ε = t_e − t) and u0′ like ln(1/ε). Measured (held
//   weighted mass, v = 0.5, t_e = 1.6, --tol 1e-6 at t_max = t_e − ε, ε = 0.1, 0.03, 0.01,
//   0.003, 0.001, 3e-4): u0 = −0.3126, −0.3076, −0.3001, −0.2954, −0.2934, −0.2925; u0′ =
//   −0.044, 0.263, 0.554, 0.874, 1.166, 1.484; the force at t_max times ε 0.62, 0.56, 0.55,
//   0.50, 0.50, 0.45; the solves meet the tolerance (estimates ≤ 6.2e-7) but cost ~1/ε² (the
//   first level resolves ε: 2.8 s at ε = 0.003, 33 s at 0.001; at 3e-4 two levels only); free
//   to lift off (v1 = 1) alike, F > 0 throughout (u0 = −0.872 … −0.733, F ε 1.7 … 3). No finite
//   state at t_e: supports() refuses a rigid mass that reaches an end before t_max, and a run that comes within kReachCells cells of the end before
//   t_max stops with that reason. The held oscillator reaching an end is refused too (its
//   levels converge irregularly as the head nears the end: raw u0′ at t_e 0.0538, 0.0726,
//   0.0655, 0.0655 at n = 64…512, v = 0.5; not handled yet).
//   Refused with an end: a moving load on a free path (a weight or a held contact without the
//   guide), a compliant head not held, |v2| ≥ a, and the two reaching an end above. A later
//   contact of a lifted-off mass that reaches the end stops the list of contacts
//   (contacts_note).
//
//   Above the wave speed (a massless force, |v| > a, infinite string; supersonic.cpp). The path
//   is spacelike: ahead of the load the string is at rest, so u(l(t), t) = 0 exactly, and the
//   wake is the Mach wedge between the path and the front x − x0 = −a t sign(v). A rigid mass
//   set down at rest (impactor.normal_speed = 0, held or not) is the same run: continuity pins
//   it to u0 = 0, so u0″ = 0 and F = P (its wake equals the force's, moc_supersonic_test); one
//   with a normal speed (an impulse at t = 0 the attached contact has no law for) and the
//   compliant head (the supersonic oscillator) are refused. The jump
//   ρ(a² − v²)[u_x] = P (the string ρu_tt − Tu_xx + ku = −P δ(x − l(t)), [u_x] = right − left)
//   gives the Cauchy data just behind the load: u = 0, u_x = sign(v) P/(ρ(v² − a²)),
//   u_t = −v u_x; with u = 0 on the front it is a Cauchy–Goursat problem inside the wedge.
//   Grid (v > 0; v < 0 mirrored): α = t + ξ/a, β = t − ξ/a, ξ = x − x0. Region I, between the
//   path and β = 0 (the characteristic from the origin), has the nodes (i dA, −j dB),
//   0 ≤ j ≤ i, dA = (1 + v/a)Δt, dB = (v/a − 1)Δt: the path's nodes at j = i, each path cell a
//   triangle (P_i, P_{i+1}, Q) where u_Q = u_α dA − (h²/4)∫∫u exactly (u_α dA = −PΔt/(2ρa),
//   ∫∫u by the vertices' mean). The data and the grid are invariant along the path, so u there
//   is g(i − j) and the diamond cells reduce to g(d) = (2 − κ)g(d − 1) − g(d − 2), κ = h² dA
//   dB/4 (the same arithmetic, O(N) instead of N²/2 cells). Region II (β ≥ 0 up to the front
//   α = 0, where u = 0) has the nodes (i dA, j 2Δt) and the diamond cells, marched in β with
//   four rows kept. The kinks (path, β = 0, front) lie on grid lines; h = 0: u is piecewise
//   linear and the grid exact. Snapshots over [x0 − a t, x0 + v t] (v > 0): 4-point Lagrange
//   in s = α/dA + β/dB on g (region I), 4 × 4 tensor Lagrange, one-sided at the edges
//   (region II); 0 under the load, ahead and beyond the front.
//   Energy: on the null staircase through the load's node (up α = A_n, back along β = 2t_n,
//   as the subsonic grid's, exact at h = 0) against the load's work −P ∫ū_t dt, ū_t = −v u_x/2
//   the mean of the two sides: W = P² |v| t/(2ρ(v² − a²)), checked at the nodes up to
//   t_e = 2 t_max/(1 + |v|/a) (the staircase spans α ≤ A_n, and region II is computed only
//   as far as the snapshots need, α ≤ 2 t_max); energy_drift is the signed residual at t_e.
//   The trace's string_energy is W itself (exact). The wave momentum is not checked
//   (reported 0).
//   Driver: the record at t_max is exact at every level (u0 = 0, u0′ = 0, l = x0 + v t_max,
//   l′ = v; max_force = min_force = P, max_deflection 0, no steady state), so the levels stop
//   at two; the output runs (supersonic_output) halve the step from the best level's, three
//   at a time: the snapshots are Richardson-extrapolated over pairs, the finer pair's handed
//   over with the estimate |R(Δt/2, Δt/4) − R(Δt, Δt/2)|/(4 max|u|) (R's error ~Δt⁴: the
//   difference ~15× R2's error, measured down to 6.6× at v/a = 1.05; said in the method note,
//   not in the record's estimate, which is the point's), halving until it is within --tol;
//   the energy residual at t_e is extrapolated over the three (exponents 2, 4).
//   Measured (moc_supersonic_test): h = 0, v/a = 1.5, 3, −1.5: the wake against
//   moving_force_field to 1.6e-15 (scale 2.1) and energy residual below 1e-12; h = 1 (one
//   run, no extrapolation): max error over three snapshots at Δt = 0.1 … 0.0125, orders 2.012,
//   2.004, 2.000 (v = 1.5) and 2.029, 2.007, 2.002 (v = 3), the energy residual order 2;
//   --tol 1e-6 (snapshots at 0.2, 0.5, 1 × t_max; error of the handed-over wake against
//   moving_force_field over every sample, relative to max|u|, and the estimate): h t_max = 10,
//   v = 1.5: 2.6e-7 (8.0e-7); v = ±3: 1.9e-8 (7.1e-8); h t_max = 20, v = 1.05: 1.5e-8
//   (2.5e-8, the narrowest); h t_max = 40, v = 2: 6.1e-8 (2.3e-7); 0.006–0.4 s each; energy
//   residual ≤ 2.3e-11. CLI, scenes/moving_force.toml (h t_max = 40) at --tol 1e-6: 0.05–0.07
//   s without snapshots; with snapshots at 10, 20, 40: v = 1.5 0.6 s (192 steps per time unit,
//   estimate 1.8e-7), v = ±3 1.4 s (384, 1.2e-7), v = 1.05 2.5 s (384, 8.2e-7). Past the
//   output runs' cell limit (a tenth of the solve's: h t_max ≳ 100 with snapshots) the note
//   says the wake's tolerance was not met (the record's own estimate stays the point's).
//
// FIXED ENDS
//   The grid covers only the light cone, cut at the ends: a bounded string costs what an
//   infinite one does until a reflection reaches the point. The end x = d is the line
//   α − β = 2d/a; the first node inside it on each new row comes from the boundary cell
//   whose outer corner lies on the end (u = 0) and whose old corner is interpolated along
//   the previous row (one-sided Lagrange, 6 points including the end, never across a kink).
//   Without a support (h = 0) the diamond rule then only shifts the rest of the row by that
//   node's change (N_j − W_j is the same all along it), and the row is updated so, in one
//   pass without the recurrence (grid.cpp, start_line; equal to rounding).
//   Kinks — lines carrying a jump in u_x, u_xx or u_xxx: the fronts, their reflections at
//   the ends, and what the point reflects or emits (at a separation, at a new contact) —
//   are tracked, and the step is shortened to land on each one as it reaches the point, so
//   they stay on grid lines. Δt divides 2d/a: for a point at rest (central impact) every
//   reflection arrives on a regular node and the error keeps its smooth expansion (measured
//   against the exact method of steps: 1e-12 at --tol 1e-9). When the point slides
//   (off-centre or skew impacts), a front can kick it (KICKED STEPS).
//   A force that falls to zero in the half step before a front arrives is caught by
//   extrapolating the force up to the front; a front that drives the force below zero ends
//   the contact at its arrival. Near a critical mass ratio (seed 001) the force just
//   before a front is close to zero and a single level's O(Δt²) error can flip the
//   decision "the contact ends here / goes on". The solver therefore extrapolates that
//   force over the levels, decides from the extrapolated value, and reruns the levels with
//   the decision imposed (ending at the zero of the force of the piece before the front,
//   even if it lies slightly past it on a coarse level). Measured: β1 = 1.72833218868
//   from `critical` with moc at --tol 1e-9, 9e-11 from the method of steps.
//
// REPEATED CONTACTS (bounded and semi-infinite strings; a rigid point or a compliant head)
//   After the first separation the point flies freely (the grid goes on along its path); a
//   new contact starts where the string catches up with it (the gap is interpolated from
//   the last nodes and the step redone to land on the crossing); the end of each contact is
//   located as the first one is, by rewinding to the node before the zero of the force and
//   landing on it. The run stops at t_max or when no further contact is possible: the point
//   moves away above the largest displacement the string's energy allows there,
//   u(x)² ≤ (2E_s/T)(x − x_L)(x_R − x)/(x_R − x_L) (and ≤ E_s/√(Tk) with a support), or it
//   has left the span. Every Richardson level follows all the contacts (the stopping rule
//   looks at the first); the later contacts are extrapolated over the finest levels that
//   agree on the sequence of contacts (at most six), and up to four more levels are run
//   while their estimate is above the tolerance, until two in a row improve neither on the
//   best nor on the one before (one level alone is order
//   2: measured 1.1e-6 on the second contact's start at Δt = 1/512 for β = 1; at --tol 1e-10
//   every contact within 2.2e-10 of the method of steps; docs/validation.md). On an infinite string only
//   the first contact is simulated. A later contact that a run cannot follow (the point
//   sliding onto a fixed end, or reaching the wave speed there) no longer fails the solve:
//   the first contact stands, the list of contacts stops with the reason (contacts_note) and
//   contacts_complete is false.
//   Energy (string on the null staircase cut at the ends, plus point) is checked all along;
//   the wave momentum only until a reflection reaches the staircase. A run reports the
//   largest drift it saw. A --tol solve on an infinite string reports instead the residuals
//   at the contact's end, extrapolated over (at most three of) the answer's levels: the
//   balance of the answer, not of its coarse finest level.

// RESOLUTION
//   --resolution N: N time steps per μ = m/(2ρa), no extrapolation; the error estimate
//   comes from a second run at N/2 (order 2 assumed).
//   --tol TOL: levels are added until the Richardson estimate of the relative error of the
//   contact summary is below TOL. With an end N doubles (the reflections stay on nodes); on
//   an infinite string it follows the Bulirsch sequence N0·(1, 3/2, 2, 3, 4, 6, …), which
//   reaches the same extrapolated accuracy from a finest level 1.5–2× coarser. N0, the
//   first level (moc.cpp, first_level): on the infinite string 5 steps in the scene's
//   shortest time scale (μ, 1/h, the stiff support's contact π/(h√β)) below β = 100, 2.5
//   in 1/h above it (rounded up to even); with an end, a compliant head or a moving load 8
//   below β = 100, 4 in 1/h up to β = 1000, and 2 above for all (with an end also 8 in the
//   time to reach it). The rate estimate needs four levels: from 8 steps they ran further
//   than the tolerance asked.
//   Where later levels stop helping (rounding),
//   the best level is kept, and its estimate is raised to its distance from the last level
//   run (less that level's own floor) when they disagree (core/numerics/levels.hpp).
//
// CODE
//   grid.cpp: one run at a fixed Δt, the class MocGrid. Its data are the grid along the
//   point's path (the nodes' α, β and cell widths, the point's history) and the state a
//   rewind restores (GridState: the last row and column, the point, the kinks in flight,
//   the contact's bookkeeping, the snapshot slices); a checkpoint is a copy of that state
//   plus the node count and the trace's length, one per node for the last 10 nodes. A
//   step runs its phases in order: choose the step (a regular node, an event time, or
//   landing on an incoming kink), advance the row and the column, the implicit point step,
//   commit the new node, the kinks arriving at the point, the balance and the trace, the
//   snapshots, then the events (separation, end of contact by rewinding to its zero,
//   re-contact).
//   moc.cpp: MocSolver. --resolution runs N/2 then N (solve_at_resolution); --tol
//   (ToleranceSolve) sizes and probes the first level, refines the steps after the kicks
//   (refine_after_fronts), runs the Richardson levels, redecides
//   the fronts near a critical mass ratio from the extrapolated force and reruns, extends
//   the later contacts' levels, reruns the best level for the trace and snapshots, and
//   extrapolates the end's balance residuals (infinite string).
//   characteristics/tests/bitwise_check.sh REF NEW compares two builds' outputs byte for
//   byte (for refactors that must not change a digit).
//
// REFERENCES
//   Seed 000 (eqs. 1–3); physics.md (jump conditions, fitted grids); Lousto,
//   gr-qc/0503001; Haas, arXiv:0704.0797 (characteristic schemes with moving sources).
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/contact.hpp"
#include "core/numerics/driver.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact::characteristics {

// A front (a reflection) reaching the point during the first contact: the force just
// before it (extrapolated from the piece that ends there) and whether the run ended there.
struct FrontArrival {
  double t = 0, force_before = 0;
  bool ended = false;
};

// The regular nodes of a run: t_k = T(k Δσ). Uniform (growth_length = 0): t_k = k Δσ.
// Graded: the step grows from Δσ (it resolves μ, the fast phase) to max_ratio·Δσ (the slow
// phase of a soft support, scale 1/h), through the smooth map
//   ln y + (y − 1)/W = σ/L,   y = 1 + t/L,   so dt/dσ = yW/(y + W),
// L = growth_length, W = max_ratio (W = ∞: geometric growth). The map is the same at every
// level (only Δσ changes), so the error still expands smoothly in Δσ and Richardson applies.
//
// Refined (a string with an end, where the point slides close to it): the step shrinks by the
// factor R over stretches [t1, t2] of time, with smooth edges of width s,
//   dσ/dt = 1 + Σ (R − 1) p(t),   p(t) = (erf((t − t1)/s) − erf((t − t2)/s))/2,
// fixed for a solve like the graded map (ToleranceSolve places the stretches where the
// coarsest level came within two cells of an end). Graded and refined maps are exclusive.
struct Refinement {
  double t1 = 0, t2 = 0, s = 1, R = 1;
};
struct StepMap {
  double dt = 0;             // Δσ
  double growth_length = 0;  // L (scene time); 0: uniform steps
  double max_ratio = 1;      // W
  std::vector<Refinement> refine;
  bool graded() const { return growth_length > 0; }
  bool refined() const { return !refine.empty(); }
  // The largest dσ/dt of the refined map, 1 + Σ (R − 1) (where every stretch overlaps).
  double peak_refinement() const;
  double time(double k) const;    // T(k Δσ)
  double index(double t) const;   // T⁻¹(t)/Δσ (fractional)
  double step_at(double t) const; // the local step, (dt/dσ) Δσ
};

// A run whose point came within two grid cells of an end at time t, after `cells` grid-cell
// updates: a finer grid near t may resolve the gap where the point turns (ToleranceSolve
// refines the steps there, and counts the cells in the solve's cost).
class EndGapError : public SolverError {
 public:
  EndGapError(const std::string& what, double t_, long long cells_)
      : SolverError(what), t(t_), cells(cells_) {}
  double t;
  long long cells;
};

// One run on one grid: Δt fixed. The building block the solver extrapolates.
struct MocRun {
  bool ended = false;
  PointState end;          // state at the contact end (interpolated) or at t_max
  double energy_drift = 0, wave_momentum_drift = 0;  // max over the run's balance checks
  // The balance residuals at the first contact's end, signed and relative (NaN if not found):
  // smooth in Δt like the answer, so a --tol solve extrapolates them over its levels.
  double end_energy_residual = std::numeric_limits<double>::quiet_NaN();
  double end_momentum_residual = std::numeric_limits<double>::quiet_NaN();
  long long cells = 0;     // grid-cell updates
  int event_class = 0;     // breaks (wave fronts reaching the point) before the first end
  double end_rounding = 0; // the rounding floor of the first end's time (relative)
  std::vector<FrontArrival> fronts;     // during the first contact
  std::vector<double> arrivals;         // times of the fronts reaching the point in any contact
                                        // that did not end it
  std::vector<ContactRecord> contacts;  // every contact simulated
  bool contacts_complete = false;       // bounded string: no further contact, or t_max
  std::string later_failure;  // why a contact after the first could not be followed (if so)
  // A compliant head: the largest force and compression over the first contact (refined on
  // the interpolant around the largest samples) and the damping's loss at its end (0 rigid).
  double max_force = 0, max_compression = 0, energy_lost = 0;
  // A moving load (Scene::moving_load): the smallest force over the first contact (the
  // largest is max_force) and the string under the load of largest magnitude, signed (both
  // from the nodes' and mid-steps' samples; MOVING LOADS).
  double min_force = 0, max_deflection = 0;
  // A guided load that reached a fixed end before t_max (MOVING LOADS, "With fixed ends"): the
  // run stopped there, `end` is the state at that time (ended is true; end_reason "left_span").
  bool left_span = false;
  Trace trace;             // filled if asked
  std::vector<Snapshot> snapshots;
};

// Run the fitted-grid scheme with time step dt. Throws SolverError if it cannot.
// first_contact_only: stop at the end of the first contact even on a bounded string.
// decide: per front reaching the point in the first contact, −1 (or absent) to decide from
// this run's force whether the contact ends as it arrives, 0 to go on, 1 to end there.
// max_cells: the run stops with SolverError past this many grid-cell updates (its budget; 0:
// the scene's, cell_limit in grid.hpp).
MocRun moc_run(const Scene& scene, double dt, bool record_trace = false,
               bool want_snapshots = false, bool first_contact_only = false,
               const std::vector<int>& decide = {}, double max_cells = 0);
// The same on the regular nodes of `steps` (a graded grid).
MocRun moc_run(const Scene& scene, const StepMap& steps, bool record_trace = false,
               bool want_snapshots = false, bool first_contact_only = false,
               const std::vector<int>& decide = {}, double max_cells = 0);

// A --tol or --resolution solve's state between the driver's runs (moc.cpp: MocState).
class MocState;
class MocContext {
 public:
  MocContext(const Scene& scene, const SolverOptions& opt, LevelSettings& set);
  ~MocContext();
  MocContext(MocContext&&) noexcept;
  RunResult run(const RunRequest& req);
  WorkModel work_model() const;
  void preflight();
  void begin_levels();
  bool retry(const SolverError& e, LevelSettings& set);
  long long retry_work();
  bool revise(const LevelSummary& sum);
  std::optional<double> side_estimate(int n);
  void side_accept(const RunResult& r);
  void finish(const LevelSummary* sum, Outcome& o);
  std::string method_note() const;

 private:
  std::unique_ptr<MocState> s_;
};

// The discretisation the driver runs (core/numerics/driver.hpp).
struct MocDiscretisation {
  static constexpr std::string_view name = "moc";
  static SolverTraits traits();
  Support supports(const Scene& scene) const;
  int start_resolution(const Scene& scene) const;
  WorkModel work_model(const Scene& scene) const;
  DriverSettings settings(const Scene& scene, const SolverOptions& opt) const;
  MocContext prepare(const Scene& scene, const SolverOptions& opt, DriverSettings& s) const;
};

using MocSolver = Driven<MocDiscretisation>;

}  // namespace stringimpact::characteristics
