// SPDX-License-Identifier: MIT
// HRNet-W32 (docs/MODEL.md §6) as a graph on NHWC4 tensors, with the parameter names of the public
// HRNet classification model (and of vmp/reference/hrnet.py). Batch-norm is folded into each
// convolution when the graph is compiled.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "engine/graph.h"

namespace vmp {

struct HrnetConfig {
  uint32_t batch = 1, height = 224, width_px = 224;
  uint32_t width = 32;                          // branch widths W, 2W, 4W, 8W
  std::array<uint32_t, 4> head{32, 64, 128, 256};  // incre_modules planes (outputs are 4x)
  std::array<uint32_t, 3> modules{1, 4, 3};     // modules in stages 2, 3, 4
  std::string prefix;                           // parameter names' prefix ("backbone" in the video encoder)
  bool branches_only = false;                   // stop after stage 4 (a keypoint head reads its branches)
  // Multiply-accumulates x 2 of every convolution, for throughput figures.
  double flops() const;
};

struct HrnetFeatures {
  engine::TensorId f8, f16, f32;  // 4*head[1] @ H/8, 4*head[2] @ H/16, 4*head[3] @ H/32 (not with branches_only)
  std::array<engine::TensorId, 4> branches;  // stage 4's outputs: W @ H/4, 2W @ H/8, 4W @ H/16, 8W @ H/32
};

// `images` is [batch, height, width_px, 3] (NHWC4 storage, RGB, normalised).
HrnetFeatures add_hrnet(engine::Graph& g, engine::TensorId images, const HrnetConfig& cfg);

}  // namespace vmp
