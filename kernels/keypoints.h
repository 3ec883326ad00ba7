// SPDX-License-Identifier: MIT
// Heatmaps -> 2-D joints by soft-argmax (vmp/reference/model.py soft_argmax), optionally laid out as the
// keypoint lifter reads them: joints 1.. relative to joint 0, joint 0 last (model.KeypointVideoEncoder).
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

struct HeatmapKeypointsPush {
  uint32_t F, H, W, J, Jp, ldo, relative;
  float beta;
};
// maps [F, H, W, round_up4(J)] (NHWC4) -> out [F, ldo] (ldo >= 2J, a multiple of 4; only the first 2J
// columns written): (x, y) per joint in crop coordinates [-1, 1].
class HeatmapKeypoints {
 public:
  explicit HeatmapKeypoints(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& maps, const engine::Binding& out, uint32_t F, uint32_t H,
              uint32_t W, uint32_t J, float beta, bool relative, uint32_t ldo = 0) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
// Reference in double, same layouts.
void heatmap_keypoints_ref(const float* maps, float* out, uint32_t F, uint32_t H, uint32_t W, uint32_t J, float beta,
                           bool relative, uint32_t ldo = 0);

}  // namespace kernels
