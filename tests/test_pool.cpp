// SPDX-License-Identifier: MIT
// Zero padding (TFLite's PAD) and max pooling against their CPU references on awkward sizes. Pad:
// BlazePose heavy's appended channels (48 -> 96), rows and columns on every side, channels before
// that shift across quads. Max pool: BlazePose's 2x2 stride 2 (VALID, odd
// inputs leave the last row out), a 3x3 stride 2 window with padding before (taps outside left out
// of the max, never a zero), one pixel, channel counts that are not multiples of 4.
#include <gtest/gtest.h>

#include <sstream>
#include <tuple>

#include "kernels/gemm.h"
#include "kernels/pad.h"
#include "kernels/pool.h"
#include "kernels/relayout.h"
#include "tests/kernel_check.h"

namespace {

class PoolTest : public vmp_test::DeviceTest {};

TEST_F(PoolTest, MaxPoolMatchesTheReference) {
  struct Case {
    uint32_t N, H, W, C, K, stride, pad, pad_end;
  };
  uint32_t seed = 1;
  for (const Case& c : {Case{1, 1, 1, 1, 1, 1, 0, 0}, Case{1, 8, 8, 192, 2, 2, 0, 0}, Case{2, 7, 5, 6, 2, 2, 0, 0},
                        Case{1, 9, 13, 5, 3, 2, 1, 1}, Case{3, 4, 4, 3, 2, 2, 0, 0}}) {
    kernels::MaxPoolShape s;
    s.N = c.N, s.H = c.H, s.W = c.W, s.C = c.C, s.KH = s.KW = c.K, s.stride = c.stride, s.pad = c.pad, s.pad_end = c.pad_end;
    const uint32_t cp = kernels::round_up4(c.C);
    std::ostringstream name;
    name << "maxpool N=" << c.N << " " << c.H << "x" << c.W << " C=" << c.C << " k" << c.K << " s" << c.stride << " pad "
         << c.pad;
    // All negative: a padded tap read as zero would win and show.
    vmp_test::OpCase oc{name.str(), {vmp_test::random_uniform(size_t(c.N) * c.H * c.W * cp, seed++, -5.f, -1.f)},
                        {size_t(c.N) * s.Ho() * s.Wo() * cp}, {}};
    kernels::MaxPool2d op(dev());
    EXPECT_TRUE(vmp_test::matches_reference(
        oc, [&](engine::Stream& st, const auto& in, const auto& out) { op.record(st, s, in[0], out[0]); },
        [&](const vmp_test::Tensors& in, vmp_test::Tensors& out) { kernels::maxpool2d_ref(s, in[0].data(), out[0].data()); }));
  }
}

TEST_F(PoolTest, PadMatchesTheReference) {
  struct Case {
    uint32_t N, H, W, C, top, bottom, left, right, front, back;
  };
  uint32_t seed = 40;
  for (const Case& c : {Case{1, 32, 32, 48, 0, 0, 0, 0, 0, 48}, Case{1, 1, 1, 1, 0, 0, 0, 0, 0, 0},
                        Case{2, 5, 7, 3, 1, 2, 2, 1, 0, 6}, Case{1, 4, 3, 6, 0, 0, 0, 0, 3, 2},
                        Case{1, 3, 3, 5, 1, 1, 1, 1, 1, 0}}) {
    const kernels::PadShape s{c.N, c.H, c.W, c.C, c.top, c.bottom, c.left, c.right, c.front, c.back};
    std::ostringstream name;
    name << "pad N=" << c.N << " " << c.H << "x" << c.W << "x" << c.C << " rows " << c.top << "/" << c.bottom << " cols "
         << c.left << "/" << c.right << " channels " << c.front << "/" << c.back;
    vmp_test::OpCase oc{name.str(),
                        {vmp_test::random_uniform(size_t(c.N) * c.H * c.W * kernels::round_up4(c.C), seed++, 1.f, 2.f)},
                        {size_t(c.N) * s.Ho() * s.Wo() * kernels::round_up4(s.Co())},
                        {}};
    kernels::Pad op(dev());
    EXPECT_TRUE(vmp_test::matches_reference(
        oc, [&](engine::Stream& st, const auto& in, const auto& out) { op.record(st, s, in[0], out[0]); },
        [&](const vmp_test::Tensors& in, vmp_test::Tensors& out) { kernels::pad_ref(s, in[0].data(), out[0].data()); }));
  }
}

TEST_F(PoolTest, DepthToSpaceAndReshapeMatchTheirReferences) {
  // The detector's 7x7x1152 -> 14x14x288 at block 2; odd channel counts that straddle quads.
  struct Case {
    uint32_t N, H, W, C, b;
  };
  uint32_t seed = 60;
  for (const Case& c : {Case{1, 7, 7, 288, 2}, Case{2, 3, 5, 3, 2}, Case{1, 1, 1, 1, 1}, Case{1, 2, 3, 5, 3}}) {
    const uint32_t ci = kernels::round_up4(c.C * c.b * c.b), co = kernels::round_up4(c.C);
    vmp_test::OpCase oc{"depth_to_space " + std::to_string(c.H) + "x" + std::to_string(c.W) + "x" +
                            std::to_string(c.C * c.b * c.b) + " block " + std::to_string(c.b),
                        {vmp_test::random_uniform(size_t(c.N) * c.H * c.W * ci, seed++)},
                        {size_t(c.N) * c.H * c.b * c.W * c.b * co},
                        {}};
    kernels::DepthToSpace op(dev());
    EXPECT_TRUE(vmp_test::matches_reference(
        oc, [&](engine::Stream& st, const auto& in, const auto& out) { op.record(st, in[0], out[0], c.N, c.H, c.W, c.C, c.b); },
        [&](const vmp_test::Tensors& in, vmp_test::Tensors& out) {
          kernels::depth_to_space_ref(in[0].data(), out[0].data(), c.N, c.H, c.W, c.C, c.b);
        }));
  }
  // The detector's classifier [1, 28, 28, 2] -> [1, 1568, 1], and other changes of the last axis.
  for (auto [elements, cin, cout] : {std::tuple<uint64_t, uint32_t, uint32_t>{1568, 2, 1}, {42, 7, 6}, {60, 5, 12}, {1, 1, 1}}) {
    vmp_test::OpCase oc{"reshape " + std::to_string(elements) + " rows of " + std::to_string(cin) + " -> " + std::to_string(cout),
                        {vmp_test::random_uniform(elements / cin * kernels::round_up4(cin), seed++)},
                        {size_t(elements / cout * kernels::round_up4(cout))},
                        {}};
    kernels::Reshape op(dev());
    EXPECT_TRUE(vmp_test::matches_reference(
        oc, [&, e = elements, a = cin, b = cout](engine::Stream& st, const auto& in, const auto& out) { op.record(st, in[0], out[0], e, a, b); },
        [&, e = elements, a = cin, b = cout](const vmp_test::Tensors& in, vmp_test::Tensors& out) {
          kernels::reshape_ref(in[0].data(), out[0].data(), e, a, b);
        }));
  }
}

}  // namespace
