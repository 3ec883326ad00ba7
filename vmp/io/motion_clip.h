// SPDX-License-Identifier: MIT
// A motion as the tools and the embedding API exchange it: SMPL parameters per frame, as AMASS stores
// them. Plain vectors, no dependencies.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace vmp {

struct MotionClip {
  uint32_t frames = 0;
  double fps = 0;
  std::vector<float> poses;  // [frames, 72]: axis-angle of SMPL's 24 joints, root first
  std::vector<float> trans;  // [frames, 3]: root translation, metres
  std::vector<float> betas;  // [10]: body shape
  std::string gender = "neutral";
};

}  // namespace vmp
