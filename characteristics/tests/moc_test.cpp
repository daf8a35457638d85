// Tests of the fitted-grid characteristic solver against exact results, balance
// laws, its declared order, and the conclusions (a)–(d) of seed 000.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "characteristics/moc.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
using si::characteristics::moc_run;
using si::characteristics::MocSolver;

namespace {

// Seed 000's canonical scene: ρ = T = 1, m = 2 (so μ = 1, t = τ), V0 = a = 1, k = β².
si::Scene canonical(double beta, double angle_deg, double t_max = 1000) {
  return si::canonical_scene(beta, angle_deg, t_max);
}

si::Outcome solve(const si::Scene& s, double tol) {
  si::SolverOptions o;
  o.tol = tol;
  return MocSolver{}.solve(s, o);
}

}  // namespace

// ---- h = 0: the closed form (physics.md, exact result 1) -----------------------------

class MocH0 : public ::testing::TestWithParam<double> {};

TEST_P(MocH0, MatchesClosedFormAtSeveralTimes) {
  const double angle = GetParam();
  for (double t : {0.5, 1.0, 2.0, 4.0}) {
    si::Scene s = canonical(0, angle, t);
    s.impactor.normal_speed *= 0.8;  // V0 < a as well, not only the figures' V0 = a
    s.impactor.tangential_speed *= 0.8;
    const auto o = solve(s, 1e-11);
    ASSERT_FALSE(o.contact.ended) << "h = 0: the contact never ends";
    const double mu = s.mass_ratio_time(), v1 = s.impactor.normal_speed;
    const double u0 = mu * v1 * (std::exp(-t / mu) - 1);
    const double w = si::validation::h0_tangential_velocity(s, t);
    EXPECT_NEAR(o.contact.deflection, u0, 1e-8 * std::abs(u0)) << "t = " << t;
    EXPECT_NEAR(o.contact.normal_velocity, -v1 * std::exp(-t / mu), 1e-8 * v1) << "t = " << t;
    if (angle != 0)
      EXPECT_NEAR(o.contact.tangential_velocity, w, 1e-8 * std::abs(w)) << "t = " << t;
    else
      EXPECT_EQ(o.contact.tangential_velocity, 0.0);
  }
}
INSTANTIATE_TEST_SUITE_P(Angles, MocH0, ::testing::Values(0.0, 30.0, 60.0));

// Grazing (issue 11): at V0 = a the slope ahead of the point grows like 2/(π/2 − φ0) and the
// point step's fixed-point map stops contracting; the bracketed step (grid.cpp,
// solve_point_bracketed) takes over. u0' and l' at t = 5 against the closed form, at every
// tolerance the measured error within the claimed estimate.
class MocGrazing : public ::testing::TestWithParam<double> {};

TEST_P(MocGrazing, MatchesClosedFormUpTo8999Degrees) {
  const double angle = GetParam(), t = 5;
  const si::Scene s = canonical(0, angle, t);
  const double v1 = s.impactor.normal_speed, V0 = s.impactor.speed();
  const double v_ref = -v1 * std::exp(-t), w_ref = si::validation::h0_tangential_velocity(s, t);
  for (double tol : {1e-4, 1e-6, 1e-8}) {
    const auto o = solve(s, tol);
    ASSERT_FALSE(o.contact.ended);
    const double ev = std::abs(o.contact.normal_velocity - v_ref) / V0;
    const double ew = std::abs(o.contact.tangential_velocity - w_ref) / V0;
    std::printf("phi0 %.2f tol %.0e: u0' error %.2e, l' error %.2e, estimate %.2e, %.4f s\n",
                angle, tol, ev, ew, o.accuracy.error_estimate, o.cost.wall_seconds);
    EXPECT_LE(std::max(ev, ew), o.accuracy.error_estimate + 1e-12) << "tol " << tol;
    EXPECT_LE(o.accuracy.error_estimate, tol) << "tol " << tol;
    EXPECT_LT(o.contact.tangential_velocity, s.string.wave_speed());
  }
}
INSTANTIATE_TEST_SUITE_P(Angles, MocGrazing, ::testing::Values(85.0, 89.0, 89.9, 89.99));

// ---- central impact on the Klein–Gordon string: the Laplace oracle ---------------------

class MocCentral : public ::testing::TestWithParam<double> {};

TEST_P(MocCentral, MatchesLaplaceOracle) {
  const double beta = GetParam();
  const si::Scene s = canonical(beta, 0);
  const auto ref = si::validation::central_impact_end(beta);
  const auto o = solve(s, 1e-9);
  ASSERT_TRUE(o.contact.ended);
  const double K_ref = ref.w_dot * ref.w_dot;
  std::printf("beta %-6g tau* moc %.12f oracle %.12f | K moc %.12f oracle %.12f | est %.1e\n",
              beta, o.contact.duration, ref.tau_star, o.contact.restitution, K_ref,
              o.accuracy.error_estimate);
  EXPECT_NEAR(o.contact.duration, ref.tau_star, 1e-7 * ref.tau_star);
  EXPECT_NEAR(o.contact.restitution, K_ref, 1e-7);
  // The error estimate is honest: not smaller than the error actually made.
  const double err = std::abs(o.contact.duration - ref.tau_star) / ref.tau_star;
  EXPECT_GE(std::max(o.accuracy.error_estimate, 1e-12), 0.5 * err);
}
INSTANTIATE_TEST_SUITE_P(Betas, MocCentral, ::testing::Values(100.0, 1.0, 0.1, 0.01));

// ---- declared order: 2, measured by halving Δt on the raw scheme ------------------------

TEST(MocOrder, SecondOrderInTimeStep) {
  const si::Scene s = canonical(1, 45, 100);  // the default scene
  const double dts[] = {1.0 / 32, 1.0 / 64, 1.0 / 128};
  double t[3], K[3], l[3];
  for (int k = 0; k < 3; ++k) {
    const auto r = moc_run(s, dts[k]);
    ASSERT_TRUE(r.ended);
    t[k] = r.end.t;
    l[k] = r.end.l;
    K[k] = r.end.v * r.end.v + r.end.w * r.end.w;
  }
  auto order = [](const double* q) { return std::log2(std::abs(q[0] - q[1]) / std::abs(q[1] - q[2])); };
  std::printf("observed order: t* %.3f, K %.3f, slide %.3f\n", order(t), order(K), order(l));
  EXPECT_GE(order(t), 1.9);
  EXPECT_GE(order(K), 1.9);
  EXPECT_GE(order(l), 1.9);
  EXPECT_LE(order(t), 2.5);  // and no better: it is a second-order scheme
}

// The expansion has no Δt³ term on an infinite string (moc.hpp, ORDER): the fit
// e(n) = c2/n² + c3/n³ + c4/n⁴ through n = 32, 64, 128, 256 steps per μ gives c3/c2 = 9e-4
// for τ* and 1.4e-3 for l' of the default scene, 6e-5 for u0'(2) of central impact (measured;
// the rest is the higher terms' share of the fit). With the exact-triangle correction used
// before: 1.67 for τ*, −0.55 for l', −0.34 for u0'(2). The fit is solved exactly, so the test
// needs no oracle.
TEST(MocOrder, NoThirdOrderTermOnAnInfiniteString) {
  const auto c3_over_c2 = [](const si::Scene& s, auto&& pick) {
    const int ns[] = {32, 64, 128, 256};
    double y[4];
    for (int k = 0; k < 4; ++k) {
      const auto r = moc_run(s, 1.0 / ns[k]);
      y[k] = pick(r);
    }
    // y = y∞ + c2 x² + c3 x³ + c4 x⁴, x = 1/n (as core/numerics/richardson.hpp, Eigen's QR).
    Eigen::Matrix4d M;
    Eigen::Vector4d rhs;
    for (int k = 0; k < 4; ++k) {
      const double x = 1.0 / ns[k];
      M.row(k) << 1, x * x, x * x * x, x * x * x * x;
      rhs(k) = y[k];
    }
    const Eigen::Vector4d c = M.colPivHouseholderQr().solve(rhs);
    std::printf("c2 = %.6f, c3 = %.2e (c3/c2 = %.1e)\n", c(1), c(2), c(2) / c(1));
    return c(2) / c(1);
  };
  const si::Scene def = canonical(1, 45, 100);
  EXPECT_LT(std::abs(c3_over_c2(def, [](const auto& r) { return r.end.t; })), 5e-3);
  EXPECT_LT(std::abs(c3_over_c2(def, [](const auto& r) { return r.end.w; })), 1e-2);
  const si::Scene central = canonical(1, 0, 2);  // the state at t = 2, in contact
  EXPECT_LT(std::abs(c3_over_c2(central, [](const auto& r) { return r.end.v; })), 1e-3);
}

TEST(MocOrder, RichardsonReachesTightTolerances) {
  const si::Scene s = canonical(1, 45, 100);
  const auto coarse = solve(s, 1e-6), fine = solve(s, 1e-10);
  const double diff = std::abs(coarse.contact.duration - fine.contact.duration) / fine.contact.duration;
  EXPECT_LT(fine.accuracy.error_estimate, 1e-10);
  EXPECT_LT(diff, 1e-6);  // the coarse result was as good as it claimed …
  EXPECT_GE(coarse.accuracy.error_estimate, 0.5 * diff);  // … and its estimate honest
}

// ---- balance laws: energy and wave momentum, conserved to the scheme's order -------------

TEST(MocBalance, EnergyAndWaveMomentumConvergeAtSecondOrder) {
  for (double angle : {0.0, 45.0, 70.0}) {
    const si::Scene s = canonical(1, angle, 100);
    const auto a = moc_run(s, 1.0 / 32), b = moc_run(s, 1.0 / 64);
    std::printf("angle %4.0f: energy drift %.2e -> %.2e, momentum drift %.2e -> %.2e\n", angle,
                a.energy_drift, b.energy_drift, a.wave_momentum_drift, b.wave_momentum_drift);
    EXPECT_LT(b.energy_drift, 1e-4);
    EXPECT_LT(b.energy_drift, a.energy_drift / 3.5);
    EXPECT_LT(b.wave_momentum_drift, 1e-4);
    if (angle != 0) {
      EXPECT_LT(b.wave_momentum_drift, a.wave_momentum_drift / 3.5);
    }
  }
}

// ---- seed 000's conclusions (a)–(d) as properties --------------------------------------

TEST(MocSeedConclusions, MonotoneInImpactAngle) {
  // (a) τ*, z* increase with φ0 at every β tested; K increases with φ0 and (b) φ* ≥ φ0
  // where the seed's figures are (β ≲ 1).
  for (double beta : {0.1, 1.0, 10.0, 100.0}) {
    const bool soft = beta <= 1;
    double prev_tau = 0, prev_z = -1, prev_K = 0;
    for (double angle : {0.0, 15.0, 30.0, 45.0, 60.0, 75.0}) {
      const si::Scene s = canonical(beta, angle);
      const auto o = solve(s, 1e-6);
      ASSERT_TRUE(o.contact.ended) << "beta " << beta << " angle " << angle;
      const auto d = si::dimensionless(s, o.contact);
      EXPECT_GT(d.tau_star, prev_tau) << "beta " << beta << " angle " << angle;
      EXPECT_GT(d.z_star, prev_z) << "beta " << beta << " angle " << angle;
      if (soft) {
        EXPECT_GT(o.contact.restitution, prev_K) << "beta " << beta << " angle " << angle;
        EXPECT_GE(o.contact.reflection_angle_deg, angle) << "beta " << beta;
      }
      prev_tau = d.tau_star;
      prev_z = d.z_star;
      prev_K = o.contact.restitution;
    }
  }
}

// Where the model of physics.md departs from the seed's conclusions: on a stiff support
// K falls with φ0 before it rises, and φ* dips just below φ0 at small angles. The
// independent Volterra solution of system (8) gives the same numbers (docs/papers.md).
TEST(MocSeedConclusions, StiffSupportDepartsFromConclusionsAandB) {
  const auto K = [](double angle) { return solve(canonical(10, angle), 1e-7).contact.restitution; };
  EXPECT_LT(K(45), K(0) - 0.03);
  EXPECT_GT(K(75), K(60));
  const auto o = solve(canonical(10, 15), 1e-7);
  EXPECT_NEAR(o.contact.reflection_angle_deg, 14.98893, 2e-4);
}

TEST(MocSeedConclusions, LimitsInSupportStiffness) {
  const double angle = 45;
  // (c) β → 0: τ* → ∞, z* → ∞, K falls, φ* → 90°.
  {
    double prev_tau = 0, prev_z = 0, prev_K = 1, prev_phi = 0;
    for (double beta : {1.0, 0.3, 0.1, 0.03}) {
      const auto o = solve(canonical(beta, angle, 1e5), 1e-5);
      ASSERT_TRUE(o.contact.ended);
      EXPECT_GT(o.contact.duration, prev_tau);
      EXPECT_GT(o.contact.slide, prev_z);
      EXPECT_LT(o.contact.restitution, prev_K);
      EXPECT_GT(o.contact.reflection_angle_deg, prev_phi);
      prev_tau = o.contact.duration;
      prev_z = o.contact.slide;
      prev_K = o.contact.restitution;
      prev_phi = o.contact.reflection_angle_deg;
    }
    EXPECT_GT(prev_tau, 30.0);
    EXPECT_GT(prev_phi, 88.0);
    // K → 0 only for the central impact. A skew point keeps sliding: K tends to the
    // h = 0 value (v*/V0)², v* the terminal tangential velocity of exact result 1.
    const double v_star = si::validation::h0_terminal_tangential_velocity(canonical(0, angle));
    EXPECT_NEAR(prev_K, v_star * v_star, 0.01);
    EXPECT_LT(solve(canonical(0.03, 0, 1e5), 1e-5).contact.restitution, 1e-3);
  }
  // (d) β → ∞: τ* → 0 (like π/√β), z* → 0, K → 1, φ* → φ0.
  {
    double prev_tau = 1e9, prev_K = 0, prev_dphi = 1e9, prev_z = 1e9;
    for (double beta : {1.0, 10.0, 100.0, 1000.0}) {
      const auto o = solve(canonical(beta, angle), 1e-7);
      ASSERT_TRUE(o.contact.ended);
      const double dphi = o.contact.reflection_angle_deg - angle;
      EXPECT_LT(o.contact.duration, prev_tau);
      EXPECT_LT(o.contact.slide, prev_z);
      EXPECT_GT(o.contact.restitution, prev_K);
      EXPECT_LT(std::abs(dphi), prev_dphi);
      prev_tau = o.contact.duration;
      prev_z = o.contact.slide;
      prev_K = o.contact.restitution;
      prev_dphi = std::abs(dphi);
      if (beta == 1000.0) {
        EXPECT_LT(o.contact.duration, 0.12);
        EXPECT_GT(o.contact.restitution, 0.998);
        EXPECT_LT(std::abs(dphi), 1e-3);
      }
    }
  }
}

TEST(MocSeedConclusions, CentralContactTimeTendsToPiOverRootBeta) {
  // Central impact, β → ∞: the point on a stiff spring, τ* → π/√β.
  const double beta = 1000;
  const auto o = solve(canonical(beta, 0), 1e-6);
  EXPECT_NEAR(o.contact.duration * std::sqrt(beta) / std::numbers::pi, 1.0, 2e-3);
  EXPECT_GT(o.contact.restitution, 0.998);
}

// ---- snapshots: the field on a time slice -------------------------------------------

TEST(MocSnapshots, FieldMatchesTheH0ClosedFormAndContinuity) {
  // h = 0: each side carries the point's deflection outwards unchanged, u(x, t) = u0(τ)
  // with a (t − τ) = |x − l(τ)| (the retarded time of x).
  si::Scene s = canonical(0, 30, 3);
  s.output.snapshot_times = {1.0, 2.5};
  s.output.snapshot_points = 41;
  const auto r = moc_run(s, 1.0 / 256, false, true);
  ASSERT_EQ(r.snapshots.size(), 2u);
  const double a = s.string.wave_speed();
  for (const auto& snap : r.snapshots) {
    ASSERT_EQ(snap.x.size(), 41u);
    const double l_t = si::validation::h0_state(s, snap.t).l;
    double worst = 0;
    for (std::size_t q = 0; q < snap.x.size(); ++q) {
      const double x = snap.x[q];
      auto miss = [&](double tau) {  // a (t − τ) − |x − l(τ)|, increasing towards τ = 0
        return a * (snap.t - tau) - std::abs(x - si::validation::h0_state(s, tau).l);
      };
      double lo = 0, hi = snap.t;
      if (miss(lo) < 0) continue;  // outside the light cone
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (miss(mid) > 0 ? lo : hi) = mid;
      }
      const double exact = si::validation::h0_state(s, 0.5 * (lo + hi)).u0;
      worst = std::max(worst, std::abs(snap.u[q] - exact));
      (void)l_t;
    }
    EXPECT_LT(worst, 2e-5) << "t = " << snap.t;
  }
}

TEST(MocSnapshots, TheFrontsAreAtRest) {
  // The slice's ends are the fronts x = +-a t, where the string has not moved yet. At these
  // times (t = 2.8333333333333335 = 5 x 51/90 is one of scripts/figures.sh's) the last point's
  // x, computed as xa + (xb - xa) q/(n - 1), once rounded past a t and read -0.64.
  si::Scene s = canonical(1, 45, 100);
  s.output.snapshot_times = {2.8333333333333335, 2.6111111111111112, 2.0};
  s.output.snapshot_points = 201;
  const auto r = moc_run(s, 1.0 / 64, false, true);
  ASSERT_EQ(r.snapshots.size(), 3u);
  const double a = s.string.wave_speed();
  for (const auto& snap : r.snapshots) {
    EXPECT_LE(snap.x.back(), a * snap.t) << "t = " << snap.t;
    EXPECT_EQ(snap.u.front(), 0.0) << "t = " << snap.t;
    EXPECT_EQ(snap.u.back(), 0.0) << "t = " << snap.t;
  }
}

TEST(MocSnapshots, AfterSeparationTheStringCarriesTheEnergyThePointLost) {
  si::Scene s = canonical(1, 45, 100);
  const double t = 6.0, d = 0.02;  // after t* ≈ 4.24: the string rings on alone
  s.output.snapshot_times = {t - d, t - d / 2, t, t + d / 2, t + d};
  s.output.snapshot_points = 2401;
  const auto r = moc_run(s, 1.0 / 512, false, true);
  ASSERT_TRUE(r.ended);
  ASSERT_EQ(r.snapshots.size(), 5u);
  // E_string = ∫ ½(ρ u_t² + T u_x² + k u²) dx on the slice t, u_t by central differences
  // between neighbouring slices. Kinks (the fronts, where |u_x| ≈ 2.4, and the ones the
  // contact left) make that error O(δ): two spacings, extrapolated, remove it.
  auto at = [](const si::Snapshot& sn, double x) {  // linear interpolation, 0 outside
    if (x <= sn.x.front() || x >= sn.x.back()) return 0.0;
    const double h = sn.x[1] - sn.x[0];
    const std::size_t q = static_cast<std::size_t>((x - sn.x.front()) / h);
    const double f = (x - sn.x[q]) / h;
    return (1 - f) * sn.u[q] + f * sn.u[q + 1];
  };
  const auto& now = r.snapshots[2];
  const double rho = s.string.density, T = s.string.tension, k = s.string.support_stiffness;
  const double dx = now.x[1] - now.x[0];
  auto energy = [&](const si::Snapshot& before, const si::Snapshot& after, double delta) {
    double e = 0;
    for (std::size_t q = 0; q + 1 < now.x.size(); ++q) {
      const double xm = 0.5 * (now.x[q] + now.x[q + 1]);
      const double ux = (now.u[q + 1] - now.u[q]) / dx, um = 0.5 * (now.u[q] + now.u[q + 1]);
      const double ut = (at(after, xm) - at(before, xm)) / (2 * delta);
      e += 0.5 * (rho * ut * ut + T * ux * ux + k * um * um) * dx;
    }
    return e;
  };
  const double e_wide = energy(r.snapshots[0], r.snapshots[4], d);
  const double e_narrow = energy(r.snapshots[1], r.snapshots[3], d / 2);
  const double e = 2 * e_narrow - e_wide;
  const double lost = si::initial_energy(s) - si::point_energy(s, r.end);
  std::printf("string energy on the slice t = %g: %.6f (δ = %g: %.6f, δ/2: %.6f); the point lost %.6f\n",
              t, e, d, e_wide, e_narrow, lost);
  // What is left (0.3% here) is the O(δ²) of the difference quotients at the kinks.
  EXPECT_NEAR(e, lost, 5e-3 * lost);
}

// ---- it says so when it cannot --------------------------------------------------------

TEST(MocSupport, RefusesSlidingAtTheWaveSpeedWithAReason) {
  si::Scene s = canonical(1, 45);
  s.impactor.form = si::VelocityForm::Components;
  s.impactor.tangential_speed = s.string.wave_speed();
  const auto sup = MocSolver{}.supports(s);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("wave speed"), std::string::npos);
}
