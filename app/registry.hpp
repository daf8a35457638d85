// app/registry.hpp — the run-time choice of solver (CLI, sweeps, bench, conformance suite).
//
// The registry is open: the built-in solvers are registered first (moc, the default, then
// spectral, integral, analytic), and a program that links `stringimpact::registry` may add
// its own with register_solver() before it uses the registry; every verb and the
// conformance suite then take it like a built-in one. Adding a built-in solver: one line in
// registry.cpp.
#pragma once

#include <deque>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/solver.hpp"
#include "core/units.hpp"

namespace stringimpact {

struct SolverEntry {
  std::string name;     // = traits.name
  std::string summary;  // = traits.summary: one line, for listings and error messages
  SolverTraits traits;
  std::function<Support(const Scene&)> supports;
  std::function<Outcome(const Scene&, const SolverOptions&)> solve;
};

// The entry asks and solves in canonical units (core/units.hpp) and converts back, so that
// no solver depends on the units the user chose or on where the impact happens.
template <Solver S>
SolverEntry make_entry(S solver = S{}) {
  SolverTraits t = S::traits();
  return {t.name, t.summary, t,
          [solver](const Scene& sc) {
            UnitScales u;
            return solver.supports(to_canonical(sc, u));
          },
          [solver](const Scene& sc, const SolverOptions& o) {
            UnitScales u;
            Outcome out;
            try {
              out = solver.solve(to_canonical(sc, u), o);
            } catch (const SolverError& e) {
              throw SolverError(e.what() + units_note(u));  // its times are in μ
            }
            from_canonical(out, u);
            return out;
          }};
}

// Every registered solver, the built-in ones first.
// A deque: registering a solver leaves the references to the others valid.
const std::deque<SolverEntry>& solver_registry();
const SolverEntry* find_solver(std::string_view name);  // nullptr if unknown

// Adds a solver (throws std::invalid_argument if the name is taken or empty). Call before
// the registry is used from several threads; entries are never removed.
void register_solver(SolverEntry entry);
template <Solver S>
void register_solver(S solver = S{}) {
  register_solver(make_entry<S>(std::move(solver)));
}

// The solvers as data, for a scene: a list of {"name", "summary", "order" (null: exact),
// "error_exponents", "resolution_unit" (null: none), "order_note", "default", "supports",
// "reason" (null when supported)}: `stringimpact solvers --json`.
nlohmann::json solvers_json(const Scene& scene);
// The README's solver table (markdown): `stringimpact solvers --markdown`; a test keeps the
// README equal to it.
std::string solvers_markdown();

}  // namespace stringimpact
