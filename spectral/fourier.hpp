// spectral/fourier.hpp — FFTW transforms, planned once per size (process-wide cache) and
// optionally remembered across runs through FFTW wisdom ($STRINGIMPACT_FFTW_WISDOM: a file
// read before the first plan and rewritten after new plans): real-to-complex on a periodic
// grid (the infinite string), and the real-to-real DST-I (FFTW_RODFT00) on a string with
// fixed ends. Used off the time loop only: snapshots, and the tests of the kink functions.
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

// The sine grid of n interior points y_j = j D/(n + 1), j = 1 … n, on a string [0, D] with
// u(0) = u(D) = 0: the DST-I, FFTW_RODFT00 (its own inverse up to the factor 2(n + 1)).
class SineGrid {
 public:
  static const SineGrid& get(int n);  // planned on first use; thread-safe
  int size() const { return n_; }
  // u(y_j) = Σ_{m=1}^{n} b_m sin(π m j/(n + 1)), j = 1 … n; b[m − 1] = b_m, missing b_m are 0.
  std::vector<double> synthesize(const std::vector<double>& b) const;
  // The inverse: b_m = (2/(n + 1)) Σ_j u_j sin(π m j/(n + 1)), m = 1 … n.
  std::vector<double> analyze(const std::vector<double>& u) const;
  ~SineGrid();
  SineGrid(const SineGrid&) = delete;
  SineGrid& operator=(const SineGrid&) = delete;

 private:
  explicit SineGrid(int n);
  int n_;
  void* plan_ = nullptr;  // fftw_plan
};

}  // namespace stringimpact::spectral
