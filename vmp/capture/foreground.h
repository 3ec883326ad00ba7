// SPDX-License-Identifier: MIT
// The person's silhouette box from a still camera: the background is the per-pixel median of frames
// sampled across the video (a person who moves is somewhere else in most of them), the foreground is
// what differs from it, and the box is the connected foreground nearest to where the person is
// expected (the people detector's box, or the previous frame's). The HOG people detector alone finds
// upright pedestrians and often only part of a body in other poses; the silhouette gives the whole
// body in every frame where the camera holds still. A moving camera, a lighting change or a crowd
// gives a foreground that covers much of the frame: such frames get no box from here.
#pragma once
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "vmp/capture/person_track.h"

namespace vmp {

class StillBackground {
 public:
  // width: the working width in pixels (frames are scaled down to it; the height keeps the aspect).
  explicit StillBackground(int frame_width, int frame_height, int width = 160);
  // Offer frame `index` (0, 1, 2, ... in order) for the background: every stride-th is kept, and
  // when 128 are held every other one is dropped and the stride doubles, so any length of video
  // gives between 64 and 128 samples spread over all of it, in bounded memory.
  void offer(const cv::Mat& bgr, size_t index);
  size_t samples() const { return samples_.size(); }
  // The median of the samples; needs at least 5. Until then box() gives nothing.
  void finish();
  bool ready() const { return !background_.empty(); }

  // The silhouette box in frame pixels: the foreground component overlapping `near` (grown by half
  // its size) most, with the components close to it; without `near`, the largest. None: no
  // foreground, or one too large to be a person (over max_fraction of the frame).
  std::optional<Box> box(const cv::Mat& bgr, const std::optional<Box>& near, float max_fraction = 0.5f) const;
  // The foreground mask of a frame at the working size (255 = foreground), for pictures and tests.
  cv::Mat foreground(const cv::Mat& bgr) const;

 private:
  cv::Mat small(const cv::Mat& bgr) const;
  int frame_width_, frame_height_, width_, height_;
  std::vector<cv::Mat> samples_;
  size_t stride_ = 1;
  cv::Mat background_;
};

}  // namespace vmp
