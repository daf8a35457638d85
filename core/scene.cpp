// core/scene.cpp — the scene file: TOML in, validated Scene out.
//
// The key names here are a public contract (scene files, --set, the JSON echo in
// core/report.cpp): rename nothing without updating README.md.
#include "core/scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

// toml++ 3.3.0 (Debian 12) asserts preconditions that malformed input breaks: a table header
// such as `[#x]` or `[[[1]]]` reaches parse_key() with a character that starts no key
// (fixed upstream, marzer/tomlplusplus#301). Without NDEBUG that is an abort; with NDEBUG its
// TOML_ASSERT_ASSUME becomes __builtin_assume on clang (and gcc >= 13): undefined behaviour.
// There the parser's own error path right after the assertion reports a parse_error, so
// toml++'s assertions are made to do nothing, in every build; the fuzzer (under ASan) watches
// what they guarded (found by fuzz/scene_fuzzer; fuzz/regressions/toml_*).
#pragma push_macro("NDEBUG")
#undef NDEBUG
#define TOML_ASSERT(expr) static_assert(true)
#include <toml++/toml.h>
#pragma pop_macro("NDEBUG")

namespace stringimpact {

double StringParams::wave_speed() const { return std::sqrt(tension / density); }
double StringParams::support_frequency() const { return std::sqrt(support_stiffness / density); }

double ImpactorParams::speed() const { return std::hypot(normal_speed, tangential_speed); }
double ImpactorParams::angle_deg() const {
  return std::atan2(tangential_speed, normal_speed) * 180.0 / std::numbers::pi;
}

double Scene::mass_ratio_time() const {
  return impactor.mass / (2.0 * string.density * string.wave_speed());
}
double Scene::beta() const { return string.support_frequency() * mass_ratio_time(); }

namespace {

constexpr double deg = std::numbers::pi / 180.0;

// The schema: every section and the keys it may hold.
struct SectionSchema {
  std::string_view name;
  std::vector<std::string_view> keys;
};
const std::vector<SectionSchema>& schema() {
  static const std::vector<SectionSchema> s = {
      {"string", {"density", "tension", "support_stiffness", "left_end", "right_end"}},
      {"impactor", {"mass", "speed", "angle_deg", "normal_speed", "tangential_speed", "position"}},
      {"run", {"t_max"}},
      {"output", {"snapshot_times", "snapshot_points"}},
  };
  return s;
}

std::string join_keys(const std::vector<std::string_view>& keys) {
  std::string out;
  for (auto k : keys) {
    if (!out.empty()) out += ", ";
    out += k;
  }
  return out;
}

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

// " (scene.toml:3:9)" when the node came from a file, "" when it came from --set.
std::string where(const toml::node& n) {
  const auto& src = n.source();
  if (src.begin.line == 0) return {};
  if (src.path && *src.path == "--set") return " (from --set)";
  std::string out = " (";
  if (src.path) out += *src.path + ":";
  return out + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column) + ")";
}

// A finite number; TOML integers are accepted where floats are expected.
double as_number(const toml::node& n, const std::string& key) {
  double x;
  if (auto* i = n.as_integer())
    x = static_cast<double>(i->get());
  else if (auto* f = n.as_floating_point())
    x = f->get();
  else
    throw SceneError(key, "expected a number, got " + type_name(n) + where(n));
  if (!std::isfinite(x)) throw SceneError(key, "must be finite, got " + fmt(x) + where(n));
  return x;
}

// Reads one section, checking every key present is known.
class SectionReader {
 public:
  SectionReader(const toml::table* tbl, std::string name) : tbl_(tbl), name_(std::move(name)) {}

  const toml::node* node(std::string_view key) const { return tbl_ ? tbl_->get(key) : nullptr; }
  bool has(std::string_view key) const { return node(key) != nullptr; }
  std::string dotted(std::string_view key) const { return name_ + "." + std::string(key); }

  std::optional<double> number(std::string_view key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    return as_number(*n, dotted(key));
  }
  double required(std::string_view key) const {
    auto x = number(key);
    if (!x) throw SceneError(dotted(key), "missing required key");
    return *x;
  }
  double number_or(std::string_view key, double fallback) const {
    return number(key).value_or(fallback);
  }

 private:
  const toml::table* tbl_;
  std::string name_;
};

// Checks the document against the schema: unknown sections and keys are errors.
void check_schema(const toml::table& doc) {
  for (auto&& [k, v] : doc) {
    const std::string section(k.str());
    auto it = std::find_if(schema().begin(), schema().end(),
                           [&](const SectionSchema& s) { return s.name == section; });
    if (it == schema().end()) {
      std::vector<std::string_view> names;
      for (const auto& s : schema()) names.push_back(s.name);
      throw SceneError(section, "unknown section" + where(v) + "; expected one of: " +
                                    join_keys(names));
    }
    const toml::table* tbl = v.as_table();
    if (!tbl) throw SceneError(section, "expected a table ([" + section + "]), got " +
                                            type_name(v) + where(v));
    for (auto&& [key, value] : *tbl) {
      if (std::find(it->keys.begin(), it->keys.end(), key.str()) == it->keys.end())
        throw SceneError(section + "." + std::string(key.str()),
                         "unknown key" + where(value) + "; [" + section +
                             "] takes: " + join_keys(it->keys));
    }
  }
}

// Parses "section.key=value" and stores the value in `doc`.
void apply_override(toml::table& doc, const std::string& text) {
  const auto malformed = [&](const std::string& why) {
    return SceneError(text, "malformed override (" + why + "); expected section.key=value");
  };
  const auto trim = [](std::string s) {
    const auto* ws = " \t\r\n";
    s.erase(0, s.find_first_not_of(ws));
    s.erase(s.find_last_not_of(ws) + 1);
    return s;
  };
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw malformed("no '='");
  const std::string path = trim(text.substr(0, eq)), value = trim(text.substr(eq + 1));
  const auto dot = path.find('.');
  if (dot == std::string::npos) throw malformed("no section");
  const std::string section = path.substr(0, dot), key = path.substr(dot + 1);
  if (section.empty() || key.empty()) throw malformed("empty section or key");
  if (value.empty()) throw malformed("empty value");

  // The value is read as a TOML value; anything that is not one (a bare word) is a string.
  toml::table parsed;
  bool is_toml = false;
  if (value.find_first_of("\r\n") == std::string::npos) {
    try {
      parsed = toml::parse("v = " + value, std::string_view("--set"));
      is_toml = parsed.size() == 1 && parsed.contains("v");
    } catch (const toml::parse_error&) {
      is_toml = false;
    }
  }
  if (!is_toml) {
    parsed = toml::table{};
    parsed.insert_or_assign("v", value);
  }

  toml::node* sec = doc.get(section);
  if (!sec) {
    doc.insert_or_assign(section, toml::table{});
    sec = doc.get(section);
  }
  toml::table* tbl = sec->as_table();
  if (!tbl) throw SceneError(section, "expected a table ([" + section + "]), got " + type_name(*sec));
  tbl->insert_or_assign(key, *parsed.get("v"));
}

Scene scene_from_table(const toml::table& doc) {
  check_schema(doc);
  const auto section = [&](std::string_view name) {
    return SectionReader(doc.get_as<toml::table>(name), std::string(name));
  };
  Scene sc;

  // [string]
  const SectionReader str = section("string");
  sc.string.density = str.required("density");
  sc.string.tension = str.required("tension");
  sc.string.support_stiffness = str.number_or("support_stiffness", 0.0);
  sc.string.left_end = str.number("left_end");
  sc.string.right_end = str.number("right_end");

  // [impactor]: speed + angle_deg, or normal_speed + tangential_speed; exactly one form.
  const SectionReader imp = section("impactor");
  sc.impactor.mass = imp.required("mass");
  sc.impactor.position = imp.number_or("position", 0.0);
  const bool polar = imp.has("speed") || imp.has("angle_deg");
  const bool comps = imp.has("normal_speed") || imp.has("tangential_speed");
  if (polar && comps) {
    const std::string_view k = imp.has("normal_speed") ? "normal_speed" : "tangential_speed";
    throw SceneError(imp.dotted(k),
                     "both velocity forms given: use either impactor.speed + impactor.angle_deg "
                     "or impactor.normal_speed + impactor.tangential_speed");
  }
  if (!polar && !comps)
    throw SceneError("impactor.speed",
                     "missing impact velocity: give impactor.speed + impactor.angle_deg, "
                     "or impactor.normal_speed + impactor.tangential_speed");
  const auto pair_needed = [&](std::string_view given, std::string_view missing) {
    if (imp.has(given) && !imp.has(missing))
      throw SceneError(imp.dotted(missing), "missing: " + imp.dotted(given) +
                                                " is given, so " + imp.dotted(missing) +
                                                " is required too");
  };
  if (polar) {
    pair_needed("speed", "angle_deg");
    pair_needed("angle_deg", "speed");
    const double speed = imp.required("speed"), angle = imp.required("angle_deg");
    if (speed <= 0) throw SceneError("impactor.speed", "must be > 0, got " + fmt(speed));
    if (!(angle > -90.0 && angle < 90.0))
      throw SceneError("impactor.angle_deg",
                       "must lie in (-90, 90) (angle from the normal), got " + fmt(angle));
    sc.impactor.form = VelocityForm::SpeedAngle;
    sc.impactor.normal_speed = speed * std::cos(angle * deg);
    sc.impactor.tangential_speed = speed * std::sin(angle * deg);
  } else {
    pair_needed("normal_speed", "tangential_speed");
    pair_needed("tangential_speed", "normal_speed");
    sc.impactor.form = VelocityForm::Components;
    sc.impactor.normal_speed = imp.required("normal_speed");
    sc.impactor.tangential_speed = imp.required("tangential_speed");
  }

  // [run]
  sc.run.t_max = section("run").required("t_max");

  // [output]
  const SectionReader out = section("output");
  if (const toml::node* n = out.node("snapshot_times")) {
    const toml::array* arr = n->as_array();
    if (!arr)
      throw SceneError("output.snapshot_times",
                       "expected an array of numbers, got " + type_name(*n) + where(*n));
    if (arr->size() > static_cast<std::size_t>(OutputParams::max_snapshot_times))
      throw SceneError("output.snapshot_times",
                       "at most " + std::to_string(OutputParams::max_snapshot_times) +
                           " snapshot times, got " + std::to_string(arr->size()) + where(*n));
    for (std::size_t i = 0; i < arr->size(); ++i)
      sc.output.snapshot_times.push_back(
          as_number((*arr)[i], "output.snapshot_times"));
  }
  if (const toml::node* n = out.node("snapshot_points")) {
    const auto* i = n->as_integer();
    if (!i) throw SceneError("output.snapshot_points",
                             "expected an integer, got " + type_name(*n) + where(*n));
    const std::int64_t v = i->get();
    if (v < 2 || v > OutputParams::max_snapshot_points)
      throw SceneError("output.snapshot_points",
                       "must be an integer in [2, " +
                           std::to_string(OutputParams::max_snapshot_points) + "], got " +
                           std::to_string(v) + where(*n));
    sc.output.snapshot_points = static_cast<int>(v);
  }

  validate(sc);
  return sc;
}

}  // namespace

const std::string& default_scene_toml() {
  static const std::string text = R"(# stringimpact scene: a point mass striking a taut string.
# Units are yours, consistently. With density 1, tension 1, mass 2 the time t is
# the dimensionless time tau of seed 000 and the slide l is z.
# This is seed 000's case beta = 1, phi0 = 45 deg, V0 = a.

[string]
density = 1.0             # rho, mass per length
tension = 1.0             # T; wave speed a = sqrt(T/rho)
support_stiffness = 1.0   # k, Winkler support per length; h = sqrt(k/rho), beta = h m/(2 rho a)
# left_end = -10.0        # fixed ends; omitted = infinite on that side
# right_end = 10.0

[impactor]
mass = 2.0                # m
speed = 1.0               # V0 = sqrt(v1^2 + v2^2)
angle_deg = 45.0          # phi0, from the normal: v1 = V0 cos(phi0), v2 = V0 sin(phi0)
# or instead of speed/angle_deg:  normal_speed = 0.7071  tangential_speed = 0.7071
position = 0.0            # x where the contact starts

[run]
t_max = 100.0             # stop here if the contact has not ended

[output]                  # used with --output DIR
# snapshot_times = [0.5, 1.0, 2.0]   # u(x, t) written at these times
snapshot_points = 201     # points per snapshot across the light cone
)";
  return text;
}

Scene default_scene() { return parse_scene(default_scene_toml(), {}, "<default scene>"); }

Scene parse_scene(std::string_view toml_text, const std::vector<std::string>& overrides,
                  std::string_view source) {
  toml::table doc;
  try {
    doc = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw SceneError(std::string(source), "TOML syntax error at line " + std::to_string(b.line) +
                                              ", column " + std::to_string(b.column) + ": " +
                                              std::string(e.description()));
  }
  for (const auto& o : overrides) apply_override(doc, o);
  return scene_from_table(doc);
}

Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  // An ifstream opens a directory and reads it as empty text ("missing required key").
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st))
    throw SceneError(path, "is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, "cannot open the scene file");
  // Read at most the limit (a pipe or a device such as /dev/zero has no size to ask).
  std::string text(max_scene_bytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw SceneError(path, "cannot read the scene file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > max_scene_bytes)
    throw SceneError(path, "the scene file is larger than " + std::to_string(max_scene_bytes) +
                               " bytes (a scene is a short TOML file)");
  return parse_scene(text, overrides, path);
}

void validate(const Scene& sc) {
  const auto finite = [](const std::string& key, double x) {
    if (!std::isfinite(x)) throw SceneError(key, "must be finite, got " + fmt(x));
  };
  const auto positive = [&](const std::string& key, double x) {
    finite(key, x);
    if (!(x > 0)) throw SceneError(key, "must be > 0, got " + fmt(x));
  };
  const StringParams& s = sc.string;
  const ImpactorParams& p = sc.impactor;
  const bool polar = p.form == VelocityForm::SpeedAngle;

  positive("string.density", s.density);
  positive("string.tension", s.tension);
  finite("string.support_stiffness", s.support_stiffness);
  if (s.support_stiffness < 0)
    throw SceneError("string.support_stiffness", "must be >= 0, got " + fmt(s.support_stiffness));
  positive("impactor.mass", p.mass);
  finite("impactor.position", p.position);
  finite(polar ? "impactor.speed" : "impactor.normal_speed", p.normal_speed);
  finite(polar ? "impactor.speed" : "impactor.tangential_speed", p.tangential_speed);
  if (!(p.normal_speed > 0))
    throw SceneError(polar ? "impactor.speed" : "impactor.normal_speed",
                     "the normal speed v1 must be > 0 (moving into the string), got " +
                         fmt(p.normal_speed));
  const double a = s.wave_speed();
  if (!(std::abs(p.tangential_speed) < a))
    throw SceneError(polar ? "impactor.speed" : "impactor.tangential_speed",
                     "|tangential speed| must be below the wave speed a = sqrt(T/rho) = " +
                         fmt(a) + ", got " + fmt(p.tangential_speed));
  positive("run.t_max", sc.run.t_max);

  if (s.left_end) finite("string.left_end", *s.left_end);
  if (s.right_end) finite("string.right_end", *s.right_end);
  if (s.left_end && s.right_end && !(*s.left_end < *s.right_end))
    throw SceneError("string.right_end", "must be > string.left_end = " + fmt(*s.left_end) +
                                             ", got " + fmt(*s.right_end));
  if (s.left_end && !(*s.left_end < p.position))
    throw SceneError("string.left_end", "must be < impactor.position = " + fmt(p.position) +
                                            ", got " + fmt(*s.left_end));
  if (s.right_end && !(p.position < *s.right_end))
    throw SceneError("string.right_end", "must be > impactor.position = " + fmt(p.position) +
                                             ", got " + fmt(*s.right_end));

  for (double t : sc.output.snapshot_times) {
    finite("output.snapshot_times", t);
    if (t < 0) throw SceneError("output.snapshot_times", "times must be >= 0, got " + fmt(t));
  }
  const OutputParams& o = sc.output;
  if (o.snapshot_points < 2 || o.snapshot_points > OutputParams::max_snapshot_points)
    throw SceneError("output.snapshot_points",
                     "must be an integer in [2, " +
                         std::to_string(OutputParams::max_snapshot_points) + "], got " +
                         std::to_string(o.snapshot_points));
  if (o.snapshot_times.size() > static_cast<std::size_t>(OutputParams::max_snapshot_times))
    throw SceneError("output.snapshot_times",
                     "at most " + std::to_string(OutputParams::max_snapshot_times) +
                         " snapshot times, got " + std::to_string(o.snapshot_times.size()));
  if (static_cast<long long>(o.snapshot_points) * static_cast<long long>(o.snapshot_times.size()) >
      OutputParams::max_snapshot_values)
    throw SceneError("output.snapshot_points",
                     std::to_string(o.snapshot_points) + " points at " +
                         std::to_string(o.snapshot_times.size()) +
                         " snapshot times exceed the limit of " +
                         std::to_string(OutputParams::max_snapshot_values) +
                         " values (points x times) per run");
}

Scene canonical_bounded_scene(double beta, double t_max) {
  Scene s = canonical_scene(0, 0, t_max);
  s.impactor.mass = 2 * beta;
  s.string.left_end = -1.0;
  s.string.right_end = 1.0;
  return s;
}

Scene canonical_scene(double beta, double angle_deg, double t_max, double speed) {
  Scene s;
  s.string.density = 1;
  s.string.tension = 1;
  s.string.support_stiffness = beta * beta;
  s.impactor.mass = 2;
  const double phi = angle_deg * std::numbers::pi / 180;
  s.impactor.normal_speed = speed * std::cos(phi);
  s.impactor.tangential_speed = angle_deg == 0 ? 0.0 : speed * std::sin(phi);
  s.impactor.form = VelocityForm::SpeedAngle;
  s.run.t_max = t_max;
  return s;
}

}  // namespace stringimpact
