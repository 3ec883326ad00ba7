// SPDX-License-Identifier: MIT
// A body model's arrays as the SMPL layer takes them: plain vectors, no Vulkan, so the body-model
// readers (vmp/body) use the struct without the kernels.
#pragma once
#include <cstdint>
#include <vector>

namespace kernels {

constexpr uint32_t kSmplJoints = 24;

// SMPL-format arrays, float32, row-major, exactly as the model files hold them.
struct SmplArrays {
  uint32_t V = 0, S = 0;             // vertices, shape coefficients
  std::vector<float> v_template;     // [V, 3]
  std::vector<float> shapedirs;      // [V, 3, S]
  std::vector<float> posedirs;       // [V, 3, 207]
  std::vector<float> J_regressor;    // [24, V]
  std::vector<float> weights;        // [V, 24]
  std::vector<int32_t> parents;      // [24], parents[0] = -1, parents[i] < i
};

}  // namespace kernels
