// bench/bench_moc.cpp — work–precision of the characteristic solver on the default scene.
//
// What it measures and why:
//  1. For tolerances 1e-4 … 1e-10, `moc` in process: the wall time (median of repeats),
//     the error it reports, and the error it achieved against an independent reference:
//     the `integral` solver (system (8), Volterra) at 1e-11.
//     A researcher choosing --tol wants to know both what a digit costs and whether the
//     reported error can be trusted.
//  2. The whole `stringimpact run --solver moc --tol 1e-9 --json` process (exec + parse + solve +
//     print), median over repeats: the target is 1e-9 on τ* in under 5 ms.
//
// Usage: bench_moc [--exe PATH_TO_stringimpact] [--repeats N] [--csv FILE] [--tol T (only it)]
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "app/registry.hpp"
#include "core/scene.hpp"

extern char** environ;

namespace si = stringimpact;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Wall time of one run of the CLI, stdout discarded. Returns < 0 on failure.
double time_process(const std::string& exe, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid;
  if (posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  waitpid(pid, &status, 0);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  posix_spawn_file_actions_destroy(&fa);
  return (WIFEXITED(status) && WEXITSTATUS(status) == 0) ? dt : -1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string exe = "./stringimpact", csv;
  double only_tol = 0;  // --tol T: that tolerance only (for a profiler)
  int repeats = 15;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--exe") && i + 1 < argc) exe = argv[++i];
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
    else if (!std::strcmp(argv[i], "--tol") && i + 1 < argc) only_tol = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_moc [--exe PATH] [--repeats N] [--csv FILE] [--tol T]\n");
      return 2;
    }
  }
  const si::Scene scene = si::default_scene();
  const si::SolverEntry* moc = si::find_solver("moc");
  if (!moc) return 1;

  const si::SolverEntry* integral = si::find_solver("integral");
  if (!integral) return 1;
  si::SolverOptions ref_opt;
  ref_opt.tol = 1e-11;
  const si::Outcome ref = integral->solve(scene, ref_opt);
  std::printf("moc work-precision, default scene (beta = 1, phi0 = 45 deg, V0 = a)\n");
  std::printf("reference: integral at tol 1e-11: tau* = %.15f, K = %.15f (estimate %.1e)\n\n",
              ref.contact.duration, ref.contact.restitution, ref.accuracy.error_estimate);
  std::printf("%8s %12s %12s %12s %12s %8s %10s\n", "tol", "wall_ms", "err_tau*", "err_K",
              "estimate", "N/mu", "cells");
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    out << "tol,wall_seconds,error_tau,error_K,error_estimate,resolution,cells\n";
  }
  std::vector<double> tols{1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  if (only_tol > 0) tols = {only_tol};
  for (double tol : tols) {
    si::SolverOptions opt;
    opt.tol = tol;
    std::vector<double> times;
    si::Outcome o;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      o = moc->solve(scene, opt);
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const double et = std::abs(o.contact.duration - ref.contact.duration) / ref.contact.duration;
    const double eK = std::abs(o.contact.restitution - ref.contact.restitution);
    const double wall = median(times);
    std::printf("%8.0e %12.3f %12.2e %12.2e %12.2e %8lld %10lld\n", tol, wall * 1e3, et, eK,
                o.accuracy.error_estimate, o.cost.resolution, o.cost.work);
    if (out) out << tol << ',' << wall << ',' << et << ',' << eK << ',' << o.accuracy.error_estimate << ','
                 << o.cost.resolution << ',' << o.cost.work << '\n';
  }

  std::vector<double> proc;
  for (int r = 0; r < repeats; ++r) {
    const double t = time_process(exe, {"run", "--solver", "moc", "--tol", "1e-9", "--json"});
    if (t < 0) {
      std::printf("\nwhole process: could not run '%s' (pass --exe)\n", exe.c_str());
      return 0;
    }
    proc.push_back(t);
  }
  std::printf("\nwhole process `stringimpact run --solver moc --tol 1e-9 --json`: median %.2f ms, min %.2f ms "
              "over %d runs (target: < 5 ms)\n",
              median(proc) * 1e3, *std::min_element(proc.begin(), proc.end()) * 1e3, repeats);
  return 0;
}
