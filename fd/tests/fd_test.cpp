// fd/tests/fd_test.cpp — the leapfrog baseline's own tests: its declared order measured by
// halving against the exact central impact, the honesty of its --tol estimate, the balance
// laws converging, and its refusals (skew impact, with the measured reason). The conformance suite (validation/conformance/tests/conformance_test.cpp) holds it to the
// rules every solver meets; these tests are what is particular to fd.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/scene.hpp"
#include "fd/fd.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;
namespace va = stringimpact::validation;

namespace {

si::RunResult raw(const si::Scene& s, int n) {
  si::RunObserver quiet;
  return si::fd::FdDiscretisation{}.run(s, n, quiet);
}

double observed_order(double e_coarse, double e_fine) { return std::log2(e_coarse / e_fine); }

}  // namespace

// Central impact, β = 1: u0'(t*) against the exact end, at n = 32, 64, 128, 256: the declared
// order, and no better (the grid rings from the impact; fd/fd.hpp).
TEST(FdOrder, DeclaredOrderOnCentralImpact) {
  const double beta = 1;
  const va::CentralEnd ex = va::central_impact_end(beta);
  const si::Scene s = si::canonical_scene(beta, 0, 2 * ex.tau_star + 2);
  double et[4], ev[4];
  const int ns[4] = {32, 64, 128, 256};
  for (int k = 0; k < 4; ++k) {
    const si::RunResult r = raw(s, ns[k]);
    ASSERT_TRUE(r.ended);
    et[k] = std::abs(r.end.t - ex.tau_star) / ex.tau_star;
    ev[k] = std::abs(r.end.v - ex.w_dot);
  }
  const double p1 = observed_order(ev[0], ev[1]), p2 = observed_order(ev[1], ev[2]),
               p3 = observed_order(ev[2], ev[3]);
  std::printf("central beta=1: u0' errors %.2e %.2e %.2e %.2e (orders %.2f %.2f %.2f); "
              "t* errors %.2e %.2e %.2e %.2e\n",
              ev[0], ev[1], ev[2], ev[3], p1, p2, p3, et[0], et[1], et[2], et[3]);
  const double declared = *si::fd::FdDiscretisation::traits().order;
  for (double p : {p1, p2, p3}) {
    EXPECT_GE(p, declared - 0.1);
    EXPECT_LE(p, declared + 0.3);
  }
  EXPECT_LT(et[3], 3e-5);  // t* converges, unevenly
}

// --tol: the claimed estimate covers the measured error on central impact at three β, and a
// tolerance that was not met is said (by the app layer, from these estimates).
TEST(FdTolerance, EstimateCoversTheErrorOnCentralImpact) {
  for (double beta : {0.1, 1.0, 10.0}) {
    const va::CentralEnd ex = va::central_impact_end(beta);
    const si::Scene s = si::canonical_scene(beta, 0, std::ceil(2 * ex.tau_star + 2));
    si::SolverOptions o;
    o.tol = 1e-5;
    const si::Outcome out = si::fd::FdSolver{}.solve(s, o);
    const double et = std::abs(out.contact.duration - ex.tau_star) / ex.tau_star;
    const double ev = std::abs(out.contact.normal_velocity - ex.w_dot);
    std::printf("beta %g: t* %.10f exact %.10f errors t* %.2e u0' %.2e estimate %.2e (%d levels, "
                "n = %lld)\n",
                beta, out.contact.duration, ex.tau_star, et, ev, out.accuracy.error_estimate,
                out.cost.levels, out.cost.resolution);
    EXPECT_LE(et, out.accuracy.error_estimate);
    EXPECT_LE(ev, out.accuracy.error_estimate);
  }
}

// --resolution with fixed ends (seed 001's canonical scene, β = 1): the order there is ~0.5
// and uneven, and the one-halving estimate assumes it (halving_order); at the declared order 1
// it claimed 3.4e-3 at 2048 against an error of 3.7e-3.
TEST(FdResolution, EstimateCoversTheErrorWithFixedEnds) {
  const va::BoundedCentralEnd ex = va::bounded_central_end(1.0);
  const si::Scene s = si::canonical_bounded_scene(1.0);
  for (int n : {256, 512, 1024, 2048, 4096}) {
    si::SolverOptions o;
    o.resolution = n;
    const si::Outcome out = si::fd::FdSolver{}.solve(s, o);
    const double err = std::max(std::abs(out.contact.duration - ex.tau3) / ex.tau3,
                                std::abs(out.contact.normal_velocity - ex.K));
    std::printf("n %d: error %.2e, estimate %.2e (%s)\n", n, err, out.accuracy.error_estimate,
                out.accuracy.method.c_str());
    EXPECT_LE(err, out.accuracy.error_estimate) << n;
  }
}

// Energy on central impact: the drift shrinks at the declared order (the wave momentum is
// zero by symmetry).
TEST(FdBalance, DriftsShrinkWithTheGrid) {
  const si::Scene s = si::canonical_scene(1, 0, 8);
  const si::RunResult c = raw(s, 32), f = raw(s, 128);
  std::printf("energy drift %.2e -> %.2e, wave momentum %.2e -> %.2e\n", c.diagnostics.energy_drift,
              f.diagnostics.energy_drift, c.diagnostics.wave_momentum_drift,
              f.diagnostics.wave_momentum_drift);
  EXPECT_LT(f.diagnostics.energy_drift, 0.35 * c.diagnostics.energy_drift);
  EXPECT_LT(f.diagnostics.wave_momentum_drift, 1e-12);  // zero by symmetry, to rounding
  EXPECT_LT(f.diagnostics.energy_drift, 2e-3);
}

// Refusals up front, each with its reason.
TEST(FdSupport, RefusesWhatItCannotResolve) {
  si::Scene s = si::canonical_scene(1, 45, 100);
  si::Scene stiff = si::canonical_scene(1e5, 0, 1);
  const si::Support a = si::fd::FdDiscretisation{}.supports(stiff);
  EXPECT_FALSE(a);
  EXPECT_NE(a.reason.find("beta"), std::string::npos) << a.reason;
  EXPECT_TRUE(si::fd::FdDiscretisation{}.supports(si::canonical_scene(1, 0, 100)));
  const si::Support b = si::fd::FdDiscretisation{}.supports(s);  // skew: refused, measured
  EXPECT_FALSE(b);
  EXPECT_NE(b.reason.find("tangential_speed"), std::string::npos) << b.reason;
  si::SolverOptions o;
  o.tol = 1e-6;
  EXPECT_THROW(si::fd::FdSolver{}.solve(stiff, o), si::SolverError);
}
