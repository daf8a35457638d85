// Tests of the spectral solver's compliant head (spectral.hpp, COMPLIANT HEAD) on the infinite
// string: the exact damped oscillator (h = 0, central, p = 1), the damped central Hertz head
// (β = 1, K = 1e3, p = 2.5, α = 0.2) and the default skew scene (K = 100, p = 1.5) against the
// integral solver's compliant quadrature (--tol 1e-10/1e-11, estimates ~1e-12–1e-9), the order in
// M, and the bounded string's refusal. Each ≤ ~3 s on the loaded 2-core machine.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "spectral/spectral.hpp"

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

TEST(SpectralCompliant, BoundedStringRefusedWithTheReason) {
  EXPECT_TRUE(SpectralDiscretisation::traits().compliant_contact);
  si::Scene s = hertz(1, 0, 100, 1.5, 0);
  EXPECT_TRUE(SpectralDiscretisation{}.supports(s).ok);
  s.string.left_end = -1.0;
  s.string.right_end = 1.0;
  const si::Support sup = SpectralDiscretisation{}.supports(s);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("infinite string only"), std::string::npos) << sup.reason;
  // The rigid contact on the same string is still supported.
  s.contact.law = si::ContactLaw::Rigid;
  EXPECT_TRUE(SpectralDiscretisation{}.supports(s).ok) << SpectralDiscretisation{}.supports(s).reason;
}

TEST(SpectralCompliant, StiffHeadRefusedBeforeTheWork) {
  // K = 1e8: the head relaxes against 2ρa in τ_r ≈ 5e-6 (COMPLIANT HEAD); the modes that keep
  // the step stable there do not fit the work limit, said at once by supports().
  const si::Scene s = hertz(1, 45, 1e8, 1.5, 0);
  const si::Support sup = SpectralDiscretisation{}.supports(s);
  EXPECT_FALSE(sup.ok);
  EXPECT_NE(sup.reason.find("coarsest level"), std::string::npos) << sup.reason;
}
