// core/tests/report_test.cpp — the report's guards (core/report.hpp): printable user strings
// and the tolerance fields. (The output directory and gnuplot: app/tests/output_test.cpp.)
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
