// plan.hpp - how the Vulkan backend cuts a request: chunks, passes, level steps, dispatch grids.
//
// Pure arithmetic on the few device limits it depends on (no Vulkan call), so it is unit-tested
// without a driver (tests/cpp/test_vulkan_plan.cpp).
//
// A pass is one descriptor set: the Philox keys of its seeds and up to `chunk_slots` storage
// buffers ("chunks") of at most 2^log2_chunk samples (8 bytes each), laid out as the shader's
// slot() expects. Either whole seeds share a chunk (count <= chunk), or one seed spans several
// chunks; a seed longer than a pass can bind (index kernel only) is cut into sample ranges.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ppj/ppj.hpp"

namespace ppj::vk {

constexpr std::uint32_t kWorkgroup = 64;  // local_size_x of ppj_generate.comp (specialization constant 1)

// The most samples of one seed in one pass: the shader's count and width are uint32, so the
// whole index space (2^32 samples) is always cut into pieces.
constexpr std::uint64_t kMaxPassSamples = 0xffffffffu;

inline std::uint64_t ceil_div(std::uint64_t a, std::uint64_t b) {
    return (a + b - 1) / b;
}

inline std::uint64_t round_up(std::uint64_t value, std::uint64_t alignment) {
    return (value + alignment - 1) / alignment * alignment;
}

// The device limits a plan depends on.
struct Shape {
    std::uint32_t log2_chunk = 24;                        // a chunk holds 2^log2_chunk samples
    std::uint32_t chunk_slots = 64;                       // chunk descriptors per pass (the shader's PPJ_CHUNKS)
    std::uint32_t max_groups[3] = {65535, 65535, 65535};  // maxComputeWorkGroupCount
};

// log2 of the chunk: the largest power-of-two sample count that one descriptor can see
// (maxStorageBufferRange) and one allocation can hold, from 7 (2 * kWorkgroup samples: a
// workgroup of parent pairs) to 28 (so the shader's 32-bit slot arithmetic cannot wrap).
std::uint32_t chunk_log2(std::uint64_t max_storage_buffer_range, std::uint64_t max_allocation);

// Chunk descriptors per pass: one storage buffer binding is the keys, at most 64 chunks.
std::uint32_t chunk_slots(std::uint32_t max_per_stage_storage_buffers, std::uint32_t max_set_storage_buffers);

// Push constants of ppj_generate.comp (struct Step), in order.
struct Step {
    std::uint32_t level = 0;
    std::uint32_t width = 0;  // invocations per seed
    std::uint32_t count = 0;
    std::uint32_t first_index = 0;
    std::uint32_t seeds = 0;
    std::uint32_t seeds_per_chunk = 1;
    std::uint32_t chunks_per_seed = 1;
    std::uint32_t log2_chunk = 0;
    std::uint32_t float32_out = 0;
    std::uint32_t two_levels = 0;
    std::uint32_t pairs = 1;  // pairs kernels: pairs per sample
    // Frame kernels: the frame's map (frame.glsl) and the tile (row = pixel * spp + s).
    std::uint32_t frame_key_x = 0;  // the map's keys (ppj_frame_key)
    std::uint32_t frame_key_y = 0;
    std::uint32_t frame_levels = 0;
    std::uint32_t frame_block_log2 = 0;
    std::uint32_t frame_spp = 1;
    std::uint32_t tile_x = 0;
    std::uint32_t tile_y = 0;
    std::uint32_t tile_width = 1;
};

// A piece of the output: `rows` rows (8 bytes each on the device, 8 * pairs for padded pairs)
// that go to rows [out_row, out_row + rows) of the caller's output.
struct ChunkPlan {
    std::uint64_t out_row = 0;
    std::uint64_t rows = 0;
};

// Seeds [seed_begin, seed_begin + seeds), samples [sample_begin, sample_begin + samples) of
// each, spread over `chunks` as the shader's slot() expects.
struct Pass {
    std::uint64_t seed_begin = 0;
    std::uint32_t seeds = 0;
    std::uint64_t sample_begin = 0;
    std::uint32_t samples = 0;
    std::uint32_t seeds_per_chunk = 1;
    std::uint32_t chunks_per_seed = 1;
    std::vector<ChunkPlan> chunks;
    std::uint64_t keys_offset = 0;  // bytes into the keys buffer
};

// Whether the request runs on the level kernel: a pj-1 prefix (offset 0) without padding whose
// seed fits in one pass (its chunk slots, kMaxPassSamples), unless the index kernel is asked
// for. Every other pj-1 request takes the index kernel, which gives the same bits; pmj02-1 and
// padded pairs have kernels of their own, all sample by sample.
bool uses_level_kernel(const Request& request, const Shape& shape);

// The shape of a request whose rows are `pairs` samples (8 * pairs bytes): the same chunk bytes,
// so 2^log2_chunk / pairs rows (rounded down to a power of two), at least one workgroup
// (kWorkgroup rows; every device's maxStorageBufferRange, at least 2^27 bytes, holds 2^18 rows
// of 64 pairs).
Shape pairs_shape(const Shape& shape, std::uint32_t pairs);

// Consecutive samples (rows) per invocation of the pmj02 and pairs kernels in chunks of `shape`:
// 8 (the fastest on llvmpipe of 1..16: an invocation's own arithmetic costs more than a sample),
// fewer where a chunk holds fewer than 8 * kWorkgroup rows (a workgroup's rows must lie in one
// chunk).
std::uint32_t samples_per_invocation(const Shape& shape);

// Bytes of the keys of one seed in a pass: 8 (a uvec2), or 16 per pair for the pairs kernels.
std::uint64_t key_bytes_per_seed(const Request& request);

// The passes of a request for `seed_count` seeds (none when count or seed_count is 0).
std::vector<Pass> plan_passes(std::size_t seed_count, const Request& request, const Shape& shape);

// Sets each pass's keys_offset (key_bytes bytes per seed, each pass at a multiple of
// `alignment`) and returns the bytes of the keys buffer.
std::uint64_t lay_out_keys(std::vector<Pass>& passes, std::uint64_t alignment, std::uint64_t key_bytes = 8);

// One dispatch of the level kernel over every pass (a barrier before it): level 1 on, one
// level N -> 4N, or two (N -> 16N) when the levels are fused, the last two together.
struct LevelStep {
    std::uint32_t level = 0;
    bool two_levels = false;
    bool float32_out = false;  // the last step converts to float32 in the shader
    std::uint32_t width = 0;   // invocations per seed: parent pairs
};

// The level steps of a prefix of `count` samples (samples 0..3 come from the index kernel).
std::vector<LevelStep> level_steps(std::uint64_t count, bool fuse_levels, bool float32_in_shader);

// The workgroup grid of one dispatch of `invocations` per seed: x, folded into z past
// max_groups[0] (y is the pass's seeds). Throws BackendError past max_groups[2].
struct Grid {
    std::uint32_t x = 0;
    std::uint32_t z = 0;
};
Grid grid(std::uint64_t invocations, const Shape& shape);

}  // namespace ppj::vk
