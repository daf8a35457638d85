// spectral/fourier.hpp — FFTW real-to-complex transforms on a periodic grid, planned once
// per size (process-wide cache) and optionally remembered across runs through FFTW wisdom
// ($STRINGIMPACT_FFTW_WISDOM: a file read before the first plan and rewritten after new
// plans). Used off the time loop only: snapshots, and the tests of the kink functions.
#pragma once

#include <complex>
#include <vector>

namespace stringimpact::spectral {

class FourierGrid {
 public:
  // The grid of N points (N even), planned on first use; thread-safe.
  static const FourierGrid& get(int N);
  int size() const { return n_; }
  // u(x_j), x_j = x_left + j L/N, from u = c_0 + 2 Re Σ_{m≥1} c_m e^{i k_m (x − 0)},
  // k_m = 2πm/L (c_m beyond N/2 − 1 are ignored). One c2r transform.
  std::vector<double> synthesize(const std::vector<std::complex<double>>& c, double x_left,
                                 double L) const;
  // The coefficients c_m = (1/N) Σ_j u_j e^{−i k_m (x_j − x_left)} · e^{−i k_m x_left},
  // m = 0 … N/2 (one r2c transform): the inverse of synthesize for m < N/2.
  std::vector<std::complex<double>> analyze(const std::vector<double>& u, double x_left,
                                            double L) const;
  ~FourierGrid();
  FourierGrid(const FourierGrid&) = delete;
  FourierGrid& operator=(const FourierGrid&) = delete;

 private:
  explicit FourierGrid(int N);
  int n_;
  void* c2r_ = nullptr;  // fftw_plan
  void* r2c_ = nullptr;
};

}  // namespace stringimpact::spectral
