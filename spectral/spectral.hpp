// spectral/spectral.hpp — FFTW Fourier solver (under construction; see issue 3).
#pragma once
#include <string_view>
#include "core/scene.hpp"
#include "core/solver.hpp"
namespace stringimpact::spectral {
struct SpectralSolver {
  static constexpr std::string_view name = "spectral";
  Support supports(const Scene& scene) const;
  Outcome solve(const Scene& scene, const SolverOptions& opt) const;
};
}  // namespace stringimpact::spectral
