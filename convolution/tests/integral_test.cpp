// convolution/tests/integral_test.cpp — the convolution-integral solver against the exact
// references (h = 0 closed form, central Laplace oracle), its measured order, the fast
// path against the direct quadrature, the reconstructed field, and its guards.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "validation/exact/analytic.hpp"
#include "convolution/integral.hpp"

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
  const double t = 2.0, mu = 1.0, v1 = s.impactor.normal_speed;
  for (double x : {-1.7, -0.9, -0.2, 0.4, 1.1, 1.6, 2.4}) {
    // Retarded time: g(τ) = (t − τ) − |x − l(τ)| is decreasing; bisection on exact l.
    double lo = 0, hi = t;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double g = (t - mid) - std::abs(x - h0_state(s, mid).l);
      (g > 0 ? lo : hi) = mid;
    }
    const double tau = 0.5 * (lo + hi);
    const double exact = mu * v1 * std::expm1(-tau / mu);
    EXPECT_NEAR(reconstruct_field(s, run, x, t).u, exact, 1e-9) << "x = " << x;
  }
  // Outside the light cone the string is at rest.
  EXPECT_EQ(reconstruct_field(s, run, 2.5, 2.0).u, 0.0);
  EXPECT_EQ(o.snapshots[0].u.front(), 0.0);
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
