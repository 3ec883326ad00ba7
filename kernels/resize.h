// SPDX-License-Identifier: MIT
// Bilinear resizing of NHWC4 tensors ([N, H, W, C], channels padded to 4), as PyTorch's
// interpolate(mode="bilinear", align_corners=False): HRNetV2's pose head brings the coarser stage-4
// branches to the finest one's size with it (model.KeypointHead).
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

struct UpsampleBilinearPush {
  uint32_t N, h, w, H, W, cq;
};
// x [N, h, w, C] -> out [N, H, W, C], any sizes (shrinking too, though without PyTorch's antialias).
class UpsampleBilinear {
 public:
  explicit UpsampleBilinear(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t N, uint32_t h,
              uint32_t w, uint32_t H, uint32_t W, uint32_t C) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
// Reference in double, on the same padded layout (padding channels too).
void upsample_bilinear_ref(const float* x, float* out, uint32_t N, uint32_t h, uint32_t w, uint32_t H, uint32_t W,
                           uint32_t C);

}  // namespace kernels
