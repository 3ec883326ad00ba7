// SPDX-License-Identifier: MIT
// The Vulkan instance and the one device vmp computes on: listing, choice, capabilities, transfers.
#pragma once
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/buffer.h"
#include "engine/pipeline.h"

namespace engine {

enum class DeviceType { discrete, integrated, virtual_gpu, cpu, other };
const char* device_type_name(DeviceType t);

// Everything kernels choose variants by, queried once when the device is opened.
struct Caps {
  std::string name;
  std::string driver;       // driver name and version info, e.g. "llvmpipe Mesa 22.3.6"
  DeviceType type = DeviceType::other;
  uint32_t api_version = 0;
  uint32_t vendor_id = 0, device_id = 0;
  uint8_t uuid[VK_UUID_SIZE] = {};

  uint32_t subgroup_size = 1;
  // The device may run compute shaders with another subgroup size than subgroup_size
  // (subgroupSizeControl with min != max, e.g. Intel); kernels built for one size must not assume it.
  bool subgroup_size_varies = false;
  VkSubgroupFeatureFlags subgroup_ops = 0;  // only meaningful when subgroups_in_compute
  bool subgroups_in_compute = false;
  bool has_subgroup_ops(VkSubgroupFeatureFlags ops) const {
    return subgroups_in_compute && (subgroup_ops & ops) == ops;
  }

  uint32_t max_shared_memory = 0;
  uint64_t max_storage_buffer_range = 0;
  uint32_t max_texel_buffer_elements = 0;
  uint32_t max_push_constants = 0;
  uint32_t max_group_count[3] = {};
  uint32_t max_group_size[3] = {};
  uint32_t max_group_invocations = 0;
  uint64_t max_allocation_size = 0;
  uint64_t min_storage_offset_alignment = 1;
  uint64_t min_texel_offset_alignment = 1;
  uint64_t device_local_bytes = 0;

  bool fp16_arithmetic = false;
  bool storage_16bit = false;          // storageBuffer16BitAccess
  bool int8_arithmetic = false;
  bool texel_rgba32f = false;          // RGBA32F usable as a uniform texel buffer
  bool texel_rgba16f = false;
  bool texel_r32f = false;

  bool timestamps = false;
  double timestamp_period_ns = 0;
  uint32_t timestamp_valid_bits = 0;

  // One line: name, driver, type, subgroup size, fp16 support and the key limits.
  std::string summary() const;
};

struct DeviceInfo {
  uint32_t index = 0;  // position in the de-duplicated list, which is what VMP_DEVICE / --device take
  Caps caps;
};

// Picks a device from the list: `selector` is an index or a case-insensitive name substring; empty
// means the default order discrete > integrated > virtual > CPU (first of each kind). Throws
// engine::Error naming the selector and listing the devices when nothing matches.
uint32_t choose_device(const std::vector<DeviceInfo>& devices, const std::string& selector);

// Faults on purpose, for testing the error paths (also from the environment when a Device opens:
// VMP_FAULT_MEMORY_LIMIT=bytes, VMP_FAULT_SUBMIT_AFTER=n).
struct FaultInjection {
  uint64_t memory_limit = 0;     // allocations past this many bytes in use fail as out-of-memory; 0: none
  int64_t fail_submit_after = -1;  // submits that succeed before every later one fails; -1: none
};

struct DeviceOptions {
  std::string selector;  // empty: VMP_DEVICE, else the default order
  // -1: from VMP_VALIDATE (unset/0 off, 1 core checks, "sync" adds synchronization validation)
  int validation = -1;
  bool log_choice = true;
};

class Device {
 public:
  explicit Device(const DeviceOptions& options = {});
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  // All Vulkan devices on this machine, de-duplicated by UUID, in enumeration order.
  static std::vector<DeviceInfo> list();

  const Caps& caps() const { return caps_; }
  VkDevice vk() const { return device_; }
  VkPhysicalDevice physical() const { return physical_; }
  VkQueue queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  uint32_t index() const { return index_; }

  // Memory type with all of `want`; throws when none exists.
  uint32_t memory_type(uint32_t type_bits, VkMemoryPropertyFlags want) const;

  // Copies through the device's reusable host-visible staging buffer; blocking.
  void upload(const Buffer& dst, VkDeviceSize offset, const void* src, VkDeviceSize bytes);
  void download(const Buffer& src, VkDeviceSize offset, void* dst, VkDeviceSize bytes);
  VkDeviceSize staging_capacity() const { return staging_ ? staging_->size() : 0; }

  // Created once per distinct description, then cached; the first call also warms it (see pipeline.h).
  const Pipeline& pipeline(const PipelineDesc& desc);

  // Bytes of Vulkan memory vmp's buffers hold now (device-local and staging).
  uint64_t allocated_bytes() const { return allocated_.load(); }
  void set_faults(const FaultInjection& f);
  // Buffer's bookkeeping: reserve() throws the out-of-memory error past an injected limit.
  void reserve_memory(uint64_t bytes, const std::string& label);
  void release_memory(uint64_t bytes) { allocated_ -= bytes; }

  // Validation-layer messages (warnings and errors) seen since the device was opened.
  uint64_t validation_messages() const { return validation_messages_.load(); }
  std::string last_validation_message() const;
  bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }

  // Runs `record` in a one-off command buffer and waits for it (transfers, warm-ups).
  template <class F>
  void run_once(F&& record) {
    std::lock_guard<std::mutex> lock(once_mutex_);
    begin_once();
    record(once_cmd_);
    end_once_and_wait();
  }

  // vkQueueSubmit + wait on the fence, serialised: the queue needs external synchronisation when
  // several streams or executors submit from different threads.
  void submit_and_wait(VkCommandBuffer cmd, VkFence fence);

  // A small buffer that every binding of a warm-up dispatch points at.
  const Buffer& dummy_buffer() const { return *dummy_; }

  // Called by the debug messenger.
  void on_validation_message(const char* message);

 private:
  void release() noexcept;
  void begin_once();
  void end_once_and_wait();
  void ensure_staging(VkDeviceSize bytes);
  void warm(const Pipeline& p);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queue_family_ = 0;
  uint32_t index_ = 0;
  Caps caps_;
  VkPhysicalDeviceMemoryProperties memory_{};

  std::mutex once_mutex_;
  std::mutex queue_mutex_;
  VkCommandPool once_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer once_cmd_ = VK_NULL_HANDLE;
  VkFence once_fence_ = VK_NULL_HANDLE;
  std::unique_ptr<Buffer> staging_;
  std::unique_ptr<Buffer> dummy_;

  std::mutex pipelines_mutex_;
  std::map<std::string, std::unique_ptr<Pipeline>> pipelines_;

  std::atomic<uint64_t> validation_messages_{0};
  std::atomic<uint64_t> allocated_{0};
  std::atomic<uint64_t> memory_limit_{0};
  std::atomic<int64_t> submits_left_{-1};
  mutable std::mutex validation_mutex_;
  std::string last_validation_message_;
};

}  // namespace engine
