// SPDX-License-Identifier: MIT
// Long sequences through a model of fixed clip length: overlapping windows, and the blend of their
// per-frame outputs (each frame the weighted mean of the windows that hold it, the weights ramping
// across each overlap so that no seam shows).
#pragma once
#include <cstdint>
#include <vector>

namespace vmp {

struct Window {
  uint32_t first = 0, length = 0;  // frames [first, first + length)
};

// Windows of `size` frames, each starting size - overlap after the previous, the last one ending on
// the last frame (so it may overlap more); a sequence shorter than `size` is one short window.
std::vector<Window> plan_windows(uint32_t frames, uint32_t size, uint32_t overlap);

class WindowBlender {
 public:
  // `width` floats per frame; if translation >= 0, floats [translation, translation + 3) are a
  // position that add() may shift (see align).
  WindowBlender(uint32_t frames, uint32_t width, int translation = -1);
  // rows [w.length, width]. align: shift the window's positions so that they agree, on average, with
  // what earlier windows left on the frames they share (for outputs whose position is relative to
  // the window's first frame); the first window, or one sharing no frame, is left where it is.
  void add(const Window& w, std::vector<float> rows, uint32_t overlap, bool align);
  // [frames, width]; throws if a frame was never covered.
  std::vector<float> result() const;
  // Frames [first, first + count) only (what a stream has made final), and room for more frames at the
  // end (a stream's length grows as frames arrive).
  std::vector<float> result(uint32_t first, uint32_t count) const;
  void grow(uint32_t frames);
  uint32_t frames() const { return frames_; }

 private:
  uint32_t frames_, width_;
  int translation_;
  std::vector<double> sum_, weight_;
};

}  // namespace vmp
