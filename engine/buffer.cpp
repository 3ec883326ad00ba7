// SPDX-License-Identifier: MIT
#include "engine/buffer.h"

#include "engine/device.h"
#include "engine/vk_check.h"

namespace engine {

Buffer::Buffer(Device& device, VkDeviceSize bytes, MemoryKind kind, std::string label)
    : device_(&device), size_(bytes), kind_(kind), label_(std::move(label)) {
  if (bytes == 0) VMP_FAIL("buffer '" + label_ + "': size 0 requested");
  // 16-byte units so any tensor can be read as RGBA32F texels, plus slack that lets texel views be
  // stretched into llvmpipe's canonical shape (see Stream::dispatch), off powers of two for the same
  // reason: llvmpipe keys compiled shaders on the bound buffer size being a power of two.
  capacity_ = ((bytes + 15) & ~VkDeviceSize(15)) + kTexelViewSlack;
  if ((capacity_ & (capacity_ - 1)) == 0) capacity_ += 16;
  const Caps& caps = device.caps();
  if (caps.max_allocation_size && capacity_ > caps.max_allocation_size)
    VMP_FAIL("buffer '" + label_ + "' of " + std::to_string(bytes) + " bytes exceeds this device's " +
             "maxMemoryAllocationSize of " + std::to_string(caps.max_allocation_size) + " bytes");

  VkBufferCreateInfo bci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bci.size = capacity_;
  bci.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  if (kind == MemoryKind::device)
    bci.usage |= VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VK_CHECK(vkCreateBuffer(device.vk(), &bci, nullptr, &buffer_));

  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device.vk(), buffer_, &req);
  const VkMemoryPropertyFlags want = kind == MemoryKind::device
                                         ? VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT
                                         : VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  try {
    mai.memoryTypeIndex = device.memory_type(req.memoryTypeBits, want);
    device.reserve_memory(req.size, label_);
    reserved_ = req.size;
    VkResult r = vkAllocateMemory(device.vk(), &mai, nullptr, &memory_);
    if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
      throw Error("out of device memory allocating " + std::to_string(req.size) + " bytes for buffer '" + label_ +
                      "'",
                  "buffer.cpp", r);
    VK_CHECK(r);
    VK_CHECK(vkBindBufferMemory(device.vk(), buffer_, memory_, 0));
    if (kind == MemoryKind::host) VK_CHECK(vkMapMemory(device.vk(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
  } catch (...) {
    release();
    throw;
  }
}

Buffer::~Buffer() { release(); }

Buffer::Buffer(Buffer&& o) noexcept { *this = std::move(o); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this == &o) return *this;
  release();
  device_ = o.device_;
  buffer_ = o.buffer_;
  memory_ = o.memory_;
  size_ = o.size_;
  capacity_ = o.capacity_;
  reserved_ = o.reserved_;
  kind_ = o.kind_;
  label_ = std::move(o.label_);
  mapped_ = o.mapped_;
  {
    std::lock_guard<std::mutex> lock(o.views_mutex_);
    views_ = std::move(o.views_);
    o.views_.clear();
  }
  o.buffer_ = VK_NULL_HANDLE;
  o.memory_ = VK_NULL_HANDLE;
  o.mapped_ = nullptr;
  o.size_ = o.capacity_ = o.reserved_ = 0;
  return *this;
}

void Buffer::release() {
  if (!device_) return;
  VkDevice dev = device_->vk();
  for (auto& kv : views_) vkDestroyBufferView(dev, kv.second, nullptr);
  views_.clear();
  if (buffer_) vkDestroyBuffer(dev, buffer_, nullptr);
  if (memory_) vkFreeMemory(dev, memory_, nullptr);
  if (reserved_) device_->release_memory(reserved_);
  reserved_ = 0;
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

VkBufferView Buffer::texel_view(VkFormat format, VkDeviceSize offset, VkDeviceSize range) const {
  std::lock_guard<std::mutex> lock(views_mutex_);
  auto key = std::make_tuple(static_cast<int>(format), offset, range);
  auto it = views_.find(key);
  if (it != views_.end()) return it->second;
  VkBufferViewCreateInfo vci{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  vci.buffer = buffer_;
  vci.format = format;
  vci.offset = offset;
  vci.range = range;
  VkBufferView view = VK_NULL_HANDLE;
  VK_CHECK(vkCreateBufferView(device_->vk(), &vci, nullptr, &view));
  views_.emplace(key, view);
  return view;
}

}  // namespace engine
