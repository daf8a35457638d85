// bench/bench_integral.cpp — the convolution-integral solver: what a digit costs, and
// what its building blocks cost.
//
// What it measures and why:
//  1. Work–precision on the default scene (β = 1, φ0 = 45°, V0 = a), integral against moc,
//     tolerances 1e-4 … 1e-10: wall time (median of repeats), the error each reports, and
//     the error it achieved against a tight reference (both solvers at 1e-12, which agree
//     to ~1e-11). The reported error must never be below the achieved one.
//  2. Central impact at β = 0.01 (τ* ≈ 186 μ, the long contact of a soft support) to 1e-6:
//     the fast FFT convolution path against the O(N²) direct quadrature, both against the
//     Laplace oracle. The target is < 0.5 s on the fast path.
//  3. Bessel functions on the kernel's range 0 ≤ z ≤ 60: glibc j0/j1 against Boost.Math
//     (policy: no promotion of double), accuracy against Boost.Math in long double and
//     speed per call.
//
// Usage: bench_integral [--repeats N] [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <boost/math/special_functions/bessel.hpp>

#include "app/registry.hpp"
#include "core/scene.hpp"
#include "validation/exact/analytic.hpp"
#include "convolution/integral.hpp"

namespace si = stringimpact;
namespace sv = stringimpact::validation;
namespace sconv = stringimpact::convolution;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class F>
double time_median(int repeats, F&& f) {
  std::vector<double> ts;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ts.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return median(ts);
}

si::Scene central(double beta) {
  si::Scene s;
  s.string.support_stiffness = beta * beta;  // canonical: ρ = T = 1, m = 2 ⇒ μ = 1, β = h
  s.impactor.mass = 2;
  s.impactor.normal_speed = 1;
  s.impactor.tangential_speed = 0;
  s.run.t_max = 1e4;
  return s;
}

using no_promote = boost::math::policies::policy<boost::math::policies::promote_double<false>>;

volatile double sink = 0;

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--quick")) quick = true;
    else {
      std::fprintf(stderr, "usage: bench_integral [--repeats N] [--quick]\n");
      return 2;
    }
  }
  const si::SolverEntry* moc = si::find_solver("moc");
  const si::SolverEntry* integral = si::find_solver("integral");
  if (!moc || !integral) return 1;

  // ---- 1. work–precision, default scene ---------------------------------------------
  const si::Scene scene = si::default_scene();
  si::SolverOptions ref_opt;
  ref_opt.tol = 1e-12;
  const si::Outcome ref_m = moc->solve(scene, ref_opt);
  const si::Outcome ref_i = integral->solve(scene, ref_opt);
  const double tau_ref = ref_i.contact.duration, K_ref = ref_i.contact.restitution;
  std::printf("1. work-precision, default scene (beta = 1, phi0 = 45 deg, V0 = a)\n");
  std::printf("   reference tau* = %.13f (integral 1e-12) vs %.13f (moc 1e-12): diff %.1e\n",
              tau_ref, ref_m.contact.duration, std::abs(tau_ref - ref_m.contact.duration));
  std::printf("   reference K    = %.13f (integral 1e-12) vs %.13f (moc 1e-12): diff %.1e\n\n",
              K_ref, ref_m.contact.restitution, std::abs(K_ref - ref_m.contact.restitution));
  std::printf("   %-9s %-6s %11s %13s %13s %13s %8s %7s\n", "solver", "tol", "wall [ms]",
              "|dtau|/tau", "|dK|", "estimate", "N/mu", "levels");
  for (double tol = 1e-4; tol >= 1e-10 * 0.99; tol /= 100) {
    for (const si::SolverEntry* e : {integral, moc}) {
      si::SolverOptions o;
      o.tol = tol;
      si::Outcome out;
      const double wall = time_median(repeats, [&] { out = e->solve(scene, o); });
      const double dt = std::abs(out.contact.duration - tau_ref) / tau_ref;
      const double dK = std::abs(out.contact.restitution - K_ref);
      std::printf("   %-9s %-6.0e %11.3f %13.2e %13.2e %13.2e %8lld %7d%s\n", e->name.c_str(), tol,
                  wall * 1e3, dt, dK, out.accuracy.error_estimate, out.cost.resolution,
                  out.cost.levels, dt > out.accuracy.error_estimate ? "  <- estimate too small" : "");
    }
  }

  // ---- 2. central impact, beta = 0.01, to 1e-6 ----------------------------------------
  const double beta = 0.01;
  const sv::CentralEnd oracle = sv::central_impact_end(beta);
  std::printf("\n2. central impact, beta = %.2f, tol 1e-6: tau* = %.14f, K = %.14e (oracle)\n", beta,
              oracle.tau_star, oracle.w_dot * oracle.w_dot);
  std::printf("   %-18s %11s %13s %13s %13s %8s %12s\n", "path", "wall [s]", "|dtau|/tau", "|dK|",
              "estimate", "N/mu", "work");
  for (sconv::IntegralPath p : {sconv::IntegralPath::FastConvolution, sconv::IntegralPath::DirectQuadrature}) {
    if (quick && p == sconv::IntegralPath::DirectQuadrature) continue;
    sconv::IntegralSolver s;
    s.discretisation.path = p;
    s.discretisation.max_work = 20'000'000'000LL;
    si::SolverOptions o;
    o.tol = 1e-6;
    si::Outcome out;
    const int reps = p == sconv::IntegralPath::FastConvolution ? repeats : 1;
    const double wall = time_median(reps, [&] { out = s.solve(central(beta), o); });
    std::printf("   %-18s %11.4f %13.2e %13.2e %13.2e %8lld %12lld\n", out.cost.path.c_str(), wall,
                std::abs(out.contact.duration - oracle.tau_star) / oracle.tau_star,
                std::abs(out.contact.restitution - oracle.w_dot * oracle.w_dot),
                out.accuracy.error_estimate, out.cost.resolution, out.cost.work);
  }
  // The same grid without the solver's bookkeeping: one run per level, no diagnostics.
  {
    std::printf("   single runs (no extrapolation, no diagnostics), steps per mu -> wall [s]:\n");
    for (int n : {8, 16, 32, 64}) {
      const double wf = time_median(repeats, [&] {
        sink = sconv::integral_run(central(beta), 1.0 / n, sconv::IntegralPath::FastConvolution).end.t;
      });
      double wd = -1;
      if (!quick)
        wd = time_median(1, [&] {
          sink = sconv::integral_run(central(beta), 1.0 / n, sconv::IntegralPath::DirectQuadrature,
                                  20'000'000'000LL).end.t;
        });
      std::printf("     N/mu = %3d (%6d steps): fast %.4f   direct %.4f\n", n,
                  static_cast<int>(std::ceil(oracle.tau_star * n)), wf, wd);
    }
  }

  // ---- 3. Bessel functions ------------------------------------------------------------
  std::printf("\n3. Bessel J0, J1 on 0 <= z <= 60 (reference: Boost.Math in long double)\n");
  const int M = 2'000'000;
  std::vector<double> zs(M);
  for (int i = 0; i < M; ++i) zs[i] = 60.0 * (i + 0.5) / M;
  double e_g0 = 0, e_g1 = 0, e_b0 = 0, e_b1 = 0;  // max |error|, absolute (|J| ≤ 1)
  double r_g0 = 0, r_g1 = 0, r_b0 = 0, r_b1 = 0;  // max relative error where |J| > 0.1
  for (int i = 0; i < M; i += 7) {
    const double z = zs[i];
    const long double J0 = boost::math::cyl_bessel_j(0, static_cast<long double>(z));
    const long double J1 = boost::math::cyl_bessel_j(1, static_cast<long double>(z));
    const double g0 = ::j0(z), g1 = ::j1(z);
    const double b0 = boost::math::cyl_bessel_j(0, z, no_promote());
    const double b1 = boost::math::cyl_bessel_j(1, z, no_promote());
    auto upd = [](double& ea, double& er, double v, long double ref) {
      const double e = static_cast<double>(std::abs(v - ref));
      ea = std::max(ea, e);
      if (std::abs(ref) > 0.1) er = std::max(er, e / static_cast<double>(std::abs(ref)));
    };
    upd(e_g0, r_g0, g0, J0); upd(e_g1, r_g1, g1, J1);
    upd(e_b0, r_b0, b0, J0); upd(e_b1, r_b1, b1, J1);
  }
  auto per_call = [&](auto&& f) {
    return time_median(repeats, [&] {
      double s = 0;
      for (int i = 0; i < M; ++i) s += f(zs[i]);
      sink = s;
    }) / M * 1e9;
  };
  const double t_g0 = per_call([](double z) { return ::j0(z); });
  const double t_g1 = per_call([](double z) { return ::j1(z); });
  const double t_b0 = per_call([](double z) { return boost::math::cyl_bessel_j(0, z, no_promote()); });
  const double t_b1 = per_call([](double z) { return boost::math::cyl_bessel_j(1, z, no_promote()); });
  const double t_bp = per_call([](double z) { return boost::math::cyl_bessel_j(1, z); });
  std::printf("   %-28s %12s %16s %10s\n", "function", "max |err|", "max rel (|J|>.1)", "ns/call");
  std::printf("   %-28s %12.2e %16.2e %10.1f\n", "glibc j0", e_g0, r_g0, t_g0);
  std::printf("   %-28s %12.2e %16.2e %10.1f\n", "boost J0 (no promotion)", e_b0, r_b0, t_b0);
  std::printf("   %-28s %12.2e %16.2e %10.1f\n", "glibc j1", e_g1, r_g1, t_g1);
  std::printf("   %-28s %12.2e %16.2e %10.1f\n", "boost J1 (no promotion)", e_b1, r_b1, t_b1);
  std::printf("   %-28s %12s %16s %10.1f\n", "boost J1 (default policy)", "-", "-", t_bp);
  return 0;
}
