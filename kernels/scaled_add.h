// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"
#include "kernels/gemm.h"

namespace kernels {

// out = act(alpha * x + beta * y), elementwise over n floats (act: none, or any kernels::Activation,
// e.g. TFLite's ADD with a fused RELU6). x and y are read as RGBA32F texels.
class ScaledAdd {
 public:
  struct Push {  // mirrors `Push` in shaders/scaled_add.comp
    uint32_t n;
    float alpha;
    float beta;
    uint32_t act;
  };
  static_assert(sizeof(Push) == 16, "push block layout");
  static constexpr uint32_t kLocalSize = 64, kPerInvocation = 4;

  explicit ScaledAdd(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& y, const engine::Binding& out,
              uint32_t n, float alpha, float beta, Activation act = Activation::none) const;

  static double flops(uint64_t n) { return 3.0 * static_cast<double>(n); }
  static double bytes(uint64_t n) { return 12.0 * static_cast<double>(n); }

 private:
  engine::Device& device_;
};

void scaled_add_ref(const float* x, const float* y, float* out, size_t n, float alpha, float beta,
                    Activation act = Activation::none);

}  // namespace kernels
