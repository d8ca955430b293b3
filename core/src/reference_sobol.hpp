// reference_sobol.hpp - readable loops for sobol-1, for the cpu-reference backend: written from
// docs/ALGORITHM.md's prose (the direction numbers made by their recurrence from Joe and Kuo's
// initial numbers, Sobol' points in the natural domain, Owen scrambling in the natural domain),
// slow and plain; the shared definition (sobol.glsl) is tested equal to them.
#pragma once

#include <array>
#include <cstdint>

#include "padding.hpp"
#include "reference_pmj02.hpp"

namespace ppj::reference {

// The 32 direction numbers v_1..v_32 (as v[0..31]) of the Sobol' dimension with primitive
// polynomial degree s, coefficients a (bit s - 1 - k of a is a_k) and initial numbers m_1..m_s:
// v_k = m_k 2^(32-k) for k <= s, then v_i = v_(i-s) ^ (v_(i-s) >> s) ^ XOR_(k<s, a_k = 1) v_(i-k).
inline std::array<std::uint32_t, 32> sobol_directions(unsigned s, unsigned a, const std::uint32_t* m) {
    std::array<std::uint32_t, 32> v{};
    for (unsigned k = 0; k < s; ++k) {
        v[k] = m[k] << (31 - k);
    }
    for (unsigned i = s; i < 32; ++i) {
        std::uint32_t x = v[i - s] ^ (v[i - s] >> s);
        for (unsigned k = 1; k < s; ++k) {
            if ((a >> (s - 1 - k)) & 1u) {
                x ^= v[i - k];
            }
        }
        v[i] = x;
    }
    return v;
}

// Sobol' dimensions 2 and 3 (Joe and Kuo's d = 3: s = 2, a = 1, m = 1 3; d = 4: s = 3, a = 1,
// m = 1 3 1) of `index`: the XOR of the direction numbers v_(j+1) over the set bits j.
inline glm::uvec2 sobol_dims23(std::uint32_t index) {
    static const std::uint32_t m2[] = {1, 3};
    static const std::uint32_t m3[] = {1, 3, 1};
    static const std::array<std::uint32_t, 32> v2 = sobol_directions(2, 1, m2);
    static const std::array<std::uint32_t, 32> v3 = sobol_directions(3, 1, m3);
    std::uint32_t x = 0;
    std::uint32_t y = 0;
    for (unsigned j = 0; j < 32; ++j) {
        if ((index >> j) & 1u) {
            x ^= v2[j];
            y ^= v3[j];
        }
    }
    return {x, y};
}

// Samples [offset, offset + count) of sobol-1 `seed` with `pairs` pairs each (1..64), shape
// (count, pairs, 2): domain k (pairs 2k, 2k + 1) takes the words of padded pair 2k, its four
// scramble keys from the Philox block at counter (0, 0, 0, "pmj0") under the domain's seed, and
// reads its Sobol' point at the domain's shuffled index; pair 2k is dimensions 0 and 1 (keys 0,
// 1), pair 2k + 1 dimensions 2 and 3 (keys 2, 3), each coordinate Owen-scrambled.
inline void sobol_window(std::uint64_t seed, std::uint64_t offset, std::uint64_t count, unsigned pairs,
                         std::uint32_t* xy) {
    for (unsigned d = 0; d < pairs; d += 2) {
        const glm::uvec4 domain = padding::pair_of(seed, d);
        const glm::uvec4 keys =
            pj1::pj1_philox4x32_10(glm::uvec4(0u, 0u, 0u, 0x706d6a30u), glm::uvec2(domain.x, domain.y));
        for (std::uint64_t i = 0; i < count; ++i) {
            const std::uint32_t index = padding::ppj_padding_index(domain, static_cast<std::uint32_t>(offset + i));
            const glm::uvec2 first = sobol_pair(index);
            std::uint32_t* row = xy + 2 * (i * pairs + d);
            row[0] = owen::ppj_owen_scramble(first.x, keys.x);
            row[1] = owen::ppj_owen_scramble(first.y, keys.y);
            if (d + 1 < pairs) {
                const glm::uvec2 second = sobol_dims23(index);
                row[2] = owen::ppj_owen_scramble(second.x, keys.z);
                row[3] = owen::ppj_owen_scramble(second.y, keys.w);
            }
        }
    }
}

}  // namespace ppj::reference
