// core/solver.hpp — the contract every discretisation satisfies.
//
// A solver is any type S with
//   static constexpr std::string_view name;
//   static SolverTraits traits();                 // order, resolution unit, … as data
//   Support supports(const Scene&) const;        // yes, or "no, because …"
//   Outcome solve(const Scene&, const SolverOptions&) const;
// The built-in solvers are discretisations that core's driver runs (core/numerics/driver.hpp,
// Driven<D>); the registry (app/registry) chooses among them at run time, and the conformance
// suite (validation/conformance) checks every one it is given.
#pragma once

#include <concepts>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/scene.hpp"

namespace stringimpact {

// How to discretise. Either a target tolerance or a raw resolution; the unit of
// `resolution` is documented by each solver (moc: time steps per μ = m/(2ρa)).
struct SolverOptions {
  std::optional<double> tol;         // target relative accuracy of the contact summary
  std::optional<int> resolution;     // raw knob; when set, `tol` is ignored
  bool record_trace = false;         // keep the time series and the scene's snapshots (memory)
  bool progress = false;             // report progress on stderr for long runs
  bool first_contact_only = false;   // stop at the first separation (bounded strings)
  static constexpr double default_tol = 1e-6;
  double effective_tol() const { return tol.value_or(default_tol); }
};

// Can this solver handle this scene? If not, `reason` says why.
struct Support {
  bool ok = true;
  std::string reason;
  static Support yes() { return {}; }
  static Support no(std::string why) { return {false, std::move(why)}; }
  explicit operator bool() const { return ok; }
};

// The state of the point when the contact ended (or at t_max if it did not).
struct ContactSummary {
  bool ended = false;
  double duration = 0;             // t*
  double normal_velocity = 0;      // u0'(t*), > 0 moving away from the string
  double tangential_velocity = 0;  // l'(t*)
  double slide = 0;                // l(t*) − l(0)
  double deflection = 0;           // u0(t*)
  double restitution = 0;          // K = (l'² + u0'²)/(v1² + v2²)
  double reflection_angle_deg = 0; // φ* = atan(l'(t*)/u0'(t*))
  // Why the contact ended: "force_zero" (the contact force fell to zero) or "t_max" (it had
  // not ended: the state at t_max). "left_span": a guided load reached a fixed end (analytic's
  // massless moving force; moc stops with an error where a sliding point reaches one). Empty:
  // from `ended`.
  std::string end_reason;
  // A compliant contact ([contact] law = "hertz"; none with the rigid one): the largest force
  // F and compression δ over the first contact, and the energy the damping took from it
  // (∫ K δ^p α δ′² dt; 0 when α = 0). Not covered by Accuracy::error_estimate (the solver's
  // header says how it computes them).
  std::optional<double> max_force{}, max_compression{}, energy_lost{};
  // A moving load (Scene::moving_load): the smallest force over the first contact (negative
  // where a held contact pulls), the largest deflection under the load, max |u(l(t), t)|
  // (signed: the value of u there), and, where one exists (h > 0, |v2| < a, a constant force
  // held), the steady state's deflection under the load, −P/(2 √(kT(1 − v²/a²))), for a check.
  // Not covered by the error estimate.
  std::optional<double> min_force{}, max_deflection{}, steady_state_deflection{};
};

// One contact of a run that may have several (a bounded string can catch the point
// again after it has left). Velocities and K at the end of that contact.
struct ContactRecord {
  double start = 0, end = 0;        // times; end = t_max if the contact had not ended
  bool ended = false;
  double normal_velocity = 0;       // u0' at the end
  double tangential_velocity = 0;   // l' at the end
  double restitution = 0;           // (l'² + u0'²)/(v1² + v2²) at the end
  double error_estimate = 0;        // relative, as Accuracy::error_estimate (0: not estimated)
  std::string end_reason;           // as ContactSummary::end_reason (empty: from `ended`)
};

struct Accuracy {
  double error_estimate = 0;       // relative error the solver believes it made
  std::string method;              // how it was estimated ("richardson", "exact", ...)
  std::optional<double> requested_tol{};  // the tolerance asked for; none with --resolution
  std::optional<bool> tolerance_met{};    // error estimates <= requested_tol (settle_tolerance)
};

struct Diagnostics {
  // |E(t) − E(0)| / E(0) and |P*(t) − P*(0)| / (m V0): the largest over a run, or (integral,
  // and moc on an infinite string, at --tol) at the contact's end, extrapolated over the
  // levels like the answer. The solver's header says which.
  double energy_drift = 0;
  double wave_momentum_drift = 0;
  // false: the solver did not check the balance laws for this scene (a moving load in integral
  // and spectral: the force P and the guide do work they do not account); the drifts are then
  // 0 here and null in the record ("diagnostics.balance_checked": false).
  bool balance_checked = true;
};

struct Cost {
  double wall_seconds = 0;
  long long resolution = 0;        // the finest resolution used (solver's unit)
  long long work = 0;              // solver-specific count (moc: grid-cell updates)
  int levels = 1;                  // Richardson levels
  std::string path;                // which model was used ("fitted-grid", "closed-form", …)
};

// Time series of the point and the energy split; filled when record_trace is set.
struct Trace {
  std::vector<double> t, u0, u0_dot, l, l_dot, contact_force, string_energy, point_energy;
  // δ = u(l, t) − u0 at every node of a compliant contact (empty for the rigid one): the
  // CSV's `compression` column, written only when it is filled. string_energy then excludes
  // the head's potential K δ^(p+1)/(p+1).
  std::vector<double> compression;
  void push(double t_, double u0_, double v, double l_, double w, double f, double es,
            double ep) {
    t.push_back(t_); u0.push_back(u0_); u0_dot.push_back(v); l.push_back(l_);
    l_dot.push_back(w); contact_force.push_back(f); string_energy.push_back(es);
    point_energy.push_back(ep);
  }
  bool empty() const { return t.empty(); }
};

// u(x, t) on a grid at one time.
struct Snapshot {
  double t = 0;
  std::vector<double> x, u;
};

// Which run recorded the trace and the snapshots (filled by the driver when it recorded
// them): one run at one resolution, never extrapolated, so it differs from the contact
// summary (which --tol extrapolates over the levels) by about that level's error. The JSON
// record's "trace_level".
struct TraceLevel {
  long long resolution = 0;  // the recording run's resolution (solver's unit)
  bool extrapolated = false; // a trace is one run: never extrapolated
  std::string description;   // which run, in words ("the best level, not extrapolated; …")
  // max relative difference of that run's end of the first contact from the summary's
  // (t*, u0', l', slide, u0; scaled as the levels compare them: t*, V0, V0, V0 t*, V0 μ);
  // 0 where the summary is that run (--resolution, an exact solver, plain levels).
  double difference_from_summary = 0;
};

struct Outcome {
  std::string solver;
  // How the solver was chosen: "user" (named with --solver, or called directly) or "auto"
  // (--solver auto), and in words why auto took it ("" for "user"). Set by the CLI, not by
  // the solver; the JSON record's "solver_choice" and the summary's "solver choice".
  std::string solver_choice = "user";
  std::string solver_choice_note;
  // The plugin whose solver this is (set by the host that loaded it, app/plugins.hpp; none for
  // a built-in's or a program's solver): the JSON record's "plugin".
  struct Plugin {
    std::string name, version, digest, file;
  };
  std::optional<Plugin> plugin;
  ContactSummary contact;             // the first contact (the earlier contract)
  // Every contact in [0, t_max], in order. Empty means "only the first was simulated";
  // the report then lists `contact` alone. A solver that follows the point after the
  // first separation fills it and sets contacts_complete.
  std::vector<ContactRecord> contacts;
  bool contacts_complete = false;     // true: no further contact is possible, or t_max reached
  // Why the list of contacts stops before that (a later contact the solver could not
  // follow); "" if it does not. The JSON's "contacts_note" (only when not empty).
  std::string contacts_note;
  Accuracy accuracy;
  Diagnostics diagnostics;
  Cost cost;
  Trace trace;
  std::vector<Snapshot> snapshots;
  std::optional<TraceLevel> trace_level;  // set when the trace was recorded (record_trace)
};

// The exception a solver throws when it cannot proceed (work limit, a scene it
// does not support after all, a diverging iteration). Never NaN, never a hang.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What a solver declares about itself, as data: the registry, `stringimpact solvers
// [--json|--markdown]`, the docs' solver table and the conformance suite read it.
struct SolverTraits {
  std::string name;
  std::string summary;                  // one line, for listings and messages
  std::string description;              // what it discretises and where (the docs' solver table)
  // The declared order of one run in 1/n (n the resolution); none for an exact solver.
  std::optional<double> order;
  std::vector<double> error_exponents;  // the error expansion Richardson uses (empty: none)
  // false: the levels converge unevenly, so --tol does not extrapolate; the answer is the
  // finest level and its estimate twice the larger of its last two differences
  // (core/numerics/levels.hpp, plain_levels).
  bool extrapolate = true;
  std::string resolution_unit;          // the unit of --resolution ("" when it has none)
  std::string order_note;               // order and accuracy in words (the docs' solver table)
  // It models a compliant head ([contact] law = "hertz"). The registry refuses such a scene,
  // naming the solver, for one that does not declare it (a plugin built before the key), so
  // that no solver silently answers the rigid contact for it.
  bool compliant_contact = false;
  // It honours impactor.path = "prescribed" (l(t) = position + tangential_speed t, held by a
  // guide) where its supports() accepts the scene. The registry refuses a prescribed path to a
  // solver that does not declare it, unless the path is fixed by symmetry anyway
  // (Scene::path_fixed_by_symmetry: a free and a prescribed path are then the same problem).
  bool prescribed_path = false;
  // It models the moving-load keys (Scene::moving_load: impactor.force, contact.hold, a massless
  // point, a prescribed path with v2 ≠ 0) where its supports() accepts the scene. The registry
  // refuses such a scene to a solver that does not declare it.
  bool moving_load = false;
  // Conformance cases (validation/conformance/conformance.hpp) it cannot do, with the reason; the suite
  // reports them as skipped.
  std::vector<std::pair<std::string, std::string>> skips;
  // Rows of a case it is known to fail, said rather than hidden: the suite reports them as
  // "known-failure" with the reason (and does not fail on them). `scene` is a part of the
  // row's scene description (validation/conformance/conformance.cpp, describe()).
  struct KnownFailure {
    std::string case_name, scene, reason;
  };
  std::vector<KnownFailure> known_failures;
  // How `--solver auto` (the default of run, sweep and critical; app/registry.hpp,
  // choose_solver) ranks it among the solvers that support a scene: an exact reduction first,
  // then the general solvers by auto_rank, lowest first (the declared speed order: moc is the
  // fastest general solver, then integral, then spectral). No rank: never chosen while a
  // ranked solver supports the scene (fd, the teaching solver, and out-of-tree solvers unless
  // they declare one); chosen, in registration order, only when none does.
  bool exact = false;                   // an exact reduction (no discretisation): taken first
  std::optional<int> auto_rank;
  // The finest --tol it reaches on the default scene (0: not declared, any): auto passes
  // over a solver whose finest_tol is above the requested --tol when a later one that
  // supports the scene declares it reaches it (a --tol at a solver's rounding floor goes to
  // one that meets it).
  double finest_tol = 0;
};

template <class S>
concept Solver = requires(const S s, const Scene& scene, const SolverOptions& opt) {
  { S::name } -> std::convertible_to<std::string_view>;
  { S::traits() } -> std::same_as<SolverTraits>;
  { s.supports(scene) } -> std::same_as<Support>;
  { s.solve(scene, opt) } -> std::same_as<Outcome>;
};

}  // namespace stringimpact
