// SPDX-License-Identifier: MIT
// What a physical device can do (Caps), as kernels choose variants by it, and its one-line summary.
#include <algorithm>
#include <cstring>
#include <sstream>
#include <vector>

#include "engine/device_setup.h"
#include "engine/error.h"

namespace engine {
namespace {

std::string mib(uint64_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

DeviceType to_type(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return DeviceType::discrete;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return DeviceType::integrated;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return DeviceType::virtual_gpu;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return DeviceType::cpu;
    default: return DeviceType::other;
  }
}

bool texel_format_ok(VkPhysicalDevice pd, VkFormat f) {
  VkFormatProperties fp{};
  vkGetPhysicalDeviceFormatProperties(pd, f, &fp);
  return fp.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT;
}

}  // namespace

namespace setup {

Caps query_caps(VkPhysicalDevice pd) {
  Caps c;
  VkPhysicalDeviceProperties base{};
  vkGetPhysicalDeviceProperties(pd, &base);
  c.api_version = base.apiVersion;

  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceIDProperties ids{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ID_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &subgroup;
  subgroup.pNext = &ids;
  if (base.apiVersion >= VK_API_VERSION_1_2) ids.pNext = &driver;
  vkGetPhysicalDeviceProperties2(pd, &props);
  const VkPhysicalDeviceLimits& lim = props.properties.limits;

  c.name = props.properties.deviceName;
  c.type = to_type(props.properties.deviceType);
  c.vendor_id = props.properties.vendorID;
  c.device_id = props.properties.deviceID;
  std::memcpy(c.uuid, ids.deviceUUID, VK_UUID_SIZE);
  if (base.apiVersion >= VK_API_VERSION_1_2)
    c.driver = std::string(driver.driverName) + " " + driver.driverInfo;
  else
    c.driver = "driver version " + std::to_string(props.properties.driverVersion);

  c.subgroup_size = subgroup.subgroupSize;
  if (base.apiVersion >= VK_API_VERSION_1_3) {
    VkPhysicalDeviceSubgroupSizeControlProperties sizes{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_PROPERTIES};
    VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    p2.pNext = &sizes;
    vkGetPhysicalDeviceProperties2(pd, &p2);
    c.subgroup_size_varies = sizes.minSubgroupSize != sizes.maxSubgroupSize;
  }
  c.subgroup_ops = subgroup.supportedOperations;
  c.subgroups_in_compute = subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT;
  c.max_shared_memory = lim.maxComputeSharedMemorySize;
  c.max_storage_buffer_range = lim.maxStorageBufferRange;
  c.max_texel_buffer_elements = lim.maxTexelBufferElements;
  c.max_push_constants = lim.maxPushConstantsSize;
  for (int i = 0; i < 3; ++i) {
    c.max_group_count[i] = lim.maxComputeWorkGroupCount[i];
    c.max_group_size[i] = lim.maxComputeWorkGroupSize[i];
  }
  c.max_group_invocations = lim.maxComputeWorkGroupInvocations;
  c.min_storage_offset_alignment = lim.minStorageBufferOffsetAlignment;
  c.min_texel_offset_alignment = lim.minTexelBufferOffsetAlignment;
  c.timestamp_period_ns = lim.timestampPeriod;
  c.timestamps = lim.timestampComputeAndGraphics;

  VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  VkPhysicalDeviceProperties2 props_m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props_m3.pNext = &m3;
  vkGetPhysicalDeviceProperties2(pd, &props_m3);
  c.max_allocation_size = m3.maxMemoryAllocationSize;

  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  for (uint32_t i = 0; i < mem.memoryHeapCount; ++i)
    if (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      c.device_local_bytes = std::max<uint64_t>(c.device_local_bytes, mem.memoryHeaps[i].size);

  VkPhysicalDevice16BitStorageFeatures storage16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES};
  VkPhysicalDeviceShaderFloat16Int8Features f16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES};
  VkPhysicalDeviceFeatures2 feats{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  feats.pNext = &storage16;
  if (base.apiVersion >= VK_API_VERSION_1_2) storage16.pNext = &f16;
  vkGetPhysicalDeviceFeatures2(pd, &feats);
  c.storage_16bit = storage16.storageBuffer16BitAccess;
  c.fp16_arithmetic = f16.shaderFloat16;
  c.int8_arithmetic = f16.shaderInt8;

  c.texel_rgba32f = texel_format_ok(pd, VK_FORMAT_R32G32B32A32_SFLOAT);
  c.texel_rgba16f = texel_format_ok(pd, VK_FORMAT_R16G16B16A16_SFLOAT);
  c.texel_r32f = texel_format_ok(pd, VK_FORMAT_R32_SFLOAT);

  uint32_t nq = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, nullptr);
  std::vector<VkQueueFamilyProperties> qf(nq);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &nq, qf.data());
  for (auto& q : qf)
    if (q.queueFlags & VK_QUEUE_COMPUTE_BIT) {
      c.timestamp_valid_bits = q.timestampValidBits;
      break;
    }
  if (c.timestamp_valid_bits == 0) c.timestamps = false;
  return c;
}

}  // namespace setup

const char* device_type_name(DeviceType t) {
  switch (t) {
    case DeviceType::discrete: return "discrete GPU";
    case DeviceType::integrated: return "integrated GPU";
    case DeviceType::virtual_gpu: return "virtual GPU";
    case DeviceType::cpu: return "CPU";
    default: return "other";
  }
}

std::string Caps::summary() const {
  std::ostringstream s;
  s << name << " | " << driver << " | " << device_type_name(type) << " | Vulkan " << VK_API_VERSION_MAJOR(api_version)
    << "." << VK_API_VERSION_MINOR(api_version) << "." << VK_API_VERSION_PATCH(api_version)
    << " | subgroup " << subgroup_size
    << (has_subgroup_ops(VK_SUBGROUP_FEATURE_SHUFFLE_BIT) ? " (shuffle)" : " (no shuffle)")
    << " | fp16 math " << (fp16_arithmetic ? "yes" : "no") << ", 16-bit storage " << (storage_16bit ? "yes" : "no")
    << " | shared " << max_shared_memory << " B | SSBO range " << mib(max_storage_buffer_range)
    << " | texel elems " << max_texel_buffer_elements << " | push " << max_push_constants << " B"
    << " | groups " << max_group_count[0] << "x" << max_group_count[1] << "x" << max_group_count[2]
    << " | max alloc " << mib(max_allocation_size) << " | timestamps ";
  if (timestamps)
    s << timestamp_period_ns << " ns";
  else
    s << "no";
  return s.str();
}

}  // namespace engine
