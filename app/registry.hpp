// app/registry.hpp — the run-time choice of solver (CLI, sweeps, bench).
// Adding a solver: one line in registry.cpp; the conformance tests pick it up.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/solver.hpp"
#include "core/units.hpp"

namespace stringimpact {

struct SolverEntry {
  std::string name;
  std::string summary;  // one line, for listings and error messages
  std::function<Support(const Scene&)> supports;
  std::function<Outcome(const Scene&, const SolverOptions&)> solve;
};

// The entry asks and solves in canonical units (core/units.hpp) and converts back, so that
// no solver depends on the units the user chose or on where the impact happens.
template <Solver S>
SolverEntry make_entry(std::string summary) {
  return {std::string(S::name), std::move(summary),
          [](const Scene& sc) {
            UnitScales u;
            return S{}.supports(to_canonical(sc, u));
          },
          [](const Scene& sc, const SolverOptions& o) {
            UnitScales u;
            Outcome out;
            try {
              out = S{}.solve(to_canonical(sc, u), o);
            } catch (const SolverError& e) {
              throw SolverError(e.what() + units_note(u));  // its times are in μ
            }
            from_canonical(out, u);
            return out;
          }};
}

const std::vector<SolverEntry>& solver_registry();
const SolverEntry* find_solver(std::string_view name);  // nullptr if unknown

}  // namespace stringimpact
