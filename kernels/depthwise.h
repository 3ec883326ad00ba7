// SPDX-License-Identifier: MIT
// Depthwise 2-D convolution (TFLite's DEPTHWISE_CONV_2D, depth multiplier 1) on NHWC4 tensors:
// any kernel up to 5x5, any stride, padding before (top, left) and after (bottom, right) given
// apart so that TFLite's SAME and VALID both map onto it, fused bias and activation (ReLU6 in
// BlazePose). Weights are [KH, KW, C] (TFLite's [1, KH, KW, C] without the 1).
#pragma once
#include <cstdint>

#include "engine/device.h"
#include "engine/graph.h"
#include "engine/stream.h"
#include "kernels/gemm.h"

namespace kernels {

struct DepthwiseShape {
  uint32_t N = 1, H = 1, W = 1, C = 1;
  uint32_t KH = 3, KW = 3, stride = 1;
  uint32_t pad_y = 1, pad_x = 1, pad_bottom = 1, pad_right = 1;
  uint32_t Ho() const { return (H + pad_y + pad_bottom - KH) / stride + 1; }
  uint32_t Wo() const { return (W + pad_x + pad_right - KW) / stride + 1; }
  double flops() const { return 2.0 * N * Ho() * Wo() * C * KH * KW; }
};

struct DepthwiseConv2dPush {  // mirrors `Push` in shaders/depthwise_conv2d.comp
  uint32_t N, H, W, cq, C, Ho, Wo, KH, KW, stride, pad_y, pad_x, act, flags;
};
static_assert(sizeof(DepthwiseConv2dPush) == 56, "push block layout");

class DepthwiseConv2d {
 public:
  // PIX and KMAX of the general shader; the unrolled 3x3 and 5x5 variants take blocks of
  // kBlockRows x kBlockPixels outputs (ROWS and PIX, kernels/CMakeLists.txt).
  static constexpr uint32_t kPixelsPerInvocation = 4, kMaxKernel = 5;
  static constexpr uint32_t kBlockRows = 4, kBlockPixels = 4;
  static bool unrolled(const DepthwiseShape& s) {
    return s.KH == s.KW && (s.KH == 3 || s.KH == 5) && (s.stride == 1 || s.stride == 2);
  }
  explicit DepthwiseConv2d(engine::Device& device);
  // x [N, H, W, round_up4(C)], weight [KH*KW, round_up4(C)], bias [round_up4(C)] (optional),
  // out [N, Ho, Wo, round_up4(C)].
  void record(engine::Stream& s, const DepthwiseShape& shape, const engine::Binding& x, const engine::Binding& weight,
              const engine::Binding* bias, const engine::Binding& out, Activation act) const;
  static double bytes(const DepthwiseShape& s);  // the input and output once, the weights once

 private:
  // The pipeline for a shape and epilogue: an unrolled variant for 3x3 and 5x5 at stride 1 or 2, else
  // the general one.
  const engine::Pipeline& pipeline_for(const DepthwiseShape& s, const DepthwiseConv2dPush& p) const;
  engine::Device& device_;
};

// Reference in double on the padded layouts: weight [KH*KW, round_up4(C)], bias [C] or null.
void depthwise_conv2d_ref(const DepthwiseShape& s, const float* x, const float* weight, const float* bias, float* out,
                          Activation act);

}  // namespace kernels
