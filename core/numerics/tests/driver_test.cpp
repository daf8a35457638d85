// core/numerics/tests/driver_test.cpp — the driver (core/numerics/driver.hpp) on a toy discretisation whose
// error expansion is known exactly: the end state is the exact one plus c₂/n² + c₃/n³. The
// driver must extrapolate it to the tolerance with an estimate that bounds the true error,
// estimate the raw --resolution error by halving, record through the observer only on the
// rerun, refuse over the work limit before any run, and say when the tolerance is out of
// reach.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/numerics/driver.hpp"
#include "core/numerics/roots.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace {

// The "exact" end state of the default scene for this toy: any fixed numbers will do.
si::PointState exact_end() {
  si::PointState e;
  e.t = 4.0;
  e.v = 0.3;
  e.w = 0.5;
  e.l = 2.0;
  e.u0 = -0.4;
  return e;
}

struct Toy {
  static constexpr std::string_view name = "toy";
  double c2 = 0.7, c3 = -0.4;
  int start = 8;
  mutable int runs = 0, observed_runs = 0;
  static si::SolverTraits traits() {
    si::SolverTraits t;
    t.name = "toy";
    t.summary = "a run whose error is c2/n^2 + c3/n^3";
    t.order = 2;
    t.error_exponents = {2, 3, 4};
    t.resolution_unit = "steps per mu";
    return t;
  }
  si::Support supports(const si::Scene&) const { return si::Support::yes(); }
  int start_resolution(const si::Scene&) const { return start; }
  si::WorkModel work_model(const si::Scene&) const {
    si::WorkModel m;
    m.solver = "toy";
    m.unit = "steps";
    m.limit = 1e6;
    m.work = [](double n, double t_run) { return n * t_run; };
    return m;
  }
  si::RunResult run(const si::Scene&, int n, si::RunObserver& obs) const {
    ++runs;
    si::RunResult r;
    const double e = c2 / (double(n) * n) + c3 / (double(n) * n * n);
    r.end = exact_end();
    r.end.t += e;
    r.end.v += e;
    r.end.w -= e;
    r.ended = true;
    r.work = 4L * n;
    r.steps = 4.0 * n;
    if (obs.active()) {
      ++observed_runs;
      for (int k = 0; k <= 4 * n; ++k) {
        si::PointState s = r.end;
        s.t = r.end.t * k / (4.0 * n);
        obs.point(s.t, s, 1.0, 0.0);
      }
    }
    return r;
  }
};

si::SolverOptions tol(double t) {
  si::SolverOptions o;
  o.tol = t;
  return o;
}

}  // namespace

static_assert(si::Discretisation<Toy>);
static_assert(si::Solver<si::Driven<Toy>>);

TEST(Driver, ExtrapolatesToTheToleranceAndTheEstimateBoundsTheError) {
  const si::Scene sc = si::default_scene();
  for (double t : {1e-4, 1e-7, 1e-10}) {
    const Toy toy;
    const si::Outcome o = si::drive(toy, sc, tol(t));
    const double err = std::abs(o.contact.duration - exact_end().t) / exact_end().t;
    EXPECT_LE(o.accuracy.error_estimate, t) << t;
    EXPECT_LE(err, o.accuracy.error_estimate) << t;  // the one honesty rule
    EXPECT_GE(o.cost.levels, 2);
    EXPECT_EQ(toy.observed_runs, 0) << "no trace asked: nothing observed";
  }
}

TEST(Driver, ResolutionIsEstimatedByHalving) {
  const si::Scene sc = si::default_scene();
  const Toy toy{0.7, 0.0};  // pure second order: halving is exact
  si::SolverOptions o;
  o.resolution = 64;
  const si::Outcome out = si::drive(toy, sc, o);
  // The estimate is relative, the largest over the summary (u0' in units of V0 = 1 here):
  // c2/n² exactly, recovered from n and n/2, times the safety factor of the step-halving
  // estimate (core/numerics/levels.hpp).
  const double err = std::abs(out.contact.normal_velocity - exact_end().v);
  EXPECT_NEAR(out.accuracy.error_estimate, si::step_halving_safety * err, 1e-3 * err);
  EXPECT_EQ(out.cost.resolution, 64);
  EXPECT_EQ(toy.runs, 2);
}

TEST(Driver, TraceComesFromOneRerunAtTheChosenResolution) {
  const si::Scene sc = si::default_scene();
  const Toy toy;
  si::SolverOptions o = tol(1e-8);
  o.record_trace = true;
  const si::Outcome out = si::drive(toy, sc, o);
  EXPECT_EQ(toy.observed_runs, 1);
  ASSERT_FALSE(out.trace.empty());
  // Cut at the run's own end and closed with it.
  EXPECT_EQ(out.trace.contact_force.back(), 0.0);
  EXPECT_LE(out.trace.t.back(), exact_end().t + 1.0);
  EXPECT_NEAR(out.trace.point_energy.back(), 0.5 * 2 * (0.3 * 0.3 + 0.5 * 0.5), 1e-3);
}

TEST(Driver, RefusesOverTheWorkLimitBeforeAnyRun) {
  si::Scene sc = si::default_scene();
  const Toy toy;
  si::SolverOptions o;
  o.resolution = 10000000;  // n · t_run > 1e6
  try {
    (void)si::drive(toy, sc, o);
    FAIL() << "not refused";
  } catch (const si::SolverError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("refused before starting"), std::string::npos) << m;
    EXPECT_NE(m.find("the largest --resolution that fits is"), std::string::npos) << m;
  }
  EXPECT_EQ(toy.runs, 0);
}

TEST(Driver, AnUnreachableToleranceIsReportedNotHidden) {
  const si::Scene sc = si::default_scene();
  Toy toy;
  toy.c3 = 0;
  toy.c2 = 0.7;
  // Noise at 1e-9 alternating from level to level, which no extrapolation removes: the
  // estimate stalls above 1e-12 and still bounds the error. (A bias equal on every level
  // would be invisible to any extrapolation: that is what the conformance suite's exact
  // references are for.)
  struct Noisy : Toy {
    si::RunResult run(const si::Scene& s, int n, si::RunObserver& obs) const {
      si::RunResult r = Toy::run(s, n, obs);
      r.end.t += (__builtin_ctz(static_cast<unsigned>(n / 8)) % 2 ? 1 : -1) * 4e-9;  // ± by level
      return r;
    }
  };
  static_assert(si::Discretisation<Noisy>);
  const si::Outcome o = si::drive(Noisy{}, sc, tol(1e-12));
  EXPECT_GT(o.accuracy.error_estimate, 1e-12);
  const double err = std::abs(o.contact.duration - exact_end().t) / exact_end().t;
  EXPECT_LE(err, o.accuracy.error_estimate);
}

// extrapolate_levels (core/numerics/levels.hpp) directly, on end states exact + 0.7/n² − 0.4/n³ +
// 30/n⁸ (the last beyond the fits' exponents 2 … 6), plus a perturbation of one level.
namespace levels {

si::LevelRun toy_level(int n, double bump = 0) {
  si::LevelRun r;
  r.ended = true;
  r.end = exact_end();
  const double h = 1.0 / n, e = 0.7 * h * h - 0.4 * h * h * h + 30 * std::pow(h, 8);
  r.end.t += e + bump;
  r.end.v += 0.5 * e;
  r.end.w -= 0.3 * e;
  r.work = static_cast<long long>(n) * n;
  r.steps = 4.0 * n;
  return r;
}

si::LevelSettings toy_settings(double tol) {
  si::LevelSettings set;
  set.exponents = {2, 3, 4, 5, 6};
  set.n_start = 8;
  set.tol = tol;
  set.mu = 1;
  set.V0 = 1;
  set.rounding_per_step = 1e-16;
  return set;
}

double t_error(const si::LevelSummary& s) {
  return std::abs(s.best.t - exact_end().t) / exact_end().t;
}

}  // namespace levels

TEST(Levels, TheFineSequenceIsBulirschAndReachesTheToleranceOnACoarserFinestLevel) {
  std::vector<int> fine_ns, doubling_ns;
  si::LevelSettings set = levels::toy_settings(1e-9);
  set.fine_sequence = true;
  const si::LevelSummary f = si::extrapolate_levels(set, [&](int n) {
    fine_ns.push_back(n);
    return levels::toy_level(n);
  });
  set.fine_sequence = false;
  const si::LevelSummary d = si::extrapolate_levels(set, [&](int n) {
    doubling_ns.push_back(n);
    return levels::toy_level(n);
  });
  const std::vector<int> bulirsch{8, 12, 16, 24, 32, 48, 64, 96, 128};
  ASSERT_LE(fine_ns.size(), bulirsch.size());
  for (std::size_t k = 0; k < fine_ns.size(); ++k) EXPECT_EQ(fine_ns[k], bulirsch[k]) << k;
  for (const auto* s : {&f, &d}) {
    EXPECT_LE(s->error, 1e-9);
    EXPECT_LE(levels::t_error(*s), s->error);
  }
  std::printf("fine: finest %d, work %lld, estimate %.2e; doubling: finest %d, work %lld, "
              "estimate %.2e\n", fine_ns.back(), f.work, f.error, doubling_ns.back(), d.work,
              d.error);
  EXPECT_LT(f.work, d.work);  // the point of the sequence
}

TEST(Levels, AnIrregularLevelRaisesTheEstimateAndACleanTableIsLeftAlone) {
  // Level 64 off the expansion by 5e-6 (the 32, 64, 128 differences' ratio 5% off the
  // h² one's): with the factor, the estimate bounds the error.
  const auto bumped = [](int n) { return levels::toy_level(n, n == 64 ? 5e-6 : 0.0); };
  si::LevelSettings set = levels::toy_settings(1e-14);
  set.max_levels = 6;  // 8 … 256
  si::Extrapolation<5> table(set.exponents);
  for (int n = 8; n <= 256; n *= 2) table.add(1.0 / n, si::summary_vector(bumped(n).end));
  EXPECT_TRUE(si::window_is_irregular(table, set, exact_end(), 0));
  si::Extrapolation<5> clean_table(set.exponents);
  for (int n = 8; n <= 256; n *= 2)
    clean_table.add(1.0 / n, si::summary_vector(levels::toy_level(n).end));
  EXPECT_FALSE(si::window_is_irregular(clean_table, set, exact_end(), 0));

  const si::LevelSummary plain = si::extrapolate_levels(set, bumped);
  std::printf("bumped, no factor: error %.2e, estimate %.2e at %d\n", levels::t_error(plain),
              plain.error, plain.n);
  set.irregular_factor = 3;
  const si::LevelSummary raised = si::extrapolate_levels(set, bumped);
  std::printf("bumped: error %.2e, estimate %.2e at %d\n", levels::t_error(raised),
              raised.error, raised.n);
  EXPECT_LE(levels::t_error(raised), raised.error);
  const auto clean = [](int n) { return levels::toy_level(n); };
  const si::LevelSummary with = si::extrapolate_levels(set, clean);
  set.irregular_factor = 1;
  const si::LevelSummary without = si::extrapolate_levels(set, clean);
  EXPECT_DOUBLE_EQ(with.error, without.error);
}

// Levels 8 and 16 that agree by chance (level 16's end state moved onto level 8's, plus
// `d`): the levels after it are worse than that best but improve on each other, as moc's
// did on a bounded skew scene (x0 = 0.735, m = 4.89, phi0 = 34.5 deg on ends -1, 1: 4.5e-3
// at 148 steps per mu, then 2.3e-2, 9.8e-3, 1.6e-2, 3.5e-3, ...). `floor16` is the level's
// measured floor at 16, falling like (16/n)^p from there (p = 0: a floor that is rounding's).
namespace levels {
si::LevelRun chance_level(int n, double d, double floor16, double p) {
  si::LevelRun r = toy_level(n);
  const double h8 = 1.0 / 8, h16 = 1.0 / 16,
               e8 = 0.7 * h8 * h8 - 0.4 * h8 * h8 * h8 + 30 * std::pow(h8, 8),
               e16 = 0.7 * h16 * h16 - 0.4 * h16 * h16 * h16 + 30 * std::pow(h16, 8);
  if (n == 16) {
    const double x = e8 - e16 + d;
    r.end.t += x;
    r.end.v += 0.5 * x;
    r.end.w -= 0.3 * x;
  }
  r.floor = n >= 16 ? floor16 * std::pow(16.0 / n, p) : 0;
  return r;
}
}  // namespace levels

TEST(Levels, ACoarseChanceAgreementDoesNotStopTheLevelsWhileTheyImprove) {
  const si::LevelSettings set = levels::toy_settings(1e-9);
  std::vector<int> ns;
  const si::LevelSummary s = si::extrapolate_levels(set, [&](int n) {
    ns.push_back(n);
    return levels::chance_level(n, 1e-5, 0, 0);
  });
  // The estimates after 16 go 4.9e-3, 1.7e-3, 2.4e-4, ...: the rule that counted every level
  // worse than the best as a stall stopped at 64 with the answer of 16 (error 3.4e-3).
  std::printf("levels up to %d, best %d, estimate %.2e, error %.2e\n", ns.back(), s.n, s.error,
              levels::t_error(s));
  EXPECT_GE(ns.back(), 1024);
  EXPECT_LE(s.error, set.tol);
  EXPECT_LE(levels::t_error(s), s.error);
  EXPECT_TRUE(s.stopped_by.empty()) << s.stopped_by;
}

TEST(Levels, OnlyAFloorThatIsRoundingStopsTheLevelsPastIt) {
  const si::LevelSettings set = levels::toy_settings(1e-9);
  // A measured floor of 3e-4 at 16 that falls 8x a level is the samples' smooth part: the
  // jump at 32 (estimate 7.2e-3, 24x the best) is not "past the floor".
  const si::LevelSummary smooth = si::extrapolate_levels(
      set, [](int n) { return levels::chance_level(n, 1e-5, 3e-4, 3); });
  std::printf("falling floor: best %d, estimate %.2e, error %.2e\n", smooth.n, smooth.error,
              levels::t_error(smooth));
  EXPECT_LE(smooth.error, set.tol);
  EXPECT_LE(levels::t_error(smooth), smooth.error);
  // The same floor held at every level is rounding's: stop at the best, and say why.
  const si::LevelSummary flat = si::extrapolate_levels(
      set, [](int n) { return levels::chance_level(n, 1e-5, 3e-4, 0); });
  std::printf("flat floor: best %d, estimate %.2e, error %.2e, stopped by: %s\n", flat.n,
              flat.error, levels::t_error(flat), flat.stopped_by.c_str());
  EXPECT_EQ(flat.n, 16);
  EXPECT_LE(levels::t_error(flat), flat.error);
  EXPECT_NE(flat.stopped_by.find("rounding floor"), std::string::npos) << flat.stopped_by;
}

// core/numerics/roots.hpp's root_towards on the shape of the grazing point steps: g(w) = c − w −
// k w/(1 − w²) on (−1, 1), a pole of each sign at ±1 and one root inside. The root against
// Newton's on the same function; a start at either side; no sign change before the edge;
// no value (NaN) on the way.
TEST(Roots, RootTowardsAnEdgeBracketsAndFindsTheRoot) {
  const double c = 0.5, k = 1e-6;
  const auto g = [&](double w) { return c - w - k * w / (1 - w * w); };
  double ref = 0.5;  // Newton from the inside
  for (int i = 0; i < 50; ++i) {
    const double d = -1 - k * (1 + ref * ref) / ((1 - ref * ref) * (1 - ref * ref));
    ref -= g(ref) / d;
  }
  ASSERT_LT(std::abs(g(ref)), 1e-15);
  const double edge = 1 - 1e-15;
  for (double start : {-0.999, 0.0, 0.9, 0.999999}) {
    const double f0 = g(start);
    const auto r = si::root_towards(g, start, f0, f0 > 0 ? edge : -edge, 1e-6);
    ASSERT_TRUE(r.has_value()) << "start " << start;
    EXPECT_NEAR(*r, ref, 4e-16) << "start " << start;
  }
  // No sign change between the start and the edge (the root lies the other way).
  EXPECT_FALSE(si::root_towards(g, 0.0, g(0.0), -edge, 1e-6).has_value());
  // f has no value on the way: the search ends.
  const auto holed = [&](double w) {
    return w > 0.3 ? std::numeric_limits<double>::quiet_NaN() : g(w);
  };
  EXPECT_FALSE(si::root_towards(holed, 0.0, g(0.0), edge, 1e-3).has_value());
}
