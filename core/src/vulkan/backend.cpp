// backend.cpp - backend "vulkan": binds a request's buffers, records, submits and reads back.
//
// Made once per process (make_vulkan_backend): the context (context.hpp: instance, device, one
// queue), the pipelines (pipelines.hpp) and the buffer pool (host_buffers.hpp). Each
// generate() call is cut into passes (plan.hpp), records ONE command buffer and submits it once:
//   level kernel (pj-1, offset 0): samples 0..3 of every seed (by the index kernel), then one
//     dispatch per level, or per two levels, with a compute->compute barrier between them
//     (the seed paper's PPJ);
//   index kernel (pj-1, any window): one dispatch, every sample from its ancestors;
//   pmj02 kernel (pmj02-1): one dispatch, every sample from its index;
//   pairs kernels (dimensions >= 2, one per algorithm): one dispatch, each invocation one sample
//     with all its pairs; the rows are then 8 * pairs bytes, and the keys buffer holds each
//     pair's keys (computed here, once per seed and pair; for sobol-1 the pair's half of its
//     domain's keys and the domain's shuffle). sobol-1 without dimensions is pmj02-1's kernel.
// kernel = level with offset > 0 runs the index kernel: the level method would have to make the
// whole prefix [0, offset + count) first (up to 2^32 samples), and both kernels give the same
// bits. kernel = level for a single seed larger than one pass (more chunks than the device
// lets one shader bind) does the same.
//
// Output: the shader writes 8-byte samples (raw uint32 pairs, or float32 pairs converted in
// the shader at the last step) into storage buffers ("chunks") whose layout mirrors the
// caller's rows. Where the driver offers VK_EXT_external_memory_host (lavapipe does) and the
// dtype has 8-byte rows, the chunks ARE the caller's `out`, imported: no copy at all. Otherwise
// they are pooled host-visible (cached where possible) buffers, mapped and touched once, and
// one memcpy (or, for float64, one conversion) per chunk moves them into `out`.
// float32 is converted in the shader, cheaper than a host pass over the rows; float64 rows are
// twice as long, so float64 is converted on the host from the raw words (bench/README.md).
#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "backends.hpp"
#include "context.hpp"
#include "environment.hpp"
#include "handles.hpp"
#include "host_buffers.hpp"
#include "output.hpp"
#include "padding.hpp"
#include "pipelines.hpp"
#include "plan.hpp"
#include "pmj02.hpp"
#include "ppj/frame.hpp"
#include "ppj/glsl.hpp"
#include "validation.hpp"

namespace ppj {

namespace {

using vk::HostBuffer;
using vk::Pass;
// The Vulkan commands: the table of loader.hpp.
using namespace vk;  // NOLINT(google-build-using-namespace)

// The host buffers one request binds: the keys buffer first, then one per chunk (the caller's
// imported rows when `direct`); back to the pool when the request ends, thrown or not.
struct Bindings {
    explicit Bindings(vk::HostBuffers& buffer_pool) : pool(buffer_pool) {}
    Bindings(const Bindings&) = delete;
    Bindings& operator=(const Bindings&) = delete;
    ~Bindings() { pool.release(owned); }

    vk::HostBuffers& pool;
    std::vector<std::unique_ptr<HostBuffer>> owned;
    std::vector<std::vector<HostBuffer*>> pass_chunks;  // per pass, per chunk
    bool direct = false;
};

// Records the dispatches of one request into `cmd`, every pass in each step.
class Recorder {
  public:
    Recorder(VkCommandBuffer cmd, const vk::Pipelines& pipelines, const vk::Shape& shape,
             const std::vector<Pass>& passes, const std::vector<VkDescriptorSet>& sets, std::uint32_t pairs,
             const vk::Step& base = {})
        : cmd_(cmd), pipelines_(pipelines), shape_(shape), passes_(passes), sets_(sets), pairs_(pairs), base_(base) {}

    // A sample-by-sample kernel (pj-1's index kernel, pmj02-1's, the pairs kernels) for the
    // samples [offset, offset + min(limit, samples)) of every pass, `per_invocation` consecutive
    // samples in each invocation.
    void index_step(const vk::Pipeline& pipeline, std::uint64_t offset, std::uint64_t limit, bool to_float32,
                    std::uint32_t per_invocation = 1) {
        vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.get());
        for (std::size_t pi = 0; pi < passes_.size(); ++pi) {
            bind(pi);
            vk::Step s = step_of(passes_[pi]);
            s.width = static_cast<std::uint32_t>(
                vk::ceil_div(std::min<std::uint64_t>(limit, passes_[pi].samples), per_invocation));
            s.first_index = static_cast<std::uint32_t>(offset + passes_[pi].sample_begin);
            s.float32_out = to_float32 ? 1u : 0u;
            dispatch(s, s.width);
        }
    }

    // The level kernel's steps (plan.hpp), a barrier before each.
    void level_steps(const std::vector<vk::LevelStep>& steps) {
        vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_.level.get());
        for (const vk::LevelStep& level : steps) {
            barrier(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
            for (std::size_t pi = 0; pi < passes_.size(); ++pi) {
                bind(pi);
                vk::Step s = step_of(passes_[pi]);
                s.level = level.level;
                s.two_levels = level.two_levels ? 1u : 0u;
                s.width = level.width;
                s.float32_out = level.float32_out ? 1u : 0u;
                dispatch(s, s.width);
            }
        }
    }

    // The shader's writes made visible to `dst_stage`.
    void barrier(VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
        VkMemoryBarrier b{};
        b.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
        b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        b.dstAccessMask = dst_access;
        vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
    }

  private:
    vk::Step step_of(const Pass& p) const {
        vk::Step s = base_;
        s.count = p.samples;
        s.seeds = p.seeds;
        s.seeds_per_chunk = p.seeds_per_chunk;
        s.chunks_per_seed = p.chunks_per_seed;
        s.log2_chunk = shape_.log2_chunk;
        s.pairs = pairs_;
        return s;
    }

    void bind(std::size_t pi) {
        vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_.layout.get(), 0, 1, &sets_[pi], 0,
                                nullptr);
    }

    // One dispatch of `invocations` samples or parents per seed (x, folded into z past the
    // workgroup-count limit) for step.seeds seeds (y).
    void dispatch(const vk::Step& step, std::uint64_t invocations) {
        vkCmdPushConstants(cmd_, pipelines_.layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(vk::Step), &step);
        const vk::Grid g = vk::grid(invocations, shape_);
        vkCmdDispatch(cmd_, g.x, step.seeds, g.z);
    }

    VkCommandBuffer cmd_;
    const vk::Pipelines& pipelines_;
    const vk::Shape& shape_;
    const std::vector<Pass>& passes_;
    const std::vector<VkDescriptorSet>& sets_;
    std::uint32_t pairs_;
    vk::Step base_;  // the frame kernels' fields (frame_*, tile_*); zero for the others
};

// How one request lies on the device: the shape its rows are planned in, and the bytes of a row
// and of one seed's keys.
struct Layout {
    vk::Shape shape;
    std::uint32_t pairs = 1;
    std::uint64_t row_bytes = 8;
    std::uint64_t key_bytes = 8;
    bool pair_keys = false;  // keys per pair (uvec4: sequence key, shuffle key, shuffled), not per seed
};

class Vulkan final : public VulkanBackend {
  public:
    Vulkan() : pipelines_(vk::make_pipelines(context_.device(), context_.shape())), pool_(context_) { warm_up(); }

    ~Vulkan() override { vkDeviceWaitIdle(context_.device()); }

    const char* name() const noexcept override { return "vulkan"; }
    std::string device() const override { return context_.name(); }
    bool is_cpu_device() const noexcept override { return context_.is_cpu(); }

    void generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) override;
    void generate_frame(std::uint64_t seed, const FrameRequest& request, void* out) override;

  private:
    void warm_up();
    Layout layout_of(const Request& request) const;
    void write_keys(const std::uint64_t* seeds, const Request& request, const Layout& layout, std::vector<Pass>& passes,
                    Bindings& bindings);
    bool import_chunks(const std::vector<Pass>& passes, const Request& request, const Layout& layout, void* out,
                       Bindings& bindings);
    void bind_chunks(const std::vector<Pass>& passes, const Request& request, const Layout& layout, void* out,
                     Bindings& bindings);
    vk::DescriptorPool make_sets(const std::vector<Pass>& passes, const Layout& layout, const Bindings& bindings,
                                 std::vector<VkDescriptorSet>& sets);
    VkCommandBuffer begin_commands(vk::CommandPool& pool);
    void record(VkCommandBuffer cmd, const std::vector<Pass>& passes, const std::vector<VkDescriptorSet>& sets,
                const Request& request, const Layout& layout);
    void submit_and_wait(VkCommandBuffer cmd);
    void read_back(const std::vector<Pass>& passes, const Bindings& bindings, const Request& request,
                   const Layout& layout, void* out);

    // Declared in destruction order (last destroyed first): the context outlives all.
    vk::Context context_;
    vk::Pipelines pipelines_;
    vk::HostBuffers pool_;

    // Level steps of one or two levels per dispatch (PPJ_VULKAN_LEVELS_PER_DISPATCH, default 2):
    // 1 is the seed paper's step exactly, one dispatch per level; 2 keeps a parent pair's
    // children in registers as the parents of the next level, so the samples in between are
    // stored once and never loaded back. Same bits either way (the tests run both).
    const bool fuse_levels_ = env_number("PPJ_VULKAN_LEVELS_PER_DISPATCH", 1, 2).value_or(2) == 2;

    std::mutex queue_mutex_;  // vkQueueSubmit needs the queue externally synchronised
};

// llvmpipe compiles a pipeline's machine code at its first dispatch, so one small request per
// pj-1 kernel runs now: the cost belongs to making the backend, not to the caller's first
// request. pmj02-1's and the pairs' kernels are made, and compiled, at their first use
// (pipelines.hpp): a process of pj-1 alone never pays for them.
void Vulkan::warm_up() {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::uint32_t> xy(2 * 64);
    const std::uint64_t seed = 0;
    Request request;
    request.count = 64;
    request.dtype = DType::uint32;
    for (Kernel kernel : {Kernel::level, Kernel::index}) {
        request.kernel = kernel;
        generate(&seed, 1, request, xy.data());
    }
    vk::note_setup_time(&VulkanSetupTimes::first_dispatch_ms, vk::ms_since(start));
}

void Vulkan::generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) {
    if (request.count == 0 || seed_count == 0) {
        return;
    }
    const Layout layout = layout_of(request);
    std::vector<Pass> passes = vk::plan_passes(seed_count, request, layout.shape);
    Bindings bindings(pool_);
    write_keys(seeds, request, layout, passes, bindings);
    bind_chunks(passes, request, layout, out, bindings);
    std::vector<VkDescriptorSet> sets;
    const vk::DescriptorPool descriptor_pool = make_sets(passes, layout, bindings, sets);
    vk::CommandPool command_pool;
    VkCommandBuffer cmd = begin_commands(command_pool);
    record(cmd, passes, sets, request, layout);
    submit_and_wait(cmd);
    read_back(passes, bindings, request, layout, out);
}

// A frame: the pairs kernel of its algorithm over the tile's rows (row = pixel * spp + s) as one
// seed's window, each row read at the frame's index of it (frame.glsl). Every pair, pair 0 too,
// takes the pairs kernels' keys (its sequence key, shuffle key, shuffled flag).
void Vulkan::generate_frame(std::uint64_t seed, const FrameRequest& frame, void* out) {
    Request request;
    request.count = frame.tile_width * frame.tile_height * frame.spp;
    request.dtype = frame.dtype;
    request.algorithm = frame.algorithm;
    request.dimensions = frame.dimensions;
    Layout layout;
    layout.pairs = pairs_of(request);
    layout.shape = vk::pairs_shape(context_.shape(), layout.pairs);
    layout.row_bytes = std::uint64_t{8} * layout.pairs;
    layout.key_bytes = std::uint64_t{16} * layout.pairs;
    layout.pair_keys = true;
    std::vector<Pass> passes = vk::plan_passes(1, request, layout.shape);
    Bindings bindings(pool_);
    write_keys(&seed, request, layout, passes, bindings);
    bind_chunks(passes, request, layout, out, bindings);
    std::vector<VkDescriptorSet> sets;
    const vk::DescriptorPool descriptor_pool = make_sets(passes, layout, bindings, sets);
    vk::CommandPool command_pool;
    VkCommandBuffer cmd = begin_commands(command_pool);
    const FrameMap map(seed, static_cast<std::uint32_t>(frame.width), static_cast<std::uint32_t>(frame.height),
                       frame.spp);
    vk::Step base;
    base.frame_key_x = map.key().x;
    base.frame_key_y = map.key().y;
    base.frame_levels = map.levels();
    base.frame_block_log2 = map.block_log2();
    base.frame_spp = static_cast<std::uint32_t>(frame.spp);
    base.tile_x = static_cast<std::uint32_t>(frame.tile_x);
    base.tile_y = static_cast<std::uint32_t>(frame.tile_y);
    base.tile_width = static_cast<std::uint32_t>(frame.tile_width);
    Recorder recorder(cmd, pipelines_, layout.shape, passes, sets, layout.pairs, base);
    vk::LazyPipeline& pipeline = frame.algorithm == Algorithm::pj1     ? *pipelines_.frame_pj1
                                 : frame.algorithm == Algorithm::pmj02 ? *pipelines_.frame_pmj02
                                                                       : *pipelines_.frame_sobol;
    recorder.index_step(pipeline.get(), 0, UINT64_MAX, frame.dtype == DType::float32, pipelines_.pairs_per_invocation);
    recorder.barrier(VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
    vk::check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
    submit_and_wait(cmd);
    read_back(passes, bindings, request, layout, out);
}

Layout Vulkan::layout_of(const Request& request) const {
    Layout layout;
    layout.pairs = pairs_of(request);
    layout.shape = layout.pairs > 1 ? vk::pairs_shape(context_.shape(), layout.pairs) : context_.shape();
    layout.row_bytes = std::uint64_t{8} * layout.pairs;
    layout.key_bytes = vk::key_bytes_per_seed(request);
    layout.pair_keys = layout.pairs > 1;
    return layout;
}

// The keys buffer, each pass's at an aligned offset: per seed pj-1's Philox key (the seed's
// words) or pmj02-1's scramble keys; for padded pairs, per seed and pair, the pair's sequence
// key, shuffle key and shuffled flag.
void Vulkan::write_keys(const std::uint64_t* seeds, const Request& request, const Layout& layout,
                        std::vector<Pass>& passes, Bindings& bindings) {
    const VkDeviceSize alignment = std::max<VkDeviceSize>(context_.limits().minStorageBufferOffsetAlignment, 16);
    bindings.owned.push_back(pool_.acquire(vk::lay_out_keys(passes, alignment, layout.key_bytes)));
    auto* keys = static_cast<std::uint32_t*>(bindings.owned[0]->mapped);
    // sobol-1's pair 0 is pmj02-1: its plain requests take pmj02-1's keys and kernel.
    const bool pmj02 = request.algorithm != Algorithm::pj1;
    const bool sobol = request.algorithm == Algorithm::sobol1;
    for (const Pass& p : passes) {
        std::uint32_t* k = keys + p.keys_offset / 4;
        for (std::uint32_t j = 0; j < p.seeds; ++j) {
            const std::uint64_t seed = seeds[p.seed_begin + j];
            if (layout.pair_keys) {
                glm::uvec4 domain_keys(0u);
                for (std::uint32_t d = 0; d < layout.pairs; ++d) {
                    const glm::uvec4 pair = padding::pair_of(seed, sobol ? d - d % 2 : d);
                    if (sobol && d % 2 == 0) {
                        domain_keys = sobol1::sobol1_keys(pair.x, pair.y);
                    }
                    const glm::uvec2 key = sobol   ? sobol1::sobol1_pair_key(domain_keys, d)
                                           : pmj02 ? padding::pmj02_pair_key(pair)
                                                   : pj1::pj1_key(pair.x, pair.y);
                    std::uint32_t* w = k + 4 * (std::size_t{j} * layout.pairs + d);
                    w[0] = key.x;
                    w[1] = key.y;
                    w[2] = pair.z;
                    w[3] = pair.w;
                }
            } else {
                const glm::uvec2 key = pmj02 ? pmj02::key_of(seed) : pj1::key_of(seed);
                k[2 * j] = key.x;
                k[2 * j + 1] = key.y;
            }
        }
    }
}

// Every chunk over the caller's own rows, when all can be imported; false (nothing kept) when
// one cannot.
bool Vulkan::import_chunks(const std::vector<Pass>& passes, const Request& request, const Layout& layout, void* out,
                           Bindings& bindings) {
    if (context_.import_alignment() == 0 || request.dtype == DType::float64) {
        return false;  // only 4-byte coordinates (uint32, float32) are the device's own layout
    }
    const std::uint64_t row = layout.row_bytes;
    for (const Pass& p : passes) {
        for (const vk::ChunkPlan& c : p.chunks) {
            if (!pool_.importable(reinterpret_cast<std::uintptr_t>(out) + c.out_row * row, c.rows * row)) {
                return false;
            }
        }
    }
    for (std::size_t pi = 0; pi < passes.size(); ++pi) {
        for (const vk::ChunkPlan& c : passes[pi].chunks) {
            bindings.owned.push_back(
                pool_.import_rows(static_cast<unsigned char*>(out) + c.out_row * row, c.rows * row));
            if (!bindings.owned.back()) {  // declined: drop what was imported
                bindings.owned.resize(1);
                bindings.pass_chunks.assign(passes.size(), {});
                return false;
            }
            bindings.pass_chunks[pi].push_back(bindings.owned.back().get());
        }
    }
    return true;
}

// Chunks: the caller's own memory where the driver can import it, else pooled mapped buffers.
void Vulkan::bind_chunks(const std::vector<Pass>& passes, const Request& request, const Layout& layout, void* out,
                         Bindings& bindings) {
    bindings.pass_chunks.assign(passes.size(), {});
    bindings.direct = import_chunks(passes, request, layout, out, bindings);
    if (bindings.direct) {
        return;
    }
    for (std::size_t pi = 0; pi < passes.size(); ++pi) {
        for (const vk::ChunkPlan& c : passes[pi].chunks) {
            bindings.owned.push_back(pool_.acquire(c.rows * layout.row_bytes));
            bindings.pass_chunks[pi].push_back(bindings.owned.back().get());
        }
    }
}

// One descriptor set per pass: its keys, and its chunks in the chunk slots.
vk::DescriptorPool Vulkan::make_sets(const std::vector<Pass>& passes, const Layout& layout, const Bindings& bindings,
                                     std::vector<VkDescriptorSet>& sets) {
    VkDevice device = context_.device();
    const std::uint32_t slots = context_.shape().chunk_slots;
    VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                   static_cast<std::uint32_t>(passes.size() * (slots + 1))};
    VkDescriptorPoolCreateInfo pool_info{};
    pool_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
    pool_info.maxSets = static_cast<std::uint32_t>(passes.size());
    pool_info.poolSizeCount = 1;
    pool_info.pPoolSizes = &pool_size;
    VkDescriptorPool pool_handle = VK_NULL_HANDLE;
    vk::check(vkCreateDescriptorPool(device, &pool_info, nullptr, &pool_handle), "vkCreateDescriptorPool");
    vk::DescriptorPool descriptor_pool(device, pool_handle);
    std::vector<VkDescriptorSetLayout> layouts(passes.size(), pipelines_.set_layout.get());
    sets.assign(passes.size(), VK_NULL_HANDLE);
    VkDescriptorSetAllocateInfo set_info{};
    set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    set_info.descriptorPool = pool_handle;
    set_info.descriptorSetCount = static_cast<std::uint32_t>(sets.size());
    set_info.pSetLayouts = layouts.data();
    vk::check(vkAllocateDescriptorSets(device, &set_info, sets.data()), "vkAllocateDescriptorSets");
    for (std::size_t pi = 0; pi < passes.size(); ++pi) {
        const Pass& p = passes[pi];
        const std::vector<HostBuffer*>& chunks = bindings.pass_chunks[pi];
        VkDescriptorBufferInfo keys{bindings.owned[0]->buffer.get(), p.keys_offset, layout.key_bytes * p.seeds};
        std::vector<VkDescriptorBufferInfo> chunk_infos(slots);
        for (std::uint32_t c = 0; c < slots; ++c) {
            // Slots past the pass's chunks repeat its first one; the shader never indexes them.
            const std::size_t used = c < p.chunks.size() ? c : 0;
            chunk_infos[c] = {chunks[used]->buffer.get(), chunks[used]->offset, p.chunks[used].rows * layout.row_bytes};
        }
        VkWriteDescriptorSet writes[2]{};
        writes[0].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        writes[0].dstSet = sets[pi];
        writes[0].dstBinding = 0;
        writes[0].descriptorCount = 1;
        writes[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[0].pBufferInfo = &keys;
        writes[1] = writes[0];
        writes[1].dstBinding = 1;
        writes[1].descriptorCount = slots;
        writes[1].pBufferInfo = chunk_infos.data();
        vkUpdateDescriptorSets(device, 2, writes, 0, nullptr);
    }
    return descriptor_pool;
}

// One command buffer for the whole request, begun, from a transient pool that `pool` owns.
VkCommandBuffer Vulkan::begin_commands(vk::CommandPool& pool) {
    VkDevice device = context_.device();
    VkCommandPoolCreateInfo pool_info{};
    pool_info.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pool_info.queueFamilyIndex = context_.queue_family();
    VkCommandPool pool_handle = VK_NULL_HANDLE;
    vk::check(vkCreateCommandPool(device, &pool_info, nullptr, &pool_handle), "vkCreateCommandPool");
    pool = vk::CommandPool(device, pool_handle);
    VkCommandBufferAllocateInfo command_info{};
    command_info.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    command_info.commandPool = pool_handle;
    command_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    command_info.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    vk::check(vkAllocateCommandBuffers(device, &command_info, &cmd), "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo begin{};
    begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vk::check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
    return cmd;
}

void Vulkan::record(VkCommandBuffer cmd, const std::vector<Pass>& passes, const std::vector<VkDescriptorSet>& sets,
                    const Request& request, const Layout& layout) {
    Recorder recorder(cmd, pipelines_, layout.shape, passes, sets, layout.pairs);
    const bool float32_in_shader = request.dtype == DType::float32;
    if (vk::uses_level_kernel(request, layout.shape)) {
        const std::uint64_t count = request.count;
        // Samples 0..3 (level 0) by the index kernel: the level kernel starts at level 1, where
        // every invocation has a parent pair, so its shader has no other path (llvmpipe runs
        // both sides of every branch, masked).
        recorder.index_step(pipelines_.index, 0, std::min<std::uint64_t>(count, 4), float32_in_shader && count <= 4);
        // Levels from 1 on, two at a time unless PPJ_VULKAN_LEVELS_PER_DISPATCH=1 (three, with 64
        // samples per invocation held at once, is slower on llvmpipe).
        recorder.level_steps(vk::level_steps(count, fuse_levels_, float32_in_shader));
    } else {
        const bool pmj02 = request.algorithm != Algorithm::pj1;  // sobol-1 without dimensions: pmj02-1
        vk::LazyPipeline& pairs = request.algorithm == Algorithm::sobol1 ? *pipelines_.pairs_sobol
                                  : pmj02                                ? *pipelines_.pairs_pmj02
                                                                         : *pipelines_.pairs_pj1;
        const vk::Pipeline& pipeline = layout.pairs > 1 ? pairs.get()
                                       : pmj02          ? pipelines_.pmj02->get()
                                                        : pipelines_.index;
        const std::uint32_t per_invocation = layout.pairs > 1 ? pipelines_.pairs_per_invocation
                                             : pmj02          ? pipelines_.pmj02_per_invocation
                                                              : 1;
        recorder.index_step(pipeline, request.offset, UINT64_MAX, float32_in_shader, per_invocation);
    }
    recorder.barrier(VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
    vk::check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
}

void Vulkan::submit_and_wait(VkCommandBuffer cmd) {
    VkDevice device = context_.device();
    VkFenceCreateInfo fence_info{};
    fence_info.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    VkFence fence_handle = VK_NULL_HANDLE;
    vk::check(vkCreateFence(device, &fence_info, nullptr, &fence_handle), "vkCreateFence");
    const vk::Fence fence(device, fence_handle);
    VkSubmitInfo submit{};
    submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        vk::check(vkQueueSubmit(context_.queue(), 1, &submit, fence_handle), "vkQueueSubmit");
    }
    vk::check(vkWaitForFences(device, 1, &fence_handle, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

// Into the caller's rows: nothing to do for imported memory; else a copy per chunk (uint32,
// float32) or the float64 conversion.
void Vulkan::read_back(const std::vector<Pass>& passes, const Bindings& bindings, const Request& request,
                       const Layout& layout, void* out) {
    if (bindings.direct) {
        vk::note_direct_write();
        return;
    }
    for (std::size_t pi = 0; pi < passes.size(); ++pi) {
        for (std::size_t c = 0; c < passes[pi].chunks.size(); ++c) {
            const vk::ChunkPlan& chunk = passes[pi].chunks[c];
            const auto* src = static_cast<const std::uint32_t*>(bindings.pass_chunks[pi][c]->mapped);
            const std::size_t values = static_cast<std::size_t>(chunk.rows) * 2 * layout.pairs;
            const std::size_t first = static_cast<std::size_t>(chunk.out_row) * 2 * layout.pairs;
            if (request.dtype == DType::float64) {
                convert(src, values, DType::float64, static_cast<double*>(out) + first);
            } else {
                std::memcpy(static_cast<std::uint32_t*>(out) + first, src, values * 4);
            }
        }
    }
}

}  // namespace

std::unique_ptr<VulkanBackend> make_vulkan_backend() {
    return std::make_unique<Vulkan>();
}

}  // namespace ppj
