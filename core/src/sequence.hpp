// sequence.hpp - the pj-1 definition (core/shaders/pj1.glsl) for C++, through GLM
// (ppj/glsl.hpp), and the host's helpers around it.
//
// pj1.glsl is written in the subset of GLSL that GLM mirrors, so the host and the shaders
// compile the same text: one definition of the hash and the cell arithmetic.
#pragma once

#include <cstdint>

#include "ppj/glsl.hpp"

namespace ppj::pj1 {

// The Philox key of a seed.
inline uvec2 key_of(std::uint64_t seed) {
    return pj1_key(static_cast<uint>(seed), static_cast<uint>(seed >> 32));
}

// Level of sample i >= 1: the k with 4^k <= i < 4^(k+1).
inline uint level_of(std::uint64_t index) {
    uint level = 0;
    while ((index >> (2 * (level + 1))) != 0) {
        ++level;
    }
    return level;
}

}  // namespace ppj::pj1
