// reference_pmj02.hpp - readable loops for pmj02-1 and for padded dimensions, for the
// cpu-reference backend: written from docs/ALGORITHM.md's prose (Sobol' from its direction
// numbers, Owen scrambling in the natural domain), slow and plain; the shared definition
// (pmj02.glsl, padding.glsl) is tested equal to them.
#pragma once

#include <cstdint>

#include "padding.hpp"
#include "pmj02.hpp"
#include "sequence.hpp"

namespace ppj::reference {

// Sobol' dimensions 0 and 1 of `index` as uint32: the XOR of the direction numbers of its set
// bits; dimension 0's are 2^(31-j), dimension 1's v_0 = 2^31, v_j = v_(j-1) ^ (v_(j-1) >> 1).
inline glm::uvec2 sobol_pair(std::uint32_t index) {
    std::uint32_t x = 0;
    std::uint32_t y = 0;
    std::uint32_t direction = 0x80000000u;
    for (unsigned j = 0; j < 32; ++j) {
        if ((index >> j) & 1u) {
            x ^= 0x80000000u >> j;
            y ^= direction;
        }
        direction ^= direction >> 1;
    }
    return {x, y};
}

// Sample `index` of pmj02-1 with scramble keys `key`: each Sobol' coordinate Owen-scrambled.
inline glm::uvec2 pmj02_sample(glm::uvec2 key, std::uint32_t index) {
    const glm::uvec2 sobol = sobol_pair(index);
    return {owen::ppj_owen_scramble(sobol.x, key.x), owen::ppj_owen_scramble(sobol.y, key.y)};
}

// Samples [offset, offset + count) of pmj02-1 `seed` into xy (x0, y0, x1, y1, ...);
// offset + count <= 2^32.
inline void pmj02_window(std::uint64_t seed, std::uint64_t offset, std::uint64_t count, std::uint32_t* xy) {
    const glm::uvec2 key = pmj02::key_of(seed);
    for (std::uint64_t i = 0; i < count; ++i) {
        const glm::uvec2 p = pmj02_sample(key, static_cast<std::uint32_t>(offset + i));
        xy[2 * i] = p.x;
        xy[2 * i + 1] = p.y;
    }
}

// Samples [offset, offset + count) with `pairs` pairs each (1..64), shape (count, pairs, 2), of
// pj-1 (pmj02 = false) or pmj02-1: pair d of sample i is the pair's sequence at its index.
inline void padded_window(bool pmj02, std::uint64_t seed, std::uint64_t offset, std::uint64_t count, unsigned pairs,
                          std::uint32_t* xy) {
    for (unsigned d = 0; d < pairs; ++d) {
        const glm::uvec4 pair = padding::pair_of(seed, d);
        const glm::uvec2 key = pmj02 ? pmj02::pmj02_key(pair.x, pair.y) : pj1::pj1_key(pair.x, pair.y);
        for (std::uint64_t i = 0; i < count; ++i) {
            const std::uint32_t index = padding::ppj_padding_index(pair, static_cast<std::uint32_t>(offset + i));
            const glm::uvec2 p = pmj02 ? pmj02_sample(key, index) : pj1::pj1_sample(key, index);
            xy[2 * (i * pairs + d)] = p.x;
            xy[2 * (i * pairs + d) + 1] = p.y;
        }
    }
}

}  // namespace ppj::reference
