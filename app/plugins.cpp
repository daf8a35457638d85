// app/plugins.cpp — the plugin loader (app/plugins.hpp; the ABI: app/plugin.hpp).
#include "app/plugins.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "app/plugin.hpp"

namespace stringimpact {

namespace {

std::deque<LoadedPlugin>& plugins_list() {
  static std::deque<LoadedPlugin> list;
  return list;
}

// The dlopen handle of each loaded plugin, for "the same library, loaded twice" (dlopen returns
// the handle it has for a file already loaded, under whatever path or link).
std::vector<void*>& handles() {
  static std::vector<void*> h;
  return h;
}

std::string layout_text(const stringimpact_plugin_layout& l) {
  std::ostringstream os;
  os << "SolverEntry " << l.solver_entry << ", SolverTraits " << l.solver_traits << ", Scene "
     << l.scene << ", SolverOptions " << l.solver_options << ", Outcome " << l.outcome
     << ", Support " << l.support << ", DriverSettings " << l.driver_settings << " bytes";
  return os.str();
}

bool same_layout(const stringimpact_plugin_layout& a, const stringimpact_plugin_layout& b) {
  return a.solver_entry == b.solver_entry && a.solver_traits == b.solver_traits &&
         a.scene == b.scene && a.solver_options == b.solver_options && a.outcome == b.outcome &&
         a.support == b.support && a.driver_settings == b.driver_settings;
}

// A C string from the plugin, or a placeholder.
std::string text(const char* s, const char* none = "(none)") { return s ? s : none; }

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

// Stages the plugin's entries; the loader validates and commits them.
class StagingRegistrar final : public PluginRegistrar {
 public:
  void add(SolverEntry entry) override { staged.push_back(std::move(entry)); }
  using PluginRegistrar::add;
  std::vector<SolverEntry> staged;
};

// Closes `handle` when the load fails (after every object of the plugin is gone).
struct CloseOnFailure {
  void* handle;
  bool keep = false;
  ~CloseOnFailure() {
    if (handle && !keep) dlclose(handle);
  }
};

}  // namespace

const std::deque<LoadedPlugin>& loaded_plugins() { return plugins_list(); }

namespace {
std::string absolute_file(const std::string& path) {
  std::error_code ec;
  std::string file = std::filesystem::absolute(path, ec).lexically_normal().string();
  return ec ? path : file;
}
}  // namespace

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

const LoadedPlugin& load_plugin(const std::string& path) {
  const auto fail = [&](const std::string& reason) -> PluginError { return {path, reason}; };
  if (path.empty()) throw fail("an empty path");

  // A file, never a name for the loader's search (dlopen searches for a name without '/').
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw fail(std::string("cannot open: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw fail("is a directory, not a shared library");
  const std::string file = absolute_file(path);
  const std::string digest = file_digest(path);  // before dlopen: the bytes that are loaded
  const std::string dl_path = path.find('/') == std::string::npos ? "./" + path : path;

  dlerror();
  void* handle = dlopen(dl_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    throw fail(std::string("not a loadable shared library: ") + (err ? err : "dlopen failed"));
  }
  CloseOnFailure closer{handle};

  dlerror();
  void* sym = dlsym(handle, STRINGIMPACT_PLUGIN_ENTRY_SYMBOL);
  if (!sym)
    throw fail("not a stringimpact plugin: no entry point '" STRINGIMPACT_PLUGIN_ENTRY_SYMBOL
               "' (define it with STRINGIMPACT_PLUGIN, app/plugin.hpp)");
  stringimpact_plugin_entry_fn entry;
  static_assert(sizeof entry == sizeof sym);
  std::memcpy(&entry, &sym, sizeof entry);
  const stringimpact_plugin_v1* d = entry();
  if (!d) throw fail("its entry point returned no descriptor");

  // The first two fields, in every ABI; the rest only once the ABI is ours.
  const stringimpact_plugin_v1 host = plugin_descriptor("", nullptr);
  const std::string built_for = "plugin ABI " + std::to_string(d->abi) + ", stringimpact " +
                                text(d->version, "(no version)");
  if (d->abi != host.abi)
    throw fail("built for " + built_for + "; this stringimpact loads " + host_plugin_abi() +
               ": rebuild the plugin against this installation");
  if (text(d->version, "") != host.version)
    throw fail("built for stringimpact " + text(d->version, "(no version)") +
               "; this is stringimpact " + host.version +
               ": rebuild the plugin against this installation");
  if (text(d->cxx_abi, "") != host.cxx_abi)
    throw fail("built for the C++ library ABI '" + text(d->cxx_abi) + "'; this stringimpact has '" +
               host.cxx_abi + "'");
  if (!same_layout(d->layout, host.layout))
    throw fail("its headers differ from this stringimpact's (" + layout_text(d->layout) +
               "; here " + layout_text(host.layout) +
               "): rebuild the plugin against this installation");
  if (!d->register_solvers) throw fail("its descriptor has no register_solvers function");
  const std::string name = text(d->name, "");

  std::vector<SolverEntry> staged;
  {
    StagingRegistrar r;
    try {
      d->register_solvers(r);
    } catch (const std::exception& e) {
      throw fail(std::string("its registration threw: ") + e.what());
    } catch (...) {
      throw fail("its registration threw an exception that is not a std::exception");
    }
    staged = std::move(r.staged);
  }
  // From here on a failure must destroy `staged` (the plugin's code) before the dlclose:
  // the closer is declared before it, so it runs after.
  if (staged.empty()) throw fail("it registered no solver");
  std::vector<SolverEntry> checked;
  for (SolverEntry& e : staged) {
    std::string why = validate_plugin_entry(e, checked);
    if (!why.empty()) {
      if (const SolverEntry* taken = find_solver(e.name);
          taken && taken->plugin && std::ranges::find(handles(), handle) != handles().end())
        why += " (the same library, loaded twice)";
      throw fail(why);
    }
    e.origin = file;
    e.plugin = true;
    // Whatever its solve throws is that solver's failure (exit 3), as a built-in's SolverError:
    // a std::logic_error of a plugin is not an internal error of the host.
    e.solve = [inner = std::move(e.solve), who = e.name](const Scene& sc,
                                                        const SolverOptions& o) -> Outcome {
      try {
        return inner(sc, o);
      } catch (const SolverError&) {
        throw;
      } catch (const SceneError&) {
        throw;
      } catch (const std::exception& ex) {
        throw SolverError(std::string("its solve threw: ") + ex.what());
      } catch (...) {
        throw SolverError("its solve threw an exception that is not a std::exception");
      }
    };
    checked.push_back(std::move(e));
  }

  LoadedPlugin loaded{path, file, name, text(d->version), text(d->plugin_version, "unversioned"),
                      digest, {}};
  for (const SolverEntry& e : checked) loaded.solvers.push_back(e.name);
  try {
    register_solvers(std::move(checked));  // all or none
  } catch (const std::exception& e) {
    throw fail(e.what());
  }
  closer.keep = true;  // its solvers' code is in it: loaded for good
  handles().push_back(handle);
  plugins_list().push_back(std::move(loaded));
  return plugins_list().back();
}

}  // namespace stringimpact
