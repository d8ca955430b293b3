// ppj_generate.comp - the Vulkan kernels of pj-1: compiled twice, with PPJ_KERNEL_LEVEL or
// PPJ_KERNEL_INDEX defined (core/src/vulkan/CMakeLists.txt).
//
// Level kernel (the parallel PJ of the seed paper): `first` writes sample 0 of every seed; then
// one dispatch per level N = 4^level, one invocation per parent s, which loads s once and
// stores its children N+s, 2N+s, 3N+s (those below `count`). The host records every level in
// one command buffer with a compute->compute barrier between levels.
// Index kernel: one invocation per sample of the window, each made from its ancestors by
// pj1_sample() (O(log4 i)), so any window [offset, offset + count) is one dispatch.
//
// Memory: a sample is one uvec2 (8 bytes), loaded and stored whole. A pass of seeds is spread
// over up to PPJ_CHUNKS (a specialization constant) storage buffers ("chunks") of at most
// 2^log2_chunk samples each, so requests past the device's maxStorageBufferRange work: either
// `seeds_per_chunk` whole seeds share a chunk (count <= chunk size), or one seed spans
// `chunks_per_seed` chunks. The host
// keeps every workgroup (64 samples of one seed, 64-aligned) inside one chunk, so the chunk
// index is dynamically uniform (shaderStorageBufferArrayDynamicIndexing suffices).
// Grid: x (with z for more than 65535 workgroups) runs over the samples of a seed, y over the
// seeds of the pass.
#version 450
#extension GL_GOOGLE_include_directive : require

#define PPJ_FN
#include "pj1.glsl"

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

// Descriptors in the chunk array: set by the host from the device's limits.
layout(constant_id = 0) const uint PPJ_CHUNKS = 1u;

// Philox keys (seed low word, high word) of the pass's seeds.
layout(std430, set = 0, binding = 0) readonly buffer Keys { uvec2 keys[]; };
// The samples, as raw uint32 pairs or (at the last step, when float32 is asked) float32 bits.
layout(std430, set = 0, binding = 1) buffer Chunk { uvec2 xy[]; } chunks[PPJ_CHUNKS];

layout(push_constant) uniform Step {
    uint level;            // level kernel: this level (N = 4^level)
    uint first;            // level kernel: 1 = write sample 0 of every seed (no level)
    uint parents;          // level kernel: parents s in [0, parents); index kernel: samples per seed
    uint count;            // level kernel: samples per seed; children at or past it are not made
    uint first_index;      // index kernel: sequence index of the pass's sample 0
    uint seeds;            // seeds in the pass (rows of the grid)
    uint seeds_per_chunk;  // >= 1
    uint chunks_per_seed;  // >= 1 (1 when seeds_per_chunk > 1)
    uint log2_chunk;       // a chunk holds 2^log2_chunk samples
    uint float32_out;      // 1: store float32 bits (u >> 8) * 2^-24 instead of raw words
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

void main() {
    uint j = gl_GlobalInvocationID.y;
    uint s = (gl_WorkGroupID.z * gl_NumWorkGroups.x + gl_WorkGroupID.x) * gl_WorkGroupSize.x +
             gl_LocalInvocationID.x;
    if (j >= step.seeds || s >= step.parents) {
        return;
    }
    uvec2 key = keys[j];
    uvec2 origin = seed_origin(j);
#if defined(PPJ_KERNEL_LEVEL)
    if (step.first == 1u) {
        store(origin, 0u, pj1_first(key));
        return;
    }
    uint n = 1u << (2u * step.level);
    uvec2 at = slot(origin, s);
    uvec2 parent = chunks[at.x].xy[at.y];
    if (step.float32_out == 1u) {
        // The last level: nothing reads the parent again, so it becomes output too.
        chunks[at.x].xy[at.y] = encode(parent);
    }
    uint child = n + s;
    if (child < step.count) {
        store(origin, child, pj1_child(parent, step.level, 1u, 0u, pj1_random(key, child)));
    }
    child += n;
    if (child < step.count) {
        uvec2 random_words = pj1_random(key, child);
        // The coin of the pair (2N+s, 3N+s) is bit 0 of the x word of 2N+s (pj1_coin).
        uint coin = random_words.x & 1u;
        store(origin, child, pj1_child(parent, step.level, 2u, coin, random_words));
        child += n;
        if (child < step.count) {
            store(origin, child, pj1_child(parent, step.level, 3u, coin, pj1_random(key, child)));
        }
    }
#elif defined(PPJ_KERNEL_INDEX)
    store(origin, s, pj1_sample(key, step.first_index + s));
#else
#error "define PPJ_KERNEL_LEVEL or PPJ_KERNEL_INDEX"
#endif
}
