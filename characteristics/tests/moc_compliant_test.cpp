// Tests of moc's compliant head ([contact] law = "hertz", moc.hpp COMPLIANT HEAD): the exact
// damped oscillator (h = 0, central, p = 1), the integral solver's compliant-quadrature
// references, the measured order, the energy balance with the head's potential and the
// damping's loss; with fixed ends: the delay ODE of the images (h = 0, central), the order
// through the reflections.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "characteristics/moc.hpp"

namespace si = stringimpact;
using si::characteristics::moc_run;
using si::characteristics::MocDiscretisation;
using si::characteristics::MocSolver;

namespace {

// Seed 000's canonical scene (ρ = T = 1, m = 2: μ = 1, V0 = a = 1) with a compliant head.
si::Scene hertz(double beta, double angle_deg, double K, double p, double alpha = 0) {
  si::Scene s = si::canonical_scene(beta, angle_deg, 1000);
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = K;
  s.contact.exponent = p;
  s.contact.damping = alpha;
  return s;
}

si::Outcome solve(const si::Scene& s, double tol) {
  si::SolverOptions o;
  o.tol = tol;
  return MocSolver{}.solve(s, o);
}

struct Reference {
  double t, v, w;
};

// The relative error as the estimate measures it: t*/t*, u0'/V0, l'/V0.
double error_of(const si::Outcome& o, const Reference& r) {
  return std::max({std::abs(o.contact.duration - r.t) / r.t,
                   std::abs(o.contact.normal_velocity - r.v),
                   std::abs(o.contact.tangential_velocity - r.w)});
}

}  // namespace

// h = 0, central, p = 1: the head on the string's impedance 2ρa is a damped oscillator,
// δ'' + (K/2ρa) δ' + (K/m) δ = 0, δ(0) = 0, δ'(0) = v1: t* = π/ω_d, u0'(t*) = v1 e^{−ζπ/√(1−ζ²)}.
TEST(MocCompliant, MatchesTheExactDampedOscillatorAtH0) {
  const double K = 0.5, m = 2, zeta = std::sqrt(2 * K) / 4, w0 = std::sqrt(K / m);
  const double wd = w0 * std::sqrt(1 - zeta * zeta);
  const Reference r{std::numbers::pi / wd, std::exp(-zeta * std::numbers::pi / std::sqrt(1 - zeta * zeta)), 0};
  for (double tol : {1e-6, 1e-9}) {
    const si::Outcome o = solve(hertz(0, 0, K, 1), tol);
    ASSERT_TRUE(o.contact.ended);
    const double err = error_of(o, r);
    std::printf("h0 p=1 K=0.5 tol %.0e: t* %.15g err %.2e est %.2e\n", tol, o.contact.duration,
                err, o.accuracy.error_estimate);
    EXPECT_LE(err, o.accuracy.error_estimate) << "tol " << tol;
    EXPECT_LE(o.accuracy.error_estimate, tol);
    ASSERT_TRUE(o.contact.max_compression.has_value());
    // δ_max = (v1/ω_d) e^{−ζω0 t_m} sin(ω_d t_m), tan(ω_d t_m) = ω_d/(ζω0).
    const double tm = std::atan2(wd, zeta * w0) / wd;
    const double dmax = std::exp(-zeta * w0 * tm) * std::sin(wd * tm) / wd;
    EXPECT_NEAR(*o.contact.max_compression, dmax, 10 * tol * dmax);
    EXPECT_NEAR(*o.contact.max_force, K * dmax, 10 * tol * K * dmax);
    EXPECT_EQ(*o.contact.energy_lost, 0.0);
  }
}

// The default scene (β = 1, φ0 = 45°) with K = 100, p = 1.5 (Hertz) and p = 2, against the
// integral solver's compliant quadrature (estimates 1e-10 and 2e-12).
TEST(MocCompliant, EstimateCoversTheErrorAgainstIntegral) {
  struct Case {
    double p;
    Reference r;
  };
  for (const Case& c : {Case{1.5, {4.435475022020543, 0.3443344358823084, 0.5243685212671283}},
                        Case{2.0, {4.727679546913503, 0.3621949387907769, 0.5291214365575886}}}) {
    for (double tol : {1e-5, 1e-7}) {
      const si::Outcome o = solve(hertz(1, 45, 100, c.p), tol);
      ASSERT_TRUE(o.contact.ended);
      const double err = error_of(o, c.r);
      std::printf("default p=%g tol %.0e: t* %.15g err %.2e est %.2e (%.2f s)\n", c.p, tol,
                  o.contact.duration, err, o.accuracy.error_estimate, o.cost.wall_seconds);
      EXPECT_LE(err, o.accuracy.error_estimate + 2e-10) << "p " << c.p << " tol " << tol;
      EXPECT_LE(o.accuracy.error_estimate, tol);
    }
  }
}

// Central β = 1, K = 1e3, p = 2.5, α = 0.2: the answer, the extremes, the damping's loss and
// the energy balance (string + point + K δ^(p+1)/(p+1) + loss) against integral.
TEST(MocCompliant, DampedHeadBalancesItsEnergyAndMatchesIntegral) {
  const Reference r{4.23883285686936, 0.54245168397188, 0};
  const si::Outcome o = solve(hertz(1, 0, 1e3, 2.5, 0.2), 1e-7);
  ASSERT_TRUE(o.contact.ended);
  const double err = error_of(o, r);
  std::printf("central K=1e3 p=2.5 a=0.2: t* %.15g err %.2e est %.2e drift %.2e lost %.10g\n",
              o.contact.duration, err, o.accuracy.error_estimate, o.diagnostics.energy_drift,
              *o.contact.energy_lost);
  EXPECT_LE(err, o.accuracy.error_estimate);
  EXPECT_NEAR(*o.contact.max_force, 1.7829948735452212, 1e-5);
  EXPECT_NEAR(*o.contact.max_compression, 0.07950101985230407, 1e-6);
  EXPECT_NEAR(*o.contact.energy_lost, 0.003577368704341548, 1e-6);
  EXPECT_LT(o.diagnostics.energy_drift, 1e-5);
  // Without the loss the balance would be off by energy_lost/E0 = 0.0036.
}

// The measured order: p = 2 (a smooth law) on the default scene, single runs at n, 2n, 4n
// steps per μ: the differences of t*, u0', l' fall by 4 a doubling.
TEST(MocCompliant, ConvergesAtSecondOrder) {
  const si::Scene s = hertz(1, 45, 100, 2);
  double prev[3] = {0, 0, 0}, diff[3] = {0, 0, 0};
  int k = 0;
  for (int n : {32, 64, 128}) {
    const auto r = moc_run(s, 1.0 / n);
    ASSERT_TRUE(r.ended);
    const double cur[3] = {r.end.t, r.end.v, r.end.w};
    for (int i = 0; i < 3; ++i) {
      const double d = cur[i] - prev[i];
      if (k == 2) {
        const double order = std::log2(diff[i] / d);
        std::printf("n = %d: order of %s %.3f\n", n, i == 0 ? "t*" : i == 1 ? "u0'" : "l'",
                    order);
        EXPECT_NEAR(order, 2.0, 0.05);
      }
      diff[i] = d;
      prev[i] = cur[i];
    }
    ++k;
  }
}

// With an end: supported (the first contact; moc.hpp, COMPLIANT HEAD).
TEST(MocCompliant, SupportedOnAStringWithAnEnd) {
  si::Scene s = hertz(1, 45, 100, 1.5);
  s.string.right_end = 3.0;
  EXPECT_TRUE(MocDiscretisation{}.supports(s).ok);
  s.string.left_end = -1.0;
  EXPECT_TRUE(MocDiscretisation{}.supports(s).ok);
  EXPECT_TRUE(MocDiscretisation::traits().compliant_contact);
}

namespace {

// Seed 001's canonical bounded scene (ends ∓1, ρ = T = 1, V0 = 1, h = 0) with a head of mass m,
// or with a support k (β = k^(1/2) m/2).
si::Scene bounded_hertz(double m, double K, double p, double k = 0, double angle_deg = 0) {
  si::Scene s = hertz(0, angle_deg, K, p);
  s.string.left_end = -1.0;
  s.string.right_end = 1.0;
  s.string.support_stiffness = k;
  s.impactor.mass = m;
  s.run.t_max = 100;
  return s;
}

// The differences of t*, u0', l' over single runs at n, 2n, 4n steps per μ (Δt dividing the
// round trip 2 to the ends): their orders.
void expect_second_order(const si::Scene& s, const char* what, double tol_order, int n0 = 32) {
  const double mu = s.mass_ratio_time();
  double prev[3] = {0, 0, 0}, diff[3] = {0, 0, 0};
  int k = 0;
  for (int n : {n0, 2 * n0, 4 * n0}) {
    const auto r = moc_run(s, mu / n);
    ASSERT_TRUE(r.ended);
    ASSERT_GT(r.end.t, 2.0) << "the contact must see the reflections";
    const double cur[3] = {r.end.t, r.end.v, r.end.w};
    for (int i = 0; i < 3; ++i) {
      const double d = cur[i] - prev[i];
      if (k == 2 && diff[i] != 0) {
        const double order = std::log2(diff[i] / d);
        std::printf("%s n = %d: order of %s %.3f\n", what, n,
                    i == 0 ? "t*" : i == 1 ? "u0'" : "l'", order);
        EXPECT_NEAR(order, 2.0, tol_order) << what << " component " << i;
      }
      diff[i] = d;
      prev[i] = cur[i];
    }
    ++k;
  }
}

}  // namespace

// h = 0, central, ends ∓1: the delay ODE of the images (analytic's method of steps at --tol
// 1e-10, estimate ≤ 2e-11). The reflections reach the head at t = 2 < t*.
TEST(MocCompliantBounded, MatchesTheDelayOdeAtH0) {
  struct Case {
    double p, m;
    Reference r;
  };
  for (const Case& c : {Case{1.5, 1.0, {2.6776294956580924, 0.8259448266613573, 0}},
                        Case{1.0, 0.3, {2.1825254445578106, 0.8374347655137244, 0}},
                        Case{2.0, 1.0, {2.8791703669947597, 0.8642762767542068, 0}}}) {
    for (double tol : {1e-6, 1e-8}) {
      const si::Outcome o = solve(bounded_hertz(c.m, 100, c.p), tol);
      ASSERT_TRUE(o.contact.ended);
      const double err = error_of(o, c.r);
      std::printf("bounded h0 p=%g m=%g tol %.0e: t* %.15g err %.2e est %.2e (%.2f s)\n", c.p,
                  c.m, tol, o.contact.duration, err, o.accuracy.error_estimate,
                  o.cost.wall_seconds);
      EXPECT_LE(err, o.accuracy.error_estimate) << "p " << c.p << " tol " << tol;
      EXPECT_LE(err, tol);
      EXPECT_EQ(o.contact.tangential_velocity, 0.0);
    }
  }
}

// The measured order on a bounded string whose contact sees the reflections (t* ≈ 2.5 > 2):
// central on a support (h = 1, m = 1, p = 2).
TEST(MocCompliantBounded, ConvergesAtSecondOrderThroughTheReflections) {
  expect_second_order(bounded_hertz(1, 100, 2, 1), "bounded h=1 central", 0.05);
}

// A grazing head (φ0 = 85°, l' → 0.94 a), K = 100, p = 1.5: against integral at --tol 1e-10
// (estimate 2.3e-10; moc at 1e-10 agrees to 3e-10).
TEST(MocCompliant, GrazingHeadEstimateCoversTheError) {
  const Reference r{8.146986712281308, 0.01918033477008652, 0.9404775957231059};
  for (double tol : {1e-6, 1e-8}) {
    const si::Outcome o = solve(hertz(1, 85, 100, 1.5), tol);
    ASSERT_TRUE(o.contact.ended);
    const double err = error_of(o, r);
    std::printf("grazing 85 deg tol %.0e: t* %.15g err %.2e est %.2e\n", tol, o.contact.duration,
                err, o.accuracy.error_estimate);
    EXPECT_LE(err, o.accuracy.error_estimate + 3e-10) << "tol " << tol;
  }
}

// The trace of a compliant run: δ at every row (0 at the start), and the force starting at 0.
TEST(MocCompliant, TraceCarriesTheCompression) {
  const auto r = moc_run(hertz(1, 45, 100, 1.5), 1.0 / 32, true);
  ASSERT_TRUE(r.ended);
  ASSERT_EQ(r.trace.compression.size(), r.trace.t.size());
  EXPECT_EQ(r.trace.compression.front(), 0.0);
  EXPECT_EQ(r.trace.contact_force.front(), 0.0);
  double dmax = 0;
  for (double d : r.trace.compression) dmax = std::max(dmax, d);
  EXPECT_NEAR(dmax, r.max_compression, 1e-3 * r.max_compression);
  EXPECT_GT(r.max_force, 0.0);
}

// Skew (φ0 = 30°) on ends ∓1, β = 1 (m = 2, k = 1), p = 2: the head slides, the reflections
// arrive off the regular nodes (the steps land on them). Measured orders of t* a doubling from
// n = 32: 1.845, 1.983, 1.993, 1.987, 2.000, 2.000 (u0': 2.142, 2.021, 2.006, …): from 64 on.
TEST(MocCompliantBounded, SkewConvergesAtSecondOrderThroughTheReflections) {
  expect_second_order(bounded_hertz(2, 100, 2, 1, 30), "bounded skew 30", 0.05, 64);
}

// With an end: the later contacts are followed (seed 001's scene, m = 0.1, p = 1: a second
// contact from t = 2.034 to 2.106, analytic's delay ODE at --tol 1e-10), and a run with a trace
// and snapshots keeps its columns consistent across the rewinds.
TEST(MocCompliantBounded, FollowsTheRepeatedContacts) {
  si::Scene s = bounded_hertz(0.1, 100, 1);
  s.run.t_max = 30;
  const si::Outcome o = solve(s, 1e-6);
  ASSERT_TRUE(o.contact.ended);
  ASSERT_EQ(o.contacts.size(), 2u);
  EXPECT_TRUE(o.contacts_complete);
  const double ref[2][3] = {{0.0, 0.16223114703893948, 0.017321986715765188},
                            {2.0339937128957777, 2.105557995557302, 0.6973752283255243}};
  for (int k = 0; k < 2; ++k) {
    const auto& c = o.contacts[k];
    const double err = std::max({std::abs(c.start - ref[k][0]) / c.end,
                                 std::abs(c.end - ref[k][1]) / c.end,
                                 std::abs(c.normal_velocity - ref[k][2])});
    std::printf("bounded m=0.1 contact %d: [%.12g, %.12g] err %.2e est %.2e\n", k + 1, c.start,
                c.end, err, c.error_estimate);
    EXPECT_LE(err, c.error_estimate + 1e-10);
    EXPECT_LE(err, 1e-7);
  }
  s.output.snapshot_times = {1.0, 2.05, 5.0};
  const auto r = moc_run(s, 0.05 / 64, true, true);
  ASSERT_TRUE(r.ended);
  EXPECT_EQ(r.contacts.size(), 2u);
  ASSERT_EQ(r.trace.compression.size(), r.trace.t.size());
  ASSERT_EQ(r.trace.contact_force.size(), r.trace.t.size());
  ASSERT_EQ(r.snapshots.size(), 3u);
  for (const auto& sn : r.snapshots)
    for (double u : sn.u) EXPECT_TRUE(std::isfinite(u));
}
