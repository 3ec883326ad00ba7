// SPDX-License-Identifier: MIT
#include "vmp/landmarks/landmark_features.h"

#include <algorithm>

namespace vmp::landmarks {

LandmarkBox landmark_box(const FramePose& p, float context) {
  float x0 = p.landmarks[0].x, x1 = x0, y0 = p.landmarks[0].y, y1 = y0;
  for (uint32_t j = 1; j < kBodyLandmarks; ++j) {
    x0 = std::min(x0, p.landmarks[j].x), x1 = std::max(x1, p.landmarks[j].x);
    y0 = std::min(y0, p.landmarks[j].y), y1 = std::max(y1, p.landmarks[j].y);
  }
  return {(x0 + x1) / 2, (y0 + y1) / 2, std::max(std::max(x1 - x0, y1 - y0), 1e-6f) * context};
}

void landmark_features(const FramePose& p, const LandmarkBox& b, float* f) {
  for (uint32_t j = 0; j < kBodyLandmarks; ++j, f += kLandmarkFeatures) {
    f[0] = (p.landmarks[j].x - b.cx) / b.side * 2;
    f[1] = (p.landmarks[j].y - b.cy) / b.side * 2;
    for (int k = 0; k < 3; ++k) f[2 + k] = p.world[j * 3 + k];
    f[5] = p.landmarks[j].visibility;
  }
}

}  // namespace vmp::landmarks
