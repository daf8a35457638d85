// validation/integral.hpp — the convolution-integral solver (under construction; issue 4).
#pragma once
#include <string_view>
#include "core/scene.hpp"
#include "core/solver.hpp"
namespace stringimpact::validation {
struct IntegralSolver {
  static constexpr std::string_view name = "integral";
  Support supports(const Scene& scene) const;
  Outcome solve(const Scene& scene, const SolverOptions& opt) const;
};
}  // namespace stringimpact::validation
