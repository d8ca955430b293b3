// padding.hpp - padded dimensions (core/shaders/padding.glsl) for C++: pair d of a sample of
// pj-1 or pmj02-1 is that sequence under the pair's seed, read at the pair's shuffled index.
#pragma once

#include <cstdint>

#include "pmj02.hpp"
#include "ppj/sample.hpp"
#include "sequence.hpp"

namespace ppj::padding {

// (pair seed low word, high word, shuffle key, shuffled) of pair `pair` of the sequence `seed`.
inline uvec4 pair_of(std::uint64_t seed, uint pair) {
    return ppj_padding_pair(static_cast<uint>(seed), static_cast<uint>(seed >> 32), pair);
}

// The 64-bit seed of a pair (pair 0: the sequence's own seed).
inline std::uint64_t pair_seed(uvec4 pair_words) {
    return static_cast<std::uint64_t>(pair_words.x) | (static_cast<std::uint64_t>(pair_words.y) << 32);
}

// Pair `pair_words` of sample `index` of pj-1: the pj-1 key is the pair's seed itself.
inline uvec2 pj1_pair_sample(uvec4 pair_words, uint index) {
    return pj1::pj1_sample(pj1::pj1_key(pair_words.x, pair_words.y), ppj_padding_index(pair_words, index));
}

// The pmj02-1 scramble keys of a pair, computed once per pair and request.
inline uvec2 pmj02_pair_key(uvec4 pair_words) {
    return pmj02::pmj02_key(pair_words.x, pair_words.y);
}

// Pair `pair_words` of sample `index` of pmj02-1, with key = pmj02_pair_key(pair_words).
inline uvec2 pmj02_pair_sample(uvec2 key, uvec4 pair_words, uint index) {
    return pmj02::pmj02_sample(key, ppj_padding_index(pair_words, index));
}

}  // namespace ppj::padding
