// app/keys_verb.cpp — `stringimpact keys`: every scene-file section and key, from the parser's
// own list (core/scene.hpp, scene_schema): type, default, unit and meaning. --format text (the
// default), markdown (the documentation's scene-key table, scripts/gen-docs.py) or json.
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace stringimpact::cli {

namespace {

void print_text(std::ostream& os) {
  for (const si::SectionSchema& sec : si::scene_schema()) {
    os << "[" << sec.name << "]  " << sec.meaning << "\n";
    for (const si::KeySchema& k : sec.keys) {
      const bool required = k.default_value.starts_with("required");
      os << "  " << k.name << " (" << k.type << (k.unit == "1" ? "" : ", " + k.unit) << "; "
         << (required ? k.default_value : "default " + k.default_value) << ")\n"
         << "      " << k.meaning << "\n";
    }
  }
}

// A table cell: '|' would end it.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

void print_markdown(std::ostream& os) {
  bool first = true;
  for (const si::SectionSchema& sec : si::scene_schema()) {
    if (!first) os << "\n";
    first = false;
    os << "**`[" << sec.name << "]`**: " << cell(sec.meaning) << ".\n\n"
       << "| key | type | default | unit | meaning |\n"
       << "|---|---|---|---|---|\n";
    for (const si::KeySchema& k : sec.keys)
      os << "| `" << k.name << "` | " << cell(k.type) << " | " << cell(k.default_value) << " | "
         << cell(k.unit) << " | " << cell(k.meaning) << " |\n";
  }
}

void print_json(std::ostream& os) {
  nlohmann::json out = nlohmann::json::array();
  for (const si::SectionSchema& sec : si::scene_schema()) {
    nlohmann::json keys = nlohmann::json::array();
    for (const si::KeySchema& k : sec.keys)
      keys.push_back({{"name", k.name},
                      {"key", sec.name + "." + k.name},
                      {"type", k.type},
                      {"default", k.default_value},
                      {"required", k.default_value == "required"},
                      {"unit", k.unit},
                      {"meaning", k.meaning}});
    out.push_back({{"section", sec.name}, {"meaning", sec.meaning}, {"keys", keys}});
  }
  os << out.dump(2) << "\n";
}

}  // namespace

Verb add_keys(CLI::App& app) {
  auto format = std::make_shared<std::string>("text");
  CLI::App* cmd = app.add_subcommand(
      "keys", "list the scene file's sections and keys: type, default, unit, meaning");
  cmd->add_option("--format", *format, "text, markdown (a table a section) or json")
      ->capture_default_str()
      ->check(CLI::IsMember({"text", "markdown", "json"}));
  return {cmd, [format] {
            if (*format == "markdown")
              print_markdown(std::cout);
            else if (*format == "json")
              print_json(std::cout);
            else
              print_text(std::cout);
            std::cout << std::flush;
            return exit_ok;
          }};
}

}  // namespace stringimpact::cli
