// pj1_avx512.cpp - the pj-1 kernels of backend "cpu" for AVX-512 (16 lanes), chosen at run time
// (cpu_simd.cpp).
//
// The kernels are written once (cpu_vector.hpp, cpu_vector_index.hpp, cpu_vector_few.hpp) over a
// lane type; this translation unit compiles them for one instruction set, by the flags CMake
// gives this file alone (-mavx512f), with GCC and clang alike. Everything here has internal
// linkage but the table: no inline function compiled with these flags can be the copy the linker
// keeps for baseline code (the test cpu.WideObjectsExportOnlyTheirTables checks the object).
#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "cpu_kernels.hpp"
#include "cpu_scalar.hpp"
#include "isa_tables.hpp"
#include "scalar_tails.hpp"

#define PPJ_VEC_FN inline __attribute__((always_inline))
#ifndef PPJ_CPU_STREAM_BYTES
#define PPJ_CPU_STREAM_BYTES (std::uint64_t{1} << 25)
#endif

// GCC 12's avx512fintrin.h starts some intrinsics from _mm512_undefined_*(), which
// -Wmaybe-uninitialized and -Wuninitialized report once inlined (GCC bug 105593, fixed in GCC 13).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

namespace ppj::cpu {
namespace avx512 {
namespace {

using R = __m512i;
using M = __mmask16;

struct V {
    static constexpr unsigned W = 16;
    // The level kernel's Philox in 64-bit lanes (philox_rows): no shift and no merge copy per
    // multiply, and half transpose4's shuffles to make rows.
    static constexpr bool kRows64 = true;
    static PPJ_VEC_FN R set1(std::uint32_t a) { return _mm512_set1_epi32(static_cast<int>(a)); }
    static PPJ_VEC_FN R load(const void* p) { return _mm512_loadu_si512(p); }
    static PPJ_VEC_FN void store(void* p, R v) { _mm512_storeu_si512(p, v); }
    static PPJ_VEC_FN R add(R a, R b) { return _mm512_add_epi32(a, b); }
    static PPJ_VEC_FN R sub(R a, R b) { return _mm512_sub_epi32(a, b); }
    static PPJ_VEC_FN R xor_(R a, R b) { return _mm512_xor_si512(a, b); }
    static PPJ_VEC_FN R xor3(R a, R b, R c) { return _mm512_ternarylogic_epi32(a, b, c, 0x96); }
    static PPJ_VEC_FN R and_(R a, R b) { return _mm512_and_si512(a, b); }
    static PPJ_VEC_FN R or_(R a, R b) { return _mm512_or_si512(a, b); }
    static PPJ_VEC_FN R srl(R a, unsigned n) { return _mm512_srl_epi32(a, _mm_cvtsi32_si128(static_cast<int>(n))); }
    static PPJ_VEC_FN R sll(R a, unsigned n) { return _mm512_sll_epi32(a, _mm_cvtsi32_si128(static_cast<int>(n))); }
    static PPJ_VEC_FN R srlv(R a, R n) { return _mm512_srlv_epi32(a, n); }
    static PPJ_VEC_FN R sllv(R a, R n) { return _mm512_sllv_epi32(a, n); }
    static PPJ_VEC_FN R xor_or(R a, R b, R c) { return _mm512_ternarylogic_epi32(a, b, c, 0xBE); }
    static PPJ_VEC_FN R xor_and(R a, R b, R c) { return _mm512_ternarylogic_epi32(a, b, c, 0x78); }
    static PPJ_VEC_FN void mulhilo(R a, R m, R& hi, R& lo) {
        const R even = _mm512_mul_epu32(a, m);
        const R odd = _mm512_mul_epu32(_mm512_srli_epi64(a, 32), m);
        // lo: odd lanes take the low word of their product; hi: even lanes the high word of theirs.
        lo = _mm512_mask_shuffle_epi32(even, 0xAAAA, odd, _MM_PERM_CCAA);
        hi = _mm512_mask_shuffle_epi32(odd, 0x5555, even, _MM_PERM_DDBB);
    }
    static PPJ_VEC_FN void transpose4(R& a, R& b, R& c, R& d) {
        const R t0 = _mm512_unpacklo_epi32(a, b);
        const R t1 = _mm512_unpackhi_epi32(a, b);
        const R t2 = _mm512_unpacklo_epi32(c, d);
        const R t3 = _mm512_unpackhi_epi32(c, d);
        a = _mm512_unpacklo_epi64(t0, t2);
        b = _mm512_unpackhi_epi64(t0, t2);
        c = _mm512_unpacklo_epi64(t1, t3);
        d = _mm512_unpackhi_epi64(t1, t3);
    }
    static PPJ_VEC_FN R mul64(R a, R m) { return _mm512_mul_epu32(a, m); }
    // A shuffle (port 5), not a shift: the multiplies and shifts share port 0.
    static PPJ_VEC_FN R swap32(R a) { return _mm512_shuffle_epi32(a, _MM_PERM_CDAB); }
    static PPJ_VEC_FN R xor3_lo(R a, R b, R c) { return _mm512_mask_ternarylogic_epi32(a, 0x5555, b, c, 0x96); }
    static PPJ_VEC_FN R unpacklo64(R a, R b) { return _mm512_unpacklo_epi64(a, b); }
    static PPJ_VEC_FN R unpackhi64(R a, R b) { return _mm512_unpackhi_epi64(a, b); }
    static PPJ_VEC_FN R xor_where_odd64(R a, R b, R r) {
        return _mm512_mask_xor_epi64(a, _mm512_test_epi64_mask(r, _mm512_set1_epi64(1)), a, b);
    }
    static PPJ_VEC_FN void transpose(R* r) {
        // 4 x 4 within each 128-bit part, then the parts: b[4g + c] holds, in part p, column
        // 4p + c of rows 4g .. 4g + 3.
        R b[16];
        for (int g = 0; g < 16; g += 4) {
            const R a0 = _mm512_unpacklo_epi32(r[g], r[g + 1]);
            const R a1 = _mm512_unpackhi_epi32(r[g], r[g + 1]);
            const R a2 = _mm512_unpacklo_epi32(r[g + 2], r[g + 3]);
            const R a3 = _mm512_unpackhi_epi32(r[g + 2], r[g + 3]);
            b[g] = _mm512_unpacklo_epi64(a0, a2);
            b[g + 1] = _mm512_unpackhi_epi64(a0, a2);
            b[g + 2] = _mm512_unpacklo_epi64(a1, a3);
            b[g + 3] = _mm512_unpackhi_epi64(a1, a3);
        }
        for (int c = 0; c < 4; ++c) {
            const R c0 = _mm512_shuffle_i32x4(b[c], b[4 + c], 0x44);
            const R c1 = _mm512_shuffle_i32x4(b[c], b[4 + c], 0xEE);
            const R c2 = _mm512_shuffle_i32x4(b[8 + c], b[12 + c], 0x44);
            const R c3 = _mm512_shuffle_i32x4(b[8 + c], b[12 + c], 0xEE);
            r[c] = _mm512_shuffle_i32x4(c0, c2, 0x88);
            r[4 + c] = _mm512_shuffle_i32x4(c0, c2, 0xDD);
            r[8 + c] = _mm512_shuffle_i32x4(c1, c3, 0x88);
            r[12 + c] = _mm512_shuffle_i32x4(c1, c3, 0xDD);
        }
    }
    static PPJ_VEC_FN R unpacklo(R a, R b) { return _mm512_unpacklo_epi32(a, b); }
    static PPJ_VEC_FN R unpackhi(R a, R b) { return _mm512_unpackhi_epi32(a, b); }
    static PPJ_VEC_FN M eq(R a, R b) { return _mm512_cmpeq_epi32_mask(a, b); }
    static PPJ_VEC_FN M nonzero(R a) { return _mm512_test_epi32_mask(a, a); }
    static PPJ_VEC_FN R select(M m, R a, R b) { return _mm512_mask_blend_epi32(m, b, a); }
    static PPJ_VEC_FN M mand(M a, M b) { return static_cast<M>(a & b); }
    static PPJ_VEC_FN M mor(M a, M b) { return static_cast<M>(a | b); }
    static PPJ_VEC_FN M mnot(M a) { return static_cast<M>(~a); }
    static PPJ_VEC_FN bool any(M m) { return m != 0; }
    static PPJ_VEC_FN bool all_zero(R a) { return _mm512_test_epi32_mask(a, a) == 0; }
};

template <DType D>
struct Io;

template <>
struct Io<DType::uint32> {
    using Word = std::uint32_t;
    static PPJ_VEC_FN R load(const void* out, std::uint64_t w) {
        return V::load(static_cast<const std::uint32_t*>(out) + w);
    }
    template <bool Stream>
    static PPJ_VEC_FN void put(void* out, std::uint64_t w, R u) {
        std::uint32_t* p = static_cast<std::uint32_t*>(out) + w;
        Stream ? _mm512_stream_si512(reinterpret_cast<__m512i*>(p), u) : _mm512_storeu_si512(p, u);
    }
    static PPJ_VEC_FN void store(void* out, std::uint64_t w, R u) { put<false>(out, w, u); }
    // The level kernel's coordinates (see cpu_vector.hpp): the words themselves.
    static constexpr unsigned kShift = 0;
    static PPJ_VEC_FN R load_cell(const void* out, std::uint64_t w) { return load(out, w); }
    template <bool Stream>
    static PPJ_VEC_FN void put_cell(void* out, std::uint64_t w, R v) {
        put<Stream>(out, w, v);
    }
};

template <>
struct Io<DType::float32> {
    using Word = float;
    static PPJ_VEC_FN R load(const void* out, std::uint64_t w) {
        const __m512 f = _mm512_loadu_ps(static_cast<const float*>(out) + w);
        return _mm512_slli_epi32(_mm512_cvttps_epi32(_mm512_mul_ps(f, _mm512_set1_ps(0x1p24f))), 8);
    }
    template <bool Stream>
    static PPJ_VEC_FN void put(void* out, std::uint64_t w, R u) {
        const __m512 f = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_srli_epi32(u, 8)), _mm512_set1_ps(0x1p-24f));
        float* p = static_cast<float*>(out) + w;
        Stream ? _mm512_stream_ps(p, f) : _mm512_storeu_ps(p, f);
    }
    static PPJ_VEC_FN void store(void* out, std::uint64_t w, R u) { put<false>(out, w, u); }
    // The level kernel's coordinates: the 24 bits a float32 keeps (u >> 8), converted without a shift.
    static constexpr unsigned kShift = 8;
    static PPJ_VEC_FN R load_cell(const void* out, std::uint64_t w) {
        return _mm512_cvttps_epi32(
            _mm512_mul_ps(_mm512_loadu_ps(static_cast<const float*>(out) + w), _mm512_set1_ps(0x1p24f)));
    }
    template <bool Stream>
    static PPJ_VEC_FN void put_cell(void* out, std::uint64_t w, R v) {
        const __m512 f = _mm512_mul_ps(_mm512_cvtepi32_ps(v), _mm512_set1_ps(0x1p-24f));
        float* p = static_cast<float*>(out) + w;
        Stream ? _mm512_stream_ps(p, f) : _mm512_storeu_ps(p, f);
    }
};

template <>
struct Io<DType::float64> {
    using Word = double;
    static PPJ_VEC_FN R load(const void* out, std::uint64_t w) {
        const double* d = static_cast<const double*>(out) + w;
        // u * 2^-32 + 2^20 is exact, and its low 32 bits are u: one add, then the low words of
        // both vectors in one two-source permute.
        const __m512d magic = _mm512_set1_pd(0x1p20);
        const __m512i a = _mm512_castpd_si512(_mm512_add_pd(_mm512_loadu_pd(d), magic));
        const __m512i b = _mm512_castpd_si512(_mm512_add_pd(_mm512_loadu_pd(d + 8), magic));
        const __m512i low_words = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
        return _mm512_permutex2var_epi32(a, low_words, b);
    }
    template <bool Stream>
    static PPJ_VEC_FN void put(void* out, std::uint64_t w, R u) {
        double* d = static_cast<double*>(out) + w;
        const __m512d scale = _mm512_set1_pd(0x1p-32);
        const __m512d lo = _mm512_mul_pd(_mm512_cvtepu32_pd(_mm512_castsi512_si256(u)), scale);
        const __m512d hi = _mm512_mul_pd(_mm512_cvtepu32_pd(_mm512_extracti64x4_epi64(u, 1)), scale);
        if (Stream) {
            _mm512_stream_pd(d, lo);
            _mm512_stream_pd(d + 8, hi);
        } else {
            _mm512_storeu_pd(d, lo);
            _mm512_storeu_pd(d + 8, hi);
        }
    }
    static PPJ_VEC_FN void store(void* out, std::uint64_t w, R u) { put<false>(out, w, u); }
    // The level kernel's coordinates (see cpu_vector.hpp): the words themselves.
    static constexpr unsigned kShift = 0;
    static PPJ_VEC_FN R load_cell(const void* out, std::uint64_t w) { return load(out, w); }
    template <bool Stream>
    static PPJ_VEC_FN void put_cell(void* out, std::uint64_t w, R v) {
        put<Stream>(out, w, v);
    }
};

#include "cpu_vector.hpp"
// Uses Keys and philox from above, and cpu_vector_few.hpp uses its window_samples: in blocks of
// their own, so that include sorting keeps this order.
#include "cpu_vector_index.hpp"

#include "cpu_vector_few.hpp"

}  // namespace
}  // namespace avx512

// Fields in the order of struct Kernels (cpu_kernels.hpp).
extern const Kernels kPj1Avx512 = {Isa::avx512,
                                   "avx512",
                                   2 * avx512::V::W,
                                   64,
                                   avx512::children_entry,
                                   avx512::children_window_entry,
                                   avx512::window_entry,
                                   avx512::seeds_entry,
                                   avx512::V::W,
                                   avx512::kSeedLanesMaxCount,
                                   avx512::first_entry};

}  // namespace ppj::cpu
