// app/solvers_verb.cpp — `stringimpact solvers`: each solver, its summary and whether it
// supports a scene, and the one --solver auto takes; --json (the traits) and --markdown (the docs' solver table)
// come from app/registry.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/registry.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace si = stringimpact;

namespace stringimpact::cli {

namespace {

struct SolversArgs {
  std::string scene;
  std::vector<std::string> sets;
  bool json = false, markdown = false;
};

int list_solvers(const std::string& scene_path, const std::vector<std::string>& sets, bool json,
                 bool markdown) {
  if (markdown) {
    std::cout << si::solvers_markdown() << std::flush;
    return exit_ok;
  }
  si::Scene scene;
  try {
    scene = load_scene(scene_path, sets);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  if (json) {
    std::cout << si::solvers_json(scene).dump(2) << "\n" << std::flush;
    return exit_ok;
  }
  const std::string which = (scene_path.empty() ? "the default scene" : scene_path) +
                            (sets.empty() ? "" : " with the --set keys");
  const si::AutoChoice c = si::choose_solver(scene);
  for (const auto& e : si::solver_registry()) {
    const si::Support s = ask_support(e, scene);
    std::cout << e.name << (&e == c.entry ? " (default: --solver auto takes it here)" : "")
              << "\n"
              << "    " << e.summary << "\n"
              << (e.plugin ? "    from plugin " + e.origin + " (only when named: --solver " +
                                 e.name + ")\n"
                           : std::string())
              << "    " << which << ": " << (s ? "supported" : "not supported: " + s.reason)
              << "\n"
              << "    compliant head ([contact] law = \"hertz\"): "
              << (e.traits.compliant_contact ? "modelled" : "not modelled") << "\n"
              << "    prescribed path (impactor.path = \"prescribed\"): "
              << (e.traits.prescribed_path ? "modelled"
                                           : "not modelled (only where symmetry fixes the path)")
              << "\n"
              << "    moving load (impactor.force, contact.hold, a massless or guided load): "
              << (e.traits.moving_load ? "modelled" : "not modelled") << "\n";
  }
  std::cout << "auto (the default)\n    " << which << ": "
            << (c.entry ? c.entry->name + " (" + c.note + ")" : c.note) << "\n";
  return exit_ok;
}

}  // namespace

Verb add_solvers(CLI::App& app) {
  auto a = std::make_shared<SolversArgs>();
  CLI::App* ls_cmd = app.add_subcommand("solvers", "list the solvers and whether they support a scene");
  ls_cmd->add_option("scene", a->scene, "scene file (TOML); default: the built-in scene");
  ls_cmd->add_flag("--json", a->json, "print the solvers as one JSON list (traits, and support for the scene)");
  ls_cmd->add_flag("--markdown", a->markdown, "print the docs' solver table")
      ->excludes(ls_cmd->get_option("--json"));
  ls_cmd->add_option("--set", a->sets, "override a scene key: section.key=value (repeatable)")
      ->allow_extra_args(false);
  return {ls_cmd, [a] { return list_solvers(a->scene, a->sets, a->json, a->markdown); }};
}

}  // namespace stringimpact::cli
