// SPDX-License-Identifier: MIT
// A line chart as a PNG (OpenCV, no plotting library needed): what `vmp plot` draws of a training run's
// losses.csv, so that a loss curve can be looked at and put in a README on a machine without matplotlib.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace vmp {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;  // points with a non-finite (or, on a log axis, non-positive) y are left out
};

struct PlotOptions {
  std::string title, x_label, y_label;
  bool log_y = false;
  int width = 900, height = 520;
};

// The points of a series that a chart can draw: finite x and y, and y > 0 on a log axis.
size_t drawable_points(const PlotSeries& s, bool log_y);

// A series with no point to draw is left out, legend entry and colour too. Throws engine::Error when no
// series has a point to draw.
void write_line_plot(const std::string& path, const std::vector<PlotSeries>& series, const PlotOptions& options);

// The columns of a CSV file with a header row: the first is x, every other one a series named by its
// header. Empty or non-numeric cells become NaN (a series may start later than x). Throws engine::Error
// for a missing file, no header, or fewer than two columns.
std::vector<PlotSeries> read_csv_series(const std::string& path);

}  // namespace vmp
