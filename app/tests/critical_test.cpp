// app/tests/critical_test.cpp — the jump finder of `stringimpact critical` (app/critical.hpp)
// and the sweep (app/sweep.hpp): on synthetic functions (jumps, steep smooth parts, kinks,
// noise), and on seed 001's bounded canonical scene with any registered solver.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "app/critical.hpp"
#include "app/registry.hpp"
#include "app/sweep.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace {

// locate_jumps on f sampled at n equally spaced points of [a, b].
std::vector<si::Jump> jumps_of(const std::function<double(double)>& f, double a, double b,
                               int n, si::CriticalOptions opt = {},
                               si::ScanStats* st = nullptr) {
  std::vector<double> x(static_cast<std::size_t>(n)), d(x.size());
  for (int i = 0; i < n; ++i) {
    x[std::size_t(i)] = a + (b - a) * i / (n - 1);
    d[std::size_t(i)] = f(x[std::size_t(i)]);
  }
  return si::locate_jumps(x, d, f, opt, st);
}

si::CriticalOptions tight() {
  si::CriticalOptions o;
  o.xtol = 1e-12;
  o.noise = 1e-13;
  return o;
}

}  // namespace

// ---- synthetic ------------------------------------------------------------------------

TEST(CriticalSynthetic, StepOnASlope) {
  const auto f = [](double x) { return x + (x > 0.3 ? 1.0 : 0.0); };
  const auto j = jumps_of(f, 0, 1, 41, tight());
  ASSERT_EQ(j.size(), 1u);
  EXPECT_NEAR(j[0].value, 0.3, 1e-12);
  EXPECT_LE(j[0].bracket(), 1e-12);
  EXPECT_NEAR(j[0].duration_below, 0.3, 1e-11);
  EXPECT_NEAR(j[0].duration_above, 1.3, 1e-11);
}

TEST(CriticalSynthetic, JumpAgainstASteepSlope) {
  // The smooth step per coarse interval (0.25) is a quarter of the jump, and of the other sign:
  // |d(x_{i+1}) − d(x_i)| across the jump is 0.75, less than the jump itself.
  const auto f = [](double x) { return 10 * x + x * x - (x > 0.61 ? 1.0 : 0.0); };
  const auto j = jumps_of(f, 0, 1, 41, tight());
  ASSERT_EQ(j.size(), 1u);
  EXPECT_NEAR(j[0].value, 0.61, 1e-12);
  EXPECT_NEAR(j[0].size(), -1.0, 1e-9);
}

TEST(CriticalSynthetic, SteepButSmoothIsNotAJump) {
  // A tanh front of width 1e-4: at the coarse step 0.025 it looks like a jump of 2; refined
  // below its width it is smooth.
  si::ScanStats st;
  const auto f = [](double x) { return std::tanh((x - 0.5123) / 1e-4); };
  EXPECT_TRUE(jumps_of(f, 0, 1, 41, tight(), &st).empty());
  EXPECT_GE(st.candidates, 1u);
  EXPECT_EQ(st.rejected, st.candidates);
  // The same front at width 1e-15 is a jump at the tolerance 1e-12.
  const auto g = [](double x) { return std::tanh((x - 0.5123) / 1e-15); };
  const auto j = jumps_of(g, 0, 1, 41, tight());
  ASSERT_EQ(j.size(), 1u);
  EXPECT_NEAR(j[0].value, 0.5123, 1e-12);
}

TEST(CriticalSynthetic, KinksAndCurvatureAreNotJumps) {
  const auto f = [](double x) { return std::abs(x - 0.4037) + 3 * std::abs(x - 0.7) + x * x * x; };
  EXPECT_TRUE(jumps_of(f, 0, 1, 41, tight()).empty());
  const auto s = [](double x) { return std::sin(40 * x); };  // 1.6 coarse steps per radian
  EXPECT_TRUE(jumps_of(s, 0, 1, 401, tight()).empty());
}

TEST(CriticalSynthetic, SeveralJumpsOneOnAScanValue) {
  // Jumps at 0.25 (a scan value: d there is the upper branch), 0.52 and 0.9001.
  const auto f = [](double x) {
    return std::sqrt(1 + x) + (x >= 0.25 ? 0.5 : 0) + (x > 0.52 ? -0.3 : 0) +
           (x > 0.9001 ? 2 : 0);
  };
  const auto j = jumps_of(f, 0, 1, 41, tight());
  ASSERT_EQ(j.size(), 3u);
  EXPECT_NEAR(j[0].value, 0.25, 1e-12);
  EXPECT_NEAR(j[0].size(), 0.5, 1e-9);
  EXPECT_NEAR(j[1].value, 0.52, 1e-12);
  EXPECT_NEAR(j[1].size(), -0.3, 1e-9);
  EXPECT_NEAR(j[2].value, 0.9001, 1e-12);
  EXPECT_NEAR(j[2].size(), 2.0, 1e-9);
}

TEST(CriticalSynthetic, NoiseBelowTheFloorIsIgnored) {
  // Relative noise 1e-7 (a solver at tol 1e-6): the floor 10·noise·max|d| keeps it out, the
  // jump of 0.01 is found to the noise's resolution.
  const auto f = [](double x) {
    const double noise = 1e-7 * std::sin(1e7 * x * x);
    return (1 + x + (x > 0.37 ? 0.01 : 0)) * (1 + noise);
  };
  si::CriticalOptions o;
  o.noise = 1e-6;
  o.xtol = 1e-9;
  const auto j = jumps_of(f, 0, 1, 101, o);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_NEAR(j[0].value, 0.37, 1e-9);
  EXPECT_NEAR(j[0].size(), 0.01, 1e-6);
}

// ---- keys and scan values -------------------------------------------------------------

TEST(CriticalKeys, WithValue) {
  const si::Scene base = si::default_scene();
  EXPECT_EQ(si::with_value(base, "impactor.mass", 3).impactor.mass, 3);
  const si::Scene s = si::with_value(base, "impactor.speed", 1.2);
  EXPECT_NEAR(s.impactor.speed(), 1.2, 1e-15);
  EXPECT_NEAR(s.impactor.angle_deg(), 45, 1e-12);
  EXPECT_EQ(si::with_value(base, "impactor.angle_deg", 0).impactor.tangential_speed, 0.0);
  const auto key_of = [&](const std::string& k, double v) {
    try {
      (void)si::with_value(base, k, v);
    } catch (const si::SceneError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(key_of("impactor.colour", 1), "--vary");
  EXPECT_EQ(key_of("output.snapshot_points", 3), "--vary");
  EXPECT_EQ(key_of("impactor.mass", 0), "impactor.mass");
  EXPECT_EQ(key_of("impactor.mass", NAN), "impactor.mass");
  EXPECT_EQ(key_of("impactor.angle_deg", 90), "impactor.angle_deg");
  EXPECT_EQ(key_of("impactor.normal_speed", 1), "impactor.normal_speed");  // polar scene
  EXPECT_EQ(key_of("impactor.speed", 2), "impactor.speed");  // |v2| = 1.41 > a
}

TEST(CriticalKeys, ScanValues) {
  const si::Scene base = si::default_scene();
  si::ScanStats st;
  const auto xs = si::scan_values(base, "impactor.mass", 0, 10, 11, &st);
  ASSERT_EQ(xs.size(), 11u);
  EXPECT_TRUE(st.open_from);  // mass = 0 is invalid: half a step inside
  EXPECT_FALSE(st.open_to);
  EXPECT_EQ(xs.front(), 0.5);
  EXPECT_EQ(xs.back(), 10);
  const auto key_of = [&](double a, double b) {
    try {
      (void)si::scan_values(base, "impactor.mass", a, b, 11);
    } catch (const si::SceneError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(key_of(5, 5), "--from");
  EXPECT_EQ(key_of(6, 5), "--from");
  EXPECT_EQ(key_of(NAN, 5), "--from");
  EXPECT_EQ(key_of(0, INFINITY), "--to");
  EXPECT_EQ(key_of(-1, 5), "impactor.mass");  // more than the end is invalid
}

// ---- seed 001's canonical bounded scene -----------------------------------------------

namespace {

// τ3(β) jumps at β_n from 2n + 2 to the value above (the brief of issue 5; analytic).
struct Expected {
  double beta, below, above;
};
const Expected canonical_jumps[] = {
    {1.728332188762, 4.0, 4.580240688},  {4.151163507115, 6.0, 6.706899090},
    {7.371372077095, 8.0, 8.768400298},  {11.405103011017, 10.0, 10.807067994},
    {16.252928284900, 12.0, 12.834153990}, {21.914181373309, 14.0, 14.854350680},
};

struct SolverCase {
  const char* solver;
  double tol;       // the solver's tolerance (also the noise level of the durations)
  double xtol;      // relative bracket width on the mass
  double beta_tol;  // required agreement of β_n = mass/2
  double duration_tol;
};

void PrintTo(const SolverCase& c, std::ostream* os) { *os << c.solver; }

class CanonicalJumps : public ::testing::TestWithParam<SolverCase> {};

}  // namespace

TEST_P(CanonicalJumps, AllSixInMassUpTo56) {
  const SolverCase& c = GetParam();
  const si::SolverEntry* entry = si::find_solver(c.solver);
  ASSERT_NE(entry, nullptr) << c.solver;
  const si::Scene base =
      si::parse_scene_file(std::string(STRINGIMPACT_SOURCE_DIR) + "/scenes/bounded_canonical.toml");
  ASSERT_TRUE(entry->supports(base)) << entry->supports(base).reason;

  si::SolverOptions sopt;
  sopt.tol = c.tol;
  sopt.first_contact_only = true;
  si::CriticalOptions copt;
  copt.noise = c.tol;
  copt.xtol = c.xtol;
  si::ScanStats st;
  const auto t0 = std::chrono::steady_clock::now();
  const auto jumps = si::find_jumps(
      base, "impactor.mass", 0, 56,
      [&](const si::Scene& s) {
        const si::Outcome o = entry->solve(s, sopt);
        EXPECT_TRUE(o.contact.ended);
        return o.contact.duration;
      },
      copt, &st);
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  std::printf("  %s: %zu jumps, %zu solves (%zu intervals refined, %zu smooth), %.3f s\n",
              c.solver, jumps.size(), st.evaluations, st.candidates, st.rejected, dt.count());
  EXPECT_TRUE(st.open_from);  // mass = 0 is not a scene: the scan is over (0, 56]
  ASSERT_EQ(jumps.size(), std::size(canonical_jumps));
  for (std::size_t n = 0; n < jumps.size(); ++n) {
    const si::Jump& j = jumps[n];
    const Expected& e = canonical_jumps[n];
    std::printf("  beta_%zu = %.13f  tau3 %.10f -> %.10f  (jump %.10f, bracket %.1e)\n", n + 1,
                j.value / 2, j.duration_below, j.duration_above, j.size(), j.bracket() / 2);
    EXPECT_NEAR(j.value / 2, e.beta, c.beta_tol) << "jump " << n + 1;
    EXPECT_NEAR(j.duration_below, e.below, c.duration_tol) << "jump " << n + 1;
    EXPECT_NEAR(j.duration_above, e.above, c.duration_tol) << "jump " << n + 1;
  }
}

// A solver joins with one line. moc: all six within 6e-9 of the exact values (1.4 s).
INSTANTIATE_TEST_SUITE_P(Solvers, CanonicalJumps,
                         ::testing::Values(SolverCase{"analytic", 1e-12, 1e-12, 1e-9, 1e-9},
                                           SolverCase{"moc", 1e-9, 1e-9, 1e-7, 1e-7}),
                         [](const auto& info) { return std::string(info.param.solver); });

TEST(Sweep, BranchesSplitAtTheJump) {
  const si::SolverEntry* entry = si::find_solver("analytic");
  ASSERT_NE(entry, nullptr);
  const si::Scene base =
      si::parse_scene_file(std::string(STRINGIMPACT_SOURCE_DIR) + "/scenes/bounded_canonical.toml");
  si::SweepOptions opt;
  opt.points = 41;
  opt.x_scale = 0.5;
  opt.critical.noise = 1e-12;
  opt.critical.xtol = 1e-10;
  const si::SweepResult r = si::run_sweep(
      base, "impactor.mass", 2, 6, [&](const si::Scene& s) { return entry->solve(s, {}); }, opt);
  ASSERT_EQ(r.jumps.size(), 1u);
  EXPECT_NEAR(r.jumps[0].value / 2, 1.728332188762, 1e-9);
  ASSERT_EQ(r.rows.size(), 43u);  // 41 points + both ends of the bracket
  int last = 0;
  for (const auto& row : r.rows) {
    EXPECT_EQ(row.segment, row.value < r.jumps[0].value ? 0 : 1);
    EXPECT_GE(row.segment, last);
    last = row.segment;
  }
  const std::string csv = si::sweep_csv(r, opt, "analytic");
  EXPECT_NE(csv.find("\n\n"), std::string::npos);  // the blank line between the branches
  EXPECT_NE(csv.find("impactor.mass,x,segment,duration,ended,velocity_ratio,restitution"),
            std::string::npos);
}

// Issue 24: one name per quantity (the energy restitution is `restitution` in both CSVs, as
// in the run record; the velocity ratio u0'/V0 is `velocity_ratio`), and a contact that had
// not ended has no t*: its duration cell is empty in both forms (a scan fails there, so the
// rows are made by hand).
TEST(Sweep, OneNamePerQuantityAndNoDurationWithoutAnEnd) {
  si::ContactSummary ended{true, 4.0, 0.3, 0.5, 2.0, -0.5, 0.34, 59.0, "force_zero"};
  si::ContactSummary open{false, 1.5, -0.2, 0.6, 0.9, -0.4, 0.4, 108.0, "t_max"};
  si::SweepResult r;
  r.key = "impactor.mass";
  r.stats.first = 1;
  r.stats.last = 2;
  r.rows.push_back({1.0, 0, 2.0, {}});
  r.rows.back().outcome.contact = ended;
  r.rows.push_back({2.0, 0, 2.0, {}});
  r.rows.back().outcome.contact = open;
  const std::string csv = si::sweep_csv(r, {}, "fake");
  EXPECT_NE(csv.find("\nimpactor.mass,x,segment,duration,ended,velocity_ratio,restitution,"
                     "normal_velocity,"),
            std::string::npos)
      << csv;
  EXPECT_EQ(csv.find("energy_ratio"), std::string::npos);
  EXPECT_NE(csv.find("\n1,1,0,4,1,0.14999999999999999,0.34000000000000002,0.29999999999999999,"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("\n2,2,0,,0,-0.10000000000000001,0.40000000000000002,"), std::string::npos)
      << csv;

  si::GridSweep g;
  g.grid = si::make_grid({si::parse_grid_axis("impactor.mass=1:2:2")});
  g.records.resize(2);
  g.records[0].contact = ended;
  g.records[1].contact = open;
  const std::string grid = si::grid_csv(g, "grid impactor.mass=1:2:2; solver fake");
  EXPECT_NE(grid.find("\nimpactor.mass,ended,end_reason,duration,normal_velocity,"
                      "tangential_velocity,slide,restitution,"),
            std::string::npos)
      << grid;
  EXPECT_NE(grid.find("\n1,1,force_zero,4,0.29999999999999999,"), std::string::npos) << grid;
  EXPECT_NE(grid.find("\n2,0,t_max,,-0.20000000000000001,"), std::string::npos) << grid;
}

// Issue 5: the first critical ratio β1 found by `critical` with the characteristic solver
// agrees with the exact method of steps to 1e-7 (measured: 8e-10).
TEST(CriticalBeta1, MocAgreesWithAnalytic) {
  const si::Scene base =
      si::parse_scene_file(std::string(STRINGIMPACT_SOURCE_DIR) + "/scenes/bounded_canonical.toml");
  auto first_jump = [&](const char* solver, double tol) {
    const si::SolverEntry* entry = si::find_solver(solver);
    EXPECT_NE(entry, nullptr);
    si::SolverOptions sopt;
    sopt.tol = tol;
    sopt.first_contact_only = true;
    si::CriticalOptions copt;
    copt.noise = tol;
    copt.xtol = 1e-10;
    copt.samples = 11;
    const auto jumps = si::find_jumps(
        base, "impactor.mass", 3, 4,
        [&](const si::Scene& s) { return entry->solve(s, sopt).contact.duration; }, copt);
    EXPECT_EQ(jumps.size(), 1u) << solver;
    return jumps.empty() ? si::Jump{} : jumps.front();
  };
  const si::Jump a = first_jump("analytic", 1e-12), m = first_jump("moc", 1e-9);
  std::printf("  beta_1: analytic %.13f, moc %.13f (difference %.1e); tau3 %.9f -> %.9f (moc)\n",
              a.value / 2, m.value / 2, std::abs(a.value - m.value) / 2, m.duration_below,
              m.duration_above);
  EXPECT_NEAR(m.value / 2, a.value / 2, 1e-7);
  EXPECT_NEAR(m.duration_below, a.duration_below, 1e-7);
  EXPECT_NEAR(m.duration_above, a.duration_above, 1e-7);
}
