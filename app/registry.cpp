// app/registry.cpp — every built-in solver. Adding one: one line below.
#include "app/registry.hpp"

#include <deque>
#include <stdexcept>

#include "characteristics/moc.hpp"
#include "spectral/spectral.hpp"
#include "validation/analytic.hpp"
#include "convolution/integral.hpp"
#include "fd/fd.hpp"

namespace stringimpact {

namespace {
std::deque<SolverEntry>& entries() {
  // The first entry is the default of `stringimpact run`.
  static std::deque<SolverEntry> list = {
      make_entry<characteristics::MocSolver>(),
      make_entry<spectral::SpectralSolver>(),
      make_entry<convolution::IntegralSolver>(),
      make_entry<validation::AnalyticSolver>(),
      make_entry<fd::FdSolver>(),
  };
  return list;
}
}  // namespace

const std::deque<SolverEntry>& solver_registry() { return entries(); }

const SolverEntry* find_solver(std::string_view name) {
  for (const auto& e : solver_registry())
    if (e.name == name) return &e;
  return nullptr;
}

void register_solver(SolverEntry entry) {
  if (entry.name.empty()) throw std::invalid_argument("register_solver: a solver needs a name");
  if (find_solver(entry.name))
    throw std::invalid_argument("register_solver: a solver named '" + entry.name +
                                "' is registered already");
  if (!entry.supports || !entry.solve)
    throw std::invalid_argument("register_solver: '" + entry.name + "' needs supports and solve");
  entries().push_back(std::move(entry));
}

nlohmann::json solvers_json(const Scene& scene) {
  nlohmann::json list = nlohmann::json::array();
  bool first = true;
  for (const auto& e : solver_registry()) {
    Support s;
    try {
      s = e.supports(scene);
    } catch (const std::exception& ex) {  // a stub or a bug that throws counts as "no"
      s = Support::no(std::string("supports() failed: ") + ex.what());
    }
    const SolverTraits& t = e.traits;
    nlohmann::json j = {{"name", e.name},
                        {"summary", e.summary},
                        {"order", t.order ? nlohmann::json(*t.order) : nlohmann::json(nullptr)},
                        {"error_exponents", t.error_exponents},
                        {"resolution_unit", t.resolution_unit.empty()
                                                ? nlohmann::json(nullptr)
                                                : nlohmann::json(t.resolution_unit)},
                        {"order_note", t.order_note},
                        {"default", first},
                        {"supports", s.ok},
                        {"reason", s.ok ? nlohmann::json(nullptr) : nlohmann::json(s.reason)}};
    list.push_back(std::move(j));
    first = false;
  }
  return list;
}

std::string solvers_markdown() {
  std::string out = "| name | what | `--resolution` unit | order |\n|---|---|---|---|\n";
  bool first = true;
  for (const auto& e : solver_registry()) {
    const SolverTraits& t = e.traits;
    out += "| `" + e.name + "`" + (first ? " (default)" : "") + " | " +
           (t.description.empty() ? t.summary : t.description) + " | " +
           (t.resolution_unit.empty() ? "—" : t.resolution_unit) + " | " + t.order_note + " |\n";
    first = false;
  }
  return out;
}

}  // namespace stringimpact
