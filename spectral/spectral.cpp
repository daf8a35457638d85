#include "spectral/spectral.hpp"
namespace stringimpact::spectral {
Support SpectralSolver::supports(const Scene&) const { return Support::no("spectral: not implemented yet"); }
Outcome SpectralSolver::solve(const Scene&, const SolverOptions&) const { throw SolverError("spectral: not implemented yet"); }
}  // namespace stringimpact::spectral
