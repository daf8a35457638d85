// h0_euler_plugin.cpp — h0-euler as a plugin (issue 25): built by stringimpact_add_plugin
// (CMakeLists.txt) into libh0_euler_plugin.so, which the installed program loads:
//
//   stringimpact --plugin build/libh0_euler_plugin.so run --solver h0-euler
//       --set string.support_stiffness=0 --json
//   STRINGIMPACT_PLUGINS=build/libh0_euler_plugin.so stringimpact validate --solver h0-euler --quick
//
// The plugin hands its solver to the host's registry through the PluginRegistrar
// (app/plugin.hpp); it never calls register_solver() and never links stringimpact::registry.
#include "app/plugin.hpp"
#include "h0_euler.hpp"

namespace {

void register_solvers(stringimpact::PluginRegistrar& registrar) {
  registrar.add<h0euler::H0EulerSolver>();
}

}  // namespace

STRINGIMPACT_PLUGIN("h0_euler_plugin", register_solvers)
