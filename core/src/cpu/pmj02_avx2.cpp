// pmj02_avx2.cpp - the pmj02-1 and padded-pair kernels of backend "cpu" for AVX2 (8 lanes), chosen at
// run time (pmj02_simd.cpp).
//
// The kernels are written once (pmj02_vector.hpp, pmj02_batch.hpp) over a lane type; this
// translation unit compiles them for one instruction set, by the flags CMake gives this file alone
// (-mavx2), with GCC and clang alike. Everything here has internal linkage but the table (the
// test cpu.WideObjectsExportOnlyTheirTables checks the object).
#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "cpu_scalar.hpp"
#include "isa_tables.hpp"
#include "output.hpp"
#include "pmj02_kernels.hpp"
#include "scalar_tails.hpp"
#include "sobol_kernels.hpp"

#define PPJ_VEC_FN inline __attribute__((always_inline))

namespace ppj::cpu {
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

// Fields in the order of struct Pmj02Kernels (pmj02_kernels.hpp).
extern const Pmj02Kernels kPmj02Avx2 = {Isa::avx2,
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

}  // namespace ppj::cpu
