// SPDX-License-Identifier: MIT
// 2-D convolution (HRNet's 1x1 and 3x3, BlazePose's 1x1, 2x2 and 3x3; stride 1 and 2) on NHWC4 tensors: [N, H, W, C] with the
// channel axis padded to a multiple of 4 (a graph tensor's natural layout), with batch-norm folded
// into the weights and bias at load time, and ReLU and a residual add fused into the same dispatch.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/device.h"
#include "engine/graph.h"
#include "engine/stream.h"
#include "kernels/gemm.h"

namespace kernels {

struct Conv2dShape {
  uint32_t N = 1, H = 1, W = 1, Cin = 1, Cout = 1;
  uint32_t KH = 3, KW = 3, stride = 1, pad = 1;
  // Zero rows and columns after the input (bottom, right); -1: as many as `pad` before it. TFLite's
  // SAME padding at stride 2 pads one less before than after (or none before and one after).
  int32_t pad_end = -1;
  uint32_t end() const { return pad_end < 0 ? pad : static_cast<uint32_t>(pad_end); }
  uint32_t Ho() const { return (H + pad + end() - KH) / stride + 1; }
  uint32_t Wo() const { return (W + pad + end() - KW) / stride + 1; }
  double flops() const { return 2.0 * N * Ho() * Wo() * Cout * Cin * KH * KW; }
};

struct Conv2dPush {  // mirrors `Push` in shaders/conv2d.comp and conv2d_simple.comp
  uint32_t N, H, W, Cp, Cin, Ho, Wo, Cout, ldb, KH, KW, stride, pad, wn, act, flags;
  float slope, gain;
};
static_assert(sizeof(Conv2dPush) == 72, "push block layout");

// PyTorch's weight [Cout, Cin, KH, KW] -> the kernel's B [KH*KW*round_up4(Cin), round_up4(Cout)].
std::vector<float> pack_conv_weight(const float* weight, const Conv2dShape& s);

struct BatchNorm {
  std::vector<float> gamma, beta, mean, var;
  float eps = 1e-5f;
};
// conv(x, W) + b followed by BN  ==  conv(x, W') + b', with W'[co] = W[co] * g/sqrt(v+eps) and
// b'[co] = (b[co] - mean) * g/sqrt(v+eps) + beta. weight is [Cout, per_out]; bias may be empty.
void fold_batchnorm(std::vector<float>& weight, std::vector<float>& bias, const BatchNorm& bn, uint32_t cout);

class Conv2d {
 public:
  // subgroup takes the narrow kernel for Cout <= 2 * subgroup size (conv2d.comp, NARROW) and a short
  // tile for layers of at most 4 or 16 output pixels; subgroup_full_width takes neither, only the
  // GEMM's own tile (for tests and measurements).
  enum class Variant { automatic, subgroup, subgroup_full_width, simple };
  explicit Conv2d(engine::Device& device, Variant variant = Variant::automatic);
  // x [N, H, W, round_up4(Cin)], packed weight, bias [Cout] (optional), residual and out
  // [N, Ho, Wo, round_up4(Cout)].
  void record(engine::Stream& s, const Conv2dShape& shape, const engine::Binding& x, const engine::Binding& weight,
              const engine::Binding* bias, const engine::Binding* residual, const engine::Binding& out,
              const Epilogue& epilogue = {}) const;
  Variant variant() const { return variant_; }

 private:
  engine::Device& device_;
  Variant variant_;
  uint32_t sgs_ = 0;
  bool narrow_ = true, short_ = true;
};

// Reference in double: x [N, H, W, Cp] (padding ignored), weight in PyTorch's layout, out
// [N, Ho, Wo, round_up4(Cout)] (only real channels written).
void conv2d_ref(const Conv2dShape& s, const float* x, const float* weight, const float* bias, const float* residual,
                float* out, const Epilogue& epilogue);

// The convolution a conv2d graph node describes (x [N, H, W, Cin], weight [Cout, Cin, KH, KW], attrs
// stride and pad); throws when the shapes do not fit together.
Conv2dShape conv2d_node_shape(const engine::Graph& g, const engine::Node& n);

}  // namespace kernels
