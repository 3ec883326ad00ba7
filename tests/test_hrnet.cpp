// SPDX-License-Identifier: MIT
// The HRNet graph (vmp::add_hrnet: conv2d with folded BN, fused ReLU/residual, fuse layers, the
// head) against the PyTorch reference vmp/reference/hrnet.py on the same weights.
#include <gtest/gtest.h>

#include <cstdio>

#include "engine/executor.h"
#include "engine/safetensors.h"
#include "kernels/ops.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/hrnet.h"

namespace {

class HrnetTest : public vmp_test::DeviceTest {};

TEST_F(HrnetTest, SmallHrnetMatchesPyTorch) {
  VMP_TORCH_GOLDEN(path, "hrnet_small");
  engine::SafetensorsFile golden(path);
  vmp::HrnetConfig cfg;
  cfg.batch = 2;
  cfg.height = cfg.width_px = 64;
  cfg.width = 8;
  cfg.head = {8, 16, 32, 64};
  engine::Graph g;
  engine::TensorId images = g.input("images", {cfg.batch, cfg.height, cfg.width_px, 3});
  vmp::HrnetFeatures f = vmp::add_hrnet(g, images, cfg);
  for (engine::TensorId t : {f.f8, f.f16, f.f32}) g.mark_output(t);
  engine::Executor ex(dev(), g, vmp_test::ops(), engine::safetensors_weights(golden));
  ex.set_input("images", golden.read_f32("images"));
  ex.run();
  vmp_test::Tol tol;
  tol.abs = tol.rel = 2e-4;  // ~80 convolutions deep, BN folded
  tol.nmse = 1e-9;
  EXPECT_TRUE(vmp_test::compare(ex.output(g.desc(f.f8).name), golden.read_f32("f8"), tol, "f8"));
  EXPECT_TRUE(vmp_test::compare(ex.output(g.desc(f.f16).name), golden.read_f32("f16"), tol, "f16"));
  EXPECT_TRUE(vmp_test::compare(ex.output(g.desc(f.f32).name), golden.read_f32("f32"), tol, "f32"));
  std::printf("hrnet small: %zu nodes, activations peak %.2f MiB planned vs %.2f MiB unplanned, %u barriers\n",
              g.nodes().size(), ex.plan().peak / 1048576.0, ex.plan().total / 1048576.0, ex.barriers());
  std::remove(path.c_str());
}

TEST(HrnetConfig, FlopsMatchTheReferenceCount) {
  // Forward hooks on every Conv2d of vmp/reference/hrnet.py at 1x3x224x224 count 8.816 GMAC (the
  // README of the public model quotes 8.31 "GFLOPs" for the whole cls net; its counting tool differs).
  vmp::HrnetConfig cfg;
  const double gmac = cfg.flops() / 2e9;
  EXPECT_NEAR(gmac, 8.816, 0.005);
}

}  // namespace
