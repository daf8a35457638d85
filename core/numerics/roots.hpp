// core/numerics/roots.hpp — root finding shared by the solvers.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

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

// A root of f between x0 and `edge`, given f(x0) = f0 ≠ 0: steps from x0 towards the edge,
// the first `step` long and each next one twice the last, until f changes sign (or is 0),
// then falling_root inside the last step. f returns a non-finite value where it has none:
// while bracketing that ends the search (nullopt, as does reaching the edge without a sign
// change); inside the bracket it reads as a root, so that the caller's check of the root
// refuses it. The grazing point steps (moc's solve_point_bracketed, integral's inner_root),
// whose equations have a root inside |l'| < a and a pole at ±a.
template <class F>
std::optional<double> root_towards(F&& f, double x0, double f0, double edge, double step) {
  const double dir = edge > x0 ? 1 : -1;
  double lo = x0, flo = f0, hi = x0, fhi = f0;
  bool bracketed = false;
  for (int k = 0; k < 200 && hi != edge; ++k) {
    hi = dir > 0 ? std::min(lo + step, edge) : std::max(lo - step, edge);
    fhi = f(hi);
    if (!std::isfinite(fhi)) return std::nullopt;
    if ((fhi > 0) != (flo > 0) || fhi == 0) { bracketed = true; break; }
    lo = hi; flo = fhi;
    step *= 2;
  }
  if (!bracketed) return std::nullopt;
  if (fhi == 0) return hi;
  if (lo > hi) { std::swap(lo, hi); std::swap(flo, fhi); }
  const double sg = flo > 0 ? 1 : -1;  // falling_root wants f(lo) > 0 ≥ f(hi)
  return falling_root(
      [&](double x) {
        const double v = f(x);
        return std::isfinite(v) ? sg * v : 0.0;
      },
      lo, hi, sg * flo, sg * fhi);
}

}  // namespace stringimpact
