// SPDX-License-Identifier: MIT
// Bilinear resizing against its CPU reference (in double) on awkward sizes, and the reference against
// numbers PyTorch's interpolate(mode="bilinear", align_corners=False) gives.
#include <gtest/gtest.h>

#include <sstream>

#include "kernels/gemm.h"
#include "kernels/resize.h"
#include "tests/kernel_check.h"

namespace {

class ResizeTest : public vmp_test::DeviceTest {};

TEST_F(ResizeTest, MatchesTheReferenceOnAwkwardSizes) {
  struct Case {
    uint32_t N, h, w, H, W, C;
  };
  uint32_t seed = 1;
  for (const Case& c : {Case{1, 1, 1, 3, 5, 1}, Case{2, 3, 3, 7, 7, 5}, Case{1, 5, 7, 10, 14, 24}, Case{3, 7, 7, 28, 28, 8},
                        Case{1, 2, 2, 16, 16, 3}, Case{1, 9, 9, 4, 4, 6}, Case{1, 4, 6, 4, 6, 4}, Case{2, 13, 1, 26, 3, 13}}) {
    const uint32_t cp = kernels::round_up4(c.C);
    std::ostringstream name;
    name << "upsample_bilinear N=" << c.N << " " << c.h << "x" << c.w << " -> " << c.H << "x" << c.W << " C=" << c.C;
    kernels::UpsampleBilinear op(dev());
    vmp_test::OpCase oc{name.str(), {vmp_test::random_uniform(size_t(c.N) * c.h * c.w * cp, seed++)},
                        {size_t(c.N) * c.H * c.W * cp}, {}};
    EXPECT_TRUE(vmp_test::matches_reference(
        oc, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], out[0], c.N, c.h, c.w, c.H, c.W, c.C); },
        [&](const vmp_test::Tensors& in, vmp_test::Tensors& out) {
          kernels::upsample_bilinear_ref(in[0].data(), out[0].data(), c.N, c.h, c.w, c.H, c.W, c.C);
        }));
  }
}

// torch.nn.functional.interpolate(torch.tensor([[[[0., 1.], [2., 4.]]]]), size=(4, 4), mode="bilinear",
// align_corners=False): rows [0, .25, .75, 1], [.5, .8125, 1.4375, 1.75], [1.5, 1.9375, 2.8125, 3.25], [2, 2.5, 3.5, 4].
TEST(ResizeReference, AgreesWithPyTorch) {
  // One channel, padded to four: the value in channel 0, the rest zero.
  std::vector<float> x(2 * 2 * 4, 0.f), out(4 * 4 * 4, -1.f);
  const float v[4] = {0, 1, 2, 4};
  for (int i = 0; i < 4; ++i) x[i * 4] = v[i];
  kernels::upsample_bilinear_ref(x.data(), out.data(), 1, 2, 2, 4, 4, 1);
  const float want[16] = {0, .25f, .75f, 1, .5f, .8125f, 1.4375f, 1.75f, 1.5f, 1.9375f, 2.8125f, 3.25f, 2, 2.5f, 3.5f, 4};
  for (int i = 0; i < 16; ++i) EXPECT_FLOAT_EQ(out[i * 4], want[i]) << "pixel " << i;
}

}  // namespace
