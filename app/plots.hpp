// app/plots.hpp — gnuplot: found on PATH, run without a shell in the output directory on a
// script of fixed text, the user's strings as script arguments (OutputDir::plot, declared in
// app/output.hpp, is defined in plots.cpp); the style every picture shares; and the plot of
// a run, timeseries.{png,pdf,svg}.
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

// The head of every script of ours: plot_format, plot_w, plot_h (`width` x `height` pixels;
// a PDF at 100 px an inch), then the one style, scripts/gp/style.gp (embedded at build time):
// the terminal, enhanced text in UTF-8, fonts, line widths, colours. Fixed text.
std::string plot_head(PlotFormat format, int width, int height);

// A scene key's dimension in the scene's own units M, L, T (UTF-8: "M L⁻¹ T⁻²"), "°" for an
// angle, "" for a key without one (a count) or unknown.
std::string key_unit(const std::string& key);
// "KEY [UNIT]" (or KEY alone when key_unit is ""): an axis label.
std::string key_axis_label(const std::string& key);
// The line every picture with the scene's units carries under its axes.
inline constexpr const char* scene_units_note = "M, L, T: the scene's units of mass, length, time";

// timeseries.EXT from timeseries.csv (written before) in `out`, dimensionless (t/μ, velocities
// over V₀, energies over E₀ = m V₀²/2, the force over m V₀/μ), titled with the solver, β, φ₀,
// V₀ and μ (script arguments). `message` as OutputDir::plot's.
PlotStatus plot_timeseries(OutputDir& out, const Scene& scene, const Outcome& outcome,
                           std::string& message, PlotFormat format = PlotFormat::png);

}  // namespace stringimpact
