// SPDX-License-Identifier: MIT
#include "engine/vk_check.h"

namespace engine {

// error.cpp names these codes without the Vulkan headers; the Vulkan ABI fixes their values.
static_assert(VK_ERROR_OUT_OF_HOST_MEMORY == -1 && VK_ERROR_OUT_OF_DEVICE_MEMORY == -2 && VK_ERROR_DEVICE_LOST == -4,
              "VkResult codes error.cpp relies on");

const char* vk_result_name(VkResult r) {
  switch (r) {
#define VMP_CASE(x) \
  case x:           \
    return #x;
    VMP_CASE(VK_SUCCESS)
    VMP_CASE(VK_NOT_READY)
    VMP_CASE(VK_TIMEOUT)
    VMP_CASE(VK_EVENT_SET)
    VMP_CASE(VK_EVENT_RESET)
    VMP_CASE(VK_INCOMPLETE)
    VMP_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    VMP_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    VMP_CASE(VK_ERROR_INITIALIZATION_FAILED)
    VMP_CASE(VK_ERROR_DEVICE_LOST)
    VMP_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    VMP_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    VMP_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    VMP_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    VMP_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    VMP_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    VMP_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    VMP_CASE(VK_ERROR_FRAGMENTED_POOL)
    VMP_CASE(VK_ERROR_UNKNOWN)
    VMP_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    VMP_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    VMP_CASE(VK_ERROR_FRAGMENTATION)
    VMP_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    VMP_CASE(VK_PIPELINE_COMPILE_REQUIRED)
#undef VMP_CASE
    default:
      return "VK_RESULT_UNKNOWN";
  }
}

void vk_check(VkResult r, const char* expr, const char* file, int line) {
  if (r == VK_SUCCESS) return;
  std::string what;
  switch (r) {
    case VK_ERROR_DEVICE_LOST:
      what = "Vulkan device lost (the driver reset the device, usually after a fault or a dispatch "
             "that ran too long); the device must be recreated";
      break;
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
      what = "out of device memory (the model or batch does not fit this device; try a smaller batch)";
      break;
    case VK_ERROR_OUT_OF_HOST_MEMORY:
      what = "out of host memory";
      break;
    case VK_ERROR_INCOMPATIBLE_DRIVER:
      what = "no compatible Vulkan driver found (install one, e.g. Debian's mesa-vulkan-drivers for "
             "lavapipe on the CPU)";
      break;
    default:
      what = "Vulkan call failed";
  }
  what += std::string(" [") + vk_result_name(r) + " from " + expr + "]";
  throw Error(what, where_text(file, line), r);
}

}  // namespace engine
