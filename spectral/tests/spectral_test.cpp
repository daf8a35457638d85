// Tests of the Fourier spectral solver: kink functions vs an r2c FFT, the h = 0 closed form,
// the central-impact oracle (β = 100, 1, 0.1), the default scene against moc, balance laws,
// order in M with and without the kink correction, snapshots against moc, refusals. Strings
// with fixed ends (the sine basis): bounded_test.cpp.
// Fixed resolutions where the --tol path would take seconds (whole suite ~3 s).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "characteristics/moc.hpp"
#include "spectral/fourier.hpp"
#include "spectral/spectral.hpp"
#include "validation/analytic.hpp"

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
