// validation/exact/moving_load.hpp — the exact field of a constant point force moving at a
// constant speed along the infinite Klein–Gordon string (issue 28, "Below the wave speed" and
// "Above the wave speed"; physics.md, the Green's function of eq. (4) of seed 000).
//
// The string ρ u_tt − T u_xx + k u = −P δ(x − x0 − v t) H(t), at rest at t = 0, a = √(T/ρ),
// h = √(k/ρ). The Green's function of a unit impulse at (0, 0) is
//   G(x, t) = (1/(2ρa)) J0(h √(t² − x²/a²)) H(t − |x|/a),
// so by Duhamel
//   u(x, t) = −(P/(2ρa)) ∫_{I(x,t)} J0(h √((t − τ)² − (ξ − vτ)²/a²)) dτ,   ξ = x − x0,
// over I(x, t) = {τ ∈ [0, t] : |ξ − vτ| < a (t − τ)}, an interval (the load's past inside the
// backward light cone of (x, t)). J0(h √q) is an entire function of q, and q is a quadratic in
// τ: the integrand is smooth on I, and Gauss–Kronrod converges geometrically.
//   - Under the load (ξ = v t), |v| < a: u = −(P/(2ρa)) ∫_0^t J0(h γ s) ds, γ = √(1 − v²/a²),
//     tending to the steady state −P/(2 √(kT) γ) as t → ∞ (h > 0; ∫_0^∞ J0 = 1).
//   - |v| > a: I is empty at the load and ahead of it: the string there is at rest, and the
//     disturbance is a wedge behind the load between the fronts x − x0 = ± a t.
//   - |v| = a is resonant (the integrand's interval degenerates at the load): refused.
#pragma once

#include <optional>
#include <vector>

namespace stringimpact {
struct Scene;
}

namespace stringimpact::validation {

struct MovingForce {
  double rho = 1, tension = 1, support = 0;  // ρ, T, k
  double force = 1;                          // P, towards −u (a weight)
  double speed = 0;                          // v, |v| ≠ a
  double x0 = 0;                             // where the load is at t = 0
};

// The load of a moving-load scene: string.density, tension, support_stiffness; impactor.force,
// tangential_speed, position.
MovingForce moving_force_of(const Scene& s);

// u(x, t), to a relative 1e-13 where rounding allows (adaptive Gauss–Kronrod, 61 points, at
// most 2^12 pieces); 0 for t ≤ 0.
// Throws std::invalid_argument for |v| = a (to 1e-12 relative) or bad parameters.
double moving_force_field(const MovingForce& m, double x, double t);
// u(x0 + v t, t): the deflection under the load (0 for |v| > a).
double moving_force_deflection(const MovingForce& m, double t);
// −P/(2 √(kT) √(1 − v²/a²)): the limit of the deflection under the load as t → ∞, for k > 0
// and |v| < a. Throws std::invalid_argument otherwise (no steady state: k = 0 grows like t,
// |v| > a stays 0 under the load).
double moving_force_steady_deflection(const MovingForce& m);

// The same load on a string with fixed ends (u = 0 at x_L and/or x_R, x_L < x0 < x_R), acting
// until it reaches an end (t_end = the time it does, or ∞): by the image sources, exact for any h
// since the equation is invariant under the reflections x → 2 x_end − x. The images of the
// path x0 + v τ are x0 + 2nL + v τ (sign +1) and 2 x_L − x0 + 2nL − v τ (sign −1), L = x_R − x_L,
// for every integer n (one end: the path and its mirror, sign −1), each with the free string's
// field (moving_force_field) cut to τ ≤ t_end; only the images within (a + |v|) t + L of x are
// summed. `d_dt` (when given) receives the derivative of u along the load, d/dt u(x0 + v t, t),
// at x = x0 + v t (computed from the boundary and interior terms of each image's interval).
struct Ends {
  std::optional<double> left, right;
};
double moving_force_field_ends(const MovingForce& m, const Ends& ends, double x, double t);
// u(x0 + v t, t) and its derivative along the load, on the string with ends; t ≤ t_end.
double moving_force_deflection_ends(const MovingForce& m, const Ends& ends, double t,
                                    double* d_dt = nullptr);
// The times in (0, t_stop) where the first front from an image reaches the load (the kinks of
// u(x0 + v t, t): where its largest magnitude often lies), ascending.
std::vector<double> moving_force_kinks_ends(const MovingForce& m, const Ends& ends, double t_stop);
// The time the load reaches an end (∞ if it never does: v = 0, or no end ahead of it).
double moving_force_end_time(const MovingForce& m, const Ends& ends);

}  // namespace stringimpact::validation
