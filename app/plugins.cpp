// app/plugins.cpp — the loaded plugins and what is recorded of them (app/plugins.hpp; the ABI:
// app/plugin.hpp); load_plugin itself is app/plugin_loader.cpp.
#include "app/plugins.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "app/plugin.hpp"

namespace stringimpact {

namespace detail {

std::deque<LoadedPlugin>& plugins_list() {
  static std::deque<LoadedPlugin> list;
  return list;
}

std::string absolute_file(const std::string& path) {
  std::error_code ec;
  std::string file = std::filesystem::absolute(path, ec).lexically_normal().string();
  return ec ? path : file;
}

}  // namespace detail

using detail::absolute_file;
using detail::plugins_list;

namespace {

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

const std::deque<LoadedPlugin>& loaded_plugins() { return plugins_list(); }

const LoadedPlugin* find_loaded_plugin(const std::string& path) {
  const std::string file = absolute_file(path);
  for (const LoadedPlugin& p : plugins_list())
    if (p.file == file) return &p;
  return nullptr;
}

const LoadedPlugin* plugin_of(const SolverEntry& entry) {
  if (!entry.plugin) return nullptr;
  for (const LoadedPlugin& p : plugins_list())
    if (p.file == entry.origin) return &p;
  return nullptr;
}

nlohmann::json plugin_json(const LoadedPlugin& p) {
  return {{"name", p.name},
          {"version", p.plugin_version},
          {"digest", p.digest},
          {"file", p.file},
          {"stringimpact", p.version}};
}

nlohmann::json solver_plugin_json(const SolverEntry& entry) {
  const LoadedPlugin* p = plugin_of(entry);
  return p ? plugin_json(*p) : nlohmann::json(nullptr);
}

std::optional<Outcome::Plugin> outcome_plugin(const SolverEntry& entry) {
  const LoadedPlugin* p = plugin_of(entry);
  if (!p) return std::nullopt;
  return Outcome::Plugin{p->name, p->plugin_version, p->digest, p->file};
}

std::string file_digest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PluginError(path, "cannot be read for its digest");
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a, 64 bits
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 0x100000001b3ULL;
    }
  }
  if (in.bad()) throw PluginError(path, "cannot be read for its digest");
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return std::string("fnv1a64:") + hex;
}

std::string host_plugin_abi() {
  const stringimpact_plugin_v1 host = plugin_descriptor("", nullptr);
  return "plugin ABI " + std::to_string(host.abi) + ", stringimpact " + host.version + ", " +
         host.cxx_abi;
}

std::string validate_plugin_entry(const SolverEntry& e, const std::vector<SolverEntry>& staged) {
  const SolverTraits& t = e.traits;
  if (e.name.empty()) return "a solver without a name (SolverEntry::name and traits.name are empty)";
  const std::string who = "solver '" + e.name + "': ";
  for (const char c : e.name)
    if (static_cast<unsigned char>(c) <= ' ' || c == 0x7f)
      return who + "the name has whitespace or a control character";
  if (e.name == auto_solver_name)
    return who + "the name is reserved (--solver auto chooses among the solvers)";
  if (const SolverEntry* taken = find_solver(e.name)) {
    if (!taken->plugin) return who + "the name is taken by a " + taken->origin + " solver";
    return who + "the name is taken by plugin '" + taken->origin + "'";
  }
  for (const SolverEntry& s : staged)
    if (s.name == e.name) return who + "registered twice by this plugin";
  if (t.name != e.name) return who + "traits.name is '" + t.name + "', not the entry's name";
  if (!e.supports || !e.solve) return who + "supports and solve must both be set";
  if (e.summary.empty()) return who + "no summary (traits.summary: one line, for the listings)";
  if (t.order && !(std::isfinite(*t.order) && *t.order > 0))
    return who + "traits.order = " + num(*t.order) +
           ": an order must be positive and finite (none for an exact solver)";
  for (const double x : t.error_exponents)
    if (!(std::isfinite(x) && x > 0))
      return who + "traits.error_exponents has " + num(x) + ": exponents must be positive and finite";
  if (!(std::isfinite(t.finest_tol) && t.finest_tol >= 0))
    return who + "traits.finest_tol = " + num(t.finest_tol) + ": must be finite and not negative";
  if (t.auto_rank && *t.auto_rank < 0)
    return who + "traits.auto_rank = " + std::to_string(*t.auto_rank) + ": must not be negative";
  return "";
}

}  // namespace stringimpact
