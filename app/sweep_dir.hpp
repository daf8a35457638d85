// app/sweep_dir.hpp — a sweep's set-up and its output directory, shared by sweep and merge:
// the checked points and solver (SweepSetup), the manifest that names the sweep, the journal
// of finished points, resuming, and the files written at the end (sweep.csv, timings.csv,
// sweep.png, jumps.json).
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/output.hpp"
#include "app/points.hpp"
#include "app/sweep.hpp"
#include "app/vary.hpp"

namespace stringimpact::cli {

inline constexpr const char* manifest_name = "sweep-manifest.json";
inline constexpr const char* journal_name = "sweep-points.jsonl";

// Does `dir` hold a sweep's manifest (a sweep there, to resume or to refuse)?
bool holds_sweep_manifest(const std::string& dir);

double seconds_since(std::chrono::steady_clock::time_point t0);

// What a sweep computes, checked: its points, the solver, and the manifest that names it.
struct SweepSetup {
  si::Scene base;
  const si::SolverEntry* entry = nullptr;
  si::SolverOptions sopt;
  si::SweepOptions wopt;  // points, x scale and label, critical's options, the solver choice
  bool grid_mode = false;
  std::string key;          // --vary
  std::vector<double> xs;   // --vary: the scan values
  si::ScanStats stats;      // --vary: from scan_values
  si::Grid grid;            // --grid
  std::size_t points = 0;
  std::optional<si::Shard> shard;
  int jobs = 1;
  nlohmann::json manifest;  // {"format", "args", "shard", "points", "inputs"}

  si::Scene scene(std::size_t i) const {
    return grid_mode ? grid_scene(grid.point(i)) : si::with_value(base, key, xs[i]);
  }
  si::Scene grid_scene(const std::vector<double>& v) const {
    si::Scene sc = base;
    for (std::size_t k = 0; k < v.size(); ++k) sc = si::with_value(sc, grid.axes[k].key, v[k]);
    return sc;
  }
  std::string where(std::size_t i) const {
    return grid_mode ? grid_where(grid.point(i)) : at_value(key, xs[i]);
  }
  std::string grid_where(const std::vector<double>& v) const {
    std::string out;
    for (std::size_t k = 0; k < v.size(); ++k)
      out += (k ? ", " : "") + at_value(grid.axes[k].key, v[k]);
    return out;
  }
  std::string heading() const {  // the grid's first CSV line, after "# stringimpact sweep: "
    return si::grid_heading(grid, entry->name, wopt.solver_choice, wopt.solver_choice_note);
  }
};

std::string read_text(const std::string& path);  // the whole file ("" if unreadable)

// "" when `there` describes the same sweep as `here`, else what differs.
std::string manifest_difference(const nlohmann::json& here, const nlohmann::json& there);

// The sweep's checks: flags, then --vary's or --grid's, then shard and manifest (exit 2 on
// any, nothing solved or written). Returns 0 and fills `s`, or the exit code.
int prepare_sweep(const VaryArgs& a, SweepSetup& s);

// The output directory of a sweep, opened: fresh (our previous files removed, the manifest
// written) or resumed (same manifest: the journal's valid lines kept, the marker removed).
struct SweepDir {
  std::unique_ptr<si::OutputDir> out;
  std::vector<std::optional<si::PointRecord>> records;  // by point index
  std::size_t from_journal = 0, dropped = 0;
  bool fresh = false, created = false;  // not resumed; DIR did not exist before
  std::map<std::vector<double>, si::PointRecord> bisections;  // from the journal, and new ones
};

// After a failure (exit 3) of a fresh sweep: nothing of it is left in DIR, as before the
// journal (a resumed sweep keeps its journal: the points it had are still good).
int roll_back(const std::string& output, SweepDir& d, int rc);

// Opens DIR for the sweep `s`: fresh, or resumed when its manifest is the same (another:
// refused unless --force). Throws SceneError("--output").
void open_sweep_dir(const VaryArgs& a, const SweepSetup& s, SweepDir& d);

// The end of a sweep (or merge) with every point's record: the files, the warning, --strict.
// Returns the exit code (a failure: the fresh sweep rolled back).
int finish_sweep_dir(const VaryArgs& a, const SweepSetup& s, SweepDir& d,
                     std::chrono::steady_clock::time_point t0);

}  // namespace stringimpact::cli
