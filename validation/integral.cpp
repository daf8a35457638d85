#include "validation/integral.hpp"
namespace stringimpact::validation {
Support IntegralSolver::supports(const Scene&) const { return Support::no("integral: not implemented yet"); }
Outcome IntegralSolver::solve(const Scene&, const SolverOptions&) const { throw SolverError("integral: not implemented yet"); }
}  // namespace stringimpact::validation
