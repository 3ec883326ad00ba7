// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "kernels/image.h"
#include "tests/kernel_check.h"

namespace {

using vmp_test::Tensors;
class ImageOpsTest : public vmp_test::DeviceTest {};

TEST_F(ImageOpsTest, UpsampleAddAllFactors) {
  kernels::UpsampleAdd op(dev());
  uint32_t seed = 1;
  for (uint32_t f : {1u, 2u, 4u, 8u})
    for (uint32_t C : {3u, 32u}) {
      const uint32_t N = 2, H = 8 * 3, W = 8 * 2, cp = kernels::round_up4(C);
      const size_t n_a = size_t(N) * H * W * cp, n_b = n_a / (f * f);
      vmp_test::OpCase c{"upsample_add f=" + std::to_string(f) + " C=" + std::to_string(C),
                         {vmp_test::random_uniform(n_a, seed++), vmp_test::random_uniform(n_b, seed++)}, {n_a}, {}};
      auto r = vmp_test::matches_reference(
          c,
          [&](engine::Stream& s, const auto& in, const auto& out) {
            op.record(s, in[0], in[1], out[0], N, H, W, C, f, kernels::Activation::relu);
          },
          [&](const Tensors& in, Tensors& out) {
            kernels::upsample_add_ref(in[0].data(), in[1].data(), out[0].data(), N, H, W, C, f, kernels::Activation::relu);
          });
      EXPECT_TRUE(r);
    }
}

TEST_F(ImageOpsTest, AdaptiveAveragePoolToSevenAndGlobal) {
  kernels::AdaptiveAvgPool op(dev());
  struct Case {
    uint32_t H, W, Ho, Wo;
  };
  uint32_t seed = 10;
  // HRNet levels to 7x7 (28, 14, 7), uneven windows (13x9 -> 7x7, 5 -> 7 upsamples), global pooling.
  for (const Case& k : {Case{28, 28, 7, 7}, Case{14, 14, 7, 7}, Case{7, 7, 7, 7}, Case{13, 9, 7, 7}, Case{5, 3, 7, 7},
                        Case{7, 7, 1, 1}, Case{1, 1, 1, 1}}) {
    const uint32_t N = 3, C = 36, cp = kernels::round_up4(C);
    vmp_test::OpCase c{"avgpool " + std::to_string(k.H) + "x" + std::to_string(k.W) + "->" + std::to_string(k.Ho) + "x" +
                           std::to_string(k.Wo),
                       {vmp_test::random_uniform(size_t(N) * k.H * k.W * cp, seed++)},
                       {size_t(N) * k.Ho * k.Wo * cp},
                       {}};
    auto r = vmp_test::matches_reference(
        c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], out[0], N, k.H, k.W, C, k.Ho, k.Wo); },
        [&](const Tensors& in, Tensors& out) {
          kernels::adaptive_avgpool_ref(in[0].data(), out[0].data(), N, k.H, k.W, C, k.Ho, k.Wo);
        });
    EXPECT_TRUE(r);
  }
}

TEST_F(ImageOpsTest, LayoutRoundTripNchwNhwc4) {
  kernels::LayoutConvert op(dev());
  for (uint32_t C : {1u, 3u, 4u, 37u}) {
    const uint32_t N = 2, H = 5, W = 7;
    auto x = vmp_test::random_uniform(size_t(N) * C * H * W, C);
    vmp_test::OpCase to{"NCHW->NHWC4 C=" + std::to_string(C), {x}, {size_t(N) * H * W * kernels::round_up4(C)}, {0, 0, 0}};
    auto r = vmp_test::matches_reference(
        to, [&](engine::Stream& s, const auto& in, const auto& out) { op.to_nhwc4(s, in[0], out[0], N, C, H, W); },
        [&](const Tensors& in, Tensors& out) { kernels::nchw_to_nhwc4_ref(in[0].data(), out[0].data(), N, C, H, W); });
    EXPECT_TRUE(r);
    std::vector<float> packed(size_t(N) * H * W * kernels::round_up4(C));
    kernels::nchw_to_nhwc4_ref(x.data(), packed.data(), N, C, H, W);
    vmp_test::OpCase back{"NHWC4->NCHW C=" + std::to_string(C), {packed}, {x.size()}, {0, 0, 0}};
    auto r2 = vmp_test::matches_reference(
        back, [&](engine::Stream& s, const auto& in, const auto& out) { op.to_nchw(s, in[0], out[0], N, C, H, W); },
        [&](const Tensors&, Tensors& out) { out[0] = x; });
    EXPECT_TRUE(r2);
  }
}

TEST_F(ImageOpsTest, BgrFramesToNormalisedRgb) {
  kernels::ImageToTensor op(dev());
  for (uint32_t pixels : {1u, 3u, 224u * 224u * 2u + 5u}) {
    std::mt19937 rng(pixels);
    std::vector<uint8_t> bgr(size_t(pixels) * 3);
    for (auto& b : bgr) b = uint8_t(rng());
    // The byte image travels as floats through the helper: reinterpret it.
    std::vector<float> packed((bgr.size() + 3) / 4, 0.f);
    std::memcpy(packed.data(), bgr.data(), bgr.size());
    vmp_test::OpCase c{"image pixels=" + std::to_string(pixels), {packed}, {size_t(pixels) * 4}, {}};
    auto r = vmp_test::matches_reference(
        c, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], out[0], pixels); },
        [&](const Tensors&, Tensors& out) { kernels::image_to_tensor_ref(bgr.data(), out[0].data(), pixels); });
    EXPECT_TRUE(r);
  }
}

}  // namespace
