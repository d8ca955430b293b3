// pmj02_simd.cpp - the pmj02 kernel tables of backend "cpu": scalar here, AVX2 (8 lanes),
// AVX-512 (16 lanes, AVX512BW for the byte shuffles) and AVX-512 with GFNI in pmj02_avx2.cpp,
// pmj02_avx512.cpp and pmj02_avx512_gfni.cpp, chosen at run time.
//
// As in cpu_simd.cpp: the kernels are written once (pmj02_vector.hpp) over a lane type and
// compiled once per instruction set in translation units of their own, which export nothing
// but their tables, so the binary runs on any x86-64. The lane types are smaller than pj-1's: the
// hash needs 32-bit multiplies, shifts, xors and a bit reversal, no 64-bit products or masks.
// A bit reversal is a byte swap after reversing the bits of each byte: two 4-bit table lookups
// (pshufb) per byte, or one GF(2) affine transform (gf2p8affineqb) where GFNI is present.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "cpu_scalar.hpp"
#include "isa_tables.hpp"
#include "output.hpp"
#include "padding.hpp"
#include "pmj02.hpp"
#include "pmj02_kernels.hpp"
#include "scalar_tails.hpp"
#include "sobol_kernels.hpp"

namespace ppj::cpu {
namespace {

// ---- scalar: the shared definition, one sample at a time --------------------------------------

template <DType D>
void window_scalar_d(glm::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, void* out) {
    for (std::uint64_t r = begin; r < end; ++r) {
        scalar::store_row<D>(out, r, pmj02::pmj02_sample(key, static_cast<glm::uint>(offset + r)));
    }
}

void window_scalar(glm::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                   bool /*stream*/, void* out) {
    switch (dtype) {
        case DType::uint32:
            return window_scalar_d<DType::uint32>(key, offset, begin, end, out);
        case DType::float32:
            return window_scalar_d<DType::float32>(key, offset, begin, end, out);
        case DType::float64:
            return window_scalar_d<DType::float64>(key, offset, begin, end, out);
    }
}

void pair_rows_scalar(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, std::uint64_t first, std::uint64_t n,
                      std::uint32_t* out, std::size_t stride) {
    const glm::uvec4 pair(0u, 0u, shuffle_key, shuffled ? 1u : 0u);
    for (std::uint64_t r = 0; r < n; ++r) {
        const glm::uvec2 p = padding::pmj02_pair_sample(key, pair, static_cast<glm::uint>(first + r));
        out[r * stride] = p.x;
        out[r * stride + 1] = p.y;
    }
}

void pair_at_scalar(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, const std::uint32_t* index,
                    std::uint64_t n, std::uint32_t* out, std::size_t stride) {
    const glm::uvec4 pair(0u, 0u, shuffle_key, shuffled ? 1u : 0u);
    for (std::uint64_t r = 0; r < n; ++r) {
        const glm::uvec2 p = padding::pmj02_pair_sample(key, pair, index[r]);
        out[r * stride] = p.x;
        out[r * stride + 1] = p.y;
    }
}

void scrambled_scalar(std::uint32_t key, std::uint64_t first, std::uint64_t n, std::uint32_t* index) {
    for (std::uint64_t r = 0; r < n; ++r) {
        index[r] = owen::ppj_owen_scramble(static_cast<glm::uint>(first + r), key);
    }
}

template <DType D>
void seeds_scalar_d(const std::uint32_t* kx, const std::uint32_t* ky, std::uint64_t seeds, std::uint64_t offset,
                    std::uint64_t count, void* out) {
    for (std::uint64_t s = 0; s < seeds; ++s) {
        window_scalar_d<D>(glm::uvec2(kx[s], ky[s]), offset - s * count, s * count, (s + 1) * count, out);
    }
}

void seeds_scalar(const std::uint32_t* kx, const std::uint32_t* ky, std::uint64_t seeds, std::uint64_t offset,
                  std::uint64_t count, DType dtype, bool /*stream*/, void* out) {
    switch (dtype) {
        case DType::uint32:
            return seeds_scalar_d<DType::uint32>(kx, ky, seeds, offset, count, out);
        case DType::float32:
            return seeds_scalar_d<DType::float32>(kx, ky, seeds, offset, count, out);
        case DType::float64:
            return seeds_scalar_d<DType::float64>(kx, ky, seeds, offset, count, out);
    }
}

void convert_scalar(const std::uint32_t* raw, std::size_t values, DType dtype, bool /*stream*/, void* out) {
    convert(raw, values, dtype, out);
}

void padded_seeds_scalar(const std::uint32_t* kx, const std::uint32_t* ky, const std::uint32_t* shuffle,
                         std::size_t stride, std::uint64_t seeds, std::uint32_t pairs, std::uint64_t offset,
                         std::uint64_t count, DType dtype, bool /*stream*/, void* out) {
    const std::size_t row_values = 2 * static_cast<std::size_t>(pairs);
    auto* bytes = static_cast<unsigned char*>(out);
    std::uint32_t row[2 * kMaxDimensions];
    for (std::uint64_t s = 0; s < seeds; ++s) {
        for (std::uint64_t r = 0; r < count; ++r) {
            for (std::uint32_t d = 0; d < pairs; ++d) {
                const std::size_t at = d * stride + s;
                const glm::uvec4 pair(0u, 0u, d == 0 ? 0u : shuffle[at], d == 0 ? 0u : 1u);
                const glm::uvec2 p =
                    padding::pmj02_pair_sample(glm::uvec2(kx[at], ky[at]), pair, static_cast<glm::uint>(offset + r));
                row[2 * d] = p.x;
                row[2 * d + 1] = p.y;
            }
            convert(row, row_values, dtype, bytes + (s * count + r) * row_values * dtype_size(dtype));
        }
    }
}

}  // namespace

void philox_scalar(const std::uint32_t* key_lo, const std::uint32_t* key_hi, std::size_t n, std::uint32_t c0,
                   std::uint32_t c3, std::uint32_t* w0, std::uint32_t* w1, std::uint32_t* w2) {
    for (std::size_t i = 0; i < n; ++i) {
        const glm::uvec4 block = pj1::pj1_philox4x32_10(glm::uvec4(c0, 0u, 0u, c3), glm::uvec2(key_lo[i], key_hi[i]));
        w0[i] = block.x;
        w1[i] = block.y;
        if (w2 != nullptr) {
            w2[i] = block.z;
        }
    }
}

namespace tail {

void pmj02_row(DType dtype, glm::uvec2 key, std::uint64_t index, std::uint64_t row, void* out) noexcept {
    const glm::uvec2 p = pmj02::pmj02_sample(key, static_cast<glm::uint>(index));
    switch (dtype) {
        case DType::uint32:
            return scalar::store_row<DType::uint32>(out, row, p);
        case DType::float32:
            return scalar::store_row<DType::float32>(out, row, p);
        case DType::float64:
            return scalar::store_row<DType::float64>(out, row, p);
    }
}

glm::uvec2 pmj02_pair(glm::uvec2 key, glm::uvec4 pair, std::uint64_t index) noexcept {
    return padding::pmj02_pair_sample(key, pair, static_cast<glm::uint>(index));
}

std::uint32_t owen_scramble(std::uint64_t index, std::uint32_t key) noexcept {
    return owen::ppj_owen_scramble(static_cast<glm::uint>(index), key);
}

void sobol_odd_rows(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, std::uint64_t first, std::uint64_t n,
                    std::uint32_t* out, std::size_t stride) noexcept {
    sobol_odd_rows_scalar(key, shuffle_key, shuffled, first, n, out, stride);
}

void sobol_window(glm::uvec4 keys, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                  void* out) noexcept {
    sobol_window_scalar(keys, offset, begin, end, dtype, false, out);
}

glm::uvec2 sobol_dims23_reversed(std::uint32_t index) noexcept {
    return sobol1::sobol1_dims23_reversed(index);
}

const Sobol23Tables& sobol23_tables() noexcept {
    return cpu::sobol23_tables();
}

}  // namespace tail

namespace {

const Pmj02Kernels kScalar = {
    Isa::scalar,         "scalar",      window_scalar,       pair_rows_scalar, scrambled_scalar,
    philox_scalar,       seeds_scalar,  padded_seeds_scalar, convert_scalar,   sobol_odd_rows_scalar,
    sobol_window_scalar, pair_at_scalar};
#if PPJ_X86_KERNELS
bool has_avx512bw() {
    return supported(Isa::avx512) && __builtin_cpu_supports("avx512bw");
}
bool has_gfni() {
    return has_avx512bw() && __builtin_cpu_supports("gfni");
}
#endif

}  // namespace

const Pmj02Kernels& pmj02_kernels(Isa isa) noexcept {
#if PPJ_X86_KERNELS
    if (isa == Isa::avx512 && has_avx512bw()) {
        return has_gfni() ? kPmj02Avx512Gfni : kPmj02Avx512;
    }
    if (isa != Isa::scalar && supported(Isa::avx2)) {
        return kPmj02Avx2;
    }
#endif
    (void)isa;
    return kScalar;
}

std::vector<const Pmj02Kernels*> pmj02_kernel_sets() {
    std::vector<const Pmj02Kernels*> sets = {&kScalar};
#if PPJ_X86_KERNELS
    if (supported(Isa::avx2)) {
        sets.push_back(&kPmj02Avx2);
    }
    if (has_avx512bw()) {
        sets.push_back(&kPmj02Avx512);
    }
    if (has_gfni()) {
        sets.push_back(&kPmj02Avx512Gfni);
    }
#endif
    return sets;
}

}  // namespace ppj::cpu
