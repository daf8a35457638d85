// app/registry.cpp — every built-in solver. Adding one: one line below.
#include "app/registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <optional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "characteristics/moc.hpp"
#include "core/report.hpp"
#include "spectral/spectral.hpp"
#include "validation/exact/analytic.hpp"
#include "convolution/integral.hpp"
#include "fd/fd.hpp"

namespace stringimpact {

namespace {
// A solver that does not declare the compliant contact (SolverTraits::compliant_contact) is
// refused a scene with one, in its supports() and its solve(), whatever its own code says: a
// plugin built before [contact] existed would otherwise answer the rigid contact for it.
void guard_compliant(SolverEntry& e) {
  if (e.traits.compliant_contact || !e.supports || !e.solve) return;
  const std::string why = e.name + ": the compliant contact ([contact] law = \"hertz\") is "
                                   "not modelled by this solver (its traits do not declare "
                                   "compliant_contact)";
  e.supports = [inner = std::move(e.supports), why](const Scene& sc) {
    return sc.contact.compliant() ? Support::no(why) : inner(sc);
  };
  e.solve = [inner = std::move(e.solve), why](const Scene& sc, const SolverOptions& o) {
    if (sc.contact.compliant()) throw SolverError(why);
    return inner(sc, o);
  };
}

// Likewise a prescribed path (impactor.path = "prescribed") for a solver whose traits do not
// declare prescribed_path, except where symmetry fixes the path anyway.
void guard_prescribed_path(SolverEntry& e) {
  if (e.traits.prescribed_path || !e.supports || !e.solve) return;
  const std::string why = e.name + ": a prescribed path (impactor.path = \"prescribed\") is not "
                                   "modelled by this solver (its traits do not declare "
                                   "prescribed_path), and here the path would differ from a free "
                                   "one (a skew impact, or ends at unequal distances)";
  const auto refused = [](const Scene& sc) {
    return sc.impactor.prescribed() && !sc.path_fixed_by_symmetry();
  };
  e.supports = [inner = std::move(e.supports), why, refused](const Scene& sc) {
    return refused(sc) ? Support::no(why) : inner(sc);
  };
  e.solve = [inner = std::move(e.solve), why, refused](const Scene& sc, const SolverOptions& o) {
    if (refused(sc)) throw SolverError(why);
    return inner(sc, o);
  };
}

// Likewise a moving load (Scene::moving_load: impactor.force, contact.hold, a massless point,
// a prescribed path with v2 != 0) for a solver whose traits do not declare moving_load.
void guard_moving_load(SolverEntry& e) {
  if (e.traits.moving_load || !e.supports || !e.solve) return;
  const std::string why = e.name + ": a moving load (impactor.force > 0, contact.hold, "
                                   "impactor.mass = 0 or a prescribed path with tangential_speed "
                                   "!= 0) is not modelled by this solver (its traits do not "
                                   "declare moving_load)";
  e.supports = [inner = std::move(e.supports), why](const Scene& sc) {
    return sc.moving_load() ? Support::no(why) : inner(sc);
  };
  e.solve = [inner = std::move(e.solve), why](const Scene& sc, const SolverOptions& o) {
    if (sc.moving_load()) throw SolverError(why);
    return inner(sc, o);
  };
}

template <Solver S>
SolverEntry built_in() {
  SolverEntry e = make_entry<S>();
  e.origin = "built-in";
  guard_compliant(e);
  guard_prescribed_path(e);
  guard_moving_load(e);
  return e;
}

std::deque<SolverEntry>& entries() {
  // The order of listings; `--solver auto` (the default) ranks them by their traits.
  // Moved in, not copied from an initializer list (every trait string twice, at the start
  // of every run).
  static std::deque<SolverEntry> list = [] {
    std::deque<SolverEntry> l;
    l.push_back(built_in<characteristics::MocSolver>());
    l.push_back(built_in<spectral::SpectralSolver>());
    l.push_back(built_in<convolution::IntegralSolver>());
    l.push_back(built_in<validation::AnalyticSolver>());
    l.push_back(built_in<fd::FdSolver>());
    return l;
  }();
  return list;
}
}  // namespace

const std::deque<SolverEntry>& solver_registry() { return entries(); }

const SolverEntry* find_solver(std::string_view name) {
  for (const auto& e : solver_registry())
    if (e.name == name) return &e;
  return nullptr;
}

Support support_of(const SolverEntry& e, const Scene& scene) {
  try {
    return e.supports(scene);
  } catch (const std::exception& ex) {  // a stub or a bug that throws counts as "no"
    return Support::no(std::string("supports() failed: ") + ex.what());
  }
}

std::vector<const SolverEntry*> auto_order() {
  std::vector<const SolverEntry*> out;
  for (const auto& e : solver_registry())
    if (!e.plugin) out.push_back(&e);  // a plugin's solver: only when named
  // stable: registration order among equals (and among the unranked).
  std::stable_sort(out.begin(), out.end(), [](const SolverEntry* x, const SolverEntry* y) {
    const auto key = [](const SolverEntry* e) {
      return std::pair{!e->traits.exact,
                       e->traits.auto_rank.value_or(std::numeric_limits<int>::max())};
    };
    return key(x) < key(y);
  });
  return out;
}

namespace {

// Why auto took `e`, given the ranked solvers before it that refused.
std::string choice_note(const SolverEntry& e, bool scan) {
  const std::string what = scan ? "every scene of the scan" : "the scene";
  if (e.traits.exact) return "an exact reduction of " + what;
  if (e.traits.auto_rank)
    return "no exact reduction of " + what + "; the fastest solver that supports " +
           (scan ? "them all" : "it");
  return "no ranked solver supports " + what + "; the first that does";
}

}  // namespace

AutoChoice choose_solver(const std::vector<Scene>& scenes, std::optional<double> tol) {
  AutoChoice c;
  std::string reasons;
  const SolverEntry* first = nullptr;  // the first that supports them, whatever its reach
  std::string passed;                  // the supporting ones passed over for --tol
  const auto tol_text = [&] {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", *tol);
    return std::string(buf);
  };
  for (const SolverEntry* e : auto_order()) {
    std::string why;
    for (const Scene& sc : scenes)
      if (const Support s = support_of(*e, sc); !s) {
        why = s.reason;
        break;
      }
    if (!why.empty()) {
      reasons += "\n  " + e->name + ": " + why;
      continue;
    }
    // An unranked solver is taken only where no ranked one supports the scene(s), whatever
    // the reach of the ranked ones (fd at --tol 1e-15 on central impact: not in place of
    // analytic).
    if (first && !e->traits.exact && !e->traits.auto_rank) continue;
    if (!first) first = e;
    if (tol && e->traits.finest_tol > *tol) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s%s (its finest --tol is %.3g)", passed.empty() ? "" : ", ",
                    e->name.c_str(), e->traits.finest_tol);
      passed += buf;
      continue;
    }
    c.entry = e;
    c.note = choice_note(*e, scenes.size() > 1);
    if (!passed.empty())
      c.note = "the fastest solver that supports " +
               std::string(scenes.size() > 1 ? "every scene of the scan" : "the scene") +
               " and declares reaching --tol " + tol_text() + "; passed over: " + passed;
    return c;
  }
  if (first) {  // reached only with a --tol: without one the first that supports them returns
    c.entry = first;
    c.note = choice_note(*first, scenes.size() > 1) + "; no solver that supports " +
             std::string(scenes.size() > 1 ? "them" : "it") + " declares reaching --tol " +
             tol_text();
    return c;
  }
  c.note = "no registered solver supports " +
           std::string(scenes.size() > 1 ? "every scene of the scan" : "this scene") + ":" +
           reasons;
  return c;
}

AutoChoice choose_solver(const Scene& scene, std::optional<double> tol) {
  return choose_solver(std::vector<Scene>{scene}, tol);
}

namespace {

// Why `entry` cannot join the registry and the entries of `batch` before it ("" if it can).
std::string registration_problem(const SolverEntry& entry, const std::vector<SolverEntry>& batch,
                                 std::size_t index) {
  if (entry.name.empty()) return "a solver needs a name";
  if (entry.name == auto_solver_name)
    return "'" + entry.name + "' is reserved (--solver auto chooses among the solvers)";
  if (find_solver(entry.name))
    return "a solver named '" + entry.name + "' is registered already";
  for (std::size_t i = 0; i < index; ++i)
    if (batch[i].name == entry.name) return "a solver named '" + entry.name + "' comes twice";
  if (!entry.supports || !entry.solve) return "'" + entry.name + "' needs supports and solve";
  return "";
}

}  // namespace

void register_solvers(std::vector<SolverEntry> batch) {
  for (std::size_t i = 0; i < batch.size(); ++i)
    if (const std::string why = registration_problem(batch[i], batch, i); !why.empty())
      throw std::invalid_argument("register_solver: " + why);
  auto& list = entries();
  const std::size_t before = list.size();
  try {
    for (SolverEntry& e : batch) {
      if (e.origin.empty()) e.origin = "program";
      guard_compliant(e);
      guard_prescribed_path(e);
      guard_moving_load(e);
      list.push_back(std::move(e));
    }
  } catch (...) {  // all or none
    while (list.size() > before) list.pop_back();
    throw;
  }
}

void register_solver(SolverEntry entry) {
  std::vector<SolverEntry> one;
  one.push_back(std::move(entry));
  register_solvers(std::move(one));
}

namespace {

// The driver's policy for `e` on `scene` at the default --tol (null: not driven, or the
// settings refused the scene).
nlohmann::json policy_json(const SolverEntry& e, const Scene& scene) {
  if (!e.settings) return nullptr;
  DriverSettings d;
  try {
    d = e.settings(scene, SolverOptions{});
  } catch (const std::exception&) {
    return nullptr;
  }
  if (d.exact) return {{"schedule", "exact"}, {"declared_error", d.exact->error}};
  const LevelSettings& l = d.levels;
  return {{"schedule", !d.extrapolate ? "plain levels" : l.fine_sequence ? "bulirsch" : "doubling"},
          {"error_exponents", l.exponents},
          {"first_level", l.n_start},
          {"max_levels", l.max_levels},
          {"min_levels", l.least_levels(false)},
          {"patience", l.patience},
          {"keep_finest", l.keep_finest},
          {"safety", d.safety},
          {"short_table_factor", l.short_table_factor},
          {"irregular_factor", l.irregular_factor},
          {"irregular_answer_factor", l.irregular_answer_factor},
          {"rate_safety", l.rate_safety},
          {"rounding_per_step", l.rounding_per_step}};
}

}  // namespace

nlohmann::json solvers_json(const Scene& scene) {
  nlohmann::json list = nlohmann::json::array();
  const SolverEntry* chosen = choose_solver(scene).entry;
  for (const auto& e : solver_registry()) {
    const Support s = support_of(e, scene);
    const SolverTraits& t = e.traits;
    nlohmann::json j = {{"name", e.name},
                        {"summary", e.summary},
                        {"origin", e.origin},
                        {"order", t.order ? nlohmann::json(*t.order) : nlohmann::json(nullptr)},
                        {"error_exponents", t.error_exponents},
                        {"resolution_unit", t.resolution_unit.empty()
                                                ? nlohmann::json(nullptr)
                                                : nlohmann::json(t.resolution_unit)},
                        {"order_note", t.order_note},
                        {"default", &e == chosen},
                        {"exact", t.exact},
                        {"compliant", t.compliant_contact},
                        {"prescribed_path", t.prescribed_path},
                        {"moving_load", t.moving_load},
                        {"auto_rank", t.auto_rank ? nlohmann::json(*t.auto_rank)
                                                  : nlohmann::json(nullptr)},
                        {"finest_tol", t.finest_tol > 0 ? nlohmann::json(t.finest_tol)
                                                        : nlohmann::json(nullptr)},
                        {"supports", s.ok},
                        {"reason", s.ok ? nlohmann::json(nullptr) : nlohmann::json(s.reason)}};
    j["policy"] = s.ok ? policy_json(e, scene) : nlohmann::json(nullptr);
    list.push_back(std::move(j));
  }
  return list;
}

std::string solvers_markdown() {
  std::string out =
      "| name | what | `--resolution` unit | order | compliant head | moving load |\n"
      "|---|---|---|---|---|---|\n";
  const SolverEntry* chosen =
      choose_solver(parse_scene(default_scene_toml(), {}, "<default scene>")).entry;
  for (const auto& e : solver_registry()) {
    const SolverTraits& t = e.traits;
    out += "| `" + e.name + "`" + (&e == chosen ? " (default)" : "") + " | " +
           (t.description.empty() ? t.summary : t.description) +
           (e.plugin ? " (plugin " + e.origin + "; only when named)" : "") + " | " +
           (t.resolution_unit.empty() ? "—" : t.resolution_unit) + " | " + t.order_note + " | " +
           (t.compliant_contact ? "yes" : "no") + " | " + (t.moving_load ? "yes" : "no") + " |\n";
  }
  return out;
}

Outcome solve_scan_point(const SolverEntry& entry, const Scene& scene, const SolverOptions& opt,
                         NotEnded not_ended) {
  const auto num = [](double x) {
    std::ostringstream os;
    os << x;
    return os.str();
  };
  Outcome o = entry.solve(scene, opt);
  if (o.solver.empty()) o.solver = entry.name;
  settle_tolerance(o, opt);
  const bool never = scene.contact_never_ends();
  // A held contact and a massless moving force last to run.t_max by design: the state there
  // is the answer (a sweep of them records it; there is no duration to scan for jumps).
  if (!o.contact.ended && (scene.contact.hold || scene.impactor.massless())) return o;
  if (!o.contact.ended) {
    if (never && not_ended == NotEnded::keep_if_never_ends) return o;
    if (never)
      throw SolverError(std::string("the contact never ends on this scene (") +
                        (scene.contact.compliant()
                             ? "a linear spring with damping ratio sqrt(K m)/(4 rho a) >= 1 on "
                               "an infinite string without a support: overdamped"
                             : "no support on an infinite string: the force decays like "
                               "e^(-t/mu)") +
                        "), so it has no duration to scan; sweep --grid records the state at "
                        "run.t_max instead");
    throw SolverError("the contact had not ended by run.t_max = " + num(scene.run.t_max) +
                      " (raise it, e.g. --set run.t_max=" + num(4 * scene.run.t_max) + ")");
  }
  if (!std::isfinite(o.contact.duration)) throw SolverError("non-finite contact duration");
  return o;
}

ResolvedSolver resolve_solver(std::string_view name, const std::vector<Scene>& scenes,
                              std::optional<double> tol, std::string_view option) {
  ResolvedSolver r;
  if (name == auto_solver_name && !scenes.empty()) {
    const AutoChoice c = choose_solver(scenes, tol);
    r.entry = c.entry;
    r.choice = "auto";
    if (c.entry)
      r.note = c.note;
    else
      r.error = std::string(option) + " auto: " + c.note;
    return r;
  }
  r.choice = "user";
  if ((r.entry = find_solver(name))) return r;
  std::string names;
  for (const auto& e : solver_registry()) names += (names.empty() ? "" : ", ") + e.name;
  r.error = "unknown solver '" + std::string(name) + "'; available: " + names + ", or auto";
  return r;
}

}  // namespace stringimpact
