// SPDX-License-Identifier: MIT
#include "engine/stream.h"

#include <algorithm>

#include "engine/device.h"
#include "engine/vk_check.h"

namespace engine {
namespace {
constexpr uint32_t kSetsPerPool = 256;
constexpr uint32_t kDescriptorsPerPool = 256 * 8;

std::string binding_name(const Pipeline& p, size_t i, const Binding& b) {
  return std::string("pipeline ") + p.name() + " binding " + std::to_string(i) + " (buffer '" +
         (b.buffer ? b.buffer->label() : std::string("null")) + "')";
}
}  // namespace

Groups grid_1d(const Device& device, uint64_t n, uint32_t per_group) {
  const uint64_t groups = per_group ? (n + per_group - 1) / per_group : 0;
  const uint64_t max_x = device.caps().max_group_count[0];
  if (groups <= max_x) return Groups{static_cast<uint32_t>(groups), 1, 1};
  const uint64_t y = (groups + max_x - 1) / max_x;
  if (y > device.caps().max_group_count[1])
    VMP_FAIL("a grid of " + std::to_string(groups) + " workgroups exceeds this device's 2-D group-count limit");
  // x * y >= groups; the extra groups of the last row see vmp_group_index() past the end and return.
  const uint64_t x = (groups + y - 1) / y;
  return Groups{static_cast<uint32_t>(x), static_cast<uint32_t>(y), 1};
}

Stream::Stream(Device& device, uint32_t max_timestamps) : device_(device) {
  VkDevice dev = device.vk();
  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = device.queue_family();
  VK_CHECK(vkCreateCommandPool(dev, &pci, nullptr, &pool_));
  VkCommandBufferAllocateInfo cai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cai.commandPool = pool_;
  cai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  cai.commandBufferCount = 1;
  VK_CHECK(vkAllocateCommandBuffers(dev, &cai, &cmd_));
  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;  // "nothing in flight", so reset() and ~Stream never wait forever
  VK_CHECK(vkCreateFence(dev, &fci, nullptr, &fence_));
  if (max_timestamps && device.caps().timestamps) {
    VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qci.queryCount = max_timestamps;
    VK_CHECK(vkCreateQueryPool(dev, &qci, nullptr, &queries_));
    max_timestamps_ = max_timestamps;
  }
  begin();
}

Stream::~Stream() {
  VkDevice dev = device_.vk();
  if (fence_) vkWaitForFences(dev, 1, &fence_, VK_TRUE, UINT64_MAX);
  for (VkDescriptorPool p : descriptor_pools_) vkDestroyDescriptorPool(dev, p, nullptr);
  if (queries_) vkDestroyQueryPool(dev, queries_, nullptr);
  if (fence_) vkDestroyFence(dev, fence_, nullptr);
  if (pool_) vkDestroyCommandPool(dev, pool_, nullptr);
}

void Stream::begin() {
  VK_CHECK(vkResetCommandBuffer(cmd_, 0));
  for (VkDescriptorPool p : descriptor_pools_) VK_CHECK(vkResetDescriptorPool(device_.vk(), p, 0));
  current_pool_ = 0;
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  VK_CHECK(vkBeginCommandBuffer(cmd_, &bi));
  if (queries_) vkCmdResetQueryPool(cmd_, queries_, 0, max_timestamps_);
  timestamps_used_ = 0;
  dispatches_ = 0;
  recording_ = true;
}

void Stream::reset() {
  if (!recording_) VK_CHECK(vkWaitForFences(device_.vk(), 1, &fence_, VK_TRUE, UINT64_MAX));
  if (recording_) VK_CHECK(vkEndCommandBuffer(cmd_));
  begin();
}

VkDescriptorSet Stream::allocate_set(const Pipeline& p) {
  VkDevice dev = device_.vk();
  VkDescriptorSetLayout layout = p.set_layout();
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  for (; current_pool_ < descriptor_pools_.size(); ++current_pool_) {
    ai.descriptorPool = descriptor_pools_[current_pool_];
    VkResult r = vkAllocateDescriptorSets(dev, &ai, &set);
    if (r == VK_SUCCESS) return set;
    if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL) VK_CHECK(r);
  }
  VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kDescriptorsPerPool},
                                   {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, kDescriptorsPerPool}};
  VkDescriptorPoolCreateInfo pci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pci.maxSets = kSetsPerPool;
  pci.poolSizeCount = 2;
  pci.pPoolSizes = sizes;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorPool(dev, &pci, nullptr, &pool));
  descriptor_pools_.push_back(pool);
  current_pool_ = descriptor_pools_.size() - 1;
  ai.descriptorPool = pool;
  VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &set));
  return set;
}

void Stream::dispatch(const Pipeline& p, const std::vector<Binding>& bindings, const void* push, uint32_t push_bytes,
                      Groups groups) {
  if (!recording_) VMP_FAIL("Stream::dispatch after submit; call reset() to record anew");
  const PipelineDesc& d = p.desc();
  const Caps& caps = device_.caps();
  if (bindings.size() != d.bindings.size())
    VMP_FAIL(std::string("pipeline ") + p.name() + " takes " + std::to_string(d.bindings.size()) + " bindings, got " +
             std::to_string(bindings.size()));
  if (push_bytes != d.push_bytes)
    VMP_FAIL(std::string("pipeline ") + p.name() + " takes " + std::to_string(d.push_bytes) +
             " bytes of push constants, got " + std::to_string(push_bytes));
  const uint32_t g[3] = {groups.x, groups.y, groups.z};
  for (int i = 0; i < 3; ++i)
    if (g[i] > caps.max_group_count[i])
      VMP_FAIL(std::string("pipeline ") + p.name() + ": " + std::to_string(g[i]) + " workgroups along axis " +
               std::to_string(i) + " exceed maxComputeWorkGroupCount " + std::to_string(caps.max_group_count[i]));

  std::vector<VkDescriptorBufferInfo> infos(bindings.size());
  std::vector<VkBufferView> views(bindings.size());
  std::vector<VkWriteDescriptorSet> writes(bindings.size());
  VkDescriptorSet set = allocate_set(p);
  for (size_t i = 0; i < bindings.size(); ++i) {
    const Binding& b = bindings[i];
    if (!b.buffer || !b.buffer->vk()) VMP_FAIL(binding_name(p, i, b) + " is not a buffer");
    if (b.range == 0) VMP_FAIL(binding_name(p, i, b) + " has an empty range");
    if (b.buffer->kind() != MemoryKind::device) VMP_FAIL(binding_name(p, i, b) + " is a host buffer");
    VkWriteDescriptorSet& w = writes[i];
    w = VkWriteDescriptorSet{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set;
    w.dstBinding = static_cast<uint32_t>(i);
    w.descriptorCount = 1;
    const BindingKind kind = d.bindings[i];
    if (kind == BindingKind::storage) {
      if (b.offset + b.range > b.buffer->size())
        VMP_FAIL(binding_name(p, i, b) + ": range [" + std::to_string(b.offset) + ", " +
                 std::to_string(b.offset + b.range) + ") overruns the buffer's " + std::to_string(b.buffer->size()) +
                 " bytes");
      if (b.range > caps.max_storage_buffer_range)
        VMP_FAIL(binding_name(p, i, b) + ": " + std::to_string(b.range) + " bytes exceed maxStorageBufferRange (" +
                 std::to_string(caps.max_storage_buffer_range) + "); split the tensor");
      if (b.offset % caps.min_storage_offset_alignment)
        VMP_FAIL(binding_name(p, i, b) + ": offset " + std::to_string(b.offset) +
                 " is not a multiple of minStorageBufferOffsetAlignment " +
                 std::to_string(caps.min_storage_offset_alignment));
      infos[i] = {b.buffer->vk(), b.offset, b.range};
      w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      w.pBufferInfo = &infos[i];
    } else {
      // Texel views cover whole texels; buffers are allocated in 16-byte units so a tensor whose size
      // is not a multiple of the texel can still be viewed (the tail texel's extra lanes are unused).
      const VkDeviceSize tb = texel_bytes(kind);
      VkDeviceSize range = (b.range + tb - 1) / tb * tb;
      // llvmpipe (Mesa 22.3) reads a buffer view's byte size through a union with texture levels:
      // when bits 8..15 of the size are zero it compiles another shader variant ("level zero
      // only"), 1-2 s of JIT at the first real dispatch. Stretch such views by 256 bytes (into the
      // buffer's slack) so every dispatch matches the variant the warm-up compiled.
      if (((range >> 8) & 0xFF) == 0 && b.offset + range + Buffer::kTexelViewSlack <= b.buffer->capacity())
        range += Buffer::kTexelViewSlack;
      if (b.offset + range > b.buffer->capacity())
        VMP_FAIL(binding_name(p, i, b) + ": texel range overruns the buffer");
      if (range / tb > caps.max_texel_buffer_elements)
        VMP_FAIL(binding_name(p, i, b) + ": " + std::to_string(range / tb) + " texels exceed maxTexelBufferElements (" +
                 std::to_string(caps.max_texel_buffer_elements) + ")");
      if (b.offset % caps.min_texel_offset_alignment)
        VMP_FAIL(binding_name(p, i, b) + ": offset " + std::to_string(b.offset) +
                 " is not a multiple of minTexelBufferOffsetAlignment " +
                 std::to_string(caps.min_texel_offset_alignment));
      views[i] = b.buffer->texel_view(texel_format(kind), b.offset, range);
      w.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      w.pTexelBufferView = &views[i];
    }
  }
  vkUpdateDescriptorSets(device_.vk(), static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
  if (g[0] == 0 || g[1] == 0 || g[2] == 0) return;
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.vk());
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout(), 0, 1, &set, 0, nullptr);
  if (push_bytes) vkCmdPushConstants(cmd_, p.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes, push);
  vkCmdDispatch(cmd_, g[0], g[1], g[2]);
  ++dispatches_;
}

void Stream::barrier() {
  if (!recording_) VMP_FAIL("Stream::barrier after submit; call reset() to record anew");
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  mb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                     VK_ACCESS_TRANSFER_WRITE_BIT;
  const VkPipelineStageFlags stages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  vkCmdPipelineBarrier(cmd_, stages, stages, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

void Stream::copy(const Binding& src, const Binding& dst) {
  if (!recording_) VMP_FAIL("Stream::copy after submit; call reset() to record anew");
  if (!src.buffer || !dst.buffer) VMP_FAIL("Stream::copy: null buffer");
  if (src.range != dst.range) VMP_FAIL("Stream::copy: source and destination ranges differ");
  if (src.offset + src.range > src.buffer->size() || dst.offset + dst.range > dst.buffer->size())
    VMP_FAIL("Stream::copy: range overruns buffer '" + src.buffer->label() + "' or '" + dst.buffer->label() + "'");
  VkBufferCopy region{src.offset, dst.offset, src.range};
  vkCmdCopyBuffer(cmd_, src.buffer->vk(), dst.buffer->vk(), 1, &region);
}

void Stream::fill(const Binding& dst, uint32_t pattern) {
  if (!recording_) VMP_FAIL("Stream::fill after submit; call reset() to record anew");
  if (!dst.buffer || dst.offset % 4) VMP_FAIL("Stream::fill: needs a buffer and a 4-byte aligned offset");
  const VkDeviceSize bytes = dst.range / 4 * 4;
  if (dst.offset + bytes > dst.buffer->size()) VMP_FAIL("Stream::fill: range overruns '" + dst.buffer->label() + "'");
  if (bytes) vkCmdFillBuffer(cmd_, dst.buffer->vk(), dst.offset, bytes, pattern);
}

uint32_t Stream::timestamp() {
  if (!queries_) VMP_FAIL("this stream has no timestamps (device lacks them, or max_timestamps was 0)");
  if (timestamps_used_ >= max_timestamps_) VMP_FAIL("stream timestamp pool is full");
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, timestamps_used_);
  return timestamps_used_++;
}

double Stream::elapsed_ms(uint32_t from, uint32_t to) const {
  if (from >= timestamp_values_.size() || to >= timestamp_values_.size())
    VMP_FAIL("timestamp slot not written in the last submission");
  const uint32_t bits = device_.caps().timestamp_valid_bits;
  const uint64_t mask = bits >= 64 ? ~uint64_t(0) : ((uint64_t(1) << bits) - 1);
  const uint64_t ticks = (timestamp_values_[to] - timestamp_values_[from]) & mask;
  return static_cast<double>(ticks) * device_.caps().timestamp_period_ns * 1e-6;
}

void Stream::submit_and_wait() {
  VkDevice dev = device_.vk();
  if (recording_) {
    VK_CHECK(vkEndCommandBuffer(cmd_));
    recording_ = false;
  }
  device_.submit_and_wait(cmd_, fence_);
  timestamp_values_.assign(timestamps_used_, 0);
  if (timestamps_used_)
    VK_CHECK(vkGetQueryPoolResults(dev, queries_, 0, timestamps_used_, timestamps_used_ * sizeof(uint64_t),
                                   timestamp_values_.data(), sizeof(uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
}

}  // namespace engine
