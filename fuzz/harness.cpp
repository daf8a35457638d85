// fuzz/harness.cpp — see harness.hpp.
#include "fuzz/harness.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <locale>
#include <sstream>
#include <typeinfo>

namespace stringimpact::fuzz {

namespace {

std::string num(double x) {
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os.precision(17);  // %.17g: round-trip exact; integers below 1e17 print as TOML integers
  os << x;
  return os.str();
}

bool same_scene(const Scene& a, const Scene& b) {
  return a.string.density == b.string.density && a.string.tension == b.string.tension &&
         a.string.support_stiffness == b.string.support_stiffness &&
         a.string.left_end == b.string.left_end && a.string.right_end == b.string.right_end &&
         a.impactor.mass == b.impactor.mass && a.impactor.normal_speed == b.impactor.normal_speed &&
         a.impactor.tangential_speed == b.impactor.tangential_speed &&
         a.impactor.position == b.impactor.position && a.impactor.force == b.impactor.force &&
         a.impactor.path == b.impactor.path && a.contact.hold == b.contact.hold &&
         a.run.t_max == b.run.t_max &&
         a.output.snapshot_times == b.output.snapshot_times &&
         a.output.snapshot_points == b.output.snapshot_points;
}

}  // namespace

SceneInput split_input(const std::uint8_t* data, std::size_t size) {
  SceneInput in;
  const char* p = reinterpret_cast<const char*>(data);
  const char* end = p + size;
  const char* nul = std::find(p, end, '\0');
  in.toml.assign(p, nul);
  while (nul != end && in.overrides.size() < max_overrides) {
    p = nul + 1;
    nul = std::find(p, end, '\0');
    in.overrides.emplace_back(p, nul);
  }
  return in;
}

std::string invariant_violation(const Scene& sc) {
  const StringParams& s = sc.string;
  const ImpactorParams& p = sc.impactor;
  const OutputParams& o = sc.output;
  std::ostringstream why;
  const auto finite = [&](const char* name, double x) {
    if (!std::isfinite(x)) why << name << " = " << num(x) << " is not finite; ";
  };
  finite("string.density", s.density);
  finite("string.tension", s.tension);
  finite("string.support_stiffness", s.support_stiffness);
  if (s.left_end) finite("string.left_end", *s.left_end);
  if (s.right_end) finite("string.right_end", *s.right_end);
  finite("impactor.mass", p.mass);
  finite("impactor.normal_speed", p.normal_speed);
  finite("impactor.tangential_speed", p.tangential_speed);
  finite("impactor.position", p.position);
  finite("impactor.force", p.force);
  finite("run.t_max", sc.run.t_max);
  for (double t : o.snapshot_times) finite("output.snapshot_times[]", t);
  // The derived groups every solver uses.
  finite("a = sqrt(T/rho)", s.wave_speed());
  finite("h = sqrt(k/rho)", s.support_frequency());
  finite("mu = m/(2 rho a)", sc.mass_ratio_time());
  finite("the time unit", sc.time_unit());
  finite("beta", sc.beta());
  finite("V0", p.speed());
  finite("phi0", p.angle_deg());

  if (!(s.density > 0)) why << "density " << num(s.density) << " not > 0; ";
  if (!(s.tension > 0)) why << "tension " << num(s.tension) << " not > 0; ";
  if (!(s.support_stiffness >= 0)) why << "support_stiffness < 0; ";
  // A massless moving force (mass 0) is guided, pushed (force > 0), rigid and without a
  // normal speed; a load set down (normal speed 0) has a force; a guided path may run above a
  // but not within min_resonance_gap of it (issue 28).
  const bool massless_ok = p.mass == 0 && p.prescribed() && p.force > 0 && p.normal_speed == 0 &&
                           !sc.contact.compliant();
  if (!(p.mass > 0) && !massless_ok) why << "mass not > 0 (nor a massless moving force); ";
  if (!(p.force >= 0)) why << "force < 0; ";
  if (!(p.normal_speed > 0) && !(p.normal_speed == 0 && p.force > 0))
    why << "normal speed not > 0 (nor 0 with a force); ";
  const double va = std::abs(p.tangential_speed) / s.wave_speed();
  if (!p.prescribed() && !(va < 1)) why << "|v2| not < a on a free path; ";
  if (p.prescribed() && !(std::abs(va - 1) >= min_resonance_gap)) why << "|v2| resonant; ";
  if (!(sc.time_unit() > 0)) why << "time unit not > 0; ";
  if (!(sc.run.t_max > 0)) why << "t_max not > 0; ";
  if (!(s.wave_speed() > 0)) why << "a = " << num(s.wave_speed()) << " not > 0; ";
  if (!(sc.mass_ratio_time() > 0) && p.mass > 0)
    why << "mu = " << num(sc.mass_ratio_time()) << " not > 0; ";
  if (!(p.angle_deg() > -90 && p.angle_deg() < 90) && p.normal_speed > 0)
    why << "phi0 not in (-90, 90); ";
  if (s.left_end && !(*s.left_end < p.position)) why << "left_end not < position; ";
  if (s.right_end && !(p.position < *s.right_end)) why << "right_end not > position; ";
  for (double t : o.snapshot_times)
    if (!(t >= 0)) why << "snapshot time " << num(t) << " < 0; ";
  if (o.snapshot_points < 2 || o.snapshot_points > OutputParams::max_snapshot_points)
    why << "snapshot_points = " << o.snapshot_points << " out of range; ";
  if (o.snapshot_times.size() > static_cast<std::size_t>(OutputParams::max_snapshot_times))
    why << o.snapshot_times.size() << " snapshot times; ";
  if (static_cast<long long>(o.snapshot_points) * static_cast<long long>(o.snapshot_times.size()) >
      OutputParams::max_snapshot_values)
    why << "points x times over the limit; ";
  return why.str();
}

std::string scene_to_toml(const Scene& sc) {
  std::string t = "[string]\ndensity = " + num(sc.string.density) +
                  "\ntension = " + num(sc.string.tension) +
                  "\nsupport_stiffness = " + num(sc.string.support_stiffness) + "\n";
  if (sc.string.left_end) t += "left_end = " + num(*sc.string.left_end) + "\n";
  if (sc.string.right_end) t += "right_end = " + num(*sc.string.right_end) + "\n";
  t += "[impactor]\nmass = " + num(sc.impactor.mass) +
       "\nnormal_speed = " + num(sc.impactor.normal_speed) +
       "\ntangential_speed = " + num(sc.impactor.tangential_speed) +
       "\nposition = " + num(sc.impactor.position) + "\n";
  if (sc.impactor.prescribed()) t += "path = \"prescribed\"\n";
  if (sc.impactor.force != 0) t += "force = " + num(sc.impactor.force) + "\n";
  if (sc.contact.hold) t += "[contact]\nhold = true\n";
  t += "[run]\nt_max = " + num(sc.run.t_max) + "\n";
  t += "[output]\nsnapshot_points = " + std::to_string(sc.output.snapshot_points) +
       "\nsnapshot_times = [";
  for (std::size_t i = 0; i < sc.output.snapshot_times.size(); ++i)
    t += (i ? ", " : "") + num(sc.output.snapshot_times[i]);
  return t + "]\n";
}

Verdict check_scene(const std::string& toml, const std::vector<std::string>& overrides) {
  const auto finding = [](std::string what) { return Verdict{Outcome::Finding, std::move(what)}; };
  Scene sc;
  try {
    sc = parse_scene(toml, overrides, "<fuzz>");
  } catch (const SceneError& e) {
    return {Outcome::Refused, e.what()};
  } catch (const std::exception& e) {
    return finding(std::string("parse_scene threw ") + typeid(e).name() +
                   " (not a SceneError): " + e.what());
  } catch (...) {
    return finding("parse_scene threw something that is not a std::exception");
  }
  if (const std::string v = invariant_violation(sc); !v.empty())
    return finding("parse_scene accepted a scene that breaks the invariants: " + v);
  try {
    validate(sc);
  } catch (const std::exception& e) {
    return finding(std::string("validate() refuses the scene parse_scene returned: ") + e.what());
  }
  const std::string again = scene_to_toml(sc);
  try {
    if (!same_scene(sc, parse_scene(again, {}, "<round trip>")))
      return finding("the scene printed back as TOML parses to a different scene:\n" + again);
  } catch (const std::exception& e) {
    return finding(std::string("the scene printed back as TOML is refused: ") + e.what() +
                   "\n" + again);
  }
  return {Outcome::Accepted, ""};
}

Verdict check_input(const std::uint8_t* data, std::size_t size) {
  const SceneInput in = split_input(data, size);
  Verdict v = check_scene(in.toml, in.overrides);
  if (v.outcome == Outcome::Finding) return v;
  if (in.toml.size() != size) {  // a NUL: the whole input as one document too
    Verdict whole = check_scene(std::string(reinterpret_cast<const char*>(data), size), {});
    if (whole.outcome == Outcome::Finding) {
      whole.detail = "(the whole input as one TOML document) " + whole.detail;
      return whole;
    }
  }
  return v;
}

}  // namespace stringimpact::fuzz
