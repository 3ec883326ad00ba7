// SPDX-License-Identifier: MIT
#include "vmp/landmarks/one_euro.h"

#include <cmath>

namespace vmp::landmarks {

double OneEuroFilter::LowPass::apply(double value, double a) {
  stored = initialized ? a * value + (1 - a) * stored : value;
  initialized = true;
  raw = value;
  return stored;
}

double OneEuroFilter::alpha(double cutoff) const {
  const double te = 1 / frequency_, tau = 1 / (2 * M_PI * cutoff);
  return 1 / (1 + tau / te);
}

double OneEuroFilter::apply(double seconds, double value_scale, double value) {
  if (has_time_ && seconds <= last_time_) return value;
  if (has_time_) frequency_ = 1 / (seconds - last_time_);
  has_time_ = true;
  last_time_ = seconds;
  const double speed = x_.initialized ? (value - x_.raw) * value_scale * frequency_ : 0.0;
  const double smoothed_speed = dx_.apply(speed, alpha(o_.derivative_cutoff));
  const double cutoff = o_.min_cutoff + o_.beta * std::fabs(smoothed_speed);
  return x_.apply(value, alpha(cutoff));
}

}  // namespace vmp::landmarks
