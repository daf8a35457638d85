// core/tests/report_test.cpp — the report's guards (core/report.hpp): printable user strings,
// the tolerance fields, a contact that had not ended (null t*, the state at t_max) and the
// trace's level. (The output directory and gnuplot: app/tests/output_test.cpp.)
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "core/report.hpp"
#include "core/tests/fixtures.hpp"

namespace si = stringimpact;

namespace {

using si::test::outcome_with;

si::SolverOptions with_tol(double tol) {
  si::SolverOptions opt;
  opt.tol = tol;
  return opt;
}

// The strings a user could try on a plot (core/tests/fixtures.hpp).
const auto& nasty = si::test::hostile_strings;

}  // namespace

// ---- printable strings ----------------------------------------------------------------------

TEST(ReportPrintable, AcceptsPrintableNastyText) {
  for (const char* s : nasty) EXPECT_NO_THROW(si::check_printable("--x-label", s)) << s;
  EXPECT_NO_THROW(si::check_printable("--x-label", ""));
}

TEST(ReportPrintable, RefusesEveryControlCharacterNamingTheFlag) {
  for (int c = 0; c < 0x20; ++c) {
    const std::string s = std::string("ab") + static_cast<char>(c) + "cd";
    try {
      si::check_printable("--x-label", s);
      ADD_FAILURE() << "accepted control character " << c;
    } catch (const si::SceneError& e) {
      EXPECT_EQ(e.key(), "--x-label");
      EXPECT_NE(std::string(e.what()).find("at byte 3"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(si::check_printable("--output", "a\x7f"), si::SceneError);
  EXPECT_THROW(si::check_printable("--output", "x'\nsystem 'touch PWNED'\n#"), si::SceneError);
}

// ---- the tolerance --------------------------------------------------------------------------

TEST(ReportTolerance, MetAndNotMet) {
  si::Outcome o = outcome_with(5.8e-10);
  si::settle_tolerance(o, with_tol(1e-8));
  ASSERT_TRUE(o.accuracy.requested_tol && o.accuracy.tolerance_met);
  EXPECT_EQ(*o.accuracy.requested_tol, 1e-8);
  EXPECT_TRUE(*o.accuracy.tolerance_met);
  EXPECT_EQ(si::tolerance_warning(o), "");
  EXPECT_NE(si::outcome_summary(si::default_scene(), o).find("yes (estimate 5.8e-10 <= 1e-08)"),
            std::string::npos);
  EXPECT_EQ(si::done_line(o),
            "fake: done: resolution 128, 4 levels, error estimate 5.8e-10 (tolerance 1e-08 met), "
            "0.0031 s");

  o.accuracy.error_estimate = 4.8e-9;
  si::settle_tolerance(o, with_tol(1e-10));
  EXPECT_FALSE(*o.accuracy.tolerance_met);
  EXPECT_EQ(si::tolerance_warning(o),
            "the tolerance was not met: error estimate 4.8e-09 > --tol 1e-10 (solver fake)");
  EXPECT_NE(si::outcome_summary(si::default_scene(), o).find("NO (estimate 4.8e-09 > 1e-10)"),
            std::string::npos);
  const nlohmann::json j = si::outcome_to_json(si::default_scene(), o);
  EXPECT_EQ(j["accuracy"]["tolerance_met"], false);
  EXPECT_EQ(j["accuracy"]["requested_tol"].get<double>(), 1e-10);
}

TEST(ReportTolerance, DefaultTolerance) {
  si::Outcome o = outcome_with(1e-7);
  si::settle_tolerance(o, si::SolverOptions{});
  EXPECT_EQ(*o.accuracy.requested_tol, si::SolverOptions::default_tol);
  EXPECT_TRUE(*o.accuracy.tolerance_met);
}

TEST(ReportTolerance, EveryContactCountsButUnestimatedOnes) {
  si::Outcome o = outcome_with(1e-9);
  o.contacts.resize(3);
  o.contacts[0].error_estimate = 1e-9;
  o.contacts[1].error_estimate = std::numeric_limits<double>::infinity();  // not estimated
  o.contacts[2].error_estimate = 5e-9;
  si::settle_tolerance(o, with_tol(1e-8));
  EXPECT_TRUE(*o.accuracy.tolerance_met);
  EXPECT_EQ(si::tolerance_estimate(o), 5e-9);
  o.contacts[2].error_estimate = 2e-8;  // a later contact misses it
  si::settle_tolerance(o, with_tol(1e-8));
  EXPECT_FALSE(*o.accuracy.tolerance_met);
  EXPECT_EQ(si::tolerance_estimate(o), 2e-8);
  // The warning names the later contact that missed, and the first's own estimate.
  EXPECT_EQ(si::tolerance_warning(o),
            "the tolerance was not met: error estimate 2e-08 > --tol 1e-08 (solver fake; "
            "contact 3 of 3, the first's 1e-09)");
  o.contacts.clear();
  o.accuracy.error_estimate = std::nan("");
  si::settle_tolerance(o, with_tol(1e-8));
  EXPECT_FALSE(*o.accuracy.tolerance_met);
}

TEST(ReportTolerance, ResolutionGivesNull) {
  si::Outcome o = outcome_with(1e-3);
  si::settle_tolerance(o, with_tol(1e-8));  // settled before, then with --resolution
  si::SolverOptions opt;
  opt.resolution = 64;
  si::settle_tolerance(o, opt);
  EXPECT_FALSE(o.accuracy.requested_tol.has_value());
  EXPECT_FALSE(o.accuracy.tolerance_met.has_value());
  EXPECT_EQ(si::tolerance_warning(o), "");
  const nlohmann::json j = si::outcome_to_json(si::default_scene(), o);
  ASSERT_TRUE(j["accuracy"].contains("requested_tol"));
  EXPECT_TRUE(j["accuracy"]["requested_tol"].is_null());
  EXPECT_TRUE(j["accuracy"]["tolerance_met"].is_null());
  EXPECT_NE(si::done_line(o).find("no tolerance: --resolution"), std::string::npos);
}

// ---- silent states said (issue 24) ------------------------------------------------------------

namespace {
// The first contact had not ended: the state at t_max (the default scene: μ = 1, so τ = t).
si::Outcome open_at_t_max(double t) {
  si::Outcome o = outcome_with(1e-8);
  o.contact = {false, t, -0.42, 0.54, 0.3, -0.28, 0.48, 128.0, "t_max"};
  return o;
}
}  // namespace

TEST(ReportNotEnded, NoTStarTheStateAtTMaxUnderItsOwnName) {
  si::Scene sc = si::default_scene();
  sc.run.t_max = 0.5;
  const si::Outcome o = open_at_t_max(0.5);
  const nlohmann::json j = si::outcome_to_json(sc, o);
  const nlohmann::json& c = j["contact"];
  EXPECT_FALSE(c["ended"].get<bool>());
  EXPECT_EQ(c["end_reason"], "t_max");
  ASSERT_TRUE(c.contains("duration"));
  EXPECT_TRUE(c["duration"].is_null());
  ASSERT_TRUE(j["dimensionless"].contains("tau_star"));
  EXPECT_TRUE(j["dimensionless"]["tau_star"].is_null());
  EXPECT_DOUBLE_EQ(j["dimensionless"]["tau_at_t_max"].get<double>(), 0.5);
  const nlohmann::json& s = c["state_at_t_max"];
  EXPECT_DOUBLE_EQ(s["time"].get<double>(), 0.5);
  for (const char* k : {"normal_velocity", "tangential_velocity", "slide", "restitution",
                        "reflection_angle_deg", "deflection"})
    EXPECT_EQ(s[k], c[k]) << k;
  EXPECT_EQ(si::contact_warning(sc, o).rfind("the contact had not ended at t_max = 0.5 "
                                             "(run.t_max; tau = 2 rho a t/m = 0.5): ",
                                             0),
            0u)
      << si::contact_warning(sc, o);
  const std::string table = si::outcome_summary(sc, o);
  EXPECT_NE(table.find("contact ended            no (had not ended at t_max = 0.5)\n"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("- (contact had not ended at t_max; tau at t_max = 0.5)\n"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("K (energy restitution)   0.48 (at t_max)\n"), std::string::npos) << table;
}

// The advice depends on the scene: a longer run may end a supported or bounded contact, but
// without a support on an infinite string (h = 0) the contact never ends.
TEST(ReportNotEnded, TheAdviceSaysWhenALongerRunWouldNotEndIt) {
  si::Scene sc = si::default_scene();
  sc.run.t_max = 0.5;
  const si::Outcome o = open_at_t_max(0.5);
  EXPECT_NE(si::contact_warning(sc, o).find("raise run.t_max, e.g. to 2"), std::string::npos);
  sc.string.support_stiffness = 0;
  const std::string h0 = si::contact_warning(sc, o);
  EXPECT_EQ(h0.find("raise run.t_max"), std::string::npos) << h0;
  EXPECT_NE(h0.find("without a support it never ends"), std::string::npos) << h0;
  sc.string.right_end = 10.0;  // a reflection can end it
  EXPECT_NE(si::contact_warning(sc, o).find("raise run.t_max"), std::string::npos);
}

TEST(ReportNotEnded, AnEndedContactHasNoTMaxState) {
  const si::Outcome o = outcome_with(1e-8);
  const nlohmann::json j = si::outcome_to_json(si::default_scene(), o);
  EXPECT_DOUBLE_EQ(j["contact"]["duration"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(j["dimensionless"]["tau_star"].get<double>(), 4.0);
  EXPECT_TRUE(j["contact"]["state_at_t_max"].is_null());
  EXPECT_TRUE(j["dimensionless"]["tau_at_t_max"].is_null());
  EXPECT_EQ(si::contact_warning(si::default_scene(), o), "");
  EXPECT_EQ(si::outcome_summary(si::default_scene(), o).find("at t_max"), std::string::npos);
}

TEST(ReportTraceLevel, NamedInTheRecordAndTheTable) {
  si::Outcome o = outcome_with(1e-8);
  nlohmann::json j = si::outcome_to_json(si::default_scene(), o);
  ASSERT_TRUE(j.contains("trace_level"));
  EXPECT_TRUE(j["trace_level"].is_null());  // no trace recorded
  o.trace_level = si::TraceLevel{128, false, "the best level, not extrapolated", 2.5e-5};
  j = si::outcome_to_json(si::default_scene(), o);
  EXPECT_EQ(j["trace_level"]["resolution"], o.cost.resolution);
  EXPECT_EQ(j["trace_level"]["extrapolated"], false);
  EXPECT_EQ(j["trace_level"]["description"], "the best level, not extrapolated");
  EXPECT_DOUBLE_EQ(j["trace_level"]["difference_from_summary"].get<double>(), 2.5e-5);
  const std::string table = si::outcome_summary(si::default_scene(), o);
  EXPECT_NE(table.find("  trace                    resolution 128, the best level, not "
                       "extrapolated; 2.5e-05 from the summary\n"),
            std::string::npos)
      << table;
}
