// main.cpp — registers the out-of-tree solver h0-euler, runs the conformance suite on it
// (quick) and prints the table, then solves the default scene without support through the
// registry and compares with the built-in `analytic` solver. Exit status 1 if a case fails or
// the two disagree by more than their estimates.
#include <cstdio>

#include "example_checks.hpp"

int main() {
  using namespace stringimpact;
  const SolverEntry& entry = h0euler::registered();
  std::printf("registered %s: %s\n\n", entry.name.c_str(), entry.summary.c_str());

  // The suite takes the solvers as an argument: h0-euler, checked against every registered one.
  const auto rows = conformance::run_all(conformance::as_solver(entry),
                                         conformance::solvers_from(solver_registry()),
                                         /*quick=*/true);
  std::fputs(conformance::format_table(rows).c_str(), stdout);
  int failures = 0;
  std::printf("\n");
  for (const auto& [name, verdict] : h0euler::case_verdicts(rows)) {
    std::printf("case %-17s %s\n", name.c_str(), verdict.c_str());
    failures += verdict == "fail";
  }

  const double tol = 1e-8;
  const h0euler::Agreement a = h0euler::agree_with_analytic(h0euler::h0_default_scene(), tol);
  std::printf(
      "\ndefault scene, k = 0, --tol %.0e, at t_max = %g:\n"
      "  h0-euler  u0' = %.12f  l' = %.12f  slide = %.10f  estimate %.2e (%s, n = %lld)\n"
      "  analytic  u0' = %.12f  l' = %.12f  slide = %.10f  estimate %.2e\n"
      "  difference %.2e <= bound %.2e: %s\n",
      tol, a.mine.contact.duration, a.mine.contact.normal_velocity,
      a.mine.contact.tangential_velocity, a.mine.contact.slide, a.mine.accuracy.error_estimate,
      a.mine.accuracy.method.c_str(), a.mine.cost.resolution, a.exact.contact.normal_velocity,
      a.exact.contact.tangential_velocity, a.exact.contact.slide, a.exact.accuracy.error_estimate,
      a.difference, a.bound, a.difference <= a.bound ? "agree" : "DISAGREE");
  failures += !(a.difference <= a.bound);
  return failures == 0 ? 0 : 1;
}
