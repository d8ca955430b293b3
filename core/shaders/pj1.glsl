// pj1.glsl - the definition of the sequence pj-1, written once for the host and the shaders.
//
// Progressive jittered sampling after P. Christensen, A. Kensler, C. Kilpatrick, "Progressive
// Multi-Jittered Sample Sequences", Computer Graphics Forum 37(4), 2018, in uint32 fixed point
// (a coordinate u stands for u / 2^32), with its random numbers drawn from the counter-based
// generator Philox4x32-10 (J. Salmon, M. Moraes, R. Dror, D. Shaw, "Parallel Random Numbers: As
// Easy as 1, 2, 3", SC 2011) keyed by the 64-bit seed. docs/ALGORITHM.md states the same in prose.
//
// The file is written in the common subset of GLSL 4.50 and C++ with GLM, which mirrors GLSL's
// names: the C++ side includes it through ppj/glsl.hpp, which defines PPJ_FN and the GLSL
// integer types; a shader includes it on its own (`#include "ppj/pj1.glsl"` with
// GL_GOOGLE_include_directive; PPJ_FN defaults to nothing). Keep it to uint, uvec2, uvec4,
// umulExtended and plain control flow.
// Changing what any function here returns for any input is a new algorithm name (pj-2).

#ifndef PPJ_PJ1_GLSL
#define PPJ_PJ1_GLSL

#ifndef PPJ_FN
#define PPJ_FN
#endif

// Philox4x32 with 10 rounds: multipliers and Weyl key increments of the published generator.
// Checked against the published known-answer vectors in tests/cpp/test_sequence.cpp.
PPJ_FN uvec4 pj1_philox4x32_10(uvec4 counter, uvec2 key) {
    for (uint r = 0u; r < 10u; ++r) {
        if (r > 0u) {
            key += uvec2(0x9E3779B9u, 0xBB67AE85u);
        }
        uint hi0;
        uint lo0;
        uint hi1;
        uint lo1;
        umulExtended(0xD2511F53u, counter.x, hi0, lo0);
        umulExtended(0xCD9E8D57u, counter.z, hi1, lo1);
        counter = uvec4(hi1 ^ counter.y ^ key.x, lo1, hi0 ^ counter.w ^ key.y, lo0);
    }
    return counter;
}

// The key of a sequence: the seed's low 32 bits, then its high 32 bits.
PPJ_FN uvec2 pj1_key(uint seed_lo, uint seed_hi) { return uvec2(seed_lo, seed_hi); }

// The two random words (dimension 0: x, dimension 1: y) of sample `index`. One Philox block
// serves the samples 2m and 2m+1: its words 0,1 go to 2m and its words 2,3 to 2m+1.
PPJ_FN uvec2 pj1_random(uvec2 key, uint index) {
    uvec4 block = pj1_philox4x32_10(uvec4(index >> 1u, 0u, 0u, 0u), key);
    return ((index & 1u) == 0u) ? uvec2(block.x, block.y) : uvec2(block.z, block.w);
}

// The coin of the pair (2N+s, 3N+s) at level N: bit 0 of the x word of sample 2N+s, which the
// jitter of that sample never uses (a level-k jitter keeps only the top 31-k bits of a word).
// `first_of_pair` is 2N+s; both members of the pair pass it, so the coin is keyed on the parent
// s and the level together.
PPJ_FN uint pj1_coin(uvec2 key, uint first_of_pair) { return pj1_random(key, first_of_pair).x & 1u; }

// Sample 0: uniform in the unit square, all 32 bits of each word.
PPJ_FN uvec2 pj1_first(uvec2 key) { return pj1_random(key, 0u); }

// One child of `parent` at level `level` (N = 4^level, 0 <= level <= 15; the parent is one of
// the first N samples and sits in one cell of the 2^level x 2^level grid).
//   which = 1: sample N+s, in the sub-quadrant diagonally opposite the parent's;
//   which = 2: sample 2N+s, in one of the two other sub-quadrants: the one that keeps the
//              parent's x half when coin = 1, the one that keeps its y half when coin = 0;
//   which = 3: sample 3N+s, in the last sub-quadrant (diagonally opposite that of 2N+s).
// The cell bits (top `level` bits) are the parent's, the sub-quadrant bit is bit 31-level, and
// the top 31-level bits of the random words jitter the child inside its sub-quadrant.
PPJ_FN uvec2 pj1_child(uvec2 parent, uint level, uint which, uint coin, uvec2 random_words) {
    uint bit = 31u - level;
    uvec2 cell = (level == 0u) ? uvec2(0u, 0u) : (parent & uvec2(0xFFFFFFFFu << (32u - level)));
    uvec2 side = (parent >> bit) & uvec2(1u, 1u);
    uvec2 quadrant = side ^ uvec2(1u, 1u);
    if (which == 2u) {
        quadrant = (coin == 1u) ? uvec2(side.x, quadrant.y) : uvec2(quadrant.x, side.y);
    } else if (which == 3u) {
        quadrant = (coin == 1u) ? uvec2(quadrant.x, side.y) : uvec2(side.x, quadrant.y);
    }
    return cell | (quadrant << bit) | (random_words >> (level + 1u));
}

// Sample `index` alone, from its ancestors: the parent of a level-k sample i is i mod 4^k, so
// the chain from sample 0 down to i adds one nonzero base-4 digit of i at a time, lowest first.
// At most 16 steps (indices are below 2^32 = 4^16), each one or two Philox blocks.
PPJ_FN uvec2 pj1_sample(uvec2 key, uint index) {
    uvec2 point = pj1_first(key);
    uint prefix = 0u;
    for (uint level = 0u; level < 16u; ++level) {
        uint which = (index >> (2u * level)) & 3u;
        if (which != 0u) {
            uint n = 1u << (2u * level);
            prefix += which * n;
            uvec2 random_words = pj1_random(key, prefix);
            uint coin = (which == 3u) ? pj1_coin(key, prefix - n) : (random_words.x & 1u);
            point = pj1_child(point, level, which, coin, random_words);
        }
        if ((index >> (2u * level)) <= 3u) {
            break;
        }
    }
    return point;
}

#endif  // PPJ_PJ1_GLSL
