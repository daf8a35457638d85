// app/plots.hpp — gnuplot: found on PATH, run without a shell in the output directory on a
// script of fixed text, the user's strings as script arguments (OutputDir::plot, declared in
// app/output.hpp, is defined in plots.cpp); and the plot of a run, timeseries.png.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "app/output.hpp"
#include "core/scene.hpp"
#include "core/solver.hpp"

namespace stringimpact {

// Is gnuplot on PATH (its path).
std::optional<std::filesystem::path> find_gnuplot();

// timeseries.png from timeseries.csv (written before) in `out`, titled with the solver, β and
// φ0 (a script argument). `message` as OutputDir::plot's.
PlotStatus plot_timeseries(OutputDir& out, const Scene& scene, const Outcome& outcome,
                           std::string& message);

}  // namespace stringimpact
