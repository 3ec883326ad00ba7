// SPDX-License-Identifier: MIT
// Depthwise convolution against its CPU reference (in double): BlazePose's 3x3 and 5x5 at stride 1
// and 2 with TFLite's SAME and VALID paddings, and awkward sizes (one pixel, primes, channel counts
// that are not multiples of 4, rows that are not multiples of the four pixels an invocation owns).
#include <gtest/gtest.h>

#include <sstream>

#include "engine/error.h"
#include "kernels/depthwise.h"
#include "tests/kernel_check.h"

namespace {

class DepthwiseTest : public vmp_test::DeviceTest {};

TEST_F(DepthwiseTest, MatchesTheReferenceOnAwkwardShapes) {
  struct Case {
    uint32_t N, H, W, C, K, stride, pad, pad_end;
    kernels::Activation act;
    bool bias;
  };
  using A = kernels::Activation;
  uint32_t seed = 1;
  for (const Case& c : {Case{1, 1, 1, 1, 3, 1, 1, 1, A::none, false}, Case{2, 7, 13, 5, 3, 1, 1, 1, A::relu6, true},
                        Case{1, 11, 11, 24, 3, 2, 0, 1, A::relu6, true},  // SAME, stride 2, odd input
                        Case{1, 12, 12, 24, 3, 2, 0, 1, A::none, true},   // SAME, stride 2, even input
                        Case{1, 9, 17, 13, 5, 1, 2, 2, A::relu6, true}, Case{3, 10, 10, 7, 5, 2, 1, 2, A::none, false},
                        Case{1, 20, 20, 8, 5, 2, 2, 2, A::relu6, true},   // PAD 2 folded, then VALID stride 2
                        Case{1, 3, 5, 3, 3, 2, 0, 0, A::none, true},      // VALID
                        // Row blocks (kBlockRows) that end past the image, in every batch item.
                        Case{2, 17, 3, 9, 3, 1, 1, 1, A::relu6, true}, Case{2, 13, 6, 5, 5, 1, 2, 2, A::none, true},
                        // The general kernel (no unrolled variant): 2x2, 4x4, 3x3 at stride 3.
                        Case{2, 6, 7, 6, 2, 1, 0, 1, A::relu6, true}, Case{1, 9, 9, 5, 4, 2, 1, 2, A::none, true},
                        Case{1, 10, 11, 7, 3, 3, 1, 1, A::none, false}}) {
    kernels::DepthwiseShape s;
    s.N = c.N, s.H = c.H, s.W = c.W, s.C = c.C, s.KH = s.KW = c.K, s.stride = c.stride;
    s.pad_y = s.pad_x = c.pad, s.pad_bottom = s.pad_right = c.pad_end;
    const uint32_t cp = kernels::round_up4(c.C);
    std::ostringstream name;
    name << "depthwise N=" << c.N << " " << c.H << "x" << c.W << " C=" << c.C << " k" << c.K << " s" << c.stride
         << " pad " << c.pad << "/" << c.pad_end << " act " << int(c.act) << (c.bias ? " bias" : "");
    // Inputs large enough that ReLU6 clamps at both ends.
    vmp_test::OpCase oc{name.str(),
                        {vmp_test::random_uniform(size_t(c.N) * c.H * c.W * cp, seed++, -3.f, 3.f),
                         vmp_test::random_uniform(size_t(c.K) * c.K * cp, seed++, -1.f, 1.f),
                         vmp_test::random_uniform(cp, seed++, -1.f, 1.f)},
                        {size_t(c.N) * s.Ho() * s.Wo() * cp},
                        {}};
    kernels::DepthwiseConv2d op(dev());
    EXPECT_TRUE(vmp_test::matches_reference(
        oc,
        [&](engine::Stream& st, const auto& in, const auto& out) {
          op.record(st, s, in[0], in[1], c.bias ? &in[2] : nullptr, out[0], c.act);
        },
        [&](const vmp_test::Tensors& in, vmp_test::Tensors& out) {
          kernels::depthwise_conv2d_ref(s, in[0].data(), in[1].data(), c.bias ? in[2].data() : nullptr, out[0].data(), c.act);
        }));
  }
}

TEST_F(DepthwiseTest, RejectsKernelsLargerThanItIsBuiltFor) {
  kernels::DepthwiseShape s;
  s.H = s.W = 9, s.KH = s.KW = 7, s.pad_y = s.pad_x = s.pad_bottom = s.pad_right = 3;
  vmp_test::DeviceTensor x(std::vector<float>(9 * 9 * 4, 0.f)), w(std::vector<float>(49 * 4, 0.f));
  vmp_test::GuardedOutput out(9 * 9 * 4);
  kernels::DepthwiseConv2d op(dev());
  engine::Stream st(dev());
  EXPECT_THROW(op.record(st, s, x.binding(), w.binding(), nullptr, out.binding(), kernels::Activation::none), engine::Error);
}

}  // namespace
