// fd's moving loads (fd/fd.hpp, MOVING LOADS): the guided massless force and the guided mass
// against the exact references (validation/exact: Duhamel's integral and its image sources,
// the central impact at beta gamma, the h = 0 closed form), the measured order, the estimate's
// honesty at --tol, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/scene.hpp"
#include "fd/fd.hpp"
#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_mass_ends.hpp"

namespace {

namespace si = stringimpact;
using si::fd::FdSolver;

// The canonical string (rho = T = 1), the load guided from x0 at v.
si::Scene guided(double mass, double P, double v, double v1, double k, double t_max, bool hold) {
  si::Scene s;
  s.string.support_stiffness = k;
  s.impactor.mass = mass;
  s.impactor.force = P;
  s.impactor.normal_speed = v1;
  s.impactor.tangential_speed = v;
  s.impactor.form = si::VelocityForm::Components;
  s.impactor.path = si::PathKind::Prescribed;
  s.contact.hold = hold;
  s.run.t_max = t_max;
  si::validate(s);
  return s;
}

si::Outcome at(const si::Scene& s, int n) {
  si::SolverOptions o;
  o.resolution = n;
  return FdSolver{}.solve(s, o);
}
[[maybe_unused]] si::Outcome tol(const si::Scene& s, double t) {
  si::SolverOptions o;
  o.tol = t;
  return FdSolver{}.solve(s, o);
}

}  // namespace

// The weighted held mass at h = 0 (m = 2, mu = 1, P = 1, v1 = 0.5, v = 0.5): u0' = -c + (-v1 +
// c) e^{-t}, c = P mu/m. First order, evenly (the mass filters the grid's ringing).
TEST(FdMoving, GuidedHeldMassIsFirstOrder) {
  const double P = 1, v1 = 0.5, t = 5, c = P / 2;
  const si::Scene s = guided(2, P, 0.5, v1, 0, t, true);
  const double rv = -c + (-v1 + c) * std::exp(-t), ru = -c * t + (-v1 + c) * (1 - std::exp(-t));
  std::vector<double> eu, ev;
  for (int n : {32, 64, 128, 256}) {
    const si::Outcome o = at(s, n);
    EXPECT_FALSE(o.contact.ended);
    EXPECT_EQ(o.contact.end_reason, "t_max");
    eu.push_back(std::abs(o.contact.deflection - ru));
    ev.push_back(std::abs(o.contact.normal_velocity - rv));
  }
  for (std::size_t i = 1; i < eu.size(); ++i) {
    EXPECT_NEAR(std::log2(eu[i - 1] / eu[i]), 1.0, 0.15) << i;
    EXPECT_NEAR(std::log2(ev[i - 1] / ev[i]), 1.0, 0.25) << i;
  }
  EXPECT_FALSE(at(s, 32).diagnostics.balance_checked);
}

// The unweighted guided mass lifting off is the central impact at beta gamma (analytic's
// reduction 5b; up to v/a = 0.85, fd's limit for a contact that may lift off), and the weighted held mass on ends -1/1 from -0.6 at h = 0 is the method of
// steps with the images (5d): at --tol 1e-3 each error is within the estimate.
TEST(FdMoving, GuidedMassWithinItsEstimateAgainstTheExactReductions) {
  for (double v : {0.2, 0.5, 0.85}) {
    const double beta = 1, bg = beta * std::sqrt(1 - v * v), V0 = std::hypot(1, v);
    const si::validation::CentralEnd ce = si::validation::central_impact_end(bg);
    const si::Scene s = guided(2, 0, v, 1, beta * beta, std::ceil(2 * ce.tau_star + 2), false);
    const si::Outcome o = tol(s, 1e-3);
    ASSERT_TRUE(o.contact.ended) << v;
    const double err = std::max(std::abs(o.contact.duration - ce.tau_star) / ce.tau_star,
                                std::abs(o.contact.normal_velocity - ce.w_dot) / V0);
    EXPECT_LE(err, o.accuracy.error_estimate) << "lift-off v " << v;
    EXPECT_LE(o.accuracy.error_estimate, 1e-3) << v;
  }
  for (double v : {0.2, 0.5}) {
    const double tm = 0.9 * 1.6 / v, V0 = std::hypot(0.5, v);
    si::Scene s = guided(2, 1, v, 0.5, 0, tm, true);
    s.string.left_end = -1.0;
    s.string.right_end = 1.0;
    s.impactor.position = -0.6;
    si::validate(s);
    si::validation::MovingMassEndsParams q;
    q.mass = 2;
    q.force = 1;
    q.v1 = 0.5;
    q.speed = v;
    q.x0 = -0.6;
    q.left = -1.0;
    q.right = 1.0;
    const si::validation::MovingMassEndsState e = si::validation::MovingMassEnds(q, tm).at(tm);
    const si::Outcome o = tol(s, 1e-3);
    const double err = std::max(std::abs(o.contact.deflection - e.u0) / V0,
                                std::abs(o.contact.normal_velocity - e.v) / V0);
    EXPECT_LE(err, o.accuracy.error_estimate) << "ends v " << v;
    EXPECT_GT(err, 0.0);
  }
}

TEST(FdMoving, Refusals) {
  const auto refused = [](const si::Scene& s, const char* why) {
    const si::Support sup = si::fd::FdDiscretisation{}.supports(s);
    EXPECT_FALSE(sup) << why;
    EXPECT_NE(sup.reason.find(why), std::string::npos) << sup.reason;
  };
  refused(guided(0, 1, 0.5, 0, 1, 10, false), "massless");
  si::Scene osc = guided(2, 1, 0.5, 0.5, 1, 10, true);
  osc.contact.law = si::ContactLaw::Hertz;
  osc.contact.stiffness = 10;
  osc.contact.exponent = 1;
  si::validate(osc);
  refused(osc, "compliant");
  refused(guided(2, 1, 0.95, 0, 1, 10, true), "above the 0.9");
  refused(guided(2, 0, 0.88, 1, 1, 10, false), "lift off");
  si::Scene ends = guided(2, 1, 0.5, 0.5, 0, 3.2, true);
  ends.string.left_end = -1.0;
  ends.string.right_end = 1.0;
  ends.impactor.position = -0.6;
  si::validate(ends);
  refused(ends, "reaches a fixed end");
}
