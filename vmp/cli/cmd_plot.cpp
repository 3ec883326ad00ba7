// SPDX-License-Identifier: MIT
// vmp plot CSV -o PNG: the columns of a CSV (a training run's losses.csv) against its first column.
#include <cstdio>
#include <string>

#include "engine/error.h"
#include "vmp/view/line_plot.h"
#include "vmp/cli/commands.h"

namespace vmp::cli {

namespace {

struct PlotArgs {
  std::string csv, out;
  PlotOptions options;
  bool linear = false;
};

int run_plot(PlotArgs& a) {
  if (a.out.size() < 4 || a.out.compare(a.out.size() - 4, 4, ".png") != 0) VMP_FAIL("the output '" + a.out + "' must end in .png");
  const std::vector<PlotSeries> series = read_csv_series(a.csv);
  a.options.log_y = !a.linear;
  if (a.options.x_label.empty()) a.options.x_label = "step";
  if (a.options.title.empty()) a.options.title = a.csv;
  write_line_plot(a.out, series, a.options);
  size_t points = 0, drawn = 0;
  std::string left_out;
  for (const PlotSeries& s : series) {
    const size_t n = drawable_points(s, a.options.log_y);
    points += n;
    drawn += n > 0;
    if (n == 0) left_out += (left_out.empty() ? "" : ", ") + s.name;
  }
  std::printf("wrote %s: %zu series, %zu points%s%s\n", a.out.c_str(), drawn, points, a.linear ? "" : " (log y)",
              left_out.empty() ? "" : ("; left out, no value to draw: " + left_out).c_str());
  return 0;
}

}  // namespace

Command add_plot(CLI::App& app) {
  auto a = std::make_shared<PlotArgs>();
  app.add_option("csv", a->csv, "a CSV with a header row (e.g. the losses.csv train_prior.py writes): x first, then the series")
      ->required();
  app.add_option("-o,--out", a->out, "the chart (.png)")->required();
  app.add_option("--title", a->options.title, "the chart's title (default: the CSV's path)");
  app.add_option("--x-label", a->options.x_label, "default: step");
  app.add_option("--y-label", a->options.y_label, "the y axis' label");
  app.add_flag("--linear", a->linear, "a linear y axis (default: logarithmic, as loss curves are read)");
  return [a] { return run_plot(*a); };
}

}  // namespace vmp::cli
