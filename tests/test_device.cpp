// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "engine/device.h"
#include "engine/driver_knobs.h"
#include "engine/error.h"
#include "tests/kernel_check.h"
#include "tests/skip.h"

namespace {

using engine::DeviceInfo;
using engine::DeviceType;

DeviceInfo fake(uint32_t index, const std::string& name, DeviceType type) {
  DeviceInfo d;
  d.index = index;
  d.caps.name = name;
  d.caps.type = type;
  return d;
}

using vmp_test::error_of;

TEST(DeviceChoice, DefaultOrderPrefersDiscreteThenIntegratedThenVirtualThenCpu) {
  std::vector<DeviceInfo> all = {fake(0, "llvmpipe", DeviceType::cpu), fake(1, "Intel UHD", DeviceType::integrated),
                                 fake(2, "virtio", DeviceType::virtual_gpu), fake(3, "RTX", DeviceType::discrete)};
  EXPECT_EQ(engine::choose_device(all, ""), 3u);
  all.pop_back();
  EXPECT_EQ(engine::choose_device(all, ""), 1u);
  all.erase(all.begin() + 1);
  EXPECT_EQ(engine::choose_device(all, ""), 2u);  // the virtual GPU keeps its own index
  all.pop_back();
  EXPECT_EQ(engine::choose_device(all, ""), 0u);
}

TEST(DeviceChoice, ByIndexAndByNameSubstring) {
  std::vector<DeviceInfo> all = {fake(0, "llvmpipe (LLVM 15)", DeviceType::cpu),
                                 fake(1, "AMD Radeon RX 7600", DeviceType::discrete)};
  EXPECT_EQ(engine::choose_device(all, "0"), 0u);
  EXPECT_EQ(engine::choose_device(all, "1"), 1u);
  EXPECT_EQ(engine::choose_device(all, "LLVMpipe"), 0u);  // case-insensitive
  EXPECT_EQ(engine::choose_device(all, "radeon"), 1u);
}

TEST(DeviceChoice, BadSelectorsGiveClearErrors) {
  std::vector<DeviceInfo> all = {fake(0, "llvmpipe", DeviceType::cpu)};
  const std::string bad_index = error_of([&] { engine::choose_device(all, "7"); });
  EXPECT_NE(bad_index.find("device index 7 is out of range"), std::string::npos) << bad_index;
  EXPECT_NE(bad_index.find("0: llvmpipe"), std::string::npos) << "the error lists the devices: " << bad_index;
  const std::string bad_name = error_of([&] { engine::choose_device(all, "geforce"); });
  EXPECT_NE(bad_name.find("no device name contains \"geforce\""), std::string::npos) << bad_name;
  const std::string none = error_of([&] { engine::choose_device({}, ""); });
  EXPECT_NE(none.find("no Vulkan device found"), std::string::npos) << none;
}

TEST(DeviceList, FindsLavapipeAndSelectsItByIndexAndName) {
  auto devices = engine::Device::list();
  ASSERT_FALSE(devices.empty());
  bool found = false;
  for (auto& d : devices) found |= d.caps.name.find("llvmpipe") != std::string::npos;
  ASSERT_TRUE(found) << "tests run on lavapipe (mesa-vulkan-drivers)";

  engine::DeviceOptions by_name;
  by_name.selector = "llvmpipe";
  by_name.validation = 0;
  by_name.log_choice = false;
  engine::Device d(by_name);
  EXPECT_NE(d.caps().name.find("llvmpipe"), std::string::npos);

  engine::DeviceOptions by_index = by_name;
  by_index.selector = std::to_string(d.index());
  engine::Device d2(by_index);
  EXPECT_EQ(d2.caps().name, d.caps().name);

  engine::DeviceOptions bad = by_name;
  bad.selector = "99";
  const std::string err = error_of([&] { engine::Device x(bad); });
  EXPECT_NE(err.find("device index 99 is out of range"), std::string::npos) << err;
}

TEST(DeviceList, VmpDeviceEnvironmentVariableSelects) {
  setenv("VMP_DEVICE", "no-such-device-xyz", 1);
  engine::DeviceOptions o;
  o.validation = 0;
  o.log_choice = false;
  const std::string err = error_of([&] { engine::Device x(o); });
  unsetenv("VMP_DEVICE");
  EXPECT_NE(err.find("no-such-device-xyz"), std::string::npos) << err;
}

TEST(DeviceList, NoDriverIsAClearError) {
  // Point the loader at a driver manifest that does not exist: what a machine without any Vulkan
  // driver looks like to vmp.
  const char* keep_icd = std::getenv("VK_ICD_FILENAMES");
  std::string saved = keep_icd ? keep_icd : "";
  setenv("VK_ICD_FILENAMES", "/nonexistent/vmp_no_driver.json", 1);
  setenv("VK_DRIVER_FILES", "/nonexistent/vmp_no_driver.json", 1);
  std::string err = error_of([] { engine::Device::list(); });
  unsetenv("VK_DRIVER_FILES");
  if (keep_icd)
    setenv("VK_ICD_FILENAMES", saved.c_str(), 1);
  else
    unsetenv("VK_ICD_FILENAMES");
  EXPECT_TRUE(err.find("no Vulkan driver found") != std::string::npos ||
              err.find("no Vulkan device found") != std::string::npos)
      << "got: '" << err << "'";
}

class CapsTest : public vmp_test::DeviceTest {};

TEST_F(CapsTest, LavapipeCapsAreQueried) {
  const engine::Caps& c = dev().caps();
  EXPECT_GE(c.subgroup_size, 1u);
  EXPECT_GT(c.max_storage_buffer_range, 0u);
  EXPECT_GT(c.max_texel_buffer_elements, 0u);
  EXPECT_GE(c.max_push_constants, 128u);
  EXPECT_GT(c.max_group_count[0], 0u);
  EXPECT_GT(c.max_allocation_size, 0u);
  EXPECT_FALSE(c.summary().empty());
  if (c.type == DeviceType::cpu && c.name.find("llvmpipe") != std::string::npos) {
    EXPECT_TRUE(c.texel_rgba32f);  // the read path every kernel takes on lavapipe (docs/LAVAPIPE.md §3)
  }
}

TEST(VectorWidth, VmpChoosesOnlyWhatTheUserLeftUnset) {
  const engine::VectorWidthChoice avx512 = engine::choose_lavapipe_vector_width(nullptr, true);
  EXPECT_EQ(avx512.value, "512");
  EXPECT_TRUE(avx512.set_by_vmp);
  EXPECT_NE(avx512.why.find("=256"), std::string::npos) << "the log line says how to undo it: " << avx512.why;
  const engine::VectorWidthChoice plain = engine::choose_lavapipe_vector_width(nullptr, false);
  EXPECT_EQ(plain.value, "");
  EXPECT_FALSE(plain.set_by_vmp);
  for (const char* user : {"256", "128", "512", ""}) {
    const engine::VectorWidthChoice kept = engine::choose_lavapipe_vector_width(user, true);
    EXPECT_EQ(kept.value, user);
    EXPECT_FALSE(kept.set_by_vmp);
  }
}

TEST_F(CapsTest, LavapipeRunsAtTheChosenVectorWidth) {
  const engine::Caps& c = dev().caps();
  if (c.name.find("llvmpipe") == std::string::npos) VMP_SKIP("device", "not lavapipe: " + c.name);
  const engine::VectorWidthChoice& choice = engine::apply_lavapipe_vector_width();
  if (choice.set_by_vmp) {
    EXPECT_EQ(std::getenv("LP_NATIVE_VECTOR_WIDTH"), std::string("512"));
  }
  if (choice.value == "512" || choice.value == "256") {
    // lavapipe names its width ("llvmpipe (LLVM 15.0.6, 256 bits)") and sizes subgroups by it (32-bit lanes).
    EXPECT_NE(c.name.find(choice.value + " bits"), std::string::npos) << c.name;
    EXPECT_EQ(c.subgroup_size, uint32_t(std::stoi(choice.value) / 32));
  }
}

TEST_F(CapsTest, ValidationLayerIsOnForTests) {
  const char* v = std::getenv("VMP_VALIDATE");
  if (v && std::string(v) == "0") VMP_SKIP("user", "VMP_VALIDATE=0 was set explicitly");
  EXPECT_TRUE(dev().validation_enabled());
}

TEST(Validation, MessagesAreCountedAndRoutedToTheLog) {
  engine::DeviceOptions o;
  o.validation = 1;
  o.log_choice = false;
  engine::Device d(o);
  ASSERT_EQ(d.validation_messages(), 0u);
  // An invalid call on purpose: a buffer with no usage flags (VUID-VkBufferCreateInfo-usage-requiredbitmask).
  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = 64;
  bci.usage = 0;
  VkBuffer b = VK_NULL_HANDLE;
  testing::internal::CaptureStderr();
  VkResult r = vkCreateBuffer(d.vk(), &bci, nullptr, &b);
  const std::string log = testing::internal::GetCapturedStderr();
  if (r == VK_SUCCESS) vkDestroyBuffer(d.vk(), b, nullptr);
  EXPECT_GE(d.validation_messages(), 1u);
  EXPECT_NE(d.last_validation_message().find("usage"), std::string::npos) << d.last_validation_message();
  EXPECT_NE(log.find("vmp: warning: validation:"), std::string::npos) << log;
}

}  // namespace
