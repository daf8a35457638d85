// core/numerics/richardson.hpp — extrapolation to zero step from a sequence of resolutions.
//
// Given values q(Δt_k) of K quantities on steps Δt_0 > Δt_1 > … whose error expands
// as c₁ Δt^{e₁} + c₂ Δt^{e₂} + … (exponents supplied by the solver), the extrapolated
// value fits q₀ + Σ_{j≤k} c_j Δt^{e_j} through the last k+1 levels (a small dense
// solve with Eigen's column-pivoted QR). The error estimate of the best value is its
// larger difference to (a) the fit that drops the coarsest level — the analogue of
// |T[k][k] − T[k][k−1]| in a Richardson table — and (b) the previous best value,
// |T[k][k] − T[k−1][k−1]|. It errs on the large side once the expansion is in its
// asymptotic range.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace stringimpact {

template <std::size_t K>
class Extrapolation {
 public:
  using Vec = std::array<double, K>;
  // At most `window` finest levels enter a fit: with steps halving, the columns Δt^e of
  // more levels make the system too ill-conditioned to gain anything in double precision.
  explicit Extrapolation(std::vector<double> exponents, std::size_t window = 6)
      : exps_(std::move(exponents)), window_(window) {}

  void add(double step, const Vec& q) {
    steps_.push_back(step);
    values_.push_back(q);
  }
  void clear() { steps_.clear(); values_.clear(); }
  std::size_t size() const { return steps_.size(); }

  // Extrapolation through the `levels` finest values (levels − 1 exponents).
  Vec fit(std::size_t levels) const {
    const std::size_t n = steps_.size(), first = n - levels;
    const std::size_t terms = std::min(levels - 1, exps_.size());
    Eigen::MatrixXd M(levels, terms + 1);
    Eigen::MatrixXd rhs(levels, K);
    const double href = steps_[n - 1];  // scale columns for conditioning
    for (std::size_t r = 0; r < levels; ++r) {
      M(r, 0) = 1;
      for (std::size_t c = 0; c < terms; ++c)
        M(r, c + 1) = std::pow(steps_[first + r] / href, exps_[c]);
      for (std::size_t q = 0; q < K; ++q) rhs(r, q) = values_[first + r][q];
    }
    const Eigen::MatrixXd sol = M.colPivHouseholderQr().solve(rhs);
    Vec out{};
    for (std::size_t q = 0; q < K; ++q) out[q] = sol(0, q);
    return out;
  }
  Vec best() const { return fit(std::min(steps_.size(), window_)); }
  // max(|best − fit without the coarsest level|, |best − previous best|).
  Vec error() const {
    Vec e{};
    const std::size_t n = steps_.size();
    if (n < 2) {
      e.fill(std::numeric_limits<double>::infinity());
      return e;
    }
    const std::size_t w = std::min(n, window_);
    const Vec a = fit(w), b = fit(w - 1);
    for (std::size_t q = 0; q < K; ++q) e[q] = std::abs(a[q] - b[q]);
    if (n >= 3) {
      // the previous best: all levels but the finest
      Extrapolation prev(exps_, window_);
      for (std::size_t k = 0; k + 1 < n; ++k) prev.add(steps_[k], values_[k]);
      const Vec c = prev.best();
      for (std::size_t q = 0; q < K; ++q) e[q] = std::max(e[q], std::abs(a[q] - c[q]));
    }
    return e;
  }
  const Vec& finest() const { return values_.back(); }
  // The levels in the window of best(), coarsest first: their steps and values.
  std::size_t window_size() const { return std::min(steps_.size(), window_); }
  double step(std::size_t k) const { return steps_[steps_.size() - window_size() + k]; }
  const Vec& value(std::size_t k) const { return values_[values_.size() - window_size() + k]; }

 private:
  std::vector<double> exps_;
  std::size_t window_;
  std::vector<double> steps_;
  std::vector<Vec> values_;
};

}  // namespace stringimpact
