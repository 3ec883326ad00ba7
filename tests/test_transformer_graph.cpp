// SPDX-License-Identifier: MIT
// The encoder layer built by vmp::add_encoder_layer, run by the executor with weights read from a
// safetensors file, against PyTorch's nn.TransformerEncoderLayer on the same weights and inputs.
#include <gtest/gtest.h>

#include <cstdlib>

#include "engine/executor.h"
#include "engine/safetensors.h"
#include "kernels/ops.h"
#include "tests/kernel_check.h"
#include "tests/torch_golden.h"
#include "vmp/model/transformer.h"

namespace {

class TransformerGraphTest : public vmp_test::DeviceTest {};

TEST_F(TransformerGraphTest, EncoderLayerMatchesPyTorch) {
  VMP_TORCH_GOLDEN(path, "encoder_layer");
  engine::SafetensorsFile golden(path);
  vmp::EncoderLayerConfig cfg;
  cfg.batch = std::stoi(golden.metadata().at("batch"));
  cfg.tokens = std::stoi(golden.metadata().at("tokens"));
  cfg.d_model = std::stoi(golden.metadata().at("d_model"));
  cfg.heads = std::stoi(golden.metadata().at("heads"));
  cfg.ff = std::stoi(golden.metadata().at("ff"));

  engine::Graph g;
  engine::TensorId x = g.input("x", {cfg.batch, cfg.tokens, cfg.d_model});
  engine::TensorId mask = g.input("key_padding_mask", {cfg.batch, cfg.tokens});
  engine::TensorId y = vmp::add_encoder_layer(g, x, "layer", cfg, &mask);
  g.mark_output(y);
  engine::Executor ex(dev(), g, vmp_test::ops(), engine::safetensors_weights(golden));
  ex.set_input("x", golden.read_f32("x"));
  ex.set_input("key_padding_mask", golden.read_f32("key_padding_mask"));
  ex.run();
  vmp_test::Tol tol;
  tol.abs = tol.rel = 2e-5;
  EXPECT_TRUE(vmp_test::compare(ex.output(g.desc(y).name), golden.read_f32("y"), tol, "encoder layer vs PyTorch"));
  std::remove(path.c_str());
}

}  // namespace
