// validation/conformance/tests/cross_check_test.cpp — every registered solver that supports the
// scene, on a grid of β × impact angle in the canonical scene (ρ = T = 1, m = 2, V0 = a,
// k = β²): τ*, K, φ*, z* must agree pairwise within the solvers' combined error
// estimates. Every registered solver joins (a new one automatically): a solver that claims
// support but throws, or misses the others, fails the test with the table of differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/registry.hpp"
#include "characteristics/moc.hpp"
#include "core/contact.hpp"
#include "convolution/integral.hpp"

namespace si = stringimpact;

namespace {

constexpr double pi = std::numbers::pi;

si::Scene canonical(double beta, double phi_deg) {
  // t_max: large against every τ* of the grid (≤ 12), small enough to bound the work of
  // solvers that size their domain by t_max (the light cone |x| < a t_max).
  return si::canonical_scene(beta, phi_deg, 40);
}

struct Row {
  std::string solver;
  double tau, K, phi, z, err;
  // Absolute error bounds implied by the relative estimate `err` of the summary vector
  // (t*, u0', l', l, u0 with scales t*, V0, V0, V0 t*, V0 μ; here V0 = μ = 1).
  double d_tau() const { return err * std::max(tau, 1e-3); }
  double d_K() const { return 3 * err; }  // K = u0'² + l'²: |δK| ≤ 2(|u0'|+|l'|) err ≤ 2√2 err
  double d_phi(const si::ContactSummary& c) const {
    const double v = c.normal_velocity, w = c.tangential_velocity;
    return err * (std::abs(v) + std::abs(w)) / (v * v + w * w) * 180 / pi;
  }
  double d_z() const { return err * std::max(tau, 1e-3); }
  si::ContactSummary c;
};

// The tolerance of every solve: 1e-6, where every registered solver answers these scenes in
// seconds (at 1e-7 spectral's estimate at β = 10 understates: τ* 7e-9 off integral's where
// it claims 2.5e-9, measured; the conformance suite's cross-check says so at its own grid).
constexpr double kTol = 1e-6;

// STRINGIMPACT_CROSS_CHECK_SOLVERS="moc,integral" restricts the comparison; unset, every
// registered solver takes part (read from the registry, no names).
bool selected(const std::string& name) {
  const char* env = std::getenv("STRINGIMPACT_CROSS_CHECK_SOLVERS");
  if (!env || !*env) return true;
  const std::string list = std::string(",") + env + ",";
  return list.find("," + name + ",") != std::string::npos;
}

}  // namespace

TEST(CrossCheck, SolversAgreeOnTheBetaAngleGrid) {
  std::ostringstream table;
  table.setf(std::ios::scientific);
  table.precision(3);
  table << "beta  phi0  pair              |dtau|/allow  |dK|/allow  |dphi|/allow  |dz|/allow\n";
  bool ok = true;
  int compared = 0;
  for (double beta : {0.3, 1.0, 10.0}) {
    for (double phi0 : {0.0, 20.0, 45.0, 70.0}) {
      const si::Scene s = canonical(beta, phi0);
      std::vector<Row> rows;
      for (const si::SolverEntry& e : si::solver_registry()) {
        if (!selected(e.name) || !e.supports(s)) continue;
        si::SolverOptions opt;
        opt.tol = kTol;
        si::Outcome o;
        try {
          o = e.solve(s, opt);
        } catch (const si::SolverError& err) {
          ADD_FAILURE() << e.name << " supports beta=" << beta << " phi0=" << phi0
                        << " but failed: " << err.what();
          continue;
        }
        Row r{e.name, o.contact.duration, o.contact.restitution, o.contact.reflection_angle_deg,
              o.contact.slide, o.accuracy.error_estimate, o.contact};
        EXPECT_TRUE(o.contact.ended) << e.name;
        rows.push_back(r);
      }
      for (std::size_t i = 0; i < rows.size(); ++i) {
        for (std::size_t j = i + 1; j < rows.size(); ++j) {
          const Row &A = rows[i], &B = rows[j];
          const double floor = 1e-11;  // rounding
          const double q_tau = std::abs(A.tau - B.tau) / (A.d_tau() + B.d_tau() + floor);
          const double q_K = std::abs(A.K - B.K) / (A.d_K() + B.d_K() + floor);
          const double q_phi = std::abs(A.phi - B.phi) / (A.d_phi(A.c) + B.d_phi(B.c) + floor);
          const double q_z = std::abs(A.z - B.z) / (A.d_z() + B.d_z() + floor);
          char line[256];
          std::snprintf(line, sizeof line, "%-5g %-5g %-8s/%-8s %12.3g %11.3g %13.3g %11.3g\n",
                        beta, phi0, A.solver.c_str(), B.solver.c_str(), q_tau, q_K, q_phi, q_z);
          table << line;
          if (q_tau > 1 || q_K > 1 || q_phi > 1 || q_z > 1) ok = false;
          ++compared;
        }
      }
      for (const Row& r : rows) {
        char line[256];
        std::snprintf(line, sizeof line,
                      "      %-10s tau*=%.12f K=%.12f phi*=%.9f z*=%.9f est=%.2e\n",
                      r.solver.c_str(), r.tau, r.K, r.phi, r.z, r.err);
        table << line;
      }
    }
  }
  EXPECT_GE(compared, 12) << "fewer than two solvers on some scenes";
  EXPECT_TRUE(ok) << "differences / combined error estimates (> 1 fails):\n" << table.str();
  if (ok) std::printf("%s", table.str().c_str());
}

// The field itself: u(x, t) rebuilt from the convolution integral (4) against the
// characteristic grid's snapshot, on the default scene during and after the contact.
TEST(CrossCheck, IntegralFieldMatchesCharacteristicSnapshots) {
  si::Scene s = si::default_scene();
  s.output.snapshot_times = {1.5, 3.0, 6.0};  // t* ≈ 4.24: the last is after separation
  s.output.snapshot_points = 41;
  const auto grid = si::characteristics::moc_run(s, 1.0 / 256, false, true);
  const auto hist = si::convolution::integral_run(s, 1.0 / 256);
  ASSERT_EQ(grid.snapshots.size(), 3u);
  for (const auto& snap : grid.snapshots) {
    double worst = 0, scale = 0;
    for (std::size_t q = 0; q < snap.x.size(); ++q) {
      const double u = si::convolution::reconstruct_field(s, hist, snap.x[q], snap.t).u;
      worst = std::max(worst, std::abs(u - snap.u[q]));
      scale = std::max(scale, std::abs(u));
    }
    std::printf("t = %.1f: max |u_integral − u_moc| = %.2e (max |u| = %.3f)\n", snap.t, worst, scale);
    EXPECT_LT(worst, 1e-5 * scale) << "t = " << snap.t;
  }
}

namespace {
// integral at --tol `tol` against moc at 1e-9 on `s`: both outcomes and their relative
// distance in t*, printed.
struct IntegralVsMoc {
  si::Outcome r, ref;
  double err;
};
IntegralVsMoc integral_vs_moc(const si::Scene& s, double tol) {
  const si::SolverEntry* integral = si::find_solver("integral");
  const si::SolverEntry* moc = si::find_solver("moc");
  if (!integral || !moc) throw std::runtime_error("integral or moc not registered");
  si::SolverOptions lo, hi;
  lo.tol = tol;
  hi.tol = 1e-9;
  IntegralVsMoc c{integral->solve(s, lo), moc->solve(s, hi), 0};
  c.err = std::abs(c.r.contact.duration - c.ref.contact.duration) / c.ref.contact.duration;
  std::printf("integral t* = %.10f (estimate %.2e), moc %.10f: %.2e apart\n",
              c.r.contact.duration, c.r.accuracy.error_estimate, c.ref.contact.duration, c.err);
  return c;
}
}  // namespace

// A point sliding at 0.99a (canonical scene, β = 1, v1 = a): the first steps' l'' has the
// factor 1/(a² − l'²), and integral's fixed-point step in l' overshot the wave speed there
// ("the point reached the wave speed", which eq. 2 rules out). Its step now falls back to
// the root of the step's equation inside |l'| < a (convolution/integral.cpp, inner_root).
// Measured: t* = 4.126812316 at --tol 1e-4 (estimate 6.9e-5; 0.13 s), moc 4.126795822 at
// 1e-9: 4.0e-6 apart.
TEST(CrossCheck, IntegralFollowsANearlyGrazingPointLikeMoc) {
  si::Scene s = si::canonical_scene(1, 0, 40);
  s.impactor.normal_speed = 1;
  s.impactor.tangential_speed = 0.99;
  const auto [r, ref, err] = integral_vs_moc(s, 1e-4);
  EXPECT_TRUE(r.contact.ended);
  EXPECT_LT(std::abs(r.contact.tangential_velocity), 1.0);
  EXPECT_LE(err, r.accuracy.error_estimate + ref.accuracy.error_estimate);
  EXPECT_LE(std::abs(r.contact.tangential_velocity - ref.contact.tangential_velocity),
            r.accuracy.error_estimate + ref.accuracy.error_estimate);
}

// A point sliding fast (φ0 = 73°-85°; canonical scene): the ratios of integral's bests jump after
// its first levels (levels 1-3 converged 0.002-0.02 a level, the next 0.03-0.2), so that the rate
// estimate from levels 1-3 understated the answer's error at --tol 1e-4: t*, u0' and l' were
// 2.4e-7 from moc's at β = 0.1, 77° (estimate 4.5e-8), 4.8e-8 at β = 1, 73° (1.6e-8), 6.4e-9 at
// β = √10, 81° (1.2e-9) and 6.8e-8 at β = √10, 85° (5.5e-8). With the rate floor (integral's
// rate_floor, docs/notes/estimates.md) each answer is within its estimate.
TEST(CrossCheck, IntegralsEstimateCoversAFastSlideAtALooseTolerance) {
  const struct {
    double beta, phi;
  } cases[] = {{0.1, 77}, {1, 73}, {std::sqrt(10.0), 81}, {std::sqrt(10.0), 85}};
  for (const auto& c : cases) {
    const auto [r, ref, err] = integral_vs_moc(si::canonical_scene(c.beta, c.phi, 200), 1e-4);
    const double d =
        std::max({err, std::abs(r.contact.normal_velocity - ref.contact.normal_velocity),
                  std::abs(r.contact.tangential_velocity - ref.contact.tangential_velocity)});
    std::printf("beta %.3g, phi0 %g: %.2e apart, estimates %.2e + %.2e\n", c.beta, c.phi, d,
                r.accuracy.error_estimate, ref.accuracy.error_estimate);
    EXPECT_LE(d, r.accuracy.error_estimate + ref.accuracy.error_estimate)
        << "beta " << c.beta << ", phi0 " << c.phi;
  }
}

// The nearly grazing start integral still takes (φ0 = 85°, β = 1: its levels reach 256 steps
// per μ, past the ~2·3/θ = 69 its up-front rule asks for; probe_required_levels) agrees with
// moc within the two estimates.
TEST(CrossCheck, IntegralAnswersAGrazingStartItCanResolveLikeMoc) {
  const auto [r, ref, err] = integral_vs_moc(si::canonical_scene(1, 85, 1e9), 1e-6);
  EXPECT_LE(r.accuracy.error_estimate, 1e-6);
  EXPECT_LE(err, r.accuracy.error_estimate + ref.accuracy.error_estimate);
}
