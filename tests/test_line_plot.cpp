// SPDX-License-Identifier: MIT
// The report pictures (vmp/view/line_plot.h, motion_pictures.h): a CSV read into series (gaps as
// NaN), a chart whose lines land where their values say, the clear errors; a motion grid of the asked
// size with a body drawn in every cell.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "engine/error.h"
#include "tests/kernel_check.h"
#include "vmp/view/line_plot.h"
#include "vmp/capture/motion_pictures.h"
#include "vmp/model/model_folder.h"
#include "vmp/motion/clips.h"

namespace {

namespace fs = std::filesystem;

std::string temp(const std::string& name) { return (fs::path(testing::TempDir()) / name).string(); }

TEST(LinePlot, ReadsACsvWithGaps) {
  const std::string csv = temp("vmp_plot.csv");
  std::ofstream(csv) << "step,train_loss,validation_loss\r\n250,1.5,\n500,0.9,1.2\n\n750,0.5,nan\n";
  const std::vector<vmp::PlotSeries> s = vmp::read_csv_series(csv);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "train_loss");
  EXPECT_EQ(s[1].name, "validation_loss");
  EXPECT_EQ(s[0].x, (std::vector<double>{250, 500, 750}));
  EXPECT_EQ(s[0].y, (std::vector<double>{1.5, 0.9, 0.5}));
  EXPECT_TRUE(std::isnan(s[1].y[0]));
  EXPECT_EQ(s[1].y[1], 1.2);
  EXPECT_TRUE(std::isnan(s[1].y[2]));
  std::ofstream(temp("vmp_plot_one.csv")) << "step\n1\n";
  EXPECT_THROW(vmp::read_csv_series(temp("vmp_plot_one.csv")), engine::Error);
  EXPECT_THROW(vmp::read_csv_series(temp("vmp_plot_missing.csv")), engine::Error);
}

TEST(LinePlot, DrawsEachSeriesWhereItsValuesAre) {
  const std::string png = temp("vmp_plot.png");
  vmp::PlotOptions o;
  o.title = "t";
  // A flat line at 10 and a line falling from 100 to 1, on a log axis: the flat one crosses the middle.
  vmp::PlotSeries flat{"flat", {0, 1, 2, 3}, {10, 10, 10, 10}}, fall{"fall", {0, 1, 2, 3}, {100, 21.5443, 4.6416, 1}};
  o.log_y = true;
  // A series with no value (a losses.csv's empty held-out column) goes before them: it must not take the
  // first colour, which the check below looks for on the flat line.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  vmp::PlotSeries empty{"empty", {0, 1, 2, 3}, {nan, nan, nan, nan}};
  EXPECT_EQ(vmp::drawable_points(empty, true), 0u);
  EXPECT_EQ(vmp::drawable_points(fall, true), 4u);
  vmp::write_line_plot(png, {empty, flat, fall}, o);
  const cv::Mat img = cv::imread(png);
  ASSERT_EQ(img.cols, o.width);
  ASSERT_EQ(img.rows, o.height);
  // The plot area is rows 40 .. height-55; y from log10(1) to log10(100) with 4% padding each way.
  const int top = 40, h = o.height - 40 - 55;
  const double y0 = -0.08, y1 = 2.08;
  const int row10 = int(std::lround(top + h - (1 - y0) / (y1 - y0) * h));
  int flat_hits = 0;
  for (int x = 100; x < o.width - 30; x += 10) {
    const cv::Vec3b p = img.at<cv::Vec3b>(row10, x);
    if (p[0] > 150 && p[2] < 90) ++flat_hits;  // the first colour, BGR (180, 100, 30)
  }
  EXPECT_GT(flat_hits, 40) << "the flat series should run across the row of y = 10";
  vmp::PlotSeries none{"none", {0, 1}, {-1, 0}};
  EXPECT_THROW(vmp::write_line_plot(temp("vmp_none.png"), {none}, o), engine::Error);  // nothing positive on a log axis
  o.log_y = false;
  vmp::write_line_plot(temp("vmp_linear.png"), {none}, o);
  EXPECT_TRUE(fs::exists(temp("vmp_linear.png")));
}

class MotionGrid : public vmp_test::DeviceTest {};

TEST_F(MotionGrid, DrawsABodyInEveryCell) {
  vmp::Model model(dev(), vmp::random_model("tiny"));
  const vmp::MotionClip walk = vmp::load_motion(std::string(VMP_SOURCE_DIR) + "/vmp/data/walk_131_01.npz", *model.body());
  vmp::MotionGridOptions o;
  o.columns = 5;
  o.cell = 96;
  const std::string png = temp("vmp_grid.png");
  vmp::write_motion_grid(png, model, {walk, walk}, {"one", "two"}, o);
  const cv::Mat img = cv::imread(png);
  ASSERT_EQ(img.cols, 5 * 96);
  ASSERT_EQ(img.rows, 2 * (96 + 18));
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 5; ++c) {
      const cv::Mat cell = img(cv::Rect(c * 96, r * (96 + 18) + 18, 96, 96));
      int body = 0;
      for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) {
          const cv::Vec3b p = cell.at<cv::Vec3b>(y, x);
          if (p[2] > p[0] + 30) ++body;  // the body is drawn warm on a cool background
        }
      EXPECT_GT(body, 150) << "cell " << r << "," << c;
    }
  EXPECT_THROW(vmp::write_motion_grid(png, model, {walk}, {"a", "b"}, o), engine::Error);
  EXPECT_THROW(vmp::write_motion_grid(png, model, {}, {}, o), engine::Error);
}

}  // namespace
