// app/main.cpp — the command-line program.
//
//   stringimpact run [SCENE.toml] [--solver NAME|auto] [--set section.key=value]...
//                    [--tol TOL | --resolution N] [--json] [--output DIR [--force]] [--progress]
//                    [--strict]
//   stringimpact solvers [SCENE.toml] [--set ...] [--json | --markdown]
//   stringimpact keys [--format text|markdown|json]
//   stringimpact critical [SCENE.toml] --vary KEY --from A --to B [--solver NAME] [--set ...]
//                    [--tol TOL] [--xtol XTOL] [--samples N] [--min-jump J] [--json] [--progress]
//                    [--strict]
//   stringimpact sweep [SCENE.toml] --vary KEY --from A --to B [--points N] [--solver NAME]
//                    [--set ...] [--tol TOL] [--x-scale S] [--x-label NAME] --output DIR
//                    [--force] [--progress] [--strict] [--jobs J] [--shard I/N]
//   stringimpact sweep [SCENE.toml] --grid KEY=[log:]A:B:N [--grid ...]... [--solver NAME]
//                    [--set ...] [--tol TOL] [--x-label NAME] --output DIR [--force]
//                    [--progress] [--strict] [--jobs J] [--shard I/N]
//   stringimpact merge OUTDIR PARTDIR... [--force] [--jobs J] [--progress] [--strict]
//   stringimpact validate [--solver NAME]... [--json] [--quick] [--output DIR [--force]]
//                    [--progress]
//   stringimpact --version
//   stringimpact [--plugin LIB]... VERB ...
//
// --plugin LIB (repeatable, before the verb) and STRINGIMPACT_PLUGINS (LIB:LIB:..., loaded
// first) load solvers from plugins (app/plugin.hpp, app/plugins.hpp) before the verb runs;
// they are then named like a built-in (`--solver NAME`), listed by `solvers` with their origin,
// and never chosen by `--solver auto`. A plugin that cannot be loaded is exit 2
// ("plugin 'LIB': REASON") and nothing runs. The stringimpact of a default build is linked
// statically (it starts ~2 ms sooner) and cannot load a plugin itself: when plugins are asked it
// parses the command line as usual (so that usage errors are its own) and then executes its
// dynamic companion stringimpact-plugins, beside it, with the same arguments and environment
// (app/CMakeLists.txt, STRINGIMPACT_FAST_START); a companion that cannot be run is exit 2,
// naming it. A stringimpact built with STRINGIMPACT_STATIC_CLI=ON has no companion and refuses
// every plugin.
//
// One file per verb: app/run.cpp, solvers_verb.cpp, keys_verb.cpp, critical_verb.cpp,
// sweep_verb.cpp (with sweep_dir.cpp, the sweep's directory, shared with merge), merge.cpp,
// validate_verb.cpp; what they share is in app/cli.hpp (and, for critical and sweep,
// app/vary.hpp).
//
// --solver auto, the default of run, critical and sweep: an exact reduction when the scene has
// one, otherwise the fastest solver that supports it, by the solvers' traits (app/registry.hpp,
// resolve_solver and choose_solver); for critical and sweep one solver for the whole scan. The
// JSON record's "solver" is the solver used and "solver_choice" "auto" or "user".
//
// sweep: --jobs J threads (default: the CPUs we may use), sweep.csv the same bytes for every J;
// --shard I/N (or a Slurm job array) computes shard I into a part directory, and merge joins
// the parts into what the unsharded sweep writes; DIR keeps a manifest of the arguments and a
// journal of the finished points, so a killed sweep resumes when rerun with the same arguments
// (other arguments: refused unless --force). docs/sweeps.md.
//
// Exit codes: 0 success; 2 bad input (usage, scene, solver choice, output directory);
// 3 the solver failed, or (--strict) the tolerance was not met; 1 an internal error. On any
// error but the last nothing is written to stdout or to the output directory; messages go to
// stderr. With --strict an unmet tolerance prints its warning, prints and writes the results
// as without --strict, and exits 3. validate (app/validate.hpp) exits 3 when a conformance row
// fails (named on stderr, after the table and the files), 2 on an unknown --solver.
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#ifdef STRINGIMPACT_PLUGIN_HOST
#include <climits>
#include <unistd.h>
#endif

#include <CLI/CLI.hpp>

#include "app/cli.hpp"
#include "app/plugins.hpp"

namespace cli = stringimpact::cli;

namespace stringimpact::cli {
Verb add_keys(CLI::App& app);  // app/keys_verb.cpp: the scene file's keys (core/scene.hpp)

namespace {

// The plugins asked for: STRINGIMPACT_PLUGINS, then every --plugin, in order.
std::vector<std::string> requested_plugins(const std::vector<std::string>& flags) {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("STRINGIMPACT_PLUGINS"))
    paths = stringimpact::plugin_path_list(env);
  paths.insert(paths.end(), flags.begin(), flags.end());
  return paths;
}

#ifdef STRINGIMPACT_PLUGIN_HOST
// The static front (see the top), with plugins asked: replace this process by the companion
// beside /proc/self/exe, with argv and the environment as they are. Returns only when the
// companion cannot be run (exit_input, naming the first plugin, the companion and why).
int hand_plugins_over(const std::vector<std::string>& paths, char** argv) {
  const std::string& first = paths.front();
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0)
    return fail(exit_input, "plugin '" + first + "': this stringimpact is linked statically " +
                                "and runs plugins in its companion " STRINGIMPACT_PLUGIN_HOST +
                                ", but /proc/self/exe cannot be read (" +
                                std::strerror(errno) + ")");
  std::string host(self, static_cast<std::size_t>(n));
  host = host.substr(0, host.rfind('/') + 1) + STRINGIMPACT_PLUGIN_HOST;
  ::execv(host.c_str(), argv);  // returns only on failure
  return fail(exit_input, "plugin '" + first + "': this stringimpact is linked statically and " +
                              "runs plugins in its companion '" + host +
                              "', which cannot be run (" + std::strerror(errno) +
                              "); install it beside stringimpact, or build with "
                              "-DSTRINGIMPACT_FAST_START=OFF");
}
#endif

// The verb on the command line: the first argument that is neither a top-level option nor
// --plugin's value ("" when an option comes first: --help, --version, a usage error).
std::string_view named_verb(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--plugin") {
      ++i;
      continue;
    }
    if (a.starts_with("--plugin=")) continue;
    return a.starts_with("-") ? std::string_view{} : a;
  }
  return {};
}

#ifndef STRINGIMPACT_PLUGIN_HOST
// Each of `paths` in order; exit_ok, or exit_input at the first that fails (its solvers not
// registered, and nothing after it loaded).
int load_plugins(const std::vector<std::string>& paths) {
  for (const std::string& p : paths) {
#ifdef STRINGIMPACT_STATIC_CLI
    return fail(exit_input, "plugin '" + p +
                                "': this stringimpact is linked statically "
                                "(STRINGIMPACT_STATIC_CLI=ON) and cannot load plugins; use one "
                                "built with -DSTRINGIMPACT_STATIC_CLI=OFF (the default)");
#else
    try {
      stringimpact::load_plugin(p);
    } catch (const stringimpact::PluginError& e) {
      return fail(exit_input, e.what());
    }
#endif
  }
  return exit_ok;
}
#endif

}  // namespace
}  // namespace stringimpact::cli

int main(int argc, char** argv) {
  CLI::App app{"stringimpact: a point mass striking a taut string", "stringimpact"};
  app.set_version_flag("--version", "stringimpact " STRINGIMPACT_VERSION);
  app.require_subcommand(1);
  std::vector<std::string> plugins;
  app.add_option("--plugin", plugins,
                 "load solvers from the plugin LIB (a shared library built with "
                 "stringimpact_add_plugin; repeatable, before the verb; also "
                 "STRINGIMPACT_PLUGINS=LIB:LIB...)")
      ->type_name("LIB")
      ->allow_extra_args(false);
  // The exit codes (app/cli.hpp), in the help so that the generated docs and man page say them.
  app.footer("Exit status: " + std::to_string(cli::exit_ok) + " success; " +
             std::to_string(cli::exit_input) +
             " bad input (usage, scene, solver choice, output directory); " +
             std::to_string(cli::exit_solver) +
             " the solver failed, or (--strict) the tolerance was not met, or (validate) a "
             "conformance row failed; " +
             std::to_string(cli::exit_internal) + " an internal error.");

  // In the order of --help. Only the verb named is built when there is one (the other six,
  // with their options and validators, are work a short run would do for nothing); every
  // verb for the help's list, a misspelt verb's message and a command line without one.
  using Adder = cli::Verb (*)(CLI::App&);
  static constexpr std::pair<std::string_view, Adder> adders[] = {
      {"run", cli::add_run},           {"solvers", cli::add_solvers}, {"keys", cli::add_keys},
      {"critical", cli::add_critical}, {"sweep", cli::add_sweep},     {"merge", cli::add_merge},
      {"validate", cli::add_validate}};
  const std::string_view named = cli::named_verb(argc, argv);
  std::vector<cli::Verb> verbs;
  for (const auto& [verb, add] : adders)
    if (verb == named) verbs.push_back(add(app));
  if (verbs.empty())
    for (const auto& [verb, add] : adders) verbs.push_back(add(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // help and version go to stdout, errors to stderr
    return code == 0 ? cli::exit_ok : cli::exit_input;
  }

  const std::vector<std::string> requested = cli::requested_plugins(plugins);
#ifdef STRINGIMPACT_PLUGIN_HOST
  if (!requested.empty()) return cli::hand_plugins_over(requested, argv);
#endif
  try {
#ifndef STRINGIMPACT_PLUGIN_HOST
    if (const int code = cli::load_plugins(requested); code != cli::exit_ok) return code;
#endif
    for (const cli::Verb& v : verbs)
      if (*v.command) return v.run();
  } catch (const std::exception& e) {
    return cli::fail(cli::exit_internal, std::string("internal error: ") + e.what());
  }
  return cli::exit_internal;
}
