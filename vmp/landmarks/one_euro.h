// SPDX-License-Identifier: MIT
// The one-euro filter (Casiez et al., CHI 2012) as MediaPipe's pose solution smooths landmarks with
// it: an exponential low-pass whose cutoff rises with the (low-passed) speed, so that still points
// stop jittering and moving ones do not lag. Speeds are scaled by 1 / object scale (the body's
// size in pixels) unless that is switched off (world points). The first value passes unchanged;
// the rate comes from the timestamps.
#pragma once
#include <vector>

namespace vmp::landmarks {

struct OneEuroOptions {
  double min_cutoff = 1, beta = 0, derivative_cutoff = 1;
  double frequency = 30;  // Hz, until two timestamps give the rate
};

class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroOptions o = {}) : o_(o), frequency_(o.frequency) {}
  // seconds: strictly increasing (an earlier or equal time returns the value unfiltered).
  double apply(double seconds, double value_scale, double value);

 private:
  struct LowPass {
    bool initialized = false;
    double raw = 0, stored = 0;
    double apply(double value, double alpha);
  };
  double alpha(double cutoff) const;
  OneEuroOptions o_;
  double frequency_;
  bool has_time_ = false;
  double last_time_ = 0;
  LowPass x_, dx_;
};

}  // namespace vmp::landmarks
