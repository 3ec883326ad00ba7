// SPDX-License-Identifier: MIT
// The Vulkan instance: the validation layer when asked for, and its messages routed to the Device.
#include <cstdlib>
#include <cstring>
#include <vector>

#include "engine/device_setup.h"
#include "engine/driver_knobs.h"
#include "engine/log.h"
#include "engine/vk_check.h"

namespace engine {
namespace setup {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool has_layer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (auto& l : layers)
    if (!std::strcmp(l.layerName, name)) return true;
  return false;
}

bool has_instance_extension(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> ext(n);
  vkEnumerateInstanceExtensionProperties(nullptr, &n, ext.data());
  for (auto& e : ext)
    if (!std::strcmp(e.extensionName, name)) return true;
  return false;
}

VKAPI_ATTR VkBool32 VKAPI_CALL on_debug_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                VkDebugUtilsMessageTypeFlagsEXT,
                                                const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT && user)
    static_cast<Device*>(user)->on_validation_message(data->pMessage);
  return VK_FALSE;
}

}  // namespace

// 0 off, 1 core validation, 2 core + synchronization validation.
int validation_mode(int requested) {
  if (requested >= 0) return requested;
  const char* v = std::getenv("VMP_VALIDATE");
  if (!v || !*v || !std::strcmp(v, "0")) return 0;
  if (!std::strcmp(v, "sync") || !std::strcmp(v, "2")) return 2;
  return 1;
}

VkInstance create_instance(int validation, Device* user, VkDebugUtilsMessengerEXT* messenger) {
  apply_lavapipe_vector_width();  // before the loader can load lavapipe, which reads it once
  uint32_t loader_version = VK_API_VERSION_1_0;
  vkEnumerateInstanceVersion(&loader_version);
  if (loader_version < VK_API_VERSION_1_1)
    VMP_FAIL("the Vulkan loader supports only Vulkan 1.0; vmp needs 1.1 or newer");

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "vmp";
  app.pEngineName = "vmp";
  app.apiVersion = std::min<uint32_t>(loader_version, VK_API_VERSION_1_3);

  std::vector<const char*> layers, extensions;
  if (validation) {
    if (!has_layer(kValidationLayer))
      VMP_FAIL("VMP_VALIDATE is set but the Khronos validation layer is not installed "
               "(Debian: apt-get install vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    if (!has_instance_extension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME))
      VMP_FAIL("VMP_VALIDATE is set but VK_EXT_debug_utils is missing, so messages cannot be routed");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }

  VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = on_debug_message;
  dbg.pUserData = user;

  VkValidationFeatureEnableEXT sync_feature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = &sync_feature;
  if (validation == 2) dbg.pNext = &features;

  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  if (validation) ci.pNext = &dbg;  // also catches messages from vkCreateInstance itself

  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    throw Error(std::string("no Vulkan driver found: vkCreateInstance returned ") + vk_result_name(r) +
                    " (install a Vulkan driver; on a plain CPU, Debian's mesa-vulkan-drivers provides lavapipe)",
                "device.cpp", r);
  VK_CHECK(r);

  if (validation && messenger) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    dbg.pNext = nullptr;
    VK_CHECK(create(instance, &dbg, nullptr, messenger));
  }
  return instance;
}

}  // namespace setup
}  // namespace engine
