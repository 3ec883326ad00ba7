// SPDX-License-Identifier: MIT
#include "vmp/motion/clip_windows.h"

#include <algorithm>

#include "engine/error.h"

namespace vmp {

std::vector<Window> plan_windows(uint32_t frames, uint32_t size, uint32_t overlap) {
  if (size == 0 || overlap >= size) VMP_FAIL("windows: the overlap must be smaller than the window");
  if (frames == 0) return {};
  if (frames <= size) return {{0, frames}};
  std::vector<Window> w;
  const uint32_t step = size - overlap;
  for (uint32_t first = 0;; first += step) {
    if (first + size >= frames) {
      w.push_back({frames - size, size});
      break;
    }
    w.push_back({first, size});
  }
  return w;
}

WindowBlender::WindowBlender(uint32_t frames, uint32_t width, int translation)
    : frames_(frames), width_(width), translation_(translation), sum_(size_t(frames) * width, 0.0), weight_(frames, 0.0) {}

void WindowBlender::add(const Window& w, std::vector<float> rows, uint32_t overlap, bool align) {
  if (w.first + w.length > frames_ || rows.size() != size_t(w.length) * width_)
    VMP_FAIL("windows: a window's rows do not fit the sequence");
  if (align && translation_ >= 0) {
    double shift[3] = {0, 0, 0};
    uint32_t shared = 0;
    for (uint32_t t = 0; t < w.length; ++t) {
      const uint32_t f = w.first + t;
      if (weight_[f] <= 0) continue;
      for (int k = 0; k < 3; ++k)
        shift[k] += sum_[size_t(f) * width_ + translation_ + k] / weight_[f] - rows[size_t(t) * width_ + translation_ + k];
      ++shared;
    }
    if (shared)
      for (uint32_t t = 0; t < w.length; ++t)
        for (int k = 0; k < 3; ++k) rows[size_t(t) * width_ + translation_ + k] += float(shift[k] / shared);
  }
  // A ramp of overlap + 1 steps at both ends: a frame in the middle of a window counts most.
  const double ramp = double(overlap + 1);
  for (uint32_t t = 0; t < w.length; ++t) {
    const double a = std::min({1.0, (t + 1) / ramp, (w.length - t) / ramp});
    const uint32_t f = w.first + t;
    weight_[f] += a;
    for (uint32_t k = 0; k < width_; ++k) sum_[size_t(f) * width_ + k] += a * rows[size_t(t) * width_ + k];
  }
}

std::vector<float> WindowBlender::result() const { return result(0, frames_); }

std::vector<float> WindowBlender::result(uint32_t first, uint32_t count) const {
  if (first + count > frames_) VMP_FAIL("windows: frames past the end of the sequence");
  std::vector<float> out(size_t(count) * width_);
  for (uint32_t f = first; f < first + count; ++f) {
    if (weight_[f] <= 0) VMP_FAIL("windows: frame " + std::to_string(f) + " was in no window");
    for (uint32_t k = 0; k < width_; ++k)
      out[size_t(f - first) * width_ + k] = float(sum_[size_t(f) * width_ + k] / weight_[f]);
  }
  return out;
}

void WindowBlender::grow(uint32_t frames) {
  if (frames < frames_) VMP_FAIL("windows: a sequence does not shrink");
  frames_ = frames;
  sum_.resize(size_t(frames) * width_, 0.0);
  weight_.resize(frames, 0.0);
}

}  // namespace vmp
