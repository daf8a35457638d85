// app/plugins.hpp — the host's plugin loader (issue 25): solvers from shared libraries built
// with stringimpact_add_plugin against the installed package (the ABI: app/plugin.hpp).
//
// load_plugin(path): dlopen(RTLD_NOW | RTLD_LOCAL), dlsym("stringimpact_plugin_entry"), the
// descriptor's ABI, version, C++ ABI and layout checked against this program's, the plugin's
// register_solvers called with a registrar that stages the entries, every entry validated
// (validate_plugin_entry), and only then all of them committed to the registry at once
// (register_solvers, app/registry.hpp). Any failure throws PluginError — "plugin 'PATH':
// REASON" — with nothing registered and the library closed again. A loaded plugin stays loaded
// (its solvers' code is in it). Its solvers have SolverEntry::plugin set: `--solver auto` never
// chooses them (auto_order), only a --solver that names them.
//
// Call before the registry is used from several threads (as register_solver). Used by the CLI
// (app/main.cpp: --plugin, STRINGIMPACT_PLUGINS) and meant for the Python module too.
#pragma once

#include <algorithm>
#include <cstddef>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/registry.hpp"

namespace stringimpact {

class PluginError : public std::runtime_error {
 public:
  PluginError(std::string path, std::string reason)
      : std::runtime_error("plugin '" + path + "': " + reason),
        path_(std::move(path)),
        reason_(std::move(reason)) {}
  const std::string& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string path_, reason_;
};

struct LoadedPlugin {
  std::string path;                  // as given
  std::string file;                  // its absolute path (the solvers' SolverEntry::origin)
  std::string name;                  // the descriptor's name
  std::string version;               // the stringimpact version it was built for (= ours)
  std::string plugin_version;        // its own (stringimpact_add_plugin VERSION)
  std::string digest;                // of the file's bytes when loaded: file_digest()
  std::vector<std::string> solvers;  // the names it registered, in its order
};

// Loads the plugin at `path` (a file path: one without a '/' is taken relative to the working
// directory, never searched for on the library path) and registers its solvers; throws
// PluginError.
const LoadedPlugin& load_plugin(const std::string& path);

// Every plugin loaded so far, in load order (a deque: references stay valid).
const std::deque<LoadedPlugin>& loaded_plugins();

namespace detail {
// The loader's own (app/plugins.cpp, app/plugin_loader.cpp): the list behind loaded_plugins(),
// and a path made absolute and normal (LoadedPlugin::file).
std::deque<LoadedPlugin>& plugins_list();
std::string absolute_file(const std::string& path);
}  // namespace detail

// The loaded plugin whose file is `path` (made absolute, as LoadedPlugin::file), or nullptr:
// for hosts that load idempotently (the Python module's load_plugin, a Dask worker).
const LoadedPlugin* find_loaded_plugin(const std::string& path);

// The plugin that registered `entry` (nullptr for a built-in's or a program's solver).
const LoadedPlugin* plugin_of(const SolverEntry& entry);

// What identifies a plugin in a record, a sweep manifest or a message:
//   {"name", "version" (its own), "digest", "file", "stringimpact" (the version built for)}.
// Two loads are the same plugin when name, version and digest agree (the file may move).
nlohmann::json plugin_json(const LoadedPlugin& p);
// plugin_json of the plugin of `entry`, or null for a solver that no plugin registered.
nlohmann::json solver_plugin_json(const SolverEntry& entry);

// The Outcome::plugin of a run of `entry` (none for a solver that no plugin registered).
std::optional<Outcome::Plugin> outcome_plugin(const SolverEntry& entry);

// "fnv1a64:" and 16 hex digits, of the bytes of the file at `path` (an identity of the build,
// not a cryptographic hash); throws PluginError when it cannot be read.
std::string file_digest(const std::string& path);

// The paths of a STRINGIMPACT_PLUGINS value: ':'-separated, empty parts skipped. (Inline: a
// statically linked program, which refuses plugins, uses it without linking the loader.)
inline std::vector<std::string> plugin_path_list(std::string_view value) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= value.size()) {
    const std::size_t end = std::min(value.find(':', start), value.size());
    if (end > start) out.emplace_back(value.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// The reason a plugin's entry cannot be registered ("" if it can): a name (not empty, not
// "auto", no whitespace or control characters, not taken by a registered solver, by another
// plugin or by an earlier entry of `staged`), supports and solve set, name = traits.name, a
// summary, an order (if any) positive and finite, the error exponents positive and finite,
// finest_tol finite and not negative, auto_rank (if any) not negative.
std::string validate_plugin_entry(const SolverEntry& entry, const std::vector<SolverEntry>& staged);

// What this program accepts (for messages and `--version`-like listings): "ABI 1, stringimpact
// 0.1.0, libstdc++ cxx11-abi=1".
std::string host_plugin_abi();

}  // namespace stringimpact
