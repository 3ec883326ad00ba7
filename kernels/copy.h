// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>

#include "engine/device.h"
#include "engine/stream.h"

namespace kernels {

// dst = src over n floats through a shader (texel loads, vec4 stores). For plain buffer-to-buffer
// copies the transfer path (Stream::copy) is faster on lavapipe; this kernel is the building block
// for layout changes and the shader-bandwidth ceiling.
class Copy {
 public:
  struct Push {  // mirrors `Push` in shaders/copy.comp
    uint32_t n;
  };
  static_assert(sizeof(Push) == 4, "push block layout");
  static constexpr uint32_t kLocalSize = 64, kPerInvocation = 4;

  explicit Copy(engine::Device& device);
  void record(engine::Stream& s, const engine::Binding& src, const engine::Binding& dst, uint32_t n) const;

  static double bytes(uint64_t n) { return 8.0 * static_cast<double>(n); }

 private:
  engine::Device& device_;
  const engine::Pipeline& pipeline_;
};

void copy_ref(const float* src, float* dst, size_t n);

}  // namespace kernels
