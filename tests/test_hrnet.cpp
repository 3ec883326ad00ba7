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
#include "vmp/model/hrnet.h"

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

// The FLOPs vmp_bench reports are the reference model's: forward hooks on every Conv2d of
// vmp/reference/hrnet.py count its multiply-accumulates (W32 at 224x224: about 8.8 GMAC; the public
// model's README quotes 8.31 "GFLOPs" for the whole classification net, counted by another tool).
TEST(HrnetConfig, FlopsMatchTheReferenceCount) {
  for (auto [width, size] : {std::pair<uint32_t, uint32_t>{32, 224}, {8, 64}}) {
    VMP_TORCH_GOLDEN(path, "hrnet_macs", std::to_string(width) + " " + std::to_string(size));
    const engine::SafetensorsFile golden(path);
    const double reference_macs = golden.read_f32("macs").at(0);
    vmp::HrnetConfig cfg;
    cfg.width = width;
    cfg.head = {width, 2 * width, 4 * width, 8 * width};
    cfg.height = cfg.width_px = size;
    EXPECT_NEAR(cfg.flops() / 2, reference_macs, 1e-6 * reference_macs) << "W" << width << " at " << size;
    if (width == 32) {
      EXPECT_NEAR(reference_macs / 1e9, 8.8, 0.1);  // the size a reader expects
    }
    std::remove(path.c_str());
  }
}

}  // namespace
