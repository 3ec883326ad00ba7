// SPDX-License-Identifier: MIT
// The ops around the HRNet convolutions, all on NHWC4 tensors ([N, H, W, C], channels padded to 4):
// nearest upsample + add (fuse layers), adaptive average pooling, layout conversion to and from
// PyTorch's NCHW, and the uint8 BGR frame -> normalised float input path.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/device.h"
#include "engine/stream.h"
#include "kernels/gemm.h"

namespace kernels {

struct UpsampleAddPush {
  uint32_t N, H, W, cq, factor, act;
};
// out = act(a + nearest_upsample(b, factor)); a and out [N, H, W, C], b [N, H/factor, W/factor, C].
class UpsampleAdd {
 public:
  explicit UpsampleAdd(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& a, const engine::Binding& b, const engine::Binding& out,
              uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t factor, Activation act = Activation::none) const;

 private:
  engine::Device& device_;
};
void upsample_add_ref(const float* a, const float* b, float* out, uint32_t N, uint32_t H, uint32_t W, uint32_t C,
                      uint32_t factor, Activation act);

struct AvgPoolPush {
  uint32_t N, H, W, cq, Ho, Wo;
};
// torch.nn.AdaptiveAvgPool2d((Ho, Wo)) on [N, H, W, C] -> [N, Ho, Wo, C]; (1, 1) is global pooling.
class AdaptiveAvgPool {
 public:
  explicit AdaptiveAvgPool(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t N, uint32_t H,
              uint32_t W, uint32_t C, uint32_t Ho, uint32_t Wo) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
void adaptive_avgpool_ref(const float* x, float* out, uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t Ho,
                          uint32_t Wo);

struct LayoutPush {
  uint32_t N, C, H, W, Cp, to_nhwc4;
};
// NCHW [N, C, H, W] <-> NHWC4 [N, H, W, round_up4(C)] (padding written as 0).
class LayoutConvert {
 public:
  explicit LayoutConvert(engine::Device& device);
  void to_nhwc4(engine::Stream& s, const engine::Binding& nchw, const engine::Binding& nhwc4, uint32_t N, uint32_t C,
                uint32_t H, uint32_t W) const;
  void to_nchw(engine::Stream& s, const engine::Binding& nhwc4, const engine::Binding& nchw, uint32_t N, uint32_t C,
               uint32_t H, uint32_t W) const;

 private:
  void record(engine::Stream& s, const engine::Binding& in, const engine::Binding& out, const LayoutPush& p) const;
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
void nchw_to_nhwc4_ref(const float* x, float* out, uint32_t N, uint32_t C, uint32_t H, uint32_t W);

struct ImagePush {
  uint32_t pixels;
};
// N frames of uint8 BGR [N, H, W, 3] -> [N, H, W, 4] floats: RGB, (v/255 - mean) / std with ImageNet's
// mean (0.485, 0.456, 0.406) and std (0.229, 0.224, 0.225), channel 3 zero.
class ImageToTensor {
 public:
  explicit ImageToTensor(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& bytes, const engine::Binding& out, uint32_t pixels) const;

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};
void image_to_tensor_ref(const uint8_t* bgr, float* out, uint32_t pixels);

}  // namespace kernels
