// SPDX-License-Identifier: MIT
// Max pooling on NHWC4 tensors, as TFLite's MAX_POOL_2D (BlazePose's stride-2 skip connections):
// any window and stride, padding before the input (taps outside it are left out of the max).
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

struct MaxPoolShape {
  uint32_t N = 1, H = 1, W = 1, C = 1;
  uint32_t KH = 2, KW = 2, stride = 2, pad = 0, pad_end = 0;
  uint32_t Ho() const { return (H + pad + pad_end - KH) / stride + 1; }
  uint32_t Wo() const { return (W + pad + pad_end - KW) / stride + 1; }
};

struct MaxPool2dPush {  // mirrors `Push` in shaders/maxpool2d.comp
  uint32_t N, H, W, cq, Ho, Wo, KH, KW, stride, pad;
};

class MaxPool2d {
 public:
  explicit MaxPool2d(engine::Device& device);
  // x [N, H, W, round_up4(C)] -> out [N, Ho, Wo, round_up4(C)] (padding channels pooled too).
  void record(engine::Stream& s, const MaxPoolShape& shape, const engine::Binding& x, const engine::Binding& out) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};

// Reference on the same padded layout (padding channels too).
void maxpool2d_ref(const MaxPoolShape& s, const float* x, float* out);

}  // namespace kernels
