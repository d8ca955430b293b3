// pmj02_avx512.cpp - the pmj02-1 and padded-pair kernels of backend "cpu" for AVX-512 (16 lanes, AVX512BW for the byte
// shuffles), chosen at run time (pmj02_simd.cpp).
//
// The kernels are written once (pmj02_vector.hpp, pmj02_batch.hpp) over a lane type; this
// translation unit compiles them for one instruction set, by the flags CMake gives this file alone
// (-mavx512f -mavx512bw), with GCC and clang alike. Everything here has internal linkage but the table (the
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

// GCC 12's avx512fintrin.h starts some intrinsics from _mm512_undefined_*(), which
// -Wmaybe-uninitialized reports once inlined (GCC bug 105593, fixed in GCC 13).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

namespace ppj::cpu {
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

// Fields in the order of struct Pmj02Kernels (pmj02_kernels.hpp).
extern const Pmj02Kernels kPmj02Avx512 = {Isa::avx512,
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

}  // namespace ppj::cpu
