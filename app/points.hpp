// app/points.hpp — the points of a sweep, how they are shared out (threads, shards), and the
// journal that makes a sweep resumable.
//
// POINTS: `--vary KEY --from A --to B --points N` gives N scan values (critical's
// scan_values); `--grid KEY=[log:]A:B:N` (repeatable) the product of the axes, point i in
// row-major order (the first axis slowest): the order of sweep.csv whatever the parallelism.
// SHARDS: shard I of N (1 <= I <= N) owns the points i with i mod N = I − 1 (round-robin, so
// that a cost that grows along an axis is spread evenly). THREADS: parallel_for_pilot hands the
// points out one at a time to J threads, a pilot first and then the rest slowest first (below);
// results are stored by index, never by finishing order.
// JOURNAL (DIR/sweep-points.jsonl): one line per finished point (and per bisection point of
// the jump location), `JSON CRC\n` with CRC the
// CRC-32 of the JSON text in 8 hex digits, appended with one write(2) (O_APPEND) as each point
// finishes. A line that is torn (kill -9 mid-write: no newline, or a bad CRC) is dropped on
// reading, so a point is either fully recorded or recomputed. The numbers are written
// round-trip exact, so a resumed sweep writes the same bytes as an uninterrupted one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/solver.hpp"

namespace stringimpact {

// ---- grids ----------------------------------------------------------------------------------

struct GridAxis {
  std::string key;
  double from = 0, to = 0;
  int points = 1;
  bool log = false;  // values equally spaced in log(value)
  std::vector<double> values() const;  // exactly `from` and `to` at the ends
  std::string spec() const;            // "KEY=log:A:B:N", numbers round-trip exact
};

// "KEY=A:B:N" or "KEY=log:A:B:N": A, B finite, N >= 1 (N = 1: A = B), A < B for N >= 2, log:
// A > 0. KEY must be a variable key (critical.hpp). Throws SceneError("--grid", reason).
GridAxis parse_grid_axis(const std::string& text);

struct Grid {
  std::vector<GridAxis> axes;
  std::vector<std::vector<double>> values;  // per axis
  std::size_t size() const;
  std::vector<double> point(std::size_t i) const;  // one value per axis, row-major
  std::vector<std::string> keys() const;
};

// Throws SceneError("--grid", …) for no axis, a key given twice, or more than max_points.
inline constexpr std::size_t max_grid_points = 1'000'000;
Grid make_grid(std::vector<GridAxis> axes);

// ---- shards, threads ---------------------------------------------------------------------------

struct Shard {
  int index = 1, count = 1;  // shard `index` of `count`, 1-based
  bool owns(std::size_t i) const { return static_cast<int>(i % count) == index - 1; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// "I/N" with 1 <= I <= N. Throws SceneError("--shard", reason).
Shard parse_shard(const std::string& text);
// From a Slurm job array: I = SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN + 1,
// N = SLURM_ARRAY_TASK_COUNT; none unless SLURM_ARRAY_TASK_ID is set. Throws
// SceneError("SLURM_ARRAY_TASK_ID", …) when they are not a contiguous array (--array=1-4).
std::optional<Shard> shard_from_slurm();

// The CPUs this process may run on (sched_getaffinity), or SLURM_CPUS_PER_TASK when set.
int default_jobs();

// fn(0) … fn(n − 1) on `jobs` threads (the calling thread among them). After an exception
// no new index is started; the one of the lowest index is rethrown once all have stopped.
void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)>& fn);

// The order a sweep solves its points in. Their costs differ by orders of magnitude (a
// grazing impact's levels cost a thousand head-on ones) and the slow ones cluster in one
// corner of the grid; handed out in index order, a slow corner at the end leaves one thread
// working alone while the others wait. So the pilot goes first: every `pilot_stride`-th
// value of each axis with 2 * pilot_stride points or more, and its last value (every value of
// a shorter axis). Then the rest, slowest first by the time its nearest pilot point took: a
// pilot point still running when the pilot has been handed out counts as slower than any
// finished one (it is the likely slow corner), one whose time is unknown (another shard's) as
// the median. Ties keep index order. The pilot is 1/16 of a two-key grid.
inline constexpr std::size_t pilot_stride = 4;
// Is the point of flat index i (row-major over `shape`, the values per axis) in the pilot;
// and its nearest pilot point (itself if it is one).
bool is_pilot(const std::vector<std::size_t>& shape, std::size_t i);
std::size_t nearest_pilot(const std::vector<std::size_t>& shape, std::size_t i);

// fn(todo[k]) for every k on `jobs` threads, in the order above. `seconds[i]`: the time point
// i took where known (a resumed sweep's journal), NaN where not (size: the product of
// `shape`); fn returns the seconds its point took. After an exception at point f only the
// points below f not yet started are still solved, and the exception of the lowest point that
// failed is rethrown once all have stopped: the same point as in index order.
void parallel_for_pilot(const std::vector<std::size_t>& shape, const std::vector<std::size_t>& todo,
                        std::vector<double> seconds, int jobs,
                        const std::function<double(std::size_t)>& fn);

// ---- the journal ------------------------------------------------------------------------------
// A line is {"i": INDEX, …} for a point of the sweep, {"b": [VALUES], …} for a bisection point.

struct PointRecord {
  std::size_t index = 0;
  // A bisection point of the jump location (not a point of the sweep): its values, one per
  // key (--vary: one), and `index` unused. Journaled too, so that a resume repeats none.
  std::optional<std::vector<double>> at;
  ContactSummary contact;
  double error_estimate = 0;               // accuracy.error_estimate
  double tolerance_estimate = 0;           // what the tolerance is compared with
  std::optional<double> requested_tol;
  std::optional<bool> tolerance_met;
  double wall_seconds = 0;                 // the solve's wall time (timings.csv only)
};

PointRecord record_of(std::size_t index, const Outcome& o, double wall_seconds);
Outcome outcome_of(const PointRecord& r, const std::string& solver);  // contact + accuracy

std::uint32_t crc32(std::string_view s);
std::string journal_line(const PointRecord& r);  // with its newline
// One line without its newline; nullopt when torn or not ours.
std::optional<PointRecord> parse_journal_line(std::string_view line);

struct JournalContents {
  std::vector<PointRecord> records;  // in file order, first of each index kept
  std::vector<PointRecord> bisections;  // with `at`, first of each kept
  std::size_t dropped = 0;           // torn, invalid or repeated lines
  std::string text;                  // the valid lines, to rewrite the file with
};
// `keep(index)` says whether an index belongs to this sweep. A missing file: empty.
JournalContents read_journal(const std::filesystem::path& file,
                             const std::function<bool(std::size_t)>& keep);

// Appends lines to the journal, each with one write(2), from any thread.
class JournalWriter {
 public:
  explicit JournalWriter(const std::filesystem::path& file);  // O_APPEND|O_CREAT|O_NOFOLLOW
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  void append(const PointRecord& r);  // throws SceneError("--output") on a failed write

 private:
  std::filesystem::path file_;
  int fd_ = -1;
  std::mutex mutex_;
};

}  // namespace stringimpact
