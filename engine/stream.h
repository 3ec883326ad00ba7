// SPDX-License-Identifier: MIT
// Records dispatches, barriers and copies into one command buffer and submits it with a fence.
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <initializer_list>
#include <type_traits>
#include <vector>

#include "engine/buffer.h"
#include "engine/pipeline.h"

namespace engine {

class Device;

struct Groups {
  uint32_t x = 1, y = 1, z = 1;
};

class Stream {
 public:
  // max_timestamps > 0 creates a timestamp query pool of that size (when the device supports it).
  explicit Stream(Device& device, uint32_t max_timestamps = 0);
  ~Stream();
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;

  // The one dispatch helper. On every call it checks the binding count and push-constant size
  // against the pipeline, each binding's range against its buffer and the device limits
  // (maxStorageBufferRange, maxTexelBufferElements, offset alignment), and the group counts against
  // maxComputeWorkGroupCount. Violations throw engine::Error naming the pipeline and the binding.
  void dispatch(const Pipeline& p, const std::vector<Binding>& bindings, const void* push,
                uint32_t push_bytes, Groups groups);
  template <class Push>
  void dispatch(const Pipeline& p, const std::vector<Binding>& bindings, const Push& push, Groups groups) {
    static_assert(std::is_trivially_copyable<Push>::value, "push constants must be a plain struct");
    static_assert(sizeof(Push) <= 128, "push constants must fit the 128 bytes every device offers");
    dispatch(p, bindings, &push, sizeof(Push), groups);
  }

  // Full compute/transfer memory barrier: everything written before is visible to everything after.
  void barrier();
  void copy(const Binding& src, const Binding& dst);
  // Fills a range with a 32-bit pattern (range rounded down to whole words).
  void fill(const Binding& dst, uint32_t pattern);

  // Writes a GPU timestamp once all previously recorded work is done; returns its slot.
  uint32_t timestamp();
  // Milliseconds between two timestamp slots of the last completed submission.
  double elapsed_ms(uint32_t from, uint32_t to) const;

  // Ends recording (first call only) and runs the command buffer; blocks until done. Calling it again
  // re-runs the same recording.
  void submit_and_wait();
  // Discards the recording and starts a new one.
  void reset();

  uint32_t dispatch_count() const { return dispatches_; }

 private:
  void begin();
  VkDescriptorSet allocate_set(const Pipeline& p);

  Device& device_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  uint32_t max_timestamps_ = 0, timestamps_used_ = 0;
  std::vector<uint64_t> timestamp_values_;
  std::vector<VkDescriptorPool> descriptor_pools_;
  size_t current_pool_ = 0;
  bool recording_ = false;
  uint32_t dispatches_ = 0;
};

// Groups for `n` items of `per_group` each along one axis. When the count passes
// maxComputeWorkGroupCount[0] it is folded into x * y; shaders recover the linear group with
// common.glsl's vmp_group_index() and skip indices past the end.
Groups grid_1d(const Device& device, uint64_t n, uint32_t per_group);

}  // namespace engine
