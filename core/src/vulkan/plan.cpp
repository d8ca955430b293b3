// plan.cpp - the arithmetic of plan.hpp: chunk size, passes, level steps and dispatch grids.
#include "plan.hpp"

#include <algorithm>
#include <string>
#include <utility>

namespace ppj::vk {

std::uint32_t chunk_log2(std::uint64_t max_storage_buffer_range, std::uint64_t max_allocation) {
    const std::uint64_t chunk_bytes_limit = std::min(max_storage_buffer_range, max_allocation);
    std::uint32_t log2_chunk = 7;  // the device check guarantees room for 2 * kWorkgroup samples
    while (log2_chunk < 28 && (std::uint64_t{8} << (log2_chunk + 1)) <= chunk_bytes_limit) {
        ++log2_chunk;
    }
    return log2_chunk;
}

std::uint32_t chunk_slots(std::uint32_t max_per_stage_storage_buffers, std::uint32_t max_set_storage_buffers) {
    return std::min<std::uint32_t>({max_per_stage_storage_buffers - 1, max_set_storage_buffers - 1, 64});
}

bool uses_level_kernel(const Request& request, const Shape& shape) {
    const std::uint64_t chunk = std::uint64_t{1} << shape.log2_chunk;
    return request.algorithm == Algorithm::pj1 && pairs_of(request) == 1 && request.kernel != Kernel::index &&
           request.offset == 0 && request.count <= kMaxPassSamples &&
           ceil_div(request.count, chunk) <= shape.chunk_slots;
}

Shape pairs_shape(const Shape& shape, std::uint32_t pairs) {
    Shape out = shape;
    std::uint32_t log2_pairs = 0;
    while ((std::uint64_t{1} << log2_pairs) < pairs) {
        ++log2_pairs;
    }
    const std::uint32_t log2_workgroup = 6;  // kWorkgroup = 2^6
    out.log2_chunk = std::max(log2_workgroup, shape.log2_chunk > log2_pairs ? shape.log2_chunk - log2_pairs : 0u);
    return out;
}

std::uint32_t samples_per_invocation(const Shape& shape) {
    const std::uint32_t log2_workgroup = 6;  // kWorkgroup = 2^6
    const std::uint32_t room = shape.log2_chunk > log2_workgroup ? shape.log2_chunk - log2_workgroup : 0;
    return std::uint32_t{1} << std::min<std::uint32_t>(room, 3);
}

std::uint64_t key_bytes_per_seed(const Request& request) {
    return pairs_of(request) > 1 ? std::uint64_t{16} * pairs_of(request) : 8;
}

namespace {

// count <= chunk: whole seeds share a chunk.
void plan_shared_chunks(std::size_t seed_count, std::uint64_t count, const Shape& shape, std::vector<Pass>& passes) {
    const std::uint64_t chunk = std::uint64_t{1} << shape.log2_chunk;
    const std::uint64_t max_seeds = shape.max_groups[1];
    const std::uint64_t per_chunk = std::min<std::uint64_t>(chunk / count, max_seeds);
    const std::uint64_t per_pass = std::min<std::uint64_t>(per_chunk * shape.chunk_slots, max_seeds);
    for (std::uint64_t j0 = 0; j0 < seed_count; j0 += per_pass) {
        Pass p;
        p.seed_begin = j0;
        p.seeds = static_cast<std::uint32_t>(std::min<std::uint64_t>(per_pass, seed_count - j0));
        p.sample_begin = 0;
        p.samples = static_cast<std::uint32_t>(count);
        p.seeds_per_chunk = static_cast<std::uint32_t>(per_chunk);
        p.chunks_per_seed = 1;
        for (std::uint64_t c = 0; c * per_chunk < p.seeds; ++c) {
            const std::uint64_t seeds_here = std::min<std::uint64_t>(per_chunk, p.seeds - c * per_chunk);
            p.chunks.push_back({(j0 + c * per_chunk) * count, seeds_here * count});
        }
        passes.push_back(std::move(p));
    }
}

// count > chunk: one seed spans several chunks. A pass holds whole seeds when they fit in its
// chunk slots (always, for the level kernel: uses_level_kernel() checked), else a seed is cut
// into sample ranges (index kernel only).
void plan_spanning_chunks(std::size_t seed_count, std::uint64_t count, const Shape& shape, std::vector<Pass>& passes) {
    const std::uint64_t chunk = std::uint64_t{1} << shape.log2_chunk;
    const std::uint64_t max_seeds = shape.max_groups[1];
    const std::uint64_t per_seed = ceil_div(count, chunk);
    const bool whole = per_seed <= shape.chunk_slots && count <= kMaxPassSamples;
    // A cut seed's pieces start on a chunk, and each fits the shader's 32-bit sample counts.
    const std::uint64_t span = whole ? count : std::min(chunk * shape.chunk_slots, std::uint64_t{1} << 31);
    const std::uint64_t seeds_per_pass = whole ? std::min<std::uint64_t>(shape.chunk_slots / per_seed, max_seeds) : 1;
    for (std::uint64_t j0 = 0; j0 < seed_count; j0 += seeds_per_pass) {
        const std::uint64_t seeds_here = std::min<std::uint64_t>(seeds_per_pass, seed_count - j0);
        for (std::uint64_t i0 = 0; i0 < count; i0 += span) {
            Pass p;
            p.seed_begin = j0;
            p.seeds = static_cast<std::uint32_t>(seeds_here);
            p.sample_begin = i0;
            p.samples = static_cast<std::uint32_t>(std::min<std::uint64_t>(span, count - i0));
            p.seeds_per_chunk = 1;
            p.chunks_per_seed = static_cast<std::uint32_t>(ceil_div(p.samples, chunk));
            for (std::uint64_t j = 0; j < seeds_here; ++j) {
                for (std::uint64_t q = 0; q < p.chunks_per_seed; ++q) {
                    const std::uint64_t rows = std::min<std::uint64_t>(chunk, p.samples - q * chunk);
                    p.chunks.push_back({(j0 + j) * count + i0 + q * chunk, rows});
                }
            }
            passes.push_back(std::move(p));
        }
    }
}

}  // namespace

std::vector<Pass> plan_passes(std::size_t seed_count, const Request& request, const Shape& shape) {
    std::vector<Pass> passes;
    if (request.count == 0 || seed_count == 0) {
        return passes;
    }
    if (request.count <= (std::uint64_t{1} << shape.log2_chunk)) {
        plan_shared_chunks(seed_count, request.count, shape, passes);
    } else {
        plan_spanning_chunks(seed_count, request.count, shape, passes);
    }
    return passes;
}

std::uint64_t lay_out_keys(std::vector<Pass>& passes, std::uint64_t alignment, std::uint64_t key_bytes) {
    std::uint64_t bytes = 0;
    for (Pass& p : passes) {
        p.keys_offset = bytes;
        bytes = round_up(bytes + key_bytes * p.seeds, alignment);
    }
    return bytes;
}

std::vector<LevelStep> level_steps(std::uint64_t count, bool fuse_levels, bool float32_in_shader) {
    std::uint32_t levels = 0;  // levels with children below count: N = 4^0 .. 4^(levels - 1)
    for (std::uint64_t n = 1; n < count; n *= 4) {
        ++levels;
    }
    std::vector<LevelStep> steps;
    std::uint64_t n = 4;
    for (std::uint32_t lv = 1; lv < levels;) {
        // The levels pair up from the last one down, so the last two always go together: a
        // parent pair's children stay in registers as the next level's parents.
        const bool two = fuse_levels && (levels - lv) % 2 == 0;
        const std::uint32_t step_levels = two ? 2 : 1;
        const bool last = lv + step_levels == levels;
        // At the last level every parent is visited when float32 is asked (each converts
        // itself); otherwise only parents whose first child is inside the request. A two-level
        // step visits every parent of its first level (all its children are below count: the
        // next level has children).
        const bool convert = float32_in_shader && last;
        const std::uint64_t parents = (convert || two) ? n : std::min(n, count - n);
        LevelStep s;
        s.level = lv;
        s.two_levels = two;
        s.float32_out = convert;
        s.width = static_cast<std::uint32_t>(ceil_div(parents, 2));  // one invocation per parent pair
        steps.push_back(s);
        lv += step_levels;
        n *= two ? 16 : 4;
    }
    return steps;
}

Grid grid(std::uint64_t invocations, const Shape& shape) {
    const std::uint64_t groups = ceil_div(invocations, kWorkgroup);
    if (groups == 0) {
        return {};
    }
    const std::uint64_t x = std::min<std::uint64_t>(groups, shape.max_groups[0]);
    const std::uint64_t z = ceil_div(groups, x);
    if (z > shape.max_groups[2]) {
        throw BackendError("vulkan: " + std::to_string(groups) + " workgroups exceed the device's grid");
    }
    return {static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(z)};
}

}  // namespace ppj::vk
