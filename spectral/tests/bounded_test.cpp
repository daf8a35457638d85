// Tests of the spectral solver on strings with fixed ends (the sine basis, bounded.cpp): the
// DST-I against closed-form sine coefficients, the bounded central oracle (physics.md, Exact
// results 3) at β = 0.5 … 10, the order in M, snapshots against the d'Alembert solution, an
// off-centre skew impact on a support (energy balance, self-convergence), a semi-infinite
// string, and the refusals; the work limits and hostile scenes of issue 9 (SpectralBoundedLimits).
// Whole file ~6 s on the 2-core development machine (Release).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "spectral/fourier.hpp"
#include "spectral/spectral.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
using namespace si::spectral;

namespace {

// Seed 001's canonical scene (as validation/exact/tests/analytic_test.cpp): ρ = 1, T = 1, ends at
// ±1, point at 0, V = 1 along the normal, m = 2β; then t = τ and u0'/V = K.
si::Scene bounded_canonical(double beta, double t_max = 1e4) {
  si::Scene s = si::canonical_scene(0, 0, t_max);
  s.impactor.mass = 2 * beta;
  s.string.left_end = -1;
  s.string.right_end = 1;
  return s;
}

// Off-centre and skew on a support: [−1, 1.5], x0 = 0.2, β = 1, 30° (one arrival, from the
// nearer right end, before the contact ends at t* ≈ 2.915).
si::Scene off_centre_scene() {
  si::Scene s = si::canonical_scene(1, 30, 1e3);
  s.string.left_end = -1;
  s.string.right_end = 1.5;
  s.impactor.position = 0.2;
  return s;
}

SpectralRun run(const si::Scene& s, int M, bool trace = false) {
  SpectralSettings st;
  st.modes = M;
  st.record_trace = trace;
  return spectral_run(s, st);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(SpectralBoundedSine, DstMatchesClosedFormCoefficients) {
  // The tent with a unit slope jump at Y on [0, D], zero at the ends: b_m = −2 sin(k_m Y)/(D k_m²).
  const int n = 4095;
  const double D = 2.7, Y = 1.1;
  std::vector<double> u(n);
  for (int j = 1; j <= n; ++j) {
    const double y = j * D / (n + 1);
    u[j - 1] = y < Y ? y * (Y - D) / D : Y * (y - D) / D;
  }
  const SineGrid& grid = SineGrid::get(n);
  const std::vector<double> b = grid.analyze(u);
  for (int m : {1, 2, 7, 40}) {
    const double k = std::numbers::pi * m / D;
    EXPECT_NEAR(b[m - 1], -2 * std::sin(k * Y) / (D * k * k), 2e-7) << m;  // aliasing, O(D/n²)
  }
  const std::vector<double> back = grid.synthesize(b);
  for (int j = 0; j < n; j += 97) EXPECT_NEAR(back[j], u[j], 1e-13) << j;
}

// The oracle: τ3 and K = u0'(t3)/V against the method of steps, β = 0.5 … 10, through
// the --tol path (Richardson in 1/M). Both compared absolutely (τ3 ≥ 2 and K ≈ 0.6 … 0.96,
// so relative and absolute differ by less than 5×); required 1e-5, asked for at tol 1e-7.
TEST(SpectralBounded, CentralMatchesMethodOfSteps) {
  for (double beta : {0.5, 1.0, 2.0, 5.0, 10.0}) {
    const auto ref = si::validation::bounded_central_end(beta);
    si::SolverOptions o;
    o.tol = 1e-7;
    const auto out = SpectralSolver{}.solve(bounded_canonical(beta), o);
    ASSERT_TRUE(out.contact.ended) << beta;
    const double K = out.contact.normal_velocity;  // V = 1
    const double dtau = out.contact.duration - ref.tau3, dK = K - ref.K;
    std::printf("beta %4.1f: tau3 %.12f (err %+.2e) K %.12f (err %+.2e) estimate %.2e, M %lld, "
                "%d levels, %.2f s, energy drift %.1e\n",
                beta, out.contact.duration, dtau, K, dK, out.accuracy.error_estimate,
                out.cost.resolution, out.cost.levels, out.cost.wall_seconds,
                out.diagnostics.energy_drift);
    EXPECT_LT(std::abs(dtau), 1e-5) << beta;
    EXPECT_LT(std::abs(dK), 1e-5) << beta;
    // Tighter, as measured (errors ≤ 5e-9), and honest: the estimate covers the error.
    EXPECT_LT(std::abs(dtau), 1e-7) << beta;
    EXPECT_LT(std::abs(dK), 1e-7) << beta;
    EXPECT_LE(std::abs(dtau) / ref.tau3, out.accuracy.error_estimate) << beta;
    EXPECT_LT(out.accuracy.error_estimate, 1e-7) << beta;
    // The summary's restitution is the energy ratio (u0'/V)² (v2 = 0).
    EXPECT_NEAR(out.contact.restitution, K * K, 1e-14) << beta;
    EXPECT_EQ(out.cost.path, "sine-kink-subtracted");
    EXPECT_LT(out.diagnostics.energy_drift, 1e-6) << beta;
    EXPECT_TRUE(out.contacts.empty());  // only the first contact is simulated
  }
}

// The order in M, measured on K at β = 1 (one arrival of the reflected fronts, at τ = 2, before
// the end at τ3 = 3.07): M = 128 … 1024, errors 8.7e-8, 1.06e-8, 1.28e-9, 1.60e-10 (orders
// 3.04, 3.05, 3.00). τ3 converges faster here (its error is below 1e-9 from M = 256).
TEST(SpectralBounded, ThirdOrderInModes) {
  const double beta = 1;
  const auto ref = si::validation::bounded_central_end(beta);
  double prev = 0, lo = 99, hi = 0;
  for (int M : {128, 256, 512, 1024}) {
    const auto t0 = std::chrono::steady_clock::now();
    const SpectralRun r = run(bounded_canonical(beta), M);
    ASSERT_TRUE(r.ended);
    EXPECT_EQ(r.events, 1);
    const double eK = std::abs(r.end.v - ref.K), et = std::abs(r.end.t - ref.tau3);
    if (prev > 0) {
      const double order = std::log2(prev / eK);
      lo = std::min(lo, order);
      hi = std::max(hi, order);
      std::printf("M %4d: K error %.2e (order %.2f), tau3 error %.2e, %.3f s\n", M, eK, order, et,
                  seconds_since(t0));
    }
    prev = eK;
  }
  EXPECT_GT(lo, 2.8);
  EXPECT_LT(hi, 3.3);
}

// u(x, t) against the exact solution of the h = 0 central case: on 0 ≤ x ≤ 1,
// u = f(t − x) − f(t + x − 2), f(τ) = Σ_{n≥0} u0(τ − 2n) (u0 = 0 before the impact), and
// u(−x) = u(x). Before the ends are reached, after, and after the reflections' arrival (τ = 2).
TEST(SpectralBounded, SnapshotsMatchDAlembert) {
  const double beta = 1;
  si::Scene s = bounded_canonical(beta);
  s.output.snapshot_times = {0.7, 1.5, 2.5};
  s.output.snapshot_points = 101;
  SpectralSettings st;
  st.modes = 1024;
  st.want_snapshots = true;
  const SpectralRun r = spectral_run(s, st);
  ASSERT_EQ(r.snapshots.size(), 3u);
  auto f = [&](double tau) {
    double sum = 0;
    for (double t = tau; t > 0; t -= 2) sum += si::validation::bounded_central(beta, t).w;
    return sum;
  };
  for (const auto& snap : r.snapshots) {
    ASSERT_EQ(snap.u.size(), 101u);
    const double reach = std::min(1.0, snap.t);
    EXPECT_NEAR(snap.x.front(), -reach, 1e-14);
    EXPECT_NEAR(snap.x.back(), reach, 1e-14);
    double dmax = 0, umax = 0;
    for (std::size_t i = 0; i < snap.u.size(); ++i) {
      const double x = std::abs(snap.x[i]);
      const double exact = f(snap.t - x) - f(snap.t + x - 2);
      dmax = std::max(dmax, std::abs(snap.u[i] - exact));
      umax = std::max(umax, std::abs(exact));
    }
    std::printf("snapshot t %.1f: max |u - exact| %.2e (max |u| %.2e)\n", snap.t, dmax, umax);
    EXPECT_LT(dmax, 1e-7 * umax);
  }
}

// Off-centre, skew, on a support: runs, conserves energy (a real bound: measured 5.5e-5,
// 9.5e-6, 1.7e-6 at M = 512, 1024, 2048, falling ~6× per doubling), and converges in itself:
// M = 1024 against M = 2048, measured 6.7e-8 (u0'), 1.6e-7 (l'), 4.5e-7 (τ*; the force rings
// after the arrival at M⁻³ and crosses zero with a small slope). Against moc at --tol 1e-9
// (not used here: t* = 2.9151354512, u0' = 0.5492235914, l' = −0.1142745652) M = 2048 is
// within 1.4e-7 (τ*), 7.6e-9 (u0'), 1.9e-8 (l').
TEST(SpectralBounded, OffCentreSkewOnSupport) {
  const si::Scene s = off_centre_scene();
  const SpectralRun a = run(s, 512), b = run(s, 1024), c = run(s, 2048);
  for (const SpectralRun* r : {&a, &b, &c}) {
    ASSERT_TRUE(r->ended);
    EXPECT_EQ(r->events, 1);
    EXPECT_TRUE(std::isfinite(r->end.t) && std::isfinite(r->end.v) && std::isfinite(r->end.w));
  }
  std::printf("off-centre: t* %.9f %.9f %.9f, u0' %.9f %.9f %.9f, l' %.9f %.9f %.9f, energy "
              "drift %.2e %.2e %.2e\n",
              a.end.t, b.end.t, c.end.t, a.end.v, b.end.v, c.end.v, a.end.w, b.end.w, c.end.w,
              a.energy_drift, b.energy_drift, c.energy_drift);
  EXPECT_LT(b.energy_drift, 2e-5);
  EXPECT_LT(c.energy_drift, 4e-6);
  EXPECT_LT(c.energy_drift, b.energy_drift / 3);
  EXPECT_LT(std::abs(b.end.v - c.end.v), 1e-6);
  EXPECT_LT(std::abs(b.end.w - c.end.w), 1e-6);
  EXPECT_LT(std::abs(b.end.t - c.end.t), 5e-6);
  // Physically sensible: it leaves with a positive normal velocity, slowed along the string.
  EXPECT_GT(c.end.v, 0.5);
  EXPECT_LT(c.end.w, 0.0);
}

// A semi-infinite string (left end only) through a virtual right end: on a stiff support
// (β = 10) the contact ends (τ* = 1.018) before the reflection from x = −1.5 returns (τ = 3),
// so it is the infinite-string oracle; with a soft one the reflection matters, and the virtual
// end must not: the same as a real far end at x = 12 (no reflection from it before t = 22).
TEST(SpectralBounded, SemiInfinite) {
  {
    const double beta = 10;
    si::Scene s = si::canonical_scene(beta, 0, 1000);
    s.string.left_end = -1.5;
    const auto ref = si::validation::central_impact_end(beta);
    si::SolverOptions o;
    o.tol = 1e-7;
    const auto out = SpectralSolver{}.solve(s, o);
    ASSERT_TRUE(out.contact.ended);
    EXPECT_EQ(out.cost.path, "sine-kink-subtracted-virtual-end");
    EXPECT_NEAR(out.contact.duration, ref.tau_star, 1e-6);
    EXPECT_NEAR(out.contact.normal_velocity, ref.w_dot, 1e-6);
  }
  {
    si::Scene s = si::canonical_scene(0.5, 20, 1000);
    s.string.left_end = -1;
    si::SolverOptions o;
    o.tol = 1e-6;
    const auto semi = SpectralSolver{}.solve(s, o);
    s.string.right_end = 12;
    const auto far = SpectralSolver{}.solve(s, o);
    ASSERT_TRUE(semi.contact.ended && far.contact.ended);
    std::printf("semi-infinite: t* %.9f (far end: %.9f), u0' %.9f (%.9f), estimates %.1e %.1e, "
                "%.2f s %.2f s\n",
                semi.contact.duration, far.contact.duration, semi.contact.normal_velocity,
                far.contact.normal_velocity, semi.accuracy.error_estimate,
                far.accuracy.error_estimate, semi.cost.wall_seconds, far.cost.wall_seconds);
    const double est = semi.accuracy.error_estimate + far.accuracy.error_estimate;
    EXPECT_LE(std::abs(semi.contact.duration - far.contact.duration), est * semi.contact.duration);
    EXPECT_LE(std::abs(semi.contact.normal_velocity - far.contact.normal_velocity), est);
    EXPECT_LE(std::abs(semi.contact.tangential_velocity - far.contact.tangential_velocity), est);
  }
}

// Near the critical ratio β1 (the force reaches zero exactly at the second arrival, τ = 4)
// the answer jumps: just below the contact ends before τ = 4, just above it goes on to 4.58.
// The force just before the arrival decides, and its error is largest there (O(M⁻²)): the
// levels are refined until its sign is settled (at β1 + 1e-7, M ≤ 512 all agreed on τ = 4
// before this rule; measured 29 s there, 0.1 and 0.5 s at ∓1e-5).
TEST(SpectralBounded, CriticalRatioBranches) {
  const double beta1 = 1.7283321887616;  // validation/exact/tests/analytic_test.cpp
  for (double beta : {beta1 - 1e-5, beta1 + 1e-5}) {
    const auto ref = si::validation::bounded_central_end(beta);
    si::SolverOptions o;
    o.tol = 1e-7;
    const auto out = SpectralSolver{}.solve(bounded_canonical(beta), o);
    std::printf("beta1 %+.0e: tau3 %.10f (exact %.10f) K %.10f (exact %.10f), M %lld, %.2f s\n",
                beta - beta1, out.contact.duration, ref.tau3, out.contact.normal_velocity, ref.K,
                out.cost.resolution, out.cost.wall_seconds);
    EXPECT_EQ(out.contact.duration < 4, beta < beta1);
    EXPECT_NEAR(out.contact.duration, ref.tau3, 1e-6);
    EXPECT_NEAR(out.contact.normal_velocity, ref.K, 1e-6);
  }
}

TEST(SpectralBounded, ResolutionPathAndSupport) {
  const SpectralSolver sol;
  EXPECT_TRUE(sol.supports(bounded_canonical(1)));
  si::Scene semi = si::canonical_scene(1, 30);
  semi.string.right_end = 3;
  EXPECT_TRUE(sol.supports(semi));
  si::Scene grazing = off_centre_scene();
  grazing.impactor.normal_speed = 0.3;
  grazing.impactor.tangential_speed = 0.95;
  const auto no = sol.supports(grazing);
  EXPECT_FALSE(no);
  EXPECT_NE(no.reason.find("grazing"), std::string::npos);
  si::SolverOptions o;
  o.resolution = 512;
  const auto out = sol.solve(bounded_canonical(2), o);
  const auto ref = si::validation::bounded_central_end(2);
  ASSERT_TRUE(out.contact.ended);
  EXPECT_EQ(out.cost.resolution, 512);
  EXPECT_NEAR(out.contact.duration, ref.tau3, 1e-7);
  EXPECT_GT(out.accuracy.error_estimate, 0);
  EXPECT_LT(out.accuracy.error_estimate, 1e-6);
}

// Never a NaN, never a hang: a point driven into a near end stops with a SolverError.
TEST(SpectralBounded, FailsWithAReason) {
  si::Scene s = si::canonical_scene(0, 60, 100);
  s.string.left_end = -1;
  s.string.right_end = 0.05;
  try {
    (void)run(s, 256);
    ADD_FAILURE() << "expected a SolverError";
  } catch (const si::SolverError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("spectral:"), std::string::npos) << what;
  }
}

// ---- Issue 9 on strings with fixed ends (spectral.hpp, WORK AND MEMORY LIMITS): refusals
// before the work, hostile scenes answered or refused in seconds, never a NaN. Scenes in the
// canonical units the CLI passes (ρ = T = 1, m = 2: a = μ = 1, x from the impact point).
namespace {
bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
}  // namespace

TEST(SpectralBoundedLimits, HugeResolutionRefusedAtOnce) {
  for (int R : {2147483647, 1000000}) {
    si::SolverOptions o;
    o.resolution = R;
    const auto t0 = std::chrono::steady_clock::now();
    std::string why;
    try {
      (void)SpectralSolver{}.solve(bounded_canonical(1), o);
    } catch (const si::SolverError& e) {
      why = e.what();
    }
    std::printf("bounded --resolution %d: %.3f s: %s\n", R, seconds_since(t0), why.c_str());
    EXPECT_TRUE(has(why, "spectral: --resolution " + std::to_string(R) + " needs ~")) << why;
    EXPECT_TRUE(has(why, "the largest --resolution that fits is ")) << why;
    EXPECT_FALSE(has(why, "--tol")) << why;
  }
}

// The reproducers on scenes/bounded_canonical.toml (β = m/(2ρL) = 1, τ3 = 3.0677, K = 0.6876):
// density 1e9 ran 50 s before failing; each now answers or refuses in well under 5 s.
TEST(SpectralBoundedLimits, HostileScenesAnswerOrRefuseQuickly) {
  const auto ref = si::validation::bounded_central_end(1);
  struct Case {
    const char* what;
    si::Scene scene;
    const char* refusal;  // nullptr: solved, the canonical numbers
  };
  std::vector<Case> cases;
  {  // density 1e9: a = μ = 3.16e-5, aμ = 1e-9: ends at ±1e9 aμ, t_max 3.16e6 μ, V0 = 3.16e4 a
    si::Scene s = bounded_canonical(1, 100 / std::sqrt(1e-9));
    s.string.left_end = -1e9;
    s.string.right_end = 1e9;
    s.impactor.normal_speed = 1 / std::sqrt(1e-9);
    cases.push_back({"density 1e9", s, "no run.t_max makes it fit"});
  }
  {  // mass 1e-6: aμ = μ = 5e-7: ends at ±2e6 aμ, t_max 2e8 μ
    si::Scene s = bounded_canonical(1, 2e8);
    s.string.left_end = -2e6;
    s.string.right_end = 2e6;
    cases.push_back({"mass 1e-6", s, "the coarsest level alone"});
  }
  {  // support_stiffness 1e30: β = h m/(2ρa) = 1e15
    si::Scene s = bounded_canonical(1);
    s.string.support_stiffness = 1e30;
    cases.push_back({"support_stiffness 1e30", s, "is above 1e+04"});
  }
  {  // tension 1e36: a = 1e18, μ = 1e-18, aμ = 1: the same string, t_max 1e20 μ, V0 = 1e-18 a
    si::Scene s = bounded_canonical(1, 1e20);
    s.impactor.normal_speed = 1e-18;
    cases.push_back({"tension 1e36", s, nullptr});
  }
  cases.push_back({"t_max 1e18", bounded_canonical(1, 1e18), nullptr});
  for (const Case& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto sup = SpectralSolver{}.supports(c.scene);
    std::string result = sup.reason;
    if (c.refusal) {
      EXPECT_FALSE(sup) << c.what;
      EXPECT_TRUE(has(sup.reason, c.refusal)) << c.what << ": " << sup.reason;
    } else {
      ASSERT_TRUE(sup) << c.what << ": " << sup.reason;
      si::SolverOptions o;
      o.tol = 1e-6;
      const auto out = SpectralSolver{}.solve(c.scene, o);
      const double V = c.scene.impactor.normal_speed;
      ASSERT_TRUE(out.contact.ended) << c.what;
      EXPECT_NEAR(out.contact.duration, ref.tau3, 1e-6) << c.what;
      EXPECT_NEAR(out.contact.normal_velocity / V, ref.K, 1e-6) << c.what;
      EXPECT_EQ(out.contact.slide, 0.0) << c.what;  // central in the middle: l ≡ 0
      EXPECT_LT(out.accuracy.error_estimate, 1e-6) << c.what;
      result = "solved, tau3 " + std::to_string(out.contact.duration);
    }
    const double secs = seconds_since(t0);
    std::printf("bounded %s: %.3f s: %s\n", c.what, secs, result.c_str());
  }
}

// V0 = 1e-200 a: no NaN (K was 0/0); the numbers of the linear limit, scaled. Off-centre and
// skew, so that the slide is not zero by symmetry; the off-centre scene shifted to x0 = 0, as
// the CLI's canonical units put it (the slide is l(t*) − x0: at x0 = 0.2 a slide of 1e-20
// would be lost to the rounding of l).
TEST(SpectralBoundedLimits, TinySpeedNoNaN) {
  si::Scene s = off_centre_scene();
  s.string.left_end = *s.string.left_end - s.impactor.position;
  s.string.right_end = *s.string.right_end - s.impactor.position;
  s.impactor.position = 0;
  si::SolverOptions o;
  o.tol = 1e-4;
  const auto ref = SpectralSolver{}.solve(s, o);
  s.impactor.normal_speed *= 1e-200;
  s.impactor.tangential_speed *= 1e-200;
  const auto tiny = SpectralSolver{}.solve(s, o);
  ASSERT_TRUE(tiny.contact.ended);
  EXPECT_TRUE(std::isfinite(tiny.contact.restitution));
  EXPECT_TRUE(std::isfinite(tiny.diagnostics.energy_drift));
  // Linear at 1e-200: not the numbers of V0 = a (the nonlinear terms are ~V0/a), so compared
  // with the linear limit computed at 1e-20 a.
  s.impactor.normal_speed *= 1e180;
  s.impactor.tangential_speed *= 1e180;
  const auto lin = SpectralSolver{}.solve(s, o);
  EXPECT_NEAR(tiny.contact.duration, lin.contact.duration, 1e-12);
  EXPECT_NEAR(tiny.contact.restitution, lin.contact.restitution, 1e-12);
  EXPECT_NEAR(tiny.contact.normal_velocity * 1e200, lin.contact.normal_velocity * 1e20, 1e-12);
  EXPECT_NEAR(tiny.contact.slide * 1e200, lin.contact.slide * 1e20, 1e-12);
  EXPECT_GT(tiny.contact.slide * 1e200, 0.1);  // v2 t* = 0.5 × 2.9 at first order
  EXPECT_GT(std::abs(ref.contact.duration - lin.contact.duration), 1e-6);  // nonlinear at a
}

// --progress: a line per level from the shared driver, on the sine basis too.
TEST(SpectralBoundedLimits, ProgressLines) {
  si::SolverOptions o;
  o.tol = 1e-6;
  o.progress = true;
  testing::internal::CaptureStderr();
  const auto out = SpectralSolver{}.solve(bounded_canonical(1), o);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_TRUE(out.contact.ended);
  EXPECT_TRUE(has(err, "spectral: level 0, ")) << err;
  EXPECT_TRUE(has(err, "error estimate")) << err;
  EXPECT_TRUE(has(err, " in all)")) << err;  // the work so far
  // The last level too: its error estimate is the one reported.
  char last[64];
  std::snprintf(last, sizeof last, "error estimate %.2e", out.accuracy.error_estimate);
  EXPECT_TRUE(has(err, last)) << err;
}
