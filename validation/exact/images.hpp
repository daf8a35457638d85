// validation/exact/images.hpp — the mirror images of a guided load's path across fixed ends,
// and the times fronts arrive at the load: the breakpoints of its force. Kinematics only, shared
// by analytic's reduction 5d (moving_mass_ends.cpp) and integral's moving-mass march
// (convolution/mass_ends.cpp); docs/methods.md, "Strings with ends".
//
// A fixed end is an odd mirror, so the string on [x_L, x_R] is the infinite string with the
// path's images x0 + 2nL + v s (sign +1, n ≠ 0) and 2x_L − x0 + 2nL − v s (sign −1), L = x_R −
// x_L; with one end, its mirror alone. The load at t sees the source of image i emitted at s
// across D(t, s) = off + v t − V s; the latest emission inside its light cone is
// s_i(t) = min(c1 t + d1, c2 t + d2), affine on either side of the image's kink.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace stringimpact::validation {

struct PathImage {
  double sign = 1;                  // σ: +1 a shifted copy, −1 a mirror
  double off = 0, V = 0;            // D(t, s) = off + v t − V s
  double c1 = 1, d1 = 0, c2 = 1, d2 = 0;  // s(t) = min(c1 t + d1, c2 t + d2)
  // The latest emission time that reaches the load at t, and its slope ds/dt there.
  double s(double t, double* slope = nullptr) const {
    const double s1 = c1 * t + d1, s2 = c2 * t + d2;
    if (slope) *slope = s1 <= s2 ? c1 : c2;
    return std::min(s1, s2);
  }
};

// The images whose emission at s = 0 reaches the load (speed v, from x0, |v| < a) before
// t_max. Throws std::length_error when two ends need more than 2 max_copies + 1 copies.
inline std::vector<PathImage> path_images(double a, double v, double x0, std::optional<double> left,
                                          std::optional<double> right, double t_max,
                                          long long max_copies) {
  std::vector<PathImage> images;
  const auto add = [&](double off, double V, double sign) {
    PathImage im;
    im.sign = sign;
    im.off = off;
    im.V = V;
    im.c1 = (a - v) / (a - V);
    im.d1 = -off / (a - V);
    im.c2 = (a + v) / (a + V);
    im.d2 = off / (a + V);
    if (std::min(im.c1 * t_max + im.d1, im.c2 * t_max + im.d2) > 0) images.push_back(im);
  };
  if (left && right) {
    const double L = *right - *left, xl = x0 - *left;
    const double reach = (a + std::abs(v)) * t_max + 2 * L;
    const double copies = std::ceil(reach / (2 * L)) + 1;
    if (!(copies <= static_cast<double>(max_copies)))
      throw std::length_error("more than " + std::to_string(2 * max_copies) +
                              " images before t_max");
    const long long N = static_cast<long long>(copies);
    for (long long n = -N; n <= N; ++n) {
      const double dn = 2.0 * static_cast<double>(n) * L;
      if (n != 0) add(-dn, v, 1);
      add(2 * xl - dn, -v, -1);
    }
  } else if (left) {
    add(2 * (x0 - *left), -v, -1);
  } else if (right) {
    add(-2 * (*right - x0), -v, -1);
  }
  return images;
}

// The breakpoints on [0, t_max): 0, each image's kink, and everything closed under every
// s_i⁻¹ (a jump of the force at b returns from image i at s_i⁻¹(b)), times within `merge` taken
// as one. Ascending. Throws std::length_error when there would be more than max_breaks (the
// reflections between the load and the end it approaches accumulate at the time it reaches it).
inline std::vector<double> front_arrivals(const std::vector<PathImage>& images, double t_max,
                                          double merge, std::size_t max_breaks) {
  std::set<double> B{0.0};
  const auto insert = [&](double t) {
    if (!(t > 0 && t < t_max)) return;
    auto it = B.lower_bound(t - merge);
    if (it != B.end() && *it <= t + merge) return;
    B.insert(t);
    if (B.size() > max_breaks)
      throw std::length_error("more than " + std::to_string(max_breaks) + " breakpoints");
  };
  for (const PathImage& im : images)
    if (im.c1 != im.c2) insert((im.d2 - im.d1) / (im.c1 - im.c2));
  for (auto it = B.begin(); it != B.end(); ++it) {
    const double b = *it;
    for (const PathImage& im : images)
      insert(std::max((b - im.d1) / im.c1, (b - im.d2) / im.c2));
  }
  return std::vector<double>(B.begin(), B.end());
}

}  // namespace stringimpact::validation
