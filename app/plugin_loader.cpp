// app/plugin_loader.cpp — load_plugin (app/plugins.hpp): dlopen, the descriptor's checks, the
// staged registration. Its own file, so that a program that records plugins but never loads one
// (the static stringimpact, app/main.cpp) does not link dlopen.
#include <dlfcn.h>
#include <sys/stat.h>

#include <algorithm>
#include <deque>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "app/plugin.hpp"
#include "app/plugins.hpp"

namespace stringimpact {

using detail::absolute_file;
using detail::plugins_list;

namespace {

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
