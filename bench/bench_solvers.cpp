// bench/bench_solvers.cpp — work–precision of every registered solver, read from the
// registry (a solver added there, in-tree or by register_solver, is benched with no edit
// here).
//
// For each scene (the default scene; central impact at β = 1; a bounded central impact) and
// each solver that supports it: --tol 1e-3 … 1e-8, the solve time (median of repeats), the
// error it claims and the error it made against the `analytic` reference (exact to ~1e-12,
// on the default scene moc at --tol 1e-11). Then, per scene, each solver's most accurate
// point against the time moc needs for an error at least as small: the ratio at equal error.
//
// Usage: bench_solvers [--repeats N] [--max-seconds S]  (S: skip tighter tolerances of a
// solver once one solve took longer; default 5)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "app/registry.hpp"
#include "core/numerics/levels.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The error of an outcome against a reference outcome, in the summary's relative scales.
double error_against(const si::Scene& s, const si::Outcome& o, const si::Outcome& ref) {
  const si::PointState a = si::end_state(o.contact), b = si::end_state(ref.contact);
  const auto va = si::summary_vector(a), vb = si::summary_vector(b);
  std::array<double, 5> d{};
  for (int q = 0; q < 5; ++q) d[q] = va[q] - vb[q];
  return si::relative_error(d, b, s.mass_ratio_time(), s.impactor.speed());
}

struct Point {
  std::string solver;
  double tol = 0, error = 0, estimate = 0, seconds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  double max_seconds = 5;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--max-seconds") && i + 1 < argc) max_seconds = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_solvers [--repeats N] [--max-seconds S]\n");
      return 2;
    }
  }
  struct Case {
    const char* name;
    si::Scene scene;
    const char* reference;
    double ref_tol;
  };
  si::Scene bounded = si::canonical_bounded_scene(1, 100);
  const std::vector<Case> cases = {
      {"default scene (beta 1, 45 deg)", si::default_scene(), "moc", 1e-11},
      {"central impact, beta 1", si::canonical_scene(1, 0, 10), "analytic", 1e-12},
      {"bounded central impact, beta 1 (seed 001)", bounded, "analytic", 1e-12},
  };
  const double tols[] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};
  for (const Case& c : cases) {
    si::SolverOptions ro;
    ro.tol = c.ref_tol;
    ro.first_contact_only = true;
    const si::Outcome ref = si::find_solver(c.reference)->solve(c.scene, ro);
    std::printf("\n== %s (reference: %s, estimate %.1e)\n", c.name, c.reference,
                ref.accuracy.error_estimate);
    std::printf("%-10s %-8s %-10s %-10s %-10s\n", "solver", "--tol", "error", "estimate", "seconds");
    std::vector<Point> pts;
    for (const si::SolverEntry& e : si::solver_registry()) {
      if (!e.supports(c.scene)) {
        std::printf("%-10s refuses: %.160s\n", e.name.c_str(), e.supports(c.scene).reason.c_str());
        continue;
      }
      if (!e.traits.order) continue;  // exact: no work–precision trade
      for (double tol : tols) {
        si::SolverOptions o;
        o.tol = tol;
        o.first_contact_only = true;
        std::vector<double> times;
        si::Outcome out;
        bool ok = true;
        for (int r = 0; r < repeats && ok; ++r) {
          const auto t0 = std::chrono::steady_clock::now();
          try {
            out = e.solve(c.scene, o);
          } catch (const std::exception& x) {
            std::printf("%-10s %-8.0e stops: %.160s\n", e.name.c_str(), tol, x.what());
            ok = false;
          }
          times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          if (times.back() > max_seconds) break;
        }
        if (!ok) break;
        Point p{e.name, tol, error_against(c.scene, out, ref), out.accuracy.error_estimate, median(times)};
        std::printf("%-10s %-8.0e %-10.2e %-10.2e %-10.4f\n", p.solver.c_str(), tol, p.error,
                    p.estimate, p.seconds);
        pts.push_back(p);
        if (p.seconds > max_seconds) break;
      }
    }
    // Equal error: for each solver's most accurate point (error E, time T), the time moc
    // needs for an error ≤ E (its cheapest point that reaches it), and T over that.
    std::printf("-- at equal error (each solver's most accurate point against moc's cheapest "
                "point at least as accurate):\n");
    for (const si::SolverEntry& e : si::solver_registry()) {
      const Point* best = nullptr;
      for (const Point& p : pts)
        if (p.solver == e.name && (!best || p.error < best->error)) best = &p;
      if (!best) continue;
      double moc_time = std::numeric_limits<double>::infinity();
      for (const Point& p : pts)
        if (p.solver == "moc" && p.error <= best->error) moc_time = std::min(moc_time, p.seconds);
      if (std::isfinite(moc_time))
        std::printf("   %-10s error %.2e in %.4f s; moc %.4f s: ratio %.0f\n", e.name.c_str(),
                    best->error, best->seconds, moc_time, best->seconds / moc_time);
      else
        std::printf("   %-10s error %.2e in %.4f s; moc does not reach it here\n", e.name.c_str(),
                    best->error, best->seconds);
    }
  }
  return 0;
}
