// spectral/fourier.cpp — the FFTW plan cache; see fourier.hpp.
#include "spectral/fourier.hpp"

#include <fftw3.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include "core/numerics/fftw_mutex.hpp"

namespace stringimpact::spectral {
namespace {
// The FFTW planner is not thread-safe: one process-wide lock (core/numerics/fftw_mutex.hpp).
std::mutex& planner_mutex() { return fftw_planner_mutex(); }
const char* wisdom_file() { return std::getenv("STRINGIMPACT_FFTW_WISDOM"); }
void load_wisdom_once() {  // under planner_mutex
  static bool wisdom_loaded = false;
  if (!wisdom_loaded) {
    if (const char* f = wisdom_file()) fftw_import_wisdom_from_filename(f);
    wisdom_loaded = true;
  }
}
}  // namespace

FourierGrid::FourierGrid(int N) : n_(N) {
  // Planned on scratch arrays (FFTW_ESTIMATE never touches them); executed later with the
  // new-array interface on the caller's buffers.
  load_wisdom_once();
  double* r = fftw_alloc_real(N);
  fftw_complex* c = fftw_alloc_complex(N / 2 + 1);
  const unsigned flags = wisdom_file() ? FFTW_MEASURE : FFTW_ESTIMATE;
  c2r_ = fftw_plan_dft_c2r_1d(N, c, r, flags);
  r2c_ = fftw_plan_dft_r2c_1d(N, r, c, flags);
  fftw_free(r);
  fftw_free(c);
  if (!c2r_ || !r2c_) throw std::runtime_error("spectral: FFTW could not plan size " + std::to_string(N));
  if (const char* f = wisdom_file()) fftw_export_wisdom_to_filename(f);
}

FourierGrid::~FourierGrid() {
  fftw_destroy_plan(static_cast<fftw_plan>(c2r_));
  fftw_destroy_plan(static_cast<fftw_plan>(r2c_));
}

const FourierGrid& FourierGrid::get(int N) {
  if (N < 2 || N % 2) throw std::invalid_argument("FourierGrid: N must be even");
  std::lock_guard<std::mutex> lock(planner_mutex());
  static std::map<int, std::unique_ptr<FourierGrid>> cache;
  auto& slot = cache[N];
  if (!slot) slot.reset(new FourierGrid(N));
  return *slot;
}

std::vector<double> FourierGrid::synthesize(const std::vector<std::complex<double>>& c,
                                            double x_left, double L) const {
  const int nc = n_ / 2 + 1;
  fftw_complex* in = fftw_alloc_complex(nc);
  std::vector<double> out(n_);
  double* buf = fftw_alloc_real(n_);
  const double dk = 2 * std::numbers::pi / L;
  for (int m = 0; m < nc; ++m) {
    // e^{ik_m x_j} = e^{ik_m x_left} e^{2πi m j/N}; the Nyquist mode is dropped.
    std::complex<double> v = (m < static_cast<int>(c.size()) && m < n_ / 2)
                                 ? c[m] * std::polar(1.0, dk * m * x_left)
                                 : std::complex<double>{};
    in[m][0] = v.real();
    in[m][1] = v.imag();
  }
  fftw_execute_dft_c2r(static_cast<fftw_plan>(c2r_), in, buf);
  for (int j = 0; j < n_; ++j) out[j] = buf[j];
  fftw_free(in);
  fftw_free(buf);
  return out;
}

std::vector<std::complex<double>> FourierGrid::analyze(const std::vector<double>& u,
                                                       double x_left, double L) const {
  if (static_cast<int>(u.size()) != n_) throw std::invalid_argument("FourierGrid: size mismatch");
  const int nc = n_ / 2 + 1;
  double* in = fftw_alloc_real(n_);
  fftw_complex* out = fftw_alloc_complex(nc);
  for (int j = 0; j < n_; ++j) in[j] = u[j];
  fftw_execute_dft_r2c(static_cast<fftw_plan>(r2c_), in, out);
  std::vector<std::complex<double>> c(nc);
  const double dk = 2 * std::numbers::pi / L;
  for (int m = 0; m < nc; ++m)
    c[m] = std::complex<double>(out[m][0], out[m][1]) / double(n_) *
           std::polar(1.0, -dk * m * x_left);
  fftw_free(in);
  fftw_free(out);
  return c;
}

SineGrid::SineGrid(int n) : n_(n) {
  load_wisdom_once();
  double* a = fftw_alloc_real(n);
  double* b = fftw_alloc_real(n);
  const unsigned flags = wisdom_file() ? FFTW_MEASURE : FFTW_ESTIMATE;
  plan_ = fftw_plan_r2r_1d(n, a, b, FFTW_RODFT00, flags);
  fftw_free(a);
  fftw_free(b);
  if (!plan_)
    throw std::runtime_error("spectral: FFTW could not plan a DST-I of size " +
                             std::to_string(n));
  if (const char* f = wisdom_file()) fftw_export_wisdom_to_filename(f);
}

SineGrid::~SineGrid() { fftw_destroy_plan(static_cast<fftw_plan>(plan_)); }

const SineGrid& SineGrid::get(int n) {
  if (n < 1) throw std::invalid_argument("SineGrid: n must be positive");
  std::lock_guard<std::mutex> lock(planner_mutex());
  static std::map<int, std::unique_ptr<SineGrid>> cache;
  auto& slot = cache[n];
  if (!slot) slot.reset(new SineGrid(n));
  return *slot;
}

std::vector<double> SineGrid::synthesize(const std::vector<double>& b) const {
  // RODFT00: Y_k = 2 Σ_j X_j sin(π (j + 1)(k + 1)/(n + 1)); X_{m−1} = b_m/2.
  double* in = fftw_alloc_real(n_);
  double* out = fftw_alloc_real(n_);
  for (int m = 0; m < n_; ++m) in[m] = m < static_cast<int>(b.size()) ? 0.5 * b[m] : 0.0;
  fftw_execute_r2r(static_cast<fftw_plan>(plan_), in, out);
  std::vector<double> u(out, out + n_);
  fftw_free(in);
  fftw_free(out);
  return u;
}

std::vector<double> SineGrid::analyze(const std::vector<double>& u) const {
  if (static_cast<int>(u.size()) != n_) throw std::invalid_argument("SineGrid: size mismatch");
  double* in = fftw_alloc_real(n_);
  double* out = fftw_alloc_real(n_);
  for (int j = 0; j < n_; ++j) in[j] = u[j];
  fftw_execute_r2r(static_cast<fftw_plan>(plan_), in, out);
  std::vector<double> b(n_);
  for (int m = 0; m < n_; ++m) b[m] = out[m] / (n_ + 1);
  fftw_free(in);
  fftw_free(out);
  return b;
}

}  // namespace stringimpact::spectral
