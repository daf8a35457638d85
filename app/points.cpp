// app/points.cpp — grids, shards, threads and the journal of a sweep (see points.hpp).
#include "app/points.hpp"

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/critical.hpp"
#include "core/report.hpp"

namespace stringimpact {

namespace fs = std::filesystem;

namespace {

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// The shortest text that reads back as x (0.1, not 0.10000000000000001; 100, 1e-06).
std::string shortest(double x) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return r.ec == std::errc() ? std::string(buf, r.ptr) : g17(x);
}

// A number of the whole text, or nullopt.
std::optional<double> to_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE) return std::nullopt;
  return v;
}

std::optional<long long> to_integer(const std::string& s) {
  if (s.empty() || s.size() > 18 || !std::all_of(s.begin(), s.end(), [](char c) {
        return c >= '0' && c <= '9';
      }))
    return std::nullopt;
  return std::stoll(s);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string part;
  std::istringstream is(s);
  while (std::getline(is, part, sep)) out.push_back(part);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

}  // namespace

// ---- grids ----------------------------------------------------------------------------------

std::vector<double> GridAxis::values() const {
  std::vector<double> v(static_cast<std::size_t>(points));
  if (points == 1) return {from};
  const double n1 = points - 1;
  for (int i = 0; i < points; ++i) {
    // Each value from its index (never by adding a step: no drift), the ends exact.
    v[static_cast<std::size_t>(i)] =
        log ? std::exp(std::log(from) + i * (std::log(to) - std::log(from)) / n1)
            : from + i * (to - from) / n1;
  }
  v.front() = from;
  v.back() = to;
  return v;
}

std::string GridAxis::spec() const {
  return key + "=" + (log ? "log:" : "") + shortest(from) + ":" + shortest(to) + ":" +
         std::to_string(points);
}

GridAxis parse_grid_axis(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return SceneError("--grid", "'" + text + "': " + why +
                                    " (the form is KEY=A:B:N or KEY=log:A:B:N)");
  };
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw bad("no KEY=");
  GridAxis a;
  a.key = text.substr(0, eq);
  const auto& keys = variable_keys();
  if (std::find(keys.begin(), keys.end(), a.key) == keys.end()) {
    std::string list;
    for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
    throw bad("'" + a.key + "' is not a numeric scene key that can be varied; one of: " + list);
  }
  std::string rest = text.substr(eq + 1);
  if (rest.rfind("log:", 0) == 0) {
    a.log = true;
    rest.erase(0, 4);
  }
  const std::vector<std::string> parts = split(rest, ':');
  if (parts.size() != 3) throw bad("expected three fields A:B:N after '='");
  const auto from = to_double(parts[0]), to = to_double(parts[1]);
  const auto n = to_integer(parts[2]);
  if (!from || !std::isfinite(*from)) throw bad("A = '" + parts[0] + "' is not a finite number");
  if (!to || !std::isfinite(*to)) throw bad("B = '" + parts[1] + "' is not a finite number");
  if (!n || *n < 1 || *n > static_cast<long long>(max_grid_points))
    throw bad("N = '" + parts[2] + "' is not a whole number of points >= 1");
  a.from = *from;
  a.to = *to;
  a.points = static_cast<int>(*n);
  if (a.points == 1 && a.from != a.to) throw bad("one point (N = 1) needs A = B");
  if (a.points >= 2 && !(a.from < a.to)) throw bad("A must be < B");
  if (a.log && !(a.from > 0)) throw bad("log: spacing needs A > 0 and B > 0");
  return a;
}

std::size_t Grid::size() const {
  std::size_t n = 1;
  for (const auto& v : values) n *= v.size();
  return n;
}

std::vector<double> Grid::point(std::size_t i) const {
  std::vector<double> p(values.size());
  for (std::size_t k = values.size(); k-- > 0;) {
    p[k] = values[k][i % values[k].size()];
    i /= values[k].size();
  }
  return p;
}

std::vector<std::string> Grid::keys() const {
  std::vector<std::string> k;
  for (const auto& a : axes) k.push_back(a.key);
  return k;
}

Grid make_grid(std::vector<GridAxis> axes) {
  if (axes.empty()) throw SceneError("--grid", "no axis given");
  std::set<std::string> seen;
  double total = 1;
  for (const auto& a : axes) {
    if (!seen.insert(a.key).second)
      throw SceneError("--grid", "'" + a.key + "' is given twice; give each key once");
    total *= a.points;
  }
  if (total > static_cast<double>(max_grid_points))
    throw SceneError("--grid", "the grid has " + g17(total) + " points; at most " +
                                   std::to_string(max_grid_points));
  Grid g;
  g.axes = std::move(axes);
  for (const auto& a : g.axes) g.values.push_back(a.values());
  return g;
}

// ---- shards, threads ---------------------------------------------------------------------------

Shard parse_shard(const std::string& text) {
  const std::vector<std::string> parts = split(text, '/');
  const auto i = parts.size() == 2 ? to_integer(parts[0]) : std::nullopt;
  const auto n = parts.size() == 2 ? to_integer(parts[1]) : std::nullopt;
  if (!i || !n)
    throw SceneError("--shard", "'" + text + "' is not of the form I/N (e.g. 1/4)");
  if (*n < 1 || *n > 1'000'000)
    throw SceneError("--shard", "'" + text + "': N must be in [1, 1000000]");
  if (*i < 1 || *i > *n)
    throw SceneError("--shard", "'" + text + "': I must be in [1, N] (shards count from 1)");
  return {static_cast<int>(*i), static_cast<int>(*n)};
}

std::optional<Shard> shard_from_slurm() {
  const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
  if (!id) return std::nullopt;
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
  const long long i = to_integer(id).value_or(-1);
  const long long n = to_integer(count ? count : "").value_or(-1);
  const long long lo = to_integer(min ? min : "").value_or(-1);
  const std::string said = std::string("SLURM_ARRAY_TASK_ID=") + id +
                           ", SLURM_ARRAY_TASK_COUNT=" + (count ? count : "(unset)") +
                           ", SLURM_ARRAY_TASK_MIN=" + (min ? min : "(unset)");
  if (i < 0 || n < 1 || lo < 0 || i < lo || i - lo >= n || n > 1'000'000)
    throw SceneError("SLURM_ARRAY_TASK_ID",
                     said + ": not a contiguous job array (--array=1-N or 0-(N-1)); "
                            "use --shard I/N");
  return Shard{static_cast<int>(i - lo + 1), static_cast<int>(n)};
}

int default_jobs() {
  if (const char* c = std::getenv("SLURM_CPUS_PER_TASK"))
    if (const auto n = to_integer(c); n && *n >= 1 && *n <= 4096) return static_cast<int>(*n);
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return std::max(1u, std::thread::hardware_concurrency());
}

namespace {
// `work` on min(n, jobs) threads, the calling thread among them; returns when all have.
void on_threads(std::size_t n, int jobs, const std::function<void()>& work) {
  const std::size_t t = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, jobs)));
  std::vector<std::thread> threads;
  for (std::size_t k = 1; k < t; ++k) threads.emplace_back(work);
  work();
  for (auto& th : threads) th.join();
}
}  // namespace

void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)>& fn) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex m;
  std::exception_ptr first;
  std::size_t first_index = 0;
  const auto work = [&] {
    for (std::size_t i; !stop && (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(m);
        if (!first || i < first_index) {
          first = std::current_exception();
          first_index = i;
        }
        stop = true;
      }
    }
  };
  on_threads(n, jobs, work);
  if (first) std::rethrow_exception(first);
}

// ---- the order of the points ------------------------------------------------------------------

namespace {

// The axis indices of flat index i (row-major over shape) into idx, whose size is shape's.
void axis_indices(const std::vector<std::size_t>& shape, std::size_t i,
                  std::vector<std::size_t>& idx) {
  for (std::size_t k = shape.size(); k-- > 0;) {
    idx[k] = i % shape[k];
    i /= shape[k];
  }
}

std::size_t stride_of(std::size_t points) { return points >= 2 * pilot_stride ? pilot_stride : 1; }

bool pilot_at(const std::vector<std::size_t>& shape, const std::vector<std::size_t>& idx) {
  for (std::size_t k = 0; k < shape.size(); ++k)
    if (idx[k] % stride_of(shape[k]) != 0 && idx[k] != shape[k] - 1) return false;
  return true;
}

std::size_t nearest_at(const std::vector<std::size_t>& shape, const std::vector<std::size_t>& idx) {
  std::size_t flat = 0;
  for (std::size_t k = 0; k < shape.size(); ++k) {
    const std::size_t s = stride_of(shape[k]), last = shape[k] - 1;
    std::size_t r = (idx[k] + s / 2) / s * s;  // the nearest multiple of the stride
    if (r > last || last - idx[k] < (r > idx[k] ? r - idx[k] : idx[k] - r)) r = last;
    flat = flat * shape[k] + r;
  }
  return flat;
}

}  // namespace

bool is_pilot(const std::vector<std::size_t>& shape, std::size_t i) {
  std::vector<std::size_t> idx(shape.size());
  axis_indices(shape, i, idx);
  return pilot_at(shape, idx);
}

std::size_t nearest_pilot(const std::vector<std::size_t>& shape, std::size_t i) {
  std::vector<std::size_t> idx(shape.size());
  axis_indices(shape, i, idx);
  return nearest_at(shape, idx);
}

void parallel_for_pilot(const std::vector<std::size_t>& shape, const std::vector<std::size_t>& todo,
                        std::vector<double> seconds, int jobs,
                        const std::function<double(std::size_t)>& fn) {
  // Which points are the pilot's, for the whole grid at once (one index buffer, not one a
  // point).
  std::vector<char> pilot(seconds.size());
  std::vector<std::size_t> idx(shape.size());
  for (std::size_t i = 0; i < seconds.size(); ++i) {
    axis_indices(shape, i, idx);
    pilot[i] = pilot_at(shape, idx);
  }
  std::vector<std::size_t> order, rest;
  for (std::size_t i : todo) (pilot[i] ? order : rest).push_back(i);
  const std::size_t pilots = order.size();
  std::vector<std::atomic<double>> took(seconds.size());  // NaN until known
  std::vector<char> ours(seconds.size(), 0);               // in todo: unknown means running
  for (std::size_t i = 0; i < seconds.size(); ++i) took[i] = seconds[i];
  for (std::size_t i : todo) ours[i] = 1;
  order.insert(order.end(), rest.begin(), rest.end());
  std::once_flag sorted;
  // The rest, slowest first by its nearest pilot point (see points.hpp), sorted once by the
  // first thread to run out of pilot points; the others wait for it (a sort of at most a
  // million keys).
  const auto sort_rest = [&] {
    std::vector<double> known;
    for (std::size_t i = 0; i < took.size(); ++i)
      if (pilot[i] && !std::isnan(took[i].load())) known.push_back(took[i]);
    double median = 0;
    if (!known.empty()) {
      std::nth_element(known.begin(), known.begin() + known.size() / 2, known.end());
      median = known[known.size() / 2];
    }
    std::vector<std::pair<double, std::size_t>> keyed;
    keyed.reserve(rest.size());
    for (std::size_t i : rest) {
      axis_indices(shape, i, idx);  // (idx: only this thread uses it now)
      const std::size_t p = nearest_at(shape, idx);
      const double t = took[p];
      keyed.emplace_back(!std::isnan(t)   ? t
                         : ours[p]        ? std::numeric_limits<double>::infinity()
                                          : median,
                         i);
    }
    std::stable_sort(keyed.begin(), keyed.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t k = 0; k < keyed.size(); ++k) order[pilots + k] = keyed[k].second;
  };
  // After a failure at point f, only the points below f not yet started are still solved, so
  // that the failure reported is the lowest point that fails, whatever the order.
  std::atomic<std::size_t> next{0}, lowest{std::numeric_limits<std::size_t>::max()};
  std::mutex m;
  std::exception_ptr first;
  const auto work = [&] {
    for (std::size_t k; (k = next++) < order.size();) {
      if (k >= pilots) std::call_once(sorted, sort_rest);
      const std::size_t i = order[k];
      if (i >= lowest) continue;
      try {
        took[i] = fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(m);
        if (i < lowest) first = std::current_exception(), lowest = i;
      }
    }
  };
  on_threads(order.size(), jobs, work);
  if (first) std::rethrow_exception(first);
}

// ---- the journal ------------------------------------------------------------------------------

PointRecord record_of(std::size_t index, const Outcome& o, double wall_seconds) {
  PointRecord r;
  r.index = index;
  r.contact = o.contact;
  if (r.contact.end_reason.empty()) r.contact.end_reason = o.contact.ended ? "force_zero" : "t_max";
  r.error_estimate = o.accuracy.error_estimate;
  r.tolerance_estimate = tolerance_estimate(o);
  r.requested_tol = o.accuracy.requested_tol;
  r.tolerance_met = o.accuracy.tolerance_met;
  r.wall_seconds = wall_seconds;
  return r;
}

Outcome outcome_of(const PointRecord& r, const std::string& solver) {
  Outcome o;
  o.solver = solver;
  o.contact = r.contact;
  o.accuracy.error_estimate = r.error_estimate;
  o.accuracy.requested_tol = r.requested_tol;
  o.accuracy.tolerance_met = r.tolerance_met;
  o.cost.wall_seconds = r.wall_seconds;
  return o;
}

std::uint32_t crc32(std::string_view s) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char ch : s) c = table[(c ^ ch) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string journal_line(const PointRecord& r) {
  using nlohmann::json;
  const ContactSummary& c = r.contact;
  json j = {{"ended", c.ended},
                  {"end_reason", c.end_reason},
                  {"duration", c.duration},
                  {"normal_velocity", c.normal_velocity},
                  {"tangential_velocity", c.tangential_velocity},
                  {"slide", c.slide},
                  {"restitution", c.restitution},
                  {"reflection_angle_deg", c.reflection_angle_deg},
                  {"deflection", c.deflection},
                  {"error_estimate", r.error_estimate},
                  {"tolerance_estimate", r.tolerance_estimate},
                  {"requested_tol", r.requested_tol ? json(*r.requested_tol) : json(nullptr)},
                  {"tolerance_met", r.tolerance_met ? json(*r.tolerance_met) : json(nullptr)},
                  {"wall_seconds", r.wall_seconds}};
  if (r.at)
    j["b"] = *r.at;
  else
    j["i"] = r.index;
  const std::string text = j.dump();  // doubles round-trip exact (keys sorted)
  char crc[16];
  std::snprintf(crc, sizeof crc, " %08x\n", crc32(text));
  return text + crc;
}

std::optional<PointRecord> parse_journal_line(std::string_view line) {
  if (line.size() < 10 || line[line.size() - 9] != ' ') return std::nullopt;
  const std::string_view text = line.substr(0, line.size() - 9);
  char want[16];
  std::snprintf(want, sizeof want, "%08x", crc32(text));
  if (line.substr(line.size() - 8) != want) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(text);
    PointRecord r;
    if (j.contains("b"))
      r.at = j["b"].get<std::vector<double>>();
    else
      r.index = j.at("i").get<std::size_t>();
    ContactSummary& c = r.contact;
    c.ended = j.at("ended").get<bool>();
    c.end_reason = j.at("end_reason").get<std::string>();
    c.duration = j.at("duration").get<double>();
    c.normal_velocity = j.at("normal_velocity").get<double>();
    c.tangential_velocity = j.at("tangential_velocity").get<double>();
    c.slide = j.at("slide").get<double>();
    c.restitution = j.at("restitution").get<double>();
    c.reflection_angle_deg = j.at("reflection_angle_deg").get<double>();
    c.deflection = j.at("deflection").get<double>();
    r.error_estimate = j.at("error_estimate").get<double>();
    r.tolerance_estimate = j.at("tolerance_estimate").get<double>();
    if (!j.at("requested_tol").is_null()) r.requested_tol = j["requested_tol"].get<double>();
    if (!j.at("tolerance_met").is_null()) r.tolerance_met = j["tolerance_met"].get<bool>();
    r.wall_seconds = j.at("wall_seconds").get<double>();
    return r;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

JournalContents read_journal(const fs::path& file, const std::function<bool(std::size_t)>& keep) {
  JournalContents out;
  std::ifstream in(file, std::ios::binary);
  if (!in) return out;
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  std::set<std::size_t> seen;
  std::set<std::vector<double>> seen_at;
  std::size_t at = 0;
  while (at < all.size()) {
    const std::size_t nl = all.find('\n', at);
    if (nl == std::string::npos) {  // the torn last line of a kill
      ++out.dropped;
      break;
    }
    const std::string_view line(all.data() + at, nl - at);
    const auto r = parse_journal_line(line);
    const bool fresh = r && (r->at ? seen_at.insert(*r->at).second
                                   : keep(r->index) && seen.insert(r->index).second);
    if (fresh) {
      (r->at ? out.bisections : out.records).push_back(*r);
      out.text.append(line);
      out.text += '\n';
    } else {
      ++out.dropped;
    }
    at = nl + 1;
  }
  return out;
}

JournalWriter::JournalWriter(const fs::path& file) : file_(file) {
  fd_ = ::open(file.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw SceneError("--output", "cannot open '" + file.string() + "': " + std::strerror(errno));
}

JournalWriter::~JournalWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void JournalWriter::append(const PointRecord& r) {
  const std::string line = journal_line(r);
  std::lock_guard<std::mutex> lock(mutex_);
  // One write: a kill leaves the line whole, absent, or torn (dropped on reading).
  const ssize_t k = ::write(fd_, line.data(), line.size());
  if (k != static_cast<ssize_t>(line.size()))
    throw SceneError("--output", "cannot append to '" + file_.string() + "': " +
                                     (k < 0 ? std::strerror(errno) : "short write"));
}

}  // namespace stringimpact
