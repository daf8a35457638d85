// bench/bench_spectral.cpp — work–precision of spectral vs moc on the default scene, and
// the convergence of the spectral solver in M at fixed resolution, with and without the
// kink correction.
// Usage: bench_spectral [--max-tol-exp N]  (tolerances 1e-3 … 1e-N, default N = 6; the
// spectral --tol path takes ~4 s at 1e-6 on the default scene)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "app/registry.hpp"
#include "core/scene.hpp"
#include "spectral/spectral.hpp"
#include "validation/exact/analytic.hpp"

namespace si = stringimpact;

int main(int argc, char** argv) {
  int max_exp = 6;
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--max-tol-exp") && i + 1 < argc) max_exp = std::atoi(argv[++i]);
  const si::Scene scene = si::default_scene();
  const si::SolverEntry* moc = si::find_solver("moc");
  const si::SolverEntry* spec = si::find_solver("spectral");
  if (!moc || !spec) return 1;
  si::SolverOptions ro;
  ro.tol = 1e-12;
  const si::Outcome ref = moc->solve(scene, ro);
  std::printf("reference moc tol 1e-12: tau* %.12f K %.12f\n\n", ref.contact.duration,
              ref.contact.restitution);
  std::printf("%-9s %8s %12s %12s %12s %12s %8s\n", "solver", "tol", "wall_ms", "err_tau*",
              "err_K", "estimate", "res");
  for (int e = 3; e <= max_exp; ++e) {
    const double tol = std::pow(10.0, -e);
    for (const si::SolverEntry* s : {moc, spec}) {
      si::SolverOptions o;
      o.tol = tol;
      const auto t0 = std::chrono::steady_clock::now();
      const si::Outcome out = s->solve(scene, o);
      const double ms =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e3;
      std::printf("%-9s %8.0e %12.2f %12.2e %12.2e %12.2e %8lld\n", std::string(s->name).c_str(), tol, ms,
                  std::abs(out.contact.duration - ref.contact.duration),
                  std::abs(out.contact.restitution - ref.contact.restitution),
                  out.accuracy.error_estimate, out.cost.resolution);
    }
  }
  std::printf("\nspectral convergence in M, default scene (vs moc tol 1e-12):\n");
  std::printf("%8s %12s %12s %14s\n", "M", "err_tau*", "err_K", "tau* no-corr");
  for (int M = 256; M <= 8192; M *= 2) {
    si::spectral::SpectralSettings st;
    st.modes = M;
    st.horizon = 4.9;
    const auto r = si::spectral::spectral_run(scene, st);
    const auto c = si::summarize(scene, r.end, r.ended);
    st.kink_correction = false;
    const auto r0 = si::spectral::spectral_run(scene, st);
    std::printf("%8d %12.2e %12.2e %14.6f\n", M, std::abs(c.duration - ref.contact.duration),
                std::abs(c.restitution - ref.contact.restitution), r0.end.t);
  }
  std::printf("(without the correction the Gibbs oscillation of the truncated series makes the\n"
              " force cross zero right after the impact: a spurious contact end ~9 steps in, at every M)\n");
  // h = 0, 30°: exact closed form, with and without the correction.
  si::Scene h0 = scene;
  h0.string.support_stiffness = 0;
  h0.impactor.normal_speed = 0.8 * std::cos(3.141592653589793 / 6);
  h0.impactor.tangential_speed = 0.8 * std::sin(3.141592653589793 / 6);
  h0.run.t_max = 2.0;
  std::printf("\nspectral convergence in M, h = 0, 30 deg, t = 2 (vs closed form):\n");
  std::printf("%8s %12s %12s %12s %12s\n", "M", "u0 corr", "l' corr", "u0 no-corr", "l' no-corr");
  for (int M = 256; M <= 8192; M *= 2) {
    double e[4];
    for (int q = 0; q < 2; ++q) {
      si::spectral::SpectralSettings st;
      st.modes = M;
      st.horizon = 2.0;
      st.kink_correction = q == 0;
      // Without the correction the scheme is unstable (spectral.hpp): a failure is a result.
      try {
        const auto r = si::spectral::spectral_run(h0, st);
        const auto ex = si::validation::h0_state(h0, r.end.t);
        e[2 * q] = std::abs(r.end.u0 - ex.u0);
        e[2 * q + 1] = std::abs(r.end.w - ex.w);
      } catch (const si::SolverError&) {
        e[2 * q] = e[2 * q + 1] = std::numeric_limits<double>::quiet_NaN();
      }
    }
    std::printf("%8d %12.2e %12.2e %12.2e %12.2e\n", M, e[0], e[1], e[2], e[3]);
  }
  std::printf("(nan: the run failed, the point reaching the wave speed)\n");
  return 0;
}
