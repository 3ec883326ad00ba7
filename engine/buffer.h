// SPDX-License-Identifier: MIT
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace engine {

class Device;
class Buffer;

enum class MemoryKind {
  device,  // device-local: what kernels read and write
  host,    // host-visible and coherent, persistently mapped: staging and read-back
};

// A byte range of a buffer handed to a kernel. Whether it is bound as a storage buffer or as a
// uniform texel buffer is the pipeline's choice (see PipelineDesc::bindings).
struct Binding {
  const Buffer* buffer = nullptr;
  VkDeviceSize offset = 0;
  VkDeviceSize range = 0;
};

// The smallest size >= bytes (in 16-byte units) that llvmpipe binds as a texel view without a
// shader-variant switch (see Stream::dispatch): bits 8..15 of the byte size must not all be zero.
// Planned tensors are given this size so their views never reach into a neighbour's bytes.
inline VkDeviceSize texel_friendly_bytes(VkDeviceSize bytes) {
  VkDeviceSize b = (bytes + 15) & ~VkDeviceSize(15);
  if (((b >> 8) & 0xFF) == 0) b += 256;
  return b;
}

// One VkBuffer with its own memory. Allocations are rounded up to 16 bytes so that any tensor can
// also be read as RGBA32F texels, plus a little slack (capacity()); size() is what was asked for.
class Buffer {
 public:
  static constexpr VkDeviceSize kTexelViewSlack = 256;

  Buffer() = default;
  Buffer(Device& device, VkDeviceSize bytes, MemoryKind kind = MemoryKind::device,
         std::string label = "buffer");
  ~Buffer();
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer vk() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  VkDeviceSize capacity() const { return capacity_; }
  MemoryKind kind() const { return kind_; }
  const std::string& label() const { return label_; }
  void* mapped() const { return mapped_; }  // host buffers only

  Binding all() const { return Binding{this, 0, size_}; }
  Binding range(VkDeviceSize offset, VkDeviceSize bytes) const { return Binding{this, offset, bytes}; }

  // A texel view of [offset, offset + range), created on first use and kept with the buffer.
  VkBufferView texel_view(VkFormat format, VkDeviceSize offset, VkDeviceSize range) const;

 private:
  void release();
  Device* device_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0, capacity_ = 0, reserved_ = 0;
  MemoryKind kind_ = MemoryKind::device;
  std::string label_;
  void* mapped_ = nullptr;
  mutable std::mutex views_mutex_;
  mutable std::map<std::tuple<int, VkDeviceSize, VkDeviceSize>, VkBufferView> views_;
};

}  // namespace engine
