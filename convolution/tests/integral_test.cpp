// convolution/tests/integral_test.cpp — the convolution-integral solver against the exact
// references (h = 0 closed form, central Laplace oracle), its measured order, the fast
// path against the direct quadrature, the reconstructed field, and its guards.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <array>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_load.hpp"
#include "convolution/integral.hpp"
#include "convolution/mass_ends.hpp"
#include "characteristics/moc.hpp"

namespace si = stringimpact;
using namespace stringimpact::convolution;
using namespace stringimpact::validation;

namespace {

constexpr double pi = std::numbers::pi;

// Canonical units: ρ = T = 1, m = 2, so a = 1, μ = 1 and t = τ, l = z.
si::Scene canonical(double beta, double phi_deg, double V0 = 1, double t_max = 1e4) {
  return si::canonical_scene(beta, phi_deg, t_max, V0);
}

si::SolverOptions tol_opt(double tol) {
  si::SolverOptions o;
  o.tol = tol;
  return o;
}

// h = 0, canonical units (μ = 1): u(x, t) = u0(τ) = v1 expm1(−τ) at the retarded time τ,
// t − τ = |x − l(τ)| (g(τ) = (t − τ) − |x − l(τ)| decreases: bisection on the exact l);
// 0 outside the light cone.
double h0_field_exact(const si::Scene& s, double x, double t) {
  if (t - std::abs(x - h0_state(s, 0).l) <= 0) return 0.0;
  double lo = 0, hi = t;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double g = (t - mid) - std::abs(x - h0_state(s, mid).l);
    (g > 0 ? lo : hi) = mid;
  }
  return s.impactor.normal_speed * std::expm1(-0.5 * (lo + hi));
}

// The default scene's reference (moc at tol 1e-12; see the issue).
constexpr double kTauRef = 4.2352747928, kKRef = 0.3771598105, kZRef = 2.176435,
                 kPhiRef = 57.8539;

}  // namespace

TEST(Integral, RefusesBoundedStringsAndSonicSliding) {
  si::Scene s = canonical(1, 45);
  s.string.left_end = -1;
  const si::Support sup = IntegralSolver{}.supports(s);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("image sources"), std::string::npos) << sup.reason;
  si::Scene t = canonical(1, 45);
  t.impactor.tangential_speed = 1.0;
  EXPECT_FALSE(IntegralSolver{}.supports(t).ok);
  EXPECT_THROW(IntegralSolver{}.solve(s, tol_opt(1e-6)), si::SolverError);
}

TEST(Integral, ChoosesThePathTheSceneRequires) {
  EXPECT_EQ(choose_path(canonical(1, 0)), IntegralPath::FastConvolution);
  EXPECT_EQ(choose_path(canonical(1, 30)), IntegralPath::DirectQuadrature);
  EXPECT_EQ(choose_path(canonical(0, 30)), IntegralPath::H0Ode);
  EXPECT_EQ(IntegralSolver{}.solve(canonical(1, 0), tol_opt(1e-6)).cost.path, "fast-convolution");
  EXPECT_EQ(IntegralSolver{}.solve(canonical(1, 30), tol_opt(1e-6)).cost.path,
            "direct-quadrature");
  EXPECT_EQ(IntegralSolver{}.solve(canonical(0, 30, 1, 5), tol_opt(1e-6)).cost.path, "h0-ode");
  // A forced fast path on a skew scene is an error, not a silent wrong answer.
  EXPECT_THROW(integral_run(canonical(1, 30), 0.01, IntegralPath::FastConvolution),
               si::SolverError);
}

// h = 0: the Odeint path, and (independently) the direct quadrature with l coupled,
// against the closed form, to 1e-8.
TEST(Integral, H0MatchesClosedForm) {
  for (double phi : {0.0, 30.0, 60.0}) {
    const si::Scene s = canonical(0, phi, 0.9, 5.0);
    const si::PointState ex = h0_state(s, 5.0);
    for (IntegralPath path : {IntegralPath::H0Ode, IntegralPath::DirectQuadrature}) {
      const si::Outcome o = IntegralSolver{path}.solve(s, tol_opt(1e-11));
      SCOPED_TRACE(std::string(path_name(path)) + " phi=" + std::to_string(phi));
      EXPECT_FALSE(o.contact.ended);
      EXPECT_NEAR(o.contact.normal_velocity, ex.v, 1e-8);
      EXPECT_NEAR(o.contact.tangential_velocity, ex.w, 1e-8);
      EXPECT_NEAR(o.contact.slide, ex.l, 1e-8);
      EXPECT_NEAR(o.contact.deflection, ex.u0, 1e-8);
      // Balance from the reconstructed field, on the finest (unextrapolated) level: at
      // rounding for the exact path, O(Δt²) for the quadrature.
      const double bound = path == IntegralPath::H0Ode ? 1e-8 : 1e-4;
      EXPECT_LT(o.diagnostics.energy_drift, bound);
      EXPECT_LT(o.diagnostics.wave_momentum_drift, bound);
    }
  }
}

// h = 0 run far past the force's decay (issue 26's edge: run.t_max = 1e300 took 6.8 s and
// reported an energy drift of 1.5e294, its balance taken on a history of t_max/2e5 a node):
// the balance is the one at 40 μ, where the force is e^(-40) of its start, so it equals a
// run to 40 μ's and stays at rounding; the state is the closed form's at t_max.
TEST(Integral, H0BalanceFarPastTheForcesDecayIsAtRounding) {
  for (double phi : {0.0, 45.0}) {
    si::Scene s = canonical(0, phi, 0.9, 1e300);
    const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-6));
    s.run.t_max = 40 * s.time_unit();
    const si::Outcome at40 = IntegralSolver{}.solve(s, tol_opt(1e-6));
    SCOPED_TRACE("phi=" + std::to_string(phi));
    EXPECT_FALSE(o.contact.ended);
    EXPECT_LT(o.diagnostics.energy_drift, 1e-8);
    EXPECT_LT(o.diagnostics.wave_momentum_drift, 1e-8);
    EXPECT_NEAR(o.diagnostics.energy_drift, at40.diagnostics.energy_drift, 1e-12);
    EXPECT_EQ(o.contact.normal_velocity, 0.0);  // -v1 e^(-t/mu), underflowed
    EXPECT_NEAR(o.contact.tangential_velocity, at40.contact.tangential_velocity, 1e-12);
  }
}

// Central impact: the Laplace oracle, τ* and K = w'(τ*)², to 1e-8; the error estimate
// is honest (not below the true error).
class IntegralCentral : public ::testing::TestWithParam<double> {};
TEST_P(IntegralCentral, MatchesLaplaceOracle) {
  const double beta = GetParam();
  const CentralEnd ref = central_impact_end(beta);
  const si::Outcome o = IntegralSolver{}.solve(canonical(beta, 0), tol_opt(1e-10));
  EXPECT_EQ(o.cost.path, "fast-convolution");
  ASSERT_TRUE(o.contact.ended);
  const double K = ref.w_dot * ref.w_dot;
  EXPECT_NEAR(o.contact.duration / ref.tau_star, 1.0, 1e-8);
  EXPECT_NEAR(o.contact.restitution, K, 1e-8);
  const double err = o.accuracy.error_estimate;
  EXPECT_LE(std::abs(o.contact.duration - ref.tau_star) / ref.tau_star, std::max(err, 1e-12));
  EXPECT_LE(std::abs(o.contact.restitution - K), 3 * std::max(err, 1e-12));
  // And at a loose tolerance, where the estimate matters.
  const si::Outcome l = IntegralSolver{}.solve(canonical(beta, 0), tol_opt(1e-5));
  EXPECT_LE(std::abs(l.contact.duration - ref.tau_star) / ref.tau_star, l.accuracy.error_estimate);
  EXPECT_LE(std::abs(l.contact.restitution - K), 3 * l.accuracy.error_estimate);
}
INSTANTIATE_TEST_SUITE_P(Betas, IntegralCentral, ::testing::Values(100.0, 1.0, 0.1, 0.01));

TEST(Integral, DefaultSceneMatchesMocReference) {
  const si::Scene s = si::default_scene();
  const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-8));
  EXPECT_EQ(o.cost.path, "direct-quadrature");
  ASSERT_TRUE(o.contact.ended);
  const double mu = s.mass_ratio_time();
  EXPECT_NEAR(o.contact.duration / mu, kTauRef, 1e-7);
  EXPECT_NEAR(o.contact.restitution, kKRef, 1e-7);
  EXPECT_NEAR(o.contact.slide * 2 * s.string.density / s.impactor.mass, kZRef, 1e-6);
  EXPECT_NEAR(o.contact.reflection_angle_deg, kPhiRef, 1e-4);
  // Honest at every tolerance (the reference is good to 1e-10).
  for (double tol : {1e-4, 1e-6, 1e-8}) {
    const si::Outcome q = IntegralSolver{}.solve(s, tol_opt(tol));
    EXPECT_LE(std::abs(q.contact.duration / mu - kTauRef) / kTauRef,
              q.accuracy.error_estimate + 2e-11)
        << "tol " << tol;
  }
  // The balance laws, from the reconstructed field: not a made-up zero, and small.
  EXPECT_GT(o.diagnostics.energy_drift, 0);
  EXPECT_LT(o.diagnostics.energy_drift, 1e-4);
  EXPECT_LT(o.diagnostics.wave_momentum_drift, 1e-4);
}

// The trapezoidal scheme is second order; one Richardson step gives fourth. Measured on
// the skew (direct) and central (fast) paths against tight references.
TEST(Integral, MeasuredOrder) {
  struct Case {
    si::Scene scene;
    double tau_ref;
  };
  const si::Scene skew = canonical(1, 45);
  const double tau_skew = IntegralSolver{}.solve(skew, tol_opt(1e-12)).contact.duration;
  const std::vector<Case> cases = {{skew, tau_skew},
                                   {canonical(1, 0), central_impact_end(1.0).tau_star}};
  for (const Case& c : cases) {
    std::vector<double> tau;
    std::vector<int> nper = {8, 16, 32, 64, 128};
    for (int n : nper) tau.push_back(integral_run(c.scene, 1.0 / n).end.t);
    std::ostringstream msg;
    for (std::size_t k = 0; k + 1 < tau.size(); ++k) {
      const double p2 = std::log2(std::abs(tau[k] - c.tau_ref) / std::abs(tau[k + 1] - c.tau_ref));
      msg << "N=" << nper[k + 1] << " order " << p2 << "; ";
      EXPECT_GT(p2, 1.9) << msg.str();
    }
    std::vector<double> r1;  // one Richardson step (exponent 2)
    for (std::size_t k = 0; k + 1 < tau.size(); ++k) r1.push_back((4 * tau[k + 1] - tau[k]) / 3);
    for (std::size_t k = 0; k + 2 < r1.size(); ++k) {
      const double p4 = std::log2(std::abs(r1[k] - c.tau_ref) / std::abs(r1[k + 1] - c.tau_ref));
      msg << "extrapolated N=" << nper[k + 2] << " order " << p4 << "; ";
      EXPECT_GT(p4, 3.8) << msg.str();
    }
    std::printf("[order] %s\n", msg.str().c_str());
  }
}

// Central impact: the FFT path and the O(N²) quadrature solve the same discrete equations.
TEST(Integral, FastPathEqualsDirectQuadrature) {
  for (double beta : {0.3, 1.0, 10.0}) {
    const si::Scene s = canonical(beta, 0);
    const double dt = 1.0 / (16 * std::max(1.0, beta));
    const IntegralRun fast = integral_run(s, dt, IntegralPath::FastConvolution);
    const IntegralRun direct = integral_run(s, dt, IntegralPath::DirectQuadrature);
    ASSERT_EQ(fast.f.size(), direct.f.size());
    double fmax = 0, dmax = 0;
    for (std::size_t n = 0; n < fast.f.size(); ++n) {
      fmax = std::max(fmax, std::abs(direct.f[n]));
      dmax = std::max(dmax, std::abs(fast.f[n] - direct.f[n]));
    }
    EXPECT_LT(dmax, 1e-12 * fmax) << "beta " << beta;
    EXPECT_NEAR(fast.end.t, direct.end.t, 1e-12 * direct.end.t);
    EXPECT_NEAR(fast.end.v, direct.end.v, 1e-13);
    // Extrapolated answers: equal within rounding plus their quadrature error estimates.
    const si::Outcome a = IntegralSolver{IntegralPath::FastConvolution}.solve(s, tol_opt(1e-9));
    const si::Outcome b = IntegralSolver{IntegralPath::DirectQuadrature}.solve(s, tol_opt(1e-9));
    EXPECT_NEAR(a.contact.duration, b.contact.duration,
                (a.accuracy.error_estimate + b.accuracy.error_estimate) * a.contact.duration +
                    1e-12);
  }
}

// u(x, t) from eq. (4) against the h = 0 closed form: u = u0(τ±) with
// t − τ± = ±(x − l(τ±))/a, l from the exact reduced law.
TEST(Integral, FieldMatchesH0ClosedForm) {
  const si::Scene s = canonical(0, 40, 0.9, 3.0);
  si::SolverOptions opt = tol_opt(1e-10);
  opt.record_trace = true;  // the snapshots come with the trace (the driver's recorder)
  si::Scene snap_scene = s;
  snap_scene.output.snapshot_times = {2.0};
  snap_scene.output.snapshot_points = 11;
  const si::Outcome o = IntegralSolver{}.solve(snap_scene, opt);
  ASSERT_EQ(o.snapshots.size(), 1u);
  ASSERT_EQ(o.snapshots[0].x.size(), 11u);
  const IntegralRun run = integral_run(s, 1.0 / 64, IntegralPath::H0Ode);
  const double t = 2.0;
  for (double x : {-1.7, -0.9, -0.2, 0.4, 1.1, 1.6, 2.4})
    EXPECT_NEAR(reconstruct_field(s, run, x, t).u, h0_field_exact(s, x, t), 1e-9) << "x = " << x;
  // Outside the light cone the string is at rest.
  EXPECT_EQ(reconstruct_field(s, run, 2.5, 2.0).u, 0.0);
  EXPECT_EQ(o.snapshots[0].u.front(), 0.0);
}

// h = 0 with t_max far past the force's decay (the history kept for the trace then has
// t_max/2e5 a node, coarser than μ): the snapshots still match the closed form, before and
// after kH0BalanceSpan μ, as they do at a short t_max.
TEST(Integral, H0SnapshotsFarPastTheForcesDecayMatchTheClosedForm) {
  for (const double t_max : {3.0, 1e4, 1e6}) {
    si::Scene s = canonical(0, 40, 0.9, t_max);
    s.output.snapshot_times = t_max > 60 ? std::vector<double>{2.0, 60.0}
                                         : std::vector<double>{2.0};
    s.output.snapshot_points = 9;
    si::SolverOptions opt = tol_opt(1e-10);
    opt.record_trace = true;
    const si::Outcome o = IntegralSolver{}.solve(s, opt);
    ASSERT_EQ(o.snapshots.size(), s.output.snapshot_times.size());
    for (const si::Snapshot& snap : o.snapshots)
      for (std::size_t i = 0; i < snap.x.size(); ++i)
        EXPECT_NEAR(snap.u[i], h0_field_exact(s, snap.x[i], snap.t), 1e-9)
            << "t_max = " << t_max << ", t = " << snap.t << ", x = " << snap.x[i];
  }
}

// h > 0, skew: the field at the point equals the point (continuity, which the solver
// imposes through the differentiated equation only), and the snapshot is finite.
TEST(Integral, FieldIsContinuousAtThePoint) {
  const si::Scene s = canonical(1, 45, 1, 100);
  const IntegralRun run = integral_run(s, 1.0 / 128);
  for (double t : {0.5, 1.5, 3.0, 4.0}) {
    const int n = static_cast<int>(std::lround(t * 128));
    const double u = reconstruct_field(s, run, run.l[n], t).u;
    EXPECT_NEAR(u, run.u0[n], 2e-5) << "t = " << t;
  }
  si::Scene snap = s;
  snap.output.snapshot_times = {1.0, 6.0};  // 6 > t*: the string rings freely
  snap.output.snapshot_points = 41;
  si::SolverOptions with_field = tol_opt(1e-6);
  with_field.record_trace = true;  // the snapshots come with the trace (the driver's recorder)
  const si::Outcome o = IntegralSolver{}.solve(snap, with_field);
  ASSERT_EQ(o.snapshots.size(), 2u);
  for (const auto& sn : o.snapshots)
    for (double u : sn.u) EXPECT_TRUE(std::isfinite(u));
}

// Drifts come from the reconstructed field and fall like Δt² on the finest level.
TEST(Integral, BalanceDriftsConvergeAtSecondOrder) {
  const si::Scene s = canonical(1, 45, 1, 100);
  si::SolverOptions a, b;
  a.resolution = 64;
  b.resolution = 128;
  const si::Outcome oa = IntegralSolver{}.solve(s, a), ob = IntegralSolver{}.solve(s, b);
  const double re = oa.diagnostics.energy_drift / ob.diagnostics.energy_drift;
  const double rp = oa.diagnostics.wave_momentum_drift / ob.diagnostics.wave_momentum_drift;
  EXPECT_GT(re, 3.5);
  EXPECT_LT(re, 4.5);
  EXPECT_GT(rp, 3.5);
  EXPECT_LT(rp, 4.5);
}

// The balance is computed to the run's accuracy (issue 11): the drift of a --tol solve is
// each level's residual extrapolated like the answer (over at most three of its levels), so
// it is within 10x the answer's own error estimate or a tenth of --tol, whichever is larger
// (the rate estimate can sit far below --tol: at beta = 1, phi0 = 45 the estimate is 2.4e-10,
// the drift 2.2e-8), at an angle and on a long soft-support contact (beta = 1e-4, t* = 1.8e4
// mu) where the first-order field quadrature gave 1.2e-4 and 0.96.
TEST(Integral, BalanceDriftIsWithinTheRunsAccuracy) {
  const std::vector<si::Scene> scenes = {si::default_scene(), canonical(1e-4, 0, 1, 1e6)};
  for (const si::Scene& s : scenes) {
    const double tol = 1e-6;
    const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(tol));
    ASSERT_TRUE(o.contact.ended);
    const double est = std::max(o.accuracy.error_estimate, 1e-2 * tol);
    std::printf("[balance] beta %g phi0 %g: energy drift %.2e, wave-momentum drift %.2e, "
                "estimate %.2e\n",
                s.beta(), s.impactor.angle_deg(), o.diagnostics.energy_drift,
                o.diagnostics.wave_momentum_drift, est);
    EXPECT_GT(o.diagnostics.energy_drift, 0);
    EXPECT_LE(o.diagnostics.energy_drift, 10 * est) << "beta " << s.beta();
    EXPECT_LE(o.diagnostics.wave_momentum_drift, 10 * est) << "beta " << s.beta();
  }
}

// After the contact the string rings freely: its energy and wave momentum, integrated from
// the field (the characteristics from the end point and the free middle), stay constant up
// to the history's own O(dt^2) (the nodal l' is the trapezoid's, not the derivative of the
// interpolated l that eq. (4) differentiates): measured 2.7e-6 at dt = 1/64, 1.7e-7 at 1/256.
TEST(Integral, StringBalanceIsConservedAfterContact) {
  double prev_e = 0, prev_p = 0;
  for (double dt : {1.0 / 64, 1.0 / 256}) {
    const si::Scene s = si::default_scene();
    const IntegralRun run = integral_run(s, dt);
    ASSERT_TRUE(run.ended);
    const StringBalance at = string_balance(s, run, run.end.t, 1e-11);
    const StringBalance later = string_balance(s, run, run.end.t + 2.5, 1e-11);
    EXPECT_TRUE(at.converged && later.converged);
    EXPECT_GT(at.energy, 0.5);  // K = 0.377: most of the energy is in the string
    const double de = std::abs(later.energy - at.energy) / at.energy;
    const double dp = std::abs(later.momentum - at.momentum) / std::abs(at.momentum);
    std::printf("[free] dt %g: energy change %.2e, momentum change %.2e\n", dt, de, dp);
    EXPECT_LT(de, 1e-5);
    EXPECT_LT(dp, 1e-5);
    if (prev_e > 0) {  // second order: 16x for dt / 4
      EXPECT_LT(de, prev_e / 10);
      EXPECT_LT(dp, prev_p / 10);
    }
    prev_e = de;
    prev_p = dp;
  }
}

TEST(Integral, TraceIsConsistent) {
  si::SolverOptions opt = tol_opt(1e-6);
  opt.record_trace = true;
  const si::Scene s = canonical(1, 45, 1, 100);
  const si::Outcome o = IntegralSolver{}.solve(s, opt);
  const si::Trace& tr = o.trace;
  ASSERT_GT(tr.t.size(), 10u);
  for (std::size_t k = 1; k < tr.t.size(); ++k) EXPECT_GT(tr.t[k], tr.t[k - 1]);
  EXPECT_EQ(tr.contact_force.back(), 0.0);
  // The trace is the finest level's (not extrapolated): its end is within O(Δt²).
  EXPECT_NEAR(tr.t.back(), o.contact.duration, 1e-3);
  EXPECT_NEAR(tr.contact_force.front(), 2 * s.impactor.normal_speed, 1e-14);  // m u0''(0) = 2ρa v1
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    EXPECT_NEAR(tr.string_energy[k] + tr.point_energy[k], 1.0, 1e-14);
    EXPECT_TRUE(std::isfinite(tr.u0[k]) && std::isfinite(tr.l[k]));
  }
}

TEST(Integral, WorkLimitIsAnErrorNotAHang) {
  IntegralSolver small;
  small.discretisation.max_work = 200'000;
  // --tol past what the limit allows: the levels stop at the best one and say why (issue 11;
  // until then a SolverError), with an estimate that is finite and above the tolerance.
  const si::Outcome best = small.solve(si::default_scene(), tol_opt(1e-12));
  EXPECT_NE(best.accuracy.method.find("stopped at the best level"), std::string::npos)
      << best.accuracy.method;
  EXPECT_NE(best.accuracy.method.find("over the limit"), std::string::npos);
  EXPECT_TRUE(std::isfinite(best.accuracy.error_estimate));
  EXPECT_GT(best.accuracy.error_estimate, 1e-12);
  EXPECT_LE(best.cost.work, small.discretisation.max_work);
  si::SolverOptions huge;
  huge.resolution = 1'000'000;
  EXPECT_THROW(small.solve(si::default_scene(), huge), si::SolverError);
  EXPECT_THROW(small.solve(canonical(0.01, 0), huge), si::SolverError);  // fast path too
  EXPECT_THROW(integral_run(si::default_scene(), 0.0), si::SolverError);
}

// A skew contact on a soft support (beta = 1e-3, phi0 = 45 and 85 deg: the contact lasts
// ~2e3 mu) whose third level is over the limit is refused before any level runs, with the
// prediction and the limit; the levels below it took ~9 s before (issue 11).
namespace {
// The solve of `s` at --tol 1e-6 is refused before it starts, with every one of `says` in the
// message.
void expect_refused_up_front(const si::Scene& s, std::initializer_list<const char*> says) {
  try {
    IntegralSolver{}.solve(s, tol_opt(1e-6));
    ADD_FAILURE() << "phi0 " << s.impactor.angle_deg() << ": solved, expected a refusal";
  } catch (const si::SolverError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("refused before starting"), std::string::npos) << m;
    for (const char* w : says) EXPECT_NE(m.find(w), std::string::npos) << w << " in: " << m;
  }
}
}  // namespace

TEST(Integral, RefusesAnOverLimitSkewSolveUpFront) {
  for (double phi : {45.0, 85.0})
    expect_refused_up_front(canonical(1e-3, phi, 1, 1e6),
                            {"the limit is 1e+09", "kernel evaluations"});
  // What it can do still runs: the default scene, and beta = 1e-2 at 45 deg (t* = 212 mu).
  EXPECT_TRUE(IntegralSolver{}.solve(si::default_scene(), tol_opt(1e-6)).contact.ended);
}

// A nearly grazing start on a soft support (beta = 1e-2, phi0 = 85 and 89.99 deg): the levels
// stay pre-asymptotic up to ~3/theta steps per mu (theta = pi/2 - phi0 here), and the level
// at twice that is over the limit a level, so the solve is refused before its levels, not
// after 1.8-6.1 s of them (issue 11). The same angle where that level fits still answers
// (beta = 1 at 85 deg).
TEST(Integral, RefusesANearlyGrazingSolveItCannotResolveUpFront) {
  for (double phi : {85.0, 89.99})
    expect_refused_up_front(canonical(1e-2, phi, 1, 1e9),
                            {"nearly grazing", "over the 4e+08 a level"});
  // (Its answer against moc: CrossCheck.IntegralAnswersAGrazingStartItCanResolveLikeMoc.)
  const si::Outcome o = IntegralSolver{}.solve(canonical(1, 85, 1, 1e9), tol_opt(1e-6));
  EXPECT_TRUE(o.contact.ended);
  EXPECT_LE(o.accuracy.error_estimate, 1e-6);
}

// ---- the compliant head ([contact] law = "hertz", integral.hpp COMPLIANT HEAD) -----------

namespace {
si::Scene with_head(si::Scene s, double K, double p, double alpha = 0) {
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = K;
  s.contact.exponent = p;
  s.contact.damping = alpha;
  return s;
}
}  // namespace

// A linear spring on the h = 0 string is a damped oscillator (canonical: m = 2, 2ρa = 2):
// ζ = √(2K)/4, t* = π/ω_d, u0'(t*) = v1 e^(−ζπ/√(1−ζ²)), u0(t*) = −μ v1 (1 + that).
TEST(IntegralCompliant, LinearSpringOnTheH0StringIsTheDampedOscillator) {
  const si::Scene s = with_head(canonical(0, 0, 1, 40), 0.5, 1);
  EXPECT_EQ(choose_path(s), IntegralPath::Compliant);
  const double zeta = std::sqrt(2 * 0.5) / 4, w0 = std::sqrt(0.5 / 2);
  const double wd = w0 * std::sqrt(1 - zeta * zeta), E = std::exp(-zeta * pi / std::sqrt(1 - zeta * zeta));
  const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-10));
  ASSERT_TRUE(o.contact.ended);
  const double err = std::max({std::abs(o.contact.duration - pi / wd) / (pi / wd),
                               std::abs(o.contact.normal_velocity - E),
                               std::abs(o.contact.deflection + (1 + E))});
  EXPECT_LT(err, 1e-10);
  EXPECT_LE(err, o.accuracy.error_estimate + 1e-13) << "the estimate understates";
  EXPECT_EQ(o.cost.path, "compliant-quadrature");
  // The largest compression of the oscillator: δ = (v1/ω_d) e^(−ζω0 t) sin(ω_d t).
  const double tm = std::atan2(wd, zeta * w0) / wd;
  const double dmax = std::exp(-zeta * w0 * tm) * std::sin(wd * tm) / wd;
  ASSERT_TRUE(o.contact.max_compression);
  EXPECT_NEAR(*o.contact.max_compression, dmax, 1e-6 * dmax);
  EXPECT_EQ(*o.contact.energy_lost, 0.0);
}

// ζ ≥ 1: the critically damped spring never lets go.
TEST(IntegralCompliant, CriticallyDampedSpringNeverEnds) {
  const si::Scene s = with_head(canonical(0, 0, 1, 20), 8, 1);
  ASSERT_TRUE(s.contact_never_ends());
  const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-6));
  EXPECT_FALSE(o.contact.ended);
  EXPECT_NEAR(o.contact.duration, 20.0, 1e-12);
}

// Integer exponents keep the trapezoid's even-power expansion: step halving divides the error by
// 4 (p = 2, skew on a support, where the history sums and the slide are all at work).
TEST(IntegralCompliant, MeasuredOrderIsTwoForAnIntegerExponent) {
  const si::Scene s = with_head(canonical(1, 45, 1, 100), 100, 2);
  const IntegralRun ref = integral_run(s, 1.0 / 2048);
  std::vector<double> err;
  for (int n : {64, 128, 256}) err.push_back(std::abs(integral_run(s, 1.0 / n).end.t - ref.end.t));
  for (std::size_t i = 1; i < err.size(); ++i) {
    const double order = std::log2(err[i - 1] / err[i]);
    EXPECT_NEAR(order, 2.0, 0.1) << "n = " << (64 << i);
  }
}

// The energy balance with the head's potential and the damping's loss, on the default scene's
// skew impact with a support; the loss is reported, and absent without damping.
TEST(IntegralCompliant, EnergyBalanceCountsTheHeadAndItsDamping) {
  for (double alpha : {0.0, 0.5}) {
    const si::Scene s = with_head(si::default_scene(), 100, 1.5, alpha);
    const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-7));
    ASSERT_TRUE(o.contact.ended);
    EXPECT_LT(o.diagnostics.energy_drift, std::max(100 * o.accuracy.error_estimate, 1e-8))
        << "alpha = " << alpha;
    EXPECT_LT(o.diagnostics.wave_momentum_drift, std::max(100 * o.accuracy.error_estimate, 1e-8));
    ASSERT_TRUE(o.contact.energy_lost);
    if (alpha == 0)
      EXPECT_EQ(*o.contact.energy_lost, 0.0);
    else
      EXPECT_GT(*o.contact.energy_lost, 1e-3 * si::initial_energy(s));
    EXPECT_GT(*o.contact.max_force, 0.0);
  }
}

// K → ∞ is the rigid contact: a linear spring's t* approaches the exact rigid one like 1/K.
TEST(IntegralCompliant, RigidLimitIsApproachedLikeOneOverK) {
  const si::Scene rigid = canonical(1, 0, 1, 100);
  const double t_rigid = central_impact_end(1).tau_star;
  std::vector<double> d;
  for (double K : {1e2, 1e3}) {
    const si::Outcome o = IntegralSolver{}.solve(with_head(rigid, K, 1), tol_opt(1e-9));
    d.push_back(std::abs(o.contact.duration - t_rigid));
    EXPECT_LT(o.accuracy.error_estimate, 1e-3 * d.back());
  }
  EXPECT_NEAR(std::log10(d[0] / d[1]), 1.0, 0.05);
}

// The trace of a compliant run has the compression column, zero at both ends of the contact.
TEST(IntegralCompliant, TraceHasTheCompression) {
  si::SolverOptions opt = tol_opt(1e-5);
  opt.record_trace = true;
  const si::Outcome o = IntegralSolver{}.solve(with_head(si::default_scene(), 100, 1.5), opt);
  const si::Trace& tr = o.trace;
  ASSERT_EQ(tr.compression.size(), tr.t.size());
  EXPECT_EQ(tr.compression.front(), 0.0);
  EXPECT_EQ(tr.compression.back(), 0.0);
  double dmax = 0;
  for (double d : tr.compression) dmax = std::max(dmax, d);
  EXPECT_NEAR(dmax, *o.contact.max_compression, 1e-3 * dmax);
}

// ---- moving loads (integral.hpp, MOVING LOADS) -----------------------------------------

namespace {

// A rigid mass on the prescribed path l = v t in canonical units (ρ = T = 1, m = 2: μ = 1),
// the force P towards the string, the normal speed v1.
si::Scene moving_mass(double beta, double v, double P, double v1, bool hold, double t_max) {
  si::Scene s = canonical(beta, 0, 1, t_max);
  s.impactor.normal_speed = v1;
  s.impactor.tangential_speed = v;
  s.impactor.form = si::VelocityForm::Components;
  s.impactor.path = si::PathKind::Prescribed;
  s.impactor.force = P;
  s.contact.hold = hold;
  return s;
}

// A massless force P on l = v t over a string ρ = T = 1 with the support k.
si::Scene moving_force(double k, double v, double P, double t_max) {
  si::Scene s = moving_mass(0, v, P, 0, false, t_max);
  s.string.support_stiffness = k;
  s.impactor.mass = 0;
  return s;
}

// The driver's relative error of the summary (core/numerics/levels.hpp, summary_scales).
double summary_error(const si::Scene& s, const si::Outcome& o, double t, double v, double u0) {
  const double V = s.speed_scale(), tu = s.time_unit(), ts = std::max(t, 1e-3 * tu);
  return std::max({std::abs(o.contact.duration - t) / ts,
                   std::abs(o.contact.normal_velocity - v) / V,
                   std::abs(o.contact.deflection - u0) / (V * tu)});
}

}  // namespace

TEST(IntegralMoving, ChoosesTheMovingPaths) {
  EXPECT_EQ(choose_path(moving_mass(1, 0.5, 1, 1, true, 5)), IntegralPath::MovingLoad);
  EXPECT_EQ(choose_path(moving_mass(0, 0.5, 1, 0, false, 5)), IntegralPath::MovingLoad);
  EXPECT_EQ(choose_path(moving_force(1, 0.5, 1, 5)), IntegralPath::MovingForce);
  EXPECT_EQ(IntegralSolver{}.solve(moving_mass(1, 0.5, 1, 1, true, 5), tol_opt(1e-6)).cost.path,
            "moving-load-convolution");
  EXPECT_TRUE(IntegralSolver::traits().moving_load);
  // A moving load on a path that ignores it is an error, and the moving paths need one.
  EXPECT_THROW(integral_run(moving_mass(1, 0.5, 1, 1, true, 5), 0.01,
                            IntegralPath::FastConvolution),
               si::SolverError);
  EXPECT_THROW(integral_run(canonical(1, 0), 0.01, IntegralPath::MovingLoad), si::SolverError);
}

TEST(IntegralMoving, RefusesWhatItDoesNotModel) {
  const auto refused = [](const si::Scene& s, const std::string& why) {
    const si::Support sup = IntegralSolver{}.supports(s);
    EXPECT_FALSE(sup.ok);
    EXPECT_NE(sup.reason.find(why), std::string::npos) << sup.reason;
    EXPECT_THROW(IntegralSolver{}.solve(s, tol_opt(1e-6)), si::SolverError);
  };
  si::Scene hertz = moving_mass(1, 0.5, 1, 1, false, 5);
  hertz.contact.law = si::ContactLaw::Hertz;
  hertz.contact.stiffness = 100;
  refused(hertz, "non-integer exponent");  // p = 1.5, no hold
  si::Scene free_skew = moving_mass(1, 0.5, 1, 1, false, 5);
  free_skew.impactor.path = si::PathKind::Free;
  refused(free_skew, "free skew path");
  refused(moving_force(1, 1.5, 1, 5), "above the wave speed");
  refused(moving_mass(1, -1.2, 1, 1, false, 5), "above the wave speed");
  // On a string with ends: the massless force is answered (the image sources, below); a mass
  // (held or not) and a head are refused with the reason.
  // A mass is answered up to the time it reaches an end (IntegralMassEnds.*); a head is refused.
  si::Scene ends = moving_mass(1, 0.5, 1, 1, false, 5);
  ends.string.right_end = 3;
  EXPECT_TRUE(IntegralSolver{}.supports(ends).ok);
  ends.contact.law = si::ContactLaw::Hertz;
  ends.contact.stiffness = 100;
  refused(ends, "compliant head under a moving load on a string with ends");
  si::Scene ends_force = moving_force(1, 0.5, 1, 5);
  ends_force.string.right_end = 3;
  EXPECT_TRUE(IntegralSolver{}.supports(ends_force).ok);
  // A free central point under a force stays at x0 by symmetry: the prescribed one.
  si::Scene free_central = moving_mass(1, 0, 1, 1, false, 5);
  free_central.impactor.path = si::PathKind::Free;
  EXPECT_TRUE(IntegralSolver{}.supports(free_central).ok);
}

// P = 0, lift-off: under a guide at speed v the kernel is J0(hγ(t − s)), so the impact is
// exactly the central impact with β γ (the Laplace oracle), and its error estimate is honest.
TEST(IntegralMoving, GuidedImpactIsTheCentralImpactWithBetaGamma) {
  for (double v : {0.2, 0.5, 0.9})
    for (double beta : {0.1, 1.0, 10.0}) {
      const double gamma = std::sqrt(1 - v * v);
      const si::Scene s = moving_mass(beta, v, 0, 1, false, 1e4);
      const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-8));
      const CentralEnd ref = central_impact_end(beta * gamma);
      SCOPED_TRACE("v=" + std::to_string(v) + " beta=" + std::to_string(beta));
      ASSERT_TRUE(o.contact.ended);
      EXPECT_EQ(o.contact.end_reason, "force_zero");
      EXPECT_EQ(o.cost.path, "moving-load-convolution");
      const double err = std::max(std::abs(o.contact.duration - ref.tau_star) / ref.tau_star,
                                  std::abs(o.contact.normal_velocity - ref.w_dot) / s.speed_scale());
      EXPECT_LE(err, o.accuracy.error_estimate + 1e-11);
      EXPECT_LE(o.accuracy.error_estimate, 1e-8);
      EXPECT_NEAR(o.contact.tangential_velocity, v, 1e-15);
      EXPECT_NEAR(o.contact.slide, v * o.contact.duration, 1e-12 * o.contact.duration);
      EXPECT_NEAR(*o.contact.min_force, 0, 1e-9);
      EXPECT_GE(*o.contact.max_force, 2.0 - 1e-9);  // 2ρa v1 at the impact, or above it
      EXPECT_FALSE(o.contact.steady_state_deflection.has_value());  // P = 0
    }
}

// h = 0: u0' = −Pμ/m + (−v1 + Pμ/m) e^{−t/μ} exactly, whatever v (held or not: F > 0).
TEST(IntegralMoving, WeightedMassWithoutSupportIsTheClosedForm) {
  for (double v1 : {0.0, 1.0})
    for (bool hold : {false, true}) {
      const double P = 1, t = 5, c = P * 1 / 2.0;  // Pμ/m, μ = 1, m = 2
      const si::Scene s = moving_mass(0, 0.5, P, v1, hold, t);
      const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-10));
      SCOPED_TRACE("v1=" + std::to_string(v1) + " hold=" + std::to_string(hold));
      EXPECT_FALSE(o.contact.ended);
      EXPECT_EQ(o.contact.end_reason, "t_max");
      const double e = std::exp(-t);
      const double v = -c + (-v1 + c) * e, u0 = -c * t + (-v1 + c) * (1 - e);
      EXPECT_LE(summary_error(s, o, t, v, u0), o.accuracy.error_estimate + 1e-13);
      EXPECT_NEAR(o.contact.normal_velocity, v, 1e-9);
      EXPECT_NEAR(o.contact.deflection, u0, 1e-9);
      EXPECT_NEAR(*o.contact.max_deflection, u0, 1e-9);  // u0 decreases
      EXPECT_FALSE(std::isnan(o.contact.restitution));
    }
}

// P > 0 on the Klein–Gordon string, held: against analytic's reduction 5b (the central
// impact with β γ driven by v1 and by P, Laplace inversion), the estimate honest.
TEST(IntegralMoving, WeightedHeldMassMatchesTheLaplaceReduction) {
  for (double v : {0.2, 0.5, 0.9})
    for (double beta : {0.1, 1.0, 10.0}) {
      const si::Scene s = moving_mass(beta, v, 1, 1, true, 10);
      const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-8));
      const si::Outcome ref = AnalyticSolver{}.solve(s, tol_opt(1e-12));
      SCOPED_TRACE("v=" + std::to_string(v) + " beta=" + std::to_string(beta));
      EXPECT_FALSE(o.contact.ended);
      EXPECT_EQ(o.contact.end_reason, "t_max");
      EXPECT_LE(summary_error(s, o, ref.contact.duration, ref.contact.normal_velocity,
                              ref.contact.deflection),
                o.accuracy.error_estimate + ref.accuracy.error_estimate + 1e-12);
      ASSERT_TRUE(o.contact.max_force && ref.contact.max_force);
      // analytic's extremes are its scan's nodes refined by a parabola (O(Δτ³), Δτ ≤ 0.1
      // min(1, 1/βγ)): measured within 1.6e-6 of these in the force, 5e-7 relative in the
      // deflection (which moves by that much between t_max = 10 and 20; these do not) (on the degree-7 interpolant, then
      // extrapolated over the levels), which agree with --tol 1e-11's to 1e-11.
      const double tol_f = 3e-6 * std::max(1.0, *ref.contact.max_force);
      EXPECT_NEAR(*o.contact.max_force, *ref.contact.max_force, tol_f);
      EXPECT_NEAR(*o.contact.min_force, *ref.contact.min_force, tol_f);
      EXPECT_NEAR(*o.contact.max_deflection, *ref.contact.max_deflection,
                  1e-6 * std::abs(*ref.contact.max_deflection));
      ASSERT_TRUE(o.contact.steady_state_deflection.has_value());
      EXPECT_NEAR(*o.contact.steady_state_deflection, -1 / (2 * beta * std::sqrt(1 - v * v)),
                  1e-14 / beta);
    }
}

// The massless force against the Duhamel integral (validation/exact/moving_load.hpp), h = 0.1,
// 1, 10 (its time unit 1/h), the estimate honest.
TEST(IntegralMoving, MasslessForceMatchesTheDuhamelIntegral) {
  for (double v : {0.2, 0.5, 0.9})
    for (double h : {0.1, 1.0, 10.0}) {
      const double t = 20 / h;
      const si::Scene s = moving_force(h * h, v, 1, t);
      const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-8));
      MovingForce mf;
      mf.support = h * h;
      mf.speed = v;
      const double u0 = moving_force_deflection(mf, t);
      const double gamma = std::sqrt(1 - v * v);
      const double ud = -0.5 * std::cyl_bessel_j(0.0, h * gamma * t);
      SCOPED_TRACE("v=" + std::to_string(v) + " h=" + std::to_string(h));
      EXPECT_EQ(o.cost.path, "moving-force-quadrature");
      EXPECT_FALSE(o.contact.ended);
      EXPECT_LE(summary_error(s, o, t, ud, u0), o.accuracy.error_estimate + 1e-13);
      EXPECT_NEAR(o.contact.deflection, u0, 1e-8 * std::abs(u0));
      EXPECT_DOUBLE_EQ(*o.contact.max_force, 1);
      EXPECT_DOUBLE_EQ(*o.contact.min_force, 1);
      EXPECT_NEAR(*o.contact.steady_state_deflection, moving_force_steady_deflection(mf),
                  1e-15 / h);
      // The largest deflection: −(P/2ρa)∫₀^{j0,1} J0 / (hγ) at the first zero of J0.
      EXPECT_LT(*o.contact.max_deflection, o.contact.deflection);
      EXPECT_NEAR(*o.contact.max_deflection,
                  moving_force_deflection(mf, 2.404825557695773 / (h * gamma)), 1e-8 / h);
    }
}

// Measured order 2 (the trapezoid's even powers) of both moving paths at fixed steps.
TEST(IntegralMoving, MeasuredOrderIsTwo) {
  const si::Scene mass = moving_mass(1, 0.5, 1, 1, true, 8);
  const si::Outcome ref = AnalyticSolver{}.solve(mass, tol_opt(1e-12));
  const si::Scene force = moving_force(1, 0.5, 1, 8);
  MovingForce mf;
  mf.support = 1;
  mf.speed = 0.5;
  const double ref_force = moving_force_deflection(mf, 8);
  std::vector<double> em, ef;
  for (double dt : {1.0 / 16, 1.0 / 32, 1.0 / 64, 1.0 / 128}) {
    const IntegralRun rm = integral_run(mass, dt);
    em.push_back(std::max(std::abs(rm.end.u0 - ref.contact.deflection),
                          std::abs(rm.end.v - ref.contact.normal_velocity)));
    ef.push_back(std::abs(integral_run(force, dt).end.u0 - ref_force));
  }
  for (std::size_t k = 1; k < em.size(); ++k) {
    const double om = std::log2(em[k - 1] / em[k]), of = std::log2(ef[k - 1] / ef[k]);
    std::printf("moving order dt=1/%d: mass %.3f (err %.2e), force %.3f (err %.2e)\n",
                16 << k, om, em[k], of, ef[k]);
    EXPECT_NEAR(om, 2.0, 0.1);
    EXPECT_NEAR(of, 2.0, 0.1);
  }
}

// The field reconstructed from the load's force history is continuous with the point under
// it (u(l(t), t) = u0), and the trace carries F and l = x0 + v t.
TEST(IntegralMoving, FieldUnderTheLoadAndTraceAreConsistent) {
  si::Scene s = moving_mass(1, 0.5, 1, 0, true, 4);
  s.impactor.position = 0.3;
  const IntegralRun r = integral_run(s, 1.0 / 64);
  for (int n : {64, 128, 200}) {
    const double t = n * r.dt;
    const FieldValue f = reconstruct_field(s, r, 0.3 + 0.5 * t, t);
    EXPECT_NEAR(f.u, r.u0[n], 2e-4 * std::abs(r.u0[n])) << "t=" << t;
  }
  si::SolverOptions opt;
  opt.resolution = 32;
  opt.record_trace = true;
  const si::Outcome o = IntegralSolver{}.solve(s, opt);
  ASSERT_GT(o.trace.t.size(), 10u);
  for (std::size_t i = 0; i < o.trace.t.size(); ++i) {
    EXPECT_NEAR(o.trace.l[i], 0.3 + 0.5 * o.trace.t[i], 1e-12);
    EXPECT_DOUBLE_EQ(o.trace.l_dot[i], 0.5);
    EXPECT_TRUE(std::isfinite(o.trace.contact_force[i]));
  }
  EXPECT_NEAR(o.trace.contact_force.front(), 0.0, 1e-15);  // v1 = 0: F(0) = 2ρa v1
  EXPECT_GT(o.trace.contact_force.back(), 0.5);            // towards P = 1
}

// ---- the moving oscillator (a held linear spring under a moving load) -----------------

namespace {
si::Scene moving_oscillator(double beta, double v, double P, double v1, double K, double t_max) {
  si::Scene s = moving_mass(beta, v, P, v1, true, t_max);
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = K;
  s.contact.exponent = 1;
  s.contact.damping = 0;
  return s;
}

// h = 0: W' = −F/(2ρa), m u0'' = F − P, F = K (W − u0): a linear ODE, integrated by RK4 at a
// step far below the solver's (error ~1e-15). Returns (u0, u0', W) at t.
std::array<double, 3> oscillator_h0(double P, double v1, double K, double t) {
  std::array<double, 3> y{0, -v1, 0};
  const auto rhs = [&](const std::array<double, 3>& q) {
    const double F = K * (q[2] - q[0]);
    return std::array<double, 3>{q[1], (F - P) / 2, -F / 2};
  };
  const int N = 200000;
  const double h = t / N;
  for (int i = 0; i < N; ++i) {
    const auto k1 = rhs(y);
    std::array<double, 3> y2, y3, y4;
    for (int j = 0; j < 3; ++j) y2[j] = y[j] + 0.5 * h * k1[j];
    const auto k2 = rhs(y2);
    for (int j = 0; j < 3; ++j) y3[j] = y[j] + 0.5 * h * k2[j];
    const auto k3 = rhs(y3);
    for (int j = 0; j < 3; ++j) y4[j] = y[j] + h * k3[j];
    const auto k4 = rhs(y4);
    for (int j = 0; j < 3; ++j) y[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  return y;
}
}  // namespace

TEST(IntegralMovingOscillator, WithoutSupportIsTheLinearOde) {
  for (double v1 : {0.0, 1.0})
    for (double K : {1.0, 100.0}) {
      const double P = 1, t = 6;
      const si::Scene s = moving_oscillator(0, 0.5, P, v1, K, t);
      const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-9));
      const auto ex = oscillator_h0(P, v1, K, t);
      SCOPED_TRACE("v1=" + std::to_string(v1) + " K=" + std::to_string(K));
      EXPECT_EQ(o.cost.path, "moving-load-convolution");
      EXPECT_FALSE(o.contact.ended);
      EXPECT_EQ(o.contact.end_reason, "t_max");
      EXPECT_LE(summary_error(s, o, t, ex[1], ex[0]), o.accuracy.error_estimate + 1e-12);
      EXPECT_LE(o.accuracy.error_estimate, 1e-9);
      ASSERT_TRUE(o.contact.max_compression && o.contact.min_force && o.contact.max_deflection);
      EXPECT_LE(*o.contact.min_force, *o.contact.max_force);
      EXPECT_DOUBLE_EQ(*o.contact.energy_lost, 0);
    }
}

// h > 0: the held oscillator at speed v on the support k is the one at rest on k γ² (the kernel
// J0(hγ(t − s))); at rest, before its force first falls to zero, the held head is the free one,
// so the compliant quadrature (the O(N²) path, an independent discretisation) is a reference.
TEST(IntegralMovingOscillator, MatchesTheCompliantQuadratureAtBetaGamma) {
  for (const auto& [v, beta] : std::vector<std::pair<double, double>>{
           {0.2, 1.0}, {0.5, 0.1}, {0.5, 1.0}, {0.5, 10.0}, {0.9, 1.0}}) {
      const double gamma = std::sqrt(1 - v * v), K = 50;
      si::Scene ref_scene = canonical(beta * gamma, 0, 1, 1e3);
      ref_scene.contact.law = si::ContactLaw::Hertz;
      ref_scene.contact.stiffness = K;
      ref_scene.contact.exponent = 1;
      const si::Outcome lift = IntegralSolver{}.solve(ref_scene, tol_opt(1e-9));
      ASSERT_TRUE(lift.contact.ended);
      ref_scene.run.t_max = 0.8 * lift.contact.duration;  // still pressing there
      const si::Outcome ref = IntegralSolver{}.solve(ref_scene, tol_opt(1e-10));
      const si::Scene s = moving_oscillator(beta, v, 0, 1, K, ref_scene.run.t_max);
      const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-8));
      SCOPED_TRACE("v=" + std::to_string(v) + " beta=" + std::to_string(beta));
      EXPECT_EQ(ref.cost.path, "compliant-quadrature");
      EXPECT_FALSE(o.contact.ended);
      EXPECT_LE(summary_error(s, o, ref.contact.duration, ref.contact.normal_velocity,
                              ref.contact.deflection),
                o.accuracy.error_estimate + ref.accuracy.error_estimate + 1e-12);
      EXPECT_NEAR(*o.contact.max_force, *ref.contact.max_force, 1e-6 * *ref.contact.max_force);
      EXPECT_NEAR(*o.contact.max_compression, *ref.contact.max_compression,
                  1e-6 * *ref.contact.max_compression);
    }
}

TEST(IntegralMovingOscillator, MeasuredOrderIsTwoAndUnheldHeadsAreRefused) {
  const si::Scene s = moving_oscillator(1, 0.5, 1, 1, 20, 6);
  const si::Outcome ref = IntegralSolver{}.solve(s, tol_opt(1e-12));
  std::vector<double> e;
  for (double dt : {1.0 / 32, 1.0 / 64, 1.0 / 128}) {
    const IntegralRun r = integral_run(s, dt);
    e.push_back(std::max(std::abs(r.end.u0 - ref.contact.deflection),
                         std::abs(r.end.v - ref.contact.normal_velocity)));
  }
  for (std::size_t k = 1; k < e.size(); ++k) {
    const double order = std::log2(e[k - 1] / e[k]);
    std::printf("moving oscillator order dt=1/%d: %.3f (err %.2e)\n", 32 << k, order, e[k]);
    EXPECT_NEAR(order, 2.0, 0.1);
  }
  si::Scene hertz = s;
  hertz.contact.hold = false;
  hertz.contact.exponent = 1.5;
  const si::Support sup = IntegralSolver{}.supports(hertz);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("non-integer exponent"), std::string::npos) << sup.reason;
}

// A head that lifts off (no hold; p = 1, 2, with and without Hunt–Crossley damping), P = 0:
// under a guide at speed v it is the central compliant impact at β γ over the whole contact,
// end included (the compliant quadrature, an independent O(N²) discretisation).
TEST(IntegralMovingOscillator, LiftOffIsTheCompliantImpactAtBetaGamma) {
  struct Case { double v, beta, p, alpha; };
  for (const Case& c : std::vector<Case>{{0.5, 1, 1, 0}, {0.5, 1, 2, 0}, {0.5, 1, 1, 0.5},
                                         {0.9, 10, 2, 0.2}, {0.2, 0.1, 1, 0}}) {
    const double gamma = std::sqrt(1 - c.v * c.v), K = 50;
    si::Scene ref_scene = canonical(c.beta * gamma, 0, 1, 1e3);
    ref_scene.contact.law = si::ContactLaw::Hertz;
    ref_scene.contact.stiffness = K;
    ref_scene.contact.exponent = c.p;
    ref_scene.contact.damping = c.alpha;
    const si::Outcome ref = IntegralSolver{}.solve(ref_scene, tol_opt(1e-10));
    si::Scene s = moving_oscillator(c.beta, c.v, 0, 1, K, 1e3);
    s.contact.hold = false;
    s.contact.exponent = c.p;
    s.contact.damping = c.alpha;
    const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-8));
    SCOPED_TRACE("v=" + std::to_string(c.v) + " beta=" + std::to_string(c.beta) +
                 " p=" + std::to_string(c.p) + " alpha=" + std::to_string(c.alpha));
    EXPECT_EQ(o.cost.path, "moving-load-convolution");
    ASSERT_TRUE(o.contact.ended && ref.contact.ended);
    EXPECT_EQ(o.contact.end_reason, "force_zero");
    const double err = summary_error(s, o, ref.contact.duration, ref.contact.normal_velocity,
                                     ref.contact.deflection);
    std::printf("lift-off v=%g beta=%g p=%g alpha=%g: t* %.12g (ref %.12g) err %.2e est %.2e\n",
                c.v, c.beta, c.p, c.alpha, o.contact.duration, ref.contact.duration, err,
                o.accuracy.error_estimate);
    EXPECT_LE(err, o.accuracy.error_estimate + ref.accuracy.error_estimate + 1e-12);
    EXPECT_NEAR(*o.contact.max_force, *ref.contact.max_force, 1e-6 * *ref.contact.max_force);
    EXPECT_NEAR(*o.contact.max_compression, *ref.contact.max_compression,
                1e-6 * *ref.contact.max_compression);
    EXPECT_NEAR(*o.contact.energy_lost, *ref.contact.energy_lost, 1e-6);
    EXPECT_NEAR(*o.contact.min_force, 0, 1e-9);
  }
}

// ---- a massless moving force on a string with fixed ends (the image sources) ------------

namespace {

struct EndsCase {
  const char* name;
  std::optional<double> left, right;
  double v;
};

// ρ = T = 1 (a = 1), the load P = 1 from x0 = 0 on the support k = h².
si::Scene force_with_ends(double h, const EndsCase& c, double t_max) {
  si::Scene s = moving_force(h * h, c.v, 1, t_max);
  s.string.left_end = c.left;
  s.string.right_end = c.right;
  return s;
}

MovingForce reference_load(double h, double v) {
  MovingForce mf;
  mf.support = h * h;
  mf.speed = v;
  return mf;
}

// W' from the reference's deflection by a difference (its d_dt can be off by a cone line's
// rate where two limits are close: measured 0.5 at t = 1.9998 on ends ∓1, v = 0.5): centred
// inside, one-sided (second order) at the end of the span.
double reference_rate(const MovingForce& mf, const Ends& e, double t, double t_end) {
  const double eps = 1e-5;
  const auto W = [&](double s) { return moving_force_deflection_ends(mf, e, s); };
  if (t + eps > t_end) return (3 * W(t) - 4 * W(t - eps) + W(t - 2 * eps)) / (2 * eps);
  return (W(t + eps) - W(t - eps)) / (2 * eps);
}

const std::vector<EndsCase>& ends_cases() {
  static const std::vector<EndsCase> cases = {
      {"ends -1,1 v>0", -1.0, 1.0, 0}, {"ends -1,1 v<0", -1.0, 1.0, 0},
      {"right end 1", std::nullopt, 1.0, 0}, {"left end -1", -1.0, std::nullopt, 0}};
  return cases;
}

}  // namespace

// Against analytic's image-source Duhamel integrals (validation/exact/moving_load.hpp): ends ∓1
// and one end, h = 0 and 1, v/a = 0.2, 0.5, 0.9, to t_max before the load reaches the end (the
// reflections met it there) and to the end ("left_span"): the deflection within the estimate
// at --tol 1e-6, W' and the largest deflection (at a reflection's arrival) to 1e-7.
TEST(IntegralMovingEnds, MasslessForceMatchesTheImageSources) {
  double worst = 0, worst_est = 0;
  for (const EndsCase& base : ends_cases())
    for (double h : {0.0, 1.0})
      for (double speed : {0.2, 0.5, 0.9})
        for (bool to_end : {false, true}) {
          EndsCase c = base;
          const bool neg = std::string(c.name).find("v<0") != std::string::npos ||
                           std::string(c.name).find("left end") != std::string::npos;
          c.v = neg ? -speed : speed;
          const Ends e{c.left, c.right};
          MovingForce mf = reference_load(h, c.v);
          const double t_end = moving_force_end_time(mf, e);
          ASSERT_TRUE(std::isfinite(t_end));
          // The first reflection meets the load at 2/(1 + |v|) < t_end: t_max between the two.
          const double first = 2 / (1 + speed);
          ASSERT_LT(first, 0.95 * t_end);
          // (0.45/0.55: off the later images' arrivals, where W' jumps.)
          const double t_max = to_end ? t_end + 3 : 0.45 * first + 0.55 * t_end;
          const si::Scene s = force_with_ends(h, c, t_max);
          const auto t0 = std::chrono::steady_clock::now();
          const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-6));
          const double wall =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          const double t_stop = to_end ? t_end : t_max;
          const double W = moving_force_deflection_ends(mf, e, t_stop);
          const double Wd = reference_rate(mf, e, t_stop, t_end);
          SCOPED_TRACE(std::string(c.name) + " h=" + std::to_string(h) + " v=" +
                       std::to_string(c.v) + (to_end ? " to the end" : " t_max"));
          EXPECT_EQ(o.cost.path, "moving-force-quadrature");
          EXPECT_EQ(o.contact.ended, to_end);
          EXPECT_EQ(o.contact.end_reason, to_end ? "left_span" : "t_max");
          EXPECT_DOUBLE_EQ(o.contact.duration, t_stop);
          EXPECT_NEAR(o.contact.slide, c.v * t_stop, 1e-12);
          const double err = std::abs(o.contact.deflection - W) / s.time_unit();
          worst = std::max(worst, err);
          worst_est = std::max(worst_est, o.accuracy.error_estimate);
          EXPECT_LE(err, o.accuracy.error_estimate);  // no allowance: never understated
          EXPECT_LE(o.accuracy.error_estimate, 1e-6);
          if (to_end) {
            EXPECT_NEAR(o.contact.deflection, 0, 1e-14);  // u = 0 at the end
          }
          EXPECT_NEAR(o.contact.normal_velocity, Wd, 1e-7);
          // The largest deflection: a kink where a reflection arrives, or a smooth extreme;
          // the reference's on a fine scan with the arrival times added.
          double ref_max = W;
          const auto consider = [&](double t) {
            const double w = moving_force_deflection_ends(mf, e, t);
            if (std::abs(w) > std::abs(ref_max)) ref_max = w;
          };
          for (int i = 0; i <= 200; ++i) consider(t_stop * i / 200);
          for (double X : {-2.0, 2.0})  // the first images' arrivals (x0 = 0, ends ∓1)
            for (double t : {(X > 0 ? X / (1 + c.v) : -X / (1 - c.v))})
              if (t < t_stop) consider(t);
          ASSERT_TRUE(o.contact.max_deflection.has_value());
          EXPECT_LE(std::abs(*o.contact.max_deflection), std::abs(ref_max) + 1e-9);
          EXPECT_NEAR(*o.contact.max_deflection, ref_max, 2e-3 * std::abs(ref_max));
          EXPECT_FALSE(o.contact.steady_state_deflection.has_value());
          EXPECT_DOUBLE_EQ(*o.contact.max_force, 1);
          EXPECT_LT(wall, 2.0);
          std::printf("ends %-14s h=%g v=%+.1f %-6s t=%.4g W=%+.12f err %.1e est %.1e wall %.3f s\n",
                      c.name, h, c.v, to_end ? "span" : "t_max", t_stop, o.contact.deflection,
                      err, o.accuracy.error_estimate, wall);
        }
  std::printf("worst error %.2e, worst estimate %.2e\n", worst, worst_est);
}

// Measured order 2 at raw resolution (the images' trapezoid sums, M panels ∝ 1/Δt), h = 1,
// ends ∓1, v = 0.5, t_max = 1.9 (after the right end's reflection arrived at 4/3).
TEST(IntegralMovingEnds, MeasuredOrderIsTwo) {
  const EndsCase c{"ends", -1.0, 1.0, 0.5};
  const si::Scene s = force_with_ends(1, c, 1.9);
  const MovingForce mf = reference_load(1, 0.5);
  const Ends e{c.left, c.right};
  const double ref = moving_force_deflection_ends(mf, e, 1.9);
  const double ref_d = reference_rate(mf, e, 1.9, 2.0);
  std::vector<double> err, err_d;
  for (int n : {4, 8, 16, 32}) {
    const IntegralRun r = integral_run(s, 1.0 / n);
    EXPECT_FALSE(r.ended);
    err.push_back(std::abs(r.end.u0 - ref));
    err_d.push_back(std::abs(r.end.v - ref_d));
  }
  for (std::size_t k = 1; k < err.size(); ++k) {
    const double o = std::log2(err[k - 1] / err[k]), od = std::log2(err_d[k - 1] / err_d[k]);
    std::printf("ends order dt=1/%d: W %.3f (err %.2e), W' %.3f (err %.2e)\n", 4 << k, o, err[k],
                od, err_d[k]);
    EXPECT_NEAR(o, 2.0, 0.1);
    EXPECT_NEAR(od, 2.0, 0.15);
  }
}

// The field of the images (snapshots) against the reference's, u = 0 at the ends and beyond.
TEST(IntegralMovingEnds, FieldIsTheImageSourcesField) {
  const EndsCase c{"ends", -1.0, 1.0, 0.5};
  const si::Scene s = force_with_ends(1, c, 5);
  const IntegralRun r = integral_run(s, 1.0 / 16);
  ASSERT_TRUE(r.ended);
  const MovingForce mf = reference_load(1, 0.5);
  const Ends e{c.left, c.right};
  for (double t : {0.7, 1.5, 2.0, 3.0, 6.0})  // after t = 2 the load has left: the string rings
    for (double x : {-1.2, -1.0, -0.6, 0.0, 0.45, 0.99, 1.0, 1.3}) {
      const double u = reconstruct_field(s, r, x, t).u;
      EXPECT_NEAR(u, moving_force_field_ends(mf, e, x, t), 1e-11) << "x=" << x << " t=" << t;
    }
  // Not ended (t_max = 1.5): nothing is known past t_max.
  const si::Scene short_run = force_with_ends(1, c, 1.5);
  const IntegralRun rs = integral_run(short_run, 1.0 / 16);
  EXPECT_FALSE(rs.ended);
  EXPECT_THROW(reconstruct_field(short_run, rs, 0.0, 1.6), si::SolverError);
}

// The work is predicted before the first run: a load crawling over many reflections is refused
// up front with the prediction, not after its levels.
TEST(IntegralMovingEnds, OverLimitWorkIsRefusedUpFront) {
  const EndsCase c{"ends", -1.0, 1.0, 1e-4};
  const si::Scene s = force_with_ends(1, c, 1e4);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    IntegralSolver{}.solve(s, tol_opt(1e-6));
    ADD_FAILURE() << "solved, expected a refusal";
  } catch (const si::SolverError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("refused before starting"), std::string::npos) << m;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

// The trace of a load that reaches the end: the history up to the end (the best level's, every
// 1/16 of a time unit), closed with the end state; l = x0 + v t, F = P, u0 the deflection under
// the load (to the level's accuracy), 0 at the end. A load at rest between the ends (v = 0)
// never reaches one.
TEST(IntegralMovingEnds, TraceStopsAtTheEndOfTheSpan) {
  const EndsCase c{"ends", -1.0, 1.0, 0.5};
  const si::Scene s = force_with_ends(1, c, 5);
  si::SolverOptions opt = tol_opt(1e-6);
  opt.record_trace = true;
  const si::Outcome o = IntegralSolver{}.solve(s, opt);
  ASSERT_GT(o.trace.t.size(), 20u);
  EXPECT_DOUBLE_EQ(o.trace.t.back(), 2.0);
  const MovingForce mf = reference_load(1, 0.5);
  const Ends e{c.left, c.right};
  for (std::size_t i = 0; i < o.trace.t.size(); ++i) {
    const double t = o.trace.t[i];
    EXPECT_NEAR(o.trace.l[i], 0.5 * t, 1e-12);
    EXPECT_DOUBLE_EQ(o.trace.contact_force[i], 1.0);
    EXPECT_NEAR(o.trace.u0[i], moving_force_deflection_ends(mf, e, t), 1e-4) << "t=" << t;
  }
  EXPECT_NEAR(o.trace.u0.back(), 0.0, 1e-14);
  si::Scene rest = force_with_ends(1, c, 3);
  rest.impactor.tangential_speed = 0;
  const si::Outcome r = IntegralSolver{}.solve(rest, tol_opt(1e-6));
  EXPECT_FALSE(r.contact.ended);
  EXPECT_EQ(r.contact.end_reason, "t_max");
  MovingForce still = reference_load(1, 0);
  EXPECT_LE(std::abs(r.contact.deflection - moving_force_deflection_ends(still, e, 3)),
            r.accuracy.error_estimate + 1e-13);
}

// ---- a rigid mass guided on a string with fixed ends (moving-mass-panels) -----------------

namespace {

// ρ = T = 1, m = 2 (a = μ = 1), the weight P, v1, on the support k = h², ends (x0 = −0.6).
si::Scene mass_with_ends(double h, double v, double t_max, bool hold = true, double P = 1,
                         double v1 = 0, std::optional<double> left = -1.0,
                         std::optional<double> right = 1.0) {
  si::Scene s = moving_mass(0, v, P, v1, hold, t_max);
  s.string.support_stiffness = h * h;
  s.string.left_end = left;
  s.string.right_end = right;
  s.impactor.position = -0.6;
  return s;
}

MassEndsParams march_params(const si::Scene& s) { return si::convolution::mass_ends_params(s); }

}  // namespace

TEST(IntegralMassEnds, ChoosesThePanelsPath) {
  const si::Scene s = mass_with_ends(1, 0.5, 2.88);
  EXPECT_EQ(choose_path(s), IntegralPath::MovingMassEnds);
  EXPECT_EQ(IntegralSolver{}.solve(s, tol_opt(1e-6)).cost.path, "moving-mass-panels");
  EXPECT_THROW(integral_run(s, 0.01, IntegralPath::MovingLoad), si::SolverError);
  EXPECT_THROW(integral_run(moving_mass(1, 0.5, 1, 1, true, 5), 0.01, IntegralPath::MovingMassEnds),
               si::SolverError);
}

// The trace: the history at ≥ 16 points per μ, closed with the end state; F the march's (0 at a
// lift-off), l = x0 + v t, u0 the string's deflection under the load (the image sum).
TEST(IntegralMassEnds, TraceIsTheMarchsHistory) {
  for (bool hold : {true, false}) {
    const si::Scene s = mass_with_ends(1, 0.5, 2.88, hold, hold ? 1 : 0, hold ? 0 : 1);
    si::SolverOptions opt = tol_opt(1e-6);
    opt.record_trace = true;
    const si::Outcome o = IntegralSolver{}.solve(s, opt);
    SCOPED_TRACE(hold ? "held" : "lift-off");
    const MassEndsMarch march(march_params(s), 2.88);
    ASSERT_GT(o.trace.t.size(), 40u);
    EXPECT_DOUBLE_EQ(o.trace.t.back(), o.contact.duration);
    EXPECT_DOUBLE_EQ(o.trace.u0.back(), o.contact.deflection);
    if (!hold) {
      EXPECT_EQ(o.trace.contact_force.back(), 0.0);
    }
    for (std::size_t i = 0; i + 1 < o.trace.t.size(); ++i) {
      EXPECT_NEAR(o.trace.l[i], -0.6 + 0.5 * o.trace.t[i], 1e-12);
      if (i % 8 == 1) {  // the mass's u0 is the string's under it (the image sum)
        EXPECT_NEAR(o.trace.u0[i], march.image_deflection(o.trace.t[i]), 1e-12) << o.trace.t[i];
      }
    }
  }
}

// (1) h = 0: analytic's reduction 5d (validation/exact/moving_mass_ends.hpp), two ends and one,
// either direction, held and lifting off: within the estimate, and to 1e-12.
TEST(IntegralMassEnds, MatchesAnalyticsMethodOfStepsAtH0) {
  double worst = 0;
  int lifted = 0;
  for (double v : {0.2, 0.5, 0.9, -0.5})
    for (int ends = 0; ends < 3; ++ends)
      for (bool hold : {true, false}) {
        const std::optional<double> L = ends == 2 ? std::nullopt : std::optional<double>(-1.0);
        const std::optional<double> R = ends == 1 ? std::nullopt : std::optional<double>(1.0);
        const double d = v > 0 ? 1.6 : 0.4;  // to the end it approaches (x0 = −0.6)
        const bool reaches = (v > 0 && R) || (v < 0 && L);
        const double t_max = reaches ? 0.9 * d / std::abs(v) : 6.0;
        const si::Scene s = mass_with_ends(0, v, t_max, hold, hold ? 1 : 0.2, hold ? 0 : 1, L, R);
        const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-6));
        const si::Outcome ref = AnalyticSolver{}.solve(s, tol_opt(1e-12));
        SCOPED_TRACE("v=" + std::to_string(v) + " ends=" + std::to_string(ends) +
                     " hold=" + std::to_string(hold));
        EXPECT_EQ(o.contact.ended, ref.contact.ended);
        EXPECT_EQ(o.contact.end_reason, ref.contact.end_reason);
        lifted += o.contact.ended;
        const double err = summary_error(s, o, ref.contact.duration, ref.contact.normal_velocity,
                                         ref.contact.deflection);
        worst = std::max(worst, err);
        EXPECT_LE(err, o.accuracy.error_estimate);
        EXPECT_LE(err, 1e-12);
        EXPECT_LE(o.accuracy.error_estimate, 1e-10);
        EXPECT_NEAR(*o.contact.max_force, *ref.contact.max_force, 1e-9);
        EXPECT_NEAR(*o.contact.min_force, *ref.contact.min_force, 1e-9);
        // analytic's extreme is the largest of 96 samples a panel; this one the zero of u0'
        // between them (at least as large, and within the samples' O(Δt²) of it).
        EXPECT_GE(std::abs(*o.contact.max_deflection), std::abs(*ref.contact.max_deflection) - 1e-12);
        EXPECT_NEAR(*o.contact.max_deflection, *ref.contact.max_deflection, 1e-6);
      }
  EXPECT_GE(lifted, 4);
  std::printf("h = 0 against analytic 5d: worst %.2e\n", worst);
}

// (2) v = 0, h = 0, P = 0: the bounded central impact (analytic's image sum of the plain impact
// on a string with ends), to its lift-off.
TEST(IntegralMassEnds, AtRestItIsTheBoundedCentralImpact) {
  for (double half : {0.5, 1.0, 3.0})
    for (double m : {0.5, 2.0, 8.0}) {
      si::Scene s = canonical(0, 0, 1, 50);
      s.string.support_stiffness = 0;
      s.impactor.mass = m;
      s.string.left_end = -half;
      s.string.right_end = half;
      s.impactor.position = 0;  // analytic's bounded reduction: the impact at the middle
      const si::Outcome ref = AnalyticSolver{}.solve(s, tol_opt(1e-12));
      ASSERT_TRUE(ref.contact.ended);
      MassEndsParams q = march_params(s);
      q.hold = false;
      const MassEndsMarch mm(q, 50);
      SCOPED_TRACE("half=" + std::to_string(half) + " m=" + std::to_string(m));
      ASSERT_TRUE(mm.lifted_off());
      const MassEndsState e = mm.at(mm.t_stop());
      const double mu = s.time_unit();
      EXPECT_NEAR(mm.t_stop(), ref.contact.duration, 1e-11 * mu);
      EXPECT_NEAR(e.v, ref.contact.normal_velocity, 1e-11);
      EXPECT_NEAR(e.u0, ref.contact.deflection, 1e-11 * mu);
      EXPECT_NEAR(mm.image_deflection(mm.t_stop()), e.u0, 1e-12 * mu);
    }
}

// (3) h > 0: against moc (--tol 1e-8) within both estimates, and against a finer march (32
// points a panel, Gauss–Legendre 40) within the solver's own estimate; ends ∓1, x0 = −0.6,
// t_max = 0.9 of the time to the end; held, and one lift-off.
TEST(IntegralMassEnds, OnASupportMatchesMocAndAFinerMarch) {
  struct C {
    double v, h;
    bool hold;
    double P, v1;
  };
  // scripts/moving-table.py's "mass (ends)" (P = 1, v1 = 0.5, held), set down at rest, a
  // lift-off (P = 0, v1 = 1), the other direction, a stiffer and a softer support.
  for (const C c : {C{0.2, 1, true, 1, 0.5}, C{0.5, 1, true, 1, 0.5}, C{0.9, 1, true, 1, 0.5},
                    C{0.2, 1, true, 1, 0}, C{0.5, 1, true, 1, 0}, C{0.9, 1, true, 1, 0},
                    C{0.5, 1, false, 0, 1}, C{-0.5, 2, true, 1, 0}, C{0.5, 0.3, true, 1, 0}}) {
    const double t_max = 0.9 * (c.v > 0 ? 1.6 : 0.4) / std::abs(c.v);
    const si::Scene s = mass_with_ends(c.h, c.v, t_max, c.hold, c.P, c.v1);
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-6));
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const si::Outcome ref = si::characteristics::MocSolver{}.solve(s, tol_opt(1e-8));
    SCOPED_TRACE("v=" + std::to_string(c.v) + " h=" + std::to_string(c.h) +
                 " hold=" + std::to_string(c.hold));
    EXPECT_EQ(o.contact.ended, !c.hold);
    EXPECT_EQ(o.contact.end_reason, c.hold ? "t_max" : "force_zero");
    const double err = summary_error(s, o, ref.contact.duration, ref.contact.normal_velocity,
                                     ref.contact.deflection);
    EXPECT_LE(err, o.accuracy.error_estimate + ref.accuracy.error_estimate);
    MassEndsParams q = march_params(s);
    q.nodes = 32;
    q.quad = 40;
    const MassEndsMarch fine(q, t_max);
    const MassEndsState e = fine.at(fine.t_stop());
    const double self = summary_error(s, o, fine.t_stop(), e.v, e.u0);
    EXPECT_LE(self, o.accuracy.error_estimate);
    EXPECT_LE(o.accuracy.error_estimate, 1e-10);
    EXPECT_LT(wall, 2.0);
    std::printf("v=%+.1f h=%g hold=%d P=%g v1=%g: u0 %.13f u0' %+.13f | moc %.2e (est %.1e) "
                "finer %.2e | est %.2e | %.3f s\n",
                c.v, c.h, c.hold, c.P, c.v1, o.contact.deflection, o.contact.normal_velocity, err,
                ref.accuracy.error_estimate, self, o.accuracy.error_estimate, wall);
  }
}

// Nearing the end (t_max = 0.99, 0.999, 0.9999 of t_e = 3.2): F grows like 1/(t_e − t), the
// breakpoints crowd; still within the estimate of analytic (h = 0) and of a finer march (h = 1).
TEST(IntegralMassEnds, NearTheEndWithinTheEstimate) {
  for (double f : {0.99, 0.999, 0.9999})
    for (double h : {0.0, 1.0}) {
      const si::Scene s = mass_with_ends(h, 0.5, f * 3.2, true, 1, 0.5);
      const si::Outcome o = IntegralSolver{}.solve(s, tol_opt(1e-6));
      SCOPED_TRACE("f=" + std::to_string(f) + " h=" + std::to_string(h));
      double err;
      if (h == 0) {
        const si::Outcome ref = AnalyticSolver{}.solve(s, tol_opt(1e-12));
        err = summary_error(s, o, ref.contact.duration, ref.contact.normal_velocity,
                            ref.contact.deflection);
      } else {
        MassEndsParams q = march_params(s);
        q.nodes = 32;
        q.quad = 40;
        const MassEndsMarch fine(q, f * 3.2);
        const MassEndsState e = fine.at(fine.t_stop());
        err = summary_error(s, o, fine.t_stop(), e.v, e.u0);
      }
      EXPECT_LE(err, o.accuracy.error_estimate);
      EXPECT_LE(o.accuracy.error_estimate, 1e-9);
      std::printf("t_max = %g t_e, h=%g: err %.2e est %.2e\n", f, h, err, o.accuracy.error_estimate);
    }
}

// (4) The observed order: 6 points a panel, no adaptive halving, every breakpoint interval in
// refine × ⌈length/1⌉ panels; errors against the default march at refine = 1, 2, 4, 8: the
// order is the points a panel (collocation of degree N − 1).
TEST(IntegralMassEnds, ObservedOrderInThePanelWidth) {
  for (double h : {0.0, 1.0}) {
    const si::Scene s = mass_with_ends(h, 0.5, 2.88);
    const MassEndsMarch ref(march_params(s), 2.88);
    const MassEndsState r = ref.at(2.88);
    std::vector<double> errs;
    std::vector<double> ks = {1, 2, 4, 8, 16};
    for (double k : ks) {
      MassEndsParams q = march_params(s);
      q.nodes = 6;
      q.quad = 30;
      q.tail = 1e300;
      q.width = 1.0;
      q.refine = static_cast<int>(k);
      const MassEndsMarch m(q, 2.88);
      const MassEndsState e = m.at(2.88);
      errs.push_back(std::max(std::abs(e.u0 - r.u0), std::abs(e.v - r.v)));
    }
    // The least-squares slope of log error against log width (one pair's ratio wanders, 4.2
    // to 7.9, as the error's components change sign), and no stall between neighbours.
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < errs.size(); ++i) {
      const double x = -std::log2(ks[i]), y = std::log2(errs[i]);
      sx += x, sy += y, sxx += x * x, sxy += x * y;
      if (i > 0) {
        std::printf("h=%g: error %.3e -> %.3e, pair order %.2f\n", h, errs[i - 1], errs[i],
                    std::log2(errs[i - 1] / errs[i]));
        EXPECT_GT(std::log2(errs[i - 1] / errs[i]), 3.0) << i;
      }
    }
    const double n = static_cast<double>(errs.size());
    const double order = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    std::printf("h=%g: observed order %.2f (6 points a panel)\n", h, order);
    EXPECT_GT(order, 5.5);
    EXPECT_LT(order, 8.5);
    EXPECT_LT(errs.back(), 1e-13);
  }
}

// (5) Refused where the load reaches an end by t_max: the singular case (as analytic and moc).
TEST(IntegralMassEnds, RefusesTheMassReachingAnEnd) {
  for (double t_max : {2.0 / 0.5 * 0.8, 3.2, 10.0}) {  // t_e = 1.6/0.5 = 3.2
    const si::Scene s = mass_with_ends(1, 0.5, t_max);
    const si::Support sup = IntegralSolver{}.supports(s);
    if (t_max < 3.2) {
      EXPECT_TRUE(sup.ok);
      continue;
    }
    EXPECT_FALSE(sup.ok);
    EXPECT_NE(sup.reason.find("singular case"), std::string::npos) << sup.reason;
    EXPECT_THROW(IntegralSolver{}.solve(s, tol_opt(1e-6)), si::SolverError);
  }
  si::Scene snap = mass_with_ends(1, 0.5, 2);
  snap.output.snapshot_times = {1.0};
  EXPECT_FALSE(IntegralSolver{}.supports(snap).ok);
}
