// app/output.hpp — the output directory of run, sweep and validate (--output DIR, --force):
// the names that are ours, the checks made before anything runs, atomic files, and the set a
// run writes (write_outputs). The gnuplot run (OutputDir::plot) is in app/plots.hpp/.cpp.
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/report.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact {

// The format of the pictures (--plot-format png|pdf|svg; png the default): the terminal
// (pngcairo, pdfcairo, svg) and the file names' extension.
enum class PlotFormat { png, pdf, svg };
inline constexpr const char* plot_format_names = "png, pdf, svg";  // for messages
// "png", "pdf", "svg" (exactly); nullopt for anything else.
std::optional<PlotFormat> parse_plot_format(std::string_view name);
const char* plot_extension(PlotFormat f);  // "png", "pdf", "svg"
// "NAME.EXT": the file name of the picture NAME ("timeseries", "sweep", ...) in format `f`.
std::string plot_file(const std::string& name, PlotFormat f);
// The usage error of an unknown --plot-format (exit 2): "option '--plot-format': unknown
// format 'GIVEN'; the formats are png, pdf, svg".
std::string plot_format_error(const std::string& given);

// The names our writers produce (the final names; temporaries are ".NAME.tmp-PID"):
// summary.json, timeseries.csv, timeseries.{png,pdf,svg}, snapshot_<k>.csv, sweep.csv,
// sweep.{png,pdf,svg}, jumps.json, a sweep's timings.csv, sweep-manifest.json,
// sweep-points.jsonl (its journal); validate's validate.csv, validate-orders.csv,
// validate-errors.{png,pdf,svg}, validate-orders.{png,pdf,svg}, validate.json. Files with
// other names in DIR are never touched.
bool is_output_name(const std::string& name);
// One of ours or a temporary one of ours left behind (".NAME.tmp-DIGITS", ".plot.gp.tmp-…").
bool is_output_or_temporary_name(const std::string& name);

// Checks that `dir` can be used for --output: a printable path; it must not exist, or be an
// empty directory, or `force` must be set (and then none of our names in it may be a
// directory); and it must be creatable. Throws SceneError with key "--output". Call before
// the solver runs, so that nothing is written on error.
void check_output_dir(const std::filesystem::path& dir, bool force);

enum class PlotStatus { written, no_gnuplot, failed };

// Every file is written to a temporary name in DIR (".NAME.tmp-PID", created with
// O_CREAT|O_EXCL|O_NOFOLLOW), fsync'd and renamed into place, so that no file under its final
// name is ever cut short; the file that marks a set complete (summary.json for run, jumps.json
// for sweep, validate.json for validate) is renamed last. --force first removes our files of
// a previous run (unlink: a link is removed, never followed), the marker first. gnuplot runs
// without a shell, in DIR, on a script of fixed text; every string it shows that came from the
// user (labels, titles) is a script argument (ARG2…), never script text.
//
// An output directory, opened once (every file is made relative to that descriptor).
class OutputDir {
 public:
  // Creates `dir` (and its parents) if needed and opens it. Throws SceneError("--output").
  explicit OutputDir(const std::filesystem::path& dir);
  ~OutputDir();  // removes this process's temporaries (a write that failed)
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // Removes our files of a previous run (summary.json, then jumps.json and validate.json, then the others
  // and leftover temporaries), with unlink: a symbolic link is removed, never followed.
  // Returns the names removed.
  std::vector<std::string> remove_previous();

  // Writes `name` atomically: ".NAME.tmp-PID" (O_CREAT|O_EXCL|O_NOFOLLOW, 0644), written,
  // fsync'd, renamed onto `name` (replacing a link, never writing through it). Throws
  // SceneError("--output", …) naming the file on any failure, the temporary removed.
  void write(const std::string& name, const std::string& text);

  // Runs gnuplot (found on PATH; no shell) in this directory: `gnuplot -c SCRIPT OUT ARGS…`
  // with SCRIPT a temporary file holding `script` (fixed text: it must reference its data by
  // fixed relative names, its output as ARG1, and show ARG2… as strings), OUT a temporary
  // name renamed onto `png` when gnuplot succeeded and wrote a picture of the format that
  // name's extension says (.png: a PNG; .pdf: a PDF; .svg: an SVG). `message` gets one line
  // (without the "stringimpact: " prefix) when gnuplot is missing or failed.
  // Defined in app/plots.cpp.
  PlotStatus plot(const std::string& png, const std::string& script,
                  const std::vector<std::string>& args, std::string& message);

  void sync();  // fsync the directory (the renames)
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::set<std::string> temporaries_;  // ours, not yet renamed or removed
  std::string temporary_name(const std::string& name) const;
  int create_temporary(const std::string& tmp);  // fd; records it in temporaries_
  void drop_temporary(const std::string& tmp);
  // Creates the temporary `tmp` holding `text` (not renamed: plot's script). Throws
  // SceneError("--output") on a failure, the temporary removed.
  void write_temporary(const std::string& tmp, const std::string& text);
};

// Writes timeseries.csv, snapshot_<k>.csv, timeseries.EXT (gnuplot on PATH; EXT the
// format's extension) and, last,
// summary.json into `dir`, creating it; with `force`, our files of a previous run are removed
// first. Runs check_output_dir first, and builds every file's content before creating
// anything. Returns the files written. Warnings and notes (gnuplot missing or failed) are
// appended to `messages` as whole lines ("stringimpact: warning: …"), or printed on stderr if
// it is null.
std::vector<std::filesystem::path> write_outputs(const std::filesystem::path& dir, bool force,
                                                 const Scene& scene, const Outcome& outcome,
                                                 std::vector<std::string>* messages = nullptr,
                                                 PlotFormat format = PlotFormat::png);

}  // namespace stringimpact
