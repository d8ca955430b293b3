// pj1_avx2.cpp - the pj-1 kernels of backend "cpu" for AVX2 (8 lanes), chosen at run time
// (cpu_simd.cpp).
//
// The kernels are written once (cpu_vector.hpp, cpu_vector_index.hpp, cpu_vector_few.hpp) over a
// lane type; this translation unit compiles them for one instruction set, by the flags CMake
// gives this file alone (-mavx2), with GCC and clang alike. Everything here has internal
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

namespace ppj::cpu {
namespace avx2 {
namespace {

using R = __m256i;
using M = __m256i;  // a lane mask: all ones or all zeros per lane

struct V {
    static constexpr unsigned W = 8;
    // The level kernel's Philox in 32-bit lanes: the 64-bit layout's twice larger state spills out
    // of 16 registers. Its members (mul64 .. unpackhi64) are here because the shared code names them.
    static constexpr bool kRows64 = false;
    static PPJ_VEC_FN R set1(std::uint32_t a) { return _mm256_set1_epi32(static_cast<int>(a)); }
    static PPJ_VEC_FN R load(const void* p) { return _mm256_loadu_si256(static_cast<const __m256i*>(p)); }
    static PPJ_VEC_FN void store(void* p, R v) { _mm256_storeu_si256(static_cast<__m256i*>(p), v); }
    static PPJ_VEC_FN R add(R a, R b) { return _mm256_add_epi32(a, b); }
    static PPJ_VEC_FN R sub(R a, R b) { return _mm256_sub_epi32(a, b); }
    static PPJ_VEC_FN R xor_(R a, R b) { return _mm256_xor_si256(a, b); }
    static PPJ_VEC_FN R xor3(R a, R b, R c) { return _mm256_xor_si256(_mm256_xor_si256(a, b), c); }
    static PPJ_VEC_FN R and_(R a, R b) { return _mm256_and_si256(a, b); }
    static PPJ_VEC_FN R or_(R a, R b) { return _mm256_or_si256(a, b); }
    static PPJ_VEC_FN R srl(R a, unsigned n) { return _mm256_srl_epi32(a, _mm_cvtsi32_si128(static_cast<int>(n))); }
    static PPJ_VEC_FN R sll(R a, unsigned n) { return _mm256_sll_epi32(a, _mm_cvtsi32_si128(static_cast<int>(n))); }
    // Shifts by a count in every lane (one instruction; a count in a register is two on AVX-512).
    static PPJ_VEC_FN R srlv(R a, R n) { return _mm256_srlv_epi32(a, n); }
    static PPJ_VEC_FN R sllv(R a, R n) { return _mm256_sllv_epi32(a, n); }
    // (a ^ b) | c
    static PPJ_VEC_FN R xor_or(R a, R b, R c) { return _mm256_or_si256(_mm256_xor_si256(a, b), c); }
    // a ^ (b & c)
    static PPJ_VEC_FN R xor_and(R a, R b, R c) { return _mm256_xor_si256(a, _mm256_and_si256(b, c)); }
    // Full 64-bit products of every lane with m (the same constant in every lane).
    static PPJ_VEC_FN void mulhilo(R a, R m, R& hi, R& lo) {
        const R even = _mm256_mul_epu32(a, m);
        const R odd = _mm256_mul_epu32(_mm256_srli_epi64(a, 32), m);
        lo = _mm256_blend_epi32(even, _mm256_slli_epi64(odd, 32), 0xAA);
        hi = _mm256_blend_epi32(_mm256_srli_epi64(even, 32), odd, 0xAA);
    }
    static PPJ_VEC_FN void transpose4(R& a, R& b, R& c, R& d) {
        const R t0 = _mm256_unpacklo_epi32(a, b);
        const R t1 = _mm256_unpackhi_epi32(a, b);
        const R t2 = _mm256_unpacklo_epi32(c, d);
        const R t3 = _mm256_unpackhi_epi32(c, d);
        a = _mm256_unpacklo_epi64(t0, t2);
        b = _mm256_unpackhi_epi64(t0, t2);
        c = _mm256_unpacklo_epi64(t1, t3);
        d = _mm256_unpackhi_epi64(t1, t3);
    }
    // 64-bit lanes: the full product of the low words, the halves swapped, a ^ b ^ c in the low halves only.
    static PPJ_VEC_FN R mul64(R a, R m) { return _mm256_mul_epu32(a, m); }
    static PPJ_VEC_FN R swap32(R a) { return _mm256_shuffle_epi32(a, 0xB1); }
    static PPJ_VEC_FN R xor3_lo(R a, R b, R c) { return _mm256_blend_epi32(xor3(a, b, c), a, 0xAA); }
    static PPJ_VEC_FN R unpacklo64(R a, R b) { return _mm256_unpacklo_epi64(a, b); }
    static PPJ_VEC_FN R unpackhi64(R a, R b) { return _mm256_unpackhi_epi64(a, b); }
    // a ^ b in the 64-bit lanes where bit 0 of r is set (bit 63 after the shift: the sign), a elsewhere.
    static PPJ_VEC_FN R xor_where_odd64(R a, R b, R r) {
        const R odd = _mm256_cmpgt_epi64(_mm256_setzero_si256(), _mm256_slli_epi64(r, 63));
        return xor_and(a, odd, b);
    }
    // W x W in place: lane c of r[i] becomes lane i of r[c].
    static PPJ_VEC_FN void transpose(R* r) {
        R b[8];
        for (int g = 0; g < 8; g += 4) {
            const R a0 = _mm256_unpacklo_epi32(r[g], r[g + 1]);
            const R a1 = _mm256_unpackhi_epi32(r[g], r[g + 1]);
            const R a2 = _mm256_unpacklo_epi32(r[g + 2], r[g + 3]);
            const R a3 = _mm256_unpackhi_epi32(r[g + 2], r[g + 3]);
            b[g] = _mm256_unpacklo_epi64(a0, a2);
            b[g + 1] = _mm256_unpackhi_epi64(a0, a2);
            b[g + 2] = _mm256_unpacklo_epi64(a1, a3);
            b[g + 3] = _mm256_unpackhi_epi64(a1, a3);
        }
        for (int c = 0; c < 4; ++c) {
            r[c] = _mm256_permute2x128_si256(b[c], b[4 + c], 0x20);
            r[4 + c] = _mm256_permute2x128_si256(b[c], b[4 + c], 0x31);
        }
    }
    static PPJ_VEC_FN R unpacklo(R a, R b) { return _mm256_unpacklo_epi32(a, b); }
    static PPJ_VEC_FN R unpackhi(R a, R b) { return _mm256_unpackhi_epi32(a, b); }
    static PPJ_VEC_FN M eq(R a, R b) { return _mm256_cmpeq_epi32(a, b); }
    static PPJ_VEC_FN M nonzero(R a) { return mnot(_mm256_cmpeq_epi32(a, _mm256_setzero_si256())); }
    static PPJ_VEC_FN R select(M m, R a, R b) { return _mm256_blendv_epi8(b, a, m); }
    static PPJ_VEC_FN M mand(M a, M b) { return _mm256_and_si256(a, b); }
    static PPJ_VEC_FN M mor(M a, M b) { return _mm256_or_si256(a, b); }
    static PPJ_VEC_FN M mnot(M a) { return _mm256_xor_si256(a, _mm256_set1_epi32(-1)); }
    static PPJ_VEC_FN bool any(M m) { return _mm256_testz_si256(m, m) == 0; }
    static PPJ_VEC_FN bool all_zero(R a) { return _mm256_testz_si256(a, a) != 0; }
};

// W words of the output at word index w, as coordinates (see scalar::load_word).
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
        auto* p = reinterpret_cast<__m256i*>(static_cast<std::uint32_t*>(out) + w);
        Stream ? _mm256_stream_si256(p, u) : _mm256_storeu_si256(p, u);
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
        const __m256 f = _mm256_loadu_ps(static_cast<const float*>(out) + w);
        return _mm256_slli_epi32(_mm256_cvttps_epi32(_mm256_mul_ps(f, _mm256_set1_ps(0x1p24f))), 8);
    }
    template <bool Stream>
    static PPJ_VEC_FN void put(void* out, std::uint64_t w, R u) {
        const __m256 f = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(u, 8)), _mm256_set1_ps(0x1p-24f));
        float* p = static_cast<float*>(out) + w;
        Stream ? _mm256_stream_ps(p, f) : _mm256_storeu_ps(p, f);
    }
    static PPJ_VEC_FN void store(void* out, std::uint64_t w, R u) { put<false>(out, w, u); }
    // The level kernel's coordinates: the 24 bits a float32 keeps (u >> 8), converted without a shift.
    static constexpr unsigned kShift = 8;
    static PPJ_VEC_FN R load_cell(const void* out, std::uint64_t w) {
        return _mm256_cvttps_epi32(
            _mm256_mul_ps(_mm256_loadu_ps(static_cast<const float*>(out) + w), _mm256_set1_ps(0x1p24f)));
    }
    template <bool Stream>
    static PPJ_VEC_FN void put_cell(void* out, std::uint64_t w, R v) {
        const __m256 f = _mm256_mul_ps(_mm256_cvtepi32_ps(v), _mm256_set1_ps(0x1p-24f));
        float* p = static_cast<float*>(out) + w;
        Stream ? _mm256_stream_ps(p, f) : _mm256_storeu_ps(p, f);
    }
};

template <>
struct Io<DType::float64> {
    using Word = double;
    // 2^52 + u is exact for u < 2^32, and its low 32 bits are u.
    static PPJ_VEC_FN __m256i to_bits(__m256d d) {
        return _mm256_castpd_si256(_mm256_add_pd(_mm256_mul_pd(d, _mm256_set1_pd(0x1p32)), _mm256_set1_pd(0x1p52)));
    }
    static PPJ_VEC_FN __m256d from_u32(__m128i u) {
        const __m256i bits = _mm256_or_si256(_mm256_cvtepu32_epi64(u), _mm256_castpd_si256(_mm256_set1_pd(0x1p52)));
        return _mm256_mul_pd(_mm256_sub_pd(_mm256_castsi256_pd(bits), _mm256_set1_pd(0x1p52)), _mm256_set1_pd(0x1p-32));
    }
    static PPJ_VEC_FN R load(const void* out, std::uint64_t w) {
        const double* d = static_cast<const double*>(out) + w;
        const __m256i a = to_bits(_mm256_loadu_pd(d));
        const __m256i b = to_bits(_mm256_loadu_pd(d + 4));
        // Low words of a and b, per 128-bit part: a0 a1 b0 b1 | a2 a3 b2 b3; then reorder.
        const __m256 packed = _mm256_shuffle_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), 0x88);
        return _mm256_permute4x64_epi64(_mm256_castps_si256(packed), 0xD8);
    }
    template <bool Stream>
    static PPJ_VEC_FN void put(void* out, std::uint64_t w, R u) {
        double* d = static_cast<double*>(out) + w;
        const __m256d lo = from_u32(_mm256_castsi256_si128(u));
        const __m256d hi = from_u32(_mm256_extracti128_si256(u, 1));
        if (Stream) {
            _mm256_stream_pd(d, lo);
            _mm256_stream_pd(d + 4, hi);
        } else {
            _mm256_storeu_pd(d, lo);
            _mm256_storeu_pd(d + 4, hi);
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
}  // namespace avx2

// Fields in the order of struct Kernels (cpu_kernels.hpp).
extern const Kernels kPj1Avx2 = {Isa::avx2,
                                 "avx2",
                                 2 * avx2::V::W,
                                 16,
                                 avx2::children_entry,
                                 avx2::children_window_entry,
                                 avx2::window_entry,
                                 avx2::seeds_entry,
                                 avx2::V::W,
                                 avx2::kSeedLanesMaxCount,
                                 avx2::first_entry};

}  // namespace ppj::cpu
