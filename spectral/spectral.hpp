// spectral/spectral.hpp — Fourier modes on a periodic box, exact Klein–Gordon dispersion,
// the point coupled through continuity, and the kink under the point subtracted.
//
// EQUATIONS
//   String:  ρ (u_tt − a² u_xx + h² u) = −F(t) δ(x − l(t)),  F = m u0''  (contact force)
//   Point:   u(l(t), t) = u0(t)                              (continuity; determines F)
//            l'' = −u0'' ⟨u_x⟩     (⟨u_x⟩: mean of the one-sided slopes, physics.md)
//   Contact ends at the first zero of F.
//
// UNKNOWNS
//   The coefficients û_n(t), û_n'(t), n = 0 … M/2, of u = Σ û_n e^{i k_n x}, k_n = 2πn/L, on
//   the periodic box [x0 − L/2, x0 + L/2]; the point (u0, u0', l, l'); F and l'' at the
//   time nodes t_j = j Δt.
//
// SCHEME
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
// ORDER
//   In M (measured, spectral_tests SpectralOrder, h = 0 at 30°, M = 256 … 2048): without the
//   correction l' (through ⟨u_x⟩) converges like 1/M (order 0.91 … 0.97) and u0 at order
//   < 2; with it u0 and l' converge at order 3.0 (the next uncorrected jumps, u_xxx at the
//   point and u_xxx at the fronts). Central impacts (β = 100, 1, 0.1) converge at ~3rd order
//   in τ* and K; the energy and momentum balances at 3rd order. Time discretisation error
//   O(Δt⁴) ~ O(M⁻⁴). --tol extrapolates over M, 2M, 4M, … with exponents 2, 3, 4, …
//   (conservative: the leading term is M⁻³).
//
// STABILITY
//   None needed for the modes (exact propagators). The coupling of the point to the
//   truncated series is weakly damped at the cut-off frequency: with the phase bound 1.5
//   instead of 4 it grows (measured), at 3 it rings at ~1e-4 of the force (β = 1, M = 1024),
//   at 4 it stays at ~1e-8. (The same holds without the correction, which is stable at 4.)
//   The implicit point step is an iteration on l'' that contracts like Δt²; it stops with
//   SolverError if it does not converge. As |l'| → a the factor a² − l'² → 0: refused at
//   |v2| ≥ a, SolverError if reached.
//
// SUPPORTED SCENES
//   Infinite string, any h ≥ 0, with |v2|/a ≤ 0.9 and β |v2|/a ≤ 60. Refused with the reason
//   (measured, --tol 1e-6 vs moc, V0 = a): |v2|/a = 0.94 (φ0 = 70°) fails at once at β = 0.1
//   and 1 ("reached the wave speed") and at β = 10 is off by 1.3e-6 in τ* (5× its
//   estimate); β = 100 at φ0 = 45°, 70°, 85° fails ("the implicit point step did not
//   converge") after 10–25 s, while β = 100 at 30° (β |v2|/a = 50), β = 30 at 30°, β = 10 at
//   60° agree with moc to 1e-7. Bounded strings are refused (a sine basis comes with a later
//   issue).
//   Accepted but slow: convergence in M is irregular at larger angles with a soft support —
//   β = 1 at 55° needs M = 32768 (~30 s) for --tol 1e-6 (τ* correct to 4e-8); β = 0.1 at 30°
//   ~40 s (τ* relative error 2.8e-7), at 45° over a minute. The default scene (β = 1, 45°)
//   takes ~4 s (M = 8192, τ* within 1.3e-7 of moc).
//
// RESOLUTION
//   --resolution M: M Fourier modes (M/2 + 1 complex coefficients) on the box sized for the
//   contact; Δt = 4/(ω_max + a k_max), k_max = πM/L (also ≤ μ/8 and ≤ H/48). The error
//   estimate compares with M/2. --tol TOL: M0, 2M0, 4M0, … (M0 resolves μ a and a/h with 8
//   points) until the extrapolated estimate is below TOL.
//   FFTW wisdom is loaded from and saved to $STRINGIMPACT_FFTW_WISDOM if set.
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
  int modes = 256;              // M: Fourier modes in the box (even)
  double horizon = 0;           // H: box sized so the light cone fits until t = H
  bool kink_correction = true;  // subtract the known kinks (off: plain Fourier series)
  bool record_trace = false;
  bool want_snapshots = false;  // scene.output.snapshot_times
};

struct SpectralRun {
  bool ended = false;
  bool box_exceeded = false;  // stopped at the horizon before the contact ended (< t_max)
  PointState end;             // at the contact end (interpolated) or at t_max
  double energy_drift = 0, wave_momentum_drift = 0;
  double box_length = 0, dt = 0;
  long long steps = 0;
  long long work = 0;  // mode updates (modes × steps × iterations)
  Trace trace;
  std::vector<Snapshot> snapshots;
};

// Throws SolverError if it cannot (work limit, divergence, |l'| → a).
SpectralRun spectral_run(const Scene& scene, const SpectralSettings& settings);

// The periodic kink function with unit jump of its (p−1)-th derivative at 0 (p = 2: a
// slope jump), box L: Σ_{n≠0} e^{ik_n x}/(L (ik_n)^p) = −L^{p−1} B_p(frac(x/L))/p!.
// Exposed for the tests (checked against an r2c FFT of its samples).
double kink_function(int p, double x, double L);

struct SpectralSolver {
  static constexpr std::string_view name = "spectral";
  Support supports(const Scene& scene) const;
  Outcome solve(const Scene& scene, const SolverOptions& opt) const;
};

}  // namespace stringimpact::spectral
