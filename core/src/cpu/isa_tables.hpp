// isa_tables.hpp - the kernel tables that the per-instruction-set translation units export.
//
// pj1_avx2.cpp, pj1_avx512.cpp, pmj02_avx2.cpp, pmj02_avx512.cpp and pmj02_avx512_gfni.cpp are
// compiled with their instruction set's flags (core/CMakeLists.txt) and keep every function
// internal: these tables are all they export, and only cpu_simd.cpp and pmj02_simd.cpp read them,
// after cpuid says the processor runs them. PPJ_X86_KERNELS is set by CMake on x86-64, where the
// files are built.
#pragma once

#include "cpu_kernels.hpp"
#include "pmj02_kernels.hpp"

#ifndef PPJ_X86_KERNELS
#define PPJ_X86_KERNELS 0
#endif

namespace ppj::cpu {

#if PPJ_X86_KERNELS
extern const Kernels kPj1Avx2;
extern const Kernels kPj1Avx512;
extern const Pmj02Kernels kPmj02Avx2;
extern const Pmj02Kernels kPmj02Avx512;
extern const Pmj02Kernels kPmj02Avx512Gfni;
#endif

}  // namespace ppj::cpu
