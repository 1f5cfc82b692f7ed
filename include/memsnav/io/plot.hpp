#pragma once
// Figures through gnuplot (Debian package gnuplot-nox), pngcairo or svg terminal chosen by the output
// file's extension. The program writes the data and the script; gnuplot draws. Every figure should
// name its units on the axes and, in the subtitle, the seed/profile/data that made it.
#include <filesystem>
#include <string>
#include <vector>

namespace memsnav::io {

struct PlotSeries {
  std::string title;
  std::vector<double> x;
  std::vector<double> y;
  /// gnuplot style: "lines", "points", "linespoints", "boxes", "impulses", "steps", "yerrorbars"
  /// (then ylo/yhi are used), "filledcurves".
  std::string style = "lines";
  std::vector<double> ylo;  ///< lower bound per point, for yerrorbars
  std::vector<double> yhi;  ///< upper bound per point, for yerrorbars
  std::string extra;        ///< extra gnuplot style text, e.g. "lw 2 dt 2" or "lc rgb '#cc0000'"
};

struct PlotSpec {
  std::string title;
  std::string subtitle;  ///< second title line: seed, profile, source file
  std::string xlabel;    ///< with unit, e.g. "time (s)"
  std::string ylabel;    ///< with unit, e.g. "position error (m)"
  bool logx = false;
  bool logy = false;
  bool equal_axes = false;  ///< same scale on x and y (trajectories)
  std::string key = "top left";
  std::vector<PlotSeries> series;
};

/// True when a gnuplot executable is on PATH.
bool gnuplot_available();

/// Draw one figure (or a grid of panels, rows x cols) into `out` (.png or .svg), atomically.
/// Throws std::runtime_error when gnuplot is missing or fails.
void write_plot(const std::filesystem::path& out, const PlotSpec& spec, int width_px = 1000, int height_px = 700);
void write_plot_grid(const std::filesystem::path& out, const std::vector<PlotSpec>& panels, int rows, int cols,
                     int width_px = 1400, int height_px = 1000);

}  // namespace memsnav::io
