// SPDX-License-Identifier: MIT
// The motion VAE's graphs (docs/MODEL.md §3-4, vmp/reference/model.py), with the reference's
// parameter names. Sequences are batch-major [B, T, C].
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/graph.h"

namespace vmp {

struct MotionConfig {
  uint32_t features = 157, d_model = 256, heads = 4, ff = 1024, layers = 8, mapping_layers = 8;
  double mapping_lr = 0.01;
  double eps = 1e-5;
  uint32_t frames = 16;  // the clip length the prior was trained on: the tools' default window
  // From the JSON a safetensors file carries in __metadata__["config"] (keys as in model.py);
  // missing keys keep these defaults (the base config), unknown ones are ignored.
  static MotionConfig from_json(const std::string& json);
  std::string to_json() const;  // what from_json reads back
  static MotionConfig base() { return {}; }
  static MotionConfig tiny();  // vmp/reference/model.py TINY
};

struct MotionEncoderOutputs {
  engine::TensorId mu, logvar;  // [B, 1, d_model]
};

// x [B, T, features]; key_padding [B, T + 2] (1 = ignored: the two tokens are 0, padded frames 1).
MotionEncoderOutputs add_motion_encoder(engine::Graph& g, engine::TensorId x, engine::TensorId key_padding,
                                        const MotionConfig& cfg);

struct MotionGeneratorOutputs {
  engine::TensorId w;    // [B, d_model]
  engine::TensorId raw;  // [B, T, features], before finish_motion()
};

// z [B, d_model]; key_padding [B, T] (1 = a padded frame). The mapping network, T time queries and the
// AdaIN decoder layers (docs/MODEL.md §4.3, names as vmp/reference/model.py's MotionGenerator).
MotionGeneratorOutputs add_motion_generator(engine::Graph& g, engine::TensorId z, engine::TensorId key_padding,
                                            const MotionConfig& cfg);

// The generator's last step, on the host as in model.finish_motion: padded frames zeroed, every valid
// frame given its clip's mean betas (the last `betas` features). raw [B, T, F], valid [B, T] (1 = real).
std::vector<float> finish_motion(const std::vector<float>& raw, const std::vector<float>& valid, uint32_t B, uint32_t T,
                                 uint32_t F, uint32_t betas = 10);

}  // namespace vmp
