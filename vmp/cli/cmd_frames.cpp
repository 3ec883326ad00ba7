// SPDX-License-Identifier: MIT
// vmp frames VIDEO|FRAME_DIR --at 10,30,50 -o OUT.png: chosen frames of a video side by side in one
// picture (an overlay's frames for a README, a report or a bug), optionally scaled to a height.
#include <algorithm>
#include <cstdio>
#include <set>

#include <opencv2/imgproc.hpp>

#include "engine/error.h"
#include "vmp/capture/render.h"
#include "vmp/capture/video_frames.h"
#include "vmp/cli/commands.h"

namespace vmp::cli {

namespace {

struct FramesArgs {
  std::string input, out;
  std::vector<int> at;
  int height = 0;
  double fps = 25;
};

int run_frames(const FramesArgs& a) {
  if (lower_extension(a.out) != ".png") VMP_FAIL("the output '" + a.out + "' must end in .png");
  if (a.at.empty()) VMP_FAIL("--at needs at least one frame number");
  for (int f : a.at)
    if (f < 0) VMP_FAIL("--at: frame numbers start at 0, got " + std::to_string(f));
  if (a.height < 0) VMP_FAIL("--height must be positive");
  const std::set<int> wanted(a.at.begin(), a.at.end());
  FrameSource source(a.input, a.fps);
  std::vector<cv::Mat> picked(a.at.size());
  cv::Mat frame;
  int index = 0;
  for (; index <= *wanted.rbegin() && source.read(frame); ++index)
    for (size_t i = 0; i < a.at.size(); ++i)
      if (a.at[i] == index) picked[i] = frame.clone();
  if (index <= *wanted.rbegin())
    VMP_FAIL("'" + a.input + "' has " + std::to_string(index) + " frames; --at asks for frame " + std::to_string(*wanted.rbegin()));
  const int h = a.height ? a.height : picked[0].rows;
  std::vector<cv::Mat> row;
  for (const cv::Mat& m : picked) {
    cv::Mat scaled;
    cv::resize(m, scaled, cv::Size(std::max(1, int(std::lround(double(m.cols) * h / m.rows))), h), 0, 0, cv::INTER_AREA);
    row.push_back(scaled);
  }
  cv::Mat sheet;
  cv::hconcat(row, sheet);
  write_png(a.out, std::vector<uint8_t>(sheet.data, sheet.data + sheet.total() * 3), sheet.cols, sheet.rows);
  std::printf("wrote %s: %zu frames of %s, %dx%d\n", a.out.c_str(), picked.size(), a.input.c_str(), sheet.cols, sheet.rows);
  return 0;
}

}  // namespace

Command add_frames(CLI::App& app) {
  auto a = std::make_shared<FramesArgs>();
  app.add_option("input", a->input, "a video file or a folder of .png/.jpg frames")->required();
  app.add_option("-o,--out", a->out, "the picture (.png): the frames side by side, in the order given")->required();
  app.add_option("--at", a->at, "the frames to show, numbered from 0 (e.g. --at 10,30,50)")->required()->delimiter(',');
  app.add_option("--height", a->height, "scale every frame to this height in pixels (default: the video's)");
  app.add_option("--fps", a->fps, "frame rate of a folder of frames (a video carries its own)");
  return [a] { return run_frames(*a); };
}

}  // namespace vmp::cli
