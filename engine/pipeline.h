// SPDX-License-Identifier: MIT
#pragma once
#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "engine/spirv.h"

namespace engine {

class Device;

enum class BindingKind {
  storage,        // storage buffer (read/write)
  texel_rgba32f,  // uniform texel buffer, one texel = 4 floats (samplerBuffer)
  texel_r32f,     // uniform texel buffer, one texel = 1 float
  texel_rgba16f,  // uniform texel buffer, one texel = 4 halfs
};
VkDeviceSize texel_bytes(BindingKind kind);  // 0 for storage
VkFormat texel_format(BindingKind kind);

// What a compute pipeline is made of. Specialization constants 0..spec.size()-1 carry fixed parameters
// (32-bit patterns: use spec_float for floats); ids 100..102 carry local_size (shaders declare
// `layout(local_size_x_id = 100, local_size_y_id = 101, local_size_z_id = 102) in;` via common.glsl).
struct PipelineDesc {
  const SpirvBlob* spirv = nullptr;
  std::vector<BindingKind> bindings;  // binding i of set 0
  uint32_t push_bytes = 0;
  std::array<uint32_t, 3> local_size{64, 1, 1};
  std::vector<uint32_t> spec;

  std::string key() const;
};

// Throws naming the pipeline when `desc` disagrees with its SPIR-V (engine/spirv_interface.h): a
// binding missing on either side or of another kind, or a push-constant size that differs.
void check_interface(const PipelineDesc& desc);

inline uint32_t spec_float(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

// A compute pipeline with its layouts. Created by Device::pipeline, which caches it and warms it up
// with one dispatch whose push constants are all zero: every shader must then do nothing (no writes),
// which common.glsl's conventions guarantee. lavapipe compiles at the first dispatch, so warming moves
// 40-170 ms of JIT per pipeline out of the first real run.
class Pipeline {
 public:
  Pipeline(Device& device, PipelineDesc desc);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  VkPipeline vk() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }
  const PipelineDesc& desc() const { return desc_; }
  const char* name() const { return desc_.spirv->name; }

 private:
  void release() noexcept;
  Device& device_;
  PipelineDesc desc_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace engine
