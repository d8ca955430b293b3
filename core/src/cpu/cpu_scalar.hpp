// cpu_scalar.hpp - one sample at a time, in any output dtype: the portable loops of backend
// "cpu" and the tails of its vector kernels.
#pragma once

#include <algorithm>
#include <cstdint>

#include "output.hpp"
#include "sequence.hpp"

namespace ppj::cpu::scalar {

using pj1::uint;
using pj1::uvec2;

// Word w (2 * row + dimension) of `out` as a coordinate. float32 gives back the top 24 bits
// (the lower 8 are zero), float64 and uint32 all 32: enough for a parent at every level <= 15.
template <DType D>
inline std::uint32_t load_word(const void* out, std::uint64_t w) noexcept {
    if constexpr (D == DType::float32) {
        return static_cast<std::uint32_t>(static_cast<const float*>(out)[w] * 0x1p24f) << 8;
    } else if constexpr (D == DType::float64) {
        return static_cast<std::uint32_t>(static_cast<const double*>(out)[w] * 0x1p32);
    } else {
        return static_cast<const std::uint32_t*>(out)[w];
    }
}

template <DType D>
inline void store_word(void* out, std::uint64_t w, std::uint32_t u) noexcept {
    if constexpr (D == DType::float32) {
        static_cast<float*>(out)[w] = to_float32(u);
    } else if constexpr (D == DType::float64) {
        static_cast<double*>(out)[w] = to_float64(u);
    } else {
        static_cast<std::uint32_t*>(out)[w] = u;
    }
}

template <DType D>
inline void store_row(void* out, std::uint64_t row, uvec2 p) noexcept {
    store_word<D>(out, 2 * row, p.x);
    store_word<D>(out, 2 * row + 1, p.y);
}

// The children of parent s at `level` (n = 4^level) of kind `first_kind`..3 whose index is
// below count: kind 1 is N+s, 2 is 2N+s, 3 is 3N+s.
template <DType D>
inline void parent_children(uvec2 key, uint level, std::uint64_t n, std::uint64_t s, std::uint64_t count,
                            uint first_kind, void* out) noexcept {
    const uvec2 parent(load_word<D>(out, 2 * s), load_word<D>(out, 2 * s + 1));
    // The coin of kinds 2 and 3 is bit 0 of the x word of kind 2's own random words.
    uvec2 pair_random(0u, 0u);
    if (2 * n + s < count) {
        pair_random = pj1::pj1_random(key, uint(2 * n + s));
    }
    const uint coin = pair_random.x & 1u;
    for (uint which = first_kind; which <= 3; ++which) {
        const std::uint64_t i = which * n + s;
        if (i >= count) {
            break;
        }
        const uvec2 random_words = which == 2 ? pair_random : pj1::pj1_random(key, uint(i));
        store_row<D>(out, i, pj1::pj1_child(parent, level, which, coin, random_words));
    }
}

// The child of kind `kind` of parent s at `level`, in a window whose row r holds sample
// origin + r (the parent is in the window: origin <= s).
template <DType D>
inline void window_child(uvec2 key, uint level, std::uint64_t n, std::uint64_t s, uint kind, std::uint64_t origin,
                         void* out) noexcept {
    const std::uint64_t row = s - origin;
    const uvec2 parent(load_word<D>(out, 2 * row), load_word<D>(out, 2 * row + 1));
    const uint coin = kind >= 2 ? (pj1::pj1_random(key, uint(2 * n + s)).x & 1u) : 0u;
    const std::uint64_t i = kind * n + s;
    store_row<D>(out, i - origin, pj1::pj1_child(parent, level, kind, coin, pj1::pj1_random(key, uint(i))));
}

template <DType D>
inline void window_children(uvec2 key, uint level, uint kind, std::uint64_t begin, std::uint64_t end,
                            std::uint64_t origin, void* out) noexcept {
    const std::uint64_t n = std::uint64_t{1} << (2 * level);
    for (std::uint64_t s = begin; s < end; ++s) {
        window_child<D>(key, level, n, s, kind, origin, out);
    }
}

template <DType D>
inline void children(uvec2 key, uint level, std::uint64_t begin, std::uint64_t end, std::uint64_t count,
                     void* out) noexcept {
    const std::uint64_t n = std::uint64_t{1} << (2 * level);
    end = std::min(end, std::min(n, count > n ? count - n : 0));
    for (std::uint64_t s = begin; s < end; ++s) {
        parent_children<D>(key, level, n, s, count, 1, out);
    }
}

template <DType D>
inline void window(uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, void* out) noexcept {
    for (std::uint64_t i = begin; i < end; ++i) {
        store_row<D>(out, i, pj1::pj1_sample(key, uint(offset + i)));
    }
}

}  // namespace ppj::cpu::scalar
