// SPDX-License-Identifier: MIT
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

struct SoftmaxPush {  // mirrors `Push` in shaders/softmax.comp
  uint32_t rows, L, ld, rows_per_batch, ldm, has_mask;
  float scale;
};
static_assert(sizeof(SoftmaxPush) == 28, "push block layout");

// Row softmax over L columns of rows with stride ld (a multiple of 4), optionally ignoring the keys a
// key-padding mask marks (mask[b, j] > 0.5 with b = row / rows_per_batch; mask rows of stride ldm).
// x and out may be the same range. Columns L..ld-1 of out are zeroed. A fully masked row is NaN.
class Softmax {
 public:
  explicit Softmax(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t rows, uint32_t L,
              uint32_t ld, float scale = 1.f, const engine::Binding* mask = nullptr, uint32_t rows_per_batch = 1,
              uint32_t ldm = 0) const;
  static double bytes(uint32_t rows, uint32_t ld) { return 2.0 * 4.0 * rows * ld; }

 private:
  engine::Device& device_;
};

void softmax_ref(const float* x, float* out, uint32_t rows, uint32_t L, uint32_t ld, float scale, const float* mask,
                 uint32_t rows_per_batch, uint32_t ldm);

}  // namespace kernels
