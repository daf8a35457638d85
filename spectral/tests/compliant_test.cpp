// Tests of the spectral solver's compliant head (spectral.hpp, COMPLIANT HEAD) on the infinite
// string: the exact damped oscillator (h = 0, central, p = 1), the damped central Hertz head
// (β = 1, K = 1e3, p = 2.5, α = 0.2) and the default skew scene (K = 100, p = 1.5) against the
// integral solver's compliant quadrature (--tol 1e-10/1e-11, estimates ~1e-12–1e-9), the order in
// M; on a string with fixed ends (h = 0, central) against the analytic delay ODE and the order
// in modes; the refusal of a stiff head before the work. Each ≤ ~3 s on the loaded 2-core
// machine.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "spectral/spectral.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
using namespace si::spectral;

namespace {

si::Scene hertz(double beta, double angle_deg, double K, double p, double alpha) {
  si::Scene s = si::canonical_scene(beta, angle_deg);
  s.contact.law = si::ContactLaw::Hertz;
  s.contact.stiffness = K;
  s.contact.exponent = p;
  s.contact.damping = alpha;
  return s;
}

struct Reference {
  double t, v, w;  // t*, u0'(t*), l'(t*)
};

// The exact h = 0 central oscillator (physics.md, "Compliant contact"): canonical m = 2,
// 2ρa = 2, ζ = √(Km)/(4ρa) = √(2K)/4, t* = π/ω_d, u0'(t*) = v1 e^{−ζπ/√(1−ζ²)}.
Reference oscillator(double K) {
  const double z = std::sqrt(2 * K) / 4, w0 = std::sqrt(K / 2), wd = w0 * std::sqrt(1 - z * z);
  return {std::numbers::pi / wd, std::exp(-z * std::numbers::pi / std::sqrt(1 - z * z)), 0};
}

// The measured error of an outcome (relative in t*, over V0 = 1 in the velocities).
double error_of(const si::Outcome& o, const Reference& r) {
  const auto& c = o.contact;
  return std::max({std::abs(c.duration - r.t) / r.t, std::abs(c.normal_velocity - r.v),
                   std::abs(c.tangential_velocity - r.w)});
}

si::Outcome check_against(const si::Scene& s, double tol, const Reference& ref,
                          const char* what, double max_error) {
  si::SolverOptions o;
  o.tol = tol;
  const si::Outcome out = SpectralSolver{}.solve(s, o);
  EXPECT_TRUE(out.contact.ended) << what;
  const double err = error_of(out, ref);
  std::printf("%s, --tol %g: t* %.12f, error %.2e, estimate %.2e, M %lld, %d levels, %.2f s, "
              "energy drift %.1e\n",
              what, tol, out.contact.duration, err, out.accuracy.error_estimate,
              out.cost.resolution, out.cost.levels, out.cost.wall_seconds,
              out.diagnostics.energy_drift);
  EXPECT_LE(err, out.accuracy.error_estimate) << what;  // the estimate never understates
  EXPECT_LE(err, max_error) << what;
  EXPECT_TRUE(out.contact.max_force && out.contact.max_compression && out.contact.energy_lost);
  EXPECT_GT(out.contact.max_force.value_or(0), 0);
  EXPECT_GT(out.contact.max_compression.value_or(0), 0);
  // The balance with the head's potential and the damping's loss.
  EXPECT_LT(out.diagnostics.energy_drift, 1e-5) << what;
  return out;
}

}  // namespace

TEST(SpectralCompliant, DampedOscillatorOnTheBareString) {
  const si::Scene s = hertz(0, 0, 0.5, 1, 0);
  check_against(s, 1e-6, oscillator(0.5), "h = 0, p = 1, K = 0.5", 1e-8);
}

TEST(SpectralCompliant, DampedHertzCentralMatchesIntegral) {
  // integral --tol 1e-11: t* 4.23883285686936, u0' 0.54245168397188 (estimate 2.1e-12),
  // max force 1.7829948735, max compression 0.0795010199, energy lost 0.0035773687.
  const si::Scene s = hertz(1, 0, 1e3, 2.5, 0.2);
  const si::Outcome out = check_against(s, 1e-4, {4.23883285686936, 0.54245168397188, 0}, "beta 1, central, K 1e3, "
                "p 2.5, alpha 0.2", 1e-6);
  EXPECT_NEAR(out.contact.max_force.value_or(0), 1.7829948735452212, 1e-5);
  EXPECT_NEAR(out.contact.max_compression.value_or(0), 0.07950101985230407, 1e-6);
  EXPECT_NEAR(out.contact.energy_lost.value_or(0), 0.003577368704341548, 1e-7);
}

TEST(SpectralCompliant, DefaultSceneMatchesIntegral) {
  // integral --tol 1e-10 on the default scene (β = 1, φ0 = 45°, V0 = a) with K = 100, p = 1.5:
  // t* 4.435475022020543, u0' 0.3443344358823084, l' 0.5243685212671283 (estimate ~1e-9).
  const si::Scene s = hertz(1, 45, 100, 1.5, 0);
  check_against(s, 1e-4, {4.435475022020543, 0.3443344358823084, 0.5243685212671283},
                "default, K 100, p 1.5", 1e-6);
}

TEST(SpectralCompliant, OrderInModes) {
  // The oscillator's u0'(t*) at M = 256 … 2048 on one box: third order (measured 2.9–3.1);
  // before the fronts' u_xx jump (p = 1: W'' = −F'(0+)/(2ρa)) was subtracted it was irregular.
  const si::Scene s = hertz(0, 0, 0.5, 1, 0);
  const Reference ref = oscillator(0.5);
  double prev = 0, worst = 99;
  for (int M : {256, 512, 1024, 2048}) {
    SpectralSettings st;
    st.modes = M;
    st.horizon = 1.15 * ref.t;
    const SpectralRun r = spectral_run(s, st);
    ASSERT_TRUE(r.ended);
    ASSERT_TRUE(r.compliant);
    const double e = std::abs(r.end.v - ref.v);
    if (prev > 0) {
      const double order = std::log2(prev / e);
      std::printf("M %4d: u0'(t*) error %.2e (order %.2f), t* error %.2e\n", M, e, order,
                  std::abs(r.end.t - ref.t));
      worst = std::min(worst, order);
    }
    prev = e;
  }
  EXPECT_GT(worst, 2.5);
}

TEST(SpectralCompliant, BoundedStringSupported) {
  EXPECT_TRUE(SpectralDiscretisation::traits().compliant_contact);
  si::Scene s = hertz(1, 0, 100, 1.5, 0);
  EXPECT_TRUE(SpectralDiscretisation{}.supports(s).ok);
  s.string.left_end = -1.0;
  s.string.right_end = 1.0;
  EXPECT_TRUE(SpectralDiscretisation{}.supports(s).ok) << SpectralDiscretisation{}.supports(s).reason;
  s.string.left_end.reset();  // semi-infinite
  EXPECT_TRUE(SpectralDiscretisation{}.supports(s).ok) << SpectralDiscretisation{}.supports(s).reason;
}

namespace {

// h = 0, central, ends ∓1, K = 100, p = 1.5 (canonical units: ρ = a = 1), mass m.
si::Scene bounded_hertz(double m, double K, double p) {
  si::Scene s = hertz(0, 0, K, p, 0);
  s.impactor.mass = m;
  s.string.left_end = -1.0;
  s.string.right_end = 1.0;
  return s;
}

Reference analytic_reference(const si::Scene& s) {
  si::SolverOptions o;
  o.tol = 1e-12;
  const si::Outcome a = si::validation::AnalyticSolver{}.solve(s, o);
  EXPECT_TRUE(a.contact.ended);
  return {a.contact.duration, a.contact.normal_velocity, a.contact.tangential_velocity};
}

}  // namespace

TEST(SpectralCompliant, BoundedMatchesAnalytic) {
  // The delay ODE of the images (validation/exact/analytic.hpp, 4c) at its tolerance 1e-13.
  for (double m : {1.0, 4.0}) {
    const si::Scene s = bounded_hertz(m, 100, 1.5);
    const Reference ref = analytic_reference(s);
    const std::string what = "bounded h = 0, K 100, p 1.5, m " + std::to_string(m);
    check_against(s, 1e-6, ref, what.c_str(), 1e-6);
  }
}

TEST(SpectralCompliant, BoundedOrderInModes) {
  // The bounded central spring (h = 0, ends ∓1, K = 100, p = 1, m = 2; one arrival, from both
  // ends at once, before the end) at N = 256 … 2048: u0'(t*) and t* against the analytic delay ODE, third order
  // (measured 3.1–3.2 in both; before the end's least-squares fit t* was irregular).
  const si::Scene s = bounded_hertz(2, 100, 1);
  const Reference ref = analytic_reference(s);
  double prev = 0, worst = 99, best = 0;
  for (int N : {256, 512, 1024, 2048}) {
    SpectralSettings st;
    st.modes = N;
    const SpectralRun r = spectral_run(s, st);
    ASSERT_TRUE(r.ended);
    ASSERT_TRUE(r.compliant);
    const double e = std::max(std::abs(r.end.v - ref.v), std::abs(r.end.t - ref.t) / ref.t);
    if (prev > 0) {
      const double order = std::log2(prev / e);
      std::printf("N %4d: error %.2e (order %.2f), u0' %+.2e, t* %+.2e, arrivals %d\n", N, e,
                  order, r.end.v - ref.v, (r.end.t - ref.t) / ref.t, r.events);
      worst = std::min(worst, order);
      best = std::max(best, order);
    }
    prev = e;
  }
  EXPECT_GT(worst, 2.7);
  EXPECT_LT(best, 3.7);
}

TEST(SpectralCompliant, StiffHeadRefusedBeforeTheWork) {
  // K = 1e8: the head relaxes against 2ρa in τ_r ≈ 5e-6 (COMPLIANT HEAD); the modes that keep
  // the step stable there do not fit the work limit, said at once by supports(). K = 1e5: the
  // modes fit, the contact (as long as the rigid one: the head's ζ ≫ 1) does not
  // (predicted_run_length). Infinite and bounded.
  for (double K : {1e5, 1e8})
    for (bool ends : {false, true}) {
      si::Scene s = hertz(1, 45, K, 1.5, 0);
      if (ends) {
        s.string.left_end = -10.0;
        s.string.right_end = 10.0;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const si::Support sup = SpectralDiscretisation{}.supports(s);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_FALSE(sup.ok) << K << " " << ends;
      EXPECT_NE(sup.reason.find("coarsest level"), std::string::npos) << sup.reason;
      EXPECT_LT(secs, 0.1);
    }
  // K = 1e3 is solved.
  EXPECT_TRUE(SpectralDiscretisation{}.supports(hertz(1, 45, 1e3, 1.5, 0)).ok);
}
