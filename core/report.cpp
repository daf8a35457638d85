// core/report.cpp — JSON record, human summary, tolerance, the CSV texts (see report.hpp).
#include "core/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "core/contact.hpp"

namespace stringimpact {

namespace {

// A NaN or an infinity in the output is a solver bug: say where, never print it.
void check_finite(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>()))
      throw SolverError("non-finite value in the outcome: " + path + " = " +
                        std::to_string(j.get<double>()));
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      check_finite(it.value(), path.empty() ? it.key() : path + "." + it.key());
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      check_finite(j[i], path + "[" + std::to_string(i) + "]");
  }
}

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string g(double x, int digits = 10) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

}  // namespace

// ---- strings from the user ----------------------------------------------------------------

void check_printable(const std::string& flag, const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "0x%02x", c);
      throw SceneError(flag, std::string("contains the control character ") + buf +
                                 " at byte " + std::to_string(i + 1) +
                                 "; labels, titles and paths must be printable text");
    }
  }
}

// ---- the tolerance ------------------------------------------------------------------------

double tolerance_estimate(const Outcome& o) {
  double worst = o.accuracy.error_estimate;
  if (std::isnan(worst)) return worst;
  for (const ContactRecord& c : o.contacts)
    if (std::isfinite(c.error_estimate)) worst = std::max(worst, c.error_estimate);
  return worst;
}

void settle_tolerance(Outcome& o, const SolverOptions& opt) {
  if (opt.resolution) {
    o.accuracy.requested_tol.reset();
    o.accuracy.tolerance_met.reset();
    return;
  }
  const double tol = opt.effective_tol();
  o.accuracy.requested_tol = tol;
  o.accuracy.tolerance_met = tolerance_estimate(o) <= tol;  // false for a NaN
}

std::string tolerance_warning(const Outcome& o) {
  if (!o.accuracy.tolerance_met || *o.accuracy.tolerance_met || !o.accuracy.requested_tol)
    return "";
  // Which contact: a later one's estimate can exceed the tolerance where the first's meets it.
  const double worst = tolerance_estimate(o);
  std::string which;
  if (!(o.accuracy.error_estimate >= worst))
    for (std::size_t k = 1; k < o.contacts.size(); ++k)
      if (o.contacts[k].error_estimate == worst) {
        which = "; contact " + std::to_string(k + 1) + " of " + std::to_string(o.contacts.size()) +
                ", the first's " + g(o.accuracy.error_estimate, 2);
        break;
      }
  return "the tolerance was not met: error estimate " + g(worst, 2) + " > --tol " +
         g(*o.accuracy.requested_tol, 3) + " (solver " + o.solver + which + ")";
}

namespace {
// "yes (estimate 5.8e-10 <= 1e-08)", "NO (estimate 4.8e-09 > 1e-10)", or for --resolution
// "- (none requested: --resolution)".
std::string tolerance_cell(const Outcome& o) {
  if (!o.accuracy.requested_tol || !o.accuracy.tolerance_met)
    return "- (none requested: --resolution)";
  const std::string e = g(tolerance_estimate(o), 2), t = g(*o.accuracy.requested_tol, 3);
  return *o.accuracy.tolerance_met ? "yes (estimate " + e + " <= " + t + ")"
                                   : "NO (estimate " + e + " > " + t + ")";
}
}  // namespace

std::string done_line(const Outcome& o) {
  std::string tol;
  if (!o.accuracy.requested_tol || !o.accuracy.tolerance_met)
    tol = "no tolerance: --resolution";
  else
    tol = "tolerance " + g(*o.accuracy.requested_tol, 3) +
          (*o.accuracy.tolerance_met ? " met" : " NOT met");
  return o.solver + ": done: resolution " + std::to_string(o.cost.resolution) + ", " +
         std::to_string(o.cost.levels) + (o.cost.levels == 1 ? " level" : " levels") +
         ", error estimate " + g(tolerance_estimate(o), 2) + " (" + tol + "), " +
         g(o.cost.wall_seconds, 2) + " s";
}

// ---- the record ---------------------------------------------------------------------------

namespace {
// [contact]: the law, and a compliant head's parameters (a rigid contact has none).
nlohmann::json contact_echo(const ContactParams& c) {
  nlohmann::json j = {{"law", std::string(law_name(c.law))}};
  if (c.compliant()) {
    j["stiffness"] = c.stiffness;
    j["exponent"] = c.exponent;
    j["damping"] = c.damping;
  }
  j["hold"] = c.hold;
  return j;
}
}  // namespace

nlohmann::json scene_to_json(const Scene& sc) {
  using nlohmann::json;
  json str = {{"density", sc.string.density},
              {"tension", sc.string.tension},
              {"support_stiffness", sc.string.support_stiffness}};
  if (sc.string.left_end) str["left_end"] = *sc.string.left_end;
  if (sc.string.right_end) str["right_end"] = *sc.string.right_end;
  const ImpactorParams& p = sc.impactor;
  json imp = {{"mass", p.mass},
              {"position", p.position},
              {"normal_speed", p.normal_speed},
              {"tangential_speed", p.tangential_speed},
              {"speed", p.speed()},
              {"angle_deg", p.angle_deg()},
              {"velocity_form",
               p.form == VelocityForm::SpeedAngle ? "speed_angle" : "components"}};
  imp["path"] = p.prescribed() ? "prescribed" : "free";
  imp["force"] = p.force;
  return {{"string", str},
          {"impactor", imp},
          {"contact", contact_echo(sc.contact)},
          {"run", {{"t_max", sc.run.t_max}}},
          {"output",
           {{"snapshot_times", sc.output.snapshot_times},
            {"snapshot_points", sc.output.snapshot_points}}}};
}

namespace {
std::string end_reason(bool ended, const std::string& reason) {
  return !reason.empty() ? reason : ended ? "force_zero" : "t_max";
}
}  // namespace

namespace {
// A number, or null where the contact had not ended (t* and τ* do not exist then).
nlohmann::json if_ended(bool ended, double x) {
  return ended ? nlohmann::json(x) : nlohmann::json(nullptr);
}

// The point's state when the contact ended (or the run stopped): contact's fields besides
// its end, and state_at_t_max's besides the time.
nlohmann::json end_fields(const ContactSummary& c) {
  return {{"normal_velocity", c.normal_velocity},
          {"tangential_velocity", c.tangential_velocity},
          {"slide", c.slide},
          {"restitution", c.restitution},
          {"reflection_angle_deg", c.reflection_angle_deg},
          {"deflection", c.deflection}};
}

// contact.state_at_t_max: null when the contact ended, else the point's state at t_max.
nlohmann::json state_at_t_max(const ContactSummary& c) {
  if (c.ended) return nullptr;
  nlohmann::json s = end_fields(c);
  s["time"] = c.duration;
  return s;
}

nlohmann::json contact_json(const ContactSummary& c) {
  nlohmann::json j = end_fields(c);
  j["ended"] = c.ended;
  j["end_reason"] = end_reason(c.ended, c.end_reason);
  j["duration"] = if_ended(c.ended, c.duration);
  j["state_at_t_max"] = state_at_t_max(c);
  // A compliant contact's extremes and loss (absent for the rigid contact).
  if (c.max_force) j["max_force"] = *c.max_force;
  if (c.max_compression) j["max_compression"] = *c.max_compression;
  if (c.energy_lost) j["energy_lost"] = *c.energy_lost;
  // A moving load's extremes and its steady state (absent otherwise).
  if (c.min_force) j["min_force"] = *c.min_force;
  if (c.max_deflection) j["max_deflection"] = *c.max_deflection;
  if (c.steady_state_deflection) j["steady_state_deflection"] = *c.steady_state_deflection;
  return j;
}

nlohmann::json trace_level_json(const Outcome& o) {
  if (!o.trace_level) return nullptr;
  const TraceLevel& t = *o.trace_level;
  return {{"resolution", t.resolution},
          {"extrapolated", t.extrapolated},
          {"description", t.description},
          {"difference_from_summary", t.difference_from_summary}};
}
}  // namespace

std::string contact_warning(const Scene& sc, const Outcome& o) {
  if (o.contact.ended) return "";
  // A held contact and a massless moving force last to t_max by design: nothing to warn of.
  if (sc.contact.hold || sc.impactor.massless()) return "";
  const Dimensionless d = dimensionless(sc, o.contact);
  // Without a support on an infinite string (the h = 0 reduction) the force decays like
  // e^(-t/mu) and never reaches zero: a longer run would not end the contact.
  const bool never = sc.contact_never_ends();
  const std::string why = sc.contact.compliant()
                              ? "on an infinite string without a support a linear spring with "
                                "damping ratio sqrt(K m)/(4 rho a) = " + g(sc.damping_ratio(), 6) +
                                    " >= 1 never lets go (overdamped)"
                              : "on an infinite string without a support it never ends (h = 0: "
                                "the force decays like e^(-t/mu))";
  return "the contact had not ended at t_max = " + g(sc.run.t_max, 6) +
         " (run.t_max; tau = 2 rho a t/m = " + g(d.tau_star, 6) +
         "): no t* or tau* (null in the record), the state at t_max is "
         "contact.state_at_t_max; " +
         (never ? why : "raise run.t_max, e.g. to " + g(4 * sc.run.t_max, 6));
}

nlohmann::json outcome_to_json(const Scene& sc, const Outcome& o) {
  using nlohmann::json;
  const ContactSummary& c = o.contact;
  const Dimensionless d = dimensionless(sc, c);
  json j = {
      {"solver", o.solver},
      {"solver_choice", o.solver_choice},
      {"plugin", o.plugin ? json{{"name", o.plugin->name},
                                 {"version", o.plugin->version},
                                 {"digest", o.plugin->digest},
                                 {"file", o.plugin->file}}
                          : json(nullptr)},
      {"scene", scene_to_json(sc)},
      {"contact", contact_json(c)},
      {"dimensionless",
       {{"beta", d.beta},
        {"tau_star", if_ended(c.ended, d.tau_star)},
        {"tau_at_t_max", c.ended ? json(nullptr) : json(d.tau_star)},
        {"z_star", d.z_star},
        {"impact_angle_deg", d.impact_angle_deg}}},
      {"accuracy",
       {{"error_estimate", o.accuracy.error_estimate},
        {"method", o.accuracy.method},
        {"requested_tol",
         o.accuracy.requested_tol ? json(*o.accuracy.requested_tol) : json(nullptr)},
        {"tolerance_met",
         o.accuracy.tolerance_met ? json(*o.accuracy.tolerance_met) : json(nullptr)}}},
      {"diagnostics",
       {{"energy_drift", o.diagnostics.balance_checked ? json(o.diagnostics.energy_drift)
                                                       : json(nullptr)},
        {"wave_momentum_drift", o.diagnostics.balance_checked
                                    ? json(o.diagnostics.wave_momentum_drift)
                                    : json(nullptr)},
        {"balance_checked", o.diagnostics.balance_checked}}},
      {"cost",
       {{"wall_seconds", o.cost.wall_seconds},
        {"resolution", o.cost.resolution},
        {"work", o.cost.work},
        {"levels", o.cost.levels},
        {"path", o.cost.path}}},
  };
  // Every contact; a solver that simulated only the first lists it alone.
  json list = json::array();
  if (o.contacts.empty()) {
    list.push_back({{"start", 0.0}, {"end", c.duration}, {"ended", c.ended},
                    {"end_reason", end_reason(c.ended, c.end_reason)},
                    {"normal_velocity", c.normal_velocity},
                    {"tangential_velocity", c.tangential_velocity},
                    {"restitution", c.restitution},
                    {"error_estimate", o.accuracy.error_estimate}});
  } else {
    for (const ContactRecord& r : o.contacts)
      list.push_back({{"start", r.start}, {"end", r.end}, {"ended", r.ended},
                      {"end_reason", end_reason(r.ended, r.end_reason)},
                      {"normal_velocity", r.normal_velocity},
                      {"tangential_velocity", r.tangential_velocity},
                      {"restitution", r.restitution},
                      {"error_estimate", std::isfinite(r.error_estimate) ? r.error_estimate : -1.0}});
  }
  j["contacts"] = std::move(list);
  j["contacts_complete"] = o.contacts_complete;
  if (!o.contacts_note.empty()) j["contacts_note"] = o.contacts_note;
  j["trace_level"] = trace_level_json(o);
  check_finite(j, "");
  return j;
}

std::string outcome_summary(const Scene& sc, const Outcome& o) {
  const ContactSummary& c = o.contact;
  const Dimensionless d = dimensionless(sc, c);
  const std::string at_t_max = c.ended ? "" : " (at t_max)";
  std::vector<std::pair<std::string, std::string>> rows = {
      {"solver", o.solver},
      {"solver choice", o.solver_choice + (o.solver_choice_note.empty()
                                               ? std::string()
                                               : " (" + o.solver_choice_note + ")")},
  };
  if (o.plugin)
    rows.push_back({"plugin", o.plugin->name + " " + o.plugin->version + " (" + o.plugin->file + ")"});
  rows.insert(rows.end(), {
      {"beta = h m/(2 rho a)", g(d.beta)},
      {"phi0 (impact angle)", g(d.impact_angle_deg) + " deg"},
      {"contact ended", c.ended ? "yes"
                                : "no (had not ended at t_max = " + g(sc.run.t_max, 6) + ")"},
      {"tau* = 2 rho a t*/m",
       c.ended ? g(d.tau_star)
               : "- (contact had not ended at t_max; tau at t_max = " + g(d.tau_star) + ")"},
      {"K (energy restitution)", g(c.restitution) + at_t_max},
      {"phi* (reflection angle)", g(c.reflection_angle_deg) + " deg" + at_t_max},
      {"z* = 2 rho l(t*)/m", g(d.z_star) + at_t_max},
      {"u0'(t*)", g(c.normal_velocity) + at_t_max},
      {"l'(t*)", g(c.tangential_velocity) + at_t_max},
      {"contacts", o.contacts.empty() ? std::string("1 (only the first simulated)")
                                      : std::to_string(o.contacts.size()) +
                                            (o.contacts_complete ? "" : " (more may follow)")},
      {"error estimate", g(o.accuracy.error_estimate, 3) +
                             (o.accuracy.method.empty() ? "" : " (" + o.accuracy.method + ")")},
      {"tolerance met", tolerance_cell(o)},
      {"energy drift", o.diagnostics.balance_checked
                           ? g(o.diagnostics.energy_drift, 3)
                           : std::string("not checked (the force and the guide do work this "
                                         "solver does not account)")},
      {"wave-momentum drift", o.diagnostics.balance_checked
                                  ? g(o.diagnostics.wave_momentum_drift, 3)
                                  : std::string("not checked")},
      {"wall time", g(o.cost.wall_seconds, 3) + " s"},
      {"resolution / path", std::to_string(o.cost.resolution) + " / " +
                                (o.cost.path.empty() ? "-" : o.cost.path) + " (" +
                                std::to_string(o.cost.levels) + " level" +
                                (o.cost.levels == 1 ? "" : "s") + ", work " +
                                std::to_string(o.cost.work) + ")"},
  });
  if (sc.contact.compliant()) {
    const ContactParams& k = sc.contact;
    const auto at = std::find_if(rows.begin(), rows.end(),
                                 [](const auto& r) { return r.first == "contacts"; });
    std::vector<std::pair<std::string, std::string>> extra = {
        {"contact law", "hertz, F = K delta^p (1 + alpha delta'): K = " + g(k.stiffness) +
                            ", p = " + g(k.exponent) + ", alpha = " + g(k.damping)}};
    if (c.max_force) extra.push_back({"max force", g(*c.max_force)});
    if (c.max_compression) extra.push_back({"max compression", g(*c.max_compression)});
    if (c.energy_lost) extra.push_back({"energy lost (damping)", g(*c.energy_lost)});
    rows.insert(at, extra.begin(), extra.end());
  }
  if (sc.moving_load()) {
    const auto at = std::find_if(rows.begin(), rows.end(),
                                 [](const auto& r) { return r.first == "contacts"; });
    const ImpactorParams& p = sc.impactor;
    std::vector<std::pair<std::string, std::string>> extra = {
        {"moving load", std::string(p.massless() ? "a massless force" : "a mass") + " P = " +
                            g(p.force) + (p.prescribed() ? ", path prescribed at v/a = " +
                                                               g(p.tangential_speed /
                                                                 sc.string.wave_speed())
                                                         : ", path free") +
                            (p.massless()       ? ", acting throughout"
                             : sc.contact.hold ? ", contact held"
                                               : ", lift-off at F = 0")}};
    if (!sc.contact.compliant() && c.max_force) extra.push_back({"max force", g(*c.max_force)});
    if (c.min_force) extra.push_back({"min force", g(*c.min_force)});
    if (c.max_deflection) extra.push_back({"max deflection under the load", g(*c.max_deflection)});
    if (c.steady_state_deflection)
      extra.push_back({"steady-state deflection", g(*c.steady_state_deflection)});
    rows.insert(at, extra.begin(), extra.end());
  }
  if (!o.contacts_note.empty()) {
    const auto at = std::find_if(rows.begin(), rows.end(),
                                 [](const auto& r) { return r.first == "contacts"; });
    rows.insert(at + 1, {"contacts stop", o.contacts_note});
  }
  if (o.trace_level)
    rows.push_back({"trace", "resolution " + std::to_string(o.trace_level->resolution) +
                                            ", " + o.trace_level->description + "; " +
                                            g(o.trace_level->difference_from_summary, 2) +
                                            " from the summary"});
  std::size_t w = 0;
  for (const auto& r : rows) w = std::max(w, r.first.size());
  std::string out;
  for (const auto& [k, v] : rows) out += "  " + k + std::string(w - k.size() + 2, ' ') + v + "\n";
  return out;
}

// ---- the CSV files of a run ----------------------------------------------------------------

std::string timeseries_csv(const Trace& tr) {
  const std::size_t n = tr.t.size();
  std::vector<const std::vector<double>*> cols = {
      &tr.t, &tr.u0, &tr.u0_dot, &tr.l, &tr.l_dot, &tr.contact_force, &tr.string_energy,
      &tr.point_energy};
  // A compliant contact's compression δ: the last column, only where the trace has it.
  if (!tr.compression.empty()) cols.push_back(&tr.compression);
  for (const auto* c : cols)
    if (c->size() != n) throw SolverError("trace columns have inconsistent lengths");
  std::string out = std::string("t,u0,u0_dot,l,l_dot,contact_force,string_energy,point_energy") +
                    (tr.compression.empty() ? "\n" : ",compression\n");
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const double x = (*cols[c])[i];
      if (!std::isfinite(x)) throw SolverError("non-finite value in the trace at row " +
                                               std::to_string(i));
      if (c) out += ',';
      out += g17(x);
    }
    out += '\n';
  }
  return out;
}

std::string snapshot_csv(const Snapshot& s) {
  if (s.x.size() != s.u.size()) throw SolverError("snapshot x and u have different lengths");
  std::string out = "# t = " + g17(s.t) + "\nx,u\n";
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.u[i]))
      throw SolverError("non-finite value in the snapshot at t = " + g17(s.t));
    out += g17(s.x[i]) + "," + g17(s.u[i]) + "\n";
  }
  return out;
}

std::string format_g17(double x) { return g17(x); }

}  // namespace stringimpact
