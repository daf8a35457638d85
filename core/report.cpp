// core/report.cpp — JSON record, human summary, tolerance, --output files (see report.hpp).
#include "core/report.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "core/contact.hpp"

extern char** environ;

namespace stringimpact {

namespace fs = std::filesystem;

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

std::string csv_timeseries(const Trace& tr) {
  const std::size_t n = tr.t.size();
  const std::vector<const std::vector<double>*> cols = {
      &tr.t, &tr.u0, &tr.u0_dot, &tr.l, &tr.l_dot, &tr.contact_force, &tr.string_energy,
      &tr.point_energy};
  for (const auto* c : cols)
    if (c->size() != n) throw SolverError("trace columns have inconsistent lengths");
  std::string out = "t,u0,u0_dot,l,l_dot,contact_force,string_energy,point_energy\n";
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

std::string csv_snapshot(const Snapshot& s) {
  if (s.x.size() != s.u.size()) throw SolverError("snapshot x and u have different lengths");
  std::string out = "# t = " + g17(s.t) + "\nx,u\n";
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.u[i]))
      throw SolverError("non-finite value in the snapshot at t = " + g17(s.t));
    out += g17(s.x[i]) + "," + g17(s.u[i]) + "\n";
  }
  return out;
}

std::string errno_text(int e) { return std::strerror(e); }

SceneError output_error(const std::string& why) { return SceneError("--output", why); }

// The gnuplot script of the time series: fixed text. Its data is 'timeseries.csv' in the
// working directory (DIR), its output ARG1 and its page title ARG2 (a string variable: never
// read as commands; noenhanced: no markup). column(k), not $k: no call-argument expansion.
const char* const timeseries_script =
    "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
    "  set terminal pngcairo size 1400,1000 noenhanced\n"
    "} else {\n"
    "  set terminal png size 1400,1000 noenhanced\n"
    "}\n"
    "set output ARG1\n"
    "set datafile separator ','\n"
    "set grid\n"
    "set xlabel 't' noenhanced\n"
    "set multiplot layout 2,2 title ARG2 noenhanced\n"
    "set title 'deflection of the point' noenhanced\n"
    "plot 'timeseries.csv' skip 1 using 1:2 with lines title 'u0'\n"
    "set title 'velocities' noenhanced\n"
    "plot 'timeseries.csv' skip 1 using 1:3 with lines title \"u0'\", "
    "'timeseries.csv' skip 1 using 1:5 with lines title \"l'\"\n"
    "set title 'contact force' noenhanced\n"
    "plot 'timeseries.csv' skip 1 using 1:6 with lines title \"m u0''\"\n"
    "set title 'energy' noenhanced\n"
    "plot 'timeseries.csv' skip 1 using 1:7 with lines title 'string', "
    "'timeseries.csv' skip 1 using 1:8 with lines title 'point', "
    "'timeseries.csv' skip 1 using 1:(column(7)+column(8)) with lines title 'total'\n"
    "unset multiplot\n"
    "set output\n";

void emit(std::vector<std::string>* messages, const std::string& line) {
  if (messages)
    messages->push_back(line);
  else
    std::cerr << line << "\n" << std::flush;
}

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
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
  return {{"string", str},
          {"impactor", imp},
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

nlohmann::json outcome_to_json(const Scene& sc, const Outcome& o) {
  using nlohmann::json;
  const ContactSummary& c = o.contact;
  const Dimensionless d = dimensionless(sc, c);
  json j = {
      {"solver", o.solver},
      {"solver_choice", o.solver_choice},
      {"scene", scene_to_json(sc)},
      {"contact",
       {{"ended", c.ended},
        {"end_reason", end_reason(c.ended, c.end_reason)},
        {"duration", c.duration},
        {"normal_velocity", c.normal_velocity},
        {"tangential_velocity", c.tangential_velocity},
        {"slide", c.slide},
        {"restitution", c.restitution},
        {"reflection_angle_deg", c.reflection_angle_deg},
        {"deflection", c.deflection}}},
      {"dimensionless",
       {{"beta", d.beta},
        {"tau_star", d.tau_star},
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
       {{"energy_drift", o.diagnostics.energy_drift},
        {"wave_momentum_drift", o.diagnostics.wave_momentum_drift}}},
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
  check_finite(j, "");
  return j;
}

std::string outcome_summary(const Scene& sc, const Outcome& o) {
  const ContactSummary& c = o.contact;
  const Dimensionless d = dimensionless(sc, c);
  std::vector<std::pair<std::string, std::string>> rows = {
      {"solver", o.solver},
      {"solver choice", o.solver_choice + (o.solver_choice_note.empty()
                                               ? std::string()
                                               : " (" + o.solver_choice_note + ")")},
      {"beta = h m/(2 rho a)", g(d.beta)},
      {"phi0 (impact angle)", g(d.impact_angle_deg) + " deg"},
      {"contact ended", c.ended ? "yes" : "no (state at t_max)"},
      {"tau* = 2 rho a t*/m", g(d.tau_star)},
      {"K (energy restitution)", g(c.restitution)},
      {"phi* (reflection angle)", g(c.reflection_angle_deg) + " deg"},
      {"z* = 2 rho l(t*)/m", g(d.z_star)},
      {"u0'(t*)", g(c.normal_velocity)},
      {"l'(t*)", g(c.tangential_velocity)},
      {"contacts", o.contacts.empty() ? std::string("1 (only the first simulated)")
                                      : std::to_string(o.contacts.size()) +
                                            (o.contacts_complete ? "" : " (more may follow)")},
      {"error estimate", g(o.accuracy.error_estimate, 3) +
                             (o.accuracy.method.empty() ? "" : " (" + o.accuracy.method + ")")},
      {"tolerance met", tolerance_cell(o)},
      {"energy drift", g(o.diagnostics.energy_drift, 3)},
      {"wave-momentum drift", g(o.diagnostics.wave_momentum_drift, 3)},
      {"wall time", g(o.cost.wall_seconds, 3) + " s"},
      {"resolution / path", std::to_string(o.cost.resolution) + " / " +
                                (o.cost.path.empty() ? "-" : o.cost.path) + " (" +
                                std::to_string(o.cost.levels) + " level" +
                                (o.cost.levels == 1 ? "" : "s") + ", work " +
                                std::to_string(o.cost.work) + ")"},
  };
  if (!o.contacts_note.empty()) {
    const auto at = std::find_if(rows.begin(), rows.end(),
                                 [](const auto& r) { return r.first == "contacts"; });
    rows.insert(at + 1, {"contacts stop", o.contacts_note});
  }
  std::size_t w = 0;
  for (const auto& r : rows) w = std::max(w, r.first.size());
  std::string out;
  for (const auto& [k, v] : rows) out += "  " + k + std::string(w - k.size() + 2, ' ') + v + "\n";
  return out;
}


// ---- output directories -------------------------------------------------------------------

bool is_output_name(const std::string& name) {
  static const char* const fixed[] = {"summary.json",        "timeseries.csv",
                                      "timeseries.png",      "sweep.csv",
                                      "sweep.png",           "jumps.json",
                                      "timings.csv",         "sweep-manifest.json",
                                      "sweep-points.jsonl",
                                      // stringimpact validate --output (app/validate.hpp)
                                      "validate.csv",        "validate-orders.csv",
                                      "validate-errors.png", "validate-orders.png",
                                      "validate.json"};
  for (const char* f : fixed)
    if (name == f) return true;
  const std::string_view n(name);
  constexpr std::string_view pre = "snapshot_", post = ".csv";
  return n.size() > pre.size() + post.size() && n.substr(0, pre.size()) == pre &&
         n.substr(n.size() - post.size()) == post &&
         all_digits(n.substr(pre.size(), n.size() - pre.size() - post.size()));
}

bool is_output_or_temporary_name(const std::string& name) {
  if (is_output_name(name)) return true;
  // ".NAME.tmp-DIGITS" with NAME one of ours or the plot script "plot.gp".
  if (name.size() < 2 || name[0] != '.') return false;
  const std::size_t at = name.rfind(".tmp-");
  if (at == std::string::npos || at < 2 || !all_digits(std::string_view(name).substr(at + 5)))
    return false;
  const std::string base = name.substr(1, at - 1);
  return base == "plot.gp" || is_output_name(base);
}

void check_output_dir(const fs::path& dir, bool force) {
  const auto fail = [](const std::string& why) { return output_error(why); };
  if (dir.empty()) throw fail("empty path");
  check_printable("--output", dir.string());
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw fail("'" + dir.string() + "' exists and is not a directory");
    if (!fs::is_empty(dir, ec) && !force)
      throw fail("directory exists and is not empty; use --force");
    if (::access(dir.c_str(), W_OK) != 0)
      throw fail("directory '" + dir.string() + "' is not writable");
    // --force replaces our files; a directory under one of our names cannot be replaced.
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (is_output_name(name) && fs::is_directory(it->symlink_status(ec)))
        throw fail("'" + (dir / name).string() + "' is a directory; --force replaces only files");
    }
    return;
  }
  // It will be created: its nearest existing ancestor must be a writable directory.
  fs::path up = fs::absolute(dir, ec).parent_path();
  while (!up.empty() && !fs::exists(up, ec) && up != up.root_path()) up = up.parent_path();
  if (up.empty() || !fs::is_directory(up, ec) || ::access(up.c_str(), W_OK) != 0)
    throw fail("cannot create '" + dir.string() + "': '" + up.string() +
               "' is not a writable directory");
}

std::optional<fs::path> find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    std::error_code ec;
    const fs::path p = fs::absolute(fs::path(dir) / "gnuplot", ec);
    if (ec) continue;
    struct stat st {};
    if (::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0)
      return p;
  }
  return std::nullopt;
}

OutputDir::OutputDir(const fs::path& dir) : path_(dir) {
  check_printable("--output", dir.string());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw output_error("cannot create '" + dir.string() + "': " + ec.message());
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw output_error("cannot open '" + dir.string() + "': " + errno_text(errno));
}

OutputDir::~OutputDir() {
  for (const std::string& t : temporaries_) ::unlinkat(fd_, t.c_str(), 0);
  if (fd_ >= 0) ::close(fd_);
}

std::string OutputDir::temporary_name(const std::string& name) const {
  return "." + name + ".tmp-" + std::to_string(::getpid());
}

int OutputDir::create_temporary(const std::string& tmp) {
  // O_EXCL|O_NOFOLLOW: a fresh regular file of ours, never an existing file or a link.
  const int f = ::openat(fd_, tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                         0644);
  if (f < 0)
    throw output_error("cannot create '" + (path_ / tmp).string() + "': " + errno_text(errno));
  temporaries_.insert(tmp);
  return f;
}

void OutputDir::drop_temporary(const std::string& tmp) {
  ::unlinkat(fd_, tmp.c_str(), 0);
  temporaries_.erase(tmp);
}

std::vector<std::string> OutputDir::remove_previous() {
  std::vector<std::string> names;
  const int d = ::dup(fd_);
  if (d < 0) throw output_error("cannot read '" + path_.string() + "': " + errno_text(errno));
  DIR* dp = ::fdopendir(d);
  if (!dp) {
    const int e = errno;
    ::close(d);
    throw output_error("cannot read '" + path_.string() + "': " + errno_text(e));
  }
  ::rewinddir(dp);
  while (const dirent* de = ::readdir(dp)) {
    const std::string n = de->d_name;
    if (is_output_or_temporary_name(n) && !temporaries_.count(n)) names.push_back(n);
  }
  ::closedir(dp);
  // The markers of a complete set first: a kill from here on leaves no marker.
  const auto rank = [](const std::string& n) {
    return n == "summary.json" ? 0 : n == "jumps.json" || n == "validate.json" ? 1 : 2;
  };
  std::sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
    return rank(a) != rank(b) ? rank(a) < rank(b) : a < b;
  });
  std::vector<std::string> removed;
  for (const std::string& n : names) {
    struct stat st {};
    if (::fstatat(fd_, n.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) continue;
    if (S_ISDIR(st.st_mode)) continue;  // not a file of ours (check_output_dir refuses these)
    if (::unlinkat(fd_, n.c_str(), 0) != 0) {
      if (errno == ENOENT) continue;
      throw output_error("cannot remove '" + (path_ / n).string() + "': " + errno_text(errno));
    }
    removed.push_back(n);
  }
  return removed;
}

namespace {
bool write_all(int f, std::string_view text) {
  while (!text.empty()) {
    const ssize_t k = ::write(f, text.data(), text.size());
    if (k < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    text.remove_prefix(static_cast<std::size_t>(k));
  }
  return true;
}
}  // namespace

void OutputDir::write(const std::string& name, const std::string& text) {
  const std::string tmp = temporary_name(name);
  const int f = create_temporary(tmp);
  const bool ok = write_all(f, text) && ::fsync(f) == 0;
  const int e = errno;
  const bool closed = ::close(f) == 0;
  if (!ok || !closed || ::renameat(fd_, tmp.c_str(), fd_, name.c_str()) != 0) {
    const int err = !ok ? e : errno;
    drop_temporary(tmp);
    throw output_error("cannot write '" + (path_ / name).string() + "': " + errno_text(err));
  }
  temporaries_.erase(tmp);
}

void OutputDir::sync() { ::fsync(fd_); }

namespace {

// gnuplot's stderr for a one-line message: control characters folded, cut at `limit`.
std::string one_line(const std::string& s, std::size_t limit = 400) {
  std::string out;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      if (!out.empty() && out.back() != ' ') out += " | ";
    } else if (c < 0x20 || c == 0x7f) {
      out += ' ';
    } else {
      out += ch;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == '|')) out.pop_back();
  if (out.size() > limit) out = out.substr(0, limit) + " ... (truncated)";
  return out;
}

// Is DIR/name a regular file (not a link) that starts like a PNG?
bool is_png(int dirfd, const std::string& name) {
  const int f = ::openat(dirfd, name.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (f < 0) return false;
  struct stat st {};
  unsigned char sig[8] = {};
  const bool ok = ::fstat(f, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 8 &&
                  ::read(f, sig, 8) == 8 && std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0 &&
                  ::fsync(f) == 0;
  ::close(f);
  return ok;
}

constexpr int gnuplot_timeout_seconds = 120;

}  // namespace

PlotStatus OutputDir::plot(const std::string& png, const std::string& script,
                           const std::vector<std::string>& args, std::string& message) {
  const std::optional<fs::path> gp = find_gnuplot();
  if (!gp) {
    message = "note: gnuplot is not installed (not on PATH); " + png + " not written";
    return PlotStatus::no_gnuplot;
  }
  // The script, as a temporary file of fixed text; the PNG's temporary, created by us (so
  // that gnuplot writes into a fresh regular file, never through a link).
  const std::string script_tmp = temporary_name("plot.gp");
  {
    const int f = create_temporary(script_tmp);
    const bool ok = write_all(f, script);
    ::close(f);
    if (!ok) {
      drop_temporary(script_tmp);
      throw output_error("cannot write '" + (path_ / script_tmp).string() + "'");
    }
  }
  const std::string out_tmp = temporary_name(png);
  ::close(create_temporary(out_tmp));

  const auto fail = [&](const std::string& why) {
    drop_temporary(script_tmp);
    drop_temporary(out_tmp);
    message = "warning: gnuplot failed on " + png + ": " + why + "; " + png + " not written";
    return PlotStatus::failed;
  };

  int pfd[2];
  if (::pipe2(pfd, O_CLOEXEC) != 0) return fail(std::string("pipe: ") + errno_text(errno));
  // No shell: argv as is, working directory DIR, stdin and stdout /dev/null, stderr to us.
  std::vector<std::string> argv_s = {gp->string(), "-c", script_tmp, out_tmp};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addfchdir_np(&fa, fd_);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, pfd[1], 2);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, gp->c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(pfd[1]);
  if (rc != 0) {
    ::close(pfd[0]);
    return fail("cannot start " + gp->string() + ": " + errno_text(rc));
  }
  // Its stderr (the first 4 KiB kept), until it closes or the time is up.
  std::string err;
  bool timed_out = false;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::seconds(gnuplot_timeout_seconds);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd p{pfd[0], POLLIN, 0};
    const int pr = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (pr < 0 && errno != EINTR) break;
    if (pr <= 0) continue;
    char buf[4096];
    const ssize_t k = ::read(pfd[0], buf, sizeof buf);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) break;
    if (err.size() < 4096) err.append(buf, static_cast<std::size_t>(k));
  }
  ::close(pfd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  drop_temporary(script_tmp);
  if (timed_out)
    return fail("no answer in " + std::to_string(gnuplot_timeout_seconds) + " s (killed)");
  if (WIFSIGNALED(status))
    return fail("killed by signal " + std::to_string(WTERMSIG(status)) +
                (err.empty() ? "" : ": " + one_line(err)));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return fail("exit status " + std::to_string(WEXITSTATUS(status)) +
                (err.empty() ? "" : ": " + one_line(err)));
  if (!is_png(fd_, out_tmp))
    return fail("exit status 0 but no PNG" + (err.empty() ? "" : ": " + one_line(err)));
  if (::renameat(fd_, out_tmp.c_str(), fd_, png.c_str()) != 0) {
    const int e = errno;
    drop_temporary(out_tmp);
    throw output_error("cannot write '" + (path_ / png).string() + "': " + errno_text(e));
  }
  temporaries_.erase(out_tmp);
  return PlotStatus::written;
}

std::vector<fs::path> write_outputs(const fs::path& dir, bool force, const Scene& sc,
                                    const Outcome& o, std::vector<std::string>* messages) {
  check_output_dir(dir, force);
  // Everything that can fail on the outcome's side fails here, before anything is written.
  const std::string summary = outcome_to_json(sc, o).dump(2) + "\n";
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back("timeseries.csv", csv_timeseries(o.trace));
  for (std::size_t k = 0; k < o.snapshots.size(); ++k)
    files.emplace_back("snapshot_" + std::to_string(k) + ".csv", csv_snapshot(o.snapshots[k]));

  OutputDir out(dir);
  out.remove_previous();  // summary.json first: from here on the set is incomplete
  std::vector<fs::path> written;
  for (const auto& [name, text] : files) {
    out.write(name, text);
    written.push_back(dir / name);
  }
  if (o.trace.t.size() >= 2) {
    const std::string title = "stringimpact " + o.solver + ": beta = " + g(sc.beta(), 6) +
                              ", phi0 = " + g(sc.impactor.angle_deg(), 6) + " deg";
    std::string msg;
    if (out.plot("timeseries.png", timeseries_script, {title}, msg) == PlotStatus::written)
      written.push_back(dir / "timeseries.png");
    else
      emit(messages, "stringimpact: " + msg);
  }
  out.write("summary.json", summary);  // last: its presence means the set is complete
  written.push_back(dir / "summary.json");
  out.sync();
  return written;
}

std::string format_g17(double x) { return g17(x); }

}  // namespace stringimpact
