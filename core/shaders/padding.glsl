// padding.glsl - padded dimensions: pair d of a sample, for any sequence (pj-1, pmj02-1).
//
// Pair 0 is the sequence itself. Pair d >= 1 is the same algorithm under its own seed, read at
// a shuffled index: the index goes through a nested uniform scramble (owen.glsl, as in B.
// Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020), which maps every aligned
// block of 2^m indices onto an aligned block of 2^m indices. Each pair so keeps the properties
// its sequence has on aligned blocks (pj-1: the 2^k grid on 4^k blocks; pmj02-1: every
// elementary interval on 2^m blocks), while the shuffle decorrelates pairs, which a new seed
// alone does not (samples of one index sit in related strata). docs/ALGORITHM.md states the same.
//
// Includable on its own: PPJ_FN defaults to nothing; a shader needs GL_GOOGLE_include_directive.
// The C++ side includes it through ppj/glsl.hpp. Changing what a function here returns
// is a new name for the padded output of every algorithm.

#ifndef PPJ_PADDING_GLSL
#define PPJ_PADDING_GLSL

#ifndef PPJ_FN
#define PPJ_FN
#endif

#include "owen.glsl"
#include "pj1.glsl"

// Pair `pair` of the sequence whose seed is (seed_lo, seed_hi), as (seed_lo, seed_hi, shuffle
// key, shuffled): pair 0 is (seed, 0, 0); pair d >= 1 takes words 0, 1, 2 of the Philox4x32-10
// block at counter (d, 0, 0, 0x70616430 "pad0") under the key (seed_lo, seed_hi), and 1.
PPJ_FN uvec4 ppj_padding_pair(uint seed_lo, uint seed_hi, uint pair) {
    if (pair == 0u) {
        return uvec4(seed_lo, seed_hi, 0u, 0u);
    }
    uvec4 block = pj1_philox4x32_10(uvec4(pair, 0u, 0u, 0x70616430u), uvec2(seed_lo, seed_hi));
    return uvec4(block.x, block.y, block.z, 1u);
}

// The index at which pair `pair_words` (ppj_padding_pair) reads its sequence for sample `index`.
PPJ_FN uint ppj_padding_index(uvec4 pair_words, uint index) {
    return (pair_words.w == 0u) ? index : ppj_owen_scramble(index, pair_words.z);
}

#endif  // PPJ_PADDING_GLSL
