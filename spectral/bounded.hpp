// spectral/bounded.hpp — the sine-basis runner behind SpectralSolver for strings
// with a fixed end (spectral.hpp describes the scheme). Internal to spectral/.
#pragma once

#include <string>

#include "core/scene.hpp"
#include "core/solver.hpp"
#include "spectral/spectral.hpp"

namespace stringimpact::spectral {

// One run at one resolution on a string with one or two fixed ends (settings.horizon sizes
// the virtual end of a semi-infinite string; ignored with both ends). Throws SolverError.
SpectralRun bounded_run(const Scene& scene, const SpectralSettings& settings);

// Empty if the coarsest level of bounded_solve fits the work and memory limits; otherwise
// why not (SpectralSolver::supports).
std::string bounded_refusal(const Scene& scene);

}  // namespace stringimpact::spectral
