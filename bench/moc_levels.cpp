// bench/moc_levels.cpp — moc's raw levels on a step map of your choice, for checking a claim
// where no other solver answers (the long grazing contact at β = 1e-3, 85°; the slide towards
// a fixed end).
//
// What it prints: for n = N0, 2 N0, …, one raw run (no extrapolation) of the first contact
// at Δσ = μ/n on the map asked for, in the solver's units (μ = 1, a = 1, x from the impact):
// t*, u0'(t*), l'(t*), the grid-cell updates, the wall time and the run's own rounding floor
// of t* (relative; the force's noise at its zero, moc.hpp "GRADED STEPS"). Differences
// between levels far above the floor are discretisation error; at the floor they are noise.
//
// Usage: moc_levels [--set key=value ...] [--n0 N0] [--levels K]
//                   [--growth L --ratio W]           graded map (infinite strings)
//                   [--refine t1,t2,s,R ...]         refined stretches (moc.hpp)
//                   [--uniform]                      plain Δσ (the default without the above)
// The scene is the built-in default with the --set overrides (as `stringimpact run --set`).
// Example (the extremes matrix's β = 1e-3, 85° cell; the solver's own map has L = 4, W = 1/β):
//   moc_levels --set string.support_stiffness=1e-6 --set impactor.angle_deg=85
//              --set run.t_max=1e9 --growth 4 --ratio 1000 --n0 32 --levels 6
// (one command line).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "characteristics/moc.hpp"
#include "core/scene.hpp"
#include "core/units.hpp"

namespace si = stringimpact;
using si::characteristics::Refinement;
using si::characteristics::StepMap;

int main(int argc, char** argv) {
  std::vector<std::string> sets;
  int n0 = 32, levels = 6;
  StepMap map;
  const auto usage = [] {
    std::fprintf(stderr,
                 "usage: moc_levels [--set key=value ...] [--n0 N] [--levels K] [--growth L "
                 "--ratio W] [--refine t1,t2,s,R ...] [--uniform]\n");
    return 2;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--set" && has) sets.emplace_back(argv[++i]);
    else if (a == "--n0" && has) n0 = std::atoi(argv[++i]);
    else if (a == "--levels" && has) levels = std::atoi(argv[++i]);
    else if (a == "--growth" && has) map.growth_length = std::atof(argv[++i]);
    else if (a == "--ratio" && has) map.max_ratio = std::atof(argv[++i]);
    else if (a == "--uniform") map = StepMap{};
    else if (a == "--refine" && has) {
      Refinement r;
      if (std::sscanf(argv[++i], "%lf,%lf,%lf,%lf", &r.t1, &r.t2, &r.s, &r.R) != 4 ||
          !(r.s > 0) || !(r.R >= 1) || !(r.t2 > r.t1))
        return usage();
      map.refine.push_back(r);
    } else {
      return usage();
    }
  }
  if (n0 < 1 || levels < 1 || levels > 16 || (map.graded() && map.refined())) return usage();
  si::Scene scene;
  try {
    const si::Scene user = si::parse_scene(si::default_scene_toml(), sets, "<default scene>");
    si::UnitScales scales;
    scene = si::to_canonical(user, scales);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "moc_levels: %s\n", e.what());
    return 2;
  }
  std::printf("| n | t* | u0'(t*) | l'(t*) | cells | s | floor |\n|---|---|---|---|---|---|---|\n");
  for (int k = 0; k < levels; ++k) {
    const int n = n0 << k;
    map.dt = 1.0 / n;  // μ = 1 in the canonical units
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const auto r = si::characteristics::moc_run(scene, map, false, false, true);
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("| %d | %.12f | %.12f | %.12f | %lld | %.2f | %.2e |\n", n, r.end.t, r.end.v,
                  r.end.w, r.cells, s, r.end_rounding);
    } catch (const std::exception& e) {
      std::printf("| %d | failed: %s |\n", n, e.what());
    }
    std::fflush(stdout);
  }
  return 0;
}
