// example_checks.hpp — what the example's program and its tests check, through the library
// API only: the conformance suite on h0-euler, and its agreement with the built-in `analytic`
// solver on the default scene without support.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "app/registry.hpp"
#include "core/contact.hpp"
#include "core/numerics/levels.hpp"
#include "core/scene.hpp"
#include "h0_euler.hpp"
#include "validation/conformance/conformance.hpp"

namespace h0euler {

// Registers h0-euler once per process (register_solver throws for a name taken).
inline const stringimpact::SolverEntry& registered() {
  static const stringimpact::SolverEntry& entry = [] () -> const stringimpact::SolverEntry& {
    stringimpact::register_solver<H0EulerSolver>();
    return *stringimpact::find_solver("h0-euler");
  }();
  return entry;
}

// The verdict of every conformance case ("pass", "fail", "skip"), from the rows.
inline std::map<std::string, std::string> case_verdicts(
    const std::vector<stringimpact::conformance::CaseResult>& rows) {
  std::map<std::string, std::vector<stringimpact::conformance::CaseResult>> by_case;
  for (const auto& r : rows) by_case[r.case_name].push_back(r);
  std::map<std::string, std::string> out;
  for (const auto& [name, rs] : by_case) out[name] = stringimpact::conformance::case_verdict(rs);
  return out;
}

// The default scene with the support removed: β = 0, φ0 = 45°, V0 = a, t_max = 100 μ.
inline stringimpact::Scene h0_default_scene() {
  return stringimpact::parse_scene(stringimpact::default_scene_toml(),
                                   {"string.support_stiffness=0"}, "<default scene, k = 0>");
}

struct Agreement {
  stringimpact::Outcome mine, exact;
  double difference = 0;  // relative, in the summary scales (core/numerics/levels.hpp)
  double bound = 0;       // the sum of the two estimates, plus the reference's 1e-12
};


inline Agreement agree_with_analytic(const stringimpact::Scene& scene, double tol) {
  using namespace stringimpact;
  SolverOptions opt;
  opt.tol = tol;
  Agreement a;
  a.mine = registered().solve(scene, opt);
  a.exact = find_solver("analytic")->solve(scene, opt);
  const PointState x = end_state(a.mine.contact), y = end_state(a.exact.contact);
  const auto p = summary_vector(x), q = summary_vector(y);
  std::array<double, 5> d{};
  for (int i = 0; i < 5; ++i) d[i] = p[i] - q[i];
  a.difference = relative_error(d, y, scene.mass_ratio_time(), scene.impactor.speed());
  a.bound = a.mine.accuracy.error_estimate + a.exact.accuracy.error_estimate +
            conformance::reference_accuracy;
  return a;
}

}  // namespace h0euler
