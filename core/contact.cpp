#include "core/contact.hpp"

#include <cmath>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stringimpact {

PointState initial_state(const Scene& scene) {
  PointState s;
  s.t = 0;
  s.u0 = 0;
  s.v = -scene.impactor.normal_speed;
  s.l = scene.impactor.position;
  s.w = scene.impactor.tangential_speed;
  return s;
}

ContactSummary summarize(const Scene& scene, const PointState& end, bool ended) {
  ContactSummary c;
  c.ended = ended;
  c.end_reason = ended ? "force_zero" : "t_max";
  c.duration = end.t;
  c.normal_velocity = end.v;
  c.tangential_velocity = end.w;
  c.slide = end.l - scene.impactor.position;
  c.deflection = end.u0;
  const double v1 = scene.impactor.normal_speed, v2 = scene.impactor.tangential_speed;
  const double den = v1 * v1 + v2 * v2;
  if (v1 == 0 && v2 == 0) {  // a load set down at rest: nothing to restitute
    c.restitution = 0;
  } else if (den > 1e-290 && den < 1e290) {
    c.restitution = (end.w * end.w + end.v * end.v) / den;
  } else {  // squares out of range (a very slow or fast point, a linear scene): scaled by V0
    const double V = std::max(std::abs(v1), std::abs(v2));
    const double w = end.w / V, v = end.v / V, a = v1 / V, b = v2 / V;
    c.restitution = (w * w + v * v) / (a * a + b * b);
  }
  // φ* = atan(l'/u0'): the angle from the normal of the outgoing velocity.
  // atan2 keeps it meaningful while u0' is still negative (contact not ended).
  c.reflection_angle_deg = std::atan2(end.w, end.v) * 180.0 / std::numbers::pi;
  return c;
}

void set_contacts(Outcome& o, const std::vector<ContactRecord>& contacts, bool complete) {
  o.contacts = contacts;
  ContactRecord& first = o.contacts.front();
  first.end = o.contact.duration;
  first.ended = o.contact.ended;
  first.end_reason = o.contact.end_reason;
  first.normal_velocity = o.contact.normal_velocity;
  first.tangential_velocity = o.contact.tangential_velocity;
  first.restitution = o.contact.restitution;
  first.error_estimate = o.accuracy.error_estimate;
  o.contacts_complete = complete;
}

Dimensionless dimensionless(const Scene& scene, const ContactSummary& c) {
  Dimensionless d;
  const double rho = scene.string.density, a = scene.string.wave_speed(),
               m = scene.impactor.mass;
  d.beta = scene.beta();
  d.tau_star = 2 * rho * a * c.duration / m;
  d.z_star = 2 * rho * c.slide / m;
  if (!(m > 0)) {  // a massless moving force: in its time unit (Scene::time_unit)
    d.tau_star = c.duration / scene.time_unit();
    d.z_star = c.slide / (a * scene.time_unit());
  }
  d.impact_angle_deg = scene.impactor.angle_deg();
  return d;
}

std::optional<double> moving_load_steady_deflection(const Scene& scene) {
  const StringParams& s = scene.string;
  const ImpactorParams& p = scene.impactor;
  const double a = s.wave_speed(), g2 = 1 - (p.tangential_speed / a) * (p.tangential_speed / a);
  if (!s.infinite() || !(s.support_stiffness > 0) || !p.prescribed() || !(p.force > 0) ||
      !(g2 > 0))
    return std::nullopt;
  return -p.force / (2 * std::sqrt(s.support_stiffness * s.tension) * std::sqrt(g2));
}

double point_energy(const Scene& scene, const PointState& s) {
  return 0.5 * scene.impactor.mass * (s.v * s.v + s.w * s.w);
}

double initial_energy(const Scene& scene) {
  const double V = scene.impactor.speed();
  return 0.5 * scene.impactor.mass * V * V;
}

double momentum_scale(const Scene& scene) { return scene.impactor.mass * scene.impactor.speed(); }

void finish_trace(Trace& tr, const Scene& scene, const PointState& end, bool ended) {
  std::size_t keep = 0;
  while (keep < tr.t.size() && tr.t[keep] < end.t) ++keep;
  for (auto* v : {&tr.t, &tr.u0, &tr.u0_dot, &tr.l, &tr.l_dot, &tr.contact_force,
                  &tr.string_energy, &tr.point_energy})
    v->resize(keep);
  const bool compliant = !tr.compression.empty();
  if (compliant) tr.compression.resize(keep);
  const double ep = point_energy(scene, end);
  const double f_end = ended ? 0.0 : (keep ? tr.contact_force.back() : 0.0);
  const double es =
      keep ? tr.string_energy.back() + tr.point_energy.back() - ep : initial_energy(scene) - ep;
  tr.push(end.t, end.u0, end.v, end.l, end.w, f_end, es, ep);
  if (compliant) tr.compression.push_back(ended || !keep ? 0.0 : tr.compression.back());
}

double head_stop_compression(const Scene& scene) {
  const ContactParams& c = scene.contact;
  return std::exp((std::log((c.exponent + 1) * scene.impactor.mass / (2 * c.stiffness)) +
                   2 * std::log(scene.impactor.normal_speed)) /
                  (c.exponent + 1));
}

double head_contact_lower_bound(const Scene& scene) {
  const ContactParams& c = scene.contact;
  const double v1 = scene.impactor.normal_speed, dm = head_stop_compression(scene);
  // Hunt–Crossley damping may end the restitution early (1 + αδ' = 0): the wall's compression
  // phase alone, δ_m/v1 (the force is larger than undamped there), halved.
  if (c.damping > 0) return 0.5 * dm / v1;
  // The elastic head against a wall at v1: 2 I_p δ_m/v1, I_p = ∫₀¹ dx/√(1 − x^(p+1)) =
  // Γ(1/n) Γ(1/2) / (n Γ(1/n + 1/2)), n = p + 1 (π/2 for the linear spring).
  const double n = c.exponent + 1;
  const double I = std::exp(std::lgamma(1 / n) + std::lgamma(0.5) - std::lgamma(1 / n + 0.5)) / n;
  // ... and against the string's dashpot, 2ρa (h = 0: the exact problem): at least π μ (the
  // linear spring's π/(ω0 √(1 − ζ²)) at its least, ζ = 1/√2; larger for p > 1).
  return std::max(2 * I * dm / v1, std::numbers::pi * scene.mass_ratio_time());
}

double head_potential(const ContactParams& c, double delta) {
  return delta > 0 ? c.stiffness * std::pow(delta, c.exponent + 1) / (c.exponent + 1) : 0.0;
}

std::vector<double> compliant_error_exponents(double p) {
  std::vector<double> e;
  for (int k = 1; k <= 7; ++k) e.push_back(2.0 * k);
  if (std::abs(p - std::round(p)) > 1e-12)
    for (int k = 1; k <= 6; ++k)
      for (int j = 0; j <= 12; ++j) e.push_back(k * p + 1 + j);
  std::sort(e.begin(), e.end());
  std::vector<double> out;
  for (double x : e)
    if (x >= 2 && (out.empty() || x - out.back() > 1e-9)) out.push_back(x);
  if (out.size() > 12) out.resize(12);
  return out;
}

double contact_duration_lower_bound(const Scene& scene) {
  const double mu = scene.mass_ratio_time(), beta = scene.beta(), a = scene.string.wave_speed();
  double t = scene.run.t_max;
  // A held contact and a massless moving force last the whole run (to t_max, or to an end).
  const bool whole_run = scene.contact.hold || scene.impactor.massless();
  if (beta > 0 && !whole_run)
    t = std::min(t, 0.9 * mu * std::max(std::numbers::pi / std::sqrt(beta), 1.84 / beta));
  const double x0 = scene.impactor.position;
  if (scene.string.right_end) t = std::min(t, (*scene.string.right_end - x0) / a);
  if (scene.string.left_end) t = std::min(t, (x0 - *scene.string.left_end) / a);
  // A compliant head may leave sooner than a rigid one (the spring throws it back), but not
  // sooner than 0.9 of min(τ_rigid, τ_dashpot) (core/contact.hpp; the rigid term is above).
  if (scene.contact.compliant() && !whole_run)
    t = std::min(t, 0.9 * head_contact_lower_bound(scene));
  return t;
}

void require_finite(const PointState& s, std::string_view solver) {
  if (!std::isfinite(s.t) || !std::isfinite(s.v) || !std::isfinite(s.w) || !std::isfinite(s.l) ||
      !std::isfinite(s.u0))
    throw SolverError(std::string(solver) +
                      ": non-finite state; the scene is outside the scheme's reach");
}

}  // namespace stringimpact
