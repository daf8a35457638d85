// core/roots.hpp — root finding shared by the solvers.
#pragma once

#include <algorithm>
#include <cmath>

namespace stringimpact {

// The root of f in [lo, hi], given f(lo) = flo > 0 ≥ f(hi) = fhi: Illinois-modified
// regula falsi, which converges superlinearly and never leaves the bracket. An iterate that
// rounds onto the bracket's edge is replaced by the midpoint, and the search stops when no
// double lies strictly inside (the 1e-16 relative width alone is below an ulp of |x| ≥ 1:
// it ran all 200 iterations there, a tenth of a default-scene solve).
template <class F>
double falling_root(F&& f, double lo, double hi, double flo, double fhi) {
  int side = 0;
  for (int it = 0; it < 200 && hi - lo > 1e-16 * std::max(1.0, std::abs(hi)); ++it) {
    double x = (lo * fhi - hi * flo) / (fhi - flo);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    if (!(x > lo && x < hi)) break;  // lo and hi are neighbours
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
