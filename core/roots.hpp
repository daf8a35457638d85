// core/roots.hpp — root finding shared by the solvers.
#pragma once

#include <algorithm>
#include <cmath>

namespace stringimpact {

// The root of f in [lo, hi], given f(lo) = flo > 0 ≥ f(hi) = fhi: Illinois-modified
// regula falsi, which converges superlinearly and never leaves the bracket.
template <class F>
double falling_root(F&& f, double lo, double hi, double flo, double fhi) {
  int side = 0;
  for (int it = 0; it < 200 && hi - lo > 1e-16 * std::max(1.0, std::abs(hi)); ++it) {
    const double x = (lo * fhi - hi * flo) / (fhi - flo);
    const double fx = f(x);
    if (fx == 0) return x;
    if (fx > 0) {
      lo = x; flo = fx;
      if (side == -1) fhi *= 0.5;
      side = -1;
    } else {
      hi = x; fhi = fx;
      if (side == +1) flo *= 0.5;
      side = +1;
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace stringimpact
