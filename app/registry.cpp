// app/registry.cpp — every solver the program can run. Adding one: one line below.
#include "app/registry.hpp"

#include "characteristics/moc.hpp"
#include "spectral/spectral.hpp"
#include "validation/analytic.hpp"
#include "validation/integral.hpp"

namespace stringimpact {

const std::vector<SolverEntry>& solver_registry() {
  // The first entry is the default of `stringimpact run`.
  static const std::vector<SolverEntry> entries = {
      make_entry<characteristics::MocSolver>(
          "method of characteristics on a grid fitted to the point, Richardson-extrapolated "
          "(infinite, semi-infinite or fixed-fixed string, any h, any angle, repeated contacts)"),
      make_entry<spectral::SpectralSolver>(
          "FFTW Fourier modes (sine modes, DST, with fixed ends) with exact Klein-Gordon "
          "dispersion and kink subtraction"),
      make_entry<validation::IntegralSolver>(
          "the convolution integral (seed 000 eqs. 4/8) as a second-kind Volterra system"),
      make_entry<validation::AnalyticSolver>(
          "exact solutions: h = 0 at any angle, central impact on the Klein-Gordon string, and "
          "central impact on a fixed-fixed string without support (every contact)"),
  };
  return entries;
}

const SolverEntry* find_solver(std::string_view name) {
  for (const auto& e : solver_registry())
    if (e.name == name) return &e;
  return nullptr;
}

}  // namespace stringimpact
