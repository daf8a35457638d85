// validation/exact/moving_mass_ends.hpp — a rigid mass guided along a string with fixed ends
// and no support (h = 0), below the wave speed: the exact history by the image sources and the
// method of steps (issue 28, "Bounded strings"; analytic's reduction 5d).
//
// The mass m rides on l(t) = x0 + v t (|v| < a), attached to the string (u0 = u(l(t), t)), with
// the weight P (m u0″ = F − P, F ≥ 0 the string's push) and the initial normal speed v1 ≥ 0
// (u0′(0) = −v1). On the h = 0 string the Green's function is the constant 1/(2ρa) inside the
// light cone, so with Z = 2ρa, μ = m/Z and G(t) = ∫_0^t F:
//   u(l(t), t) = −(1/Z) [ G(t) + Σ_i σ_i G(s_i(t)) ],
// the sum over the images of the path across the ends (x0 + 2nL + v s with σ = +1, n ≠ 0, and
// 2 x_L − x0 + 2nL − v s with σ = −1; one end: the mirror across it), s_i(t) the latest time
// whose emission from image i reaches the load at t (an affine function c_i t + d_i: c_i = 1 for
// the shifted copies, (a ∓ v)/(a ± v) for the mirrors moving away from / towards the load).
// Equating the time derivative with the mass's velocity u0′ = −v1 + (G − P t)/m gives the
// retarded equation
//   F(t) = Z v1 + (P t − G(t))/μ − Σ_i σ_i c_i F(s_i(t)),   G′ = F,
// which is explicit in the past: F jumps only at the breakpoints (0 and the times s_i⁻¹ of
// earlier breakpoints), and between them G is smooth. The march: the breakpoints up to t_max
// (closed under every s_i⁻¹), then each interval split into panels (≤ μ/2, halved until the
// Chebyshev tail of F is below 1e-15 of its scale); on a panel, G at 24 Chebyshev points of
// the first kind by G(t) = e^{−(t−α)/μ} G(α) + ∫_α^t e^{−(t−s)/μ} q(s) ds (q = Z v1 + P s/μ −
// the image sum, read from the earlier panels), Gauss–Legendre (30 points); F = q − G/μ there.
//
// THE MASS REACHING AN END (the singular case). Approaching an end at distance d = |x_end − x0|
// the mirror across it sends each jump of F back after a delay that shrinks by c = (a + |v|)/(a −
// |v|) per bounce (t_e − s(t) = c (t_e − t), t_e = d/|v|), amplified by c: F grows like
// 1/(t_e − t), u0′ like log(t_e − t), and the breakpoints accumulate at t_e. The history is
// computed up to the first of t_max and the time where the breakpoints exceed their limit
// (moving_mass_ends refuses a t_max beyond it with the reason); measured numbers in
// analytic_moving_test (MovingMassEnds.*).
#pragma once

#include "validation/exact/images.hpp"

#include <optional>
#include <vector>

namespace stringimpact::validation {

struct MovingMassEndsParams {
  double rho = 1, tension = 1;  // ρ, T (no support)
  double mass = 1, force = 0;   // m > 0, P ≥ 0
  double v1 = 0;                // initial normal speed (≥ 0, into the string)
  double speed = 0;             // v, |v| < a
  double x0 = 0;
  std::optional<double> left, right;  // fixed ends (at least one), left < x0 < right
  bool hold = true;                   // false: the contact ends at the first zero of F
};

struct MovingMassEndsState {
  double t = 0, u0 = 0, v = 0;  // time, deflection under the load, u0′
  double force = 0;             // F (right limit at a breakpoint)
};

class MovingMassEnds {
 public:
  // The history up to t_max (or to the lift-off, hold = false). Throws std::invalid_argument
  // for bad parameters, std::runtime_error (with the reason) when the breakpoints or panels
  // exceed their limits (the load too near an end at t_max: the singular case).
  MovingMassEnds(const MovingMassEndsParams& p, double t_max);

  double t_stop() const { return t_stop_; }  // t_max, or the lift-off
  bool lifted_off() const { return lifted_; }
  MovingMassEndsState at(double t) const;  // 0 ≤ t ≤ t_stop
  // The mass's own deflection −v1 t + ∫_0^t (G − P s)/m ds (Clenshaw–Curtis on the panels): equal
  // to at(t).u0 when the history solves the equation (a check independent of the image sum).
  double mass_deflection(double t) const;
  std::size_t breakpoints() const { return n_breaks_; }
  std::size_t panels() const { return panels_.size(); }
  // The largest Chebyshev tail of an accepted panel per the force's scale (the history's
  // relative accuracy: below 1e-14 where the panels resolve it; larger only nearing an end).
  double tail_error() const { return tail_; }
  // The extremes over [0, t_stop] (each panel sampled at 96 points).
  double max_force() const { return max_force_; }
  double min_force() const { return min_force_; }
  double max_deflection() const { return max_deflection_; }  // signed, largest |u0|

 private:
  struct Panel {
    double a, b;
    std::vector<double> F, G;  // Chebyshev coefficients on [a, b]
  };
  double F_at(double t) const;
  double G_at(double t) const;
  const Panel& panel_of(double t) const;
  double q_at(double t) const;  // Z v1 + P t/μ − Σ σ c F(s(t))
  // The panel on [a, b]; returns its Chebyshev tail (of q and F) per the force's scale.
  double build_panel(double a, double b, Panel& out, double scale) const;

  MovingMassEndsParams p_;
  double a_ = 1, Z_ = 2, mu_ = 0.5, t_stop_ = 0;
  bool lifted_ = false;
  std::vector<PathImage> images_;  // validation/exact/images.hpp
  std::vector<Panel> panels_;
  std::size_t n_breaks_ = 0;
  double tail_ = 0;
  double max_force_ = 0, min_force_ = 0, max_deflection_ = 0;
};

}  // namespace stringimpact::validation
