// SPDX-License-Identifier: MIT
#include "engine/pipeline.h"

#include <sstream>

#include "engine/device.h"
#include "engine/spirv_interface.h"
#include "engine/vk_check.h"

namespace engine {

VkDeviceSize texel_bytes(BindingKind kind) {
  switch (kind) {
    case BindingKind::texel_rgba32f: return 16;
    case BindingKind::texel_r32f: return 4;
    case BindingKind::texel_rgba16f: return 8;
    default: return 0;
  }
}

VkFormat texel_format(BindingKind kind) {
  switch (kind) {
    case BindingKind::texel_rgba32f: return VK_FORMAT_R32G32B32A32_SFLOAT;
    case BindingKind::texel_r32f: return VK_FORMAT_R32_SFLOAT;
    case BindingKind::texel_rgba16f: return VK_FORMAT_R16G16B16A16_SFLOAT;
    default: return VK_FORMAT_UNDEFINED;
  }
}

namespace {

const char* binding_name(ShaderBinding k) {
  switch (k) {
    case ShaderBinding::storage_buffer: return "storage buffer";
    case ShaderBinding::uniform_texel_buffer: return "uniform texel buffer";
    default: return "resource vmp does not bind";
  }
}

}  // namespace

void check_interface(const PipelineDesc& desc) {
  const SpirvInterface shader = read_spirv_interface(*desc.spirv);
  const std::string name = std::string("pipeline ") + desc.spirv->name + ": ";
  if (shader.other_sets) VMP_FAIL(name + "the shader uses a descriptor set other than 0");
  if (shader.push_bytes != desc.push_bytes)
    VMP_FAIL(name + "the shader's push constants hold " + std::to_string(shader.push_bytes) + " bytes, its description " +
             std::to_string(desc.push_bytes));
  for (uint32_t b = 0; b < desc.bindings.size(); ++b)
    if (!shader.bindings.count(b))
      VMP_FAIL(name + "binding " + std::to_string(b) + " is described but the shader declares none");
  for (const auto& [b, kind] : shader.bindings) {
    if (b >= desc.bindings.size())
      VMP_FAIL(name + "the shader declares binding " + std::to_string(b) + ", the description has " +
               std::to_string(desc.bindings.size()));
    const ShaderBinding described =
        desc.bindings[b] == BindingKind::storage ? ShaderBinding::storage_buffer : ShaderBinding::uniform_texel_buffer;
    if (kind != described)
      VMP_FAIL(name + "binding " + std::to_string(b) + " is a " + binding_name(kind) + " in the shader, a " +
               binding_name(described) + " in its description");
  }
}

std::string PipelineDesc::key() const {
  std::ostringstream s;
  s << static_cast<const void*>(spirv) << '|' << push_bytes << '|' << local_size[0] << ',' << local_size[1] << ','
    << local_size[2] << '|';
  for (BindingKind k : bindings) s << static_cast<int>(k) << ',';
  s << '|';
  for (uint32_t v : spec) s << v << ',';
  return s.str();
}

Pipeline::Pipeline(Device& device, PipelineDesc desc) : device_(device), desc_(std::move(desc)) {
  if (!desc_.spirv || !desc_.spirv->words || desc_.spirv->word_count == 0)
    VMP_FAIL("pipeline created without SPIR-V");
  const Caps& caps = device.caps();
  const std::string name = desc_.spirv->name;
  check_interface(desc_);
  if (desc_.push_bytes > caps.max_push_constants)
    VMP_FAIL("pipeline " + name + ": " + std::to_string(desc_.push_bytes) + " bytes of push constants exceed the " +
             "device's " + std::to_string(caps.max_push_constants));
  const auto& ls = desc_.local_size;
  if (ls[0] > caps.max_group_size[0] || ls[1] > caps.max_group_size[1] || ls[2] > caps.max_group_size[2] ||
      uint64_t(ls[0]) * ls[1] * ls[2] > caps.max_group_invocations)
    VMP_FAIL("pipeline " + name + ": workgroup " + std::to_string(ls[0]) + "x" + std::to_string(ls[1]) + "x" +
             std::to_string(ls[2]) + " exceeds the device's limits");
  for (BindingKind k : desc_.bindings) {
    if ((k == BindingKind::texel_rgba32f && !caps.texel_rgba32f) ||
        (k == BindingKind::texel_r32f && !caps.texel_r32f) || (k == BindingKind::texel_rgba16f && !caps.texel_rgba16f))
      VMP_FAIL("pipeline " + name + " needs a uniform texel buffer format this device lacks");
  }

  VkDevice dev = device.vk();
  try {
    std::vector<VkDescriptorSetLayoutBinding> lb(desc_.bindings.size());
    for (size_t i = 0; i < lb.size(); ++i) {
      lb[i].binding = static_cast<uint32_t>(i);
      lb[i].descriptorType = desc_.bindings[i] == BindingKind::storage ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                                                                        : VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      lb[i].descriptorCount = 1;
      lb[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo dl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    dl.bindingCount = static_cast<uint32_t>(lb.size());
    dl.pBindings = lb.data();
    VK_CHECK(vkCreateDescriptorSetLayout(dev, &dl, nullptr, &set_layout_));

    VkPushConstantRange pr{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc_.push_bytes};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &set_layout_;
    pl.pushConstantRangeCount = desc_.push_bytes ? 1 : 0;
    pl.pPushConstantRanges = &pr;
    VK_CHECK(vkCreatePipelineLayout(dev, &pl, nullptr, &layout_));

    VkShaderModuleCreateInfo sm{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    sm.codeSize = desc_.spirv->word_count * 4;
    sm.pCode = desc_.spirv->words;
    VkShaderModule module = VK_NULL_HANDLE;
    VK_CHECK(vkCreateShaderModule(dev, &sm, nullptr, &module));

    std::vector<uint32_t> values(desc_.spec);
    std::vector<VkSpecializationMapEntry> entries;
    for (uint32_t i = 0; i < desc_.spec.size(); ++i) entries.push_back({i, i * 4, 4});
    for (uint32_t i = 0; i < 3; ++i) {
      entries.push_back({100 + i, static_cast<uint32_t>(values.size() * 4), 4});
      values.push_back(desc_.local_size[i]);
    }
    VkSpecializationInfo si{};
    si.mapEntryCount = static_cast<uint32_t>(entries.size());
    si.pMapEntries = entries.data();
    si.dataSize = values.size() * 4;
    si.pData = values.data();

    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = VkPipelineShaderStageCreateInfo{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = &si;
    ci.layout = layout_;
    VkResult r = vkCreateComputePipelines(dev, VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_);
    vkDestroyShaderModule(dev, module, nullptr);
    VK_CHECK(r);
  } catch (...) {
    release();
    throw;
  }
}

Pipeline::~Pipeline() { release(); }

void Pipeline::release() noexcept {
  VkDevice dev = device_.vk();
  if (pipeline_) vkDestroyPipeline(dev, pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(dev, layout_, nullptr);
  if (set_layout_) vkDestroyDescriptorSetLayout(dev, set_layout_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
}

}  // namespace engine
