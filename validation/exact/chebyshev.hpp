// validation/exact/chebyshev.hpp — what the panel methods share: the Chebyshev points and
// series (evaluation, coefficients, basis, tail) and the Gauss–Legendre rule (analytic's 4c panels, moving_mass_ends' panels,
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

// The n Chebyshev points of the first kind on [−1, 1], cos(π (j + ½)/n) (descending), the map
// from values there to the coefficients of Σ c_k T_k, and the barycentric Lagrange basis.
struct ChebyshevNodes {
  int n;
  std::vector<double> x, bw;           // points, barycentric weights
  std::vector<std::vector<double>> M;  // coefficients = M · values
  explicit ChebyshevNodes(int n_) : n(n_), x(n_), bw(n_), M(n_, std::vector<double>(n_)) {
    const double pi = std::numbers::pi;
    for (int j = 0; j < n; ++j) {
      x[j] = std::cos(pi * (j + 0.5) / n);
      bw[j] = (j % 2 ? -1.0 : 1.0) * std::sin(pi * (j + 0.5) / n);
    }
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j) M[k][j] = (k == 0 ? 1.0 : 2.0) / n * std::cos(pi * k * (j + 0.5) / n);
  }
  std::vector<double> coefficients(const std::vector<double>& f) const {
    std::vector<double> c(n, 0.0);
    for (int k = 0; k < n; ++k) {
      double s = 0;
      for (int j = 0; j < n; ++j) s += M[k][j] * f[j];
      c[k] = s;
    }
    return c;
  }
  // The Lagrange basis at y ∈ [−1, 1].
  void basis(double y, std::vector<double>& l) const {
    l.assign(n, 0.0);
    for (int k = 0; k < n; ++k)
      if (y == x[k]) {
        l[k] = 1;
        return;
      }
    double s = 0;
    for (int k = 0; k < n; ++k) s += (l[k] = bw[k] / (y - x[k]));
    for (int k = 0; k < n; ++k) l[k] /= s;
  }
};

// A series' Chebyshev tail: |c_{n−1}| + |c_{n−2}| (n ≥ 2), the panel methods' convergence test.
inline double chebyshev_tail(const std::vector<double>& c) {
  const std::size_t n = c.size();
  return std::abs(c[n - 1]) + std::abs(c[n - 2]);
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
