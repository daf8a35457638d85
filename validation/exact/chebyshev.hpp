// validation/exact/chebyshev.hpp — the Chebyshev-series evaluation the exact histories share
// (analytic's 4c panels and moving_mass_ends' panels).
#pragma once

#include <cstddef>
#include <vector>

namespace stringimpact::validation {

// Σ c_k T_k(x) on [−1, 1] by Clenshaw's recurrence (c non-empty).
inline double clenshaw(const std::vector<double>& c, double x) {
  double b1 = 0, b2 = 0;
  for (std::size_t k = c.size() - 1; k >= 1; --k) {
    const double b0 = c[k] + 2 * x * b1 - b2;
    b2 = b1;
    b1 = b0;
  }
  return c[0] + x * b1 - b2;
}

}  // namespace stringimpact::validation
