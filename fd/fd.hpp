// fd/fd.hpp — explicit leapfrog finite differences on a uniform grid, the point as a moving
// mass spread over its two neighbouring nodes: the baseline most researchers write first.
//
// EQUATIONS
//   String:  u_tt − a² u_xx + h² u = −(F/ρ) δ(x − l(t)),  fixed ends u = 0.
//   Rigid point ([contact] law = "rigid"):  u(l(t), t) = u0(t) (continuity), F = m u0'',
//   l'' = −u0'' ⟨u_x⟩ (physics.md). Contact ends at the first zero of F.
//   Compliant head (law = "hertz", central only, l = 0; Chaigne & Askenfelt's hammer): the
//   compression δ = w − u0, w = u(0, t), the force F = K δ₊^p (1 + α δ')₊ ≥ 0, m u0'' = F,
//   u0(0) = 0, u0'(0) = −v1. Contact ends where F returns to zero: δ crosses 0, or the damping
//   lets go (1 + α δ' ≤ 0) with the layer still compressed.
//
// UNKNOWNS
//   u_i^n at nodes x_i = i Δx (impact at node 0; with two ends the grid is fitted to them and
//   the point sits on a node whenever d_L/(d_L + d_R) is a ratio p/q, q ≤ 64), time levels
//   n − 1, n, n + 1; the point's u0^n, l^n; the force F^n (a compliant head: also δ^n).
//
// SCHEME
//   u^{n+1} = 2u^n − u^{n−1} + ν² δ²u^n − (hΔt)² u^n − Δt² (m/(ρΔx)) u0''^n w(l^n), where w
//   are the linear hat weights of the point at x = l on its two nodes. u0 and l advance by
//   the same leapfrog; u0''^n is the one scalar that makes the interpolated string equal u0
//   at n + 1 (w(l^{n+1})·u^{n+1} = u0^{n+1}), solved with l^{n+1} to rounding by fixed point.
//   ⟨u_x⟩ (it moves the point only where reflections from unequal ends arrive) comes from the
//   incoming Riemann invariants u_t ± a u_x read 16 cells either side and continuity
//   u_t + l' u_x = u0' on each side. Only the light cone plus a margin (8 + 4 n^{1/3} cells
//   at step n) is updated, the window grown as the waves spread. End of contact: the zero of
//   the cubic through F at the four nodes around its first sign change; the state there by
//   cubics.
//   Compliant head (couple_head; the classic explicit hammer coupling): at step n,
//     δ^n = w·u^n − u0^n,  F^n = K (δ^n)₊^p (1 + α δ'^n)₊,  δ'^n = (δ^{n+1} − δ^{n−1})/(2Δt),
//     u^{n+1} = (leapfrog) − Δt² F^n w/(ρΔx),  u0^{n+1} = 2u0^n − u0^{n−1} + Δt² F^n/m:
//   the spring explicit, the damping centred. δ^{n+1} = δ_free − Δt² F^n (1/m + Σw²/(ρΔx)) is
//   linear in F^n, so F^n is one quotient (α = 0: no δ' at all). Between two nodes (ends in no
//   simple ratio) δ^n also takes the kink the hat interpolant misses, −θ(1 − θ)Δx F^n/T, and
//   F^n is the root of one monotone function (Illinois); the string's energy then holds
//   θ(1 − θ)Δx F²/(2T) more than the grid shows. Start: the string at rest at levels −1, 0,
//   u0^{−1} = v1Δt − K v1^p (1 + α v1) Δt^(p+2)/(m (p+1)(p+2)) (the head's Taylor step with
//   F ≈ K (v1 t)^p). The law acts whenever δ > 0, also after the first contact, so snapshots
//   after a later strike are right; the summary is the first contact's. End: the first zero of
//   δ, or of the grip 1 + α δ' (continued smoothly below zero), by the cubic through the four
//   nodes up to the end node (still the contact's smooth solution: the clamped force first
//   acts on the step after it). Figures (ContactSummary): the largest F and δ (the parabola's
//   vertex at a node's local maximum), the damping's energy ∫ K δ^p α δ'² dt (trapezoids, the
//   last interval to the end); trace.compression = δ^n, trace.string_energy without the head's
//   spring. Diagnostics: string + ½ m u0'² + K δ₊^(p+1)/(p+1) + the damping's energy.
//
// ORDER (measured, fd_test)
//   1. Central impact, β = 1, n = 32, 64, 128: u0'(t*) errors 3.95e-3, 1.99e-3, 9.97e-4. The
//   grid rings from the start (the string's velocity under the point jumps at t = 0; the
//   force at the first steps at n = 64: 1.99, 0.99, 1.73, 2.09 where it is 2.00 → 1.99) and
//   the ringing decays slowly, so t* converges unevenly (9.7e-5, 7.3e-6, 2.4e-5). Error
//   exponents for --tol: 1, 2, 3.
//   2. With fixed ends the reflections cross the grid and the order falls to ~0.5, unevenly:
//   seed 001's canonical scene (β = 1, ends ∓1), --resolution 64 … 4096, errors 1.7e-2,
//   6.0e-3, 8.9e-3, 6.0e-3, 4.5e-3, 3.7e-3, 2.4e-3 (max of t* relative and u0'). The
//   --resolution estimate assumes order 0.5 there (halving_order): at order 1 it claimed
//   3.4e-3 at 2048.
//   3. A compliant head is second order: its force starts from zero (no ringing) and the
//   reflections it sends are smooth (fd_compliant_test). The linear spring (p = 1, α = 0,
//   K = 2, ζ = 1/2) on the infinite h = 0 string against its closed form (damped oscillator,
//   t* = π/ω_d, u0'(t*) = v1 e^(−ζπ/√(1−ζ²))), n = 32, 64, 128, 256, 512:
//     u0'(t*) errors 3.53e-5, 8.59e-6, 2.09e-6, 5.38e-7, 1.31e-7 (orders 2.04, 2.04, 1.96, 2.04)
//     δ_max errors   8.72e-5, 1.96e-5, 3.64e-6, 9.03e-7, 2.16e-7
//     t* errors      7.63e-5, 5.31e-5, 6.31e-6, 2.42e-6, 5.51e-7 (t* n² 0.08 … 0.22: second
//                    order, uneven at coarse n), energy drift 8.1e-5 … 3.2e-7 (order 2.0).
//   Hertz with damping (p = 1.5, α = 0.3) against the head's ODE: t*, u0', the damping's energy
//   and the peak force at order ~2 (t* 4.5e-4 → 6.5e-6 at n = 32 → 256). Bounded strings
//   against the delay ODE of the ends' images (physics.md): ends ∓1, K = 5, p = 1.5, t* errors
//   1.9e-3, 2.4e-4, 7.1e-5, 2.0e-5; ends −1, +√3 (the point between nodes) 7.7e-4, 4.6e-4,
//   7.9e-5, 1.5e-5 (without the kink term the error there stalled, ~1e-5, not converging).
//   The declared order (traits) stays 1: --tol and --resolution estimate a compliant head
//   conservatively (seed 001's canonical string, --tol 1e-4: error 1.3e-6, estimate 8.7e-5).
//   A stiff head converges only once its spring is resolved (STABILITY), and then to the
//   rigid contact (K = 1000, p = 1, β = 1: t* 3.8868 against the rigid 3.8851, ~2/K longer).
//
// STABILITY
//   CFL ν = aΔt/Δx = 0.5 (leapfrog needs ν² + (hΔt)²/4 ≤ 1). Δx = min(aμ, a/h)/n. The point
//   must stay 3 cells from an end and slower than the wave speed: SolverError otherwise, and
//   if the state is not finite (never NaN).
//   A compliant head adds its spring between the head and the string node under it, whose
//   mass is ρΔx: the explicit coupling's number is
//     Ω² = Δt² K_lin (1/m + Σw²/(ρΔx)) ≈ ν² K_lin Δx/T,   K_lin = dF/dδ = p K δ^(p−1)(1 + α δ'),
//   bounded up front with the largest compression the energy allows (K δ_m^(p+1)/(p+1) = ½ m v1²)
//   and δ' ≤ v1. The leapfrog's largest Δt²λ is that of the string, 4ν² + (hΔt)², plus Ω²
//   (Weyl), and must stay below 4: Ω² ≤ 4(1 − ν²) − (hΔt)² = 3 suffices. Measured (K = 1e4,
//   p = 1, β = 1; Ω² ≈ K/(4n)): a linear spring that never lets go diverges from Ω² ≈ 3.4
//   (n ≤ 720) and is stable at 3.3; a contact that lets go and strikes again (chatter) pumps
//   energy into the string from Ω² ≈ 2 (run on to t = 5 μ: drift 16, 19, 8.7 at Ω² = 2.5, 2.3,
//   2.1; 3e-4 at 1.9). fd holds Ω² ≤ 0.6 · 3 = 1.8 (stable_resolution; hold_coupling_limit):
//   a resolution below it is refused with the limit (a --resolution check at N/2 too), and a
//   compression past 2 δ_m (the coupling diverged) stops the run with SolverError.
//   Stable is not resolved: where Ω ≳ 0.5 the light node bounces off a stiff head and the
//   contact ends at once (K = 1000, p = 1, β = 1: t* = 0.0084, 0.26, 2.85, 3.70, 3.858, 3.884,
//   3.8867 at n = 100 … 6400, Ω = 1.58 … 0.2). --tol starts where Ω ≤ 0.5 (start_resolution;
//   conservative for p > 1, whose spring softens as it lets go: p = 1.5 is within 0.03% from
//   Ω ≈ 1.1). So the resolution grows like K_lin: the stiff felts that "explode" in such codes.
//   Where the first contact at that start is over the work limit, supports() refuses.
//
// SUPPORTED SCENES
//   Normal impact (tangential_speed = 0) on infinite, semi-infinite and fixed–fixed strings,
//   β ≤ 1e4, ends at least 1e-3 aμ from the impact. Skew impact is refused: a point sliding
//   across cells leaves grid-scale waves near it, and they bias l'' by O(1) — measured on
//   h = 0 at 45°, V0 = 0.8a, t = 3μ: l' off by 1.2e-2 at n = 32…512 with one-sided slopes
//   through the nodes next to the point, and 7e-5 … 8e-4 (smallest at n = 128, growing
//   beyond as the waves spread past the 16 cells) with the Riemann invariants; the energy
//   balance off by 2%. That is the finding this baseline exists to show; moc fits its grid
//   to the point instead (a compliant head is refused skew impact for the same reason). First
//   contact only (Outcome::contacts empty); snapshots after it follow the free string, and a
//   second contact before the last one is an error (rigid); a compliant head keeps its law on
//   after the first contact, so later strikes are in the snapshots but not in the summary or
//   the trace (which end at the first release). h = 0 on an infinite string: the rigid force
//   is 2ρa|u0'| > 0, and the overdamped linear spring (p = 1, α = 0, ζ = √(Km)/(4ρa) ≥ 1)
//   never lets go: no end is looked for (Scene::contact_never_ends).
//   A compliant head: central, on every string above, any p in [1, 10] and α ≥ 0, unless the
//   first contact at the --tol start (Ω ≤ 0.5) is over the work limit (supports() says so,
//   with the stability limit and that start).
//
// MOVING LOADS (issue 28; Scene::moving_load)
//   A rigid mass guided on l = x0 + v2 t (impactor.path = "prescribed"), with its weight P
//   (m u0'' = F − P) and held (contact.hold) or lifting off where F = m u0'' + P reaches 0, on
//   every string above, |v2| ≤ 0.9a (held) and ≤ 0.85a (lifting off), run.t_max below 0.98 of
//   the time it reaches an end (it stays 3 cells from the end; the mass arriving there is
//   singular, docs/methods.md). l^{n+1} is given, so the one scalar u0''^n makes w(l^{n+1})·
//   u^{n+1}, less the kink the hat weights miss (θ(1 − θ)Δx F/(ρ(a² − v2²))), equal u0^{n+1}
//   (guide_point). First order, like the rest of fd (fd_moving_test): the held mass at h = 0
//   (v = a/2, closed form) has u0 errors 1.9e-3 … 2.5e-4 at n = 32 … 256, observed orders
//   1.00 ± 0.15; the lift-off against the central impact at βγ and the held mass on ends ∓1
//   against analytic's method of steps (5d) stay within the --tol 1e-3 estimate. The balance
//   laws are not checked (P and the guide do work: diagnostics.balance_checked false). The
//   record's max_force and min_force are the nodes' values and carry the crossing's force
//   oscillation (measured on ends ∓1 from −0.6, h = 0, v = a/2, --tol 1e-6: max_force 19.7
//   where the exact sup is 11.19; the deflection's extreme −1.11091 against −1.11091): read
//   them from moc or analytic.
//   Refused, with the measured reason: a massless force (the deflection under a force
//   crossing the cells oscillates at the crossing rate, so u0' does not converge: 0.09 off
//   where P/(2ρa) = 0.5 at n = 16 … 512); a lift-off above 0.85a (the crossing's force
//   oscillation dips below zero in the first steps: t* ~5 steps at v/a = 0.88 and 0.9, every
//   n); a held load above 0.9a (at 0.95 the estimate barely covers the error); a compliant
//   head (held on its node at x0); a free skew path with a moving-load key.
//
// RESOLUTION AND WORK
//   n = grid cells per a·min(μ, 1/h); --tol starts at n = 16 (and 8 cells to the nearer end;
//   a compliant head: where Ω ≤ 0.5, STABILITY) and doubles n. Work: cell updates, predicted
//   as Σ over steps of the cells in the window (core/numerics/budget.hpp); the limit is 2e9 a
//   run (a few seconds here), refused before working.
//
// REFERENCES
//   Strikwerda, Finite Difference Schemes and PDEs, ch. 8 (leapfrog for the wave equation);
//   Peskin, Acta Numerica 11 (2002) 479 (spreading a point force with a discrete delta);
//   seed 000 (eqs. 1–3); physics.md. The compliant head: Chaigne & Askenfelt, JASA 95 (1994)
//   1112 (the explicit hammer–string coupling); Hunt & Crossley, J. Appl. Mech. 42 (1975) 440
//   (the damping); Bilbao, Numerical Sound Synthesis (2009), ch. 4 and 7 (energy and the
//   stability of such couplings).
#pragma once

#include <optional>
#include <string_view>

#include "core/numerics/budget.hpp"
#include "core/numerics/driver.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact::fd {

// A compliant head's figures over the first contact (ContactSummary::max_force, …), of one run.
struct HeadSummary {
  double max_force = 0, max_compression = 0, energy_lost = 0;
};
// A moving load's extremes over the run (ContactSummary::max_force, min_force,
// max_deflection), on the nodes: not covered by the estimate.
struct MovingExtremes {
  double max_force = 0, min_force = 0, max_deflection = 0;
};

struct FdDiscretisation;

// The solve's context (core/numerics/driver.hpp): the runs are FdDiscretisation::run's; it
// keeps the last run's head figures (the driver's last run is the answer's) for the summary,
// refuses a --resolution check below the coupling's stability limit, and a --tol solve of a
// compliant head left with one level (no estimate).
class FdContext {
 public:
  FdContext(const FdDiscretisation& d, const Scene& scene, bool levels)
      : d_(d), scene_(scene), levels_(levels) {}
  RunResult run(const RunRequest& req);
  WorkModel work_model() const;
  void finish(const LevelSummary* sum, Outcome& o) const;

 private:
  const FdDiscretisation& d_;
  const Scene& scene_;
  bool levels_;  // --tol (not --resolution)
  std::optional<HeadSummary> head_;
  std::optional<MovingExtremes> moving_;
  long long last_work_ = 0;
};

struct FdDiscretisation {
  static constexpr std::string_view name = "fd";
  double cfl = 0.5;            // ν = aΔt/Δx
  double margin_cells = 8;     // cells beyond the light cone, plus margin_growth · n^{1/3}
  double margin_growth = 4;
  int slope_cells = 16;        // where the incoming Riemann invariants are read (fd.cpp)
  // A compliant head: refuse resolutions below the explicit coupling's stability limit
  // (stable_resolution). The tests turn it off to show that the limit is real.
  bool hold_coupling_limit = true;
  static SolverTraits traits();
  Support supports(const Scene& scene) const;
  int start_resolution(const Scene& scene) const;
  // The least resolution at which the explicit head–string coupling of a compliant head is
  // stable (STABILITY); 0 for the rigid contact.
  int stable_resolution(const Scene& scene) const;
  // The --resolution estimate's order: 1 on an infinite string, 0.5 with an end (the
  // reflections cross the grid: see ORDER).
  double halving_order(const Scene& scene) const { return scene.string.infinite() ? 1.0 : 0.5; }
  WorkModel work_model(const Scene& scene) const;
  RunResult run(const Scene& scene, int n, RunObserver& obs) const;
  // The same, with the compliant head's figures (left alone for the rigid contact).
  RunResult run(const Scene& scene, int n, RunObserver& obs, HeadSummary* head,
                MovingExtremes* moving = nullptr) const;
  FdContext prepare(const Scene& scene, const SolverOptions& opt, DriverSettings& s) const;
};

using FdSolver = Driven<FdDiscretisation>;

}  // namespace stringimpact::fd
