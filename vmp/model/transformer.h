// SPDX-License-Identifier: MIT
// Transformer blocks as graph builders, with PyTorch's parameter names so a state_dict exported to
// safetensors loads as is. Post-norm, as nn.TransformerEncoderLayer with norm_first=False
// (docs/MODEL.md §3):  x = LN1(x + SA(x));  x = LN2(x + W2 gelu(W1 x + b1) + b2).
#pragma once
#include <cstdint>
#include <string>

#include "engine/graph.h"

namespace vmp {

struct EncoderLayerConfig {
  uint32_t batch = 1, tokens = 1;  // x is [batch, tokens, d_model] (batch-major; PyTorch's seq-first is a transpose)
  uint32_t d_model = 256, heads = 4, ff = 1024;
  double eps = 1e-5;
};

// Adds one encoder layer reading `x` and returns its output tensor. Weights are named
// `<prefix>.self_attn.in_proj_weight`, `.self_attn.in_proj_bias`, `.self_attn.out_proj.weight|bias`,
// `.linear1.weight|bias`, `.linear2.weight|bias`, `.norm1.weight|bias`, `.norm2.weight|bias`.
// `key_padding_mask` ([batch, tokens], > 0.5 = padded) is optional (index 0 = none).
engine::TensorId add_encoder_layer(engine::Graph& g, engine::TensorId x, const std::string& prefix,
                                   const EncoderLayerConfig& cfg, const engine::TensorId* key_padding_mask = nullptr);

}  // namespace vmp
