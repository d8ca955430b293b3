// cpu_simd.cpp - the kernel tables of backend "cpu": scalar, AVX2 (8 lanes) and AVX-512
// (16 lanes), chosen at run time.
//
// The vector kernels are written once (cpu_vector.hpp, cpu_vector_index.hpp, cpu_vector_few.hpp) over a lane type and
// compiled here once per instruction set inside `#pragma GCC target` regions, so the rest of the
// library stays baseline x86-64 and the binary runs on any x86-64 (no -march flags). Everything
// in a region has internal linkage, so no inline function compiled for a wider instruction set
// can be picked by the linker for code that runs on a narrower one.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "cpu_kernels.hpp"
#include "cpu_scalar.hpp"
#include "environment.hpp"

// The vector kernels use GCC's `#pragma GCC target` regions; other compilers get the scalar
// kernels only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define PPJ_CPU_X86 1
#include <immintrin.h>
#else
#define PPJ_CPU_X86 0
#endif

namespace ppj::cpu {

void children_scalar(pj1::uvec2 key, unsigned level, std::uint64_t begin, std::uint64_t end, std::uint64_t count,
                     DType dtype, void* out) {
    switch (dtype) {
        case DType::uint32:
            return scalar::children<DType::uint32>(key, level, begin, end, count, out);
        case DType::float32:
            return scalar::children<DType::float32>(key, level, begin, end, count, out);
        case DType::float64:
            return scalar::children<DType::float64>(key, level, begin, end, count, out);
    }
}

void children_window_scalar(pj1::uvec2 key, unsigned level, unsigned kind, std::uint64_t begin, std::uint64_t end,
                            std::uint64_t origin, DType dtype, void* out) {
    switch (dtype) {
        case DType::uint32:
            return scalar::window_children<DType::uint32>(key, level, kind, begin, end, origin, out);
        case DType::float32:
            return scalar::window_children<DType::float32>(key, level, kind, begin, end, origin, out);
        case DType::float64:
            return scalar::window_children<DType::float64>(key, level, kind, begin, end, origin, out);
    }
}

void window_scalar(pj1::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                   void* out) {
    switch (dtype) {
        case DType::uint32:
            return scalar::window<DType::uint32>(key, offset, begin, end, out);
        case DType::float32:
            return scalar::window<DType::float32>(key, offset, begin, end, out);
        case DType::float64:
            return scalar::window<DType::float64>(key, offset, begin, end, out);
    }
}

#if PPJ_CPU_X86

#define PPJ_VEC_FN inline __attribute__((always_inline))
#ifndef PPJ_CPU_STREAM_BYTES
#define PPJ_CPU_STREAM_BYTES (std::uint64_t{1} << 25)
#endif

// ---- AVX2: 8 lanes ------------------------------------------------------------------------
#pragma GCC push_options
#pragma GCC target("avx2")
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
#pragma GCC pop_options

// ---- AVX-512: 16 lanes --------------------------------------------------------------------
#pragma GCC push_options
#pragma GCC target("avx512f")
// GCC 12's avx512fintrin.h starts some intrinsics from _mm512_undefined_*(), which
// -Wmaybe-uninitialized and -Wuninitialized report once inlined (GCC bug 105593, fixed in GCC 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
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
#pragma GCC diagnostic pop
#pragma GCC pop_options

#undef PPJ_VEC_FN
#endif  // PPJ_CPU_X86

namespace {

// Fields in the order of struct Kernels (cpu_kernels.hpp).
const Kernels kScalar = {Isa::scalar,   "scalar", 2, 1, children_scalar, children_window_scalar,
                         window_scalar, nullptr,  1, 0, nullptr};
#if PPJ_CPU_X86
const Kernels kAvx2 = {Isa::avx2,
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
const Kernels kAvx512 = {Isa::avx512,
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
#endif

}  // namespace

bool supported(Isa isa) noexcept {
    switch (isa) {
        case Isa::scalar:
            return true;
#if PPJ_CPU_X86
        case Isa::avx2:
            return __builtin_cpu_supports("avx2");
        case Isa::avx512:
            return __builtin_cpu_supports("avx512f");
#else
        default:
            return false;
#endif
    }
    return false;
}

const Kernels& kernels(Isa isa) noexcept {
#if PPJ_CPU_X86
    if (isa == Isa::avx512) {
        return kAvx512;
    }
    if (isa == Isa::avx2) {
        return kAvx2;
    }
#endif
    (void)isa;
    return kScalar;
}

const Kernels& best_kernels() noexcept {
    static const Kernels& best = []() -> const Kernels& {
        Isa isa = Isa::scalar;
        if (supported(Isa::avx512)) {
            isa = Isa::avx512;
        } else if (supported(Isa::avx2)) {
            isa = Isa::avx2;
        }
        const char* want = std::getenv("PPJ_CPU_ISA");
        if (want != nullptr && *want != '\0') {
            // Only a set this processor has and no wider than the best one: a way to compare.
            bool found = false;
            std::string allowed;
            for (Isa narrower : {Isa::scalar, Isa::avx2, Isa::avx512}) {
                if (!supported(narrower) || static_cast<int>(narrower) > static_cast<int>(isa)) {
                    continue;
                }
                allowed += allowed.empty() ? kernels(narrower).name : std::string(", ") + kernels(narrower).name;
                if (std::strcmp(want, kernels(narrower).name) == 0) {
                    isa = narrower;
                    found = true;
                    break;
                }
            }
            if (!found) {
                warn_setting("PPJ_CPU_ISA", want, allowed);
            }
        }
        return kernels(isa);
    }();
    return best;
}

}  // namespace ppj::cpu
