// Tests of the Fourier spectral solver: kink functions vs an r2c FFT, the h = 0 closed form,
// the central-impact oracle (β = 100, 1, 0.1), the default scene against moc, balance laws,
// order in M with and without the kink correction, snapshots against moc, refusals; the work and
// memory limits and hostile scenes (issue 9: SpectralLimits). Strings with fixed ends (the sine
// basis): bounded_test.cpp.
// Fixed resolutions where the --tol path would take seconds (whole suite ~3 s).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "characteristics/moc.hpp"
#include "spectral/fourier.hpp"
#include "spectral/spectral.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
using namespace si::spectral;

namespace {
si::Scene canonical(double beta, double angle_deg, double t_max = 1000) {
  return si::canonical_scene(beta, angle_deg, t_max);
}
SpectralRun run(const si::Scene& s, int M, double H) {
  SpectralSettings st;
  st.modes = M;
  st.horizon = H;
  return spectral_run(s, st);
}
}  // namespace

TEST(SpectralKink, ClosedFormMatchesR2cCoefficients) {
  const int N = 4096;
  const double L = 7.3, c = 1.234;
  std::vector<double> u(N);
  for (int j = 0; j < N; ++j) u[j] = kink_function(2, -L / 2 + j * L / N - c, L);
  const auto co = FourierGrid::get(N).analyze(u, -L / 2, L);
  for (int m : {1, 5, 40}) {
    const double k = 2 * std::numbers::pi * m / L;
    const std::complex<double> expect = std::polar(1.0, -k * c) / (-L * k * k);
    EXPECT_LT(std::abs(co[m] - expect), 5e-8) << m;  // aliasing of the sampled kink, O(L/N²)
  }
  EXPECT_LT(std::abs(co[0]), 5e-8);
  // p = 3: unit jump of the second derivative (the fronts' u_xx kinks).
  for (int j = 0; j < N; ++j) u[j] = kink_function(3, -L / 2 + j * L / N - c, L);
  const auto c3 = FourierGrid::get(N).analyze(u, -L / 2, L);
  for (int m : {1, 5, 40}) {
    const double k = 2 * std::numbers::pi * m / L;
    const std::complex<double> expect =
        std::polar(1.0, -k * c) / (L * std::pow(std::complex<double>(0, k), 3));
    EXPECT_LT(std::abs(c3[m] - expect), 1e-9) << m;
  }
  EXPECT_LT(std::abs(c3[0]), 1e-9);
}

TEST(SpectralH0, MatchesClosedForm) {
  si::Scene s = canonical(0, 30, 2.0);
  s.impactor.normal_speed *= 0.8;
  s.impactor.tangential_speed *= 0.8;
  const auto r = run(s, 1024, 2.0);
  ASSERT_FALSE(r.ended);
  const auto ex = si::validation::h0_state(s, r.end.t);
  EXPECT_NEAR(r.end.u0, ex.u0, 1e-5);
  EXPECT_NEAR(r.end.v, ex.v, 1e-5);
  EXPECT_NEAR(r.end.w, ex.w, 1e-5);
}

// The oracle test: τ* and K to 1e-6 against the Laplace inversion for β = 100, 1, 0.1.
// β = 100 and 1 through the --tol path (Richardson, with the error estimate checked too);
// β = 0.1 at a fixed M (the --tol path needs M = 16384 there, ~5 s: the force has a small
// slope at its zero, so τ* is sensitive to it).
TEST(SpectralCentral, MatchesLaplaceOracle) {
  for (double beta : {100.0, 1.0}) {
    const auto ref = si::validation::central_impact_end(beta);
    si::SolverOptions o;
    o.tol = 1e-6;
    const auto out = SpectralSolver{}.solve(canonical(beta, 0), o);
    ASSERT_TRUE(out.contact.ended);
    const double dt = out.contact.duration - ref.tau_star;
    const double dK = out.contact.restitution - ref.w_dot * ref.w_dot;
    std::printf("beta %g: tau* err %+.2e, K err %+.2e, estimate %.2e, M %lld, %.2f s\n", beta, dt,
                dK, out.accuracy.error_estimate, out.cost.resolution, out.cost.wall_seconds);
    EXPECT_LT(std::abs(dt), 1e-6) << beta;
    EXPECT_LT(std::abs(dK), 1e-6) << beta;
    // Honest: the estimate (relative to τ*) covers the measured error.
    EXPECT_LE(std::abs(dt) / ref.tau_star, out.accuracy.error_estimate) << beta;
  }
  {
    const double beta = 0.1;
    const auto ref = si::validation::central_impact_end(beta);
    const auto r = run(canonical(beta, 0), 8192, 1.15 * ref.tau_star);
    ASSERT_TRUE(r.ended);
    const double dt = r.end.t - ref.tau_star, dK = r.end.v * r.end.v - ref.w_dot * ref.w_dot;
    std::printf("beta 0.1, M 8192: tau* err %+.2e, K err %+.2e\n", dt, dK);
    EXPECT_LT(std::abs(dt), 1e-6);
    EXPECT_LT(std::abs(dK), 1e-6);
  }
}

TEST(SpectralDefault, AgreesWithMoc) {
  // Within the combined error estimates (spectral: --resolution 4096, estimate from 2048).
  const si::Scene s = si::default_scene();
  si::SolverOptions o;
  o.tol = 1e-9;
  const auto m = si::characteristics::MocSolver{}.solve(s, o);
  si::SolverOptions so;
  so.resolution = 4096;
  const auto r = SpectralSolver{}.solve(s, so);
  ASSERT_TRUE(r.contact.ended);
  const auto& c = r.contact;
  std::printf("default: tau* %.9f (moc %.9f) K %.9f (%.9f) phi* %.7f (%.7f) z* %.8f (%.8f), "
              "estimate %.2e\n",
              c.duration, m.contact.duration, c.restitution, m.contact.restitution,
              c.reflection_angle_deg, m.contact.reflection_angle_deg, c.slide, m.contact.slide,
              r.accuracy.error_estimate);
  const double est = r.accuracy.error_estimate + m.accuracy.error_estimate;
  EXPECT_LT(r.accuracy.error_estimate, 1e-5);
  EXPECT_LE(std::abs(c.duration - m.contact.duration), est * c.duration);
  EXPECT_LE(std::abs(c.restitution - m.contact.restitution), est);
  EXPECT_LE(std::abs(c.reflection_angle_deg - m.contact.reflection_angle_deg), est * 90);
  EXPECT_LE(std::abs(c.slide - m.contact.slide), est * c.duration);
  // Balance laws, within the accuracy at this resolution (measured 3.9e-7, 2.0e-7).
  EXPECT_LT(r.diagnostics.energy_drift, 1e-6);
  EXPECT_LT(r.diagnostics.wave_momentum_drift, 1e-6);
}

TEST(SpectralOrder, InModesWithTheKinkCorrection) {
  // Errors of u0 and l' at t = 2 against the h = 0 closed form (skew, 30°), M = 256 … 2048:
  // with the kink correction u0 and l' converge at third order. (Without it the scheme is
  // not stable: the contact "ends" spuriously within a few steps — spectral.hpp — so there
  // is no order to measure.)
  si::Scene s = canonical(0, 30, 2.0);
  double prev_u = 0, prev_v = 0, min_u = 99, min_v = 99;
  for (int M : {256, 512, 1024, 2048}) {
    SpectralSettings st;
    st.modes = M;
    st.horizon = 2.0;
    st.kink_correction = true;
    const auto r = spectral_run(s, st);
    ASSERT_FALSE(r.ended) << "h = 0: the contact never ends";
    const auto ex = si::validation::h0_state(s, r.end.t);
    const double eu = std::abs(r.end.u0 - ex.u0), ev = std::abs(r.end.w - ex.w);
    if (prev_u > 0) {
      const double ou = std::log2(prev_u / eu), ov = std::log2(prev_v / ev);
      std::printf("M %4d: u0 error %.2e (order %.2f), l' error %.2e (order %.2f)\n", M, eu, ou,
                  ev, ov);
      min_u = std::min(min_u, ou);
      min_v = std::min(min_v, ov);
    }
    prev_u = eu;
    prev_v = ev;
  }
  EXPECT_GT(min_u, 2.8);
  EXPECT_GT(min_v, 2.8);
}


TEST(SpectralSnapshots, AgreeWithMoc) {
  // u(x, t) on moc's grid (x = x0 − at … x0 + at, snapshot_points) at two times in contact.
  si::Scene s = si::default_scene();
  s.output.snapshot_times = {1.0, 3.0};
  s.output.snapshot_points = 101;
  SpectralSettings st;
  st.modes = 2048;
  st.horizon = 4.9;
  st.want_snapshots = true;
  const auto r = spectral_run(s, st);
  const auto m = si::characteristics::moc_run(s, 1.0 / 800, false, true);
  ASSERT_EQ(r.snapshots.size(), 2u);
  ASSERT_EQ(m.snapshots.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto &a = r.snapshots[k], &b = m.snapshots[k];
    ASSERT_EQ(a.u.size(), b.u.size());
    EXPECT_NEAR(a.t, b.t, 1e-12);
    double dmax = 0, umax = 0;
    for (std::size_t i = 0; i < a.u.size(); ++i) {
      EXPECT_NEAR(a.x[i], b.x[i], 1e-12);
      dmax = std::max(dmax, std::abs(a.u[i] - b.u[i]));
      umax = std::max(umax, std::abs(b.u[i]));
    }
    std::printf("snapshot t %.1f: max |u_spectral − u_moc| %.2e (max |u| %.2e)\n", a.t, dmax, umax);
    EXPECT_LT(dmax, 1e-5 * umax + 1e-9);
  }
}

TEST(SpectralSupport, RefusesMeasuredFailures) {
  const SpectralSolver sol;
  EXPECT_TRUE(sol.supports(canonical(1, 45)));
  EXPECT_TRUE(sol.supports(canonical(100, 30)));
  EXPECT_TRUE(sol.supports(canonical(10, 60)));
  const auto grazing = sol.supports(canonical(1, 70));
  EXPECT_FALSE(grazing);
  EXPECT_NE(grazing.reason.find("grazing"), std::string::npos);
  const auto stiff = sol.supports(canonical(100, 45));
  EXPECT_FALSE(stiff);
  EXPECT_NE(stiff.reason.find("stiff"), std::string::npos);
}

// ---- Issue 9: the work and memory predicted before the work (spectral.hpp, WORK AND MEMORY
// LIMITS), refusals at once, never a NaN. Scenes in canonical units (ρ = T = 1, m = 2: a = μ =
// 1), as the CLI gives them to the solver.
namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
// The SolverError's message of a solve, or "" if it returned.
std::string refusal(const si::Scene& s, const si::SolverOptions& o) {
  try {
    (void)SpectralSolver{}.solve(s, o);
  } catch (const si::SolverError& e) {
    return e.what();
  }
  return "";
}
bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
}  // namespace

// The contact that never ends (h = 0 on the infinite string, t_max = 100: the issue's
// `--set string.support_stiffness=0 --set run.t_max=100`, which printed nothing for minutes):
// no spurious end where the force e^{−t} has decayed to the truncation error, the levels stop
// before one that would exceed the work limit and say so, progress on stderr, and the state
// at t_max within the estimate of the closed form. (Its work limit is a quarter of the usual,
// 2.5e8 (detail.hpp kMaxWorkNeverEnding): the levels stop after the third, 8192 modes, at
// --tol 1e-6 as at 1e-4, in ~3 s, where under 1e9 a fourth level ran 11 s.)
TEST(SpectralLimits, NeverEndingContactStopsAtTheWorkLimit) {
  const si::Scene s = canonical(0, 45, 100);
  si::SolverOptions o;
  o.tol = 1e-6;
  o.progress = true;
  testing::internal::CaptureStderr();
  const auto out = SpectralSolver{}.solve(s, o);
  const std::string err = testing::internal::GetCapturedStderr();
  std::printf("h = 0, t_max 100: est %.2e, M %lld, levels %d, work %.3g, %.1f s\n[%s]\n",
              out.accuracy.error_estimate, out.cost.resolution, out.cost.levels,
              double(out.cost.work), out.cost.wall_seconds, out.accuracy.method.c_str());
  EXPECT_FALSE(out.contact.ended);
  EXPECT_DOUBLE_EQ(out.contact.duration, 100);
  EXPECT_LE(out.cost.work, 2.5e8);
  EXPECT_GE(out.cost.levels, 3);
  EXPECT_TRUE(has(out.accuracy.method, "stopped at the best level: the next level")) << out.accuracy.method;
  EXPECT_GT(out.accuracy.error_estimate, *o.tol);  // the estimate stands above --tol
  EXPECT_LT(out.accuracy.error_estimate, 1e-3);
  const auto ex = si::validation::h0_state(s, 100);
  const double est = out.accuracy.error_estimate;  // relative to V0 = 1 and V0 t* = 100
  EXPECT_LE(std::abs(out.contact.normal_velocity - ex.v), est);
  EXPECT_LE(std::abs(out.contact.tangential_velocity - ex.w), est);
  EXPECT_LE(std::abs(out.contact.slide - ex.l), est * 100);
  EXPECT_LE(std::abs(out.contact.deflection - ex.u0), est);
  // A line per level, and the stop.
  // (core's driver's wording: a line per level; the stop is in accuracy.method.)
  EXPECT_TRUE(has(err, "spectral: level 0, resolution 2048, error estimate")) << err;
  EXPECT_TRUE(has(err, "spectral: level 2, resolution 8192, error estimate")) << err;  // the last
  EXPECT_FALSE(has(err, "spectral: level 3")) << err;
}

// --resolution 2147483647 and 1000000 took 30 s before failing: refused at once, with the
// predicted work (and memory), the limit, and the largest --resolution that fits — not
// "loosen --tol".
TEST(SpectralLimits, HugeResolutionRefusedAtOnce) {
  const si::Scene s = si::default_scene();
  for (int R : {2147483647, 1000000}) {
    si::SolverOptions o;
    o.resolution = R;
    const auto t0 = std::chrono::steady_clock::now();
    const std::string why = refusal(s, o);
    const double secs = seconds_since(t0);
    std::printf("--resolution %d: %.3f s: %s\n", R, secs, why.c_str());
    EXPECT_TRUE(has(why, "spectral: --resolution " + std::to_string(R) + " needs ~")) << why;
    EXPECT_TRUE(has(why, "mode updates (work limit 1e+09)")) << why;
    EXPECT_FALSE(has(why, "--tol")) << why;
    const std::string key = "the largest --resolution that fits is ";
    ASSERT_TRUE(has(why, key)) << why;
    const long long K = std::stoll(why.substr(why.find(key) + key.size()));
    EXPECT_GT(K, 8192);  // the default scene's --tol 1e-6 runs 8192 (docs/spectral-notes.md)
    EXPECT_LT(K, 1000000);
    if (R == 2147483647) {
      EXPECT_TRUE(has(why, "GiB (memory limit 2 GiB)")) << why;
    }
  }
}

// A long contact (β = 0.003 at 30°: τ* > 600) whose first two --tol levels exceed the limit is
// refused at once with the tolerance and t_max to change; one whose coarsest level alone does
// (β = 0.001, central) is not supported, naming the t_max that would fit. Central β = 0.01 and
// 0.003 run and stop at the limit (spectral.hpp measurements; not run here: 12 s, 31 s).
TEST(SpectralLimits, LongContactsRefusedBeforeTheWork) {
  {
    // A skew point on a soft support with a long run is refused by supports(), up front.
    const si::Scene s = canonical(0.01, 45, 1e6);
    const auto sup = SpectralSolver{}.supports(s);
    std::printf("beta 0.01, 45 deg: %s\n", sup.reason.c_str());
    EXPECT_FALSE(sup);
    EXPECT_TRUE(has(sup.reason, "skew point on a soft support")) << sup.reason;
    EXPECT_TRUE(has(sup.reason, "run.t_max")) << sup.reason;
    // The same scene over a short run is supported.
    EXPECT_TRUE(SpectralSolver{}.supports(canonical(0.01, 45, 20)));
  }
  {
    const si::Scene s = canonical(0.002, 0, 1e4);
    EXPECT_TRUE(SpectralSolver{}.supports(s));
    si::SolverOptions o;
    o.tol = 1e-4;
    const auto t0 = std::chrono::steady_clock::now();
    const std::string why = refusal(s, o);
    std::printf("beta 0.002: %.3f s: %s\n", seconds_since(t0), why.c_str());
    EXPECT_TRUE(has(why, "--tol 0.0001 needs at least two levels")) << why;
    EXPECT_TRUE(has(why, "work limit 1e+09")) << why;
    EXPECT_TRUE(has(why, "run.t_max")) << why;
  }
  {
    const si::Scene s = canonical(0.001, 0, 1e4);
    const auto sup = SpectralSolver{}.supports(s);
    std::printf("beta 0.001: %s\n", sup.reason.c_str());
    EXPECT_FALSE(sup);
    EXPECT_TRUE(has(sup.reason, "the coarsest level alone")) << sup.reason;
    EXPECT_TRUE(has(sup.reason, "work limit 1e+09")) << sup.reason;
    EXPECT_TRUE(has(sup.reason, "mu fits")) << sup.reason;
    // solve() refuses it the same way (a SolverError), before any work.
    EXPECT_TRUE(has(refusal(s, si::SolverOptions{}), "the coarsest level alone"));
  }
}

// Stiff supports: the work grows like β (M ∝ √β, steps ∝ √β). Measured against analytic
// (spectral.hpp, SUPPORTED SCENES): β = 100 … 2e4 agree within the estimate (0.8 s at 100,
// 13–19 s from 1e3), β = 1e5 needs 2e9 for two levels (refused at once), 1e6 1e12 for the
// coarsest one: β > 1e4 is refused up front with the limit named. (β = 100 against the
// oracle, with its estimate: SpectralCentral.)
TEST(SpectralLimits, StiffSupportLimitNamed) {
  const SpectralSolver sol;
  EXPECT_TRUE(sol.supports(canonical(1e4, 0)));
  for (double beta : {1.01e4, 1e5, 1e6, 1e15}) {
    const auto no = sol.supports(canonical(beta, 0));
    EXPECT_FALSE(no) << beta;
    EXPECT_TRUE(has(no.reason, "is above 1e+04")) << no.reason;
  }
  // The default scene on k = 1e30: β = 1e15, refused for β first (not for the angle).
  EXPECT_TRUE(has(sol.supports(canonical(1e15, 45)).reason, "beta = h m/(2 rho a) = 1e+15"));
}

// Speeds far below a: K was 0/0 (V0 = 1e-200: every squared speed underflows). Solved in the
// linear regime and scaled back: the same τ*, K, φ* as at 1e-20 a, velocities ∝ V0.
TEST(SpectralLimits, TinySpeedNoNaN) {
  si::SolverOptions o;
  o.tol = 1e-4;
  o.record_trace = true;
  const auto tiny = SpectralSolver{}.solve(si::canonical_scene(1, 45, 1000, 1e-200), o);
  const auto ref = SpectralSolver{}.solve(si::canonical_scene(1, 45, 1000, 1e-20), o);
  const auto& c = tiny.contact;
  ASSERT_TRUE(c.ended);
  for (double x : {c.duration, c.restitution, c.reflection_angle_deg, c.normal_velocity,
                   c.tangential_velocity, c.slide, c.deflection, tiny.accuracy.error_estimate,
                   tiny.diagnostics.energy_drift, tiny.diagnostics.wave_momentum_drift})
    EXPECT_TRUE(std::isfinite(x));
  EXPECT_NEAR(c.duration, ref.contact.duration, 1e-12);
  EXPECT_NEAR(c.restitution, ref.contact.restitution, 1e-12);
  EXPECT_NEAR(c.reflection_angle_deg, ref.contact.reflection_angle_deg, 1e-9);
  EXPECT_NEAR(c.normal_velocity / 1e-200, ref.contact.normal_velocity / 1e-20, 1e-12);
  EXPECT_NEAR(c.slide / 1e-200, ref.contact.slide / 1e-20, 1e-12);
  EXPECT_NEAR(tiny.accuracy.error_estimate, ref.accuracy.error_estimate,
              1e-6 * ref.accuracy.error_estimate);
  ASSERT_FALSE(tiny.trace.empty());
  for (double e : tiny.trace.string_energy) EXPECT_TRUE(std::isfinite(e));
}

// A central impact is symmetric: l ≡ 0, and the rebound no longer amplifies rounding noise in
// l' (at v1 = 30a it reached the wave speed); it is linear in v1 at any speed.
TEST(SpectralLimits, CentralImpactLinearInSpeed) {
  si::SolverOptions o;
  o.tol = 1e-6;
  const auto one = SpectralSolver{}.solve(canonical(1, 0), o);
  for (double v : {30.0, 1e50}) {
    const auto fast = SpectralSolver{}.solve(si::canonical_scene(1, 0, 1000, v), o);
    EXPECT_NEAR(fast.contact.duration, one.contact.duration, 1e-12) << v;
    EXPECT_NEAR(fast.contact.normal_velocity / v, one.contact.normal_velocity, 1e-14) << v;
    EXPECT_EQ(fast.contact.tangential_velocity, 0.0) << v;
    EXPECT_EQ(fast.contact.slide, 0.0) << v;
  }
}

// Hostile scenes of issue 9 (default scene), as the CLI passes them in canonical units: each
// ends in a right answer or a reason. The time is printed, not asserted (speed is bench/'s to
// measure); a refusal comes from supports(), before any run.
TEST(SpectralLimits, HostileScenesAnswerOrRefuseQuickly) {
  struct Case {
    const char* what;
    si::Scene scene;
    bool solves;
  };
  const std::vector<Case> cases = {
      {"support_stiffness 1e30 (beta 1e15)", canonical(1e15, 45), false},
      {"mass 1e-6 (beta 5e-7, t_max 2e8 mu)", canonical(5e-7, 45, 2e8), false},
      {"mass 1e-17 (beta 5e-18, t_max 2e19 mu)", canonical(5e-18, 45, 2e19), false},
      {"tension 1e36 (beta 1e-18, t_max 1e20 mu, V0 1e-18 a)",
       si::canonical_scene(1e-18, 45, 1e20, 1e-18), false},
      {"t_max 1e18", canonical(1, 45, 1e18), true},
      {"h = 0, t_max 1e18", canonical(0, 45, 1e18), false},
  };
  for (const Case& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto sup = SpectralSolver{}.supports(c.scene);
    std::string result;
    if (sup) {
      si::SolverOptions o;
      o.tol = 1e-4;
      const auto out = SpectralSolver{}.solve(c.scene, o);
      EXPECT_TRUE(std::isfinite(out.contact.duration) && std::isfinite(out.contact.restitution));
      EXPECT_TRUE(out.contact.ended) << c.what;
      EXPECT_NEAR(out.contact.duration, 4.235274793, 1e-4 * 4.24) << c.what;  // moc's answer
      EXPECT_NEAR(out.contact.restitution, 0.3771598106, 1e-4) << c.what;
      result = "solved";
    } else {
      result = sup.reason;
      EXPECT_TRUE(has(sup.reason, "spectral: ")) << sup.reason;
    }
    const double secs = seconds_since(t0);
    std::printf("%s: %.3f s: %s\n", c.what, secs, result.c_str());
    EXPECT_EQ(static_cast<bool>(sup), c.solves) << c.what << ": " << result;
  }
}
