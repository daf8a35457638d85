// app/plugin.hpp — the plugin ABI: a solver of your own in a shared library that the installed
// `stringimpact` loads at run time (`stringimpact --plugin LIB`, STRINGIMPACT_PLUGINS; issue 25).
//
// Writing one (examples/out-of-tree-solver/h0_euler_plugin.cpp):
//
//   #include "app/plugin.hpp"
//   static void register_solvers(stringimpact::PluginRegistrar& r) {
//     r.add<h0euler::H0EulerSolver>();          // any Solver (core/solver.hpp), or a SolverEntry
//   }
//   STRINGIMPACT_PLUGIN("h0_euler_plugin", register_solvers)
//
// and, in CMake, after find_package(stringimpact): stringimpact_add_plugin(NAME SOURCES …)
// (cmake/stringimpact_plugin.cmake), which builds a MODULE library with the definitions below.
//
// The design — who owns what:
// - The host owns the one registry (app/registry.cpp, inside the program or the Python module).
//   A plugin never links stringimpact::registry and never calls register_solver(): it would
//   register into a copy of its own that the host never sees. Instead its single exported
//   symbol, the C function `stringimpact_plugin_entry`, returns a descriptor; the host's loader
//   (app/plugins.hpp) checks it and calls its `register_solvers` with a PluginRegistrar of the
//   host's, which only *stages* the SolverEntry objects the plugin builds (make_entry, the same
//   header code a built-in uses). The loader validates them all and commits them to the
//   registry at once (register_solvers in app/registry.hpp: all or none).
// - The entries' code (the std::function bodies) lives in the plugin, which therefore stays
//   loaded for the life of the process. What the plugin needs of core (units, the driver's
//   helpers) is linked into it from the static libraries, hidden (-fvisibility=hidden,
//   --exclude-libs,ALL), so it exports nothing else and interposes on nothing; it is loaded
//   RTLD_NOW | RTLD_LOCAL. Core holds no state that host and plugin would have to share.
// - Across the boundary go C++ objects (SolverEntry, Scene, Outcome, SolverOptions, exceptions),
//   so host and plugin must share one C and C++ runtime: the host is a dynamically linked
//   program (stringimpact-plugins, to which the static stringimpact of a default build hands
//   every plugin run; or stringimpact itself with STRINGIMPACT_FAST_START=OFF; a CLI built with
//   STRINGIMPACT_STATIC_CLI=ON refuses plugins) or a shared object in one (the Python module),
//   and the plugin links the same libstdc++.
// - What is checked before any C++ object of the plugin is touched, each refusal naming the
//   file and the reason: the descriptor's `abi` (STRINGIMPACT_PLUGIN_ABI, bumped whenever this
//   descriptor or the types it carries change incompatibly), the stringimpact version the
//   plugin was built against (STRINGIMPACT_PLUGIN_VERSION, project(VERSION) of the package,
//   which must equal the host's: 0.x, the headers change between releases), the C++ standard
//   library and its ABI (cxx_abi below), and the sizes of the types that cross (layout), which
//   catch headers that differ from the host's without a version bump.
//
// The first two fields of every descriptor version are `abi` and `version`, forever: a host
// reads them from a plugin of any ABI to say what it was built for.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "app/registry.hpp"
#include "core/numerics/driver.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

// The plugin ABI this header describes. A test may define another to build a plugin the host
// must refuse; nothing else should.
#ifndef STRINGIMPACT_PLUGIN_ABI
#define STRINGIMPACT_PLUGIN_ABI 1
#endif

// The stringimpact version the plugin is built against: set by stringimpact::plugin (the
// target stringimpact_add_plugin links), from the package's project(VERSION).
#ifndef STRINGIMPACT_PLUGIN_VERSION
#error "app/plugin.hpp: STRINGIMPACT_PLUGIN_VERSION is not defined: build the plugin with stringimpact_add_plugin() (or link the target stringimpact::plugin)"
#endif

// The plugin's own version (its solvers' version, recorded in sweep manifests and run records
// beside the file's digest): set by stringimpact_add_plugin(NAME VERSION V …), by default the
// plugin project's project(VERSION); "unversioned" when neither is given.
#ifndef STRINGIMPACT_PLUGIN_OWN_VERSION
#define STRINGIMPACT_PLUGIN_OWN_VERSION "unversioned"
#endif

#define STRINGIMPACT_PLUGIN_STR2(x) #x
#define STRINGIMPACT_PLUGIN_STR(x) STRINGIMPACT_PLUGIN_STR2(x)

// The C++ standard library and the parts of its ABI that change the layout of what crosses
// (std::string, std::function, the containers). The compiler's own mangling ABI
// (__GXX_ABI_VERSION) does not matter: no C++ symbol is resolved between host and plugin.
#if defined(_LIBCPP_VERSION)
#define STRINGIMPACT_PLUGIN_CXX_ABI "libc++ abi " STRINGIMPACT_PLUGIN_STR(_LIBCPP_ABI_VERSION)
#elif defined(__GLIBCXX__)
#if defined(_GLIBCXX_DEBUG)
#define STRINGIMPACT_PLUGIN_CXX_DEBUG " debug-mode"
#else
#define STRINGIMPACT_PLUGIN_CXX_DEBUG ""
#endif
#define STRINGIMPACT_PLUGIN_CXX_ABI                                                   \
  "libstdc++ cxx11-abi=" STRINGIMPACT_PLUGIN_STR(_GLIBCXX_USE_CXX11_ABI) \
      STRINGIMPACT_PLUGIN_CXX_DEBUG
#else
#define STRINGIMPACT_PLUGIN_CXX_ABI "unknown C++ standard library"
#endif

namespace stringimpact {

// Where the plugin's solvers go: the host's, handed to the plugin's register_solvers. add()
// stages an entry; nothing is registered until the plugin has returned and every entry has
// passed the loader's checks (app/plugins.hpp).
class PluginRegistrar {
 public:
  virtual void add(SolverEntry entry) = 0;
  // A Solver (core/solver.hpp; a Driven<D> discretisation or a hand-written one), made an
  // entry here, in the plugin, exactly as a built-in is.
  template <Solver S>
  void add(S solver = S{}) {
    add(make_entry<S>(std::move(solver)));
  }

 protected:
  ~PluginRegistrar() = default;
};

}  // namespace stringimpact

// The sizes of the types that cross, as the plugin's compiler saw them.
struct stringimpact_plugin_layout {
  std::uint32_t solver_entry, solver_traits, scene, solver_options, outcome, support,
      driver_settings;
};

// What `stringimpact_plugin_entry` returns (ABI 1).
struct stringimpact_plugin_v1 {
  std::uint32_t abi;             // STRINGIMPACT_PLUGIN_ABI (never moves)
  const char* version;           // STRINGIMPACT_PLUGIN_VERSION (never moves)
  const char* cxx_abi;           // STRINGIMPACT_PLUGIN_CXX_ABI
  stringimpact_plugin_layout layout;
  const char* name;              // the plugin's name, for listings and messages
  const char* plugin_version;    // STRINGIMPACT_PLUGIN_OWN_VERSION: the plugin's own version
  // Stages the plugin's solvers; may throw (the load then fails, nothing registered).
  void (*register_solvers)(stringimpact::PluginRegistrar&);
};

// The entry point's name and type (dlsym).
#define STRINGIMPACT_PLUGIN_ENTRY_SYMBOL "stringimpact_plugin_entry"
using stringimpact_plugin_entry_fn = const stringimpact_plugin_v1* (*)();

namespace stringimpact {

inline constexpr stringimpact_plugin_layout plugin_layout() {
  return {sizeof(SolverEntry), sizeof(SolverTraits), sizeof(Scene), sizeof(SolverOptions),
          sizeof(Outcome),     sizeof(Support),      sizeof(DriverSettings)};
}

// The descriptor of a plugin compiled with this header (and of the host, with no function).
inline constexpr stringimpact_plugin_v1 plugin_descriptor(
    const char* name, void (*register_solvers)(PluginRegistrar&)) {
  return {STRINGIMPACT_PLUGIN_ABI,
          STRINGIMPACT_PLUGIN_VERSION,
          STRINGIMPACT_PLUGIN_CXX_ABI,
          plugin_layout(),
          name,
          STRINGIMPACT_PLUGIN_OWN_VERSION,
          register_solvers};
}

}  // namespace stringimpact

// Defines the plugin's entry point: NAME (a string literal) and FUNCTION, a
// void(stringimpact::PluginRegistrar&) that adds the plugin's solvers. Once per plugin.
#define STRINGIMPACT_PLUGIN(NAME, FUNCTION)                                               \
  extern "C" __attribute__((visibility("default"))) const stringimpact_plugin_v1*         \
  stringimpact_plugin_entry() {                                                           \
    static constexpr stringimpact_plugin_v1 descriptor =                                  \
        ::stringimpact::plugin_descriptor(NAME, FUNCTION);                                \
    return &descriptor;                                                                   \
  }
