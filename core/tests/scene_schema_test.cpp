// core/tests/scene_schema_test.cpp — the schema (scene_schema(), core/scene.hpp) is the parser's
// own list: every key it lists is accepted and read, its defaults and required keys are the
// parser's, and any other key or section is refused naming the schema's names. The docs' scene
// table (`stringimpact keys --format markdown`) is generated from it, so this keeps it true.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/report.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace {

// The smallest valid scenes, in each velocity form.
const std::string polar =
    "[string]\ndensity = 1\ntension = 1\n[impactor]\nmass = 2\nspeed = 1\nangle_deg = 30\n"
    "[run]\nt_max = 10\n";
const std::string components =
    "[string]\ndensity = 1\ntension = 1\n[impactor]\nmass = 2\nnormal_speed = 0.5\n"
    "tangential_speed = 0.25\n[run]\nt_max = 10\n";

// A compliant head ([contact] law = "hertz"): the base of the [contact] keys, whose defaults
// ("1.5 (hertz)") hold with that law (with the rigid one they are absent).
const std::string hertz = polar + "[contact]\nlaw = \"hertz\"\nstiffness = 100\n";

// A value each key accepts (with the base scene it is valid in) and the value the scene's JSON
// echo (core/report.hpp, scene_to_json) then shows. One entry a schema key: a key added to the
// schema without one here fails SamplesCoverTheSchema.
struct Sample {
  std::string toml;
  const std::string* base;
  nlohmann::json echoed;
};
const std::map<std::string, Sample>& samples() {
  static const std::map<std::string, Sample> m = {
      {"string.density", {"2.5", &polar, 2.5}},
      {"string.tension", {"4", &polar, 4.0}},
      {"string.support_stiffness", {"0.25", &polar, 0.25}},
      {"string.left_end", {"-3", &polar, -3.0}},
      {"string.right_end", {"7", &polar, 7.0}},
      {"impactor.mass", {"3", &polar, 3.0}},
      {"impactor.speed", {"0.5", &polar, 0.5}},
      {"impactor.angle_deg", {"10", &polar, 10.0}},
      {"impactor.normal_speed", {"0.75", &components, 0.75}},
      {"impactor.tangential_speed", {"-0.5", &components, -0.5}},
      {"impactor.position", {"1.5", &polar, 1.5}},
      {"impactor.path", {"\"prescribed\"", &polar, "prescribed"}},
      {"impactor.force", {"0.375", &polar, 0.375}},
      {"contact.hold", {"true", &polar, true}},
      {"run.t_max", {"42", &polar, 42.0}},
      {"output.snapshot_times", {"[0.5, 2]", &polar, nlohmann::json::array({0.5, 2.0})}},
      {"output.snapshot_points", {"17", &polar, 17}},
      {"contact.law", {"\"hertz\"", &hertz, "hertz"}},
      {"contact.stiffness", {"50", &hertz, 50.0}},
      {"contact.exponent", {"2.5", &hertz, 2.5}},
      {"contact.damping", {"0.125", &hertz, 0.125}},
  };
  return m;
}

std::vector<std::pair<const si::SectionSchema*, const si::KeySchema*>> all_keys() {
  std::vector<std::pair<const si::SectionSchema*, const si::KeySchema*>> out;
  for (const auto& sec : si::scene_schema())
    for (const auto& k : sec.keys) out.emplace_back(&sec, &k);
  return out;
}

std::string dotted(const si::SectionSchema& sec, const si::KeySchema& k) {
  return sec.name + "." + k.name;
}

// `text` without the line that sets `key` (its section's line `key = ...`).
std::string without(const std::string& text, const si::SectionSchema& sec,
                    const si::KeySchema& k) {
  std::string out, section;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    start = end == std::string::npos ? text.size() : end + 1;
    if (line.starts_with("[")) section = line.substr(1, line.size() - 2);
    if (section == sec.name && line.starts_with(k.name + " =")) continue;
    out += line + "\n";
  }
  return out;
}

}  // namespace

TEST(SceneSchema, SectionsAndKeysAreDescribed) {
  const std::set<std::string> types = {"number", "integer", "array of numbers", "string",
                                         "boolean"};
  ASSERT_FALSE(si::scene_schema().empty());
  for (const auto& sec : si::scene_schema()) {
    EXPECT_FALSE(sec.meaning.empty()) << sec.name;
    ASSERT_FALSE(sec.keys.empty()) << sec.name;
    for (const auto& k : sec.keys) {
      EXPECT_TRUE(types.count(k.type)) << dotted(sec, k) << ": type " << k.type;
      EXPECT_FALSE(k.default_value.empty()) << dotted(sec, k);
      EXPECT_FALSE(k.unit.empty()) << dotted(sec, k);
      EXPECT_FALSE(k.meaning.empty()) << dotted(sec, k);
      EXPECT_EQ(k.meaning.find('\n'), std::string::npos) << dotted(sec, k) << ": one line";
    }
  }
}

TEST(SceneSchema, SamplesCoverTheSchema) {
  std::set<std::string> listed;
  for (const auto& [sec, k] : all_keys()) listed.insert(dotted(*sec, *k));
  std::set<std::string> sampled;
  for (const auto& [key, s] : samples()) sampled.insert(key);
  EXPECT_EQ(listed, sampled) << "add a sample for each new schema key (and drop stale ones)";
}

// Every key the schema lists is accepted, in the file and by --set, and read: the parsed scene
// holds the value given.
TEST(SceneSchema, EveryListedKeyIsAcceptedAndRead) {
  for (const auto& [sec, k] : all_keys()) {
    const std::string key = dotted(*sec, *k);
    const auto it = samples().find(key);
    ASSERT_NE(it, samples().end()) << key;
    const Sample& s = it->second;
    try {
      const si::Scene by_set = si::parse_scene(*s.base, {key + "=" + s.toml});
      const nlohmann::json echo = si::scene_to_json(by_set)[sec->name][k->name];
      if (s.echoed.is_number_float())
        EXPECT_NEAR(echo.get<double>(), s.echoed.get<double>(), 1e-12) << key;
      else
        EXPECT_EQ(echo, s.echoed) << key;
      // The same key written in the file.
      std::string text = without(*s.base, *sec, *k);
      const std::string header = "[" + sec->name + "]\n";
      const auto at = text.find(header);
      const std::string line = k->name + " = " + s.toml + "\n";
      text = at == std::string::npos ? text + header + line
                                     : text.insert(at + header.size(), line);
      const si::Scene in_file = si::parse_scene(text);
      EXPECT_EQ(si::scene_to_json(in_file), si::scene_to_json(by_set)) << key;
    } catch (const si::SceneError& e) {
      ADD_FAILURE() << key << " = " << s.toml << " refused: " << e.what();
    }
  }
}

// A key whose default is "required" is: leaving it out names it. The velocity keys ("required
// (one form)") have their own rules (scene_test.cpp, SceneRejects).
TEST(SceneSchema, RequiredKeysAreRequired) {
  int required = 0;
  for (const auto& [sec, k] : all_keys()) {
    if (k->default_value != "required") continue;
    ++required;
    const std::string key = dotted(*sec, *k);
    try {
      si::parse_scene(without(polar, *sec, *k));
      ADD_FAILURE() << key << ": accepted without it";
    } catch (const si::SceneError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find("missing required key"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(required, 4);  // density, tension, mass, t_max
  // contact.stiffness is required with law = "hertz" and refused with the rigid law.
  for (const auto& [sec, k] : all_keys()) {
    if (k->default_value != "required (hertz)") continue;
    const std::string key = dotted(*sec, *k);
    try {
      si::parse_scene(without(hertz, *sec, *k));
      ADD_FAILURE() << key << ": accepted without it";
    } catch (const si::SceneError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  }
}

// The defaults the schema states are the ones the parser uses when the key is left out.
TEST(SceneSchema, DefaultsAreTheParsers) {
  const nlohmann::json echo = si::scene_to_json(si::parse_scene(polar));
  const nlohmann::json echo_hertz = si::scene_to_json(si::parse_scene(hertz));
  const std::string with_hertz = " (hertz)";
  for (const auto& [sec, k] : all_keys()) {
    const std::string key = dotted(*sec, *k);
    if (k->default_value.starts_with("required")) continue;
    if (k->default_value.ends_with(with_hertz)) {  // a compliant head's default: absent if rigid
      EXPECT_FALSE(echo[sec->name].contains(k->name)) << key << " is echoed for a rigid contact";
      ASSERT_EQ(without(hertz, *sec, *k), hertz) << key << ": the base scene sets it";
      const std::string d =
          k->default_value.substr(0, k->default_value.size() - with_hertz.size());
      EXPECT_EQ(echo_hertz[sec->name][k->name], nlohmann::json::parse(d)) << key;
      continue;
    }
    ASSERT_EQ(without(polar, *sec, *k), polar) << key << ": the base scene sets it";
    const nlohmann::json& section = echo[sec->name];
    if (k->default_value == "none") {
      EXPECT_FALSE(section.contains(k->name)) << key << " is set without being given";
      continue;
    }
    ASSERT_TRUE(section.contains(k->name)) << key;
    EXPECT_EQ(section[k->name], nlohmann::json::parse(k->default_value)) << key;
  }
}

// Any other key, in each section, and any other section, is refused, naming the schema's keys.
TEST(SceneSchema, UnknownKeysAndSectionsAreRefused) {
  std::string sections;
  for (const auto& sec : si::scene_schema()) {
    std::string names;
    for (const auto& k : sec.keys) names += (names.empty() ? "" : ", ") + k.name;
    sections += (sections.empty() ? "" : ", ") + sec.name;
    const std::string key = sec.name + ".no_such_key";
    try {
      si::parse_scene(polar, {key + "=1"});
      ADD_FAILURE() << key << ": accepted";
    } catch (const si::SceneError& e) {
      EXPECT_EQ(e.key(), key);
      EXPECT_EQ(std::string(e.what()), "scene key '" + key + "': unknown key; [" +
                                           sec.name + "] takes: " + names);
    }
  }
  try {
    si::parse_scene(polar + "[colour]\nred = 1\n", {}, "s.toml");
    ADD_FAILURE() << "[colour] accepted";
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), "colour");
    EXPECT_EQ(std::string(e.what()),
              "scene key 'colour': unknown section (s.toml:10:1); expected one of: " + sections);
  }
}
