// SPDX-License-Identifier: MIT
// A compute shader's interface read from its SPIR-V: what each binding of descriptor set 0 is and
// how many bytes its push-constant block holds. Pipeline creation compares it with the C++ side's
// PipelineDesc (written by hand beside each launcher), so that a binding added to a shader, a kind
// changed, or a push field added on one side only is a clear error at load time instead of a
// validation message or silently wrong data at run time.
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "engine/spirv.h"

namespace engine {

enum class ShaderBinding {
  storage_buffer,        // buffer blocks (readonly / writeonly / read-write)
  uniform_texel_buffer,  // samplerBuffer
  other,                 // uniform blocks, images, samplers: nothing vmp binds
};

struct SpirvInterface {
  std::map<uint32_t, ShaderBinding> bindings;  // set 0, by binding number
  uint32_t push_bytes = 0;                     // 0: no push-constant block
  bool other_sets = false;                     // a variable decorated with a set other than 0
};

// Throws engine::Error naming the blob for a module that is not SPIR-V or is cut short.
SpirvInterface read_spirv_interface(const SpirvBlob& blob);

}  // namespace engine
