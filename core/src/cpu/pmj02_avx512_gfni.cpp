// pmj02_avx512_gfni.cpp - the pmj02-1 and padded-pair kernels of backend "cpu" for AVX-512 with GFNI (the bit reversals
// in one instruction), chosen at run time (pmj02_simd.cpp).
//
// The kernels are written once (pmj02_vector.hpp, pmj02_batch.hpp) over a lane type; this
// translation unit compiles them for one instruction set, by the flags CMake gives this file alone
// (-mavx512f -mavx512bw -mgfni), with GCC and clang alike. Everything here has internal linkage but the table (the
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

// Fields in the order of struct Pmj02Kernels (pmj02_kernels.hpp).
extern const Pmj02Kernels kPmj02Avx512Gfni = {Isa::avx512,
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

}  // namespace ppj::cpu
