// SPDX-License-Identifier: MIT
#include "engine/error.h"

#include <cstring>

namespace engine {
namespace {
// VkResult values (fixed by the Vulkan ABI; vk_check.cpp checks them against the headers).
constexpr int32_t kOutOfHostMemory = -1, kOutOfDeviceMemory = -2, kDeviceLost = -4;
}  // namespace

std::string where_text(const char* file, int line) {
  const char* base = std::strrchr(file, '/');
  return std::string(base ? base + 1 : file) + ":" + std::to_string(line);
}

Error::Error(std::string what, std::string where, int32_t vk_result)
    : std::runtime_error(std::move(what)), where_(std::move(where)), vk_result_(vk_result) {}

bool Error::device_lost() const { return vk_result_ == kDeviceLost; }

bool Error::out_of_memory() const { return vk_result_ == kOutOfDeviceMemory || vk_result_ == kOutOfHostMemory; }

void fail(const std::string& what, const char* file, int line) { throw Error(what, where_text(file, line)); }

}  // namespace engine
