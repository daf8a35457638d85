// app/tests/plugins/test_plugin_solvers.cpp — the test plugins of app/tests/plugins_test.sh,
// one MODULE library per case (app/tests/plugins/CMakeLists.txt): this file, compiled once,
// and case_entry.cpp, whose entry point names the case (TEST_PLUGIN_CASE):
//   good       "plugin-fixed": a hand-written solver that supports every scene and declares
//              itself exact with auto_rank 0 (auto must still never take it)
//   abi        good, this file compiled with STRINGIMPACT_PLUGIN_ABI 999
//   version    good, this file compiled for stringimpact 0.0.0-other
//   throws     its registration throws std::runtime_error
//   moc        registers a solver named "moc" (a built-in's)
//   noname     registers a solver without a name
//   order      registers a solver with order -1
//   none       registers nothing
//   nonfinite  "plugin-nan": its solve returns a NaN duration (a solver error, exit 3)
//   solvethrows "plugin-throws": its solve throws std::logic_error (a solver error, exit 3)
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "app/plugin.hpp"

namespace {

using namespace stringimpact;

std::string_view which;  // the case (test_plugin_descriptor)
bool is(std::string_view c) { return which == c; }

struct FixedSolver {
  static constexpr std::string_view name = "plugin-fixed";
  static SolverTraits traits() {
    SolverTraits t;
    t.name = std::string(name);
    t.summary = "a test plugin's solver: a fixed answer for every scene";
    t.exact = true;   // claims to be exact and the fastest: auto must not take it anyway
    t.auto_rank = 0;
    return t;
  }
  Support supports(const Scene&) const { return Support::yes(); }
  Outcome solve(const Scene& scene, const SolverOptions&) const {
    Outcome o;
    o.contact.ended = true;
    o.contact.duration = scene.run.t_max / 2;
    if (is("nonfinite")) o.contact.duration = std::numeric_limits<double>::quiet_NaN();
    if (is("solvethrows")) throw std::logic_error("the test plugin's solve fails");
    o.contact.normal_velocity = 1;
    o.contact.end_reason = "force_zero";
    o.accuracy.error_estimate = 0;
    o.accuracy.method = "exact";
    o.cost.path = "fixed";
    return o;
  }
};

void register_solvers(PluginRegistrar& r) {
  if (is("throws")) throw std::runtime_error("the test plugin refuses to register");
  if (is("none")) return;
  SolverEntry e = make_entry<FixedSolver>();
  if (is("moc")) e.name = e.traits.name = "moc";
  if (is("noname")) e.name = e.traits.name = "";
  if (is("order")) {
    e.name = e.traits.name = "plugin-order";
    e.traits.exact = false;
    e.traits.order = -1;
  }
  if (is("nonfinite")) e.name = e.traits.name = "plugin-nan";
  if (is("solvethrows")) e.name = e.traits.name = "plugin-throws";
  r.add(std::move(e));
}

constexpr stringimpact_plugin_v1 descriptor = plugin_descriptor("test_plugin", register_solvers);

}  // namespace

// Hidden (the plugin's own); case_entry.cpp's entry point returns it.
const stringimpact_plugin_v1* test_plugin_descriptor(const char* c) {
  which = c;
  return &descriptor;
}
