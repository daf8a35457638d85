// app/sweep_verb.cpp — `stringimpact sweep`: the contact summary over --vary KEY or a --grid,
// solved --jobs at a time and journaled as each point finishes (a killed sweep resumes), or
// one --shard of it; the files at the end (app/sweep_dir.hpp, app/sweep.hpp).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <unistd.h>

#include "app/cli.hpp"
#include "app/points.hpp"
#include "app/sweep_dir.hpp"
#include "app/vary.hpp"

namespace si = stringimpact;

namespace stringimpact::cli {

namespace {

// Points done, to go, and an ETA on stderr: a live line on a terminal, else a line at every
// tenth of the work or every 10 s.
class Progress {
 public:
  Progress(bool on, std::size_t total, std::size_t done, std::size_t todo)
      : on_(on), tty_(::isatty(2) == 1), total_(total), done_(done), todo_(todo) {}
  void tick() {
    if (!on_) return;
    std::lock_guard<std::mutex> lock(m_);
    ++now_;
    const auto t = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(t - last_).count();
    const std::size_t tenth = std::max<std::size_t>(1, todo_ / 10);
    if (now_ < todo_ && (tty_ ? since < 0.25 : (now_ % tenth != 0 && since < 10))) return;
    last_ = t;
    const double el = std::chrono::duration<double>(t - start_).count();
    const double eta = el / now_ * (todo_ - now_);
    char buf[160];
    std::snprintf(buf, sizeof buf, "sweep: %zu/%zu points done, %zu to go, ETA %.0f s",
                  done_ + now_, total_, todo_ - now_, eta);
    std::cerr << (tty_ ? "\r" : "") << buf << (tty_ ? "   " : "\n") << std::flush;
  }
  ~Progress() {
    if (on_ && tty_ && now_ > 0) std::cerr << "\n" << std::flush;
  }

 private:
  bool on_, tty_;
  std::size_t total_, done_, todo_, now_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
  std::mutex m_;
};

// Solves the points of this shard that the journal does not have, `jobs` at a time, each
// appended to the journal as it finishes. A failure: exit 3 (the lowest failed point).
std::size_t solve_missing(const VaryArgs& a, const SweepSetup& s, SweepDir& d) {
  std::vector<std::size_t> todo;
  std::size_t owned = 0;
  for (std::size_t i = 0; i < s.points; ++i) {
    if (s.shard && !s.shard->owns(i)) continue;
    ++owned;
    if (!d.records[i]) todo.push_back(i);
  }
  if (a.progress && (d.from_journal || !d.bisections.empty()))
    std::cerr << "sweep: resuming: " << d.from_journal << " of " << owned
              << " points from the journal" << (d.dropped ? " (a torn line dropped)" : "")
              << (d.bisections.empty() ? ""
                                       : ", and " + std::to_string(d.bisections.size()) +
                                             " bisection points")
              << "\n";
  si::JournalWriter journal(std::filesystem::path(a.output) / journal_name);
  Progress progress(a.progress, owned, owned - todo.size(), todo.size());
  // The pilot first, then the rest slowest first (points.hpp: parallel_for_pilot).
  std::vector<std::size_t> shape;
  if (s.grid_mode)
    for (const auto& v : s.grid.values) shape.push_back(v.size());
  else
    shape.push_back(s.points);
  std::vector<double> took(s.points, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < s.points; ++i)
    if (d.records[i]) took[i] = d.records[i]->wall_seconds;
  si::parallel_for_pilot(shape, todo, std::move(took), s.jobs, [&](std::size_t i) {
    const auto t0 = std::chrono::steady_clock::now();
    const si::Outcome o =
        solve_point(*s.entry, s.scene(i), s.sopt, s.where(i),
                    s.grid_mode ? si::NotEnded::keep_if_never_ends : si::NotEnded::fail);
    const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
    si::PointRecord r = si::record_of(i, o, dt.count());
    journal.append(r);
    d.records[i] = std::move(r);
    progress.tick();
    return dt.count();
  });
  return todo.size();
}

int sweep(const VaryArgs& a) {
  SweepSetup s;
  if (int rc = prepare_sweep(a, s); rc != exit_ok) return rc;
  SweepDir d;
  try {
    open_sweep_dir(a, s, d);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t solved = 0;
  if (int rc = scan_guarded(*s.entry, scan_failure_note(*s.entry, s.wopt.solver_choice),
                            [&] { solved = solve_missing(a, s, d); });
      rc != exit_ok)
    return roll_back(a.output, d, rc);
  if (!s.shard) return finish_sweep_dir(a, s, d, t0);
  ToleranceTally tally;
  std::size_t owned = 0;
  for (std::size_t i = 0; i < s.points; ++i)
    if (s.shard->owns(i)) tally.add(*d.records[i], s.entry->name, s.where(i)), ++owned;
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  std::cout << "shard " << s.shard->text() << " of the sweep: " << owned << " of " << s.points
            << " points (" << solved << " solved now, " << owned - solved
            << " from the journal) in " << std::setprecision(3) << dt.count()
            << " s; join the parts with `stringimpact merge OUTDIR PARTDIR...`\n"
            << std::flush;
  const std::string unmet = tally.warning();
  if (!unmet.empty()) std::cerr << "stringimpact: warning: " << unmet << "\n" << std::flush;
  if (a.strict && !unmet.empty()) return fail(exit_solver, "--strict: the tolerance was not met");
  return exit_ok;
}

// The sweep options whose presence matters (--grid excludes some), read after parsing.
struct SweepGiven {
  CLI::Option *jobs = nullptr, *points = nullptr, *x_scale = nullptr;
  VaryOpts vary;
  void read(VaryArgs& a) const {
    a.tol_set = a.tol_opt->count() > 0;
    a.jobs_set = jobs->count() > 0;
    a.from_set = vary.from->count() > 0;
    a.to_set = vary.to->count() > 0;
    a.points_set = points->count() > 0;
    a.x_scale_set = x_scale->count() > 0;
  }
};

}  // namespace

Verb add_sweep(CLI::App& app) {
  auto wa = std::make_shared<VaryArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "the contact summary over a range of one scene key, or over a grid, as CSV and plot");
  SweepGiven g;
  g.vary = add_vary_options(cmd, *wa, false);
  g.points = cmd->add_option("--points", wa->points, "values of KEY, equally spaced, >= 2")
                 ->capture_default_str();
  g.x_scale = cmd->add_option("--x-scale", wa->x_scale, "plot and write x = S * KEY")
                  ->capture_default_str();
  cmd->add_option("--x-label", wa->x_label, "name of x on the plot");
  add_plot_format_option(cmd, wa->plot_format);
  cmd->add_option("--grid", wa->grid, "sweep the product: KEY=A:B:N or KEY=log:A:B:N (repeatable)")
      ->allow_extra_args(false);
  g.jobs = cmd->add_option("--jobs", wa->jobs, "threads solving points; default: all cores");
  cmd->add_option("--shard", wa->shard,
                  "compute only shard I of N (I/N); default: from a Slurm job array");
  CLI::Option* out = cmd->add_option("--output", wa->output,
                                     "write sweep.csv, timings.csv, jumps.json, sweep.png to DIR")
                         ->required();
  cmd->add_flag("--force", wa->force,
                "allow --output into a non-empty directory (discards another sweep there)")
      ->needs(out);
  return {cmd, [wa, g] {
            g.read(*wa);
            return sweep(*wa);
          }};
}

}  // namespace stringimpact::cli
