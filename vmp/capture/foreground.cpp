// SPDX-License-Identifier: MIT
#include "vmp/capture/foreground.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "engine/error.h"

namespace vmp {

namespace {

// A pixel is foreground when a channel differs from the background by more than this (0-255): above
// video compression noise, below the contrast of a person against a wall.
constexpr int kThreshold = 25;

cv::Rect2f grown(const Box& b, float by) { return {b.x - by * b.w / 2, b.y - by * b.h / 2, b.w * (1 + by), b.h * (1 + by)}; }

float overlap_area(const cv::Rect2f& a, const cv::Rect2f& b) { return (a & b).area(); }

}  // namespace

StillBackground::StillBackground(int frame_width, int frame_height, int width)
    : frame_width_(frame_width), frame_height_(frame_height), width_(std::min(width, frame_width)) {
  if (frame_width <= 0 || frame_height <= 0 || width <= 0) VMP_FAIL("StillBackground: the sizes must be positive");
  height_ = std::max(1, int(std::lround(double(frame_height) * width_ / frame_width)));
}

cv::Mat StillBackground::small(const cv::Mat& bgr) const {
  if (bgr.cols != frame_width_ || bgr.rows != frame_height_ || bgr.type() != CV_8UC3)
    VMP_FAIL("StillBackground: a frame of another size or type than the video's");
  cv::Mat s;
  cv::resize(bgr, s, cv::Size(width_, height_), 0, 0, cv::INTER_AREA);
  return s;
}

void StillBackground::offer(const cv::Mat& bgr, size_t index) {
  if (index % stride_) return;
  samples_.push_back(small(bgr));
  if (samples_.size() < 128) return;
  for (size_t i = 0; 2 * i < samples_.size(); ++i) samples_[i] = samples_[2 * i];
  samples_.resize((samples_.size() + 1) / 2);
  stride_ *= 2;
}

void StillBackground::finish() {
  if (samples_.size() < 5) return;
  background_.create(height_, width_, CV_8UC3);
  std::vector<uint8_t> v(samples_.size());
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x)
      for (int c = 0; c < 3; ++c) {
        for (size_t i = 0; i < samples_.size(); ++i) v[i] = samples_[i].at<cv::Vec3b>(y, x)[c];
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        background_.at<cv::Vec3b>(y, x)[c] = v[v.size() / 2];
      }
  samples_.clear();
  samples_.shrink_to_fit();
}

cv::Mat StillBackground::foreground(const cv::Mat& bgr) const {
  if (!ready()) VMP_FAIL("StillBackground: no background yet (finish() after five or more samples)");
  cv::Mat diff;
  cv::absdiff(small(bgr), background_, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat mask = cv::max(cv::max(ch[0], ch[1]), ch[2]) > kThreshold;
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::Mat::ones(3, 3, CV_8U));   // speckle
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::Mat::ones(5, 5, CV_8U));  // a limb split by a seam
  return mask;
}

std::optional<Box> StillBackground::box(const cv::Mat& bgr, const std::optional<Box>& near, float max_fraction) const {
  if (!ready()) return std::nullopt;
  const cv::Mat mask = foreground(bgr);
  const double total = double(cv::countNonZero(mask));
  if (total == 0 || total > max_fraction * mask.total()) return std::nullopt;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  const double sx = double(frame_width_) / width_, sy = double(frame_height_) / height_;
  auto rect_of = [&](int i) {
    return cv::Rect2f(float(stats.at<int>(i, cv::CC_STAT_LEFT) * sx), float(stats.at<int>(i, cv::CC_STAT_TOP) * sy),
                      float(stats.at<int>(i, cv::CC_STAT_WIDTH) * sx), float(stats.at<int>(i, cv::CC_STAT_HEIGHT) * sy));
  };
  // Components too small to matter (a leaf, a compression block) are left out.
  const int min_area = std::max(4, int(0.002 * mask.total()));
  int seed = -1;
  double best = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area) continue;
    const double score = near ? overlap_area(rect_of(i), grown(*near, 0.5f)) : double(area);
    if (score > best) best = score, seed = i;
  }
  if (seed < 0) return std::nullopt;
  // The person may fall apart into pieces (a leg crossing a background of its colour): the pieces
  // touching the chosen one's box, grown by a fifth, belong to it.
  cv::Rect2f body = rect_of(seed);
  const cv::Rect2f reach = grown(Box{body.x, body.y, body.width, body.height}, 0.2f);
  for (int i = 1; i < n; ++i)
    if (i != seed && stats.at<int>(i, cv::CC_STAT_AREA) >= min_area && overlap_area(rect_of(i), reach) > 0) body |= rect_of(i);
  return Box{body.x, body.y, body.width, body.height};
}

}  // namespace vmp
