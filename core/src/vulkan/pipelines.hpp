// pipelines.hpp - the compute pipelines of ppj_generate.comp (pj-1's level and index kernels,
// pmj02-1's, the padded pairs of each, the frames of each) and their layout.
//
// One descriptor set layout for all: binding 0 the pass's Philox keys, binding 1 an array of
// `chunk_slots` chunk buffers; the push constants are struct Step (plan.hpp). The chunk count
// and the workgroup size go in as specialization constants 0 and 1, the samples per invocation of
// the pmj02 and pairs kernels as 2 (plan.hpp: samples_per_invocation).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>

#include "handles.hpp"
#include "plan.hpp"

namespace ppj::vk {

// A compute pipeline of the common layout, made on its first use (thread-safe).
class LazyPipeline {
  public:
    LazyPipeline(VkDevice device, VkPipelineLayout layout, std::uint32_t chunk_slots, std::uint32_t per_invocation,
                 const std::uint32_t* code, std::size_t bytes);
    const Pipeline& get();

  private:
    VkDevice device_;
    VkPipelineLayout layout_;
    std::uint32_t chunk_slots_;
    std::uint32_t per_invocation_;
    const std::uint32_t* code_;
    std::size_t bytes_;
    std::once_flag once_;
    Pipeline pipeline_;
};

struct Pipelines {
    DescriptorSetLayout set_layout;
    PipelineLayout layout;
    Pipeline level;
    Pipeline index;
    // pmj02-1's and the padded pairs' kernels, made on first use: a process that asks only for
    // pj-1 (the default) does not pay their build (llvmpipe compiles each at its first dispatch).
    std::unique_ptr<LazyPipeline> pmj02;
    std::unique_ptr<LazyPipeline> pairs_pj1;
    std::unique_ptr<LazyPipeline> pairs_pmj02;
    std::unique_ptr<LazyPipeline> pairs_sobol;
    // Frames (the pairs kernels at a frame's indices), made on first use too.
    std::unique_ptr<LazyPipeline> frame_pj1;
    std::unique_ptr<LazyPipeline> frame_pmj02;
    std::unique_ptr<LazyPipeline> frame_sobol;
    std::uint32_t pmj02_per_invocation = 1;  // of the chunks of the device's shape
    std::uint32_t pairs_per_invocation = 1;  // of the smallest chunks of padded rows (64 pairs)
};

Pipelines make_pipelines(VkDevice device, const Shape& shape);

}  // namespace ppj::vk
