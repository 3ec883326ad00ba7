// SPDX-License-Identifier: MIT
// What every launcher needs: its cached pipeline and a texel-alignment check.
#pragma once
#include <string>
#include <vector>

#include "engine/device.h"
#include "engine/error.h"

namespace kernels {

constexpr uint32_t kLocalSize = 64;  // one workgroup size for every elementwise kernel

inline const engine::Pipeline& elementwise_pipeline(engine::Device& device, const engine::SpirvBlob& blob,
                                                    std::vector<engine::BindingKind> bindings, uint32_t push_bytes) {
  return device.pipeline(engine::PipelineDesc{&blob, std::move(bindings), push_bytes, {kLocalSize, 1, 1}, {}});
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

}  // namespace kernels
