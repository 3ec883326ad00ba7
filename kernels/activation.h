// SPDX-License-Identifier: MIT
#pragma once
#include "engine/device.h"
#include "engine/stream.h"
#include "kernels/gemm.h"

namespace kernels {

struct ActivationPush {  // mirrors `Push` in shaders/activation.comp
  uint32_t n, act;
  float slope, gain;
};
static_assert(sizeof(ActivationPush) == 16, "push block layout");

// out = act(x) over n floats: GELU (erf), ReLU, leaky ReLU with gain. (GEMM fuses these too.)
class ActivationOp {
 public:
  explicit ActivationOp(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t n,
              const Epilogue& act) const;
  static double bytes(uint64_t n) { return 8.0 * n; }

 private:
  engine::Device& device_;
};

void activation_ref(const float* x, float* out, size_t n, const Epilogue& act);

}  // namespace kernels
