// convolution/mass_ends.hpp — a rigid mass guided below the wave speed on a Klein–Gordon string
// with fixed ends (any support h ≥ 0): the image sources and the method of steps on Chebyshev
// panels, the integral solver's "moving-mass-panels" path (integral.hpp, MOVING LOADS; issue 28).
//
// With Z = 2ρa, μ = m/Z, G(t) = ∫_0^t F and the images i of the path (the load i = 0, σ_0 = 1),
// u0′ = d/dt u(l(t), t) = −v1 + (G − P t)/m gives the retarded second-kind equation
//   F(t) = Z v1 + (P t − G(t))/μ − Σ_{i≠0} σ_i c_i F(s_i(t))
//          + h Σ_{i≠0} σ_i ∫_0^{s_i(t)} J1(h y)/y [(t − s) − D_i v/a²] F(s) ds
//          + hγ ∫_0^t J1(hγ(t − s)) F(s) ds,
// y² = (t − s)² − D_i²/a², D_i = l(t) − x_i(s), s_i(t) = c_i t + d_i the latest emission of image
// i that reaches the load at t (h = 0: analytic's reduction 5d). F jumps only at the breakpoints
// (0 and every s_i⁻¹ of an earlier one): those are the panels' ends, so F is smooth on each.
// Panel [α, β] (inside one breakpoint interval): F at N first-kind Chebyshev points, collocation
// of the equation; the past (s_i(t) < α for i ≠ 0, and ∫_0^α of the load's own term) explicit by
// Gauss–Legendre on the finished panels, the current panel's ∫_α^t (G and the J1 term) by exact
// integration matrices of the interpolant (Gauss–Legendre on [α, t_j], Q points): an N × N
// linear system. G and H = ∫G are the Chebyshev antiderivatives; u0 = −v1 t + (H − P t²/2)/m.
#pragma once

#include <optional>
#include <vector>

#include "core/scene.hpp"
#include "validation/exact/chebyshev.hpp"
#include "validation/exact/images.hpp"

namespace stringimpact::convolution {

struct MassEndsParams {
  double rho = 1, a = 1, h = 0;  // density, wave speed, support frequency √(k/ρ)
  double mass = 1, force = 0;    // m > 0, P ≥ 0
  double v1 = 0;                 // initial normal speed (u0′(0) = −v1)
  double speed = 0;              // v, |v| < a
  double x0 = 0;
  std::optional<double> left, right;  // fixed ends (at least one), left < x0 < right
  bool hold = true;                   // false: the contact ends at the first zero of F
  int nodes = 24;                     // Chebyshev points a panel
  int quad = 30;                      // Gauss–Legendre points (past panels, matrices)
  double tail = 2e-15;                // a panel's Chebyshev tail per the force's scale
  double max_evals = 4e8;             // kernel evaluations before a SolverError
  int refine = 1;                     // pieces a breakpoint interval: refine × ⌈length/width⌉
  double width = 0;                   // the widest panel (0: min(μ/2, 2/h))
};

// The parameters of a scene's guided mass on a string with ends (the march's defaults).
MassEndsParams mass_ends_params(const Scene& scene);

struct MassEndsState {
  double t = 0, u0 = 0, v = 0, force = 0;
};

class MassEndsMarch {
 public:
  // Throws SolverError (with the reason) for bad parameters, t_max at or past the end the load
  // reaches, too many breakpoints/panels or kernel evaluations.
  MassEndsMarch(const MassEndsParams& p, double t_max);
  double t_stop() const { return t_stop_; }
  bool lifted_off() const { return lifted_; }
  MassEndsState at(double t) const;  // 0 ≤ t ≤ t_stop (F: right limit at a breakpoint)
  // u(l(t), t) by the image sum (−(1/Z) Σ σ ∫ J0(h y) F ds): equal to at(t).u0 where the
  // history solves the equation (an independent check).
  double image_deflection(double t) const;
  double tail_error() const { return tail_; }
  std::size_t panels() const { return panels_.size(); }
  std::size_t breakpoints() const { return n_breaks_; }
  std::size_t images() const { return images_.size(); }
  long long evals() const { return evals_; }
  double predicted_evals() const { return predicted_; }  // before the march (h > 0)
  double max_force() const { return max_force_; }
  double min_force() const { return min_force_; }
  double max_deflection() const { return max_deflection_; }

 private:
  struct Panel {
    double a, b, G0, H0;                // G, H at a
    std::vector<double> F, G, H;        // Chebyshev coefficients on [a, b]
    std::vector<double> s, w, Fq;       // Gauss–Legendre nodes, weights, F there
  };
  const Panel& panel_of(double t) const;
  double F_at(double t) const;
  double G_at(double t) const;
  double H_at(double t) const;
  // Σ_{finished panels} ∫_0^S K(s) F(s) ds for a kernel k(s).
  template <class K> double past_integral(double S, const K& k) const;
  double explicit_part(double t, double alpha) const;
  double build_panel(double a, double b, Panel& out, double scale);

  MassEndsParams p_;
  validation::ChebyshevNodes cheb_;  // p_.nodes points a panel
  double Z_ = 2, mu_ = 0.5, gamma_ = 1, t_stop_ = 0;
  bool lifted_ = false;
  std::vector<validation::PathImage> images_;  // D(t, s) = off + v t − V s
  std::vector<Panel> panels_;
  std::vector<double> glx_, glw_;  // Gauss–Legendre on [−1, 1]
  std::size_t n_breaks_ = 0;
  double tail_ = 0;
  mutable long long evals_ = 0;  // counted by the const history sums too
  double predicted_ = 0;
  double max_force_ = 0, min_force_ = 0, max_deflection_ = 0;
};

}  // namespace stringimpact::convolution
