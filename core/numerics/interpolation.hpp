// core/numerics/interpolation.hpp — polynomial interpolation of node histories, shared by the
// solvers' end-of-contact location and state interpolation.
#pragma once

#include <algorithm>

namespace stringimpact {

// Lagrange interpolation through (xs[k], ys[k]), k < n, evaluated at x.
inline double lagrange(const double* xs, const double* ys, int n, double x) {
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    double w = 1;
    for (int j = 0; j < n; ++j)
      if (j != k) w *= (x - xs[j]) / (xs[k] - xs[j]);
    sum += w * ys[k];
  }
  return sum;
}

// The first index of a window of `width` consecutive indices of [0, size) centred on
// `centre`, shifted inwards at the ends.
inline int window_start(int centre, int width, int size) {
  return std::clamp(centre - width / 2, 0, std::max(0, size - width));
}

}  // namespace stringimpact
