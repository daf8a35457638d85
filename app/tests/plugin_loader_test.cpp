// app/tests/plugin_loader_test.cpp — the plugin loader (app/plugins.hpp) and the registry's
// all-or-none registration, in-process: what plugins_test.sh sees through the CLI, plus the
// checks a test plugin cannot reach (every traits rule) and that a failed load leaves the
// registry as it was. The test plugins: app/tests/plugins (TEST_PLUGIN_DIR).
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "app/plugins.hpp"
#include "app/registry.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace {

std::string lib(const std::string& c) {
  return std::string(TEST_PLUGIN_DIR) + "/libtest_plugin_" + c + ".so";
}

// A valid entry of a name of its own (analytic's functions).
si::SolverEntry entry(const std::string& name) {
  si::SolverEntry e = *si::find_solver("analytic");
  e.name = e.traits.name = name;
  e.origin.clear();
  return e;
}

std::string problem(const si::SolverEntry& e, const std::vector<si::SolverEntry>& staged = {}) {
  return si::validate_plugin_entry(e, staged);
}

}  // namespace

TEST(PluginPaths, ColonSeparatedEmptyPartsSkipped) {
  EXPECT_EQ(si::plugin_path_list(""), std::vector<std::string>{});
  EXPECT_EQ(si::plugin_path_list("a.so::/x/b.so:"), (std::vector<std::string>{"a.so", "/x/b.so"}));
  EXPECT_EQ(si::plugin_path_list(":"), std::vector<std::string>{});
}

TEST(PluginEntry, EveryTraitsRule) {
  EXPECT_EQ(problem(entry("mine")), "");
  EXPECT_NE(problem(entry("")).find("without a name"), std::string::npos);
  EXPECT_NE(problem(entry("my solver")).find("whitespace"), std::string::npos);
  EXPECT_NE(problem(entry("auto")).find("reserved"), std::string::npos);
  EXPECT_NE(problem(entry("moc")).find("taken by a built-in solver"), std::string::npos);
  EXPECT_NE(problem(entry("mine"), {entry("mine")}).find("registered twice"), std::string::npos);
  auto e = entry("mine");
  e.traits.name = "other";
  EXPECT_NE(problem(e).find("traits.name is 'other'"), std::string::npos);
  e = entry("mine");
  e.solve = nullptr;
  EXPECT_NE(problem(e).find("supports and solve"), std::string::npos);
  e = entry("mine");
  e.summary.clear();
  EXPECT_NE(problem(e).find("no summary"), std::string::npos);
  for (double order : {-1.0, 0.0, std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()}) {
    e = entry("mine");
    e.traits.order = order;
    EXPECT_NE(problem(e).find("an order must be positive and finite"), std::string::npos) << order;
  }
  e = entry("mine");
  e.traits.error_exponents = {2, -4};
  EXPECT_NE(problem(e).find("error_exponents has -4"), std::string::npos);
  e = entry("mine");
  e.traits.finest_tol = -1e-9;
  EXPECT_NE(problem(e).find("finest_tol"), std::string::npos);
  e = entry("mine");
  e.traits.auto_rank = -1;
  EXPECT_NE(problem(e).find("auto_rank = -1"), std::string::npos);
}

TEST(Registry, RegisterSolversIsAllOrNone) {
  const std::size_t before = si::solver_registry().size();
  std::vector<si::SolverEntry> batch;
  batch.push_back(entry("batch-one"));
  batch.push_back(entry("moc"));
  EXPECT_THROW(si::register_solvers(std::move(batch)), std::invalid_argument);
  EXPECT_EQ(si::solver_registry().size(), before);
  EXPECT_EQ(si::find_solver("batch-one"), nullptr);
  batch.clear();
  batch.push_back(entry("batch-two"));
  batch.push_back(entry("batch-two"));
  EXPECT_THROW(si::register_solvers(std::move(batch)), std::invalid_argument);
  EXPECT_EQ(si::solver_registry().size(), before);
}

TEST(PluginLoader, EveryBadPluginLeavesTheRegistryAsItWas) {
  const std::size_t before = si::solver_registry().size();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {lib("missing"), "cannot open"},
      {std::string(TEST_PLUGIN_DIR), "is a directory"},
      {lib("no_entry"), "no entry point"},
      {lib("abi"), "built for plugin ABI 999"},
      {lib("version"), "built for stringimpact 0.0.0-other"},
      {lib("throws"), "its registration threw: the test plugin refuses to register"},
      {lib("moc"), "solver 'moc': the name is taken by a built-in solver"},
      {lib("noname"), "a solver without a name"},
      {lib("order"), "traits.order = -1"},
      {lib("none"), "it registered no solver"},
  };
  for (const auto& [path, reason] : cases) {
    try {
      si::load_plugin(path);
      ADD_FAILURE() << path << " loaded";
    } catch (const si::PluginError& e) {
      EXPECT_EQ(e.path(), path);
      EXPECT_NE(e.reason().find(reason), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()), "plugin '" + path + "': " + e.reason());
    }
    EXPECT_EQ(si::solver_registry().size(), before) << path;
  }
  EXPECT_TRUE(si::loaded_plugins().empty());
}

TEST(PluginLoader, AGoodPluginIsRegisteredButNeverChosenByAuto) {
  const si::LoadedPlugin& p = si::load_plugin(lib("good"));
  EXPECT_EQ(p.name, "test_plugin");
  EXPECT_EQ(p.solvers, std::vector<std::string>{"plugin-fixed"});
  ASSERT_EQ(si::loaded_plugins().size(), 1u);
  const si::SolverEntry* e = si::find_solver("plugin-fixed");
  ASSERT_NE(e, nullptr);
  EXPECT_TRUE(e->plugin);
  EXPECT_EQ(e->origin, p.file);
  EXPECT_EQ(e->origin.front(), '/');
  EXPECT_EQ(si::find_solver("moc")->origin, "built-in");
  for (const si::SolverEntry* x : si::auto_order()) EXPECT_NE(x, e);
  const si::Scene scene = si::parse_scene(si::default_scene_toml(), {}, "<default>");
  EXPECT_NE(si::choose_solver(scene).entry, e);
  // Its code, in the plugin, runs in this process.
  const si::Outcome o = e->solve(scene, si::SolverOptions{});
  EXPECT_DOUBLE_EQ(o.contact.duration, scene.run.t_max / 2);
  // Loaded again: refused, and said to be the same library.
  try {
    si::load_plugin(lib("good"));
    ADD_FAILURE() << "loaded twice";
  } catch (const si::PluginError& err) {
    EXPECT_NE(err.reason().find("(the same library, loaded twice)"), std::string::npos) << err.what();
  }
  EXPECT_EQ(si::loaded_plugins().size(), 1u);
}
