// SPDX-License-Identifier: MIT
#include "kernels/image_ops.h"

#include "kernels/launch.h"
#include "vmp_shaders.h"

namespace kernels {

using engine::BindingKind;
constexpr BindingKind kTex = BindingKind::texel_rgba32f;

UpsampleAdd::UpsampleAdd(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::upsample_add, {kTex, kTex, BindingKind::storage}, sizeof(UpsampleAddPush))) {}

void UpsampleAdd::record(engine::Stream& s, const engine::Binding& a, const engine::Binding& b,
                         const engine::Binding& out, uint32_t N, uint32_t H, uint32_t W, uint32_t C, uint32_t factor,
                         Activation act) const {
  if (!N || !H || !W || !C || !factor || H % factor || W % factor)
    VMP_FAIL("upsample_add: sizes must be positive and divisible by the factor");
  const uint64_t quads = uint64_t(N) * H * W * (round_up4(C) / 4);
  require_floats("upsample_add", "a", a, quads * 4);
  require_floats("upsample_add", "out", out, quads * 4);
  require_floats("upsample_add", "b", b, quads * 4 / (uint64_t(factor) * factor));
  s.dispatch(pipeline_, {a, b, out}, UpsampleAddPush{N, H, W, round_up4(C) / 4, factor, static_cast<uint32_t>(act)},
             engine::grid_1d(device_, quads, kLocalSize));
}

AdaptiveAvgPool::AdaptiveAvgPool(engine::Device& d)
    : device_(d), pipeline_(elementwise_pipeline(d, shaders::avgpool, {kTex, BindingKind::storage}, sizeof(AvgPoolPush))) {}

void AdaptiveAvgPool::record(engine::Stream& s, const engine::Binding& x, const engine::Binding& out, uint32_t N,
                             uint32_t H, uint32_t W, uint32_t C, uint32_t Ho, uint32_t Wo) const {
  if (!N || !H || !W || !C || !Ho || !Wo) VMP_FAIL("avgpool: sizes must be positive");
  const uint32_t cq = round_up4(C) / 4;
  require_floats("avgpool", "x", x, uint64_t(N) * H * W * cq * 4);
  require_floats("avgpool", "out", out, uint64_t(N) * Ho * Wo * cq * 4);
  s.dispatch(pipeline_, {x, out}, AvgPoolPush{N, H, W, cq, Ho, Wo}, engine::grid_1d(device_, uint64_t(N) * Ho * Wo * cq, kLocalSize));
}

LayoutConvert::LayoutConvert(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::layout_convert, {BindingKind::texel_r32f, BindingKind::storage},
                                     sizeof(LayoutPush))) {}

void LayoutConvert::record(engine::Stream& s, const engine::Binding& in, const engine::Binding& out,
                           const LayoutPush& p) const {
  if (!p.N || !p.C || !p.H || !p.W) VMP_FAIL("layout_convert: sizes must be positive");
  const uint64_t dense = uint64_t(p.N) * p.C * p.H * p.W, padded = uint64_t(p.N) * p.Cp * p.H * p.W;
  require_floats("layout_convert", "input", in, p.to_nhwc4 ? dense : padded);
  require_floats("layout_convert", "output", out, p.to_nhwc4 ? padded : dense);
  s.dispatch(pipeline_, {in, out}, p, engine::grid_1d(device_, p.to_nhwc4 ? padded : dense, kLocalSize));
}

void LayoutConvert::to_nhwc4(engine::Stream& s, const engine::Binding& nchw, const engine::Binding& nhwc4, uint32_t N,
                             uint32_t C, uint32_t H, uint32_t W) const {
  record(s, nchw, nhwc4, LayoutPush{N, C, H, W, round_up4(C), 1});
}

void LayoutConvert::to_nchw(engine::Stream& s, const engine::Binding& nhwc4, const engine::Binding& nchw, uint32_t N,
                            uint32_t C, uint32_t H, uint32_t W) const {
  record(s, nhwc4, nchw, LayoutPush{N, C, H, W, round_up4(C), 0});
}

ImageToTensor::ImageToTensor(engine::Device& d)
    : device_(d),
      pipeline_(elementwise_pipeline(d, shaders::image_to_tensor, {BindingKind::storage, BindingKind::storage},
                                     sizeof(ImagePush))) {}

void ImageToTensor::record(engine::Stream& s, const engine::Binding& bytes, const engine::Binding& out,
                           uint32_t pixels) const {
  if (!pixels) VMP_FAIL("image_to_tensor: no pixels");
  if (bytes.range < (uint64_t(pixels) * 3 + 3) / 4 * 4) VMP_FAIL("image_to_tensor: the byte buffer is too small");
  require_floats("image_to_tensor", "out", out, uint64_t(pixels) * 4);
  s.dispatch(pipeline_, {bytes, out}, ImagePush{pixels}, engine::grid_1d(device_, pixels, kLocalSize));
}

}  // namespace kernels
