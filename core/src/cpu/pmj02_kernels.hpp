// pmj02_kernels.hpp - the inner loops of pmj02-1 and of padded pairs in backend "cpu", one table
// per instruction set, and the request driver that uses them (pairs.cpp).
//
// pmj02-1 needs no level structure: every sample is two Owen hashes, a shift ladder and two bit
// reversals of its index (pmj02.glsl), so one kernel makes any window, vectorised over
// consecutive indices and written straight into the output dtype. A padded pair reads its
// sequence at shuffled indices: pmj02-1 pairs are made there directly; pj-1 pairs gather their
// samples from the pj-1 index kernel (cpu_kernels.hpp) run over the aligned block that the
// shuffle maps their rows onto.
//
// Like the pj-1 kernels, the instruction set is chosen at run time (pmj02_simd.cpp) and the vector
// code is compiled in translation units of its own with their instruction set's flags.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "cpu_kernels.hpp"
#include "ppj/ppj.hpp"

namespace ppj {
class ThreadPool;
}

namespace ppj::cpu {

// Words that the batch kernels may read past the end of a key array (one vector).
inline constexpr std::size_t kBatchSlack = 16;

struct Pmj02Kernels {
    Isa isa;           // the pj-1 instruction set it goes with (PPJ_CPU_ISA selects both)
    const char* name;  // "scalar", "avx2", "avx512", "avx512+gfni"
    // Samples offset + r of pmj02-1 with scramble keys `key`, r in [begin, end), into rows r of
    // `out` as dtype. stream: non-temporal stores (for outputs far larger than the caches).
    void (*window)(glm::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                   bool stream, void* out);
    // One padded pair of pmj02-1 (keys `key`, index shuffle `shuffle_key` when `shuffled`) of the
    // samples first + r, r in [0, n): uint32 (x, y) at out[r * stride], out[r * stride + 1].
    void (*pair_rows)(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, std::uint64_t first, std::uint64_t n,
                      std::uint32_t* out, std::size_t stride);
    // index[r] = ppj_owen_scramble(first + r, key), r in [0, n).
    void (*scrambled)(std::uint32_t key, std::uint64_t first, std::uint64_t n, std::uint32_t* index);
    // Batches of seeds (pmj02_batch.hpp) and their keys; key arrays are read up to kBatchSlack
    // words past the last seed's word:
    // pj1_philox4x32_10 at counter (c0, 0, 0, c3) under the key (key_lo[i], key_hi[i]), i in
    // [0, n): words 0, 1 and (unless w2 is null) 2 into w0[i], w1[i], w2[i]; outputs may be inputs.
    void (*philox)(const std::uint32_t* key_lo, const std::uint32_t* key_hi, std::size_t n, std::uint32_t c0,
                   std::uint32_t c3, std::uint32_t* w0, std::uint32_t* w1, std::uint32_t* w2);
    // Seeds s in [0, seeds) of pmj02-1 with scramble keys (kx[s], ky[s]): samples offset + r, r in
    // [0, count), into rows s * count + r of `out` as dtype (stream as for window).
    void (*seeds)(const std::uint32_t* kx, const std::uint32_t* ky, std::uint64_t seeds, std::uint64_t offset,
                  std::uint64_t count, DType dtype, bool stream, void* out);
    // The same with `pairs` padded pairs per row: pair d of seed s has the scramble keys
    // (kx[d * stride + s], ky[d * stride + s]) and, for d >= 1, the shuffle key shuffle[d * stride + s].
    void (*padded_seeds)(const std::uint32_t* kx, const std::uint32_t* ky, const std::uint32_t* shuffle,
                         std::size_t stride, std::uint64_t seeds, std::uint32_t pairs, std::uint64_t offset,
                         std::uint64_t count, DType dtype, bool stream, void* out);
    // `values` uint32 coordinates from `raw` into `out` as dtype (ppj::convert, vectorised).
    void (*convert)(const std::uint32_t* raw, std::size_t values, DType dtype, bool stream, void* out);
    // sobol-1's odd pair of a domain, as pair_rows (sobol_kernels.hpp, sobol_vector.hpp): `key`
    // is words 2 and 3 of the domain's keys, the shuffle that of the domain.
    void (*sobol_odd_rows)(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, std::uint64_t first,
                           std::uint64_t n, std::uint32_t* out, std::size_t stride);
    // sobol-1 with dimensions = 2 (one domain, its keys `keys` = sobol1_keys of the seed): samples
    // offset + r, r in [begin, end), into rows r (x0, y0, x1, y1) of `out` as dtype, as window.
    void (*sobol_window)(glm::uvec4 keys, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                         bool stream, void* out);
    // pair_rows at given indices (frames, frames.cpp): samples index[r], r in [0, n), of one padded
    // pair: uint32 (x, y) at out[r * stride], out[r * stride + 1].
    void (*pair_at)(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, const std::uint32_t* index,
                    std::uint64_t n, std::uint32_t* out, std::size_t stride);
};

// The scalar Philox of the batch kernels (the table's philox, and the tails of the vector ones).
void philox_scalar(const std::uint32_t* key_lo, const std::uint32_t* key_hi, std::size_t n, std::uint32_t c0,
                   std::uint32_t c3, std::uint32_t* w0, std::uint32_t* w1, std::uint32_t* w2);

// The widest pmj02 kernels this processor runs that are no wider than `isa` (the AVX-512 ones
// need AVX512BW, and use GFNI for the bit reversals where the processor has it).
const Pmj02Kernels& pmj02_kernels(Isa isa) noexcept;

// Every pmj02 kernel table this processor can run (for the tests).
std::vector<const Pmj02Kernels*> pmj02_kernel_sets();

// A request of pmj02-1, or of padded pairs of any algorithm, as backend "cpu" does it (called by
// cpu::generate for every request that is not plain pj-1).
void generate_pairs(const Kernels& pj1_kernels, const Pmj02Kernels& kernels, ThreadPool& pool,
                    const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out);

}  // namespace ppj::cpu
