// SPDX-License-Identifier: MIT
#include "engine/spirv_interface.h"

#include <algorithm>
#include <vector>

#include "engine/error.h"

namespace engine {
namespace {

// The few opcodes, decorations and storage classes the interface needs (SPIR-V 1.x specification,
// sections 3.20, 3.7 and 3.32).
enum : uint32_t {
  kOpTypeInt = 21, kOpTypeFloat = 22, kOpTypeVector = 23, kOpTypeMatrix = 24, kOpTypeImage = 25,
  kOpTypeSampledImage = 27, kOpTypeArray = 28, kOpTypeRuntimeArray = 29, kOpTypeStruct = 30,
  kOpTypePointer = 32, kOpConstant = 43, kOpVariable = 59, kOpDecorate = 71, kOpMemberDecorate = 72,
};
enum : uint32_t { kDecBlock = 2, kDecBufferBlock = 3, kDecArrayStride = 6, kDecMatrixStride = 7, kDecBinding = 33,
                  kDecDescriptorSet = 34, kDecOffset = 35 };
enum : uint32_t { kUniformConstant = 0, kUniform = 2, kPushConstant = 9, kStorageBuffer = 12 };
constexpr uint32_t kDimBuffer = 5;

struct Module {
  std::map<uint32_t, std::vector<uint32_t>> types;  // result id -> the instruction's words (opcode first)
  std::map<uint32_t, uint32_t> constants;           // result id -> 32-bit value
  std::map<uint32_t, std::map<uint32_t, uint32_t>> decorations;  // id -> decoration -> first literal
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> member_offsets;
  struct Variable {
    uint32_t pointer_type, storage;
  };
  std::map<uint32_t, Variable> variables;
  const std::string* name = nullptr;

  const std::vector<uint32_t>& type(uint32_t id) const {
    auto it = types.find(id);
    if (it == types.end()) VMP_FAIL("SPIR-V of " + *name + ": type %" + std::to_string(id) + " is not declared");
    return it->second;
  }
  bool decorated(uint32_t id, uint32_t dec) const {
    auto it = decorations.find(id);
    return it != decorations.end() && it->second.count(dec);
  }
  uint32_t decoration(uint32_t id, uint32_t dec) const { return decorations.at(id).at(dec); }

  // Bytes a value of type `id` occupies in an explicitly laid out block.
  uint32_t size_of(uint32_t id, int depth = 0) const {
    if (depth > 16) VMP_FAIL("SPIR-V of " + *name + ": types nest too deeply");
    const auto& t = type(id);
    switch (t[0]) {
      case kOpTypeInt:
      case kOpTypeFloat: return t.at(2) / 8;
      case kOpTypeVector: return t.at(3) * size_of(t.at(2), depth + 1);
      case kOpTypeMatrix: return t.at(3) * (decorated(id, kDecMatrixStride) ? decoration(id, kDecMatrixStride) : size_of(t.at(2), depth + 1));
      case kOpTypeArray: {
        const uint32_t n = constants.count(t.at(3)) ? constants.at(t.at(3)) : 0;
        return n * (decorated(id, kDecArrayStride) ? decoration(id, kDecArrayStride) : size_of(t.at(2), depth + 1));
      }
      case kOpTypeStruct: {
        uint32_t end = 0;
        for (uint32_t m = 0; m + 2 < t.size(); ++m) {
          auto off = member_offsets.find({id, m});
          const uint32_t at = off == member_offsets.end() ? 0 : off->second;
          end = std::max(end, at + size_of(t[m + 2], depth + 1));
        }
        return end;
      }
      default: return 0;  // runtime arrays and opaque types have no fixed size
    }
  }
};

}  // namespace

SpirvInterface read_spirv_interface(const SpirvBlob& blob) {
  const std::string name = blob.name ? blob.name : "?";
  if (!blob.words || blob.word_count < 5 || blob.words[0] != 0x07230203u)
    VMP_FAIL("SPIR-V of " + name + ": not a SPIR-V module");
  Module m;
  m.name = &name;
  for (size_t at = 5; at < blob.word_count;) {
    const uint32_t count = blob.words[at] >> 16, op = blob.words[at] & 0xffffu;
    if (count == 0 || at + count > blob.word_count) VMP_FAIL("SPIR-V of " + name + ": an instruction runs past the end");
    const uint32_t* w = blob.words + at;
    switch (op) {
      case kOpTypeInt: case kOpTypeFloat: case kOpTypeVector: case kOpTypeMatrix: case kOpTypeImage:
      case kOpTypeSampledImage: case kOpTypeArray: case kOpTypeRuntimeArray: case kOpTypeStruct: case kOpTypePointer:
        if (count >= 2) m.types[w[1]] = std::vector<uint32_t>{op}, m.types[w[1]].insert(m.types[w[1]].end(), w + 1, w + count);
        break;
      case kOpConstant:
        if (count >= 4) m.constants[w[2]] = w[3];
        break;
      case kOpVariable:
        if (count >= 4) m.variables[w[2]] = {w[1], w[3]};
        break;
      case kOpDecorate:
        if (count >= 3) m.decorations[w[1]][w[2]] = count >= 4 ? w[3] : 0;
        break;
      case kOpMemberDecorate:
        if (count >= 5 && w[3] == kDecOffset) m.member_offsets[{w[1], w[2]}] = w[4];
        break;
      default: break;
    }
    at += count;
  }
  // Type words as stored: [opcode, result id, operands...].
  SpirvInterface out;
  for (const auto& [id, var] : m.variables) {
    const auto& ptr = m.type(var.pointer_type);
    if (ptr[0] != kOpTypePointer) continue;
    const uint32_t pointee = ptr.at(3);
    if (var.storage == kPushConstant) {
      out.push_bytes = std::max(out.push_bytes, m.size_of(pointee));
      continue;
    }
    if (!m.decorated(id, kDecBinding)) continue;
    if (m.decorated(id, kDecDescriptorSet) && m.decoration(id, kDecDescriptorSet) != 0) {
      out.other_sets = true;
      continue;
    }
    ShaderBinding kind = ShaderBinding::other;
    if (var.storage == kStorageBuffer || (var.storage == kUniform && m.decorated(pointee, kDecBufferBlock))) {
      kind = ShaderBinding::storage_buffer;
    } else if (var.storage == kUniformConstant) {
      const auto& t = m.type(pointee);
      if (t[0] == kOpTypeSampledImage) {
        const auto& image = m.type(t.at(2));
        if (image[0] == kOpTypeImage && image.at(3) == kDimBuffer) kind = ShaderBinding::uniform_texel_buffer;
      }
    }
    out.bindings[m.decoration(id, kDecBinding)] = kind;
  }
  return out;
}

}  // namespace engine
