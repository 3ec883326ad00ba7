// SPDX-License-Identifier: MIT
// The video encoder's transformer part (spec/MODEL.md §5-6): MAED's spatial-temporal blocks in
// "parallel" mode, as graph builders with vmp/reference/model.py's parameter names.
#pragma once
#include <cstdint>
#include <string>

#include "engine/graph.h"

namespace vmp {

struct SteBlockConfig {
  uint32_t frames = 16, heads = 8, mlp_ratio = 4;
  double eps = 1e-6;
};

// x [B*T, N, C] (the frames of a clip contiguous); key_padding [B, T] (1 = a padded frame) or null.
// Weights `<prefix>.norm1.*`, `.attn.qkv.*`, `.attn.ts_attn.*`, `.attn.proj.*`, `.norm2.*`,
// `.mlp.fc1.*`, `.mlp.fc2.*` ("" prefix: the names without it).
engine::TensorId add_ste_block(engine::Graph& g, engine::TensorId x, const std::string& prefix, const SteBlockConfig& cfg,
                               const engine::TensorId* key_padding = nullptr);

}  // namespace vmp
