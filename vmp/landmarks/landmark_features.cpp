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

uint32_t mirror_landmark(uint32_t j) {
  // 1-3 and 4-6 are the left and right eye's points, then the pairs ear, mouth corner, shoulder, elbow,
  // wrist, pinky, index, thumb, hip, knee, ankle, heel and foot index, left (odd) before right.
  if (j == 0 || j >= kBodyLandmarks) return j;
  if (j <= 6) return j <= 3 ? j + 3 : j - 3;
  return j % 2 ? j + 1 : j - 1;
}

void mirror_landmark_features(const float* f, float* out) {
  for (uint32_t j = 0; j < kBodyLandmarks; ++j) {
    const float* from = f + mirror_landmark(j) * kLandmarkFeatures;
    float* to = out + j * kLandmarkFeatures;
    std::copy_n(from, kLandmarkFeatures, to);
    to[0] = -from[0];
    to[2] = -from[2];
  }
}

}  // namespace vmp::landmarks
