// app/cli.cpp — the helpers the verbs share (see cli.hpp).
#include "app/cli.hpp"

#include <iostream>
#include <sstream>

namespace stringimpact::cli {

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

void add_plot_format_option(CLI::App* cmd, std::string& format) {
  cmd->add_option("--plot-format", format,
                  "format of the pictures: png, pdf or svg (the file names' extension)")
      ->capture_default_str();
}

int fail(int code, const std::string& msg) {
  std::cerr << "stringimpact: error: " << msg << "\n";
  return code;
}

std::string describe(const SceneError& e) {
  const std::string& key = e.key();
  if (key == "merge" || key.rfind("SLURM_", 0) == 0) {  // not a scene key: the verb, the environment
    const std::string prefix = "scene key '" + key + "': ";
    std::string reason = e.what();
    if (reason.rfind(prefix, 0) == 0) reason.erase(0, prefix.size());
    return key + ": " + reason;
  }
  if (key.rfind("--", 0) == 0) {
    const std::string prefix = "scene key '" + key + "': ";
    std::string reason = e.what();
    if (reason.rfind(prefix, 0) == 0) reason.erase(0, prefix.size());
    return "option '" + key + "': " + reason;
  }
  return e.what();
}

std::string names_of(const std::vector<const SolverEntry*>& list) {
  std::string out;
  for (const auto* e : list) {
    if (!out.empty()) out += ", ";
    out += e->name;
  }
  return out;
}

std::vector<const SolverEntry*> all_solvers() {
  std::vector<const SolverEntry*> out;
  for (const auto& e : solver_registry()) out.push_back(&e);
  return out;
}

Support ask_support(const SolverEntry& e, const Scene& scene) {
  return support_of(e, scene);
}

Scene load_scene(const std::string& path, const std::vector<std::string>& sets) {
  return path.empty() ? parse_scene(default_scene_toml(), sets, "<default scene>")
                      : parse_scene_file(path, sets);
}

}  // namespace stringimpact::cli
