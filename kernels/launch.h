// SPDX-License-Identifier: MIT
// What every launcher needs: its cached pipeline and a texel-alignment check.
#pragma once
#include <string>
#include <vector>

#include "engine/device.h"
#include "engine/error.h"

namespace kernels {

constexpr uint32_t kLocalSize = 64;  // one workgroup size for every elementwise kernel

// Specialization constants 0 and 1 of common.glsl: the activation code and the epilogue flags a
// pipeline is compiled for. lavapipe pays for every branch of a push-constant choice, taken or
// not; fixed per pipeline, the driver folds the unused ones away.
inline std::vector<uint32_t> epilogue_spec(uint32_t act, uint32_t flags) { return {act, flags}; }

inline const engine::Pipeline& elementwise_pipeline(engine::Device& device, const engine::SpirvBlob& blob,
                                                    std::vector<engine::BindingKind> bindings, uint32_t push_bytes,
                                                    std::vector<uint32_t> spec = {}) {
  return device.pipeline(engine::PipelineDesc{&blob, std::move(bindings), push_bytes, {kLocalSize, 1, 1}, std::move(spec)});
}

// Offsets and strides read through RGBA32F texels must be whole texels.
inline void require_quads(const char* op, std::initializer_list<uint32_t> values) {
  for (uint32_t v : values)
    if (v % 4) VMP_FAIL(std::string(op) + ": offsets, strides and channel counts must be multiples of 4");
}

inline void require_floats(const char* op, const char* what, const engine::Binding& b, uint64_t floats) {
  if (b.range < floats * 4)
    VMP_FAIL(std::string(op) + ": " + what + " holds " + std::to_string(b.range / 4) + " floats, needs " +
             std::to_string(floats));
}

// The subgroup GEMM core (gemm.comp, conv2d.comp) runs where shuffles work in compute and the
// subgroup size is fixed at one of the sizes it is compiled for.
inline bool subgroup_core_fits(const engine::Caps& c) {
  return c.has_subgroup_ops(VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_SHUFFLE_BIT) &&
         !c.subgroup_size_varies && (c.subgroup_size == 8 || c.subgroup_size == 16 || c.subgroup_size == 32);
}
inline uint32_t subgroup_rows(uint32_t sgs) { return sgs == 8 ? 16 : 32; }  // TM of each compiled variant

// How a workgroup of kLocalSize lanes is split into subgroups of TM rows x 4*SGS columns: wn side by
// side along the columns (as many as the width needs, a power of two), the rest stacked along rows;
// and the grid for rows x cols outputs.
struct SubgroupTiling {
  uint32_t wn = 1, wm = 1;
  uint32_t groups_x = 0;
  uint64_t groups_y = 0;
};
inline SubgroupTiling subgroup_tiling(uint32_t sgs, uint64_t rows, uint32_t cols) {
  SubgroupTiling t;
  const uint32_t per_wg = kLocalSize / sgs, col_tiles = (cols + 4 * sgs - 1) / (4 * sgs);
  while (t.wn * 2 <= per_wg && t.wn < col_tiles) t.wn *= 2;
  t.wm = per_wg / t.wn;
  const uint64_t tile_rows = uint64_t(t.wm) * subgroup_rows(sgs);
  t.groups_x = (cols + t.wn * 4 * sgs - 1) / (t.wn * 4 * sgs);
  t.groups_y = (rows + tile_rows - 1) / tile_rows;
  return t;
}

}  // namespace kernels
