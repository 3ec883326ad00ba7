// SPDX-License-Identifier: MIT
// Checking Vulkan calls: a failing VkResult becomes an engine::Error that names it, with a message
// specific to device loss, memory exhaustion and a missing driver.
#pragma once
#include <vulkan/vulkan.h>

#include "engine/error.h"

namespace engine {

const char* vk_result_name(VkResult r);

// Throws engine::Error for any result other than VK_SUCCESS (and VK_INCOMPLETE, which callers that
// enumerate handle themselves), with a message specific to device loss and memory exhaustion.
void vk_check(VkResult r, const char* expr, const char* file, int line);

}  // namespace engine

#define VK_CHECK(expr) ::engine::vk_check((expr), #expr, __FILE__, __LINE__)
