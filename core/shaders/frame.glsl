// frame.glsl - frames: which samples of a frame's one sequence each pixel takes, so that the
// error of neighbouring pixels is spread as blue noise.
//
// A frame (seed, width, height, spp) reads ONE sequence, the one of its seed, of any algorithm.
// Pixel (x, y) takes the block of B = 2^block_log2 >= spp consecutive indices (its first spp)
// numbered by a nested uniform scramble of its Morton index in the Morton square of side
// 2^levels >= max(width, height). The four pixels of a 2x2 cell share an aligned block of 4B
// indices, those of a 4x4 cell one of 16B, and so on, so neighbouring pixels together hold a
// stratified set (for pmj02-1 an elementary net) and their errors cancel, as in the z-ordered
// samplers of A. G. M. Ahmed and P. Wonka, "Screen-Space Blue-Noise Diffusion of Monte Carlo
// Sampling Error via Hierarchical Ordering of Pixels", ACM TOG 39(6), 2020, and the blue-noise
// patterns of Blender Cycles 4.2. The scramble (a keyed trade of x and y per digit, then the base-2
// Owen scramble, owen.glsl, keyed by the frame's seed) removes the fixed pattern that the plain
// Morton order leaves (stripes). docs/ALGORITHM.md
// ("Frames") states the same, with the measurements behind the choice and test vectors.
//
// Each pair of a padded output (dimensions = D) then reads the sample index through its own
// padding (padding.glsl), exactly as `generate` does: a frame sample is `generate`'s sample at
// the mapped index.
//
// The common subset of GLSL 4.50 and C++ with GLM, like pj1.glsl; includable on its own
// (PPJ_FN defaults to nothing; a shader needs GL_GOOGLE_include_directive). The C++ side
// includes it through ppj/glsl.hpp. Changing what a function here returns is a new name for
// the frames of every algorithm.

#ifndef PPJ_FRAME_GLSL
#define PPJ_FRAME_GLSL

#ifndef PPJ_FN
#define PPJ_FN
#endif

#include "owen.glsl"
#include "pj1.glsl"

// The keys of a frame's index map: words 0 (the scramble) and 1 (the transpositions) of the
// Philox4x32-10 block at counter (0, 0, 0, 0x66726d30 "frm0") under the key (seed low word, seed
// high word). No sequence and no padded pair uses that counter, so the map's keys are unrelated
// to the samples it orders.
PPJ_FN uvec2 ppj_frame_key(uint seed_lo, uint seed_hi) {
    uvec4 block = pj1_philox4x32_10(uvec4(0u, 0u, 0u, 0x66726d30u), uvec2(seed_lo, seed_hi));
    return uvec2(block.x, block.y);
}

// Levels of the Morton square of a width x height frame: the smallest L with 2^L >= both
// (0 for a 1x1 frame). A frame fits the index space only for L <= 16 (the host checks).
PPJ_FN uint ppj_frame_levels(uint width, uint height) {
    uint side = (width > height) ? width : height;
    uint levels = 0u;
    while (levels < 16u && (1u << levels) < side) {
        ++levels;
    }
    return levels;
}

// log2 of a pixel's block: the smallest b with 2^b >= spp (0 for spp <= 1).
PPJ_FN uint ppj_frame_block_log2(uint spp) {
    uint b = 0u;
    while (b < 31u && (1u << b) < spp) {
        ++b;
    }
    return (b == 31u && (1u << b) < spp) ? 32u : b;
}

// The low 16 bits of v spread to the even bits (bit k to bit 2k).
PPJ_FN uint ppj_spread_bits(uint v) {
    v &= 0x0000FFFFu;
    v = (v | (v << 8u)) & 0x00FF00FFu;
    v = (v | (v << 4u)) & 0x0F0F0F0Fu;
    v = (v | (v << 2u)) & 0x33333333u;
    v = (v | (v << 1u)) & 0x55555555u;
    return v;
}

// The Morton (Z-order) index of (x, y), x, y < 2^16: bit 2k is bit k of x, bit 2k+1 bit k of y.
PPJ_FN uint ppj_morton(uint x, uint y) { return ppj_spread_bits(x) | (ppj_spread_bits(y) << 1u); }

// The block of pixel (x, y) in a frame of `levels` levels (x, y < 2^levels), a bijection of
// [0, 4^levels) that maps every aligned block of 4^k Morton indices (a 2^k x 2^k cell of pixels)
// onto an aligned block of 4^k blocks. The Morton index's 2 * levels bits (at the top of a word)
//   1. trade x and y in each base-4 digit where a keyed hash of the digits above says so (bit n of
//      `above` is a function of the bits above n alone, owen.glsl), so that neither axis is
//      favoured: without it, horizontal pairs of pixels always share an aligned block of 2B
//      indices and vertical pairs never do (an anisotropic spectrum);
//   2. go through the base-2 Owen scramble keyed by key.x.
// Both steps change a digit as a function of the digits above it only, so the map is nested.
PPJ_FN uint ppj_frame_block(uvec2 key, uint levels, uint x, uint y) {
    if (levels == 0u) {
        return 0u;
    }
    uint shift = 32u - 2u * levels;
    // In the bit-reversed domain (bit 0 the coarsest), where digit j's y and x are bits k and k + 1,
    // k = 30 - shift - 2j: bit k of `above` is a keyed hash of bits 0..k-1 alone (owen.glsl), the
    // digits above j. One reversal in and one out for both steps.
    uint reversed = bitfieldReverse(ppj_morton(x, y) << shift);
    uint above = ppj_owen_hash(reversed, key.y) ^ reversed;
    uint trade = (reversed ^ (reversed >> 1u)) & above & 0x55555555u;  // x != y, and the hash says so
    reversed ^= trade | (trade << 1u);
    return bitfieldReverse(ppj_owen_hash(reversed, key.x)) >> shift;
}

// The sequence index of sample `s` (0 <= s < spp <= 2^block_log2) of pixel (x, y): block * 2^block_log2 + s.
// The host checks that 4^levels * 2^block_log2 <= 2^32, so the index never wraps.
PPJ_FN uint ppj_frame_index(uvec2 key, uint levels, uint block_log2, uint x, uint y, uint s) {
    if (levels == 0u) {
        return s;
    }
    return (ppj_frame_block(key, levels, x, y) << block_log2) | s;
}

#endif  // PPJ_FRAME_GLSL
