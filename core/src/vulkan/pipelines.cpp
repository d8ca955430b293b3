// pipelines.cpp - building the layouts and the compute pipelines of pipelines.hpp.
#include "pipelines.hpp"

#include <chrono>

#include "plan.hpp"
#include "ppj_frame_pj1_spv.h"
#include "ppj_frame_pmj02_spv.h"
#include "ppj_frame_sobol_spv.h"
#include "ppj_index_spv.h"
#include "ppj_level_spv.h"
#include "ppj_pairs_pj1_spv.h"
#include "ppj_pairs_pmj02_spv.h"
#include "ppj_pairs_sobol_spv.h"
#include "ppj_pmj02_spv.h"
#include "validation.hpp"

namespace ppj::vk {

namespace {

DescriptorSetLayout make_set_layout(VkDevice device, std::uint32_t chunk_slots) {
    VkDescriptorSetLayoutBinding bindings[2]{};
    bindings[0].binding = 0;
    bindings[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[0].descriptorCount = 1;
    bindings[0].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    bindings[1].binding = 1;
    bindings[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[1].descriptorCount = chunk_slots;
    bindings[1].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    VkDescriptorSetLayoutCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    info.bindingCount = 2;
    info.pBindings = bindings;
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    check(vkCreateDescriptorSetLayout(device, &info, nullptr, &layout), "vkCreateDescriptorSetLayout");
    return DescriptorSetLayout(device, layout);
}

PipelineLayout make_pipeline_layout(VkDevice device, VkDescriptorSetLayout set_layout) {
    VkPushConstantRange range{};
    range.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    range.offset = 0;
    range.size = sizeof(Step);
    VkPipelineLayoutCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    info.setLayoutCount = 1;
    info.pSetLayouts = &set_layout;
    info.pushConstantRangeCount = 1;
    info.pPushConstantRanges = &range;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    check(vkCreatePipelineLayout(device, &info, nullptr, &layout), "vkCreatePipelineLayout");
    return PipelineLayout(device, layout);
}

Pipeline make_pipeline(VkDevice device, VkPipelineLayout layout, std::uint32_t chunk_slots,
                       std::uint32_t per_invocation, const std::uint32_t* code, std::size_t bytes) {
    VkShaderModuleCreateInfo module_info{};
    module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    module_info.codeSize = bytes;
    module_info.pCode = code;
    VkShaderModule module = VK_NULL_HANDLE;
    check(vkCreateShaderModule(device, &module_info, nullptr, &module), "vkCreateShaderModule");
    const ShaderModule owned(device, module);

    const VkSpecializationMapEntry entries[3] = {
        {0, 0, sizeof(std::uint32_t)}, {1, 4, sizeof(std::uint32_t)}, {2, 8, sizeof(std::uint32_t)}};
    const std::uint32_t constants[3] = {chunk_slots, kWorkgroup, per_invocation};
    VkSpecializationInfo specialization{};
    specialization.mapEntryCount = 3;
    specialization.pMapEntries = entries;
    specialization.dataSize = sizeof(constants);
    specialization.pData = constants;

    VkComputePipelineCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = module;
    info.stage.pName = "main";
    info.stage.pSpecializationInfo = &specialization;
    info.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    check(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline), "vkCreateComputePipelines");
    return Pipeline(device, pipeline);
}

}  // namespace

LazyPipeline::LazyPipeline(VkDevice device, VkPipelineLayout layout, std::uint32_t chunk_slots,
                           std::uint32_t per_invocation, const std::uint32_t* code, std::size_t bytes)
    : device_(device),
      layout_(layout),
      chunk_slots_(chunk_slots),
      per_invocation_(per_invocation),
      code_(code),
      bytes_(bytes) {}

const Pipeline& LazyPipeline::get() {
    // A failure leaves the flag unset: the next request tries again and gets the error again.
    std::call_once(
        once_, [this] { pipeline_ = make_pipeline(device_, layout_, chunk_slots_, per_invocation_, code_, bytes_); });
    return pipeline_;
}

Pipelines make_pipelines(VkDevice device, const Shape& shape) {
    const auto start = std::chrono::steady_clock::now();
    Pipelines p;
    const std::uint32_t slots = shape.chunk_slots;
    p.pmj02_per_invocation = samples_per_invocation(shape);
    p.pairs_per_invocation = samples_per_invocation(pairs_shape(shape, kMaxDimensions));
    const std::uint32_t per = p.pmj02_per_invocation;
    const std::uint32_t pairs_per = p.pairs_per_invocation;
    p.set_layout = make_set_layout(device, slots);
    p.layout = make_pipeline_layout(device, p.set_layout.get());
    p.level = make_pipeline(device, p.layout.get(), slots, 1, ppj_level_spv, sizeof(ppj_level_spv));
    p.index = make_pipeline(device, p.layout.get(), slots, 1, ppj_index_spv, sizeof(ppj_index_spv));
    p.pmj02 = std::make_unique<LazyPipeline>(device, p.layout.get(), slots, per, ppj_pmj02_spv, sizeof(ppj_pmj02_spv));
    p.pairs_pj1 = std::make_unique<LazyPipeline>(device, p.layout.get(), slots, pairs_per, ppj_pairs_pj1_spv,
                                                 sizeof(ppj_pairs_pj1_spv));
    p.pairs_pmj02 = std::make_unique<LazyPipeline>(device, p.layout.get(), slots, pairs_per, ppj_pairs_pmj02_spv,
                                                   sizeof(ppj_pairs_pmj02_spv));
    p.pairs_sobol = std::make_unique<LazyPipeline>(device, p.layout.get(), slots, pairs_per, ppj_pairs_sobol_spv,
                                                   sizeof(ppj_pairs_sobol_spv));
    p.frame_pj1 = std::make_unique<LazyPipeline>(device, p.layout.get(), slots, pairs_per, ppj_frame_pj1_spv,
                                                 sizeof(ppj_frame_pj1_spv));
    p.frame_pmj02 = std::make_unique<LazyPipeline>(device, p.layout.get(), slots, pairs_per, ppj_frame_pmj02_spv,
                                                   sizeof(ppj_frame_pmj02_spv));
    p.frame_sobol = std::make_unique<LazyPipeline>(device, p.layout.get(), slots, pairs_per, ppj_frame_sobol_spv,
                                                   sizeof(ppj_frame_sobol_spv));
    note_setup_time(&VulkanSetupTimes::pipelines_ms, ms_since(start));
    return p;
}

}  // namespace ppj::vk
