// app/registry.hpp — the run-time choice of solver (CLI, sweeps, bench).
// Adding a solver: one line in registry.cpp; the conformance tests pick it up.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/solver.hpp"

namespace stringimpact {

struct SolverEntry {
  std::string name;
  std::string summary;  // one line, for listings and error messages
  std::function<Support(const Scene&)> supports;
  std::function<Outcome(const Scene&, const SolverOptions&)> solve;
};

template <Solver S>
SolverEntry make_entry(std::string summary) {
  return {std::string(S::name), std::move(summary),
          [](const Scene& sc) { return S{}.supports(sc); },
          [](const Scene& sc, const SolverOptions& o) { return S{}.solve(sc, o); }};
}

const std::vector<SolverEntry>& solver_registry();
const SolverEntry* find_solver(std::string_view name);  // nullptr if unknown

}  // namespace stringimpact
