// SPDX-License-Identifier: MIT
#include "vmp/capture/person_track.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "engine/error.h"
#include "kernels/image.h"

namespace vmp {

PersonDetector::PersonDetector() { hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector()); }

std::optional<Box> PersonDetector::detect(const cv::Mat& bgr, const std::optional<Box>& previous) {
  std::vector<cv::Rect> found;
  std::vector<double> weights;
  hog_.detectMultiScale(bgr, found, weights, 0, cv::Size(8, 8), cv::Size(16, 16), 1.05, 2);
  std::optional<Box> best;
  double best_score = -1e30;
  for (size_t i = 0; i < found.size(); ++i) {
    const Box b{float(found[i].x), float(found[i].y), float(found[i].width), float(found[i].height)};
    const double confidence = i < weights.size() ? weights[i] : 0.0;
    // Following the same person matters more than the detector's confidence.
    const double score = (previous ? 10.0 * iou(b, *previous) : 0.0) + confidence + 1e-6 * b.w * b.h;
    if (score > best_score) best_score = score, best = b;
  }
  return best;
}

size_t PersonTrack::missing() const { return size_t(std::count(found.begin(), found.end(), false)); }

PersonTrack fill_and_smooth(const std::vector<std::optional<Box>>& raw, int radius, const Box& fallback) {
  const size_t n = raw.size();
  PersonTrack t;
  t.found.resize(n);
  std::vector<Box> filled(n, fallback);
  std::vector<size_t> known;
  for (size_t i = 0; i < n; ++i)
    if ((t.found[i] = raw[i].has_value())) known.push_back(i);
  if (!known.empty()) {
    for (size_t i = 0; i < n; ++i) {
      if (raw[i]) {
        filled[i] = *raw[i];
        continue;
      }
      const auto after = std::lower_bound(known.begin(), known.end(), i);
      if (after == known.begin()) {
        filled[i] = *raw[*after];
      } else if (after == known.end()) {
        filled[i] = *raw[known.back()];
      } else {
        const size_t a = *(after - 1), b = *after;
        const float w = float(i - a) / float(b - a);
        const Box &p = *raw[a], &q = *raw[b];
        filled[i] = {p.x + w * (q.x - p.x), p.y + w * (q.y - p.y), p.w + w * (q.w - p.w), p.h + w * (q.h - p.h)};
      }
    }
  }
  t.boxes.resize(n);
  for (size_t i = 0; i < n; ++i) {
    // Smooth the centre and size rather than the corner, so that a growing box stays centred.
    double cx = 0, cy = 0, w = 0, h = 0;
    int count = 0;
    for (long k = long(i) - radius; k <= long(i) + radius; ++k) {
      if (k < 0 || k >= long(n)) continue;
      const Box& b = filled[size_t(k)];
      cx += b.x + b.w / 2, cy += b.y + b.h / 2, w += b.w, h += b.h;
      ++count;
    }
    cx /= count, cy /= count, w /= count, h /= count;
    t.boxes[i] = {float(cx - w / 2), float(cy - h / 2), float(w), float(h)};
  }
  return t;
}

CropWindow crop_window(const Box& b, float context) {
  const float side = std::max(1.f, context * std::max(b.w, b.h));
  return {b.x + b.w / 2 - side / 2, b.y + b.h / 2 - side / 2, side};
}

void append_crop(const cv::Mat& bgr, const CropWindow& c, int size, std::vector<float>& out) {
  const double s = size / double(c.side);
  const cv::Mat M = (cv::Mat_<double>(2, 3) << s, 0, -c.x0 * s, 0, s, -c.y0 * s);
  cv::Mat crop;
  cv::warpAffine(bgr, crop, M, cv::Size(size, size), cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  if (!crop.isContinuous()) crop = crop.clone();
  const size_t pixels = size_t(size) * size;
  std::vector<float> rgba(pixels * 4);
  kernels::image_to_tensor_ref(crop.data, rgba.data(), uint32_t(pixels));
  for (size_t p = 0; p < pixels; ++p) out.insert(out.end(), &rgba[4 * p], &rgba[4 * p + 3]);
}

std::string frame_ranges(const std::vector<bool>& found) {
  std::string s;
  for (size_t i = 0; i < found.size(); ++i) {
    if (found[i]) continue;
    size_t j = i;
    while (j + 1 < found.size() && !found[j + 1]) ++j;
    if (!s.empty()) s += ", ";
    s += j > i ? std::to_string(i) + "-" + std::to_string(j) : std::to_string(i);
    i = j;
  }
  return s;
}

}  // namespace vmp
