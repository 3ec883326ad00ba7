// SPDX-License-Identifier: MIT
// One error policy for the whole library: failures throw engine::Error, which says what failed, where,
// and (for Vulkan calls) the VkResult by name. Nothing in the library calls exit().
#pragma once
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace engine {

class Error : public std::runtime_error {
 public:
  Error(std::string what, std::string where, VkResult result = VK_SUCCESS);
  const std::string& where() const { return where_; }
  VkResult result() const { return result_; }
  // True for VK_ERROR_DEVICE_LOST: the device is unusable and must be recreated.
  bool device_lost() const { return result_ == VK_ERROR_DEVICE_LOST; }
  bool out_of_memory() const;

 private:
  std::string where_;
  VkResult result_;
};

const char* vk_result_name(VkResult r);

// Throws engine::Error for any result other than VK_SUCCESS (and VK_INCOMPLETE, which callers that
// enumerate handle themselves), with a message specific to device loss and memory exhaustion.
void vk_check(VkResult r, const char* expr, const char* file, int line);

[[noreturn]] void fail(const std::string& what, const char* file, int line);

}  // namespace engine

#define VK_CHECK(expr) ::engine::vk_check((expr), #expr, __FILE__, __LINE__)
#define VMP_FAIL(msg) ::engine::fail((msg), __FILE__, __LINE__)
#define VMP_REQUIRE(cond, msg)           \
  do {                                   \
    if (!(cond)) VMP_FAIL(msg);          \
  } while (0)
