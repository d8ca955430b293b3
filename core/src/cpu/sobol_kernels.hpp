// sobol_kernels.hpp - what backend "cpu" needs of sobol-1 beside pmj02-1's kernels: the odd pair
// of a domain (Sobol' dimensions 2 and 3) one sample at a time, and the tables the vector kernel
// (sobol_vector.hpp) reads dimensions 2 and 3 from.
//
// Sobol' dimensions are linear over GF(2) in the index: for index bits that do not overlap,
// rev(x_d(a | b)) = rev(x_d(a)) ^ rev(x_d(b)). So both dimensions of any index are the XOR of
// four table entries, one per byte of the index (the entry of byte q holding value c is the
// definition's sobol1_dims23_reversed(c << 8q)), and W consecutive indices of an aligned block
// share their high part: one table walk per vector, and the low bits from a W-entry table.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "cpu_scalar.hpp"
#include "padding.hpp"
#include "ppj/glsl.hpp"

namespace ppj::cpu {

// Per byte q of an index and value c of it: (rev(x2) | rev(x3) << 32) of index c << 8q.
struct Sobol23Tables {
    std::array<std::uint64_t, 4 * 256> bytes;
};

inline const Sobol23Tables& sobol23_tables() {
    static const Sobol23Tables tables = [] {
        Sobol23Tables t{};
        for (unsigned q = 0; q < 4; ++q) {
            for (std::uint32_t c = 0; c < 256; ++c) {
                const glm::uvec2 r = sobol1::sobol1_dims23_reversed(c << (8 * q));
                t.bytes[256 * q + c] = static_cast<std::uint64_t>(r.x) | (static_cast<std::uint64_t>(r.y) << 32);
            }
        }
        return t;
    }();
    return tables;
}

// (rev(x2), rev(x3)) of `index` from the tables, packed as in Sobol23Tables.
inline std::uint64_t sobol23_of(const Sobol23Tables& t, std::uint32_t index) {
    return t.bytes[index & 0xffu] ^ t.bytes[256 + ((index >> 8) & 0xffu)] ^ t.bytes[512 + ((index >> 16) & 0xffu)] ^
           t.bytes[768 + (index >> 24)];
}

// The odd pair of a domain (scramble keys `key`: the domain keys' words 2 and 3; index shuffle
// `shuffle_key` when `shuffled`) of the samples first + r, r in [0, n): uint32 (x, y) at
// out[r * stride], out[r * stride + 1]. The definition, one sample at a time.
inline void sobol_odd_rows_scalar(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, std::uint64_t first,
                                  std::uint64_t n, std::uint32_t* out, std::size_t stride) {
    const glm::uvec4 domain(0u, 0u, shuffle_key, shuffled ? 1u : 0u);
    for (std::uint64_t r = 0; r < n; ++r) {
        const glm::uint j = padding::ppj_padding_index(domain, static_cast<glm::uint>(first + r));
        const glm::uvec2 p = sobol1::sobol1_odd_sample(key, j);
        out[r * stride] = p.x;
        out[r * stride + 1] = p.y;
    }
}

// Row r of sobol-1 with dimensions = 2 (one domain, unshuffled, keys `keys`): sample `index`'s
// (x0, y0, x1, y1) as dtype D at words 4r .. 4r + 3 of `out`.
template <DType D>
void sobol_store_row(void* out, std::uint64_t r, glm::uvec4 keys, glm::uint index) {
    scalar::store_row<D>(out, 2 * r, pmj02::pmj02_sample(glm::uvec2(keys.x, keys.y), index));
    scalar::store_row<D>(out, 2 * r + 1, sobol1::sobol1_odd_sample(glm::uvec2(keys.z, keys.w), index));
}

template <DType D>
void sobol_window_scalar_d(glm::uvec4 keys, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, void* out) {
    for (std::uint64_t r = begin; r < end; ++r) {
        sobol_store_row<D>(out, r, keys, static_cast<glm::uint>(offset + r));
    }
}

// Samples offset + r, r in [begin, end), of sobol-1 with dimensions = 2 and domain keys `keys`
// (sobol1_keys of the seed) into rows r of `out` as dtype; one sample at a time.
inline void sobol_window_scalar(glm::uvec4 keys, std::uint64_t offset, std::uint64_t begin, std::uint64_t end,
                                DType dtype, bool /*stream*/, void* out) {
    switch (dtype) {
        case DType::uint32:
            return sobol_window_scalar_d<DType::uint32>(keys, offset, begin, end, out);
        case DType::float32:
            return sobol_window_scalar_d<DType::float32>(keys, offset, begin, end, out);
        case DType::float64:
            return sobol_window_scalar_d<DType::float64>(keys, offset, begin, end, out);
    }
}

}  // namespace ppj::cpu
