// SPDX-License-Identifier: MIT
#include "engine/device.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "engine/device_setup.h"
#include "engine/driver_knobs.h"
#include "engine/log.h"
#include "engine/vk_check.h"

namespace engine {

using namespace setup;  // the construction steps (engine/device_setup.h)

Device::Device(const DeviceOptions& options) {
  const int validation = validation_mode(options.validation);
  instance_ = create_instance(validation, this, &messenger_);
  try {
    std::vector<Found> found = enumerate(instance_);
    std::vector<DeviceInfo> devices = infos(found);
    std::string selector = options.selector;
    if (selector.empty())
      if (const char* env = std::getenv("VMP_DEVICE")) selector = env;
    index_ = choose_device(devices, selector);
    physical_ = found[index_].physical;
    caps_ = devices[index_].caps;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
    FaultInjection faults;
    if (const char* v = std::getenv("VMP_FAULT_MEMORY_LIMIT")) faults.memory_limit = std::strtoull(v, nullptr, 10);
    if (const char* v = std::getenv("VMP_FAULT_SUBMIT_AFTER")) faults.fail_submit_after = std::strtoll(v, nullptr, 10);
    set_faults(faults);

    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> qf(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &nq, qf.data());
    bool has_compute = false;
    for (uint32_t i = 0; i < nq && !has_compute; ++i)
      if (qf[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
        queue_family_ = i;
        has_compute = true;
      }
    if (!has_compute) VMP_FAIL("device " + caps_.name + " has no compute queue");

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = queue_family_;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;

    // Turn on exactly the optional features the device has; kernels check Caps before using them.
    VkPhysicalDevice16BitStorageFeatures storage16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES};
    storage16.storageBuffer16BitAccess = caps_.storage_16bit;
    VkPhysicalDeviceShaderFloat16Int8Features f16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES};
    f16.shaderFloat16 = caps_.fp16_arithmetic;
    f16.shaderInt8 = caps_.int8_arithmetic;
    VkPhysicalDeviceFeatures2 feats{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    feats.pNext = &storage16;
    if (caps_.api_version >= VK_API_VERSION_1_2) storage16.pNext = &f16;

    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.pNext = &feats;
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    VK_CHECK(vkCreateDevice(physical_, &dci, nullptr, &device_));
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queue_family_;
    VK_CHECK(vkCreateCommandPool(device_, &pci, nullptr, &once_pool_));
    VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cai.commandPool = once_pool_;
    cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cai.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(device_, &cai, &once_cmd_));
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VK_CHECK(vkCreateFence(device_, &fci, nullptr, &once_fence_));

    dummy_ = std::make_unique<Buffer>(*this, 16384, MemoryKind::device, "warm-up dummy");

    if (options.log_choice) {
      log_info("device " + std::to_string(index_) + ": " + caps_.summary() +
               (validation ? (validation == 2 ? " | validation+sync on" : " | validation on") : ""));
      if (caps_.type == DeviceType::cpu) {
        log_info("device " + std::to_string(index_) +
                 " is a CPU implementation: correct, but far slower than a GPU");
        if (caps_.name.find("llvmpipe") != std::string::npos)
          log_info("device " + std::to_string(index_) + ": " + apply_lavapipe_vector_width().why);
      }
    }
  } catch (...) {
    release();
    throw;
  }
}

Device::~Device() { release(); }

void Device::release() noexcept {
  if (device_) vkDeviceWaitIdle(device_);
  pipelines_.clear();
  staging_.reset();
  dummy_.reset();
  if (once_fence_) vkDestroyFence(device_, once_fence_, nullptr);
  if (once_pool_) vkDestroyCommandPool(device_, once_pool_, nullptr);
  once_fence_ = VK_NULL_HANDLE;
  once_pool_ = VK_NULL_HANDLE;
  if (device_) vkDestroyDevice(device_, nullptr);
  device_ = VK_NULL_HANDLE;
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    destroy(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
  instance_ = VK_NULL_HANDLE;
}

void Device::on_validation_message(const char* message) {
  ++validation_messages_;
  {
    std::lock_guard<std::mutex> lock(validation_mutex_);
    last_validation_message_ = message ? message : "";
  }
  log_warn(std::string("validation: ") + (message ? message : ""));
}

std::string Device::last_validation_message() const {
  std::lock_guard<std::mutex> lock(validation_mutex_);
  return last_validation_message_;
}

uint32_t Device::memory_type(uint32_t type_bits, VkMemoryPropertyFlags want) const {
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
    if ((type_bits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & want) == want) return i;
  VMP_FAIL("device " + caps_.name + " has no memory type with the needed properties");
}

void Device::begin_once() {
  VK_CHECK(vkResetCommandBuffer(once_cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(once_cmd_, &bi));
}

void Device::end_once_and_wait() {
  VK_CHECK(vkEndCommandBuffer(once_cmd_));
  submit_and_wait(once_cmd_, once_fence_);
}

void Device::set_faults(const FaultInjection& f) {
  memory_limit_ = f.memory_limit;
  submits_left_ = f.fail_submit_after;
}

void Device::reserve_memory(uint64_t bytes, const std::string& label) {
  const uint64_t limit = memory_limit_.load();
  if (limit && allocated_.load() + bytes > limit)
    throw Error("out of device memory allocating " + std::to_string(bytes) + " bytes for buffer '" + label +
                    "' (an injected limit of " + std::to_string(limit) + " bytes)",
                "device.cpp", VK_ERROR_OUT_OF_DEVICE_MEMORY);
  allocated_ += bytes;
}

void Device::submit_and_wait(VkCommandBuffer cmd, VkFence fence) {
  if (submits_left_.load() >= 0 && submits_left_-- == 0) {
    submits_left_ = 0;  // every later submit fails too, until set_faults() clears it
    throw Error("vkQueueSubmit failed: VK_ERROR_OUT_OF_HOST_MEMORY (injected)", "device.cpp", VK_ERROR_OUT_OF_HOST_MEMORY);
  }
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  VK_CHECK(vkResetFences(device_, 1, &fence));
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    VK_CHECK(vkQueueSubmit(queue_, 1, &si, fence));
  }
  VK_CHECK(vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX));
}

void Device::ensure_staging(VkDeviceSize bytes) {
  // One staging buffer, grown on demand up to 64 MiB; larger transfers go through it in chunks.
  constexpr VkDeviceSize kMax = VkDeviceSize(64) << 20;
  VkDeviceSize want = std::min(std::max<VkDeviceSize>(bytes, 1 << 20), kMax);
  if (staging_ && staging_->size() >= want) return;
  staging_.reset();
  staging_ = std::make_unique<Buffer>(*this, want, MemoryKind::host, "staging");
}

void Device::upload(const Buffer& dst, VkDeviceSize offset, const void* src, VkDeviceSize bytes) {
  if (offset + bytes > dst.size())
    VMP_FAIL("upload of " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset) +
             " overruns buffer '" + dst.label() + "' of " + std::to_string(dst.size()) + " bytes");
  std::lock_guard<std::mutex> lock(once_mutex_);
  ensure_staging(bytes);
  const auto* p = static_cast<const uint8_t*>(src);
  for (VkDeviceSize done = 0; done < bytes;) {
    VkDeviceSize n = std::min(bytes - done, staging_->size());
    std::memcpy(staging_->mapped(), p + done, n);
    begin_once();
    VkBufferCopy region{0, offset + done, n};
    vkCmdCopyBuffer(once_cmd_, staging_->vk(), dst.vk(), 1, &region);
    end_once_and_wait();
    done += n;
  }
}

void Device::download(const Buffer& src, VkDeviceSize offset, void* dst, VkDeviceSize bytes) {
  if (offset + bytes > src.size())
    VMP_FAIL("download of " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset) +
             " overruns buffer '" + src.label() + "' of " + std::to_string(src.size()) + " bytes");
  std::lock_guard<std::mutex> lock(once_mutex_);
  ensure_staging(bytes);
  auto* p = static_cast<uint8_t*>(dst);
  for (VkDeviceSize done = 0; done < bytes;) {
    VkDeviceSize n = std::min(bytes - done, staging_->size());
    begin_once();
    // Make earlier compute writes visible to the transfer, whichever submission made them.
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    mb.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    vkCmdPipelineBarrier(once_cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
    VkBufferCopy region{offset + done, 0, n};
    vkCmdCopyBuffer(once_cmd_, src.vk(), staging_->vk(), 1, &region);
    VkMemoryBarrier hb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    hb.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(once_cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &hb, 0,
                         nullptr, 0, nullptr);
    end_once_and_wait();
    std::memcpy(p + done, staging_->mapped(), n);
    done += n;
  }
}

const Pipeline& Device::pipeline(const PipelineDesc& desc) {
  std::lock_guard<std::mutex> lock(pipelines_mutex_);
  const std::string key = desc.key();
  auto it = pipelines_.find(key);
  if (it != pipelines_.end()) return *it->second;
  auto p = std::make_unique<Pipeline>(*this, desc);
  warm(*p);
  const Pipeline& ref = *p;
  pipelines_.emplace(key, std::move(p));
  return ref;
}

void Device::warm(const Pipeline& p) {
  const PipelineDesc& d = p.desc();
  std::vector<VkDescriptorPoolSize> sizes;
  uint32_t n_storage = 0, n_texel = 0;
  for (BindingKind k : d.bindings) (k == BindingKind::storage ? n_storage : n_texel)++;
  if (n_storage) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, n_storage});
  if (n_texel) sizes.push_back({VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, n_texel});
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pci.maxSets = 1;
  pci.poolSizeCount = static_cast<uint32_t>(sizes.size());
  pci.pPoolSizes = sizes.data();
  VK_CHECK(vkCreateDescriptorPool(device_, &pci, nullptr, &pool));
  try {
    VkDescriptorSet set = VK_NULL_HANDLE;
    VkDescriptorSetLayout layout = p.set_layout();
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = pool;
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    VK_CHECK(vkAllocateDescriptorSets(device_, &ai, &set));
    std::vector<VkDescriptorBufferInfo> infos(d.bindings.size());
    std::vector<VkBufferView> views(d.bindings.size());
    std::vector<VkWriteDescriptorSet> writes(d.bindings.size());
    for (size_t i = 0; i < d.bindings.size(); ++i) {
      VkWriteDescriptorSet& w = writes[i];
      w = VkWriteDescriptorSet{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      w.dstSet = set;
      w.dstBinding = static_cast<uint32_t>(i);
      w.descriptorCount = 1;
      if (d.bindings[i] == BindingKind::storage) {
        infos[i] = {dummy_->vk(), 256 * i, dummy_->size() - 256 * i};
        w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        w.pBufferInfo = &infos[i];
      } else {
        // A view of its own per binding, as real dispatches have (sharing one changes llvmpipe's key).
        const VkDeviceSize off = 256 * i;
        views[i] = dummy_->texel_view(texel_format(d.bindings[i]), off, dummy_->size() - off);
        w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
        w.pTexelBufferView = &views[i];
      }
    }
    vkUpdateDescriptorSets(device_, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
    std::vector<uint8_t> zeros(d.push_bytes, 0);
    run_once([&](VkCommandBuffer cmd) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.vk());
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout(), 0, 1, &set, 0, nullptr);
      if (d.push_bytes)
        vkCmdPushConstants(cmd, p.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, d.push_bytes, zeros.data());
      vkCmdDispatch(cmd, 1, 1, 1);
    });
  } catch (...) {
    vkDestroyDescriptorPool(device_, pool, nullptr);
    throw;
  }
  vkDestroyDescriptorPool(device_, pool, nullptr);
}

}  // namespace engine
