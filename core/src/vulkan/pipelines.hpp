// pipelines.hpp - the two compute pipelines of ppj_generate.comp (level, index) and their layout.
//
// One descriptor set layout for both: binding 0 the pass's Philox keys, binding 1 an array of
// `chunk_slots` chunk buffers; the push constants are struct Step (plan.hpp). The chunk count
// and the workgroup size go in as specialization constants 0 and 1.
#pragma once

#include <cstdint>

#include "handles.hpp"

namespace ppj::vk {

struct Pipelines {
    DescriptorSetLayout set_layout;
    PipelineLayout layout;
    Pipeline level;
    Pipeline index;
};

Pipelines make_pipelines(VkDevice device, std::uint32_t chunk_slots);

}  // namespace ppj::vk
