// app/registry.hpp — the run-time choice of solver (CLI, sweeps, bench, conformance suite).
//
// The registry is open: the built-in solvers are registered first (moc, spectral, integral,
// analytic, fd; the default of every verb is `--solver auto`, choose_solver below), and a program that links `stringimpact::registry` may add
// its own with register_solver() before it uses the registry; every verb and the
// conformance suite then take it like a built-in one. Adding a built-in solver: one line in
// registry.cpp. A plugin's solvers (app/plugin.hpp; loaded by app/plugins.hpp) join the same
// registry, all of a plugin's at once (register_solvers), marked SolverEntry::plugin: they
// run when named and are never chosen by `--solver auto`.
#pragma once

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/numerics/driver.hpp"
#include "core/solver.hpp"
#include "core/units.hpp"

namespace stringimpact {

struct SolverEntry {
  std::string name;     // = traits.name
  std::string summary;  // = traits.summary: one line, for listings and error messages
  SolverTraits traits;
  std::function<Support(const Scene&)> supports;
  std::function<Outcome(const Scene&, const SolverOptions&)> solve;
  // The driver's policy on a scene, for a solver that core's driver runs (Driven<D>; empty
  // for a hand-written Solver): `solvers --json` shows its schedule and exponents.
  std::function<DriverSettings(const Scene&, const SolverOptions&)> settings{};
  // Where it came from: "built-in", "program" (register_solver, by the program that links the
  // registry) or, for a plugin's solver, the plugin's absolute path (app/plugins.hpp).
  std::string origin{};
  // A plugin's solver: `--solver auto` never chooses it (auto_order leaves it out, whatever
  // its traits declare), so that loading a plugin never changes a default answer.
  bool plugin = false;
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
          },
          [solver]() -> std::function<DriverSettings(const Scene&, const SolverOptions&)> {
            if constexpr (requires(const Scene& sc, const SolverOptions& o) {
                            { solver.settings(sc, o) } -> std::same_as<DriverSettings>;
                          })
              return [solver](const Scene& sc, const SolverOptions& o) {
                UnitScales u;
                return solver.settings(to_canonical(sc, u), o);
              };
            else
              return {};
          }()};
}

// Every registered solver, the built-in ones first.
// A deque: registering a solver leaves the references to the others valid.
const std::deque<SolverEntry>& solver_registry();
const SolverEntry* find_solver(std::string_view name);  // nullptr if unknown

// supports() of an entry; a stub or a bug that throws counts as "no" (with what it threw).
Support support_of(const SolverEntry& entry, const Scene& scene);

// ---- `--solver auto`: the default of run, sweep and critical --------------------------------
// "Model only what the scene needs": an exact reduction when the scene has one (the `analytic`
// solver: h = 0; central impact on an infinite string; central impact on a bounded string
// without support), otherwise the fastest solver that supports the scene. Data-driven, from the
// traits (core/solver.hpp): among the solvers whose supports() says yes, the first by
//   (not traits.exact, traits.auto_rank (none: after every ranked one), registration order).
// With a --tol, a solver that declares it cannot reach it (traits.finest_tol > tol) is passed
// over for the next that supports the scene and does (the default scene at --tol 1e-12: moc's
// finest is 1e-11, so integral, which meets it); where none declares it, the first that
// supports the scene, as without a --tol (its answer says tolerance_met: false). The speed
// order itself does not change with the tolerance. A solver that then fails is not replaced by
// the next (the failure is reported, exit 3), so that auto never hides one.
inline constexpr std::string_view auto_solver_name = "auto";
// Every registered solver in the order auto tries them; a plugin's solvers (SolverEntry::plugin)
// are not among them: they run only when --solver names them.
std::vector<const SolverEntry*> auto_order();
struct AutoChoice {
  const SolverEntry* entry = nullptr;  // nullptr: no registered solver supports the scene(s)
  std::string note;                    // why this one, in words; or, with none, every reason
};
// The solver auto takes for `scene` (at --tol `tol`, if given).
AutoChoice choose_solver(const Scene& scene, std::optional<double> tol = std::nullopt);
// The solver auto takes for a scan (sweep, critical): the first in auto_order() that supports
// every one of `scenes`, so that a scan is computed by one solver throughout (a switch of
// solver inside a scan would put each solver's own error into the jumps it looks for).
AutoChoice choose_solver(const std::vector<Scene>& scenes,
                         std::optional<double> tol = std::nullopt);

// ---- the solver a verb runs: `--solver auto` or a name -----------------------------------------
// The CLI's run, critical and sweep and the Python module choose so, and check the support of
// the scene(s) themselves (each says where a scene is refused in its own words).
struct ResolvedSolver {
  const SolverEntry* entry = nullptr;  // nullptr: `error` says why
  std::string choice;                  // "auto" (auto chose) or "user" (named)
  std::string note;                    // auto: why this one, in words; "user": ""
  // "unknown solver 'NAME'; available: moc, …, or auto"; or, when auto found none,
  // "OPTION auto: " and every solver's reason (choose_solver's note).
  std::string error;
};
// `name` "auto": choose_solver(scenes, tol), one solver for every scene (with no scenes there
// is nothing to choose for, and "auto" is an unknown name, as where a plan has chosen already);
// otherwise the solver registered under `name`. `option` names the choice in auto's error
// ("--solver" on the command line, "solver" in Python).
ResolvedSolver resolve_solver(std::string_view name, const std::vector<Scene>& scenes,
                              std::optional<double> tol, std::string_view option = "--solver");

// One point of a scan (sweep, critical; the CLI and the Python module): `entry`'s solve, its
// tolerance settled (settle_tolerance), the solver's name filled in. A contact that has not
// ended by run.t_max is a SolverError (its "duration" would be t_max, a false plateau), as is a
// non-finite duration; the caller names the point in its own message. Except, with
// NotEnded::keep_if_never_ends (a grid sweep), on a scene whose contact never ends
// (StringParams::contact_never_ends: h = 0 on an infinite string): that point is its state at
// run.t_max (contact.ended false: an empty duration cell, and its line has no jumps).
enum class NotEnded { fail, keep_if_never_ends };
Outcome solve_scan_point(const SolverEntry& entry, const Scene& scene, const SolverOptions& opt,
                         NotEnded not_ended = NotEnded::fail);

// Adds a solver (throws std::invalid_argument if the name is taken or empty). Call before
// the registry is used from several threads; entries are never removed. An empty
// entry.origin becomes "program".
void register_solver(SolverEntry entry);
// Adds them all or none (the plugin loader's commit): each checked as by register_solver, and
// against the others of `batch`, before the first is added.
void register_solvers(std::vector<SolverEntry> batch);
template <Solver S>
void register_solver(S solver = S{}) {
  register_solver(make_entry<S>(std::move(solver)));
}

// The solvers as data, for a scene: a list of {"name", "summary", "origin" ("built-in",
// "program", or the plugin's absolute path), "order" (null: exact),
// "error_exponents", "resolution_unit" (null: none), "order_note", "default" (true for the one
// `--solver auto`, the default, takes for this scene), "exact", "auto_rank" (null: none),
// "supports", "reason" (null when supported), "policy" (null for a solver the driver does not
// run: otherwise the driver's settings on this scene at the default --tol: "schedule"
// ("exact", "doubling", "bulirsch" or "plain levels"), "error_exponents", "first_level",
// "max_levels", "min_levels", "patience", "keep_finest", "safety", "short_table_factor", "irregular_factor",
// "irregular_answer_factor", "rate_safety" (0: the table's estimate; levels.hpp rate_estimate),
// "rounding_per_step")}: `stringimpact solvers --json`.
nlohmann::json solvers_json(const Scene& scene);
// The solver table (markdown): `stringimpact solvers --markdown`, which the docs include
// (docs/_generated/solvers.md). "(default)" marks the solver auto takes for the default scene.
std::string solvers_markdown();

}  // namespace stringimpact
