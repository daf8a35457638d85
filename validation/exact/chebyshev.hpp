// validation/exact/chebyshev.hpp — what the panel methods share: the Chebyshev-series
// evaluation and the Gauss–Legendre rule (analytic's 4c panels, moving_mass_ends' panels,
// integral's moving-mass march).
#pragma once

#include <cmath>
#include <cstddef>
#include <numbers>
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

// The n-point Gauss–Legendre nodes x and weights w on [−1, 1] (Newton on P_n from the
// Chebyshev guesses; the weight from the last step's derivative; n >= 1).
inline void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0);
  w.assign(n, 0);
  // P_n(z) and P_{n−1}(z).
  const auto legendre = [n](double z, double& p1, double& p0) {
    p0 = 1;
    p1 = z;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
  };
  for (int i = 0; i < n; ++i) {
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), p1 = 0, p0 = 0, dp = 0;
    for (int it = 0; it < 100; ++it) {
      legendre(z, p1, p0);
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[i] = z;
    w[i] = 2 / ((1 - z * z) * dp * dp);
  }
}

}  // namespace stringimpact::validation
