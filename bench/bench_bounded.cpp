// bench/bench_bounded.cpp — work–precision on strings with fixed ends.
//
// What it measures and why:
//  1. Seed 001's canonical central impact (ρ = T = 1, ends at ±1, V = 1, mass 2β) at
//     β = 1 (two contacts) and β = 10: for each solver that supports it (moc, spectral)
//     and tolerances 1e-4 … 1e-10, the wall time (median of repeats), the error it reports
//     and the error it made on τ3, K = u0'/V and the last contact's end, against the exact
//     method of steps (`analytic`).
//  2. `critical` with moc over mass ∈ (0, 56] at --tol 1e-9 (the six jumps of τ3(β)):
//     time and the largest distance of β_n from the exact values.
//
// Usage: bench_bounded [--repeats N] [--solvers moc,spectral] [--max-tol-exp N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "app/critical.hpp"
#include "app/registry.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

si::Scene canonical(double beta) {
  return si::canonical_bounded_scene(beta);
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5, max_exp = 10;
  std::string solvers = "moc,spectral";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--solvers") && i + 1 < argc) solvers = argv[++i];
    else if (!std::strcmp(argv[i], "--max-tol-exp") && i + 1 < argc) max_exp = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_bounded [--repeats N] [--solvers LIST] [--max-tol-exp N]\n");
      return 2;
    }
  }
  const si::SolverEntry* exact = si::find_solver("analytic");
  // "estimate" is the first contact's (accuracy.error_estimate, relative); "est last end" the
  // last contact's own estimate (contacts.back().error_estimate, relative to its end) times
  // that end: the bound its "err last end" is held to.
  std::printf("| solver | beta | tol | wall ms | err tau3 | err K | err last end | est last end | estimate | contacts |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (double beta : {1.0, 10.0}) {
    const si::Scene s = canonical(beta);
    si::SolverOptions xo;
    xo.tol = 1e-12;
    const si::Outcome ref = exact->solve(s, xo);
    for (const char* name : {"moc", "spectral"}) {
      if (solvers.find(name) == std::string::npos) continue;
      const si::SolverEntry* e = si::find_solver(name);
      if (!e || !e->supports(s)) {
        std::printf("| %s | %g | - | refuses: %s |\n", name, beta,
                    e ? e->supports(s).reason.c_str() : "not registered");
        continue;
      }
      for (int k = 4; k <= max_exp; ++k) {
        si::SolverOptions o;
        o.tol = std::pow(10.0, -k);
        std::vector<double> times;
        si::Outcome out;
        try {
          for (int r = 0; r < repeats; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            out = e->solve(s, o);
            times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          }
        } catch (const std::exception& ex) {
          std::printf("| %s | %g | 1e-%d | failed: %s |\n", name, beta, k, ex.what());
          break;
        }
        const double last = out.contacts.empty() ? out.contact.duration : out.contacts.back().end;
        const double last_ref = ref.contacts.empty() ? ref.contact.duration : ref.contacts.back().end;
        char last_err[32] = "count differs";
        if (out.contacts.size() == ref.contacts.size())
          std::snprintf(last_err, sizeof last_err, "%.1e", std::abs(last - last_ref));
        const double last_est = out.contacts.empty()
                                    ? out.accuracy.error_estimate * out.contact.duration
                                    : out.contacts.back().error_estimate * out.contacts.back().end;
        std::printf("| %s | %g | 1e-%d | %.2f | %.1e | %.1e | %s | %.1e | %.1e | %zu |\n", name,
                    beta, k, 1e3 * median(times),
                    std::abs(out.contact.duration - ref.contact.duration),
                    std::abs(out.contact.normal_velocity - ref.contact.normal_velocity), last_err,
                    last_est, out.accuracy.error_estimate,
                    std::max<std::size_t>(1, out.contacts.size()));
      }
    }
  }
  // 2. The jumps with moc.
  if (solvers.find("moc") != std::string::npos) {
    const double exact_beta[] = {1.7283321887618, 4.1511635071159, 7.3713720770940,
                                 11.4051030110166, 16.2529282848973, 21.9141813733021};
    const si::SolverEntry* moc = si::find_solver("moc");
    si::SolverOptions o;
    o.tol = 1e-9;
    o.first_contact_only = true;
    si::CriticalOptions c;
    c.noise = 1e-9;
    c.xtol = 1e-9;
    si::ScanStats st;
    const auto t0 = std::chrono::steady_clock::now();
    const auto jumps = si::find_jumps(
        canonical(1), "impactor.mass", 0, 56,
        [&](const si::Scene& sc) { return moc->solve(sc, o).contact.duration; }, c, &st);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double worst = 0;
    for (std::size_t n = 0; n < jumps.size() && n < 6; ++n)
      worst = std::max(worst, std::abs(jumps[n].value / 2 - exact_beta[n]));
    std::printf("\ncritical with moc over mass (0, 56], --tol 1e-9: %zu jumps, %zu solves, %.2f s, "
                "max |beta_n - exact| = %.1e\n", jumps.size(), st.evaluations, secs, worst);
  }
  return 0;
}
