// pmj02_simd.cpp - the pmj02 kernel tables of backend "cpu": scalar, AVX2 (8 lanes), AVX-512
// (16 lanes, AVX512BW for the byte shuffles) and AVX-512 with GFNI, chosen at run time.
//
// As in cpu_simd.cpp: the kernels are written once (pmj02_vector.hpp) over a lane type and
// compiled here once per instruction set inside `#pragma GCC target` regions with internal
// linkage, so the binary runs on any x86-64. The lane types are smaller than cpu_simd.cpp's: the
// hash needs 32-bit multiplies, shifts, xors and a bit reversal, no 64-bit products or masks.
// A bit reversal is a byte swap after reversing the bits of each byte: two 4-bit table lookups
// (pshufb) per byte, or one GF(2) affine transform (gf2p8affineqb) where GFNI is present.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "cpu_scalar.hpp"
#include "output.hpp"
#include "padding.hpp"
#include "pmj02.hpp"
#include "pmj02_kernels.hpp"
#include "sobol_kernels.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define PPJ_PMJ02_X86 1
#include <immintrin.h>
#else
#define PPJ_PMJ02_X86 0
#endif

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

#if PPJ_PMJ02_X86

#define PPJ_VEC_FN inline __attribute__((always_inline))

// ---- AVX2: 8 lanes ------------------------------------------------------------------------
#pragma GCC push_options
#pragma GCC target("avx2")
namespace pmj02_avx2 {
namespace {

using R = __m256i;

struct V {
    static constexpr unsigned W = 8;
    static PPJ_VEC_FN R set1(std::uint32_t a) { return _mm256_set1_epi32(static_cast<int>(a)); }
    static PPJ_VEC_FN R load(const void* p) { return _mm256_loadu_si256(static_cast<const __m256i*>(p)); }
    static PPJ_VEC_FN void store(void* p, R v) { _mm256_storeu_si256(static_cast<__m256i*>(p), v); }
    static PPJ_VEC_FN R add(R a, R b) { return _mm256_add_epi32(a, b); }
    static PPJ_VEC_FN R xor_(R a, R b) { return _mm256_xor_si256(a, b); }
    static PPJ_VEC_FN R and_(R a, R b) { return _mm256_and_si256(a, b); }
    static PPJ_VEC_FN R or_(R a, R b) { return _mm256_or_si256(a, b); }
    static PPJ_VEC_FN R xor_and(R a, R b, R m) { return _mm256_xor_si256(a, _mm256_and_si256(b, m)); }
    static PPJ_VEC_FN R mullo(R a, R b) { return _mm256_mullo_epi32(a, b); }
    template <int N>
    static PPJ_VEC_FN R srli(R a) {
        return _mm256_srli_epi32(a, N);
    }
    static PPJ_VEC_FN R reverse(R v) {
        // Nibble n -> its bits reversed, in the high (hi table) or low (lo table) half of a byte.
        const R hi = _mm256_setr_epi32(static_cast<int>(0xC0408000u), static_cast<int>(0xE060A020u),
                                       static_cast<int>(0xD0509010u), static_cast<int>(0xF070B030u),
                                       static_cast<int>(0xC0408000u), static_cast<int>(0xE060A020u),
                                       static_cast<int>(0xD0509010u), static_cast<int>(0xF070B030u));
        const R lo = _mm256_setr_epi32(0x0C040800, 0x0E060A02, 0x0D050901, 0x0F070B03, 0x0C040800, 0x0E060A02,
                                       0x0D050901, 0x0F070B03);
        const R nibble = _mm256_set1_epi8(0x0F);
        const R bytes = _mm256_or_si256(_mm256_shuffle_epi8(hi, _mm256_and_si256(v, nibble)),
                                        _mm256_shuffle_epi8(lo, _mm256_and_si256(_mm256_srli_epi32(v, 4), nibble)));
        // Then the bytes of each lane in the other order.
        const R swap = _mm256_setr_epi32(0x00010203, 0x04050607, 0x08090a0b, 0x0c0d0e0f, 0x00010203, 0x04050607,
                                         0x08090a0b, 0x0c0d0e0f);
        return _mm256_shuffle_epi8(bytes, swap);
    }
    static PPJ_VEC_FN R unpacklo(R a, R b) { return _mm256_unpacklo_epi32(a, b); }
    static PPJ_VEC_FN R unpackhi(R a, R b) { return _mm256_unpackhi_epi32(a, b); }
    // Full 64-bit products of every lane with m (the same constant in every lane).
    static PPJ_VEC_FN void mulhilo(R a, R m, R& hi, R& lo) {
        const R even = _mm256_mul_epu32(a, m);
        const R odd = _mm256_mul_epu32(_mm256_srli_epi64(a, 32), m);
        lo = _mm256_blend_epi32(even, _mm256_slli_epi64(odd, 32), 0xAA);
        hi = _mm256_blend_epi32(_mm256_srli_epi64(even, 32), odd, 0xAA);
    }
    static PPJ_VEC_FN R sub(R a, R b) { return _mm256_sub_epi32(a, b); }
    static PPJ_VEC_FN R permute(R table, R index) { return _mm256_permutevar8x32_epi32(table, index); }
    static PPJ_VEC_FN std::uint32_t first(R v) {
        return static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm256_castsi256_si128(v)));
    }
    static PPJ_VEC_FN R min(R a, R b) { return _mm256_min_epu32(a, b); }
    // Lanes with index >= count (both below 2^31): index - count, seed + 1.
    static PPJ_VEC_FN void wrap(R& index, R& seed, R count) {
        const R below = _mm256_cmpgt_epi32(count, index);
        index = _mm256_sub_epi32(index, _mm256_andnot_si256(below, count));
        seed = _mm256_sub_epi32(seed, _mm256_andnot_si256(below, _mm256_set1_epi32(-1)));
    }
    // W coordinates u as dtype D at word w of `out` (Stream: non-temporal, aligned addresses).
    template <DType D, bool Stream>
    static PPJ_VEC_FN void put(void* out, std::uint64_t w, R u) {
        if constexpr (D == DType::uint32) {
            auto* p = reinterpret_cast<__m256i*>(static_cast<std::uint32_t*>(out) + w);
            Stream ? _mm256_stream_si256(p, u) : _mm256_storeu_si256(p, u);
        } else if constexpr (D == DType::float32) {
            const __m256 f = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(u, 8)), _mm256_set1_ps(0x1p-24f));
            float* p = static_cast<float*>(out) + w;
            Stream ? _mm256_stream_ps(p, f) : _mm256_storeu_ps(p, f);
        } else {
            // 2^52 + u is exact for u < 2^32: the double whose low mantissa bits are u.
            const __m256d magic = _mm256_set1_pd(0x1p52);
            const auto to_double = [&](__m128i half) {
                const __m256i bits = _mm256_or_si256(_mm256_cvtepu32_epi64(half), _mm256_castpd_si256(magic));
                return _mm256_mul_pd(_mm256_sub_pd(_mm256_castsi256_pd(bits), magic), _mm256_set1_pd(0x1p-32));
            };
            const __m256d a = to_double(_mm256_castsi256_si128(u));
            const __m256d b = to_double(_mm256_extracti128_si256(u, 1));
            double* p = static_cast<double*>(out) + w;
            if (Stream) {
                _mm256_stream_pd(p, a);
                _mm256_stream_pd(p + 4, b);
            } else {
                _mm256_storeu_pd(p, a);
                _mm256_storeu_pd(p + 4, b);
            }
        }
    }
};

#include "pmj02_vector.hpp"
// After the kernels it builds on.
#include "pmj02_batch.hpp"
#include "sobol_vector.hpp"

}  // namespace
}  // namespace pmj02_avx2
#pragma GCC pop_options

// ---- AVX-512: 16 lanes, with or without GFNI --------------------------------------------------
// GCC 12's avx512fintrin.h starts some intrinsics from _mm512_undefined_*(), which
// -Wmaybe-uninitialized reports once inlined (GCC bug 105593, fixed in GCC 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw")
namespace pmj02_avx512 {
namespace {

// Bits of each byte reversed by two 4-bit table lookups.
PPJ_VEC_FN __m512i reverse_each_byte(__m512i v) {
    const __m512i hi = _mm512_set4_epi32(static_cast<int>(0xF070B030u), static_cast<int>(0xD0509010u),
                                         static_cast<int>(0xE060A020u), static_cast<int>(0xC0408000u));
    const __m512i lo = _mm512_set4_epi32(0x0F070B03, 0x0D050901, 0x0E060A02, 0x0C040800);
    const __m512i nibble = _mm512_set1_epi8(0x0F);
    return _mm512_or_si512(_mm512_shuffle_epi8(hi, _mm512_and_si512(v, nibble)),
                           _mm512_shuffle_epi8(lo, _mm512_and_si512(_mm512_srli_epi32(v, 4), nibble)));
}

#include "pmj02_avx512_lanes.hpp"
#include "pmj02_vector.hpp"
// After the kernels it builds on.
#include "pmj02_batch.hpp"
#include "sobol_vector.hpp"

}  // namespace
}  // namespace pmj02_avx512
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,gfni")
namespace pmj02_avx512_gfni {
namespace {

// Bits of each byte reversed in one instruction: the GF(2) matrix whose row k picks bit 7 - k.
PPJ_VEC_FN __m512i reverse_each_byte(__m512i v) {
    return _mm512_gf2p8affine_epi64_epi8(v, _mm512_set1_epi64(0x8040201008040201ll), 0);
}

#include "pmj02_avx512_lanes.hpp"
#include "pmj02_vector.hpp"
// After the kernels it builds on.
#include "pmj02_batch.hpp"
#include "sobol_vector.hpp"

}  // namespace
}  // namespace pmj02_avx512_gfni
#pragma GCC pop_options

#pragma GCC diagnostic pop
#undef PPJ_VEC_FN
#endif  // PPJ_PMJ02_X86

namespace {

const Pmj02Kernels kScalar = {
    Isa::scalar,         "scalar",      window_scalar,       pair_rows_scalar, scrambled_scalar,
    philox_scalar,       seeds_scalar,  padded_seeds_scalar, convert_scalar,   sobol_odd_rows_scalar,
    sobol_window_scalar, pair_at_scalar};
#if PPJ_PMJ02_X86
const Pmj02Kernels kAvx2 = {Isa::avx2,
                            "avx2",
                            pmj02_avx2::window_entry,
                            pmj02_avx2::pair_rows_entry,
                            pmj02_avx2::scrambled_entry,
                            pmj02_avx2::philox_entry,
                            pmj02_avx2::seeds_entry,
                            pmj02_avx2::padded_seeds_entry,
                            pmj02_avx2::convert_entry,
                            pmj02_avx2::sobol_odd_rows_entry,
                            pmj02_avx2::sobol_window_entry,
                            pmj02_avx2::pair_at_entry};
const Pmj02Kernels kAvx512 = {Isa::avx512,
                              "avx512",
                              pmj02_avx512::window_entry,
                              pmj02_avx512::pair_rows_entry,
                              pmj02_avx512::scrambled_entry,
                              pmj02_avx512::philox_entry,
                              pmj02_avx512::seeds_entry,
                              pmj02_avx512::padded_seeds_entry,
                              pmj02_avx512::convert_entry,
                              pmj02_avx512::sobol_odd_rows_entry,
                              pmj02_avx512::sobol_window_entry,
                              pmj02_avx512::pair_at_entry};
const Pmj02Kernels kAvx512Gfni = {Isa::avx512,
                                  "avx512+gfni",
                                  pmj02_avx512_gfni::window_entry,
                                  pmj02_avx512_gfni::pair_rows_entry,
                                  pmj02_avx512_gfni::scrambled_entry,
                                  pmj02_avx512_gfni::philox_entry,
                                  pmj02_avx512_gfni::seeds_entry,
                                  pmj02_avx512_gfni::padded_seeds_entry,
                                  pmj02_avx512_gfni::convert_entry,
                                  pmj02_avx512_gfni::sobol_odd_rows_entry,
                                  pmj02_avx512_gfni::sobol_window_entry,
                                  pmj02_avx512_gfni::pair_at_entry};

bool has_avx512bw() {
    return supported(Isa::avx512) && __builtin_cpu_supports("avx512bw");
}
bool has_gfni() {
    return has_avx512bw() && __builtin_cpu_supports("gfni");
}
#endif

}  // namespace

const Pmj02Kernels& pmj02_kernels(Isa isa) noexcept {
#if PPJ_PMJ02_X86
    if (isa == Isa::avx512 && has_avx512bw()) {
        return has_gfni() ? kAvx512Gfni : kAvx512;
    }
    if (isa != Isa::scalar && supported(Isa::avx2)) {
        return kAvx2;
    }
#endif
    (void)isa;
    return kScalar;
}

std::vector<const Pmj02Kernels*> pmj02_kernel_sets() {
    std::vector<const Pmj02Kernels*> sets = {&kScalar};
#if PPJ_PMJ02_X86
    if (supported(Isa::avx2)) {
        sets.push_back(&kAvx2);
    }
    if (has_avx512bw()) {
        sets.push_back(&kAvx512);
    }
    if (has_gfni()) {
        sets.push_back(&kAvx512Gfni);
    }
#endif
    return sets;
}

}  // namespace ppj::cpu
