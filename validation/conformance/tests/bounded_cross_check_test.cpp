// validation/conformance/tests/bounded_cross_check_test.cpp — strings with fixed ends (issue 5): every
// contact of the characteristic solver against the exact method of steps (seed 001's
// canonical central impact, repeated contacts included), and every solver that supports
// a general bounded scene against the others.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "app/registry.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;

namespace {

// ρ = T = 1, ends at ±1, point in the middle, V = 1, mass 2β: t = τ.
si::Scene canonical_bounded(double beta) {
  return si::canonical_bounded_scene(beta);
}

si::Outcome run(const char* solver, const si::Scene& s, double tol) {
  const si::SolverEntry* e = si::find_solver(solver);
  EXPECT_NE(e, nullptr) << solver;
  si::SolverOptions o;
  o.tol = tol;
  return e->solve(s, o);
}

// The largest difference of two solvers' first contacts (t* relative; u0', l' against V0 = 1),
// printed with both.
double first_contact_difference(const si::Outcome& m, const si::Outcome& p) {
  const double dt = std::abs(m.contact.duration - p.contact.duration) / m.contact.duration;
  const double dv = std::abs(m.contact.normal_velocity - p.contact.normal_velocity);
  const double dw = std::abs(m.contact.tangential_velocity - p.contact.tangential_velocity);
  std::printf("t* moc %.10f spectral %.10f | u0' %.10f %.10f | l' %.10f %.10f | est %.1e %.1e\n",
              m.contact.duration, p.contact.duration, m.contact.normal_velocity,
              p.contact.normal_velocity, m.contact.tangential_velocity,
              p.contact.tangential_velocity, m.accuracy.error_estimate, p.accuracy.error_estimate);
  return std::max({dt, dv, dw});
}

}  // namespace

// β in windows with two contacts (1, 1.5, 4, 11: the second contact starts within 0.01 of
// a reflection's arrival at 1.5 and 4) and outside them (0.5, 2, 5).
class BoundedContacts : public ::testing::TestWithParam<double> {};

TEST_P(BoundedContacts, MocFollowsEveryContactOfTheMethodOfSteps) {
  const double beta = GetParam();
  const si::Scene s = canonical_bounded(beta);
  const si::Outcome m = run("moc", s, 1e-10), a = run("analytic", s, 1e-12);
  ASSERT_EQ(m.contacts.size(), a.contacts.size()) << "beta " << beta;
  EXPECT_TRUE(m.contacts_complete);
  for (std::size_t k = 0; k < m.contacts.size(); ++k) {
    const si::ContactRecord &x = m.contacts[k], &y = a.contacts[k];
    const double err = std::max({std::abs(x.start - y.start), std::abs(x.end - y.end),
                                 std::abs(x.normal_velocity - y.normal_velocity)});
    std::printf("beta %-4g contact %zu: moc [%.10f, %.10f] u0' %.10f | exact [%.10f, %.10f] "
                "u0' %.10f | diff %.1e est %.1e\n",
                beta, k + 1, x.start, x.end, x.normal_velocity, y.start, y.end,
                y.normal_velocity, err, x.error_estimate);
    EXPECT_LT(err, 1e-8) << "beta " << beta << " contact " << k + 1;
    // The estimate is honest (the scale of start and end is ≤ 17 here).
    EXPECT_GE(std::max(x.error_estimate * std::max(1.0, x.end), 1e-12), 0.25 * err);
  }
}
INSTANTIATE_TEST_SUITE_P(Betas, BoundedContacts,
                         ::testing::Values(0.5, 1.0, 1.5, 2.0, 4.0, 5.0, 10.0, 11.0));

// No exact solution: an off-centre skew impact on a supported string with unequal ends, and a
// semi-infinite one. The two independent solvers that handle them agree within their combined
// error estimates.
TEST(BoundedGeneral, MocAndSpectralAgree) {
  si::Scene s = si::canonical_scene(1, 30, 100);
  s.string.left_end = -1.0;
  s.string.right_end = 1.5;
  s.impactor.position = 0.2;
  si::Scene semi = si::canonical_scene(2, 20, 100);
  semi.string.right_end = 0.6;
  for (const si::Scene& sc : {s, semi}) {
    const si::Outcome m = run("moc", sc, 1e-7), p = run("spectral", sc, 1e-6);
    ASSERT_TRUE(m.contact.ended);
    ASSERT_TRUE(p.contact.ended);
    const double bound = 3 * (m.accuracy.error_estimate + p.accuracy.error_estimate);
    const double d = first_contact_difference(m, p);
    EXPECT_LT(d, bound);
    EXPECT_LT(d, 1e-5);
  }
}

// The random bounded family's x0 = 0.664, m = 3.58, φ0 = 41.1°, k = 1 (seed 11, scene 57;
// scripts/random-bounded-family.py): a front coming back from the nearer end kicks the point
// sliding towards it, and spectral's first --tol levels (64 and 128 modes) passed the wave
// speed there, which failed the solve with "the point reached the wave speed" (exit 3; 21
// of the family's 60 scenes). The levels now start finer (SpectralState::retry), and the
// answer agrees with moc's (--resolution 256: 7 ms, estimate 7.8e-4) within the two estimates.
TEST(BoundedGeneral, SpectralStartsFinerWhereItsFirstLevelPassesTheWaveSpeed) {
  const si::Scene s = si::parse_scene(
      si::default_scene_toml(),
      {"string.left_end=-1", "string.right_end=1", "impactor.position=0.664004127283264",
       "impactor.mass=3.5831575568078122", "impactor.angle_deg=41.10875732002188",
       "string.support_stiffness=1", "run.t_max=100"});
  const si::Outcome p = run("spectral", s, 1e-3);
  si::SolverOptions raw;
  raw.resolution = 256;
  const si::Outcome m = si::find_solver("moc")->solve(s, raw);
  ASSERT_TRUE(p.contact.ended);
  ASSERT_TRUE(m.contact.ended);
  EXPECT_LE(p.accuracy.error_estimate, 1e-3);
  const double bound = m.accuracy.error_estimate + p.accuracy.error_estimate;
  EXPECT_LT(first_contact_difference(m, p), bound);
}

// Central impact off the middle (x0 = 0.6 on a string with ends at ∓1, mass 1.995, no
// support): the point slides, and a level of moc's could not follow a later contact (the
// point sliding onto the end: "came within two grid cells of an end"), which used to fail
// the whole solve. The first contact stands (the later ones' list stops there, saying why),
// and it agrees with spectral within the two estimates.
// And x0 = 0.3, m = 1.585 (issue 11's reproducer): a very short landing step left a noisy
// slide rate, the next step's prediction passed the wave speed and the step jumped over the
// end of the contact; the prediction is now kept inside the light cone.
TEST(BoundedGeneral, FirstContactStandsWhenALaterOneCannotBeFollowed) {
  for (const auto& [x0, mass] : {std::pair{0.6, 1.9952623149688797}, std::pair{0.3, 1.585}}) {
    si::Scene s = si::canonical_scene(0, 0, 100);
    s.string.left_end = -1.0;
    s.string.right_end = 1.0;
    s.impactor.position = x0;
    s.impactor.mass = mass;
    const si::Outcome m = run("moc", s, 1e-6), p = run("spectral", s, 1e-6);
    ASSERT_TRUE(m.contact.ended);
    ASSERT_TRUE(p.contact.ended);
    EXPECT_LE(first_contact_difference(m, p),
              m.accuracy.error_estimate + p.accuracy.error_estimate);
    EXPECT_NE(m.contact.tangential_velocity, 0.0);  // it slides
  }
}

// A light point off the middle (x0 = 0.3, m = 0.158 on ends ∓1, no support): it comes to
// rest on the string, its force decaying like e^{−t/μ} (μ = 0.079), until the reflection
// from the near end arrives at t = 2 · 0.7/a = 1.4 and pushes it off. spectral used to end
// the contact at 1.4006 on a computed force of ~1e-8 F0 turned negative (estimate 4.4e-3,
// error 0.06 in t*, 0.32 in u0'); it now leaves a zero below 1e-6 F0 to the front, and the
// two solvers agree on the contact past the arrival.
TEST(BoundedGeneral, ALightPointRestsUntilTheReflectionPushesIt) {
  si::Scene s = si::canonical_scene(0, 0, 100);
  s.string.left_end = -1.0;
  s.string.right_end = 1.0;
  s.impactor.position = 0.3;
  s.impactor.mass = 0.15848931924611137;
  const si::Outcome m = run("moc", s, 1e-6), p = run("spectral", s, 1e-3);
  ASSERT_TRUE(m.contact.ended);
  ASSERT_TRUE(p.contact.ended);
  const double d = first_contact_difference(m, p);
  for (const si::Outcome* o : {&m, &p}) {
    EXPECT_GT(o->contact.duration, 1.4);         // past the arrival
    EXPECT_GT(o->contact.normal_velocity, 0.3);  // pushed off, not at rest
  }
  EXPECT_LE(d, m.accuracy.error_estimate + p.accuracy.error_estimate);
  // A raw run is too coarse to leave the zero to the front (its force's noise is above
  // 1e-6 F0): it ends early, and says that its end is not determined (estimate 1: the zero
  // moves by more than 1% of t* within the force's noise).
  si::SolverOptions raw;
  raw.resolution = 512;
  const si::Outcome r = si::find_solver("spectral")->solve(s, raw);
  const double dr = first_contact_difference(m, r);
  EXPECT_LE(dr, r.accuracy.error_estimate);
}
