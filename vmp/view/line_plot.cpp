// SPDX-License-Identifier: MIT
#include "vmp/view/line_plot.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "engine/error.h"
#include "vmp/capture/render.h"

namespace vmp {

namespace {

bool drawable(double y, bool log_y) { return std::isfinite(y) && (!log_y || y > 0); }

}  // namespace

size_t drawable_points(const PlotSeries& s, bool log_y) {
  size_t n = 0;
  for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) n += drawable(s.y[i], log_y) && std::isfinite(s.x[i]);
  return n;
}

namespace {

// Round tick positions covering [lo, hi]: 1, 2 or 5 times a power of ten apart, about `count` of them.
std::vector<double> linear_ticks(double lo, double hi, int count) {
  const double raw = (hi - lo) / std::max(1, count);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / p < 1.5 ? p : raw / p < 3.5 ? 2 * p : raw / p < 7.5 ? 5 * p : 10 * p;
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::fabs(v) < 1e-12 * step ? 0 : v);
  return t;
}

std::string tick_label(double v) {
  char buf[32];
  const double a = std::fabs(v);
  if (a != 0 && (a < 1e-3 || a >= 1e5)) std::snprintf(buf, sizeof buf, "%.0e", v);
  else std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

const cv::Scalar kColours[] = {{180, 100, 30}, {40, 120, 230}, {60, 160, 60}, {50, 50, 200}, {160, 80, 160}, {90, 90, 90}};

}  // namespace

void write_line_plot(const std::string& path, const std::vector<PlotSeries>& series, const PlotOptions& o) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series) {
    if (s.x.size() != s.y.size()) VMP_FAIL("write_line_plot: series '" + s.name + "' has x and y of different lengths");
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!drawable(s.y[i], o.log_y) || !std::isfinite(s.x[i])) continue;
      const double y = o.log_y ? std::log10(s.y[i]) : s.y[i];
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  if (!(x0 <= x1)) VMP_FAIL("write_line_plot: nothing to draw (no finite" + std::string(o.log_y ? ", positive" : "") + " values)");
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double pad = 0.04 * (y1 - y0);
  y0 -= pad, y1 += pad;
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 20, top = 40, bottom = 55;
  const cv::Rect area(left, top, o.width - left - right, o.height - top - bottom);
  auto px = [&](double x, double y) {
    return cv::Point(int(std::lround(area.x + (x - x0) / (x1 - x0) * area.width)),
                     int(std::lround(area.y + area.height - (y - y0) / (y1 - y0) * area.height)));
  };
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (double t : linear_ticks(x0, x1, 8)) {
    cv::line(img, px(t, y0), px(t, y1), grid);
    const std::string s = tick_label(t);
    cv::putText(img, s, px(t, y0) + cv::Point(-4 * int(s.size()), 18), font, 0.42, ink, 1, cv::LINE_AA);
  }
  std::vector<double> yt;
  if (o.log_y) {  // decades, with 2 and 5 (or every digit) between them when there are few
    const std::vector<double> marks = y1 - y0 < 1.2   ? std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9}
                                      : y1 - y0 < 3 ? std::vector<double>{1, 2, 5}
                                                    : std::vector<double>{1};
    for (int e = int(std::floor(y0)); e <= int(std::ceil(y1)); ++e)
      for (double m : marks)
        if (const double v = e + std::log10(m); v >= y0 && v <= y1) yt.push_back(v);
  } else {
    yt = linear_ticks(y0, y1, 6);
  }
  for (double t : yt) {
    cv::line(img, px(x0, t), px(x1, t), grid);
    const std::string s = tick_label(o.log_y ? std::pow(10.0, t) : t);
    cv::putText(img, s, px(x0, t) + cv::Point(-8 - 8 * int(s.size()), 4), font, 0.42, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, ink);
  size_t k = 0;
  for (const PlotSeries& s : series) {
    if (drawable_points(s, o.log_y) == 0) continue;  // no line, so no legend entry or colour for it either
    const cv::Scalar colour = kColours[k % (sizeof kColours / sizeof kColours[0])];
    std::vector<cv::Point> run;
    auto flush = [&] {
      if (run.size() == 1) cv::circle(img, run[0], 2, colour, cv::FILLED, cv::LINE_AA);
      if (run.size() > 1) cv::polylines(img, run, false, colour, 2, cv::LINE_AA);
      run.clear();
    };
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!drawable(s.y[i], o.log_y) || !std::isfinite(s.x[i])) {
        flush();
        continue;
      }
      run.push_back(px(s.x[i], o.log_y ? std::log10(s.y[i]) : s.y[i]));
    }
    flush();
    const cv::Point at(area.x + area.width - 210, area.y + 22 + 20 * int(k));
    cv::line(img, at, at + cv::Point(28, 0), colour, 2, cv::LINE_AA);
    cv::putText(img, s.name, at + cv::Point(36, 5), font, 0.5, ink, 1, cv::LINE_AA);
    ++k;
  }
  cv::putText(img, o.title, cv::Point(left, 26), font, 0.6, ink, 1, cv::LINE_AA);
  cv::putText(img, o.x_label, cv::Point(area.x + area.width / 2 - 4 * int(o.x_label.size()), o.height - 12), font, 0.5, ink, 1,
              cv::LINE_AA);
  if (!o.y_label.empty()) {  // written across, then turned to run up the left edge
    cv::Mat label(24, area.height, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, o.y_label, cv::Point(area.height / 2 - 4 * int(o.y_label.size()), 17), font, 0.5, ink, 1, cv::LINE_AA);
    cv::Mat up;
    cv::rotate(label, up, cv::ROTATE_90_COUNTERCLOCKWISE);
    up.copyTo(img(cv::Rect(4, area.y, 24, area.height)));
  }
  write_png(path, std::vector<uint8_t>(img.data, img.data + img.total() * 3), img.cols, img.rows);
}

std::vector<PlotSeries> read_csv_series(const std::string& path) {
  std::ifstream in(path);
  if (!in) VMP_FAIL("'" + path + "' cannot be read");
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
  };
  std::string line;
  if (!std::getline(in, line)) VMP_FAIL("'" + path + "' is empty: a CSV with a header row is needed");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split(line);
  if (header.size() < 2) VMP_FAIL("'" + path + "' has fewer than two columns: the first is x, the others are plotted");
  std::vector<PlotSeries> series(header.size() - 1);
  for (size_t i = 1; i < header.size(); ++i) series[i - 1].name = header[i];
  auto number = [](const std::string& c) {
    char* end = nullptr;
    const double v = std::strtod(c.c_str(), &end);
    return (c.empty() || end == c.c_str()) ? std::numeric_limits<double>::quiet_NaN() : v;
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    const double x = number(cells[0]);
    for (size_t i = 1; i < header.size(); ++i) {
      series[i - 1].x.push_back(x);
      series[i - 1].y.push_back(i < cells.size() ? number(cells[i]) : std::numeric_limits<double>::quiet_NaN());
    }
  }
  return series;
}

}  // namespace vmp
