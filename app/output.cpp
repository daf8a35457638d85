// app/output.cpp — the output directory: our names, check_output_dir, OutputDir's atomic
// files and --force, and the set of files a run writes (see output.hpp).
#include "app/output.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <string_view>
#include <system_error>
#include <utility>

#include "app/plots.hpp"

namespace stringimpact {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int e) { return std::strerror(e); }

SceneError output_error(const std::string& why) { return SceneError("--output", why); }

void emit(std::vector<std::string>* messages, const std::string& line) {
  if (messages)
    messages->push_back(line);
  else
    std::cerr << line << "\n" << std::flush;
}

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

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

std::optional<PlotFormat> parse_plot_format(std::string_view name) {
  if (name == "png") return PlotFormat::png;
  if (name == "pdf") return PlotFormat::pdf;
  if (name == "svg") return PlotFormat::svg;
  return std::nullopt;
}

const char* plot_extension(PlotFormat f) {
  switch (f) {
    case PlotFormat::pdf: return "pdf";
    case PlotFormat::svg: return "svg";
    case PlotFormat::png: break;
  }
  return "png";
}

std::string plot_file(const std::string& name, PlotFormat f) {
  return name + "." + plot_extension(f);
}

std::string plot_format_error(const std::string& given) {
  return "option '--plot-format': unknown format '" + given + "'; the formats are " +
         plot_format_names;
}

bool is_output_name(const std::string& name) {
  static const char* const fixed[] = {"summary.json",        "timeseries.csv",
                                      "sweep.csv",           "jumps.json",
                                      "timings.csv",         "sweep-manifest.json",
                                      "sweep-points.jsonl",
                                      // stringimpact validate --output (app/validate.hpp)
                                      "validate.csv",        "validate-orders.csv",
                                      "validate.json"};
  for (const char* f : fixed)
    if (name == f) return true;
  // The pictures, in every format.
  for (const char* p : {"timeseries", "sweep", "validate-errors", "validate-orders"})
    for (PlotFormat f : {PlotFormat::png, PlotFormat::pdf, PlotFormat::svg})
      if (name == plot_file(p, f)) return true;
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

void OutputDir::write_temporary(const std::string& tmp, const std::string& text) {
  const int f = create_temporary(tmp);
  const bool ok = write_all(f, text);
  ::close(f);
  if (!ok) {
    drop_temporary(tmp);
    throw output_error("cannot write '" + (path_ / tmp).string() + "'");
  }
}

std::vector<fs::path> write_outputs(const fs::path& dir, bool force, const Scene& sc,
                                    const Outcome& o, std::vector<std::string>* messages,
                                    PlotFormat format) {
  check_output_dir(dir, force);
  // Everything that can fail on the outcome's side fails here, before anything is written.
  const std::string summary = outcome_to_json(sc, o).dump(2) + "\n";
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back("timeseries.csv", timeseries_csv(o.trace));
  for (std::size_t k = 0; k < o.snapshots.size(); ++k)
    files.emplace_back("snapshot_" + std::to_string(k) + ".csv", snapshot_csv(o.snapshots[k]));

  OutputDir out(dir);
  out.remove_previous();  // summary.json first: from here on the set is incomplete
  std::vector<fs::path> written;
  for (const auto& [name, text] : files) {
    out.write(name, text);
    written.push_back(dir / name);
  }
  if (o.trace.t.size() >= 2) {
    std::string msg;
    if (plot_timeseries(out, sc, o, msg, format) == PlotStatus::written)
      written.push_back(dir / plot_file("timeseries", format));
    else
      emit(messages, "stringimpact: " + msg);
  }
  out.write("summary.json", summary);  // last: its presence means the set is complete
  written.push_back(dir / "summary.json");
  out.sync();
  return written;
}

}  // namespace stringimpact
