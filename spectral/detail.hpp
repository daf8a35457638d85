// spectral/detail.hpp — internals shared by the periodic (spectral.cpp) and the bounded
// (bounded.cpp) runners: the Gauss rule on a step, the Lagrange basis of the force and l''
// polynomials, the trigamma tail of the kink sums. Not part of the solver's interface.
#pragma once

#include <array>

namespace stringimpact::spectral::detail {

constexpr int kQ = 8;           // Gauss–Legendre nodes per step
constexpr int kDeg = 3;         // degree of the force / l'' polynomial (4 is unstable)
constexpr int kInterp = 8;      // points of the end-of-contact interpolation (degree 7)
constexpr double kPhase = 4.0;  // max (ω + a|k|) Δt: 3 rings at the cut-off (spectral.hpp)
constexpr long long kMaxModes = 1 << 21;  // memory limit
constexpr double kMaxWork = 2e10;         // mode updates: beyond this we refuse

// 8-point Gauss–Legendre on [0, 1].
constexpr std::array<double, kQ> gauss_x = {
    0.019855071751231856, 0.10166676129318664, 0.2372337950418355, 0.4082826787521751,
    0.5917173212478249,   0.7627662049581645,  0.8983332387068134, 0.9801449282487681};
constexpr std::array<double, kQ> gauss_w = {
    0.050614268145188126, 0.11119051722668724, 0.15685332293894363, 0.18134189168918100,
    0.18134189168918100,  0.15685332293894363, 0.11119051722668724, 0.050614268145188126};

// Σ_{n>x−1} 1/n² = ψ1(x), the trigamma function, x ≥ 1.
inline double trigamma(double x) {
  double s = 0;
  while (x < 10) { s += 1 / (x * x); x += 1; }
  const double r = 1 / x, r2 = r * r;
  return s + r + r2 / 2 + r * r2 * (1.0 / 6 - r2 * (1.0 / 30 - r2 * (1.0 / 42 - r2 / 30)));
}

// The Lagrange basis ℓ_j of kDeg + 1 nodes at offsets θ_j (in units of the step, the step
// being θ ∈ [0, 1]), with the integrals the step needs precomputed at the Gauss nodes.
// Basis(key): uniform nodes θ_j = j − key (the step runs from node key to node key + 1).
struct Basis {
  using Nodes = std::array<double, kDeg + 1>;
  std::array<std::array<double, kDeg + 1>, kDeg + 1> c{};  // monomial coefficients c[j][p]
  std::array<std::array<double, kQ>, kDeg + 1> val{}, ll{};  // ℓ_j, ∫∫ℓ_j at Gauss nodes
  std::array<double, kDeg + 1> il1{}, ll1{}, d1{};  // ∫_0^1 ℓ, ∫_0^1 (1−θ)ℓ, ℓ'(1)

  static Nodes uniform(int key) {
    Nodes o{};
    for (int i = 0; i <= kDeg; ++i) o[i] = i - key;
    return o;
  }
  explicit Basis(int key = kDeg - 1) : Basis(uniform(key)) {}
  explicit Basis(const Nodes& off) {
    for (int j = 0; j <= kDeg; ++j) {
      std::array<double, kDeg + 1> p{};
      p[0] = 1;
      double den = 1;
      int deg = 0;
      for (int i = 0; i <= kDeg; ++i) {
        if (i == j) continue;
        const double oi = off[i];
        for (int q = deg + 1; q >= 1; --q) p[q] = p[q - 1] - oi * p[q];
        p[0] *= -oi;
        ++deg;
        den *= (off[j] - off[i]);
      }
      for (int q = 0; q <= kDeg; ++q) c[j][q] = p[q] / den;
      for (int g = 0; g < kQ; ++g) {
        val[j][g] = value(j, gauss_x[g]);
        ll[j][g] = second_integral(j, gauss_x[g]);
      }
      il1[j] = integral(j, 1);
      ll1[j] = second_integral(j, 1);
      d1[j] = derivative(j, 1);
    }
  }
  double value(int j, double th) const {
    double s = 0;
    for (int q = kDeg; q >= 0; --q) s = s * th + c[j][q];
    return s;
  }
  double derivative(int j, double th) const {  // ℓ_j'(θ)
    double s = 0;
    for (int q = kDeg; q >= 1; --q) s = s * th + q * c[j][q];
    return s;
  }
  double integral(int j, double th) const {  // ∫_0^θ ℓ_j
    double s = 0;
    for (int q = kDeg; q >= 0; --q) s = s * th + c[j][q] / (q + 1);
    return s * th;
  }
  double second_integral(int j, double th) const {  // ∫_0^θ (θ − σ) ℓ_j(σ) dσ
    double s = 0;
    for (int q = kDeg; q >= 0; --q) s = s * th + c[j][q] / ((q + 1) * (q + 2));
    return s * th * th;
  }
};

}  // namespace stringimpact::spectral::detail
