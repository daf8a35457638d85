// The `analytic` solver's moving loads (validation/exact/analytic.hpp, reduction 5) through the
// driver, in units that are not canonical (so the time unit of a massless load, the force unit
// T and the scaling back are exercised): the massless force against the Duhamel field of
// moving_load.hpp at its own points; the unweighted guided mass against the central impact of
// the same string with its support scaled by γ² (the reduction's claim, checked on the whole
// record); the weighted mass at h = 0 against its closed form; a held weighted mass on a
// support oscillating about the steady state; and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/scene.hpp"
#include "core/solver.hpp"
#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_load.hpp"
#include "validation/exact/moving_mass_ends.hpp"

namespace {

namespace si = stringimpact;
using si::validation::AnalyticSolver;

si::Scene moving(double mass, double force, double v, double v1, double k, double t_max) {
  si::Scene s;
  s.string.density = 2;
  s.string.tension = 8;  // a = 2
  s.string.support_stiffness = k;
  s.impactor.mass = mass;
  s.impactor.force = force;
  s.impactor.normal_speed = v1;
  s.impactor.tangential_speed = v;
  s.impactor.form = si::VelocityForm::Components;
  s.impactor.path = si::PathKind::Prescribed;
  s.impactor.position = 1.5;
  s.run.t_max = t_max;
  si::validate(s);
  return s;
}

si::validation::MovingForce duhamel(const si::Scene& s) {
  return si::validation::moving_force_of(s);
}

TEST(AnalyticMoving, Massless_force_matches_the_Duhamel_field_below_the_wave_speed) {
  for (double v : {0.4, 1.0, 1.8}) {  // v/a = 0.2, 0.5, 0.9
    const si::Scene s = moving(0, 5, v, 0, 3, 7);
    si::SolverOptions o;
    o.record_trace = true;
    const si::Outcome out = AnalyticSolver{}.solve(s, o);
    const auto m = duhamel(s);
    EXPECT_FALSE(out.contact.ended);
    EXPECT_EQ(out.contact.end_reason, "t_max");
    EXPECT_NEAR(out.contact.deflection, si::validation::moving_force_deflection(m, 7),
                1e-12 * std::abs(out.contact.deflection));
    EXPECT_NEAR(*out.contact.steady_state_deflection,
                si::validation::moving_force_steady_deflection(m), 1e-14);
    // The largest deflection: no sample of the field under the load is deeper, and the
    // finest sample comes within 1e-6 of it.
    double deepest = 0;
    for (int i = 0; i <= 20000; ++i)
      deepest = std::min(deepest, si::validation::moving_force_deflection(m, 7.0 * i / 20000));
    EXPECT_LE(*out.contact.max_deflection, deepest + 1e-13);
    EXPECT_NEAR(*out.contact.max_deflection, deepest, 1e-6);
    EXPECT_DOUBLE_EQ(*out.contact.max_force, 5);
    EXPECT_DOUBLE_EQ(*out.contact.min_force, 5);
    ASSERT_FALSE(out.trace.empty());
    for (std::size_t i = 0; i < out.trace.t.size(); i += 37) {
      EXPECT_NEAR(out.trace.l[i], 1.5 + v * out.trace.t[i], 1e-12);
      EXPECT_NEAR(out.trace.u0[i], si::validation::moving_force_deflection(m, out.trace.t[i]),
                  1e-12 + 1e-11 * std::abs(out.trace.u0[i]));
    }
  }
}

TEST(AnalyticMoving, Supersonic_force_leaves_the_string_under_it_at_rest) {
  si::Scene s = moving(0, 5, 3.0, 0, 3, 4);  // v/a = 1.5
  s.output.snapshot_times = {4};
  s.output.snapshot_points = 41;
  si::SolverOptions o;
  o.record_trace = true;
  const si::Outcome out = AnalyticSolver{}.solve(s, o);
  EXPECT_EQ(out.contact.deflection, 0.0);
  ASSERT_EQ(out.snapshots.size(), 1u);
  const auto m = duhamel(s);
  double wake = 0;
  for (std::size_t i = 0; i < out.snapshots[0].x.size(); ++i) {
    const double x = out.snapshots[0].x[i];
    EXPECT_NEAR(out.snapshots[0].u[i], si::validation::moving_force_field(m, x, 4), 1e-14);
    wake = std::min(wake, out.snapshots[0].u[i]);
  }
  EXPECT_LT(wake, -0.1);  // the wedge behind the load is deflected
  EXPECT_FALSE(out.contact.steady_state_deflection.has_value());
}

TEST(AnalyticMoving, Supersonic_mass_set_down_rides_as_the_moving_force) {
  // Above the wave speed the attached mass is pinned to the string at rest ahead of it: its
  // field is the massless force's (and an initial normal speed is refused).
  si::Scene s = moving(3, 5, 3.0, 0, 3, 4);
  s.output.snapshot_times = {4};
  s.output.snapshot_points = 21;
  si::Scene f = s;
  f.impactor.mass = 0;
  si::SolverOptions o;
  o.record_trace = true;
  const si::Outcome a = AnalyticSolver{}.solve(s, o), b = AnalyticSolver{}.solve(f, o);
  EXPECT_EQ(a.contact.deflection, 0.0);
  EXPECT_EQ(a.contact.normal_velocity, 0.0);
  ASSERT_EQ(a.snapshots.size(), 1u);
  ASSERT_EQ(b.snapshots.size(), 1u);
  for (std::size_t i = 0; i < a.snapshots[0].u.size(); ++i)
    EXPECT_NEAR(a.snapshots[0].u[i], b.snapshots[0].u[i], 1e-15);
  EXPECT_NEAR(a.trace.point_energy.back(), 0.5 * 3 * 9, 1e-12);
}

TEST(AnalyticMoving, Unweighted_guided_mass_is_the_central_impact_at_beta_gamma) {
  for (double v : {0.4, 1.0, 1.8}) {
    const si::Scene s = moving(3, 0, v, 0.7, 2, 50);
    si::Scene c = s;
    const double g2 = 1 - (v / 2) * (v / 2);
    c.impactor.tangential_speed = 0;
    c.impactor.path = si::PathKind::Free;
    c.string.support_stiffness = 2 * g2;
    const si::Outcome a = AnalyticSolver{}.solve(s, {}), b = AnalyticSolver{}.solve(c, {});
    ASSERT_TRUE(a.contact.ended);
    EXPECT_NEAR(a.contact.duration, b.contact.duration, 1e-12 * b.contact.duration);
    EXPECT_NEAR(a.contact.normal_velocity, b.contact.normal_velocity, 1e-12);
    EXPECT_NEAR(a.contact.deflection, b.contact.deflection, 1e-11);
    EXPECT_NEAR(a.contact.slide, v * a.contact.duration, 1e-12);
    EXPECT_NEAR(a.contact.tangential_velocity, v, 0);
  }
}

TEST(AnalyticMoving, Weighted_mass_at_h0_follows_the_closed_form) {
  // h = 0: u0'' = -u0'/mu - P/m whatever v (below a): u0' = -P mu/m + (-v1 + P mu/m) e^{-t/mu}.
  const double m = 3, P = 0.8, v1 = 0.3, mu = m / (2 * 2 * 2);
  for (double v : {0.0, 1.0, 1.8}) {
    si::Scene s = moving(m, P, v, v1, 0, 5);
    s.contact.hold = true;
    si::SolverOptions o;
    o.record_trace = true;
    const si::Outcome out = AnalyticSolver{}.solve(s, o);
    const double c = P * mu / m;
    for (std::size_t i = 0; i < out.trace.t.size(); i += 11) {
      const double t = out.trace.t[i], e = std::exp(-t / mu);
      EXPECT_NEAR(out.trace.u0_dot[i], -c + (-v1 + c) * e, 1e-13);
      EXPECT_NEAR(out.trace.u0[i], -c * t + (-v1 + c) * mu * (1 - e), 1e-12);
      EXPECT_NEAR(out.trace.contact_force[i], P + m * (v1 - c) / mu * e, 1e-12);
    }
    EXPECT_FALSE(out.contact.ended);
    // F decays towards P from above: its least value is at t_max.
    EXPECT_NEAR(*out.contact.min_force, P + m * (v1 - c) / mu * std::exp(-5 / mu), 1e-12);
  }
}

TEST(AnalyticMoving, Held_weighted_mass_oscillates_about_the_steady_state) {
  // Set down at rest (v1 = 0) at v/a = 0.5 on a support: the trapped mode does not decay, so
  // the deflection oscillates about -P/(2 sqrt(kT) gamma); its mean over the second half of a
  // long run comes within 2% of that.
  si::Scene s = moving(3, 0.8, 1.0, 0, 2, 150);
  s.contact.hold = true;
  si::SolverOptions o;
  o.record_trace = true;
  const si::Outcome out = AnalyticSolver{}.solve(s, o);
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < out.trace.t.size(); ++i)
    if (out.trace.t[i] > 75) sum += out.trace.u0[i], ++n;
  const double steady = *out.contact.steady_state_deflection;
  EXPECT_NEAR(steady, -0.8 / (2 * std::sqrt(2.0 * 8) * std::sqrt(0.75)), 1e-15);
  EXPECT_NEAR(sum / n, steady, 0.02 * std::abs(steady));
  EXPECT_LT(*out.contact.min_force, 0.8);
  EXPECT_GT(*out.contact.max_force, 0.8);
}

TEST(AnalyticMoving, Held_linear_oscillator_at_h0_follows_the_spring_until_it_would_let_go) {
  // Without a weight the held spring's state equals the unilateral one's (4a, closed form)
  // up to the moment 4a lets go, whatever the guide's speed (h = 0).
  si::Scene free = moving(3, 0, 0, 0.7, 0, 50);
  free.impactor.path = si::PathKind::Free;
  free.contact.law = si::ContactLaw::Hertz;
  free.contact.stiffness = 4;
  free.contact.exponent = 1;
  const si::validation::CompliantContact c = si::validation::linear_spring_contact(free);
  ASSERT_TRUE(c.ended);
  for (double v : {0.0, 1.0, 1.8}) {
    si::Scene held = moving(3, 0, v, 0.7, 0, c.end);
    held.contact = free.contact;
    held.contact.hold = true;
    const si::Outcome out = AnalyticSolver{}.solve(held, {});
    EXPECT_EQ(out.cost.path, "moving-oscillator-h0-odeint");
    EXPECT_NEAR(out.contact.normal_velocity, c.at_end.v, 1e-11);
    EXPECT_NEAR(out.contact.deflection, c.at_end.u0, 1e-11);
    EXPECT_LE(std::abs(out.contact.normal_velocity - c.at_end.v) / 0.7,
              out.accuracy.error_estimate + 1e-12);
  }
}

TEST(AnalyticMoving, Weighted_oscillator_at_h0_sinks_at_the_strings_speed) {
  // With the weight P the spring settles at delta = P/K and head and string sink together at
  // w' = -P/(2 rho a) (rho a = 4 here).
  si::Scene s = moving(3, 0.8, 1.0, 0, 0, 120);
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = 4;
  s.contact.exponent = 1;
  s.contact.hold = true;
  si::SolverOptions o;
  o.record_trace = true;
  const si::Outcome out = AnalyticSolver{}.solve(s, o);
  EXPECT_NEAR(out.contact.normal_velocity, -0.8 / 8, 1e-9);
  EXPECT_NEAR(out.trace.compression.back(), 0.8 / 4, 1e-9);
  EXPECT_NEAR(out.trace.contact_force.back(), 0.8, 1e-8);
  EXPECT_FALSE(out.contact.steady_state_deflection.has_value());
}

TEST(AnalyticMoving, Massless_force_on_a_string_with_ends_stops_where_it_leaves_the_span) {
  // Ends at -1 and 4 (a = 2), the load from 1.5 at v = 1: it reaches the right end at t = 2.5,
  // before t_max = 7: end_reason "left_span", the deflection under it back to 0 there.
  si::Scene s = moving(0, 5, 1.0, 0, 3, 7);
  s.string.left_end = -1;
  s.string.right_end = 4;
  si::SolverOptions o;
  o.record_trace = true;
  const si::Outcome out = AnalyticSolver{}.solve(s, o);
  EXPECT_TRUE(out.contact.ended);
  EXPECT_EQ(out.contact.end_reason, "left_span");
  EXPECT_NEAR(out.contact.duration, 2.5, 1e-14);
  EXPECT_NEAR(out.contact.deflection, 0.0, 1e-12);
  const auto m = duhamel(s);
  const si::validation::Ends e{-1.0, 4.0};
  for (std::size_t i = 0; i < out.trace.t.size(); i += 23)
    EXPECT_NEAR(out.trace.u0[i], si::validation::moving_force_deflection_ends(m, e, out.trace.t[i]),
                1e-12);
  EXPECT_LT(*out.contact.max_deflection, -0.1);
}

TEST(AnalyticMoving, Refuses_what_it_does_not_reduce) {
  const AnalyticSolver a;
  si::Scene ends = moving(3, 0.8, 1.0, 0, 3, 7);  // a mass on a string with an end
  ends.string.right_end = 10;
  EXPECT_FALSE(a.supports(ends));
  ends.impactor.mass = 0;  // the massless force there: the image sources
  EXPECT_TRUE(a.supports(ends));
  si::Scene super = moving(3, 0.8, 3.0, 0.5, 2, 5);
  EXPECT_FALSE(a.supports(super));
  EXPECT_NE(a.supports(super).reason.find("above the wave speed"), std::string::npos);
  si::Scene head = moving(3, 0.8, 1.0, 0.5, 1, 5);  // on a support: no reduction
  head.contact.law = si::ContactLaw::Hertz;
  head.contact.stiffness = 10;
  head.contact.exponent = 1;
  head.contact.hold = true;
  EXPECT_FALSE(a.supports(head));
  head.string.support_stiffness = 0;
  EXPECT_TRUE(a.supports(head));
  head.contact.hold = false;  // a unilateral spring under a moving load: not reduced
  EXPECT_FALSE(a.supports(head));
}

TEST(MovingLoadScene, Validation_names_the_key) {
  const auto key_of = [](const std::vector<std::string>& sets) {
    try {
      si::parse_scene(si::default_scene_toml(), sets);
    } catch (const si::SceneError& e) {
      return e.key();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(key_of({"impactor.mass=0"}), "impactor.mass");
  EXPECT_EQ(key_of({"impactor.mass=0", "impactor.path=\"prescribed\""}), "impactor.force");
  EXPECT_EQ(key_of({"impactor.force=-1"}), "impactor.force");
  EXPECT_EQ(key_of({"contact.hold=1"}), "contact.hold");
  EXPECT_EQ(key_of({"contact.law=\"hertz\"", "contact.stiffness=10", "contact.hold=true"}),
            "contact.hold");
  // The wave speed itself is resonant; a guided load may run above it.
  EXPECT_EQ(key_of({"impactor.angle_deg=90"}), "impactor.angle_deg");
  EXPECT_EQ(key_of({"impactor.path=\"prescribed\"", "impactor.speed=1.5", "impactor.angle_deg=60",
                    "impactor.force=1"}),
            "accepted");
  const std::string comps = "[string]\ndensity = 1\ntension = 1\n[impactor]\nmass = 0\n"
                            "normal_speed = 0\ntangential_speed = 1\npath = \"prescribed\"\n"
                            "force = 1\n[run]\nt_max = 1\n";
  try {
    si::parse_scene(comps);
    ADD_FAILURE() << "v = a accepted";
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), "impactor.tangential_speed");
    EXPECT_NE(std::string(e.what()).find("resonant"), std::string::npos);
  }
}

}  // namespace

// 5d through the driver: a guided weighted mass on a string with ends and no support (rho = 2,
// T = 8: a = 2; m = 4: mu = 0.5), from 1.5 at v = 1 on ends -1/4 (it would reach the right end
// at t = 2.5), held and lifting off, against the history in the scene's units; refused from
// t_max = 2.5 on, naming the singular case. (No weight when it may lift off: with P = 3 it
// stays on.)
TEST(AnalyticMoving, Guided_mass_on_a_string_with_ends_is_the_method_of_steps) {
  for (bool hold : {true, false}) {
    const double P = hold ? 3 : 0;  // without the weight the reflections push it off
    si::Scene s = moving(4, P, 1.0, 0.7, 0, 2.3);
    s.string.left_end = -1;
    s.string.right_end = 4;
    s.contact.hold = hold;
    si::validate(s);
    ASSERT_TRUE(AnalyticSolver{}.supports(s)) << AnalyticSolver{}.supports(s).reason;
    const si::Outcome out = AnalyticSolver{}.solve(s, {});
    si::validation::MovingMassEndsParams q;
    q.rho = 2;
    q.tension = 8;
    q.mass = 4;
    q.force = P;
    q.v1 = 0.7;
    q.speed = 1.0;
    q.x0 = 1.5;
    q.left = -1.0;
    q.right = 4.0;
    q.hold = hold;
    const si::validation::MovingMassEnds h(q, 2.3);
    const si::validation::MovingMassEndsState e = h.at(h.t_stop());
    EXPECT_EQ(out.contact.ended, !hold);
    EXPECT_EQ(out.contact.ended, h.lifted_off());
    EXPECT_EQ(out.contact.end_reason, hold ? "t_max" : "force_zero");
    EXPECT_NEAR(out.contact.duration, h.t_stop(), 1e-12 * h.t_stop());
    EXPECT_NEAR(out.contact.deflection, e.u0, 1e-12);
    EXPECT_NEAR(out.contact.normal_velocity, e.v, 1e-12);
    EXPECT_NEAR(*out.contact.max_force, h.max_force(), 1e-12 * h.max_force());
    EXPECT_LE(out.accuracy.error_estimate, 1e-11);
    EXPECT_GT(h.breakpoints(), 2u);  // reflections from both ends met it
  }
  si::Scene s = moving(4, 3, 1.0, 0.7, 0, 2.5);
  s.string.left_end = -1;
  s.string.right_end = 4;
  si::validate(s);
  const si::Support sup = AnalyticSolver{}.supports(s);
  EXPECT_FALSE(sup);
  EXPECT_NE(sup.reason.find("singular"), std::string::npos) << sup.reason;
}
