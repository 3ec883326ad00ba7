// SPDX-License-Identifier: MIT
// The motion VAE's graphs (spec/MODEL.md §3-4, vmp/reference/model.py), with the reference's
// parameter names. Sequences are batch-major [B, T, C].
#pragma once
#include <cstdint>
#include <string>

#include "engine/graph.h"

namespace vmp {

struct MotionConfig {
  uint32_t features = 157, d_model = 256, heads = 4, ff = 1024, layers = 8;
  double eps = 1e-5;
  // From the JSON a safetensors file carries in __metadata__["config"] (keys as in model.py);
  // missing keys keep these defaults (the base config), unknown ones are ignored.
  static MotionConfig from_json(const std::string& json);
};

struct MotionEncoderOutputs {
  engine::TensorId mu, logvar;  // [B, 1, d_model]
};

// x [B, T, features]; key_padding [B, T + 2] (1 = ignored: the two tokens are 0, padded frames 1).
MotionEncoderOutputs add_motion_encoder(engine::Graph& g, engine::TensorId x, engine::TensorId key_padding,
                                        const MotionConfig& cfg);

}  // namespace vmp
