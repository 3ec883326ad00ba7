// SPDX-License-Identifier: MIT
// Soft-argmax keypoints against their CPU reference (in double) on awkward sizes, both layouts, and the
// reference against what soft-argmax must give: the centre for a flat map, a cell's centre for a sharp peak.
#include <gtest/gtest.h>

#include <limits>
#include <sstream>

#include "kernels/gemm.h"
#include "kernels/keypoints.h"
#include "tests/kernel_check.h"

namespace {

class KeypointsTest : public vmp_test::DeviceTest {};

TEST_F(KeypointsTest, MatchesTheReferenceOnAwkwardSizes) {
  struct Case {
    uint32_t F, H, W, J;
    float beta;
    bool relative;
  };
  uint32_t seed = 1;
  for (const Case& c : {Case{1, 1, 1, 1, 1.f, false}, Case{3, 5, 7, 3, 20.f, false}, Case{2, 16, 16, 24, 20.f, true},
                        Case{5, 4, 9, 13, 5.f, true}, Case{1, 16, 16, 24, 80.f, false}, Case{7, 3, 2, 1, 20.f, true}}) {
    const uint32_t jp = kernels::round_up4(c.J), ldo = kernels::round_up4(2 * c.J);
    std::ostringstream name;
    name << "heatmap_keypoints F=" << c.F << " " << c.H << "x" << c.W << " J=" << c.J << " beta=" << c.beta
         << " relative=" << c.relative;
    kernels::HeatmapKeypoints op(dev());
    vmp_test::OpCase oc{name.str(), {vmp_test::random_uniform(size_t(c.F) * c.H * c.W * jp, seed++)}, {size_t(c.F) * ldo}, {}};
    oc.tol.abs = oc.tol.rel = 2e-5;  // exp of beta * (x - max): float32 against double
    EXPECT_TRUE(vmp_test::matches_reference(
        oc, [&](engine::Stream& s, const auto& in, const auto& out) { op.record(s, in[0], out[0], c.F, c.H, c.W, c.J, c.beta, c.relative); },
        [&](const vmp_test::Tensors& in, vmp_test::Tensors& out) {
          // Columns past 2J are never written: the guard's poison stays there on both sides.
          std::fill(out[0].begin(), out[0].end(), std::numeric_limits<float>::quiet_NaN());
          kernels::heatmap_keypoints_ref(in[0].data(), out[0].data(), c.F, c.H, c.W, c.J, c.beta, c.relative);
        }));
  }
}

TEST(KeypointsReference, FlatMapsGiveTheCentreAndSharpPeaksTheirCell) {
  // Two joints on a 4 x 5 grid (channels padded to 4): joint 0 flat, joint 1 peaked at cell (x 3, y 1).
  const uint32_t H = 4, W = 5;
  std::vector<float> maps(H * W * 4, 0.f), out(4, -9.f);
  maps[(1 * W + 3) * 4 + 1] = 1.f;
  kernels::heatmap_keypoints_ref(maps.data(), out.data(), 1, H, W, 2, 1000.f, false);
  EXPECT_NEAR(out[0], 0.0, 1e-6);
  EXPECT_NEAR(out[1], 0.0, 1e-6);
  EXPECT_NEAR(out[2], (3 + 0.5) / W * 2 - 1, 1e-6);
  EXPECT_NEAR(out[3], (1 + 0.5) / H * 2 - 1, 1e-6);
  // Relative: joint 1 minus joint 0 first, joint 0 last.
  kernels::heatmap_keypoints_ref(maps.data(), out.data(), 1, H, W, 2, 1000.f, true);
  EXPECT_NEAR(out[0], (3 + 0.5) / W * 2 - 1, 1e-6);
  EXPECT_NEAR(out[1], (1 + 0.5) / H * 2 - 1, 1e-6);
  EXPECT_NEAR(out[2], 0.0, 1e-6);
  EXPECT_NEAR(out[3], 0.0, 1e-6);
}

}  // namespace
