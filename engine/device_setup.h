// SPDX-License-Identifier: MIT
// What Device's construction is made of, one file each: the instance with the validation layer and
// its message callback (instance.cpp), what a physical device can do (caps.cpp), and the list of
// devices and the choice among them (device_choice.cpp). Internal to the engine.
#pragma once
#include <vulkan/vulkan.h>

#include <string>
#include <vector>

#include "engine/device.h"

namespace engine {
namespace setup {

// 0 off, 1 core validation, 2 core + synchronization validation; requested < 0: from VMP_VALIDATE.
int validation_mode(int requested);
// The instance, with the validation layer (and a messenger routing to `user`) when validation > 0.
VkInstance create_instance(int validation, Device* user, VkDebugUtilsMessengerEXT* messenger);

Caps query_caps(VkPhysicalDevice pd);

// Vulkan 1.1 devices, each GPU once even when two drivers list it.
struct Found {
  VkPhysicalDevice physical;
  DeviceInfo info;
};
std::vector<Found> enumerate(VkInstance instance);
std::vector<DeviceInfo> infos(const std::vector<Found>& found);
std::string device_list_text(const std::vector<DeviceInfo>& devices);
std::string lower(std::string s);

}  // namespace setup
}  // namespace engine
