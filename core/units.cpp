#include "core/units.hpp"

#include <cmath>
#include <cstdio>

namespace stringimpact {

Scene to_canonical(const Scene& sc, UnitScales& u) {
  // mu = m/(2 rho a); a massless moving force has none, and scales by 1/h (Scene::time_unit).
  const double a = sc.string.wave_speed(), mu = sc.time_unit();
  u.time = mu;
  u.length = a * mu;
  u.speed = a;
  // The string's mass over a length a mu, rho a mu: m/2 when mu = m/(2 rho a).
  u.mass = sc.impactor.mass > 0 ? sc.impactor.mass / 2 : sc.string.density * a * mu;
  u.origin = sc.impactor.position;

  Scene c = sc;
  c.string.density = 1;
  c.string.tension = 1;
  // k' = β² = (k/ρ) μ², written so that a canonical scene maps to itself bit for bit.
  c.string.support_stiffness = sc.string.support_stiffness / sc.string.density * mu * mu;
  // Distances to the ends first, then scaled: x − x0 is exact where x and x0 are close.
  if (sc.string.left_end) c.string.left_end = (*sc.string.left_end - u.origin) / u.length;
  if (sc.string.right_end) c.string.right_end = (*sc.string.right_end - u.origin) / u.length;
  c.impactor.mass = sc.impactor.mass > 0 ? 2 : 0;
  // The force unit is (m/2) a mu/mu^2 = rho a^2 = T.
  c.impactor.force = sc.impactor.force / sc.string.tension;
  if (sc.string.tension == 1) c.impactor.force = sc.impactor.force;
  c.impactor.position = 0;
  c.impactor.normal_speed = sc.impactor.normal_speed / a;
  c.impactor.tangential_speed = sc.impactor.tangential_speed / a;
  c.run.t_max = sc.run.t_max / mu;
  // The compliant head (scene.cpp's validate checks the range): F' = F/T (the force unit
  // (m/2) a mu/mu² is ρa² = T), δ' = δ/(aμ), so K' = K (aμ)^p/T; α δ′ is unit-free: α' = α a.
  if (sc.contact.compliant()) {
    c.contact.stiffness = std::exp(std::log(sc.contact.stiffness) +
                                   sc.contact.exponent * std::log(u.length) -
                                   std::log(sc.string.tension));
    if (u.length == 1 && sc.string.tension == 1) c.contact.stiffness = sc.contact.stiffness;
    c.contact.damping = sc.contact.damping * a;
  }
  for (double& t : c.output.snapshot_times) t /= mu;
  return c;
}

void from_canonical(Outcome& o, const UnitScales& u) {
  ContactSummary& c = o.contact;
  c.duration *= u.time;
  c.normal_velocity *= u.speed;
  c.tangential_velocity *= u.speed;
  c.slide *= u.length;
  c.deflection *= u.length;
  if (c.max_force) *c.max_force *= u.force();
  if (c.min_force) *c.min_force *= u.force();
  if (c.max_deflection) *c.max_deflection *= u.length;
  if (c.steady_state_deflection) *c.steady_state_deflection *= u.length;
  if (c.max_compression) *c.max_compression *= u.length;
  if (c.energy_lost) *c.energy_lost *= u.energy();
  for (ContactRecord& r : o.contacts) {
    r.start *= u.time;
    r.end *= u.time;
    r.normal_velocity *= u.speed;
    r.tangential_velocity *= u.speed;
  }
  Trace& tr = o.trace;
  for (double& x : tr.t) x *= u.time;
  for (double& x : tr.u0) x *= u.length;
  for (double& x : tr.u0_dot) x *= u.speed;
  for (double& x : tr.l) x = u.origin + x * u.length;
  for (double& x : tr.l_dot) x *= u.speed;
  for (double& x : tr.contact_force) x *= u.force();
  for (double& x : tr.compression) x *= u.length;
  for (double& x : tr.string_energy) x *= u.energy();
  for (double& x : tr.point_energy) x *= u.energy();
  for (Snapshot& s : o.snapshots) {
    s.t *= u.time;
    for (double& x : s.x) x = u.origin + x * u.length;
    for (double& x : s.u) x *= u.length;
  }
}

std::string units_note(const UnitScales& u) {
  if (u.time == 1 && u.length == 1 && u.origin == 0) return {};
  char buf[160];
  std::snprintf(buf, sizeof buf,
                " [the solver works in units of mu = %.6g and a mu = %.6g, from the impact at "
                "x = %.17g]",
                u.time, u.length, u.origin);
  return buf;
}

}  // namespace stringimpact
