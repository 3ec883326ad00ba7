// SPDX-License-Identifier: MIT
// Max pooling against its CPU reference on awkward sizes: BlazePose's 2x2 stride 2 (VALID, odd
// inputs leave the last row out), a 3x3 stride 2 window with padding before (taps outside left out
// of the max, never a zero), one pixel, channel counts that are not multiples of 4.
#include <gtest/gtest.h>

#include <sstream>

#include "kernels/gemm.h"
#include "kernels/pool.h"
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

}  // namespace
