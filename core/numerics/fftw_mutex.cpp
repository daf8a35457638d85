// core/numerics/fftw_mutex.cpp — see fftw_mutex.hpp.
#include "core/numerics/fftw_mutex.hpp"

namespace stringimpact {

std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace stringimpact
