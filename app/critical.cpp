// app/critical.cpp — the jump finder of `stringimpact critical` (see critical.hpp).
#include "app/critical.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace stringimpact {

namespace {

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

std::string gfmt(double x, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string key_list() {
  std::string out;
  for (const auto& k : variable_keys()) out += (out.empty() ? "" : ", ") + k;
  return out;
}

constexpr double deg = std::numbers::pi / 180.0;

}  // namespace

const std::vector<std::string>& variable_keys() {
  static const std::vector<std::string> keys = {
      "string.density",     "string.tension",         "string.support_stiffness",
      "string.left_end",    "string.right_end",       "impactor.mass",
      "impactor.position",  "impactor.speed",         "impactor.angle_deg",
      "impactor.normal_speed", "impactor.tangential_speed", "run.t_max"};
  return keys;
}

Scene with_value(const Scene& base, const std::string& key, double value) {
  if (std::find(variable_keys().begin(), variable_keys().end(), key) == variable_keys().end())
    throw SceneError("--vary", "'" + key + "' is not a numeric scene key that can be varied; "
                               "one of: " + key_list());
  if (!std::isfinite(value)) throw SceneError(key, "must be finite, got " + g17(value));
  Scene s = base;
  ImpactorParams& p = s.impactor;
  const bool polar = p.form == VelocityForm::SpeedAngle;
  const auto needs_polar = [&] {
    if (!polar)
      throw SceneError(key, "the scene gives the velocity as impactor.normal_speed + "
                            "impactor.tangential_speed; vary one of those");
  };
  const auto needs_components = [&] {
    if (polar)
      throw SceneError(key, "the scene gives the velocity as impactor.speed + "
                            "impactor.angle_deg; vary one of those");
  };
  if (key == "string.density") s.string.density = value;
  else if (key == "string.tension") s.string.tension = value;
  else if (key == "string.support_stiffness") s.string.support_stiffness = value;
  else if (key == "string.left_end") s.string.left_end = value;
  else if (key == "string.right_end") s.string.right_end = value;
  else if (key == "impactor.mass") p.mass = value;
  else if (key == "impactor.position") p.position = value;
  else if (key == "run.t_max") s.run.t_max = value;
  else if (key == "impactor.speed") {
    needs_polar();
    if (!(value > 0)) throw SceneError(key, "must be > 0, got " + g17(value));
    const double phi = std::atan2(p.tangential_speed, p.normal_speed);
    p.normal_speed = value * std::cos(phi);
    p.tangential_speed = phi == 0 ? 0.0 : value * std::sin(phi);
  } else if (key == "impactor.angle_deg") {
    needs_polar();
    if (!(value > -90.0 && value < 90.0))
      throw SceneError(key, "must lie in (-90, 90) (angle from the normal), got " + g17(value));
    const double speed = p.speed();
    p.normal_speed = speed * std::cos(value * deg);
    p.tangential_speed = value == 0 ? 0.0 : speed * std::sin(value * deg);
  } else if (key == "impactor.normal_speed") {
    needs_components();
    p.normal_speed = value;
  } else if (key == "impactor.tangential_speed") {
    needs_components();
    p.tangential_speed = value;
  }
  validate(s);
  return s;
}

double value_of(const Scene& s, const std::string& key) {
  const double none = std::numeric_limits<double>::quiet_NaN();
  if (key == "string.density") return s.string.density;
  if (key == "string.tension") return s.string.tension;
  if (key == "string.support_stiffness") return s.string.support_stiffness;
  if (key == "string.left_end") return s.string.left_end.value_or(none);
  if (key == "string.right_end") return s.string.right_end.value_or(none);
  if (key == "impactor.mass") return s.impactor.mass;
  if (key == "impactor.position") return s.impactor.position;
  if (key == "run.t_max") return s.run.t_max;
  if (key == "impactor.speed") return s.impactor.speed();
  if (key == "impactor.angle_deg") return s.impactor.angle_deg();
  if (key == "impactor.normal_speed") return s.impactor.normal_speed;
  if (key == "impactor.tangential_speed") return s.impactor.tangential_speed;
  throw SceneError("--vary", "'" + key + "' is not a numeric scene key that can be varied; "
                             "one of: " + key_list());
}

std::vector<double> scan_values(const Scene& base, const std::string& key, double from,
                                double to, int n, ScanStats* stats) {
  if (!std::isfinite(from)) throw SceneError("--from", "must be a finite number, got " + g17(from));
  if (!std::isfinite(to)) throw SceneError("--to", "must be a finite number, got " + g17(to));
  if (!(from < to))
    throw SceneError("--from", "must be < --to, got --from " + g17(from) + " and --to " + g17(to));
  if (n < 2) throw SceneError("--samples", "need at least 2 points, got " + std::to_string(n));
  (void)with_value(base, key, 0.5 * (from + to));  // an unknown key fails here, once
  const double h = (to - from) / (n - 1);
  std::vector<double> xs(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) xs[static_cast<std::size_t>(i)] = from + i * h;
  xs.back() = to;
  ScanStats local;
  ScanStats& st = stats ? *stats : local;
  // An end where the scene is invalid (mass = 0) is open: move it half a step inside.
  const auto open_end = [&](double& x, double inside, bool& flag) {
    try {
      (void)with_value(base, key, x);
    } catch (const SceneError&) {
      bool inside_ok = true;
      try {
        (void)with_value(base, key, inside);
      } catch (const SceneError&) {
        inside_ok = false;
      }
      if (!inside_ok) throw;  // not just the end: report the end's error
      x = inside;
      flag = true;
    }
  };
  open_end(xs.front(), from + 0.5 * h, st.open_from);
  open_end(xs.back(), to - 0.5 * h, st.open_to);
  for (double x : xs) (void)with_value(base, key, x);  // every scan value is a valid scene
  st.first = xs.front();
  st.last = xs.back();
  return xs;
}

std::vector<Jump> locate_jumps(const std::vector<double>& x, const std::vector<double>& d,
                               const std::function<double(double)>& f,
                               const CriticalOptions& opt, ScanStats* stats) {
  ScanStats local;
  ScanStats& st = stats ? *stats : local;
  const std::size_t n = x.size();
  if (d.size() != n) throw std::invalid_argument("locate_jumps: x and d differ in length");
  const auto say = [&](const std::string& msg) {
    if (opt.progress) opt.progress(msg);
  };
  double scale = 0;
  for (double v : d) scale = std::max(scale, std::abs(v));
  double floor = opt.min_jump > 0 ? opt.min_jump : 10 * opt.noise * scale;
  floor = std::max(floor, 64 * std::numeric_limits<double>::epsilon() * scale);
  st.floor = floor;
  std::vector<Jump> out;
  if (n < 4) return out;  // the screen needs two neighbouring intervals

  // 2. Screen. σ_i is the slope of interval i, placed at its centre c_i.
  const std::size_t m = n - 1;  // intervals
  std::vector<double> w(m), sig(m), c(m);
  for (std::size_t i = 0; i < m; ++i) {
    w[i] = x[i + 1] - x[i];
    sig[i] = (d[i + 1] - d[i]) / w[i];
    c[i] = 0.5 * (x[i] + x[i + 1]);
  }
  // The slope at c_i predicted from σ_j, σ_k (linear in the centres), and their change.
  const auto predict = [&](std::size_t i, std::size_t j, std::size_t k) {
    return sig[j] + (sig[k] - sig[j]) * (c[i] - c[j]) / (c[k] - c[j]);
  };
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < m; ++i) {
    double pred, change;
    if (i == 0) {
      pred = predict(0, 1, 2);
      change = std::abs(sig[2] - sig[1]);
    } else if (i == m - 1) {
      pred = predict(i, i - 2, i - 1);
      change = std::abs(sig[i - 1] - sig[i - 2]);
    } else {
      pred = predict(i, i - 1, i + 1);
      change = 0.5 * std::abs(sig[i + 1] - sig[i - 1]);
    }
    const double dev = std::abs(d[i + 1] - d[i] - w[i] * pred);
    if (dev > floor && dev > w[i] * change) candidates.push_back(i);
  }
  st.candidates += candidates.size();

  // 3. Refine each candidate on the two branches.
  struct Pt {
    double x, d;
  };
  constexpr int shrink_span = 4, shrink_start = 8, max_bisections = 1200;
  for (std::size_t i : candidates) {
    Pt L2{x[i], d[i]}, R1{x[i + 1], d[i + 1]};
    Pt L1{}, R2{};
    bool hasL1 = i >= 1, hasR2 = i + 2 < n;
    if (hasL1) L1 = {x[i - 1], d[i - 1]};
    if (hasR2) R2 = {x[i + 2], d[i + 2]};
    std::vector<double> gaps;
    bool confirmed = false;
    std::string why;
    int k = 0;
    for (;; ++k) {
      const double sR = hasR2 ? (R2.d - R1.d) / (R2.x - R1.x) : 0.0;
      const double sL = hasL1 ? (L2.d - L1.d) / (L2.x - L1.x) : sR;
      const double sR_ = hasR2 ? sR : sL;
      const auto pL = [&](double t) { return L2.d + sL * (t - L2.x); };
      const auto pR = [&](double t) { return R1.d + sR_ * (t - R1.x); };
      const double a = L2.x, b = R1.x, mid = a + 0.5 * (b - a);
      const double gap = std::abs(pR(mid) - pL(mid));
      gaps.push_back(gap);
      if (gap < floor) {
        why = "the step fell below the floor " + gfmt(floor, 3);
        break;
      }
      if (k >= shrink_start && gap < 0.5 * gaps[static_cast<std::size_t>(k - shrink_span)]) {
        why = "the step shrinks with the bracket";
        break;
      }
      if (b - a <= opt.xtol * std::max(std::abs(a), std::abs(b)) || !(mid > a && mid < b) ||
          k >= max_bisections) {
        confirmed = true;
        break;
      }
      const double dm = f(mid);
      ++st.evaluations;
      if (!std::isfinite(dm)) throw std::runtime_error("non-finite duration at " + g17(mid));
      if (std::abs(dm - pL(mid)) <= std::abs(dm - pR(mid))) {
        L1 = L2;
        hasL1 = true;
        L2 = {mid, dm};
      } else {
        R2 = R1;
        hasR2 = true;
        R1 = {mid, dm};
      }
    }
    if (!confirmed) {
      ++st.rejected;
      say("critical: [" + gfmt(x[i], 10) + ", " + gfmt(x[i + 1], 10) + "]: smooth, " + why +
          " (" + std::to_string(k) + " bisections)");
      continue;
    }
    Jump j;
    j.value_below = L2.x;
    j.value_above = R1.x;
    j.value = L2.x + 0.5 * (R1.x - L2.x);
    j.duration_below = L2.d;
    j.duration_above = R1.d;
    j.bisections = k;
    say("critical: [" + gfmt(x[i], 10) + ", " + gfmt(x[i + 1], 10) + "]: jump " +
        gfmt(L2.d, 10) + " -> " + gfmt(R1.d, 10) + " at " + gfmt(j.value, 15) + " (" +
        std::to_string(k) + " bisections)");
    // Two candidates converging on one jump (it sat on a scan value) count once.
    if (!out.empty() && out.back().value_above >= j.value_below) continue;
    out.push_back(j);
  }
  return out;
}

std::vector<Jump> find_jumps(const Scene& base, const std::string& key, double from, double to,
                             const std::function<double(const Scene&)>& duration,
                             const CriticalOptions& opt, ScanStats* stats) {
  ScanStats local;
  ScanStats& st = stats ? *stats : local;
  const std::vector<double> xs = scan_values(base, key, from, to, opt.samples, &st);
  std::vector<double> ds(xs.size());
  const std::size_t every = std::max<std::size_t>(1, xs.size() / 10);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    ds[i] = duration(with_value(base, key, xs[i]));
    ++st.evaluations;
    if (!std::isfinite(ds[i])) throw std::runtime_error("non-finite duration at " + g17(xs[i]));
    if (opt.progress && ((i + 1) % every == 0 || i + 1 == xs.size()))
      opt.progress("critical: scan " + std::to_string(i + 1) + "/" + std::to_string(xs.size()) +
                   " (" + key + " = " + gfmt(xs[i], 10) + ")");
  }
  return locate_jumps(
      xs, ds, [&](double x) { return duration(with_value(base, key, x)); }, opt, &st);
}

nlohmann::ordered_json jumps_to_json(const std::vector<Jump>& jumps, const std::string& key,
                                     const std::string& solver,
                                     const std::string& solver_choice) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Jump& j : jumps) {
    list.push_back({{"value", j.value},
                    {"duration_below", j.duration_below},
                    {"duration_above", j.duration_above},
                    {"jump", j.size()},
                    {"value_below", j.value_below},
                    {"value_above", j.value_above},
                    {"bracket", j.bracket()},
                    {"key", key},
                    {"solver", solver}});
    if (!solver_choice.empty()) list.back()["solver_choice"] = solver_choice;
  }
  return list;
}

std::string jumps_table(const std::vector<Jump>& jumps, const std::string& key) {
  char buf[512];
  std::string out;
  const int wk = static_cast<int>(std::max<std::size_t>(20, std::min<std::size_t>(key.size(), 60)));
  std::snprintf(buf, sizeof buf, "  %2s  %-*s %-9s %-17s %-17s %s\n", "#", wk, key.c_str(),
                "bracket", "duration below", "duration above", "jump");
  out += buf;
  for (std::size_t i = 0; i < jumps.size(); ++i) {
    const Jump& j = jumps[i];
    std::snprintf(buf, sizeof buf, "  %2zu  %-*.15g %-9.2g %-17.12g %-17.12g %+.10g\n", i + 1,
                  wk, j.value, j.bracket(), j.duration_below, j.duration_above, j.size());
    out += buf;
  }
  if (jumps.empty()) out += "  (no jumps)\n";
  return out;
}

}  // namespace stringimpact
