// h0_euler.hpp — an out-of-tree solver for stringimpact: the modified Euler method (explicit
// midpoint, order 2) on the exact h = 0 reduction of the contact (validation/exact/analytic.hpp, 1.):
//
//   u0'' = −u0'/μ,   l'' = −μ u0''² l'/(a² − l'²),   μ = m/(2ρa),
//   u0(0) = l(0) = 0,  u0'(0) = −v1,  l'(0) = v2.
//
// It holds only for no support (h = 0) on an infinite string: the string takes the force
// 2ρa|u0'| and never pushes back, so the contact never ends and the run stops at run.t_max.
// Along with the point it integrates the energy and the wave (pseudo-)momentum the string
// carries away (the flux of the two travelling waves at the point: 2ρa³u0'²/(a² − l'²) and
// 2ρa²u0'²l'/(a² − l'²)), so that the balance drifts it reports measure the integrator.
//
// Resolution n: time steps per μ; --tol starts at n = 4. Work: time steps, n·t_max/μ, refused
// over 1e8 before any run. No field: a solve that asks for snapshots is refused.
#pragma once

#include <string_view>

#include "core/numerics/budget.hpp"
#include "core/numerics/driver.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace h0euler {

struct H0EulerDiscretisation {
  static constexpr std::string_view name = "h0-euler";
  static stringimpact::SolverTraits traits();
  stringimpact::Support supports(const stringimpact::Scene& scene) const;
  int start_resolution(const stringimpact::Scene& scene) const;
  stringimpact::WorkModel work_model(const stringimpact::Scene& scene) const;
  stringimpact::RunResult run(const stringimpact::Scene& scene, int n,
                              stringimpact::RunObserver& obs) const;
};

// The Solver the registry takes: stringimpact::register_solver<H0EulerSolver>().
using H0EulerSolver = stringimpact::Driven<H0EulerDiscretisation>;

}  // namespace h0euler
