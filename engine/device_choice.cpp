// SPDX-License-Identifier: MIT
// The devices vmp can run on and the choice among them (VMP_DEVICE / --device, else discrete >
// integrated > virtual > CPU).
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

#include "engine/device_setup.h"
#include "engine/vk_check.h"

namespace engine {
namespace setup {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<Found> enumerate(VkInstance instance) {
  uint32_t n = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> pds(n);
  if (n) VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, pds.data()));
  std::vector<Found> out;
  for (VkPhysicalDevice pd : pds) {
    Caps c = query_caps(pd);
    if (c.api_version < VK_API_VERSION_1_1) continue;
    // The same GPU can appear once per installed driver; keep the first (llama.cpp PR #7582).
    bool dup = std::any_of(out.begin(), out.end(), [&](const Found& f) {
      return std::memcmp(f.info.caps.uuid, c.uuid, VK_UUID_SIZE) == 0 && f.info.caps.device_id == c.device_id;
    });
    if (dup) continue;
    out.push_back(Found{pd, DeviceInfo{static_cast<uint32_t>(out.size()), std::move(c)}});
  }
  return out;
}

std::vector<DeviceInfo> infos(const std::vector<Found>& found) {
  std::vector<DeviceInfo> out;
  for (auto& f : found) out.push_back(f.info);
  return out;
}

std::string device_list_text(const std::vector<DeviceInfo>& devices) {
  std::string s;
  for (auto& d : devices)
    s += "\n  " + std::to_string(d.index) + ": " + d.caps.name + " (" + device_type_name(d.caps.type) + ")";
  return s.empty() ? std::string(" (none)") : s;
}

}  // namespace setup

using setup::create_instance;
using setup::device_list_text;
using setup::enumerate;
using setup::infos;
using setup::lower;

uint32_t choose_device(const std::vector<DeviceInfo>& devices, const std::string& selector) {
  if (devices.empty())
    VMP_FAIL("no Vulkan device found (the driver loaded but reports no device with Vulkan 1.1)");
  if (!selector.empty()) {
    bool numeric = std::all_of(selector.begin(), selector.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
    if (numeric) {
      unsigned long idx = std::strtoul(selector.c_str(), nullptr, 10);
      if (selector.size() > 9 || idx >= devices.size())
        VMP_FAIL("device index " + selector + " is out of range; devices are:" + device_list_text(devices));
      return static_cast<uint32_t>(idx);
    }
    const std::string want = lower(selector);
    for (auto& d : devices)
      if (lower(d.caps.name).find(want) != std::string::npos) return d.index;
    VMP_FAIL("no device name contains \"" + selector + "\"; devices are:" + device_list_text(devices));
  }
  // CPU implementations are a last resort: never preferred over a real GPU (llama.cpp PR #14099).
  for (DeviceType t : {DeviceType::discrete, DeviceType::integrated, DeviceType::virtual_gpu, DeviceType::cpu,
                       DeviceType::other})
    for (auto& d : devices)
      if (d.caps.type == t) return d.index;
  return 0;
}

std::vector<DeviceInfo> Device::list() {
  VkInstance instance = create_instance(0, nullptr, nullptr);
  std::vector<DeviceInfo> out;
  try {
    out = infos(enumerate(instance));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

}  // namespace engine
