// app/plots.cpp — gnuplot: find_gnuplot, OutputDir::plot (posix_spawn, no shell, a time
// limit, its stderr on one line) and the time-series plot of a run (see plots.hpp).
#include "app/plots.hpp"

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
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

extern char** environ;

namespace stringimpact {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int e) { return std::strerror(e); }

SceneError output_error(const std::string& why) { return SceneError("--output", why); }

std::string g(double x, int digits = 10) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

// scripts/gp/style.gp, as a string (app/CMakeLists.txt writes plot_style.inc).
const char* const style_text =
#include "plot_style.inc"
    ;

// The gnuplot script of the time series, after plot_head: fixed text. Its data is
// 'timeseries.csv' in the working directory (DIR), its output ARG1, its page title ARG2 (a
// string: never read as commands; noenhanced: shown as given) and the scales μ, V₀ and the
// string's impedance Z = 2ρa (ARG3, ARG4, ARG5: numbers; m = Z μ for a point with mass, and for
// a massless moving force μ is its time unit, Scene::time_unit, and V₀ = P/(2ρa) where larger). column(k), not $k: no call-argument expansion. The keys sit above
// each panel, never on the curves.
const char* const timeseries_body = R"GP(
set output ARG1
set datafile separator ','
set grid
mu = ARG3 + 0
V0 = ARG4 + 0
Z = ARG5 + 0
E0 = 0.5 * Z * mu * V0 * V0
set xlabel 't / μ'
set key above horizontal
set multiplot layout 2,2 title ARG2."\n" noenhanced font ',13'
set title 'deflection of the point'
set ylabel 'u_0 / (V_0 μ)'
plot 'timeseries.csv' skip 1 using (column(1)/mu):(column(2)/(V0*mu)) with lines lt 1 title 'u_0'
set title 'velocities of the point'
set ylabel 'velocity / V_0'
plot 'timeseries.csv' skip 1 using (column(1)/mu):(column(3)/V0) with lines lt 1 title "normal, u_0'", \
     'timeseries.csv' skip 1 using (column(1)/mu):(column(5)/V0) with lines lt 2 title "tangential, l'"
set title 'contact force'
set ylabel 'F / (2ρa V_0)'
plot 'timeseries.csv' skip 1 using (column(1)/mu):(column(6)/(Z*V0)) with lines lt 1 title "F"
set title 'energy'
set ylabel 'E / E_0,  E_0 = ρ a μ V_0^2'
plot 'timeseries.csv' skip 1 using (column(1)/mu):(column(7)/E0) with lines lt 1 title 'string', \
     'timeseries.csv' skip 1 using (column(1)/mu):(column(8)/E0) with lines lt 2 title 'point', \
     'timeseries.csv' skip 1 using (column(1)/mu):((column(7)+column(8))/E0) with lines lt 7 dt 2 title 'total'
unset multiplot
set output
)GP";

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

// The format a picture's final name says (its extension; anything else: PNG).
PlotFormat format_of(const std::string& name) {
  const std::size_t dot = name.rfind('.');
  const std::optional<PlotFormat> f =
      dot == std::string::npos ? std::nullopt : parse_plot_format(name.substr(dot + 1));
  return f ? *f : PlotFormat::png;
}

const char* format_word(PlotFormat f) {
  return f == PlotFormat::pdf ? "PDF" : f == PlotFormat::svg ? "SVG" : "PNG";
}

// Is DIR/name a regular file (not a link) that starts like a picture in format `fmt`?
bool is_picture(int dirfd, const std::string& name, PlotFormat fmt) {
  const int f = ::openat(dirfd, name.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (f < 0) return false;
  struct stat st {};
  char sig[8] = {};
  bool ok = ::fstat(f, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 8 &&
            ::read(f, sig, 8) == 8;
  if (ok) {
    const std::string_view head(sig, 8);
    switch (fmt) {
      case PlotFormat::png: ok = head == std::string_view("\x89PNG\r\n\x1a\n", 8); break;
      case PlotFormat::pdf: ok = head.substr(0, 5) == "%PDF-"; break;
      case PlotFormat::svg: ok = head.substr(0, 5) == "<?xml" || head.substr(0, 4) == "<svg"; break;
    }
  }
  ok = ok && ::fsync(f) == 0;
  ::close(f);
  return ok;
}

constexpr int gnuplot_timeout_seconds = 120;

}  // namespace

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
  write_temporary(script_tmp, script);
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
  if (!is_picture(fd_, out_tmp, format_of(png)))
    return fail(std::string("exit status 0 but no ") + format_word(format_of(png)) +
                (err.empty() ? "" : ": " + one_line(err)));
  if (::renameat(fd_, out_tmp.c_str(), fd_, png.c_str()) != 0) {
    const int e = errno;
    drop_temporary(out_tmp);
    throw output_error("cannot write '" + (path_ / png).string() + "': " + errno_text(e));
  }
  temporaries_.erase(out_tmp);
  return PlotStatus::written;
}

std::string plot_head(PlotFormat format, int width, int height) {
  return std::string("plot_format = '") + plot_extension(format) + "'\nplot_w = " +
         std::to_string(width) + "\nplot_h = " + std::to_string(height) + "\n" + style_text;
}

std::string key_unit(const std::string& key) {
  static const std::pair<const char*, const char*> units[] = {
      {"string.density", "M L⁻¹"},
      {"string.tension", "M L T⁻²"},
      {"string.support_stiffness", "M L⁻¹ T⁻²"},
      {"string.left_end", "L"},
      {"string.right_end", "L"},
      {"impactor.mass", "M"},
      {"impactor.speed", "L T⁻¹"},
      {"impactor.normal_speed", "L T⁻¹"},
      {"impactor.tangential_speed", "L T⁻¹"},
      {"impactor.position", "L"},
      {"impactor.angle_deg", "°"},
      {"run.t_max", "T"}};
  for (const auto& [k, u] : units)
    if (key == k) return u;
  return "";
}

std::string key_axis_label(const std::string& key) {
  const std::string u = key_unit(key);
  return u.empty() ? key : key + " [" + u + "]";
}

PlotStatus plot_timeseries(OutputDir& out, const Scene& sc, const Outcome& o,
                           std::string& message, PlotFormat format) {
  const double mu = sc.time_unit(), V0 = sc.speed_scale();
  const double Z = 2 * sc.string.density * sc.string.wave_speed();
  const std::string unit = sc.impactor.massless()
                               ? ", time unit " + std::string(sc.string.support_stiffness > 0
                                                                  ? "1/h"
                                                                  : "1") + " = " + g(mu, 6)
                               : ", μ = m/(2ρa) = " + g(mu, 6);
  const std::string title = "stringimpact " + o.solver + ": β = " + g(sc.beta(), 6) +
                            ", φ₀ = " + g(sc.impactor.angle_deg(), 6) + "°, V₀ = " +
                            g(V0, 6) + unit + " (the scene's units)";
  return out.plot(plot_file("timeseries", format),
                  plot_head(format, 1400, 1000) + timeseries_body,
                  {title, g(mu, 17), g(V0, 17), g(Z, 17)}, message);
}

}  // namespace stringimpact
