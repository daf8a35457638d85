// core/tests/scene_test.cpp — the scene file: what parses, and every way input is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/report.hpp"
#include "core/tests/fixtures.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace {

// A scene assembled from its sections, so each case changes only what it tests.
const std::string S = "density = 1\ntension = 1\nsupport_stiffness = 1\n";
const std::string I = "mass = 2\nspeed = 1\nangle_deg = 45\n";
const std::string C = "mass = 2\nnormal_speed = 0.5\ntangential_speed = 0.25\n";
const std::string R = "t_max = 100\n";
const std::string nos = "density = 1\ntension = 1\n";  // [string] without support

std::string doc(const std::string& s = S, const std::string& i = I, const std::string& r = R,
                const std::string& extra = "") {
  return "[string]\n" + s + "[impactor]\n" + i + "[run]\n" + r + extra;
}

std::filesystem::path scenes_dir() {
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "scenes";
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

// ---- what parses ---------------------------------------------------------------------

TEST(SceneParse, DefaultSceneIsSeedCase) {
  const si::Scene sc = si::default_scene();
  EXPECT_EQ(sc.string.density, 1.0);
  EXPECT_EQ(sc.string.tension, 1.0);
  EXPECT_EQ(sc.string.support_stiffness, 1.0);
  EXPECT_TRUE(sc.string.infinite());
  EXPECT_EQ(sc.impactor.mass, 2.0);
  EXPECT_EQ(sc.impactor.position, 0.0);
  EXPECT_EQ(sc.impactor.form, si::VelocityForm::SpeedAngle);
  EXPECT_NEAR(sc.impactor.normal_speed, 1 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(sc.impactor.tangential_speed, 1 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(sc.impactor.speed(), 1.0, 1e-15);
  EXPECT_NEAR(sc.impactor.angle_deg(), 45.0, 1e-13);
  EXPECT_EQ(sc.run.t_max, 100.0);
  EXPECT_TRUE(sc.output.snapshot_times.empty());
  EXPECT_EQ(sc.output.snapshot_points, 201);
  EXPECT_DOUBLE_EQ(sc.string.wave_speed(), 1.0);
  EXPECT_DOUBLE_EQ(sc.string.support_frequency(), 1.0);
  EXPECT_DOUBLE_EQ(sc.mass_ratio_time(), 1.0);
  EXPECT_DOUBLE_EQ(sc.beta(), 1.0);
}

TEST(SceneParse, ScenesFolderMatchesDefaultAndParses) {
  EXPECT_EQ(read(scenes_dir() / "default.toml"), si::default_scene_toml());
  const si::Scene central = si::parse_scene_file((scenes_dir() / "central_beta1.toml").string());
  EXPECT_EQ(central.impactor.tangential_speed, 0.0);
  EXPECT_DOUBLE_EQ(central.beta(), 1.0);
  const si::Scene skew = si::parse_scene_file((scenes_dir() / "h0_skew30.toml").string());
  EXPECT_EQ(skew.beta(), 0.0);
  EXPECT_NEAR(skew.impactor.angle_deg(), 30.0, 1e-12);
  EXPECT_EQ(skew.run.t_max, 10.0);
}

TEST(SceneParse, DerivedGroups) {
  // ρ = 4, T = 16: a = 2; m = 2: μ = m/(2ρa) = 1/8; k = 36: h = 3, β = hμ = 3/8.
  const si::Scene sc = si::parse_scene(
      doc("density = 4\ntension = 16\nsupport_stiffness = 36\n", C));
  EXPECT_DOUBLE_EQ(sc.string.wave_speed(), 2.0);
  EXPECT_DOUBLE_EQ(sc.string.support_frequency(), 3.0);
  EXPECT_DOUBLE_EQ(sc.impactor.mass, 2.0);
  EXPECT_DOUBLE_EQ(sc.mass_ratio_time(), 2.0 / 16.0);
  EXPECT_DOUBLE_EQ(sc.beta(), 3.0 * 2.0 / 16.0);
}

TEST(SceneParse, ComponentsFormIsKeptExactly) {
  const si::Scene sc = si::parse_scene(doc(S, C));
  EXPECT_EQ(sc.impactor.form, si::VelocityForm::Components);
  EXPECT_EQ(sc.impactor.normal_speed, 0.5);
  EXPECT_EQ(sc.impactor.tangential_speed, 0.25);
  EXPECT_DOUBLE_EQ(sc.impactor.speed(), std::hypot(0.5, 0.25));
  EXPECT_DOUBLE_EQ(sc.impactor.angle_deg(), std::atan2(0.25, 0.5) * 180 / std::numbers::pi);
}

TEST(SceneParse, NegativeTangentialSpeedAndAngle) {
  const si::Scene sc = si::parse_scene(doc(S, "mass = 2\nspeed = 1\nangle_deg = -30\n"));
  EXPECT_NEAR(sc.impactor.tangential_speed, -0.5, 1e-15);
  EXPECT_NEAR(sc.impactor.angle_deg(), -30.0, 1e-12);
}

TEST(SceneParse, IntegersAcceptedAsNumbers) {
  const si::Scene sc = si::parse_scene(doc(
      "density = 2\ntension = 8\n", "mass = 3\nnormal_speed = 1\ntangential_speed = 0\n",
      "t_max = 7\n", "[output]\nsnapshot_times = [0, 1, 2.5]\nsnapshot_points = 11\n"));
  EXPECT_EQ(sc.string.density, 2.0);
  EXPECT_EQ(sc.string.support_stiffness, 0.0);  // default
  EXPECT_EQ(sc.impactor.mass, 3.0);
  EXPECT_EQ(sc.run.t_max, 7.0);
  EXPECT_EQ(sc.output.snapshot_times, (std::vector<double>{0, 1, 2.5}));
  EXPECT_EQ(sc.output.snapshot_points, 11);
}

TEST(SceneParse, BoundedStringAccepted) {
  const si::Scene sc = si::parse_scene(
      doc(S + "left_end = -1\nright_end = 2\n", I + "position = 0.5\n"));
  ASSERT_TRUE(sc.string.left_end && sc.string.right_end);
  EXPECT_EQ(*sc.string.left_end, -1.0);
  EXPECT_EQ(*sc.string.right_end, 2.0);
  EXPECT_EQ(sc.impactor.position, 0.5);
  EXPECT_FALSE(sc.string.infinite());
  const si::Scene half = si::parse_scene(doc(S + "right_end = 3\n"));
  EXPECT_FALSE(half.string.left_end);
  EXPECT_FALSE(half.string.infinite());
}

TEST(SceneParse, Overrides) {
  const si::Scene sc = si::parse_scene(
      doc(), {"impactor.mass=3", "run.t_max=5e1", "output.snapshot_times=[1,2]",
              "string.support_stiffness = 0", "impactor.angle_deg=0"});
  EXPECT_EQ(sc.impactor.mass, 3.0);
  EXPECT_EQ(sc.run.t_max, 50.0);
  EXPECT_EQ(sc.output.snapshot_times, (std::vector<double>{1, 2}));
  EXPECT_EQ(sc.string.support_stiffness, 0.0);
  EXPECT_EQ(sc.beta(), 0.0);
  EXPECT_EQ(sc.impactor.normal_speed, 1.0);
  EXPECT_EQ(sc.impactor.tangential_speed, 0.0);
}

TEST(SceneParse, OverridesApplyInOrderAndCreateSections) {
  const si::Scene sc = si::parse_scene(
      doc(), {"impactor.mass=3", "impactor.mass=4.5", "output.snapshot_points=11"});
  EXPECT_EQ(sc.impactor.mass, 4.5);
  EXPECT_EQ(sc.output.snapshot_points, 11);
}

TEST(SceneParse, OverridesOfTheComponentsForm) {
  const si::Scene sc = si::parse_scene(doc(S, C), {"impactor.tangential_speed=-0.125"});
  EXPECT_EQ(sc.impactor.tangential_speed, -0.125);
  EXPECT_EQ(sc.impactor.normal_speed, 0.5);
}

TEST(SceneParse, OverridesOnDefaultScene) {
  const si::Scene sc = si::parse_scene(si::default_scene_toml(), {"string.support_stiffness=4"},
                                       "<default scene>");
  EXPECT_DOUBLE_EQ(sc.beta(), 2.0);
}

TEST(SceneParse, ValidateRejectsHandBuiltScenes) {
  si::Scene sc = si::default_scene();
  EXPECT_NO_THROW(si::validate(sc));
  sc.impactor.mass = -1;
  EXPECT_THROW(si::validate(sc), si::SceneError);
  sc = si::default_scene();
  sc.string.density = std::nan("");
  EXPECT_THROW(si::validate(sc), si::SceneError);
}

TEST(SceneParse, ErrorMessages) {
  try {
    si::parse_scene(doc(S, "mass = -2\nspeed = 1\nangle_deg = 0\n"));
    FAIL() << "no error";
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), "impactor.mass");
    EXPECT_EQ(std::string(e.what()).rfind("scene key 'impactor.mass': ", 0), 0u) << e.what();
  }
  try {
    si::parse_scene("[string]\ndensity = 1\ntension = = 1\n", {}, "my.toml");
    FAIL() << "no error";
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), "my.toml");
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

TEST(SceneParse, MissingFile) {
  try {
    si::parse_scene_file("/nonexistent/scene.toml");
    FAIL() << "no error";
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), "/nonexistent/scene.toml");
  }
}

// A compliant head is read with its defaults (p = 1.5, alpha = 0) and echoed; the rigid law
// echoes only its name.
TEST(SceneParse, CompliantContactIsReadAndEchoed) {
  const si::Scene rigid = si::parse_scene(doc());
  EXPECT_FALSE(rigid.contact.compliant());
  EXPECT_EQ(si::scene_to_json(rigid)["contact"], nlohmann::json({{"law", "rigid"}, {"hold", false}}));
  const si::Scene h = si::parse_scene(doc(), {"contact.law=\"hertz\"", "contact.stiffness=250"});
  ASSERT_TRUE(h.contact.compliant());
  EXPECT_EQ(h.contact.stiffness, 250.0);
  EXPECT_EQ(h.contact.exponent, 1.5);
  EXPECT_EQ(h.contact.damping, 0.0);
  const si::Scene f = si::parse_scene(
      doc(S, I, R, "[contact]\nlaw = \"hertz\"\nstiffness = 4.5e9\nexponent = 2.5\ndamping = 1e-4\n"));
  EXPECT_EQ(f.contact.exponent, 2.5);
  EXPECT_EQ(si::scene_to_json(f)["contact"]["damping"], 1e-4);
  // The damping ratio of a linear spring on the h = 0 string: sqrt(K m)/(4 rho a).
  const si::Scene lin = si::parse_scene(
      doc(nos, I, R), {"contact.law=\"hertz\"", "contact.stiffness=8", "contact.exponent=1"});
  EXPECT_DOUBLE_EQ(lin.damping_ratio(), 1.0);
  EXPECT_TRUE(lin.contact_never_ends());
  const si::Scene under = si::parse_scene(
      doc(nos, I, R), {"contact.law=\"hertz\"", "contact.stiffness=2", "contact.exponent=1"});
  EXPECT_DOUBLE_EQ(under.damping_ratio(), 0.5);
  EXPECT_FALSE(under.contact_never_ends());
}

// ---- every way input is refused ------------------------------------------------------

struct BadCase {
  std::string name;
  std::string toml;
  std::vector<std::string> overrides;
  std::string key;  // the key SceneError must name
};

class SceneRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneRejects, NamesTheKey) {
  const BadCase& c = GetParam();
  try {
    const si::Scene sc = si::parse_scene(c.toml, c.overrides);
    FAIL() << "accepted; mass = " << sc.impactor.mass;
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), c.key) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Bad, SceneRejects,
    ::testing::Values(
        // unknown names
        BadCase{"unknown_key", doc(S, I + "colour = 'red'\n"), {}, "impactor.colour"},
        BadCase{"unknown_string_key", doc(S + "length = 3\n"), {}, "string.length"},
        BadCase{"unknown_section", doc(S, I, R, "[colour]\nred = 1\n"), {}, "colour"},
        BadCase{"unknown_top_level_key", "answer = 42\n" + doc(), {}, "answer"},
        BadCase{"section_not_table", "run = 1\n[string]\n" + S + "[impactor]\n" + I, {}, "run"},
        BadCase{"nested_table", doc(S, I, R, "[run.extra]\nx = 1\n"), {}, "run.extra"},
        // missing required keys
        BadCase{"missing_density", doc("tension = 1\n"), {}, "string.density"},
        BadCase{"missing_tension", doc("density = 1\n"), {}, "string.tension"},
        BadCase{"missing_mass", doc(S, "speed = 1\nangle_deg = 45\n"), {}, "impactor.mass"},
        BadCase{"missing_t_max", doc(S, I, ""), {}, "run.t_max"},
        BadCase{"missing_run_section", "[string]\n" + S + "[impactor]\n" + I, {}, "run.t_max"},
        BadCase{"missing_string_section", "[impactor]\n" + I + "[run]\n" + R, {},
                "string.density"},
        BadCase{"missing_impactor_section", "[string]\n" + S + "[run]\n" + R, {},
                "impactor.mass"},
        BadCase{"empty_document", "", {}, "string.density"},
        // velocity forms
        BadCase{"both_forms", doc(S, I + "normal_speed = 1\n"), {}, "impactor.normal_speed"},
        BadCase{"both_forms_tangential", doc(S, I + "tangential_speed = 0\n"), {},
                "impactor.tangential_speed"},
        BadCase{"both_forms_by_override", doc(), {"impactor.normal_speed=1"},
                "impactor.normal_speed"},
        BadCase{"both_forms_speed_override", doc(S, C), {"impactor.speed=1"},
                "impactor.normal_speed"},
        BadCase{"neither_form", doc(S, "mass = 2\n"), {}, "impactor.speed"},
        BadCase{"speed_without_angle", doc(S, "mass = 2\nspeed = 1\n"), {}, "impactor.angle_deg"},
        BadCase{"angle_without_speed", doc(S, "mass = 2\nangle_deg = 1\n"), {}, "impactor.speed"},
        BadCase{"normal_without_tangential", doc(S, "mass = 2\nnormal_speed = 1\n"), {},
                "impactor.tangential_speed"},
        BadCase{"tangential_without_normal", doc(S, "mass = 2\ntangential_speed = 0\n"), {},
                "impactor.normal_speed"},
        // non-finite values (valid TOML)
        BadCase{"nan_mass", doc(S, "mass = nan\nspeed = 1\nangle_deg = 0\n"), {}, "impactor.mass"},
        BadCase{"inf_density", doc("density = inf\ntension = 1\n"), {}, "string.density"},
        BadCase{"minus_inf_tension", doc("density = 1\ntension = -inf\n"), {}, "string.tension"},
        BadCase{"nan_stiffness", doc(nos + "support_stiffness = nan\n"), {},
                "string.support_stiffness"},
        BadCase{"inf_speed", doc(S, "mass = 2\nspeed = inf\nangle_deg = 0\n"), {},
                "impactor.speed"},
        BadCase{"nan_angle", doc(S, "mass = 2\nspeed = 1\nangle_deg = nan\n"), {},
                "impactor.angle_deg"},
        BadCase{"nan_normal_speed", doc(S, "mass = 2\nnormal_speed = nan\ntangential_speed = 0\n"),
                {}, "impactor.normal_speed"},
        BadCase{"inf_position", doc(S, I + "position = inf\n"), {}, "impactor.position"},
        BadCase{"inf_t_max", doc(S, I, "t_max = inf\n"), {}, "run.t_max"},
        BadCase{"nan_left_end", doc(S + "left_end = nan\n"), {}, "string.left_end"},
        BadCase{"nan_snapshot_time", doc(S, I, R, "[output]\nsnapshot_times = [1, nan]\n"), {},
                "output.snapshot_times"},
        BadCase{"nan_by_override", doc(), {"impactor.mass=nan"}, "impactor.mass"},
        BadCase{"inf_by_override", doc(), {"run.t_max=inf"}, "run.t_max"},
        // non-physical values
        BadCase{"mass_zero", doc(S, "mass = 0\nspeed = 1\nangle_deg = 0\n"), {}, "impactor.mass"},
        BadCase{"mass_negative", doc(), {"impactor.mass=-1"}, "impactor.mass"},
        BadCase{"density_zero", doc("density = 0\ntension = 1\n"), {}, "string.density"},
        BadCase{"density_negative", doc("density = -1\ntension = 1\n"), {}, "string.density"},
        BadCase{"tension_zero", doc("density = 1\ntension = 0\n"), {}, "string.tension"},
        BadCase{"tension_negative", doc("density = 1\ntension = -2\n"), {}, "string.tension"},
        BadCase{"stiffness_negative", doc(nos + "support_stiffness = -1\n"), {},
                "string.support_stiffness"},
        BadCase{"speed_zero", doc(S, "mass = 2\nspeed = 0\nangle_deg = 0\n"), {},
                "impactor.speed"},
        BadCase{"speed_negative", doc(), {"impactor.speed=-1"}, "impactor.speed"},
        BadCase{"normal_speed_zero", doc(S, C), {"impactor.normal_speed=0"},
                "impactor.normal_speed"},
        BadCase{"normal_speed_negative", doc(S, C), {"impactor.normal_speed=-0.5"},
                "impactor.normal_speed"},
        BadCase{"tangential_equals_a", doc(S, C), {"impactor.tangential_speed=1"},
                "impactor.tangential_speed"},
        BadCase{"tangential_equals_minus_a", doc(S, C), {"impactor.tangential_speed=-1"},
                "impactor.tangential_speed"},
        BadCase{"tangential_above_a", doc("density = 1\ntension = 4\n", C),
                {"impactor.tangential_speed=2.5"}, "impactor.tangential_speed"},
        BadCase{"tangential_above_a_polar", doc(S, "mass = 2\nspeed = 2\nangle_deg = 60\n"), {},
                "impactor.speed"},
        BadCase{"t_max_zero", doc(S, I, "t_max = 0\n"), {}, "run.t_max"},
        BadCase{"t_max_negative", doc(), {"run.t_max=-5"}, "run.t_max"},
        BadCase{"angle_90", doc(), {"impactor.angle_deg=90"}, "impactor.angle_deg"},
        BadCase{"angle_minus_90", doc(), {"impactor.angle_deg=-90"}, "impactor.angle_deg"},
        BadCase{"angle_120", doc(), {"impactor.angle_deg=120"}, "impactor.angle_deg"},
        BadCase{"snapshot_time_negative", doc(), {"output.snapshot_times=[1,-1]"},
                "output.snapshot_times"},
        BadCase{"snapshot_points_one", doc(), {"output.snapshot_points=1"},
                "output.snapshot_points"},
        // wrong types
        BadCase{"string_for_number", doc(S, "mass = 'two'\nspeed = 1\nangle_deg = 0\n"), {},
                "impactor.mass"},
        BadCase{"bool_for_number", doc(S, I, "t_max = true\n"), {}, "run.t_max"},
        BadCase{"array_for_number", doc("density = [1]\ntension = 1\n"), {}, "string.density"},
        BadCase{"table_for_number", doc(S, I, "t_max = {x = 1}\n"), {}, "run.t_max"},
        BadCase{"bare_word_override", doc(), {"impactor.mass=heavy"}, "impactor.mass"},
        BadCase{"number_for_array", doc(), {"output.snapshot_times=1"}, "output.snapshot_times"},
        BadCase{"string_in_array", doc(), {"output.snapshot_times=[1,'a']"},
                "output.snapshot_times"},
        BadCase{"float_for_int", doc(), {"output.snapshot_points=20.5"},
                "output.snapshot_points"},
        // syntax errors: the key is the source name
        BadCase{"toml_syntax_error", "[string\ndensity = 1\n", {}, "<scene>"},
        BadCase{"toml_duplicate_key", doc(S + "density = 2\n"), {}, "<scene>"},
        BadCase{"toml_bad_value", doc(S, "mass = 2kg\nspeed = 1\nangle_deg = 0\n"), {}, "<scene>"},
        // malformed overrides: the key is the override text
        BadCase{"override_no_equals", doc(), {"impactor.mass"}, "impactor.mass"},
        BadCase{"override_no_section", doc(), {"mass=3"}, "mass=3"},
        BadCase{"override_empty_section", doc(), {".mass=3"}, ".mass=3"},
        BadCase{"override_empty_key", doc(), {"impactor.=3"}, "impactor.=3"},
        BadCase{"override_empty_value", doc(), {"impactor.mass="}, "impactor.mass="},
        BadCase{"override_unknown_key", doc(), {"impactor.colour=red"}, "impactor.colour"},
        BadCase{"override_unknown_section", doc(), {"colour.red=1"}, "colour"},
        // bounded strings
        BadCase{"left_end_above_right_end", doc(S + "left_end = 1\nright_end = -1\n"), {},
                "string.right_end"},
        BadCase{"left_end_equals_right_end", doc(S + "left_end = 2\nright_end = 2\n"), {},
                "string.right_end"},
        BadCase{"left_end_at_position", doc(S + "left_end = 0\n"), {}, "string.left_end"},
        BadCase{"left_end_right_of_position", doc(S + "left_end = 1\nright_end = 3\n"), {},
                "string.left_end"},
        BadCase{"right_end_at_position", doc(S + "right_end = 0\n"), {}, "string.right_end"},
        BadCase{"position_outside_ends", doc(S + "left_end = -1\nright_end = 1\n"),
                {"impactor.position=5"}, "string.right_end"},
        // the solvers' canonical units (times in mu = m/(2 rho a)) must exist: a subnormal mu,
        // a t_max or snapshot time of inf mu, a support whose beta^2 underflows (moc hung
        // on the first two, and answered the third as if k = 0)
        BadCase{"subnormal_mu", doc(), {"impactor.mass=1e-308"}, "impactor.mass"},
        BadCase{"t_max_overflows_in_mu", doc(), {"impactor.mass=1e-307"}, "run.t_max"},
        BadCase{"snapshot_overflows_in_mu", doc(S, I, "t_max = 1e-300\n",
                                                "[output]\nsnapshot_times = [1e10]\n"),
                {"impactor.mass=1e-300"}, "output.snapshot_times"},
        BadCase{"beta_squared_underflows", doc(), {"impactor.mass=1e-200", "run.t_max=1e-150"},
                "string.support_stiffness"},
        // and one whose beta^2 overflows (the refusals printed "beta = inf")
        BadCase{"beta_squared_overflows", doc(), {"impactor.mass=1e200"},
                "string.support_stiffness"},
        // [contact]: the law's name, its parameters' ranges, parameters of the rigid law
        BadCase{"unknown_path", doc(), {"impactor.path=\"guided\""}, "impactor.path"},
        BadCase{"path_not_string", doc(), {"impactor.path=true"}, "impactor.path"},
        BadCase{"unknown_contact_law", doc(), {"contact.law=\"spring\""}, "contact.law"},
        BadCase{"contact_law_not_string", doc(), {"contact.law=1"}, "contact.law"},
        BadCase{"hertz_without_stiffness", doc(), {"contact.law=\"hertz\""},
                "contact.stiffness"},
        BadCase{"hertz_stiffness_zero", doc(), {"contact.law=\"hertz\"", "contact.stiffness=0"},
                "contact.stiffness"},
        BadCase{"hertz_stiffness_negative", doc(),
                {"contact.law=\"hertz\"", "contact.stiffness=-5"}, "contact.stiffness"},
        BadCase{"hertz_exponent_below_one", doc(),
                {"contact.law=\"hertz\"", "contact.stiffness=1", "contact.exponent=0.5"},
                "contact.exponent"},
        BadCase{"hertz_exponent_above_range", doc(),
                {"contact.law=\"hertz\"", "contact.stiffness=1", "contact.exponent=11"},
                "contact.exponent"},
        BadCase{"hertz_damping_negative", doc(),
                {"contact.law=\"hertz\"", "contact.stiffness=1", "contact.damping=-0.1"},
                "contact.damping"},
        BadCase{"rigid_with_stiffness", doc(), {"contact.stiffness=100"}, "contact.stiffness"},
        BadCase{"rigid_with_exponent", doc(), {"contact.law=\"rigid\"", "contact.exponent=2"},
                "contact.exponent"},
        BadCase{"rigid_with_damping", doc(), {"contact.damping=0"}, "contact.damping"},
        // the scaled stiffness K (a mu)^p / T must stay in double range
        BadCase{"hertz_stiffness_overflows_scaled", doc(),
                {"contact.law=\"hertz\"", "contact.stiffness=1e300", "contact.exponent=10",
                 "impactor.mass=1e100"},
                "contact.stiffness"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return info.param.name; });

// ---- the report of a run (core/report.hpp): the contract fields, no NaN ----------------
// (Here rather than in a file of their own: core_tests is built from this file.)

namespace {
using si::test::fake_outcome;
}  // namespace

TEST(SceneReport, JsonHasTheContractFields) {
  const si::Scene sc = si::default_scene();
  const nlohmann::json j = si::outcome_to_json(sc, fake_outcome());
  for (const char* k : {"solver", "scene", "contact", "dimensionless", "accuracy", "diagnostics",
                        "cost"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"ended", "duration", "normal_velocity", "tangential_velocity", "slide",
                        "restitution", "reflection_angle_deg", "deflection"})
    EXPECT_TRUE(j["contact"].contains(k)) << k;
  for (const char* k : {"beta", "tau_star", "z_star", "impact_angle_deg"})
    EXPECT_TRUE(j["dimensionless"].contains(k)) << k;
  for (const char* k : {"wall_seconds", "resolution", "work", "levels", "path"})
    EXPECT_TRUE(j["cost"].contains(k)) << k;
  EXPECT_EQ(j["scene"]["impactor"]["mass"].get<double>(), 2.0);
  EXPECT_FALSE(j["scene"]["string"].contains("left_end"));
  EXPECT_DOUBLE_EQ(j["dimensionless"]["tau_star"].get<double>(), 4.0);
  // Round trip of the full precision.
  EXPECT_EQ(nlohmann::json::parse(j.dump())["scene"]["impactor"]["normal_speed"].get<double>(),
            sc.impactor.normal_speed);
}

TEST(SceneReport, NonFiniteIsABug) {
  si::Outcome o = fake_outcome();
  o.contact.restitution = std::nan("");
  EXPECT_THROW(si::outcome_to_json(si::default_scene(), o), si::SolverError);
  EXPECT_FALSE(si::outcome_summary(si::default_scene(), fake_outcome()).empty());
}
