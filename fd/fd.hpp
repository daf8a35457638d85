// fd/fd.hpp — explicit leapfrog finite differences on a uniform grid, the point as a moving
// mass spread over its two neighbouring nodes: the baseline most researchers write first.
//
// EQUATIONS
//   String:  u_tt − a² u_xx + h² u = −(m u0''/ρ) δ(x − l(t)),  fixed ends u = 0.
//   Point:   u(l(t), t) = u0(t) (continuity),  l'' = −u0'' ⟨u_x⟩ (physics.md).
//   Contact ends at the first zero of the contact force F = m u0''.
//
// UNKNOWNS
//   u_i^n at nodes x_i = i Δx (impact at node 0; with two ends the grid is fitted to them and
//   the point sits on a node whenever d_L/(d_L + d_R) is a ratio p/q, q ≤ 64), time levels
//   n − 1, n, n + 1; the point's u0^n, l^n; the force F^n.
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
//
// STABILITY
//   CFL ν = aΔt/Δx = 0.5 (leapfrog needs ν² + (hΔt)²/4 ≤ 1). Δx = min(aμ, a/h)/n. The point
//   must stay 3 cells from an end and slower than the wave speed: SolverError otherwise, and
//   if the state is not finite (never NaN).
//
// SUPPORTED SCENES
//   Normal impact (tangential_speed = 0) on infinite, semi-infinite and fixed–fixed strings,
//   β ≤ 1e4, ends at least 1e-3 aμ from the impact. Skew impact is refused: a point sliding
//   across cells leaves grid-scale waves near it, and they bias l'' by O(1) — measured on
//   h = 0 at 45°, V0 = 0.8a, t = 3μ: l' off by 1.2e-2 at n = 32…512 with one-sided slopes
//   through the nodes next to the point, and 7e-5 … 8e-4 (smallest at n = 128, growing
//   beyond as the waves spread past the 16 cells) with the Riemann invariants; the energy
//   balance off by 2%. That is the finding this baseline exists to show; moc fits its grid
//   to the point instead. First contact only (Outcome::contacts empty); snapshots after it
//   follow the free string, and a second contact before the last one is an error. h = 0 on
//   an infinite string: the force is 2ρa|u0'| > 0, no end is looked for.
//
// RESOLUTION AND WORK
//   n = grid cells per a·min(μ, 1/h); --tol starts at n = 16 (and 8 cells to the nearer end)
//   and doubles n. Work: cell updates, predicted as Σ over steps of the cells in the window
//   (core/numerics/budget.hpp); the limit is 2e9 a run (a few seconds here), refused before working.
//
// REFERENCES
//   Strikwerda, Finite Difference Schemes and PDEs, ch. 8 (leapfrog for the wave equation);
//   Peskin, Acta Numerica 11 (2002) 479 (spreading a point force with a discrete delta);
//   seed 000 (eqs. 1–3); physics.md.
#pragma once

#include <string_view>

#include "core/numerics/budget.hpp"
#include "core/numerics/driver.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact::fd {

struct FdDiscretisation {
  static constexpr std::string_view name = "fd";
  double cfl = 0.5;            // ν = aΔt/Δx
  double margin_cells = 8;     // cells beyond the light cone, plus margin_growth · n^{1/3}
  double margin_growth = 4;
  int slope_cells = 16;        // where the incoming Riemann invariants are read (fd.cpp)
  static SolverTraits traits();
  Support supports(const Scene& scene) const;
  int start_resolution(const Scene& scene) const;
  // The --resolution estimate's order: 1 on an infinite string, 0.5 with an end (the
  // reflections cross the grid: see ORDER).
  double halving_order(const Scene& scene) const { return scene.string.infinite() ? 1.0 : 0.5; }
  WorkModel work_model(const Scene& scene) const;
  RunResult run(const Scene& scene, int n, RunObserver& obs) const;
};

using FdSolver = Driven<FdDiscretisation>;

}  // namespace stringimpact::fd
