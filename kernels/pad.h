// SPDX-License-Identifier: MIT
// Zero padding of NHWC4 tensors (TFLite's PAD): rows and columns before and after, channels before
// and after. Padding channels of the output's last quad are written as zero.
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

struct PadShape {
  uint32_t N = 1, H = 1, W = 1, C = 1;
  uint32_t top = 0, bottom = 0, left = 0, right = 0, front = 0, back = 0;  // front/back: channels
  uint32_t Ho() const { return H + top + bottom; }
  uint32_t Wo() const { return W + left + right; }
  uint32_t Co() const { return C + front + back; }
};

struct PadPush {  // mirrors `Push` in shaders/pad.comp
  uint32_t N, H, W, C, cq_in, Ho, Wo, Co, cq_out, top, left, front;
};

class Pad {
 public:
  explicit Pad(engine::Device& device);
  // x [N, H, W, round_up4(C)] -> out [N, Ho, Wo, round_up4(Co)].
  void record(engine::Stream& s, const PadShape& shape, const engine::Binding& x, const engine::Binding& out) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};

// Reference on the padded layouts (the output's padding channels zero).
void pad_ref(const PadShape& s, const float* x, float* out);

}  // namespace kernels
