// Tests of the characteristic solver on strings with fixed ends (issue 5): the second
// paper's central impact against the exact method of steps, the energy balance across
// repeated contacts, one-sided (semi-infinite) strings and general scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "characteristics/moc.hpp"
#include "core/units.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
using si::characteristics::moc_run;
using si::characteristics::MocSolver;

namespace {

// Seed 001's canonical scene: ρ = T = 1 (c = 1), ends at ±1 (L = 1), mass 2β, V = 1, so
// t = τ and u0'/V is the paper's K.
si::Scene bounded(double beta, double t_max = 100) {
  return si::canonical_bounded_scene(beta, t_max);
}

si::Outcome solve(const si::Scene& s, double tol) {
  si::SolverOptions o;
  o.tol = tol;
  return MocSolver{}.solve(s, o);
}

}  // namespace

class MocBoundedCentral : public ::testing::TestWithParam<double> {};

TEST_P(MocBoundedCentral, MatchesTheMethodOfSteps) {
  const double beta = GetParam();
  const auto ref = si::validation::bounded_central_end(beta);
  const auto o = solve(bounded(beta), 1e-9);
  ASSERT_TRUE(o.contact.ended);
  std::printf("beta %-4g tau3 moc %.12f exact %.12f | K moc %.12f exact %.12f | est %.1e\n", beta,
              o.contact.duration, ref.tau3, o.contact.normal_velocity, ref.K,
              o.accuracy.error_estimate);
  EXPECT_NEAR(o.contact.duration, ref.tau3, 1e-7);
  EXPECT_NEAR(o.contact.normal_velocity, ref.K, 1e-7);
  // The estimate is honest.
  const double err = std::abs(o.contact.duration - ref.tau3) / ref.tau3;
  EXPECT_GE(std::max(o.accuracy.error_estimate, 1e-12), 0.5 * err);
}
INSTANTIATE_TEST_SUITE_P(Betas, MocBoundedCentral, ::testing::Values(0.5, 1.0, 2.0, 5.0, 10.0));

// Just past the first critical ratio β1 the contact survives the wave that returns at
// τ = 4 and lasts to ≈ 4.58; just below it ends at ≈ 4. moc sees the same jump.
TEST(MocBoundedCentral, JumpsAtTheFirstCriticalRatio) {
  const double beta1 = 1.728332188762;
  const auto below = solve(bounded(beta1 - 1e-4), 1e-9);
  const auto above = solve(bounded(beta1 + 1e-4), 1e-9);
  const auto ref_below = si::validation::bounded_central_end(beta1 - 1e-4);
  const auto ref_above = si::validation::bounded_central_end(beta1 + 1e-4);
  std::printf("beta1 -/+ 1e-4: tau3 moc %.10f / %.10f, exact %.10f / %.10f\n",
              below.contact.duration, above.contact.duration, ref_below.tau3, ref_above.tau3);
  EXPECT_LT(below.contact.duration, 4.0 + 1e-9);
  EXPECT_GT(above.contact.duration, 4.5);
  EXPECT_NEAR(below.contact.duration, ref_below.tau3, 1e-7);
  EXPECT_NEAR(above.contact.duration, ref_above.tau3, 1e-7);
}

// After separation the point flies, the string rings and catches it again (β = 1: a
// second contact at τ ≈ 4.249). Energy is conserved through every contact and flight, to
// the scheme's order: the drift falls by ≥ 4 per halving of Δt.
TEST(MocBoundedRepeated, EnergyConservedAcrossContactsAndSeparations) {
  const si::Scene s = bounded(1.0, 100);
  double prev_drift = 0;
  std::vector<si::ContactRecord> prev;
  for (double dt : {1.0 / 256, 1.0 / 512, 1.0 / 1024}) {
    const auto r = moc_run(s, dt, true, false);
    ASSERT_GE(r.contacts.size(), 2u);
    EXPECT_TRUE(r.contacts_complete);
    // Total energy along the trace, including the instants of every event.
    const double E0 = 0.5 * s.impactor.mass * 1.0;
    ASSERT_GT(r.trace.t.back(), r.contacts[1].end);  // the trace covers both contacts
    double worst = 0;
    for (std::size_t i = 0; i < r.trace.t.size(); ++i)
      worst = std::max(worst, std::abs(r.trace.string_energy[i] + r.trace.point_energy[i] - E0) / E0);
    std::printf("dt 1/%-5.0f contacts %zu: [%.9f, %.9f] [%.9f, %.9f] energy drift %.2e (trace %.2e)\n",
                1 / dt, r.contacts.size(), r.contacts[0].start, r.contacts[0].end,
                r.contacts[1].start, r.contacts[1].end, r.energy_drift, worst);
    EXPECT_LT(r.energy_drift, 1e-6);
    EXPECT_LT(worst, 1e-6);
    if (prev_drift > 0) {
      EXPECT_LT(r.energy_drift, prev_drift / 4);
    }
    // Each contact converges (order 2: differences shrink by ≈ 4).
    if (!prev.empty()) {
      EXPECT_NEAR(r.contacts[1].start, prev[1].start, 3e-5 * 256 * 256 * dt * dt * 4);
      EXPECT_NEAR(r.contacts[1].end, prev[1].end, 3e-5 * 256 * 256 * dt * dt * 4);
    }
    // Between contacts the point flies freely: the string energy then equals what the
    // point has lost; the point leaves each contact moving away.
    for (const auto& c : r.contacts) {
      EXPECT_GT(c.end, c.start);
      if (c.ended) {
        EXPECT_GT(c.normal_velocity, 0);
      }
    }
    for (std::size_t k = 1; k < r.contacts.size(); ++k)
      EXPECT_GT(r.contacts[k].start, r.contacts[k - 1].end);
    prev_drift = r.energy_drift;
    prev = r.contacts;
  }
}

// A semi-infinite string is simulated as infinite until the reflection reaches the point:
// if the contact ends before it can, the result is the infinite string's, bit for bit up
// to rounding, and the grid never grows past the end.
TEST(MocBoundedSemiInfinite, InfiniteUntilTheReflectionReturns) {
  si::Scene inf = si::canonical_scene(2, 30, 100);  // t* ≈ 2.64 on the infinite string
  si::Scene semi = inf;
  semi.string.right_end = 2.0;  // the reflection is back at the point at t ≈ 4
  const double dt = 1.0 / 256;
  const auto a = moc_run(inf, dt, false, false, true), b = moc_run(semi, dt, false, false, true);
  ASSERT_TRUE(a.ended);
  ASSERT_LT(a.end.t, 3.5);
  EXPECT_NEAR(b.end.t, a.end.t, 1e-13);
  EXPECT_NEAR(b.end.v, a.end.v, 1e-13);
  EXPECT_NEAR(b.end.w, a.end.w, 1e-13);
  // Where the end does matter (it is closer), the answer changes and still converges.
  semi.string.right_end = 0.3;
  const auto c1 = solve(semi, 1e-6);
  std::printf("semi-infinite, end at 0.3: tau* %.10f (infinite %.10f), est %.1e, energy drift %.1e\n",
              c1.contact.duration, a.end.t, c1.accuracy.error_estimate, c1.diagnostics.energy_drift);
  EXPECT_GT(std::abs(c1.contact.duration - a.end.t), 1e-3);
  EXPECT_LT(c1.accuracy.error_estimate, 1e-5);
  EXPECT_LT(c1.diagnostics.energy_drift, 1e-5);
}

// Off-centre skew impact on a supported string with both ends: no exact solution, but the
// energy balance holds, and the contact summary converges as Δt is halved.
TEST(MocBoundedGeneral, OffCentreSkewWithSupportConvergesAndConservesEnergy) {
  si::Scene s = si::canonical_scene(1, 30, 100);
  s.string.left_end = -0.8;
  s.string.right_end = 1.3;
  s.impactor.position = 0.1;
  double prev_t = 0, prev_diff = 0;
  for (double dt : {1.0 / 128, 1.0 / 256, 1.0 / 512}) {
    const auto r = moc_run(s, dt, false, false, true);
    ASSERT_TRUE(r.ended);
    std::printf("dt 1/%-4.0f t* %.10f u0' %.10f l' %.10f energy drift %.2e\n", 1 / dt, r.end.t,
                r.end.v, r.end.w, r.energy_drift);
    EXPECT_LT(r.energy_drift, 1e-4);
    if (prev_t > 0) {
      const double diff = std::abs(r.end.t - prev_t);
      if (prev_diff > 0) {
        EXPECT_LT(diff, prev_diff / 3) << "not converging at order 2";
      }
      prev_diff = diff;
    }
    prev_t = r.end.t;
  }
}

// Snapshots on a bounded string: zero at the ends, and after the (single) contact the
// string energy on the slice — reflections included — is what the point lost.
TEST(MocBoundedSnapshots, ZeroAtTheEndsAndTheEnergyThePointLost) {
  si::Scene s = si::canonical_scene(1, 20, 50);
  s.string.support_stiffness = 0.5;
  s.string.left_end = -1.0;
  s.string.right_end = 1.5;
  s.impactor.position = 0.2;
  const double t = 6.0, d = 0.02;  // the contact ends at t* ≈ 3.39
  s.output.snapshot_times = {t - d, t - d / 2, t, t + d / 2, t + d};
  s.output.snapshot_points = 2501;
  const auto r = moc_run(s, 1.0 / 512, false, true);
  ASSERT_TRUE(r.ended);
  ASSERT_EQ(r.contacts.size(), 1u);
  ASSERT_EQ(r.snapshots.size(), 5u);
  const auto& now = r.snapshots[2];
  EXPECT_DOUBLE_EQ(now.x.front(), -1.0);
  EXPECT_DOUBLE_EQ(now.x.back(), 1.5);
  EXPECT_EQ(now.u.front(), 0.0);
  EXPECT_EQ(now.u.back(), 0.0);
  const double rho = s.string.density, T = s.string.tension, k = s.string.support_stiffness;
  const double dx = now.x[1] - now.x[0];
  // u_t by central differences between slices; the kinks make that O(δ): two spacings,
  // extrapolated, remove it.
  auto energy = [&](const si::Snapshot& before, const si::Snapshot& after, double delta) {
    double e = 0;
    for (std::size_t q = 0; q + 1 < now.x.size(); ++q) {
      const double ux = (now.u[q + 1] - now.u[q]) / dx, um = 0.5 * (now.u[q] + now.u[q + 1]);
      const double ut = 0.5 * ((after.u[q] + after.u[q + 1]) - (before.u[q] + before.u[q + 1])) /
                        (2 * delta);
      e += 0.5 * (rho * ut * ut + T * ux * ux + k * um * um) * dx;
    }
    return e;
  };
  const double e = 2 * energy(r.snapshots[1], r.snapshots[3], d / 2) -
                   energy(r.snapshots[0], r.snapshots[4], d);
  const double lost = si::initial_energy(s) - si::point_energy(s, r.end);
  std::printf("bounded: string energy on the slice t = %g: %.6f; the point lost %.6f\n", t, e, lost);
  EXPECT_NEAR(e, lost, 5e-3 * lost);  // what is left: O(δ²) at the kinks
}

// A heavy skew point sliding towards a fixed end (x0 = 0.26, v2 = 0.84a, the end 0.87 away) does
// not reach it: the reflected wave makes the slope ahead steep and eq. (2) throws the point back
// (l' from +0.84a to about -0.88a). The coarsest level comes within two cells of the end, so
// the steps are refined there (moc.hpp, REFINED STEPS) and the levels start again. The
// reference is independent of the refinement: uniform raw runs at 5120, 10240 and 20480 steps
// per μ, which converge at order ≈ 1.7 here (differences 1.6e-4 and 4.9e-5 in t*), extrapolated
// by Aitken's Δ² (2.1396534; 2.139653 at --tol 1e-6, estimate 3.3e-6; uniform steps at 1280
// per μ alone, the reference until 2026-12-22, are 6.9e-4 off). (Until issue 11 moc refused
// this scene: "slides onto a fixed end".) A light point that comes to rest on an unsupported
// string (force e^{-t/mu}, below rounding) does not "end" its contact on rounding noise when
// the reflection arrives.
TEST(MocBoundedLimits, ANearEndThrowsThePointBackAndRestingIsNotAnEnd) {
  si::Scene s = si::canonical_scene(0, 57, 60);
  s.impactor.mass = 4.2;
  s.string.left_end = -0.94;
  s.string.right_end = 1.13;
  s.impactor.position = 0.26;
  const auto near = solve(s, 1e-6);
  double t[3];
  for (int k = 0; k < 3; ++k) {
    si::SolverOptions fine_opt;
    fine_opt.resolution = 5120 << k;
    fine_opt.first_contact_only = true;
    const auto fine = MocSolver{}.solve(s, fine_opt);
    EXPECT_LT(fine.contact.tangential_velocity, -0.8 * s.impactor.tangential_speed);
    t[k] = fine.contact.duration;
  }
  const double d1 = t[1] - t[0], d2 = t[2] - t[1];
  const double ref = t[2] + d2 * d2 / (d1 - d2);
  const double err = std::abs(near.contact.duration - ref) / ref;
  std::printf("near end: t* = %.7f (estimate %.2e), uniform %.7f %.7f %.7f, Aitken %.7f: %.2e\n",
              near.contact.duration, near.accuracy.error_estimate, t[0], t[1], t[2], ref, err);
  EXPECT_LT(near.contact.tangential_velocity, -0.8 * s.impactor.tangential_speed);  // thrown back
  EXPECT_GT(d1 / d2, 2.5);  // the uniform runs are in their asymptotic range (order ≥ 1.3)
  EXPECT_LE(err, near.accuracy.error_estimate);
  EXPECT_LT(near.accuracy.error_estimate, 1e-5);
  si::Scene light = si::canonical_scene(0, 0, 60);
  light.impactor.mass = 0.11;
  light.impactor.position = 1.04;
  light.string.right_end = 1.84;  // the reflection is back at t = 1.6; the point rests by then
  const auto o = solve(light, 1e-6);
  EXPECT_GT(o.contact.duration, 1.6);
  EXPECT_GT(o.contact.normal_velocity, 0.3);
  EXPECT_LT(o.accuracy.error_estimate, 1e-5);
}

// A slower, flatter slide comes closer: V0 = a/2 at φ0 = 80° from x0 = 0.5 on ends ∓1, β = 1.
// The point turns 0.0048 aμ from the end (l' from +0.49a to −0.37a), where uniform steps first
// resolve the gap at 1024 per μ; until the refined steps moc stopped with exit 3 ("within two
// grid cells of an end"), as spectral still does. At --tol 1e-4 the refined levels answer in
// 0.24 s; the reference is uniform raw runs at 4096, 8192 and 16384 steps per μ extrapolated by
// Aitken's Δ² (1.09934702; the refined levels at --tol 1e-6: 1.09934701, estimate 9e-8). The
// trace keeps the energy bound that forbids reaching the end with u0 ≠ 0: the segment ahead
// stores at least T u0²/(2 gap), so u0² ≤ 2 E gap / T at every node.
TEST(MocBoundedLimits, ASlideTowardsAnEndTurnsInAGapResolvedOnRefinedSteps) {
  si::Scene s = si::canonical_scene(1, 80, 100, 0.5);
  s.string.left_end = -1;
  s.string.right_end = 1;
  s.impactor.position = 0.5;
  si::SolverOptions opt;
  opt.tol = 1e-4;
  opt.record_trace = true;
  opt.first_contact_only = true;
  const auto o = MocSolver{}.solve(s, opt);
  ASSERT_TRUE(o.contact.ended);
  double t[3];
  for (int k = 0; k < 3; ++k) {
    si::SolverOptions fine_opt;
    fine_opt.resolution = 4096 << k;
    fine_opt.first_contact_only = true;
    t[k] = MocSolver{}.solve(s, fine_opt).contact.duration;
  }
  const double d1 = t[1] - t[0], d2 = t[2] - t[1];
  const double ref = t[2] + d2 * d2 / (d1 - d2);
  const double err = std::abs(o.contact.duration - ref) / ref;
  const double E = 0.5 * s.impactor.mass * s.impactor.speed() * s.impactor.speed();
  double l_max = 0, worst = 0;
  for (std::size_t i = 0; i < o.trace.t.size() && o.trace.t[i] <= o.contact.duration; ++i) {
    l_max = std::max(l_max, o.trace.l[i]);
    const double gap = *s.string.right_end - o.trace.l[i];
    worst = std::max(worst, s.string.tension * o.trace.u0[i] * o.trace.u0[i] / (2 * E * gap));
  }
  std::printf("slide to an end: t* = %.8f (estimate %.2e), uniform %.8f %.8f %.8f, Aitken %.8f: "
              "%.2e; closest %.5f from the end; max T u0^2/(2 E gap) %.3f\n",
              o.contact.duration, o.accuracy.error_estimate, t[0], t[1], t[2], ref, err,
              *s.string.right_end - l_max, worst);
  EXPECT_LE(o.accuracy.error_estimate, opt.tol);  // met
  EXPECT_LE(err, o.accuracy.error_estimate);
  EXPECT_LT(o.contact.tangential_velocity, -0.3 * s.impactor.speed());  // thrown back
  EXPECT_GT(*s.string.right_end - l_max, 0.004);
  EXPECT_LT(*s.string.right_end - l_max, 0.006);
  EXPECT_LT(worst, 1.0);
}

// A front that comes back Doppler-compressed off a near end kicks a sliding point: on this
// scene of the random family (issue 26; ends ∓1, x0 = −0.459, m = 2.771, φ0 = 58.26°, V0 = a,
// h = 0) the force jumps 27-fold at t = 1.610 μ and relaxes on ~0.002 μ. Uniform steps put the
// raw levels' differences of t* off the Δt² law (ratios 3.44, 3.20, 2.88 at n = 4096, 8192,
// 16384 steps per μ; docs/notes/moc.md); on steps refined after the kicks (8× after the first,
// 64× after the second, as the solver's probes choose) they fall by 4 a doubling, and the
// --tol solve meets 1e-6 with an estimate that covers its distance from a --tol 1e-8 solve (the
// kicked map's raw floor puts 1e-9 past what the levels reach here: 6.7e-9 at their most).
TEST(MocBoundedKicks, AKickedSlidingPointConvergesAtSecondOrderOnRefinedSteps) {
  const std::vector<std::string> sets = {
      "string.left_end=-1", "string.right_end=1", "impactor.position=-0.459",
      "impactor.mass=2.771", "impactor.angle_deg=58.26", "string.support_stiffness=0",
      "run.t_max=100"};
  const si::Scene s = si::parse_scene(si::default_scene_toml(), sets, "<kick scene>");
  si::UnitScales scales;
  const si::Scene c = si::to_canonical(s, scales);
  si::characteristics::StepMap map;
  map.refine = {{1.236, 1.36, 0.004, 8}, {1.606, 1.635, 0.002, 64}};
  double t[4];
  for (int k = 0; k < 4; ++k) {
    map.dt = 1.0 / (1024 << k);  // μ = 1 in the canonical units
    t[k] = moc_run(c, map, false, false, true).end.t;
  }
  const double r1 = (t[1] - t[0]) / (t[2] - t[1]), r2 = (t[2] - t[1]) / (t[3] - t[2]);
  std::printf("kicked slide, refined steps: t* %.12f %.12f %.12f %.12f; ratios %.3f %.3f\n", t[0],
              t[1], t[2], t[3], r1, r2);
  EXPECT_NEAR(r1, 4, 0.2);
  EXPECT_NEAR(r2, 4, 0.2);

  si::SolverOptions opt;
  opt.tol = 1e-6;
  opt.first_contact_only = true;
  const auto o = MocSolver{}.solve(s, opt);
  opt.tol = 1e-8;
  const auto ref = MocSolver{}.solve(s, opt);
  const double d = std::abs(o.contact.duration - ref.contact.duration) / ref.contact.duration;
  std::printf("--tol 1e-6: t* %.12f (estimate %.2e, %s); --tol 1e-8: %.12f (%.2e); |diff| %.2e\n",
              o.contact.duration, o.accuracy.error_estimate, o.accuracy.method.c_str(),
              ref.contact.duration, ref.accuracy.error_estimate, d);
  EXPECT_LE(o.accuracy.error_estimate, 1e-6);
  EXPECT_LE(ref.accuracy.error_estimate, 1e-8);
  EXPECT_LE(ref.accuracy.error_estimate, 0.1 * o.accuracy.error_estimate);
  EXPECT_LE(d, o.accuracy.error_estimate);
  EXPECT_NE(o.accuracy.method.find("kicking the point"), std::string::npos);
}
