// Tests of the Fourier spectral solver: kink functions vs an r2c FFT, the h = 0 closed form,
// the central-impact oracle, the default scene against moc, balance laws, order in M.
// Fixed resolutions keep this suite quick (the --tol path reaches 1e-6 only at M ~ 3e4).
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
  si::Scene s;
  s.string.density = 1;
  s.string.tension = 1;
  s.string.support_stiffness = beta * beta;
  s.impactor.mass = 2;
  const double phi = angle_deg * std::numbers::pi / 180;
  s.impactor.normal_speed = std::cos(phi);
  s.impactor.tangential_speed = std::sin(phi);
  s.run.t_max = t_max;
  return s;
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

TEST(SpectralCentral, MatchesLaplaceOracleBeta1) {
  const auto ref = si::validation::central_impact_end(1.0);
  const auto r = run(canonical(1, 0), 2048, 4.4);
  ASSERT_TRUE(r.ended);
  std::printf("beta 1: tau* %.10f (oracle %.10f), K %.10f (oracle %.10f)\n", r.end.t,
              ref.tau_star, r.end.v * r.end.v, ref.w_dot * ref.w_dot);
  EXPECT_NEAR(r.end.t, ref.tau_star, 5e-5);
  EXPECT_NEAR(r.end.v * r.end.v, ref.w_dot * ref.w_dot, 1e-6);
}

TEST(SpectralDefault, AgreesWithMoc) {
  const si::Scene s = si::default_scene();
  si::SolverOptions o;
  o.tol = 1e-9;
  const auto m = si::characteristics::MocSolver{}.solve(s, o);
  const auto r = run(s, 2048, 4.8);
  ASSERT_TRUE(r.ended);
  const auto c = si::summarize(s, r.end, true);
  std::printf("default: tau* %.9f (moc %.9f) K %.9f (%.9f) phi* %.6f (%.6f) z* %.7f (%.7f)\n",
              c.duration, m.contact.duration, c.restitution, m.contact.restitution,
              c.reflection_angle_deg, m.contact.reflection_angle_deg, c.slide, m.contact.slide);
  EXPECT_NEAR(c.duration, m.contact.duration, 1e-4);
  EXPECT_NEAR(c.restitution, m.contact.restitution, 1e-5);
  EXPECT_NEAR(c.reflection_angle_deg, m.contact.reflection_angle_deg, 1e-3);
  EXPECT_NEAR(c.slide, m.contact.slide, 1e-4);
  // Balance laws, within the accuracy at this resolution.
  EXPECT_LT(r.energy_drift, 3e-3);
  EXPECT_LT(r.wave_momentum_drift, 2e-3);
}

TEST(SpectralOrder, SecondOrderInModesWithCorrection) {
  // Error of u0 at t = 2 (h = 0, exact) for M = 256, 512, 1024: ratios ≥ 4 ↔ order ≥ 2.
  si::Scene s = canonical(0, 0, 2.0);
  double prev = 0;
  for (int M : {256, 512, 1024}) {
    const auto r = run(s, M, 2.0);
    const double e = std::abs(r.end.u0 - si::validation::h0_state(s, r.end.t).u0);
    if (prev > 0) {
      std::printf("M %d: error %.3e, order %.2f\n", M, e, std::log2(prev / e));
      EXPECT_GT(std::log2(prev / e), 1.7);
    }
    prev = e;
  }
}

TEST(SpectralSupport, RefusesBoundedStrings) {
  si::Scene s = canonical(1, 0);
  s.string.left_end = -1;
  s.string.right_end = 1;
  const auto sup = SpectralSolver{}.supports(s);
  EXPECT_FALSE(sup);
  EXPECT_NE(sup.reason.find("bounded"), std::string::npos);
}

TEST(SpectralExplore, DISABLED_CentralConvergence) {
  for (double beta : {100.0, 1.0, 0.1}) {
    const auto ref = si::validation::central_impact_end(beta);
    std::printf("beta %g: oracle tau* %.12f K %.12f\n", beta, ref.tau_star, ref.w_dot * ref.w_dot);
    const double H = std::min(1000.0, 1.15 * ref.tau_star + 0.05);
    for (int M = 256; M <= 16384; M *= 2) {
      try {
        const auto r = run(canonical(beta, 0), M, H);
        std::printf("  M %6d dt %.2e: dtau %+.3e dK %+.3e ended %d work %lld\n", M, r.dt,
                    r.end.t - ref.tau_star, r.end.v * r.end.v - ref.w_dot * ref.w_dot, r.ended,
                    r.work);
      } catch (const std::exception& e) { std::printf("  M %d: %s\n", M, e.what()); }
    }
  }
}

TEST(SpectralExplore, DISABLED_CentralForce) {
  const double beta = 1;
  const auto ref = si::validation::central_impact_end(beta);
  const double H = 1.15 * ref.tau_star + 0.05;
  for (int M : {1024}) {
    SpectralSettings st;
    st.modes = M;
    st.horizon = H;
    st.record_trace = true;
    const auto r = spectral_run(canonical(beta, 0), st);
    const auto& tr = r.trace;
    std::printf("M %d\n", M);
    for (std::size_t i = 200; i < 260 && i + 1 < tr.t.size(); ++i) {
      const double f = si::validation::central_force(beta, tr.t[i]);
      std::printf("  t %.4f F/2 %.8f err %+.3e\n", tr.t[i], tr.contact_force[i] / 2,
                  tr.contact_force[i] / 2 - f);
    }
  }
}
