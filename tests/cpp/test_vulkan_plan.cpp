// test_vulkan_plan.cpp - the Vulkan backend's plan (core/src/vulkan/plan.hpp) without a driver:
// chunk sizes from the device limits, passes and chunks past maxStorageBufferRange and past
// 65535 workgroups per axis, level steps, dispatch grids, and the device ranking.
//
// Every plan is checked against the shader's addressing (seed_origin() and slot() of
// ppj_generate.comp): each sample of each seed lands on exactly one output row, the right one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "vulkan/context.hpp"
#include "vulkan/plan.hpp"

namespace ppj::vk {
namespace {

// lavapipe: maxStorageBufferRange 2^27 bytes (2^24 samples), 65535 workgroups per axis.
Shape lavapipe_shape() {
    Shape s;
    s.log2_chunk = chunk_log2(std::uint64_t{1} << 27, std::uint64_t{1} << 31);
    s.chunk_slots = 64;
    return s;
}

Request request_of(std::uint64_t count, std::uint64_t offset = 0, Kernel kernel = Kernel::automatic) {
    Request r;
    r.count = count;
    r.offset = offset;
    r.kernel = kernel;
    return r;
}

// Where the shader puts sample i (pass-relative) of the pass's seed j: (chunk, slot).
struct Slot {
    std::uint64_t chunk;
    std::uint64_t row;
};
Slot slot_of(const Pass& p, std::uint32_t log2_chunk, std::uint64_t j, std::uint64_t i) {
    const std::uint64_t chunk0 = (j / p.seeds_per_chunk) * p.chunks_per_seed;
    const std::uint64_t row0 = (j % p.seeds_per_chunk) * p.samples;
    return {chunk0 + (i >> log2_chunk), row0 + (i & ((std::uint64_t{1} << log2_chunk) - 1))};
}

// The samples [0, samples) of a pass to check: all of them up to `probes`, else `probes` spread
// evenly, both sides of every chunk boundary and the last one.
std::vector<std::uint64_t> probe_samples(std::uint64_t samples, std::uint64_t chunk, std::uint64_t probes) {
    std::vector<std::uint64_t> out;
    const std::uint64_t step = samples > probes ? samples / probes : 1;
    for (std::uint64_t i = 0; i < samples; i += step) {
        out.push_back(i);
    }
    for (std::uint64_t b = chunk; b < samples; b += chunk) {
        out.push_back(b - 1);
        out.push_back(b);
    }
    out.push_back(samples - 1);
    return out;
}

// The plan's invariants; `probes` samples per seed are checked when a seed has more.
void expect_valid(const std::vector<Pass>& passes, std::size_t seed_count, const Request& request, const Shape& shape,
                  std::uint64_t probes = 4096) {
    const std::uint64_t chunk = std::uint64_t{1} << shape.log2_chunk;
    std::uint64_t next_row = 0;  // chunks, in plan order, cover the output exactly once
    std::uint64_t covered = 0;
    for (const Pass& p : passes) {
        ASSERT_GE(p.seeds, 1u);
        ASSERT_GE(p.samples, 1u);
        EXPECT_LE(p.seeds, shape.max_groups[1]) << "a pass's seeds are one grid axis";
        EXPECT_LE(p.chunks.size(), shape.chunk_slots);
        EXPECT_LE(p.sample_begin + p.samples, request.count);
        EXPECT_LT(request.offset + p.sample_begin, kIndexSpace) << "first_index is a uint32";
        EXPECT_TRUE(p.seeds_per_chunk == 1 || p.chunks_per_seed == 1);
        EXPECT_EQ(p.sample_begin % chunk, 0u) << "a cut seed's pieces start on a chunk";
        for (const ChunkPlan& c : p.chunks) {
            EXPECT_GE(c.rows, 1u);
            EXPECT_LE(c.rows, chunk) << "one descriptor sees at most a chunk";
            covered += c.rows;
        }
        // Every probed sample of every seed in the pass: its slot is inside its chunk, and the
        // chunk's row there is the sample's row in the caller's output.
        const std::vector<std::uint64_t> samples = probe_samples(p.samples, chunk, probes);
        for (std::uint64_t j = 0; j < p.seeds; ++j) {
            for (const std::uint64_t i : samples) {
                const Slot s = slot_of(p, shape.log2_chunk, j, i);
                ASSERT_LT(s.chunk, p.chunks.size()) << "seed " << j << " sample " << i;
                ASSERT_LT(s.row, p.chunks[s.chunk].rows) << "seed " << j << " sample " << i;
                ASSERT_EQ(p.chunks[s.chunk].out_row + s.row, (p.seed_begin + j) * request.count + p.sample_begin + i)
                    << "seed " << j << " sample " << i;
            }
        }
    }
    // Chunks tile the output: sorted by out_row they are contiguous.
    std::vector<ChunkPlan> all;
    for (const Pass& p : passes) {
        all.insert(all.end(), p.chunks.begin(), p.chunks.end());
    }
    std::sort(all.begin(), all.end(), [](const ChunkPlan& a, const ChunkPlan& b) { return a.out_row < b.out_row; });
    for (const ChunkPlan& c : all) {
        EXPECT_EQ(c.out_row, next_row);
        next_row = c.out_row + c.rows;
    }
    EXPECT_EQ(covered, std::uint64_t{seed_count} * request.count);
    EXPECT_EQ(next_row, std::uint64_t{seed_count} * request.count);
}

TEST(VulkanPlan, ChunkIsTheLargestPowerOfTwoOneDescriptorAndOneAllocationHold) {
    EXPECT_EQ(chunk_log2(std::uint64_t{1} << 27, std::uint64_t{1} << 31), 24u);  // lavapipe: 2^24 samples
    EXPECT_EQ(chunk_log2((std::uint64_t{1} << 27) - 1, std::uint64_t{1} << 31), 23u);
    EXPECT_EQ(chunk_log2(std::uint64_t{1} << 30, std::uint64_t{1} << 25), 22u);  // the allocation limit binds
    EXPECT_EQ(chunk_log2(1024, 1024), 7u);  // the smallest a usable device has: two workgroups
    EXPECT_EQ(chunk_log2(4294967295u, std::uint64_t{1} << 40), 28u);  // capped: 32-bit slot arithmetic
    EXPECT_EQ(chunk_slots(1u << 20, 1u << 20), 64u);
    EXPECT_EQ(chunk_slots(8, 1u << 20), 7u);  // one binding is the keys
    EXPECT_EQ(chunk_slots(1u << 20, 5), 4u);
}

TEST(VulkanPlan, NothingToDoForNoSamplesOrNoSeeds) {
    const Shape shape = lavapipe_shape();
    EXPECT_TRUE(plan_passes(0, request_of(16), shape).empty());
    EXPECT_TRUE(plan_passes(3, request_of(0), shape).empty());
}

TEST(VulkanPlan, OneSampleOfOneSeed) {
    const Shape shape = lavapipe_shape();
    const Request request = request_of(1);
    const auto passes = plan_passes(1, request, shape);
    ASSERT_EQ(passes.size(), 1u);
    ASSERT_EQ(passes[0].chunks.size(), 1u);
    EXPECT_EQ(passes[0].chunks[0].rows, 1u);
    EXPECT_TRUE(uses_level_kernel(request, shape));
    EXPECT_TRUE(level_steps(1, true, true).empty());  // sample 0 comes from the index kernel
    expect_valid(passes, 1, request, shape);
}

TEST(VulkanPlan, WholeSeedsShareAChunkUpToTheWorkgroupLimitPerAxis) {
    const Shape shape = lavapipe_shape();
    // 70,000 seeds of 16 samples: more seeds than 65535 grid rows, so two passes.
    const Request request = request_of(16);
    const auto passes = plan_passes(70000, request, shape);
    ASSERT_EQ(passes.size(), 2u);
    EXPECT_EQ(passes[0].seeds, 65535u);
    EXPECT_EQ(passes[1].seeds, 70000u - 65535u);
    expect_valid(passes, 70000, request, shape, 16);
    // 5 x (4^11 + 3): three seeds fill a 2^24-sample chunk, so two chunks in one pass.
    const Request big = request_of((std::uint64_t{1} << 22) + 3);
    const auto shared = plan_passes(5, big, shape);
    ASSERT_EQ(shared.size(), 1u);
    EXPECT_EQ(shared[0].seeds_per_chunk, 3u);
    EXPECT_EQ(shared[0].chunks.size(), 2u);
    expect_valid(shared, 5, big, shape);
}

TEST(VulkanPlan, ASeedPastMaxStorageBufferRangeSpansChunks) {
    const Shape shape = lavapipe_shape();
    // 4^13 = 2^26 samples: four 2^24-sample chunks, one pass, the level kernel.
    const Request request = request_of(std::uint64_t{1} << 26, 0, Kernel::level);
    const auto passes = plan_passes(1, request, shape);
    ASSERT_EQ(passes.size(), 1u);
    EXPECT_EQ(passes[0].chunks_per_seed, 4u);
    EXPECT_EQ(passes[0].chunks.size(), 4u);
    EXPECT_TRUE(uses_level_kernel(request, shape));
    expect_valid(passes, 1, request, shape);
    // Two seeds of 2^24 + 5: two chunks each, both seeds in one pass.
    const Request two = request_of((std::uint64_t{1} << 24) + 5);
    const auto both = plan_passes(2, two, shape);
    ASSERT_EQ(both.size(), 1u);
    EXPECT_EQ(both[0].chunks.size(), 4u);
    EXPECT_EQ(both[0].chunks[1].rows, 5u);
    expect_valid(both, 2, two, shape);
}

TEST(VulkanPlan, ASeedPastOnePassIsCutIntoSampleRangesOnTheIndexKernel) {
    Shape shape = lavapipe_shape();
    shape.chunk_slots = 3;  // a device with few storage buffers per stage
    const Request request = request_of(std::uint64_t{1} << 26, 0, Kernel::level);
    EXPECT_FALSE(uses_level_kernel(request, shape)) << "4 chunks do not fit 3 slots";
    const auto passes = plan_passes(2, request, shape);
    ASSERT_EQ(passes.size(), 4u);  // per seed: 3 chunks, then 1
    EXPECT_EQ(passes[0].samples, 3u << 24);
    EXPECT_EQ(passes[1].sample_begin, 3u << 24);
    EXPECT_EQ(passes[1].samples, 1u << 24);
    expect_valid(passes, 2, request, shape);
}

TEST(VulkanPlan, WindowsEndingAtTheEndOfTheIndexSpace) {
    const Shape shape = lavapipe_shape();
    for (const std::uint64_t count :
         {std::uint64_t{1}, std::uint64_t{70}, (std::uint64_t{1} << 24) + 5, std::uint64_t{1} << 31, kIndexSpace}) {
        const Request request = request_of(count, kIndexSpace - count, Kernel::level);
        // A window (offset > 0) runs the index kernel; so does the whole space (256 chunks).
        EXPECT_FALSE(uses_level_kernel(request, shape)) << count;
        const auto passes = plan_passes(1, request, shape);
        expect_valid(passes, 1, request, shape, 64);
    }
    // The whole index space on lavapipe: 256 chunks, cut into four passes of 64.
    const auto passes = plan_passes(1, request_of(kIndexSpace, 0, Kernel::index), shape);
    ASSERT_EQ(passes.size(), 4u);
    EXPECT_EQ(passes[3].sample_begin, 3u << 30);
}

// A GPU's maxStorageBufferRange is often 2^32 - 1 bytes: 2^28-sample chunks, so 2^32 samples
// would be 16 chunks, one pass; but the shader counts a pass's samples in 32 bits, so the whole
// index space is cut in two and runs on the index kernel.
TEST(VulkanPlan, TheWholeIndexSpaceIsCutSoAPassCountsInThirtyTwoBits) {
    Shape shape;
    shape.log2_chunk = chunk_log2(4294967295u, std::uint64_t{1} << 34);
    shape.chunk_slots = chunk_slots(1u << 20, 1u << 20);
    ASSERT_EQ(shape.log2_chunk, 28u);
    const Request whole = request_of(kIndexSpace, 0, Kernel::level);
    EXPECT_FALSE(uses_level_kernel(whole, shape));
    const auto passes = plan_passes(1, whole, shape);
    ASSERT_EQ(passes.size(), 2u);
    EXPECT_EQ(passes[0].samples, 1u << 31);
    EXPECT_EQ(passes[1].sample_begin, 1u << 31);
    expect_valid(passes, 1, whole, shape, 64);
    // One sample less fits one pass, and the level kernel.
    const Request almost = request_of(kIndexSpace - 1, 0, Kernel::level);
    EXPECT_TRUE(uses_level_kernel(almost, shape));
    const auto one = plan_passes(1, almost, shape);
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].chunks.size(), 16u);
    expect_valid(one, 1, almost, shape, 64);
    // Two seeds of 2^31 + 1: nine chunks each, both in one pass.
    const Request two = request_of((std::uint64_t{1} << 31) + 1);
    const auto both = plan_passes(2, two, shape);
    ASSERT_EQ(both.size(), 1u);
    EXPECT_EQ(both[0].chunks.size(), 18u);
    expect_valid(both, 2, two, shape, 64);
}

TEST(VulkanPlan, KeysOfEachPassStartAligned) {
    const Shape shape = lavapipe_shape();
    auto passes = plan_passes(70000, request_of(16), shape);
    const std::uint64_t bytes = lay_out_keys(passes, 256);
    ASSERT_EQ(passes.size(), 2u);
    EXPECT_EQ(passes[0].keys_offset, 0u);
    EXPECT_EQ(passes[1].keys_offset, round_up(8 * 65535, 256));
    EXPECT_EQ(bytes, round_up(passes[1].keys_offset + 8 * (70000 - 65535), 256));
}

// Levels 1.. of a prefix: one step per level, or paired from the last one down.
TEST(VulkanPlan, LevelSteps) {
    EXPECT_TRUE(level_steps(4, true, false).empty());  // samples 0..3: the index kernel
    {
        const auto steps = level_steps(5, true, false);  // level 1 only, sample 4: one parent pair
        ASSERT_EQ(steps.size(), 1u);
        EXPECT_EQ(steps[0].level, 1u);
        EXPECT_FALSE(steps[0].two_levels);
        EXPECT_EQ(steps[0].width, 1u);
    }
    {
        const auto steps = level_steps(5, true, true);  // float32: every parent converts itself
        ASSERT_EQ(steps.size(), 1u);
        EXPECT_TRUE(steps[0].float32_out);
        EXPECT_EQ(steps[0].width, 2u);
    }
    // 4^11: levels 1..10 in five fused steps (1-2, 3-4, ..., 9-10) or ten single ones.
    const std::uint64_t count = std::uint64_t{1} << 22;
    const auto fused = level_steps(count, true, true);
    ASSERT_EQ(fused.size(), 5u);
    for (std::size_t i = 0; i < fused.size(); ++i) {
        EXPECT_EQ(fused[i].level, 1 + 2 * i);
        EXPECT_TRUE(fused[i].two_levels);
        EXPECT_EQ(fused[i].float32_out, i + 1 == fused.size());
        EXPECT_EQ(fused[i].width, (std::uint64_t{4} << (4 * i)) / 2);
    }
    const auto single = level_steps(count, false, false);
    ASSERT_EQ(single.size(), 10u);
    for (std::size_t i = 0; i < single.size(); ++i) {
        EXPECT_EQ(single[i].level, 1 + i);
        EXPECT_FALSE(single[i].two_levels);
        EXPECT_FALSE(single[i].float32_out);
    }
    // 4^11 + 3: eleven levels, so level 1 alone, then pairs; the last level makes 3 children.
    const auto odd = level_steps(count + 3, true, false);
    ASSERT_EQ(odd.size(), 6u);
    EXPECT_FALSE(odd[0].two_levels);
    EXPECT_EQ(odd[1].level, 2u);
    EXPECT_TRUE(odd.back().two_levels);
    EXPECT_EQ(odd.back().level, 10u);
}

TEST(VulkanPlan, GridFoldsPast65535WorkgroupsIntoZ) {
    const Shape shape = lavapipe_shape();
    EXPECT_EQ(grid(1, shape).x, 1u);
    EXPECT_EQ(grid(1, shape).z, 1u);
    EXPECT_EQ(grid(64 * 65535, shape).x, 65535u);
    EXPECT_EQ(grid(64 * 65535, shape).z, 1u);
    const Grid folded = grid(64 * 65535 + 1, shape);
    EXPECT_EQ(folded.x, 65535u);
    EXPECT_EQ(folded.z, 2u);
    const Grid space = grid(std::uint64_t{1} << 31, shape);  // the largest pass of the index space
    EXPECT_GE(std::uint64_t{space.x} * space.z * kWorkgroup, std::uint64_t{1} << 31);
    Shape small = shape;
    small.max_groups[2] = 1;
    try {
        (void)grid(64 * 65535 + 1, small);
        FAIL() << "no error past the device's grid";
    } catch (const BackendError& e) {
        EXPECT_NE(std::string(e.what()).find("workgroups exceed the device's grid"), std::string::npos) << e.what();
    }
}

TEST(VulkanDeviceRank, PrefersDiscreteOverIntegratedOverVirtualOverCpu) {
    EXPECT_GT(device_rank(VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU), device_rank(VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU));
    EXPECT_GT(device_rank(VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU), device_rank(VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU));
    EXPECT_GT(device_rank(VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU), device_rank(VK_PHYSICAL_DEVICE_TYPE_CPU));
    EXPECT_GT(device_rank(VK_PHYSICAL_DEVICE_TYPE_CPU), device_rank(VK_PHYSICAL_DEVICE_TYPE_OTHER));
    EXPECT_STREQ(device_type_name(VK_PHYSICAL_DEVICE_TYPE_CPU), "CPU");
}

}  // namespace
}  // namespace ppj::vk
