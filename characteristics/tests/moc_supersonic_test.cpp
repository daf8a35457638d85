// Tests of moc's massless moving force above the wave speed (moc.hpp, MOVING LOADS, "Above
// the wave speed"; supersonic.cpp): the Mach wedge behind the load against the Duhamel field
// of validation/exact/moving_load.hpp at v/a = 1.5 and 3 (and −1.5): exact to rounding at
// h = 0, order 2 by halving at h = 1, the driver's record (u = 0 under the load), the energy
// balance with the load's work P² |v| t/(2ρ(v² − a²)), the refusals that stay.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "characteristics/moc.hpp"
#include "validation/exact/moving_load.hpp"

namespace si = stringimpact;
using si::characteristics::moc_run;
using si::characteristics::MocSolver;

namespace {

// The canonical scene: ρ = T = 1 (a = 1), support k, a massless force P on the path
// x = x0 + v t.
si::Scene supersonic(double k, double v, double t_max, double P = 1, double x0 = 0) {
  si::Scene s;
  s.string.density = 1;
  s.string.tension = 1;
  s.string.support_stiffness = k;
  s.impactor.mass = 0;
  s.impactor.form = si::VelocityForm::Components;
  s.impactor.path = si::PathKind::Prescribed;
  s.impactor.normal_speed = 0;
  s.impactor.tangential_speed = v;
  s.impactor.force = P;
  s.impactor.position = x0;
  s.run.t_max = t_max;
  return s;
}

si::validation::MovingForce exact_of(const si::Scene& s) {
  return si::validation::moving_force_of(s);
}

// The largest |u − exact| over the snapshots of one run at step dt, and the field's scale.
struct FieldError {
  double err = 0, scale = 0;
};
FieldError field_error(si::Scene s, double dt) {
  const si::characteristics::MocRun r = moc_run(s, dt, false, true);
  const auto mf = exact_of(s);
  FieldError fe;
  EXPECT_EQ(r.snapshots.size(), s.output.snapshot_times.size());
  for (const si::Snapshot& sn : r.snapshots) {
    for (std::size_t q = 0; q < sn.x.size(); ++q) {
      const double ex = si::validation::moving_force_field(mf, sn.x[q], sn.t);
      fe.err = std::max(fe.err, std::abs(sn.u[q] - ex));
      fe.scale = std::max(fe.scale, std::abs(ex));
    }
  }
  return fe;
}

}  // namespace

TEST(MocSupersonic, IsSupportedAndTheWaveSpeedItselfIsNot) {
  EXPECT_TRUE(MocSolver{}.supports(supersonic(1, 1.5, 5)).ok);
  EXPECT_TRUE(MocSolver{}.supports(supersonic(0, -3, 5)).ok);
  // A rigid mass set down at rest rides as the force P (the supersonic mass); one arriving with
  // a normal speed, or on a compliant head (the supersonic oscillator), stays refused.
  si::Scene heavy = supersonic(1, 1.5, 5);
  heavy.impactor.mass = 1;
  EXPECT_TRUE(MocSolver{}.supports(heavy).ok);
  heavy.impactor.normal_speed = 0.5;
  EXPECT_FALSE(MocSolver{}.supports(heavy).ok);
  si::Scene spring = supersonic(1, 1.5, 5);
  spring.impactor.mass = 1;
  spring.contact.hold = true;
  spring.contact.law = si::ContactLaw::Hertz;
  spring.contact.stiffness = 10;
  spring.contact.exponent = 1;
  EXPECT_FALSE(MocSolver{}.supports(spring).ok);
  // With a fixed end it stays refused.
  si::Scene ended = supersonic(1, 1.5, 5);
  ended.string.right_end = 10.0;
  EXPECT_FALSE(MocSolver{}.supports(ended).ok);
  // v = a exactly: not a supersonic load (the validation refuses it as resonant).
  EXPECT_FALSE(MocSolver{}.supports(supersonic(1, 1, 5)).ok);
}

// h = 0: the field is piecewise linear in α, β on the grid's pieces, so the cells, the
// triangle on the path and the interpolation are exact: the wedge to rounding.
TEST(MocSupersonic, TheWakeIsExactAtH0) {
  for (double v : {1.5, 3.0, -1.5}) {
    si::Scene s = supersonic(0, v, 4, 1.3, 0.25);
    s.output.snapshot_times = {0.7, 2.0, 4.0};
    s.output.snapshot_points = 101;
    const FieldError fe = field_error(s, 0.1);
    std::printf("h = 0, v = %g: max |u - exact| = %.3g (scale %.3g)\n", v, fe.err, fe.scale);
    EXPECT_GT(fe.scale, 0.5);
    EXPECT_LT(fe.err, 1e-12 * fe.scale);
    const auto r = moc_run(s, 0.1);
    EXPECT_LT(r.energy_drift, 1e-12);
  }
}

// h = 1: second order, measured by halving the step (the ratio of the errors ≈ 4).
TEST(MocSupersonic, TheWakeConvergesAtSecondOrder) {
  for (double v : {1.5, 3.0}) {
    si::Scene s = supersonic(1, v, 6);
    s.output.snapshot_times = {1.0, 3.0, 6.0};
    s.output.snapshot_points = 61;
    std::vector<double> errs;
    for (double dt : {0.1, 0.05, 0.025, 0.0125}) errs.push_back(field_error(s, dt).err);
    for (std::size_t k = 1; k < errs.size(); ++k) {
      const double order = std::log2(errs[k - 1] / errs[k]);
      std::printf("h = 1, v = %g: dt = %g: error %.3e, order %.4f\n", v, 0.1 / (1 << k),
                  errs[k], order);
      EXPECT_NEAR(order, 2.0, 0.1);
    }
    // The energy balance, second order too.
    const double d1 = moc_run(s, 0.05).energy_drift, d2 = moc_run(s, 0.025).energy_drift;
    std::printf("h = 1, v = %g: energy drift %.3e, %.3e\n", v, d1, d2);
    EXPECT_LT(d2, 1e-3);
    EXPECT_NEAR(std::log2(d1 / d2), 2.0, 0.2);
  }
}

// The driver's record: u = 0 under the load at t_max, l = x0 + v t_max, the force P; the
// snapshots (the best level's run) within the estimate the halving gives.
TEST(MocSupersonic, TheRecordAndTheSnapshotsWithinTheirEstimate) {
  struct Case {
    double v, t_max;
  };
  for (const Case& cs : {Case{1.5, 10}, Case{3.0, 10}, Case{-3.0, 10}, Case{1.05, 20},
                         Case{2.0, 40}}) {
    const double v = cs.v, tm = cs.t_max;
    si::Scene s = supersonic(1, v, tm, 1.0, 0.5);
    s.output.snapshot_times = {0.2 * tm, 0.5 * tm, tm};
    s.output.snapshot_points = 81;
    si::SolverOptions o;
    o.tol = 1e-6;
    o.record_trace = true;  // the trace and the scene's snapshots
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome out = MocSolver{}.solve(s, o);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const si::ContactSummary& c = out.contact;
    EXPECT_FALSE(c.ended);
    EXPECT_EQ(c.deflection, 0.0);
    EXPECT_EQ(c.normal_velocity, 0.0);
    EXPECT_NEAR(c.slide, v * tm, 1e-12 * std::abs(v) * tm);
    EXPECT_NEAR(c.tangential_velocity, v, 1e-12 * std::abs(v));
    ASSERT_TRUE(c.max_force && c.min_force && c.max_deflection);
    EXPECT_EQ(*c.max_force, 1.0);
    EXPECT_EQ(*c.min_force, 1.0);
    EXPECT_EQ(*c.max_deflection, 0.0);
    EXPECT_FALSE(c.steady_state_deflection.has_value());
    // The wake: the snapshots against Duhamel, within the estimate the note states.
    const std::string& m = out.accuracy.method;
    const std::size_t at = m.find("estimate ", m.find("supersonic load"));
    ASSERT_NE(at, std::string::npos) << m;
    const double est = std::stod(m.substr(at + 9));
    const auto mf = exact_of(s);
    double err = 0, scale = 0;
    ASSERT_EQ(out.snapshots.size(), 3u);
    for (const si::Snapshot& sn : out.snapshots)
      for (std::size_t q = 0; q < sn.x.size(); ++q) {
        const double ex = si::validation::moving_force_field(mf, sn.x[q], sn.t);
        err = std::max(err, std::abs(sn.u[q] - ex));
        scale = std::max(scale, std::abs(ex));
      }
    std::printf("v = %g, t_max = %g: %.3f s, wake error %.3g (estimate %.3g) of max |u| %.3g; energy drift "
                "%.3g; %s\n",
                v, tm, secs, err / scale, est, scale, out.diagnostics.energy_drift, m.c_str());
    EXPECT_LE(err / scale, est);
    EXPECT_LE(est, 1e-6);
    EXPECT_LE(out.diagnostics.energy_drift, 1e-6);
  }
}

// The supersonic rigid mass set down at rest (m = 2, weight P = 1, held or free to lift off):
// continuity pins it to the string at rest ahead, u0 ≡ 0 and F = P, so its record and its wake
// are the massless force P's, and the wake agrees with the Duhamel field within its estimate.
TEST(MocSupersonic, ASetDownMassRidesAsTheForce) {
  for (bool hold : {true, false}) {
    si::Scene force = supersonic(1, 1.5, 8, 1.0, 0.5);
    force.output.snapshot_times = {2.0, 8.0};
    force.output.snapshot_points = 81;
    si::Scene mass = force;
    mass.impactor.mass = 2;
    mass.contact.hold = hold;
    si::SolverOptions o;
    o.tol = 1e-6;
    o.record_trace = true;
    const si::Outcome f = MocSolver{}.solve(force, o), m = MocSolver{}.solve(mass, o);
    EXPECT_FALSE(m.contact.ended);
    EXPECT_EQ(m.contact.deflection, 0.0);
    EXPECT_EQ(m.contact.normal_velocity, 0.0);
    ASSERT_TRUE(m.contact.max_force && m.contact.min_force);
    EXPECT_EQ(*m.contact.max_force, 1.0);
    EXPECT_EQ(*m.contact.min_force, 1.0);
    ASSERT_EQ(m.snapshots.size(), 2u);
    const auto mf = exact_of(mass);
    double err = 0, scale = 0;
    for (std::size_t k = 0; k < m.snapshots.size(); ++k)
      for (std::size_t q = 0; q < m.snapshots[k].x.size(); ++q) {
        const double ex = si::validation::moving_force_field(mf, m.snapshots[k].x[q], m.snapshots[k].t);
        err = std::max(err, std::abs(m.snapshots[k].u[q] - ex));
        scale = std::max(scale, std::abs(ex));
        // μ = m/(2ρa) = 1 against the force's own time unit: the steps may differ, the wake
        // agrees within the two estimates.
        EXPECT_NEAR(m.snapshots[k].u[q], f.snapshots[k].u[q], 2e-6 * scale + 1e-15);
      }
    const std::string& meth = m.accuracy.method;
    const std::size_t at = meth.find("estimate ", meth.find("supersonic load"));
    ASSERT_NE(at, std::string::npos) << meth;
    const double est = std::stod(meth.substr(at + 9));
    std::printf("hold = %d: wake error %.3g (estimate %.3g) of max |u| %.3g\n", hold, err / scale,
                est, scale);
    EXPECT_LE(err / scale, est);
    EXPECT_LE(m.diagnostics.energy_drift, 1e-6);
  }
}
