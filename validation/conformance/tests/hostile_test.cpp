// validation/conformance/tests/hostile_test.cpp — issue 9's reproducers, through the registry (the path
// the CLI takes): every solver either does not support the scene (with a reason), refuses it
// before working (SolverError "refused before …"), or answers right. A right answer is checked
// against the same physics in other units: the solvers run in canonical units
// (core/units.hpp), so a scene in units of 1e17 or at position 1e17 must give the canonical
// scene's numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "app/registry.hpp"
#include "core/contact.hpp"
#include "core/scene.hpp"

namespace si = stringimpact;

namespace {

si::Scene with(const std::vector<std::string>& sets, bool bounded = false) {
  static const char* bounded_toml = R"([string]
density = 1.0
tension = 1.0
left_end = -1.0
right_end = 1.0
[impactor]
mass = 2.0
normal_speed = 1.0
tangential_speed = 0.0
[run]
t_max = 100.0
)";
  return bounded ? si::parse_scene(bounded_toml, sets) : si::parse_scene(si::default_scene_toml(), sets);
}

si::SolverOptions tol(double t) {
  si::SolverOptions o;
  o.tol = t;
  return o;
}

// What one solver does with a scene: "unsupported", "refused" (before working), "failed"
// (another SolverError), or "solved".
struct Verdict {
  std::string kind, message;
  si::Outcome outcome;
};
Verdict judge(const si::SolverEntry& e, const si::Scene& sc, const si::SolverOptions& opt) {
  if (const si::Support s = e.supports(sc); !s) {
    EXPECT_FALSE(s.reason.empty()) << e.name;
    return {"unsupported", s.reason, {}};
  }
  try {
    return {"solved", "", e.solve(sc, opt)};
  } catch (const si::SolverError& err) {
    const std::string m = err.what();
    return {m.find("refused") != std::string::npos ? "refused" : "failed", m, {}};
  }
}

bool finite(const si::ContactSummary& c) {
  return std::isfinite(c.duration) && std::isfinite(c.normal_velocity) &&
         std::isfinite(c.tangential_velocity) && std::isfinite(c.slide) &&
         std::isfinite(c.restitution) && std::isfinite(c.deflection);
}

}  // namespace

// Sizes that cannot be run are refused from the prediction (the reserve overflowed at
// t_max = 1e18; mass 1e-17 and tension 1e36 make the contact ~1e17 μ long). moc's graded
// steps (issue 11) answer the long contacts it resolves (mass 1e-6: β = 5e-7): then the answer
// is finite and claims its tolerance. Below β = 1e-9 (mass 1e-17, tension 1e36: β ~ 1e-18)
// moc refuses too: it had answered "not ended by t_max = 100" with an estimate under 1e-6,
// where the contact ends at t ≈ 1.84/h = 1.84 (analytic, central: 1.8411838).
TEST(Hostile, HugeRunsAreRefusedBeforeWorking) {
  for (const char* set : {"impactor.mass=1e-17", "string.tension=1e36", "impactor.mass=1e-6"}) {
    const si::Scene sc = with({set});
    for (const auto& e : si::solver_registry()) {
      const Verdict v = judge(e, sc, tol(1e-6));
      if (e.name == "moc" && sc.beta() >= 1e-9) {
        ASSERT_EQ(v.kind, "solved") << set << ": " << v.message;
        EXPECT_TRUE(finite(v.outcome.contact)) << set;
        EXPECT_LE(v.outcome.accuracy.error_estimate, 1e-6) << set;
        continue;
      }
      EXPECT_TRUE(v.kind == "unsupported" || v.kind == "refused")
          << set << " " << e.name << ": " << v.kind << " " << v.message;
    }
  }
}

TEST(Hostile, ResolutionOverTheLimitNamesTheLargestThatFits) {
  si::SolverOptions o;
  o.resolution = 1000000;
  const si::Scene sc = si::default_scene();
  for (const char* name : {"moc", "integral"}) {
    const Verdict v = judge(*si::find_solver(name), sc, o);
    EXPECT_EQ(v.kind, "refused") << name << ": " << v.message;
    EXPECT_NE(v.message.find("largest --resolution that fits"), std::string::npos) << v.message;
    EXPECT_EQ(v.message.find("--tol"), std::string::npos) << "not --tol when --resolution was given";
  }
}

// t_max = 1e18 on a contact that ends: the same answer as t_max = 100.
TEST(Hostile, EnormousTmaxOnAnEndingContactIsTheUsualAnswer) {
  const si::Outcome ref = si::find_solver("moc")->solve(si::default_scene(), tol(1e-8));
  const Verdict v = judge(*si::find_solver("moc"), with({"run.t_max=1e18"}), tol(1e-8));
  ASSERT_EQ(v.kind, "solved") << v.message;
  EXPECT_NEAR(v.outcome.contact.duration, ref.contact.duration, 1e-9);
  EXPECT_NEAR(v.outcome.contact.restitution, ref.contact.restitution, 1e-9);
}

// The impact at x = 1e17: z* was 16 (the slide lost to l(t*) − 1e17); it is 2.176…, as at 0.
TEST(Hostile, FarImpactPositionKeepsTheSlide) {
  for (const char* name : {"moc", "integral", "spectral"}) {
    const si::SolverEntry& e = *si::find_solver(name);
    const double t = name == std::string("spectral") ? 1e-4 : 1e-8;
    const si::Outcome ref = e.solve(si::default_scene(), tol(t));
    const Verdict v = judge(e, with({"impactor.position=1e17"}), tol(t));
    ASSERT_EQ(v.kind, "solved") << name << ": " << v.message;
    EXPECT_NEAR(v.outcome.contact.slide, ref.contact.slide, 1e-12 * std::abs(ref.contact.slide))
        << name;
    EXPECT_NEAR(v.outcome.contact.slide, 2.176434789, 3 * t * 2.18 + 1e-9) << name;
  }
}

// A bounded string far from the origin, in other units: the canonical numbers.
TEST(Hostile, BoundedSceneInOtherUnitsAndPlace) {
  const si::SolverEntry& moc = *si::find_solver("moc");
  const si::Outcome ref = moc.solve(with({}, true), tol(1e-9));
  // Lengths ×1e6 about x = 3e17, density ×1e-3, tension ×1e9 (a ×1e6: times unchanged ×1),
  // mass ×(1e-3 × 1e6) so that β = m/(2ρL) stays 1; speeds ×1e6.
  const si::Scene sc = with({"string.left_end=299999999999000000", "string.right_end=300000000001000000",
                             "impactor.position=3e17", "string.density=1e-3", "string.tension=1e9",
                             "impactor.mass=2e3", "impactor.normal_speed=1e6", "run.t_max=1e2"},
                            true);
  // The ends are 1e6 from the impact, exactly representable near 3e17 (ulp 64).
  const Verdict v = judge(moc, sc, tol(1e-9));
  ASSERT_EQ(v.kind, "solved") << v.message;
  EXPECT_NEAR(v.outcome.contact.duration, ref.contact.duration, 1e-9 * ref.contact.duration);
  EXPECT_NEAR(v.outcome.contact.normal_velocity / 1e6, ref.contact.normal_velocity, 1e-9);
  ASSERT_EQ(v.outcome.contacts.size(), ref.contacts.size());
  for (std::size_t k = 0; k < ref.contacts.size(); ++k)
    EXPECT_NEAR(v.outcome.contacts[k].end, ref.contacts[k].end, 1e-8 * ref.contacts[k].end);
}

// A support beyond what a solver resolves is refused up front, naming the limit (moc gave
// K = 7.03 at k = 1e308, 13.06 at 1e30); within it, the answer tends to K → 1, τ* → π/√β.
TEST(Hostile, StiffSupportBeyondTheLimitIsUnsupported) {
  for (const char* k : {"string.support_stiffness=1e308", "string.support_stiffness=1e30"}) {
    for (const auto& e : si::solver_registry()) {
      const Verdict v = judge(e, with({k, "impactor.angle_deg=0"}), tol(1e-6));
      EXPECT_EQ(v.kind, "unsupported") << k << " " << e.name << ": " << v.message;
      const bool names_limit = v.message.find("above") != std::string::npos ||
                               v.message.find("limit") != std::string::npos ||
                               v.message.find("in [") != std::string::npos;
      EXPECT_TRUE(names_limit) << "names the limit: " << v.message;
    }
  }
  const Verdict v = judge(*si::find_solver("moc"), with({"string.support_stiffness=1e8",
                                                         "impactor.angle_deg=0"}), tol(1e-6));
  ASSERT_EQ(v.kind, "solved") << v.message;
  EXPECT_LT(v.outcome.contact.restitution, 1.0);
  EXPECT_NEAR(v.outcome.contact.restitution, 0.999900022654209, 1e-9);  // analytic, β = 1e4
}

// Tiny speeds: squares underflow below the documented floor, so the scene is refused there;
// just above it the answer is the canonical one (K was -nan at 1e-200).
TEST(Hostile, TinySpeed) {
  EXPECT_THROW(with({"impactor.speed=1e-200"}), si::SceneError);
  const si::SolverEntry& moc = *si::find_solver("moc");
  const si::Outcome ref = moc.solve(si::default_scene(), tol(1e-8));
  const Verdict v = judge(moc, with({"impactor.speed=1e-99"}), tol(1e-8));
  ASSERT_EQ(v.kind, "solved") << v.message;
  ASSERT_TRUE(finite(v.outcome.contact));
  // At V0 = 1e-99 a the slide along the string is linear in v2: l' stays v2, so K differs
  // from the V0 = a case; τ* too. What must hold: finite, K ≤ 1, and linear scaling of u0.
  EXPECT_LE(v.outcome.contact.restitution, 1.0);
  EXPECT_GT(v.outcome.contact.restitution, 0.0);
  const Verdict v2 = judge(moc, with({"impactor.speed=2e-99"}), tol(1e-8));
  ASSERT_EQ(v2.kind, "solved") << v2.message;
  EXPECT_NEAR(v2.outcome.contact.duration, v.outcome.contact.duration, 1e-8 * v.outcome.contact.duration);
  EXPECT_NEAR(v2.outcome.contact.normal_velocity / v.outcome.contact.normal_velocity, 2.0, 1e-8);
  (void)ref;
}

// Heavy and light points on a bounded string: refused with the reason, or right.
TEST(Hostile, BoundedExtremes) {
  const si::Scene heavy = with({"impactor.mass=1e9"}, true);
  EXPECT_EQ(judge(*si::find_solver("moc"), heavy, tol(1e-6)).kind, "unsupported");
  const si::Scene light = with({"impactor.mass=1e-300"}, true);
  EXPECT_EQ(judge(*si::find_solver("analytic"), light, tol(1e-6)).kind, "unsupported");
  EXPECT_EQ(judge(*si::find_solver("moc"), light, tol(1e-6)).kind, "refused");
  const si::Scene dense = with({"string.density=1e9"}, true);
  EXPECT_EQ(judge(*si::find_solver("moc"), dense, tol(1e-6)).kind, "refused");
  // β = m/(2ρL) = 5e4: moc agrees with the method of steps.
  const si::Scene big = with({"impactor.mass=1e5"}, true);
  const Verdict a = judge(*si::find_solver("analytic"), big, tol(1e-9));
  const Verdict m = judge(*si::find_solver("moc"), big, tol(1e-9));
  ASSERT_EQ(a.kind, "solved") << a.message;
  ASSERT_EQ(m.kind, "solved") << m.message;
  EXPECT_NEAR(m.outcome.contact.normal_velocity, a.outcome.contact.normal_velocity, 1e-9);
}

// The lower bound the predictions rest on never exceeds the exact central duration.
TEST(Hostile, ContactLowerBoundIsBelowTheExactDuration) {
  for (double beta : {1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0, 1e4}) {
    const si::Scene sc = si::canonical_scene(beta, 0, 1e7);
    const si::Outcome o = si::find_solver("analytic")->solve(sc, tol(1e-9));
    EXPECT_LT(si::contact_duration_lower_bound(sc), o.contact.duration) << beta;
    EXPECT_GT(si::contact_duration_lower_bound(sc), 0.5 * o.contact.duration) << beta;
  }
}
