// bench/bench_spectral.cpp — work–precision of spectral vs moc on the default scene, and
// the convergence of the spectral solver in M at fixed resolution.
// Usage: bench_spectral [--max-tol-exp N]  (tolerances 1e-3 … 1e-N, default N = 5: the
// spectral --tol path needs ~2 min at 1e-6, see the issue-3 report)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "app/registry.hpp"
#include "core/scene.hpp"
#include "spectral/spectral.hpp"

namespace si = stringimpact;

int main(int argc, char** argv) {
  int max_exp = 5;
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
  std::printf("\nspectral convergence in M (kink correction on), default scene:\n");
  std::printf("%8s %12s %12s\n", "M", "err_tau*", "err_K");
  for (int M = 256; M <= 8192; M *= 2) {
    si::spectral::SpectralSettings st;
    st.modes = M;
    st.horizon = 4.8;
    const auto r = si::spectral::spectral_run(scene, st);
    const auto c = si::summarize(scene, r.end, r.ended);
    std::printf("%8d %12.2e %12.2e\n", M, std::abs(c.duration - ref.contact.duration),
                std::abs(c.restitution - ref.contact.restitution));
  }
  std::printf("(without the correction the truncated-series coupling is unstable: not run)\n");
  return 0;
}
