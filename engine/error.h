// SPDX-License-Identifier: MIT
// One error policy for the whole library: failures throw engine::Error, which says what failed, where,
// and (for Vulkan calls) the VkResult by name. Nothing in the library calls exit(). This header needs
// no Vulkan headers, so the file readers (vmp/io) and their fuzzers throw the same Error without
// Vulkan; engine/vk_check.h adds the checks of Vulkan calls.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>

namespace engine {

class Error : public std::runtime_error {
 public:
  // vk_result: the failing Vulkan call's VkResult as its integer value; 0 (VK_SUCCESS) for failures
  // that are not Vulkan's.
  Error(std::string what, std::string where, int32_t vk_result = 0);
  const std::string& where() const { return where_; }
  int32_t vk_result() const { return vk_result_; }
  // True for VK_ERROR_DEVICE_LOST: the device is unusable and must be recreated.
  bool device_lost() const;
  // True for VK_ERROR_OUT_OF_DEVICE_MEMORY and VK_ERROR_OUT_OF_HOST_MEMORY.
  bool out_of_memory() const;

 private:
  std::string where_;
  int32_t vk_result_;
};

// "file.cpp:42" from __FILE__ and __LINE__ (the file's base name), for Error's `where`.
std::string where_text(const char* file, int line);

[[noreturn]] void fail(const std::string& what, const char* file, int line);

}  // namespace engine

#define VMP_FAIL(msg) ::engine::fail((msg), __FILE__, __LINE__)
#define VMP_REQUIRE(cond, msg)           \
  do {                                   \
    if (!(cond)) VMP_FAIL(msg);          \
  } while (0)
