// pipelines.hpp - the compute pipelines of ppj_generate.comp (pj-1's level and index kernels,
// pmj02-1's, the padded pairs of each) and their layout.
//
// One descriptor set layout for all: binding 0 the pass's Philox keys, binding 1 an array of
// `chunk_slots` chunk buffers; the push constants are struct Step (plan.hpp). The chunk count
// and the workgroup size go in as specialization constants 0 and 1, the samples per invocation of
// the pmj02 and pairs kernels as 2 (plan.hpp: samples_per_invocation).
#pragma once

#include <cstdint>

#include "handles.hpp"
#include "plan.hpp"

namespace ppj::vk {

struct Pipelines {
    DescriptorSetLayout set_layout;
    PipelineLayout layout;
    Pipeline level;
    Pipeline index;
    Pipeline pmj02;
    Pipeline pairs_pj1;
    Pipeline pairs_pmj02;
    std::uint32_t pmj02_per_invocation = 1;  // of the chunks of the device's shape
    std::uint32_t pairs_per_invocation = 1;  // of the smallest chunks of padded rows (64 pairs)
};

Pipelines make_pipelines(VkDevice device, const Shape& shape);

}  // namespace ppj::vk
