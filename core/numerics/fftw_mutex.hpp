// core/numerics/fftw_mutex.hpp — the one lock of FFTW's planner.
//
// fftw_plan_* and fftw_destroy_plan share global state and are not thread-safe; executing a
// plan is. Every solver that plans (spectral/, convolution/) takes this one mutex, so that a
// sweep on several threads (`sweep --jobs J`) can run any of them concurrently.
#pragma once

#include <mutex>

namespace stringimpact {

std::mutex& fftw_planner_mutex();

}  // namespace stringimpact
