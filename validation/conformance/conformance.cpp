// validation/conformance/conformance.cpp — the conformance cases (see the header for the cases and the rule).
#include "validation/conformance/conformance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/contact.hpp"
#include "core/numerics/levels.hpp"
#include "core/report.hpp"
#include "core/scene.hpp"
#include "validation/exact/analytic.hpp"
#include "validation/exact/moving_load.hpp"

namespace stringimpact::conformance {

namespace {

constexpr const char* kH0 = "h0-exact";
constexpr const char* kCentral = "central-infinite";
constexpr const char* kBounded = "central-bounded";
constexpr const char* kBalance = "balance";
constexpr const char* kOrder = "order";
constexpr const char* kSupports = "supports-honest";
constexpr const char* kCross = "cross-check";
constexpr const char* kFields = "field-output";
constexpr const char* kCompliantH0 = "compliant-h0-exact";
constexpr const char* kCompliantBounded = "compliant-bounded-exact";
constexpr const char* kCompliantRigid = "compliant-rigid-limit";
constexpr const char* kCompliantBalance = "compliant-balance";
constexpr const char* kCompliantCross = "compliant-cross-check";
constexpr const char* kMovingExact = "moving-load-exact";
constexpr const char* kMovingCross = "moving-load-cross-check";
constexpr const char* kMovingEnds = "moving-load-ends";
constexpr const char* kMovingEndsCross = "moving-load-ends-cross-check";

// The components of the summary vector (core/numerics/levels.hpp) and their scales' names.
constexpr std::array<const char*, 5> kComponent = {"t*", "u0'", "l'", "l", "u0"};

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}
std::string g(double x) { return fmt("%.6g", x); }
std::string e2(double x) { return fmt("%.2e", x); }

bool contains(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

std::string describe(const Scene& s) {
  std::string d = "beta=" + g(s.beta()) + " phi0=" + g(s.impactor.angle_deg());
  if (s.contact.compliant())
    d += " hertz K=" + g(s.contact.stiffness) + " p=" + g(s.contact.exponent) +
         (s.contact.damping > 0 ? " alpha=" + g(s.contact.damping) : "");
  if (s.impactor.prescribed()) d += " path=prescribed";
  if (s.moving_load()) {
    d += " v/a=" + g(s.impactor.tangential_speed / s.string.wave_speed());
    if (s.impactor.force > 0) d += " P=" + g(s.impactor.force);
    if (s.contact.hold) d += " held";
    if (s.impactor.massless()) d += " massless h=" + g(s.string.support_frequency());
  }
  if (s.string.infinite()) return d + " infinite";
  d += " ends";
  d += s.string.left_end ? " " + g(*s.string.left_end) : " -inf";
  d += s.string.right_end ? "/" + g(*s.string.right_end) : "/inf";
  if (s.impactor.position != 0) d += " x0=" + g(s.impactor.position);
  return d + " m=" + g(s.impactor.mass);
}

// ---- solving, with failures as data ------------------------------------------------------

struct Solve {
  bool ok = false;       // solved, every reported number finite
  bool refused = false;  // a SolverError saying "refused": a prediction of the work
  std::string error;     // why not ok
  Outcome out;
};

bool finite_outcome(const Outcome& o, std::string& what) {
  const ContactSummary& c = o.contact;
  const std::array<std::pair<const char*, double>, 10> xs = {{
      {"duration", c.duration},
      {"normal_velocity", c.normal_velocity},
      {"tangential_velocity", c.tangential_velocity},
      {"slide", c.slide},
      {"deflection", c.deflection},
      {"restitution", c.restitution},
      {"reflection_angle_deg", c.reflection_angle_deg},
      {"energy_drift", o.diagnostics.energy_drift},
      {"wave_momentum_drift", o.diagnostics.wave_momentum_drift},
      // +inf is an honest "not estimated"; NaN or a negative estimate is not.
      {"error_estimate", std::isnan(o.accuracy.error_estimate) || o.accuracy.error_estimate < 0
                             ? std::numeric_limits<double>::quiet_NaN()
                             : 0.0},
  }};
  for (const auto& [name, x] : xs)
    if (!std::isfinite(x)) {
      what = std::string("non-finite ") + name + " (" + g(x) + ")";
      return false;
    }
  return true;
}

// Solvers are deterministic: a process that runs several cases or solvers (the `validate`
// verb; cross-checks compare every pair) solves each (solver, scene, options) once. The scene
// is keyed by its record echo (scene_to_json: every key, doubles to the last digit), so a key
// added to the scene is in the key without a change here.
using CacheKey = std::tuple<std::string, std::string, double, int, bool>;
CacheKey cache_key(const std::string& solver, const Scene& s, const SolverOptions& o) {
  return {solver, scene_to_json(s).dump(), o.effective_tol(), o.resolution.value_or(0),
          o.first_contact_only};
}

Solve solve(const ConformanceSolver& e, const Scene& s, const SolverOptions& o) {
  static std::mutex mutex;
  static std::map<CacheKey, Solve> cache;
  const bool cacheable = !o.record_trace && s.output.snapshot_times.empty();
  const CacheKey key = cache_key(e.name, s, o);
  if (cacheable) {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  Solve r;
  try {
    r.out = e.solve(s, o);
    r.ok = finite_outcome(r.out, r.error);
  } catch (const SolverError& x) {
    r.error = x.what();
    r.refused = contains(r.error, "refused");
  } catch (const std::exception& x) {
    r.error = std::string("unexpected exception (not a SolverError): ") + x.what();
  }
  if (cacheable) {
    std::lock_guard<std::mutex> lock(mutex);
    cache.emplace(key, r);
  }
  return r;
}

Support supports(const ConformanceSolver& e, const Scene& s) {
  try {
    return e.supports(s);
  } catch (const std::exception& x) {
    return Support::no(std::string("supports() threw: ") + x.what());
  }
}

SolverOptions options(double tol) {
  SolverOptions o;
  o.tol = tol;
  return o;
}
double case_tol(bool quick) { return quick ? 1e-4 : SolverOptions::default_tol; }

// ---- rows -------------------------------------------------------------------------------

struct Rows {
  std::string case_name, solver;
  std::vector<CaseResult> rows;
  std::span<const ConformanceSolver> solvers;  // every solver of the run (the cross-check's others)

  CaseResult& add(std::string quantity, std::string verdict, std::string detail) {
    CaseResult r;
    r.case_name = case_name;
    r.solver = solver;
    r.quantity = std::move(quantity);
    r.verdict = std::move(verdict);
    r.detail = std::move(detail);
    rows.push_back(std::move(r));
    return rows.back();
  }
  void skip(std::string quantity, std::string why) { add(std::move(quantity), "skip", std::move(why)); }
  void fail(std::string quantity, std::string why) { add(std::move(quantity), "fail", std::move(why)); }
  // The one rule: error ≤ estimate (+ the references' own accuracy).
  void check(std::string quantity, double value, double reference, double error,
             double estimate, std::string detail, double slack = reference_accuracy) {
    const bool ok = error <= estimate + slack;  // false for a NaN on either side
    CaseResult& r = add(std::move(quantity), ok ? "pass" : "fail", std::move(detail));
    r.value = value;
    r.reference = reference;
    r.error = error;
    r.estimate = estimate;
    if (!ok) r.detail += "; error " + e2(error) + " > estimate " + e2(estimate);
  }
  // A solve that did not produce numbers: a refusal for the work is a skip (a prediction,
  // not a lie), anything else a failure.
  void not_solved(const std::string& quantity, const Scene& s, const Solve& r) {
    if (r.refused)
      skip(quantity, describe(s) + ": refused for its work: " + r.error);
    else
      fail(quantity, describe(s) + ": supported but not solved: " + r.error);
  }
};


// A case's solve of scene s: the outcome, or none with the row said (not supported: a skip;
// refused for its work: a skip; otherwise a failure).
std::optional<Outcome> attempt(Rows& rows, const ConformanceSolver& e, const Scene& s,
                               const std::string& quantity, const std::string& where,
                               const SolverOptions& o) {
  if (const Support sup = supports(e, s); !sup) {
    rows.skip(quantity, where + ": not supported: " + sup.reason);
    return std::nullopt;
  }
  Solve r = solve(e, s, o);
  if (!r.ok) {
    rows.not_solved(quantity, s, r);
    return std::nullopt;
  }
  return std::move(r.out);
}
SolverOptions first_contact(double tol) {
  SolverOptions o = options(tol);
  o.first_contact_only = true;
  return o;
}

// The bound on |ΔK| that an estimate e on u0' and l' (relative to V0) implies.
double restitution_bound(const ContactSummary& c, double V0, double e) {
  return (2 * (std::abs(c.normal_velocity) + std::abs(c.tangential_velocity)) / V0 + 2 * e) * e;
}

std::string estimate_note(const Outcome& o, double tol) {
  std::string n = "estimate " + e2(o.accuracy.error_estimate) + " (" + o.accuracy.method + ")";
  if (o.accuracy.error_estimate > tol) n += ", above --tol " + e2(tol);
  return n;
}

// Every quantity of the summary vector against an exact end state, one row each.
void check_state(Rows& rows, const Scene& s, const Outcome& o, const PointState& ref,
                 const std::vector<int>& which, const std::string& where, double tol) {
  const double mu = s.time_unit(), V0 = s.speed_scale();  // μ and V0 but for moving loads
  const auto sc = summary_scales(ref, mu, V0);
  const auto got = summary_vector(end_state(o.contact)), want = summary_vector(ref);
  static constexpr std::array<const char*, 5> scale_name = {"t*", "V0", "V0", "V0 t*", "V0 mu"};
  for (int q : which)
    rows.check(kComponent[q], got[q], want[q], std::abs(got[q] - want[q]) / sc[q],
               o.accuracy.error_estimate,
               where + ": relative to " + scale_name[q] + ", " + estimate_note(o, tol));
}

// ---- the cases --------------------------------------------------------------------------

Scene h0_scene(double angle) { return canonical_scene(0, angle, 3.0, 0.8); }

// The exact state at t_max of an h = 0 scene: u0, u0' closed form, l' from the implicit
// closed form (Newton), l by Odeint at 1e-14 (validation::h0_state).
PointState h0_reference(const Scene& s) {
  const double t = s.run.t_max;
  PointState ref = validation::h0_state(s, t);
  ref.w = validation::h0_tangential_velocity(s, t);
  ref.l -= s.impactor.position;  // the slide
  ref.t = t;
  return ref;
}

// Central impact on the infinite string, β: scene and exact end (t*, u0', u0 at t*).
Scene central_scene(double beta) {
  const double tau = validation::central_impact_end(beta).tau_star;
  return canonical_scene(beta, 0, std::ceil(2 * tau + 2));
}
PointState central_reference(const Scene& s) {
  const double beta = s.beta(), mu = s.mass_ratio_time(), v1 = s.impactor.normal_speed;
  const validation::CentralEnd e = validation::central_impact_end(beta);
  PointState ref;
  ref.t = mu * e.tau_star;
  ref.v = v1 * e.w_dot;
  ref.u0 = mu * v1 * validation::central_impact(beta, e.tau_star).w;
  return ref;
}

void case_h0(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = case_tol(quick);
  const std::vector<double> angles = quick ? std::vector<double>{30} : std::vector<double>{0, 30, 60};
  for (double angle : angles) {
    const Scene s = h0_scene(angle);
    const std::string where = describe(s) + " V0=0.8a t=" + g(s.run.t_max);
    const std::optional<Outcome> out = attempt(rows, e, s, "state", where, options(tol));
    if (!out) continue;
    if (out->contact.ended) {
      rows.fail("ended", where + ": the contact ended at t = " + g(out->contact.duration) +
                             "; at h = 0 it never ends");
      continue;
    }
    // t is t_max by definition here: u0', l', l, u0.
    check_state(rows, s, *out, h0_reference(s), {1, 2, 3, 4}, where, tol);
  }
}

void case_central(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = case_tol(quick);
  const std::vector<double> betas = quick ? std::vector<double>{1} : std::vector<double>{0.1, 1, 10};
  for (double beta : betas) {
    const Scene s = central_scene(beta);
    const std::string where = describe(s);
    const std::optional<Outcome> out = attempt(rows, e, s, "end", where, options(tol));
    if (!out) continue;
    if (!out->contact.ended) {
      rows.fail("ended", where + ": no end of contact by t_max = " + g(s.run.t_max));
      continue;
    }
    const Solve r{true, false, {}, *out};
    const PointState ref = central_reference(s);
    check_state(rows, s, r.out, ref, {0, 1}, where, tol);
    const double V0 = s.impactor.speed(), K = ref.v * ref.v / (V0 * V0);
    const double est = r.out.accuracy.error_estimate;
    rows.check("restitution", r.out.contact.restitution, K, std::abs(r.out.contact.restitution - K),
               restitution_bound(r.out.contact, V0, est),
               where + ": absolute; the bound (2(|u0'|+|l'|)/V0 + 2e)e of the estimate e = " +
                   e2(est));
  }
}

void case_bounded(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = case_tol(quick);
  const std::vector<double> betas = quick ? std::vector<double>{1} : std::vector<double>{0.5, 1, 5};
  for (double beta : betas) {
    const validation::BoundedCentralEnd ref = validation::bounded_central_end(beta);
    const Scene s = canonical_bounded_scene(beta, std::ceil(2 * ref.tau3 + 4));
    const std::string where = describe(s) + " (seed 001, first contact)";
    const std::optional<Outcome> out = attempt(rows, e, s, "end", where, first_contact(tol));
    if (!out) continue;
    const Solve r{true, false, {}, *out};
    if (!r.out.contact.ended) {
      rows.fail("ended", where + ": no end of contact by t_max = " + g(s.run.t_max));
      continue;
    }
    // c = L = V = 1: t = τ, u0'/V = u0'.
    const double est = r.out.accuracy.error_estimate;
    const ContactSummary& c = r.out.contact;
    rows.check("t*", c.duration, ref.tau3, std::abs(c.duration - ref.tau3) / ref.tau3, est,
               where + ": tau3, relative to t*, " + estimate_note(r.out, tol));
    rows.check("velocity_ratio", c.normal_velocity, ref.K, std::abs(c.normal_velocity - ref.K), est,
               where + ": the velocity ratio u0'/V (seed 001's K), relative to V0, " + estimate_note(r.out, tol));
  }
}

void case_balance(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = case_tol(quick);
  const Scene s = default_scene();
  const std::string where = "default scene (" + describe(s) + ")";
  const std::optional<Outcome> out = attempt(rows, e, s, "drift", where, options(tol));
  if (!out) return;
  const Solve r{true, false, {}, *out};
  const double est = r.out.accuracy.error_estimate;
  const double bound = std::max(balance_factor * est, balance_floor);
  const std::string rule = where + ": drift <= max(" + g(balance_factor) + " x estimate " +
                           e2(est) + ", " + g(balance_floor) + ")";
  rows.check("energy drift", r.out.diagnostics.energy_drift, 0, r.out.diagnostics.energy_drift,
             bound, rule, 0);
  rows.check("wave-momentum drift", r.out.diagnostics.wave_momentum_drift, 0,
             r.out.diagnostics.wave_momentum_drift, bound, rule, 0);
}

void case_order(Rows& rows, const ConformanceSolver& e, bool quick) {
  if (!e.traits.order) {
    rows.skip("order", "exact solver: no declared order (traits().order is none)");
    return;
  }
  const double declared = *e.traits.order;
  // The reference case: central impact β = 1, else h = 0 at 30°.
  Scene s = central_scene(1);
  PointState ref;
  std::string where;
  if (supports(e, s)) {
    ref = central_reference(s);
    where = describe(s);
  } else {
    s = h0_scene(30);
    if (const Support sup = supports(e, s); !sup) {
      rows.skip("order", "supports neither central impact beta=1 nor h = 0 at 30 deg: " + sup.reason);
      return;
    }
    ref = h0_reference(s);
    where = describe(s) + " V0=0.8a t=" + g(s.run.t_max);
  }
  const double tol = case_tol(quick);
  const Solve base = solve(e, s, options(tol));
  if (!base.ok) {
    rows.not_solved("order", s, base);
    return;
  }
  const int n = static_cast<int>(std::max<long long>(1, base.out.cost.resolution / 2));
  const double mu = s.mass_ratio_time(), V0 = s.impactor.speed();
  const auto want = summary_vector(ref);
  std::array<double, 3> err{};
  std::string runs;
  for (int k = 0; k < 3; ++k) {
    SolverOptions o;
    o.resolution = n << k;
    const Solve r = solve(e, s, o);
    const std::string q = "--resolution " + std::to_string(n << k);
    if (!r.ok) {
      rows.not_solved(q, s, r);
      return;
    }
    const auto got = summary_vector(end_state(r.out.contact));
    std::array<double, 5> d{};
    int worst = 0;
    for (int c = 0; c < 5; ++c) d[c] = got[c] - want[c];
    err[k] = relative_error(d, ref, mu, V0);
    const auto sc = summary_scales(ref, mu, V0);
    for (int c = 0; c < 5; ++c)
      if (std::abs(d[c]) / sc[c] > std::abs(d[worst]) / sc[worst]) worst = c;
    // The one rule holds at every resolution too (the estimate there is step-halving).
    rows.check(q, got[worst], want[worst], err[k], r.out.accuracy.error_estimate,
               where + ": error of the summary vector (largest: " + kComponent[worst] +
                   ") against the exact end, " + estimate_note(r.out, 1));
    runs += (k ? ", " : "") + std::to_string(n << k) + ": " + e2(err[k]);
  }
  const double floor = 100 * reference_accuracy;
  if (err[2] <= floor) {
    rows.fail("order", where + ": the error at " + std::to_string(4 * n) + " is at the "
              "references' accuracy (" + runs + "): no order measurable from this base");
    return;
  }
  const double p1 = std::log2(err[0] / err[1]), p2 = std::log2(err[1] / err[2]);
  const double observed = std::min(p1, p2);
  CaseResult& r = rows.add("order", observed >= declared - order_margin ? "pass" : "fail",
                           where + ": errors at n = " + runs + " (n = half the --tol " + e2(tol) +
                               " resolution " + std::to_string(base.out.cost.resolution) +
                               "); observed orders " + fmt("%.3f", p1) + ", " + fmt("%.3f", p2) +
                               "; pass if both >= declared " + g(declared) + " - " +
                               g(order_margin));
  r.value = observed;
  r.reference = declared;
  r.error = std::max(0.0, declared - observed);
  r.estimate = order_margin;
}

// The supports-honest grid: β × φ0 × string.
std::vector<Scene> supports_grid(bool quick) {
  std::vector<Scene> out;
  const std::vector<double> betas = quick ? std::vector<double>{0, 3} : std::vector<double>{0, 0.3, 3};
  const std::vector<double> angles = quick ? std::vector<double>{0, 40} : std::vector<double>{0, 40, 75};
  for (double beta : betas)
    for (double angle : angles)
      for (int kind = 0; kind < 3; ++kind) {
        Scene s = canonical_scene(beta, angle, 20);
        if (kind == 1) {
          s.string.left_end = -1.0;
          s.string.right_end = 1.0;
        } else if (kind == 2) {
          s.string.left_end = -1.0;
          s.string.right_end = 1.5;
        }
        out.push_back(s);
      }
  return out;
}

void case_supports(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = 1e-3;
  for (const Scene& s : supports_grid(quick)) {
    const std::string where = describe(s) + " t_max=" + g(s.run.t_max);
    if (const Support sup = supports(e, s); !sup) {
      rows.skip("solves", where + ": not supported: " + sup.reason);
      continue;
    }
    const Solve r = solve(e, s, options(tol));
    if (r.ok) {
      CaseResult& c = rows.add("solves", "pass", where + ": solved, " + estimate_note(r.out, tol));
      c.value = r.out.contact.duration;
      c.estimate = std::isfinite(r.out.accuracy.error_estimate) ? r.out.accuracy.error_estimate : 0;
    } else if (r.refused) {
      rows.add("solves", "pass", where + ": refused for its work (allowed): " + r.error);
    } else {
      rows.fail("solves", where + ": supported but not solved: " + r.error);
    }
  }
}

std::vector<Scene> cross_grid(bool quick) {
  std::vector<Scene> out;
  const std::vector<double> betas = quick ? std::vector<double>{1} : std::vector<double>{0.1, 1, 10};
  for (double beta : betas)
    for (double angle : {0.0, 45.0}) out.push_back(canonical_scene(beta, angle, 100));
  // bounded_cross_check_test's general scenes: skew on a support with unequal ends, off
  // centre; and semi-infinite.
  Scene b = canonical_scene(1, 30, 100);
  b.string.left_end = -1.0;
  b.string.right_end = 1.5;
  b.impactor.position = 0.2;
  out.push_back(b);
  if (!quick) {
    Scene semi = canonical_scene(2, 20, 100);
    semi.string.right_end = 0.6;
    out.push_back(semi);
  }
  return out;
}

void mark_known(std::vector<CaseResult>& rows, std::size_t from, const SolverTraits& traits,
                const std::string& case_name);

// ---- the compliant head ([contact] law = "hertz") ------------------------------------------

Scene hertz(Scene s, double K, double p, double alpha = 0) {
  s.contact.law = ContactLaw::Hertz;
  s.contact.stiffness = K;
  s.contact.exponent = p;
  s.contact.damping = alpha;
  return s;
}

// The linear spring (p = 1, α = 0) on the infinite h = 0 string, central, in closed form: the
// damped oscillator m δ'' + (mK/2ρa) δ' + K δ = 0, δ(0) = 0, δ'(0) = v1, ζ = √(Km)/(4ρa) < 1:
// t* = π/ω_d, u0'(t*) = v1 E and u0(t*) = w(t*) = −(1/2ρa)∫F = −μ v1 (1 + E), E = e^(−ζπ/√(1−ζ²)).
PointState linear_spring_reference(const Scene& s) {
  const double m = s.impactor.mass, K = s.contact.stiffness, v1 = s.impactor.normal_speed;
  const double zeta = s.damping_ratio(), w0 = std::sqrt(K / m), wd = w0 * std::sqrt(1 - zeta * zeta);
  const double E = std::exp(-zeta * std::numbers::pi / std::sqrt(1 - zeta * zeta));
  PointState ref;
  ref.t = std::numbers::pi / wd;
  ref.v = v1 * E;
  ref.u0 = -s.mass_ratio_time() * v1 * (1 + E);
  return ref;
}

// The exact reference of a compliant scene on an h = 0 string (validation/exact: the ODE, the
// delay ODE with the ends' images), or none where there is none.
std::optional<PointState> compliant_reference(const Scene& s, double& accuracy) {
  if (!validation::compliant_refusal(s).empty()) return std::nullopt;
  validation::CompliantContact c;
  if (s.string.infinite())
    c = validation::compliant_infinite_run(s).contact;  // Odeint, 1e-13
  else
    c = validation::compliant_history(s, s.run.t_max, 1e-13, true).contacts.at(0);
  if (!c.ended) return std::nullopt;
  accuracy = reference_accuracy;
  PointState ref;
  ref.t = c.at_end.t;
  ref.v = c.at_end.v;
  ref.u0 = c.at_end.u0;
  return ref;
}

void case_compliant_h0(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = case_tol(quick);
  // canonical (ρ = T = 1, m = 2, μ = 1): K = 0.5 gives ζ = 0.25, K = 8 gives ζ = 1
  const Scene base = canonical_scene(0, 0, 40.0, 1.0);
  const Scene lin = hertz(base, 0.5, 1);
  const std::string where = describe(lin);
  if (const std::optional<Outcome> out = attempt(rows, e, lin, "end", where, options(tol))) {
    if (!out->contact.ended)
      rows.fail("ended", where + ": no end of contact by t_max; the closed form ends at pi/omega_d");
    else
      check_state(rows, lin, *out, linear_spring_reference(lin), {0, 1, 4},
                  where + " (the damped oscillator in closed form)", tol);
  }
  if (!quick) {
    const Scene over = hertz(canonical_scene(0, 0, 20.0, 1.0), 8, 1);  // ζ = 1: never ends
    const std::string w2 = describe(over) + " (zeta = 1)";
    if (const std::optional<Outcome> out = attempt(rows, e, over, "never-ends", w2, options(tol))) {
      const bool ok = !out->contact.ended;
      CaseResult& r = rows.add("never-ends", ok ? "pass" : "fail",
                               w2 + (ok ? ": not ended at t_max, as the critically damped "
                                          "oscillator (end_reason " +
                                              (out->contact.end_reason.empty()
                                                   ? std::string("t_max")
                                                   : out->contact.end_reason) +
                                              ")"
                                        : ": the contact ended at t = " +
                                              g(out->contact.duration) + "; with zeta >= 1 it never ends"));
      r.value = out->contact.ended ? out->contact.duration : -1.0;
    }
  }
  // Nonlinear laws against the ODE (validation/exact, Odeint at 1e-13).
  std::vector<Scene> nonlinear = {hertz(base, 10, 1.5)};
  if (!quick) nonlinear.push_back(hertz(base, 50, 2.5, 0.3));
  for (const Scene& s : nonlinear) {
    const std::string w = describe(s) + " (the ODE)";
    double acc = reference_accuracy;
    const std::optional<PointState> ref = compliant_reference(s, acc);
    if (!ref) {
      rows.fail("reference", w + ": no exact reference for this scene");
      continue;
    }
    const std::optional<Outcome> out = attempt(rows, e, s, "end", w, options(tol));
    if (!out) continue;
    if (!out->contact.ended) {
      rows.fail("ended", w + ": no end of contact by t_max = " + g(s.run.t_max));
      continue;
    }
    check_state(rows, s, *out, *ref, {0, 1, 4}, w, tol);
  }
}

// Seed 001's bounded string (ends ±1, c = 1, h = 0) with a compliant head, first contact,
// against the delay ODE: at the middle with a free path (symmetry holds the head at x0), and
// off-centre with the head guided at x0 (impactor.path = "prescribed": a free head would
// slide once the nearer end's reflection reaches it); and the piano-like case (C4:
// head at 0.12 L, a hammer on its shank: guided).
std::vector<Scene> compliant_bounded_scenes(bool quick) {
  std::vector<Scene> out;
  Scene s = canonical_bounded_scene(1, 20);
  out.push_back(hertz(s, 50, 1.5));
  s.impactor.position = 0.3;
  s.impactor.path = PathKind::Prescribed;
  out.push_back(hertz(s, 50, 1.5));
  if (!quick) {
    Scene piano;
    piano.string.density = 3.934e-3 / 0.62;
    piano.string.tension = 670;
    piano.string.left_end = 0.0;
    piano.string.right_end = 0.62;
    piano.impactor.mass = 2.97e-3;
    piano.impactor.position = 0.12 * 0.62;
    piano.impactor.normal_speed = 3;
    piano.impactor.tangential_speed = 0;
    piano.impactor.form = VelocityForm::Components;
    piano.impactor.path = PathKind::Prescribed;
    piano.run.t_max = 0.02;
    out.push_back(hertz(piano, 4.5e9, 2.5));
  }
  return out;
}

void case_compliant_bounded(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = case_tol(quick);
  for (const Scene& s : compliant_bounded_scenes(quick)) {
    const std::string where = describe(s) + " (first contact, the delay ODE)";
    double acc = reference_accuracy;
    const std::optional<PointState> ref = compliant_reference(s, acc);
    if (!ref) {
      rows.fail("reference", where + ": no exact reference for this scene");
      continue;
    }
    const std::optional<Outcome> out = attempt(rows, e, s, "end", where, first_contact(tol));
    if (!out) continue;
    if (!out->contact.ended) {
      rows.fail("ended", where + ": no end of contact by t_max = " + g(s.run.t_max));
      continue;
    }
    check_state(rows, s, *out, *ref, {0, 1, 4}, where, tol);
  }
}

// The rigid contact is the limit K → ∞: on central impact with a support (β = 1), a linear
// spring's t* approaches the rigid t* like 1/K (physics.md). Each row: the observed exponent of
// |t*_K − t*_rigid| between two of K = 1e2, 316.25, 1e3, which must lie within 1 ± 0.25, from answers whose
// estimates are below a tenth of the differences measured.
void case_compliant_rigid(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = case_tol(quick);
  const Scene rigid = central_scene(1);
  const double t_rigid = central_reference(rigid).t;
  // Half decades: K = 1e4 is past the explicit coupling's (fd) and the modes' (spectral) work
  // limits, and the approach is 1/K from K = 1e2 on (integral: rate 1.0019, 1e2 -> 1e3).
  const std::vector<double> Ks = quick ? std::vector<double>{1e2, 1e3}
                                       : std::vector<double>{1e2, 316.25, 1e3};
  std::vector<double> diffs;
  for (double K : Ks) {
    const Scene s = hertz(rigid, K, 1);
    const std::string where = describe(s);
    const std::optional<Outcome> out = attempt(rows, e, s, "t*", where, options(tol));
    if (!out) return;
    if (!out->contact.ended) {
      rows.fail("ended", where + ": no end of contact by t_max = " + g(s.run.t_max));
      return;
    }
    const double d = std::abs(out->contact.duration - t_rigid) / t_rigid;
    const double est = out->accuracy.error_estimate;
    rows.check("t* - rigid", d, 0, est, 0.1 * d,
               where + ": |t*_K - t*_rigid|/t*_rigid = " + e2(d) + "; the estimate " + e2(est) +
                   " must be below a tenth of it",
               0);
    diffs.push_back(d);
  }
  for (std::size_t i = 1; i < diffs.size(); ++i) {
    const double rate = std::log(diffs[i - 1] / diffs[i]) / std::log(Ks[i] / Ks[i - 1]);
    rows.check("rate", rate, 1, std::abs(rate - 1), 0.25,
               "K " + g(Ks[i - 1]) + " -> " + g(Ks[i]) +
                   ": the exponent of the approach to the rigid t* (1/K predicted), within 0.25",
               0);
  }
}

// The energy balance with a compliant head: the default scene (β = 1, φ0 = 45°) with a Hertzian
// head, elastic and damped (the damping's loss counted): drift ≤ max(factor × estimate, floor),
// and the loss reported is zero exactly when there is no damping.
void case_compliant_balance(Rows& rows, const ConformanceSolver& e, bool quick) {
  const double tol = case_tol(quick);
  std::vector<Scene> scenes = {hertz(default_scene(), 100, 1.5)};
  if (!quick) scenes.push_back(hertz(default_scene(), 100, 1.5, 0.5));
  for (const Scene& s : scenes) {
    const std::string where = describe(s);
    const std::optional<Outcome> out = attempt(rows, e, s, "drift", where, options(tol));
    if (!out) continue;
    const double est = out->accuracy.error_estimate;
    const double bound = std::max(balance_factor * est, balance_floor);
    const std::string rule = where + ": drift <= max(" + g(balance_factor) + " x estimate " +
                             e2(est) + ", " + g(balance_floor) + ")";
    rows.check("energy drift", out->diagnostics.energy_drift, 0, out->diagnostics.energy_drift,
               bound, rule, 0);
    rows.check("wave-momentum drift", out->diagnostics.wave_momentum_drift, 0,
               out->diagnostics.wave_momentum_drift, bound, rule, 0);
    const double lost = out->contact.energy_lost.value_or(-1.0);
    const bool damped = s.contact.damping > 0;
    const bool ok = damped ? lost > 0 : lost == 0;
    CaseResult& r = rows.add("energy lost", ok ? "pass" : "fail",
                             where + ": contact.energy_lost = " + g(lost) +
                                 (damped ? ", must be > 0 with damping" : ", must be 0 without"));
    r.value = lost;
  }
}

// Compliant scenes with a support and skew (no exact reduction), and on h = 0 strings: the
// solver against every other solver of the run that supports the scene.
std::vector<Scene> compliant_cross_grid(bool quick) {
  std::vector<Scene> out = {hertz(default_scene(), 100, 1.5)};
  if (quick) return out;
  out.push_back(hertz(canonical_scene(1, 0, 100), 1e3, 2.5, 0.2));
  out.push_back(hertz(canonical_scene(10, 30, 100), 1e3, 1.5));
  out.push_back(hertz(canonical_scene(0, 0, 40), 10, 1.5));
  Scene b = canonical_bounded_scene(1, 20);
  b.impactor.position = 0.3;
  out.push_back(hertz(b, 50, 1.5));  // a free head: it slides after the first reflection
  b.impactor.path = PathKind::Prescribed;
  out.push_back(hertz(b, 50, 1.5));  // the same head guided at x0
  Scene bs = canonical_bounded_scene(1, 20);  // skew, with a support, on a string with ends
  bs.string.support_stiffness = 1;
  bs.impactor.tangential_speed = 0.5 * bs.impactor.normal_speed;
  out.push_back(hertz(bs, 50, 1.5));
  return out;
}


void cross_on(Rows& rows, const ConformanceSolver& e, const std::vector<Scene>& grid, double tol) {
  for (const Scene& s : grid) {
    const std::string where = describe(s);
    const SolverOptions o = first_contact(tol);
    const std::optional<Outcome> out = attempt(rows, e, s, "agreement", where, o);
    if (!out) continue;
    const Solve mine{true, false, {}, *out};
    const double mu = s.time_unit(), V0 = s.speed_scale();
    const PointState me = end_state(mine.out.contact);
    int others = 0;
    for (const ConformanceSolver& other : rows.solvers) {
      if (other.name == e.name || !supports(other, s)) continue;
      ++others;
      const std::string q = "vs " + other.name;
      const Solve theirs = solve(other, s, o);
      if (!theirs.ok) {
        rows.skip(q, where + ": " + other.name + (theirs.refused ? " refused: " : " failed: ") +
                         theirs.error + " (its own cases report it)");
        continue;
      }
      if (theirs.out.contact.ended != mine.out.contact.ended) {
        rows.fail(q, where + ": the contact " + (mine.out.contact.ended ? "ended" : "did not end") +
                         " here and " + (theirs.out.contact.ended ? "ended" : "did not end") +
                         " in " + other.name);
        continue;
      }
      const auto a = summary_vector(me), b = summary_vector(end_state(theirs.out.contact));
      const auto sc = summary_scales(me, mu, V0);
      std::array<double, 5> d{};
      int worst = 0;
      for (int c = 0; c < 5; ++c) {
        d[c] = a[c] - b[c];
        if (std::abs(d[c]) / sc[c] > std::abs(d[worst]) / sc[worst]) worst = c;
      }
      const double est = mine.out.accuracy.error_estimate + theirs.out.accuracy.error_estimate;
      const std::size_t at = rows.rows.size();
      rows.check(q, a[worst], b[worst], relative_error(d, me, mu, V0), est,
                 where + ": largest difference in " + kComponent[worst] +
                     " (relative, summary scales); estimates " +
                     e2(mine.out.accuracy.error_estimate) + " + " +
                     e2(theirs.out.accuracy.error_estimate) + " (" + other.name + ")");
      mark_known(rows.rows, at, other.traits, rows.case_name);  // the other side may know it
    }
    if (others == 0) rows.skip("agreement", where + ": no other registered solver supports it");
  }
}

void case_cross(Rows& rows, const ConformanceSolver& e, bool quick) {
  cross_on(rows, e, cross_grid(quick), case_tol(quick));
}
void case_compliant_cross(Rows& rows, const ConformanceSolver& e, bool quick) {
  if (!e.traits.compliant_contact) {
    rows.skip("agreement", e.name + " does not model the compliant contact (traits)");
    return;
  }
  cross_on(rows, e, compliant_cross_grid(quick), case_tol(quick));
}

// The field-output scenes: the default scene (infinite, skew), central impact with support
// (β = 1, φ0 = 0°: `run --set impactor.angle_deg=0` on the default scene) and seed 001's
// bounded central impact (β = 1), each asking for snapshots at 0.5 and 2.
std::vector<Scene> field_scenes() {
  std::vector<Scene> out = {default_scene(), canonical_scene(1, 0, 100),
                            canonical_bounded_scene(1, 10)};
  for (Scene& s : out) {
    s.output.snapshot_times = {0.5, 2.0};
    s.output.snapshot_points = 41;
  }
  return out;
}

bool all_finite(const std::vector<double>& xs) {
  return std::all_of(xs.begin(), xs.end(), [](double x) { return std::isfinite(x); });
}

void case_fields(Rows& rows, const ConformanceSolver& e, bool) {
  const double tol = 1e-2;  // the outputs are checked here, not their accuracy
  SolverOptions o = options(tol);
  o.record_trace = true;
  for (const Scene& s : field_scenes()) {
    std::string times;
    for (double t : s.output.snapshot_times) times += (times.empty() ? "" : ", ") + g(t);
    const std::string where = describe(s) + " t_max=" + g(s.run.t_max) + " snapshot_times=[" +
                              times + "]";
    const std::optional<Outcome> out = attempt(rows, e, s, "fields", where, o);
    if (!out) continue;
    const Trace& tr = out->trace;
    const bool trace_ok =
        !tr.empty() && all_finite(tr.t) && all_finite(tr.u0) && all_finite(tr.u0_dot) &&
        all_finite(tr.l) && all_finite(tr.l_dot);
    CaseResult& t = rows.add("trace", trace_ok ? "pass" : "fail",
                             where + (tr.empty() ? ": no trace (record_trace was set)"
                                      : trace_ok ? ": trace of " + std::to_string(tr.t.size()) +
                                                       " points"
                                                 : ": the trace has non-finite values"));
    t.value = static_cast<double>(tr.t.size());
    const std::size_t want = s.output.snapshot_times.size(), got = out->snapshots.size();
    std::string bad;
    for (std::size_t i = 0; i < got && bad.empty(); ++i) {
      const Snapshot& sn = out->snapshots[i];
      if (sn.x.empty() || sn.x.size() != sn.u.size())
        bad = "snapshot " + std::to_string(i) + " has " + std::to_string(sn.x.size()) +
              " x and " + std::to_string(sn.u.size()) + " u values";
      else if (!std::isfinite(sn.t) || !all_finite(sn.x) || !all_finite(sn.u))
        bad = "snapshot " + std::to_string(i) + " (t = " + g(sn.t) + ") has non-finite values";
    }
    const bool snaps_ok = got == want && bad.empty();
    CaseResult& r = rows.add(
        "snapshots", snaps_ok ? "pass" : "fail",
        where + ": " + std::to_string(got) + " snapshot(s) for " + std::to_string(want) +
            " snapshot_times" + (bad.empty() ? "" : "; " + bad));
    r.value = static_cast<double>(got);
    r.reference = static_cast<double>(want);
  }
}

// A failing row that `traits` declares a known failure of `case_name` becomes
// "known-failure", its reason appended.
void mark_known(std::vector<CaseResult>& rows, std::size_t from, const SolverTraits& traits,
                const std::string& case_name) {
  for (std::size_t i = from; i < rows.size(); ++i) {
    CaseResult& r = rows[i];
    if (r.verdict != "fail") continue;
    for (const SolverTraits::KnownFailure& k : traits.known_failures)
      if (k.case_name == case_name && contains(r.detail, k.scene.c_str())) {
        r.verdict = "known-failure";
        r.detail += "; known failure declared by " + traits.name + ": " + k.reason;
        break;
      }
  }
}


// ---- moving loads (issue 28) ------------------------------------------------------------------

// A load guided along the infinite canonical string (ρ = T = 1) at v from x = 0.
Scene moving_scene(double mass, double force, double v, double v1, double k, double t_max,
                   bool hold) {
  Scene s = canonical_scene(0, 0, t_max);
  s.string.support_stiffness = k;
  s.impactor.mass = mass;
  s.impactor.force = force;
  s.impactor.normal_speed = v1;
  s.impactor.tangential_speed = v;
  s.impactor.form = VelocityForm::Components;
  s.impactor.path = PathKind::Prescribed;
  s.contact.hold = hold;
  validate(s);
  return s;
}

// The exact references: the massless force P at v (Duhamel, moving_load.hpp: u0 = W(t_max),
// u0′ = W′); the unweighted guided mass (the central impact at β γ: t*, u0′, u0); the weighted
// held mass at h = 0 (u0′ = −Pμ/m + (−v1 + Pμ/m) e^{−t/μ}).
void case_moving_exact(Rows& rows, const ConformanceSolver& e, bool quick) {
  if (!e.traits.moving_load) {
    rows.skip("state", e.name + " does not model moving loads (traits)");
    return;
  }
  const double tol = case_tol(quick);
  const std::vector<double> vs = quick ? std::vector<double>{0.5} : std::vector<double>{0.2, 0.5, 0.9};
  const std::vector<double> hs = quick ? std::vector<double>{1} : std::vector<double>{0.1, 1, 10};
  // The massless force: in its time unit 1/h the one parameter besides v/a is h t_max.
  const std::vector<double> hts = quick ? std::vector<double>{20} : std::vector<double>{2, 20, 100};
  // Beside the grid, near the wave speed (v/a = 0.9999, h t_max = 40: the deflection is 39
  // times the static one, and 1 - v^2/a^2 = 2e-4 must keep its digits).
  std::vector<std::pair<double, double>> force_rows;
  for (double v : vs)
    for (double ht : hts) force_rows.push_back({v, ht});
  if (!quick) force_rows.push_back({0.9999, 40});
  for (const auto& [v, ht] : force_rows) {
    {
      const Scene s = moving_scene(0, 1, v, 0, 1, ht, false);
      validation::MovingForce m;
      m.support = 1;
      m.force = 1;
      m.speed = v;
      PointState ref;
      ref.t = s.run.t_max;
      ref.u0 = validation::moving_force_deflection(m, ref.t);
      ref.v = -0.5 * std::cyl_bessel_j(0.0, std::sqrt(1 - v * v) * ref.t);
      ref.w = v;
      ref.l = v * ref.t;
      const std::string where = describe(s) + " h t_max=" + g(ht) + " (state at t_max, Duhamel)";
      const std::optional<Outcome> out = attempt(rows, e, s, "state", where, options(tol));
      if (out) check_state(rows, s, *out, ref, {1, 4}, where, tol);
    }
  }
  for (double v : vs)
    for (double beta : hs) {  // the unweighted guided mass: the central impact at β γ
      const double bg = beta * std::sqrt(1 - v * v);
      const validation::CentralEnd ce = validation::central_impact_end(bg);
      const Scene s = moving_scene(2, 0, v, 1, beta * beta, std::ceil(2 * ce.tau_star + 2), false);
      PointState ref;
      ref.t = ce.tau_star;
      ref.v = ce.w_dot;
      ref.u0 = validation::central_impact(bg, ce.tau_star).w;
      ref.w = v;
      ref.l = v * ref.t;
      const std::string where = describe(s) + " (end, the central impact at beta gamma = " + g(bg) + ")";
      const std::optional<Outcome> out = attempt(rows, e, s, "end", where, options(tol));
      if (!out) continue;
      if (!out->contact.ended) {
        rows.fail("ended", where + ": no end of contact by t_max = " + g(s.run.t_max));
        continue;
      }
      check_state(rows, s, *out, ref, {0, 1, 4}, where, tol);
    }
  for (double v : vs) {  // the weighted held mass at h = 0: closed form
    const double P = 1, v1 = 0.5, t = 5, c = P / 2;  // μ = 1, m = 2: Pμ/m = P/2
    const Scene s = moving_scene(2, P, v, v1, 0, t, true);
    PointState ref;
    ref.t = t;
    ref.v = -c + (-v1 + c) * std::exp(-t);
    ref.u0 = -c * t + (-v1 + c) * (1 - std::exp(-t));
    ref.w = v;
    ref.l = v * t;
    const std::string where = describe(s) + " (state at t_max, closed form)";
    const std::optional<Outcome> out = attempt(rows, e, s, "state", where, options(tol));
    if (out) check_state(rows, s, *out, ref, {1, 4}, where, tol);
  }
}

// Moving loads without a closed form here: the weighted mass set down on a support, held and
// lifting off; the weighted held mass and the moving oscillator (a bilateral linear spring,
// K = 10) at v/a = 0.2, 0.5, 0.9 with beta = 0.1, 1, 10, and the oscillator without a support;
// the supersonic massless force (v/a = 1.5, 3: its state at t_max is 0 under the load): the
// solver against every other solver of the run that supports the scene.
std::vector<Scene> moving_cross_grid(bool quick) {
  std::vector<Scene> out = {moving_scene(2, 1, 0.5, 0, 1, 20, true)};
  if (quick) return out;
  out.push_back(moving_scene(2, 1, 0.5, 1, 1, 20, false));
  Scene h0 = moving_scene(2, 1, 0.5, 0.5, 0, 20, true);  // the oscillator without a support
  h0.contact.law = ContactLaw::Hertz;
  h0.contact.stiffness = 10;
  h0.contact.exponent = 1;
  out.push_back(h0);
  // The weighted held mass (v1 = 0.5) and the moving oscillator (K = 10) at v/a = 0.2, 0.5,
  // 0.9 with beta = 0.1, 1, 10.
  for (double v : {0.2, 0.5, 0.9})
    for (double beta : {0.1, 1.0, 10.0}) {
      // 20 mu, or 20 support radians 1/h where they are shorter (beta = 10: 2 mu).
      Scene mass = moving_scene(2, 1, v, 0.5, beta * beta, 20 / std::max(1.0, beta), true);
      out.push_back(mass);
      mass.contact.law = ContactLaw::Hertz;
      mass.contact.stiffness = 10;
      mass.contact.exponent = 1;
      out.push_back(mass);
    }
  for (double v : {1.5, 3.0}) out.push_back(moving_scene(0, 1, v, 0, 1, 10, false));
  return out;
}

void case_moving_cross(Rows& rows, const ConformanceSolver& e, bool quick) {
  if (!e.traits.moving_load) {
    rows.skip("agreement", e.name + " does not model moving loads (traits)");
    return;
  }
  cross_on(rows, e, moving_cross_grid(quick), case_tol(quick));
}

// ---- moving loads on strings with ends --------------------------------------------------------

// A moving scene on ends (left, right; nullopt: none) with the load starting at x0.
Scene moving_ends_scene(double mass, double force, double v, double v1, double k, double t_max,
                        bool hold, std::optional<double> left, std::optional<double> right,
                        double x0) {
  Scene s = moving_scene(mass, force, v, v1, k, t_max, hold);
  s.string.left_end = left;
  s.string.right_end = right;
  s.impactor.position = x0;
  validate(s);
  return s;
}

// The massless force P = 1 on strings with ends, by the image sources (moving_load.hpp:
// moving_force_deflection_ends): ends ∓1 from x0 = −0.6 at v/a = 0.2, 0.5, 0.9 with h = 0 and
// 1, stopped at 0.9 of the time it takes to reach the right end (the left end's reflection has
// met the load, and the right end's first: u0, u0′ at t_max); the load that reaches the end
// (v/a = 0.5, t_max past it: end_reason "left_span", t, u0 and u0′ there); one end only, the
// load moving towards it and away from it.
void case_moving_ends(Rows& rows, const ConformanceSolver& e, bool quick) {
  if (!e.traits.moving_load) {
    rows.skip("state", e.name + " does not model moving loads (traits)");
    return;
  }
  const double tol = case_tol(quick);
  struct Row {
    double v, k, t_max;
    std::optional<double> left, right;
    double x0;
  };
  std::vector<Row> grid;
  const std::vector<double> vs = quick ? std::vector<double>{0.5} : std::vector<double>{0.2, 0.5, 0.9};
  for (double v : vs)
    for (double k : {0.0, 1.0}) grid.push_back({v, k, 0.9 * 1.6 / v, -1.0, 1.0, -0.6});
  grid.push_back({0.5, 1, 5, -1.0, 1.0, -0.6});  // reaches the right end at t = 3.2
  if (!quick) {
    grid.push_back({0.5, 1, 1.8, std::nullopt, 1.0, 0});  // towards the one end (at t = 2)
    grid.push_back({0.5, 1, 6, -0.5, std::nullopt, 0});    // away from it: the reflections chase it
  }
  for (const Row& r : grid) {
    const Scene s = moving_ends_scene(0, 1, r.v, 0, r.k, r.t_max, false, r.left, r.right, r.x0);
    validation::MovingForce m;
    m.support = r.k;
    m.force = 1;
    m.speed = r.v;
    m.x0 = r.x0;
    const validation::Ends ends{r.left, r.right};
    const double t_end = validation::moving_force_end_time(m, ends);
    const bool reaches = t_end <= r.t_max;
    PointState ref;
    ref.t = reaches ? t_end : r.t_max;
    ref.u0 = validation::moving_force_deflection_ends(m, ends, ref.t, &ref.v);
    ref.w = r.v;
    ref.l = r.v * ref.t;
    const std::string where =
        describe(s) + " x0=" + g(r.x0) +
        (reaches ? " (the load reaches an end at t = " + g(t_end) + ": image sources)"
                 : " (state at t_max, image sources)");
    const std::optional<Outcome> out = attempt(rows, e, s, "state", where, options(tol));
    if (!out) continue;
    if (reaches) {
      const std::string why = out->contact.end_reason;
      if (!out->contact.ended || why != "left_span") {
        rows.fail("left_span", where + ": end_reason " + (why.empty() ? "(none)" : why) +
                                   (out->contact.ended ? "" : ", not ended"));
        continue;
      }
      check_state(rows, s, *out, ref, {0, 1, 4}, where, tol);
    } else {
      check_state(rows, s, *out, ref, {1, 4}, where, tol);
    }
  }
}

// Masses on strings with ends: the weighted mass (m = 2, P = 1, v1 = 0.5) guided from x0 = −0.6
// on ends ∓1 at v/a = 0.5, held (h = 0 and 1) and lifting off (h = 1; and without the weight,
// v1 = 1, at h = 0), and the moving oscillator (K = 10, held, h = 1), for 0.9 of the time to
// the right end: the solver against every other solver of the run that supports the scene
// (at h = 0 analytic's reduction 5d is one of them).
std::vector<Scene> moving_ends_cross_grid(bool quick) {
  const double t = 0.9 * 1.6 / 0.5;
  std::vector<Scene> out = {moving_ends_scene(2, 1, 0.5, 0.5, 1, t, true, -1.0, 1.0, -0.6)};
  if (quick) return out;
  out.push_back(moving_ends_scene(2, 1, 0.5, 0.5, 0, t, true, -1.0, 1.0, -0.6));
  out.push_back(moving_ends_scene(2, 1, 0.5, 1, 1, t, false, -1.0, 1.0, -0.6));
  out.push_back(moving_ends_scene(2, 0, 0.5, 1, 0, t, false, -1.0, 1.0, -0.6));
  Scene osc = moving_ends_scene(2, 1, 0.5, 0.5, 1, t, true, -1.0, 1.0, -0.6);
  osc.contact.law = ContactLaw::Hertz;
  osc.contact.stiffness = 10;
  osc.contact.exponent = 1;
  validate(osc);
  out.push_back(osc);
  return out;
}

void case_moving_ends_cross(Rows& rows, const ConformanceSolver& e, bool quick) {
  if (!e.traits.moving_load) {
    rows.skip("agreement", e.name + " does not model moving loads (traits)");
    return;
  }
  cross_on(rows, e, moving_ends_cross_grid(quick), case_tol(quick));
}

using CaseFn = void (*)(Rows&, const ConformanceSolver&, bool);
const std::vector<std::pair<std::string, CaseFn>>& cases() {
  static const std::vector<std::pair<std::string, CaseFn>> list = {
      {kH0, case_h0},           {kCentral, case_central}, {kBounded, case_bounded},
      {kBalance, case_balance}, {kOrder, case_order},     {kSupports, case_supports},
      {kCross, case_cross},     {kFields, case_fields},
      {kCompliantH0, case_compliant_h0},
      {kCompliantBounded, case_compliant_bounded},
      {kCompliantRigid, case_compliant_rigid},
      {kCompliantBalance, case_compliant_balance},
      {kCompliantCross, case_compliant_cross},
      {kMovingExact, case_moving_exact},
      {kMovingCross, case_moving_cross},
      {kMovingEnds, case_moving_ends},
      {kMovingEndsCross, case_moving_ends_cross},
  };
  return list;
}

}  // namespace

std::vector<std::string> case_names() {
  std::vector<std::string> out;
  for (const auto& c : cases()) out.push_back(c.first);
  return out;
}

std::vector<CaseResult> run_case(const ConformanceSolver& solver,
                                 std::span<const ConformanceSolver> solvers,
                                 const std::string& name, bool quick) {
  const auto& list = cases();
  const auto it = std::find_if(list.begin(), list.end(), [&](const auto& c) { return c.first == name; });
  if (it == list.end()) {
    std::string known;
    for (const auto& c : list) known += (known.empty() ? "" : ", ") + c.first;
    throw std::invalid_argument("conformance: unknown case '" + name + "' (cases: " + known + ")");
  }
  Rows rows{name, solver.name, {}, solvers};
  for (const auto& [c, why] : solver.traits.skips)
    if (c == name) {
      rows.skip("case", "declared in " + solver.name + "'s traits().skips: " + why);
      return rows.rows;
    }
  try {
    it->second(rows, solver, quick);
  } catch (const std::exception& x) {  // a reference or the suite itself, not the solver
    rows.fail("case", std::string("the case could not be run: ") + x.what());
  }
  mark_known(rows.rows, 0, solver.traits, name);
  if (rows.rows.empty()) rows.skip("case", "no rows");
  return rows.rows;
}

std::vector<CaseResult> run_all(const ConformanceSolver& solver,
                                std::span<const ConformanceSolver> solvers, bool quick) {
  std::vector<CaseResult> out;
  for (const std::string& name : case_names()) {
    auto rows = run_case(solver, solvers, name, quick);
    out.insert(out.end(), rows.begin(), rows.end());
  }
  return out;
}

std::string case_verdict(const std::vector<CaseResult>& rows) {
  bool pass = false;
  for (const CaseResult& r : rows) {
    if (r.verdict == "fail") return "fail";
    if (r.verdict == "pass") pass = true;
  }
  return pass ? "pass" : "skip";
}

std::string format_table(const std::vector<CaseResult>& rows) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-17s %-9s %-20s %-18s %-18s %-9s %-9s %-5s %s\n", "case",
                "solver", "quantity", "value", "reference", "error", "estimate", "verdict",
                "detail");
  out += line;
  for (const CaseResult& r : rows) {
    std::snprintf(line, sizeof line, "%-17s %-9s %-20s %-18.12g %-18.12g %-9.2e %-9.2e %-7s ",
                  r.case_name.c_str(), r.solver.c_str(), r.quantity.c_str(), r.value, r.reference,
                  r.error, r.estimate, r.verdict.c_str());
    out += line;
    out += r.detail;
    out += '\n';
  }
  return out;
}

}  // namespace stringimpact::conformance
