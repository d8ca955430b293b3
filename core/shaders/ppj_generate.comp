// ppj_generate.comp - the Vulkan kernels: compiled once per kernel, with one of PPJ_KERNEL_LEVEL,
// PPJ_KERNEL_INDEX (pj-1), PPJ_KERNEL_PMJ02 (pmj02-1), PPJ_KERNEL_PAIRS_PJ1,
// PPJ_KERNEL_PAIRS_PMJ02 or PPJ_KERNEL_PAIRS_SOBOL (padded pairs; sobol-1's domains) defined
// (core/src/vulkan/CMakeLists.txt).
//
// Level kernel (the parallel PJ of the seed paper): the host writes samples 0..3 (level 0) with
// the index kernel; then one dispatch per level N = 4^level >= 4, which makes the children
// N+s, 2N+s, 3N+s (those below `count`) of every parent s it is given. One invocation takes
// the two parents s, s+1 (s even): their children at N+s and N+s+1 draw their random words
// from one Philox block (pj1_random), so each block is computed once. The host pairs the
// levels (the last two together): with two_levels, one invocation also makes the children at
// level + 1 of its parents' children, held in registers, so the samples of the level between
// are stored once and never loaded back. The host records every step in one command buffer
// with a compute->compute barrier between steps.
// llvmpipe (lavapipe) runs every load and store one lane and one 32-bit word at a time, and
// both sides of every branch (masked): memory operations and branches bound it more than
// arithmetic (bench/README.md). So the level kernel has one path, its only branches are the
// bound checks, the last level's float32 re-store of the parents and the second level of a
// step, and the children are written out per `which` (a loop filling arrays is slower there).
// Index kernel: one invocation per sample of the window, each made from its ancestors by
// pj1_sample() (O(log4 i)), so any window [offset, offset + count) is one dispatch.
// pmj02 kernel: the same for pmj02-1, pmj02_sample() (two hashes of the index, no level
// structure); the keys are the scramble keys, computed on the host.
// Pairs kernels (dimensions = D >= 2): one invocation per sample, which makes its D pairs: pair d
// is the sample of its sequence at the pair's shuffled index (padding.glsl). Frame kernels
// (PPJ_KERNEL_FRAME_PJ1, PPJ_KERNEL_FRAME_PMJ02; any D, 1 included) are the pairs kernels with
// row r of the tile read at the frame's index of r (frame.glsl) rather than at first_index + r. A row is then D
// uvec2, and the host's chunks count rows of D * 8 bytes. The keys buffer holds per (seed, pair)
// the pair's sequence key, shuffle key and shuffled flag, computed on the host. sobol-1 (dimensions
// >= 2) is the same kernel over its domains (sobol.glsl): pair d's keys are its half of its
// domain's four keys and its shuffle the domain's; an even pair is pmj02_sample, an odd one
// Sobol' dimensions 2 and 3 (sobol1_sample). Without dimensions sobol-1 is the pmj02 kernel.
//
// Memory: a sample is one uvec2 (8 bytes), loaded and stored whole. (Two as one uvec4 where
// aligned cost a branch on the slot's parity, slower on llvmpipe; one uint64_t per sample,
// with shaderInt64, was slower too.) A pass of seeds is spread over up to PPJ_CHUNKS (a
// specialization constant) storage buffers ("chunks") of at most 2^log2_chunk samples each,
// so requests past the device's maxStorageBufferRange work: either `seeds_per_chunk` whole
// seeds share a chunk (count <= chunk size), or one seed spans `chunks_per_seed` chunks. The
// host keeps every workgroup (64 samples or sample pairs of one seed, aligned; the size is
// specialization constant 1) inside one chunk, so the chunk index is dynamically uniform
// (shaderStorageBufferArrayDynamicIndexing suffices).
// Grid: x (with z for more than 65535 workgroups) runs over the samples of a seed, y over the
// seeds of the pass.
#version 450
#extension GL_GOOGLE_include_directive : require

#define PPJ_FN
#include "pj1.glsl"
// Frames: the pairs kernels at the indices of a frame's map (frame.glsl) instead of a window.
#if defined(PPJ_KERNEL_FRAME_PJ1)
#define PPJ_KERNEL_PAIRS_PJ1 1
#define PPJ_FRAME 1
#endif
#if defined(PPJ_KERNEL_FRAME_PMJ02)
#define PPJ_KERNEL_PAIRS_PMJ02 1
#define PPJ_FRAME 1
#endif
#if defined(PPJ_KERNEL_FRAME_SOBOL)
#define PPJ_KERNEL_PAIRS_SOBOL 1
#define PPJ_FRAME 1
#endif
#if defined(PPJ_KERNEL_PMJ02) || defined(PPJ_KERNEL_PAIRS_PJ1) || defined(PPJ_KERNEL_PAIRS_PMJ02) || \
    defined(PPJ_KERNEL_PAIRS_SOBOL)
#include "padding.glsl"
#include "pmj02.glsl"
#endif
#if defined(PPJ_KERNEL_PAIRS_SOBOL)
#include "sobol.glsl"
#endif
#if defined(PPJ_KERNEL_PAIRS_PJ1) || defined(PPJ_KERNEL_PAIRS_PMJ02) || defined(PPJ_KERNEL_PAIRS_SOBOL)
#define PPJ_PAIRS 1
#endif
#if defined(PPJ_FRAME)
#include "frame.glsl"
#endif

layout(local_size_x_id = 1, local_size_y = 1, local_size_z = 1) in;

// Descriptors in the chunk array: set by the host from the device's limits.
layout(constant_id = 0) const uint PPJ_CHUNKS = 1u;
// pmj02 kernel: consecutive samples per invocation (a workgroup's fit in one chunk).
layout(constant_id = 2) const uint PPJ_PER_INVOCATION = 1u;

#if defined(PPJ_PAIRS)
// Per seed of the pass and pair (seed j, pair d at j * pairs + d): the pair's sequence key (x, y),
// shuffle key (z) and shuffled flag (w).
layout(std430, set = 0, binding = 0) readonly buffer Keys { uvec4 keys[]; };
#else
// The keys of the pass's seeds: pj-1's Philox key (seed low word, high word), or pmj02-1's
// scramble keys.
layout(std430, set = 0, binding = 0) readonly buffer Keys { uvec2 keys[]; };
#endif
// The samples, as raw uint32 pairs or (at the last step, when float32 is asked) float32 bits.
layout(std430, set = 0, binding = 1) buffer Chunk { uvec2 xy[]; } chunks[PPJ_CHUNKS];

layout(push_constant) uniform Step {
    uint level;            // level kernel: this level (N = 4^level)
    uint width;            // invocations per seed (x): parent pairs, samples, or groups of samples
    uint count;            // level kernel: samples per seed; children at or past it are not made
    uint first_index;      // index kernel: sequence index of the pass's sample 0
    uint seeds;            // seeds in the pass (rows of the grid)
    uint seeds_per_chunk;  // >= 1
    uint chunks_per_seed;  // >= 1 (1 when seeds_per_chunk > 1)
    uint log2_chunk;       // a chunk holds 2^log2_chunk samples
    uint float32_out;      // 1: store float32 bits (u >> 8) * 2^-24 instead of raw words
    uint two_levels;       // level kernel: 1 = this level and the next in one dispatch
    uint pairs;            // pairs kernels: pairs per sample (a row is `pairs` uvec2)
    uint frame_key_x;      // frame kernels: the map's keys (ppj_frame_key)
    uint frame_key_y;
    uint frame_levels;     // levels of the frame's Morton square
    uint frame_block_log2; // log2 of a pixel's block of indices
    uint frame_spp;        // samples per pixel (rows per pixel), >= 1
    uint tile_x;           // the tile's first pixel
    uint tile_y;
    uint tile_width;       // pixels per tile row, >= 1
} step;

// Where the samples of the pass's seed j begin: (first chunk, first slot in it). One division
// per invocation: llvmpipe has no vector integer division and runs it lane by lane.
uvec2 seed_origin(uint j) {
    return uvec2((j / step.seeds_per_chunk) * step.chunks_per_seed, (j % step.seeds_per_chunk) * step.count);
}

// Where sample i of the seed whose origin is `origin` lives: (chunk, slot).
uvec2 slot(uvec2 origin, uint i) {
    return origin + uvec2(i >> step.log2_chunk, i & ((1u << step.log2_chunk) - 1u));
}

uvec2 encode(uvec2 u) {
    if (step.float32_out == 1u) {
        // Exact: a 24-bit integer times 2^-24; never 1.0. Same as to_float32() in output.hpp.
        return floatBitsToUint(vec2(u >> 8u) * (1.0 / 16777216.0));
    }
    return u;
}

void store(uvec2 origin, uint i, uvec2 u) {
    uvec2 at = slot(origin, i);
    chunks[at.x].xy[at.y] = encode(u);
}

#if defined(PPJ_KERNEL_LEVEL)
// pj1_random(key, i) and pj1_random(key, i + 1) for an even i: the two halves of the one Philox
// block that pj1_random draws for both (block i/2: words 0,1 for i, words 2,3 for i + 1).
void random_pair(uvec2 key, uint even_index, out uvec2 first, out uvec2 second) {
    uvec4 block = pj1_philox4x32_10(uvec4(even_index >> 1u, 0u, 0u, 0u), key);
    first = block.xy;
    second = block.zw;
}

// Child `which` (1..3) at `level` >= 1 (N = 4^level, even) of the parents s and s + 1 (s
// even): the children which*N + s and which*N + s + 1 share a Philox block. Both are made
// and returned; those below `count` are stored. `coin0`/`coin1` carry the pair's coins from
// which = 2 to which = 3.
void child_pair(uvec2 origin, uvec2 key, uint level, uint s, uint which, uvec2 parent0, uvec2 parent1,
                inout uint coin0, inout uint coin1, out uvec2 child0, out uvec2 child1) {
    uint child = which * (1u << (2u * level)) + s;
    uvec2 random0;
    uvec2 random1;
    random_pair(key, child, random0, random1);
    if (which == 2u) {
        coin0 = random0.x & 1u;  // pj1_coin(key, 2N + s)
        coin1 = random1.x & 1u;  // pj1_coin(key, 2N + s + 1)
    }
    child0 = pj1_child(parent0, level, which, coin0, random0);
    child1 = pj1_child(parent1, level, which, coin1, random1);
    if (child < step.count) {
        uvec2 to = slot(origin, child);
        chunks[to.x].xy[to.y] = encode(child0);
        if (child + 1u < step.count) {
            chunks[to.x].xy[to.y + 1u] = encode(child1);
        }
    }
}

// The children N+s.., 2N+s.., 3N+s.. of the parents s and s + 1 (a: which = 1, b: 2, c: 3).
// Written out, with no loop or array: a loop filling arrays is slower on llvmpipe.
void children_of(uvec2 origin, uvec2 key, uint level, uint s, uvec2 parent0, uvec2 parent1, out uvec2 a0,
                 out uvec2 a1, out uvec2 b0, out uvec2 b1, out uvec2 c0, out uvec2 c1) {
    uint coin0 = 0u;
    uint coin1 = 0u;
    child_pair(origin, key, level, s, 1u, parent0, parent1, coin0, coin1, a0, a1);
    child_pair(origin, key, level, s, 2u, parent0, parent1, coin0, coin1, b0, b1);
    child_pair(origin, key, level, s, 3u, parent0, parent1, coin0, coin1, c0, c1);
}

// Level >= 1: the parents s and s + 1 (s even) are loaded and their children made; with
// two_levels, also the children at level + 1 of the four pairs s, N+s, 2N+s, 3N+s (all below
// 4N), from registers: the pairs N+s.. are never stored raw and loaded back.
void children_of_pair(uvec2 origin, uvec2 key, uint s) {
    uvec2 at = slot(origin, s);
    uvec2 parent0 = chunks[at.x].xy[at.y];
    uvec2 parent1 = chunks[at.x].xy[at.y + 1u];
    if (step.float32_out == 1u) {  // the last level: the parents are output now
        chunks[at.x].xy[at.y] = encode(parent0);
        chunks[at.x].xy[at.y + 1u] = encode(parent1);
    }
    uint level = step.level;
    uvec2 a0, a1, b0, b1, c0, c1;
    children_of(origin, key, level, s, parent0, parent1, a0, a1, b0, b1, c0, c1);
    if (step.two_levels == 1u) {
        uint n = 1u << (2u * level);
        uvec2 u0, u1, u2, u3, u4, u5;  // the grandchildren: stored, not needed here
        children_of(origin, key, level + 1u, s, parent0, parent1, u0, u1, u2, u3, u4, u5);
        children_of(origin, key, level + 1u, n + s, a0, a1, u0, u1, u2, u3, u4, u5);
        children_of(origin, key, level + 1u, 2u * n + s, b0, b1, u0, u1, u2, u3, u4, u5);
        children_of(origin, key, level + 1u, 3u * n + s, c0, c1, u0, u1, u2, u3, u4, u5);
    }
}
#endif

#if defined(PPJ_KERNEL_PMJ02)
// Samples first_index + first .. of the seed with keys `key`, PPJ_PER_INVOCATION of them (those
// below count). Several per invocation: on llvmpipe the invocation's own arithmetic (the seed's
// origin, a division done lane by lane) cost more than one pmj02-1 sample.
void pmj02_samples(uvec2 origin, uvec2 key, uint first) {
    uvec2 at = slot(origin, first);
    for (uint k = 0u; k < PPJ_PER_INVOCATION; ++k) {
        if (first + k < step.count) {
            chunks[at.x].xy[at.y + k] = encode(pmj02_sample(key, step.first_index + first + k));
        }
    }
}
#endif

#if defined(PPJ_FRAME)
// The sequence index of the tile's row `row` (row = pixel * spp + s, the tile's pixels in C order).
uint sample_index(uint row) {
    uint pixel = row / step.frame_spp;
    uint s = row - pixel * step.frame_spp;
    uint ty = pixel / step.tile_width;
    uint tx = pixel - ty * step.tile_width;
    return ppj_frame_index(uvec2(step.frame_key_x, step.frame_key_y), step.frame_levels, step.frame_block_log2, step.tile_x + tx,
                           step.tile_y + ty, s);
}
#elif defined(PPJ_PAIRS)
// The sequence index of row `row` of a window: the row itself (first_index is the window's offset).
uint sample_index(uint row) { return row; }
#endif

#if defined(PPJ_PAIRS)
// The pairs of samples first_index + first .. (PPJ_PER_INVOCATION of them, those below count)
// of the pass's seed j, into rows first ..: pair by pair, each pair's keys loaded once.
void pairs_of_samples(uvec2 origin, uint j, uint first) {
    uvec2 at = slot(origin, first);
    for (uint d = 0u; d < step.pairs; ++d) {
        uvec4 pair = keys[j * step.pairs + d];
        for (uint k = 0u; k < PPJ_PER_INVOCATION; ++k) {
            if (first + k < step.count) {
                uint shuffled = ppj_padding_index(uvec4(0u, 0u, pair.z, pair.w), sample_index(step.first_index + first + k));
#if defined(PPJ_KERNEL_PAIRS_PJ1)
                uvec2 u = pj1_sample(pair.xy, shuffled);
#elif defined(PPJ_KERNEL_PAIRS_SOBOL)
                uvec2 u = sobol1_sample(pair.xy, d, shuffled);
#else
                uvec2 u = pmj02_sample(pair.xy, shuffled);
#endif
                chunks[at.x].xy[(at.y + k) * step.pairs + d] = encode(u);
            }
        }
    }
}
#endif

void main() {
    uint j = gl_GlobalInvocationID.y;
    uint s = (gl_WorkGroupID.z * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x +
             gl_LocalInvocationID.x;
    if (j >= step.seeds || s >= step.width) {
        return;
    }
    uvec2 origin = seed_origin(j);
#if defined(PPJ_KERNEL_LEVEL)
    children_of_pair(origin, keys[j], 2u * s);
#elif defined(PPJ_KERNEL_INDEX)
    store(origin, s, pj1_sample(keys[j], step.first_index + s));
#elif defined(PPJ_KERNEL_PMJ02)
    pmj02_samples(origin, keys[j], s * PPJ_PER_INVOCATION);
#elif defined(PPJ_PAIRS)
    pairs_of_samples(origin, j, s * PPJ_PER_INVOCATION);
#else
#error "define PPJ_KERNEL_LEVEL, PPJ_KERNEL_INDEX, PPJ_KERNEL_PMJ02, a PPJ_KERNEL_PAIRS_ or a PPJ_KERNEL_FRAME_ kernel"
#endif
}
