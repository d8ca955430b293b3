// cpu_kernels.hpp - the inner loops of backend "cpu", one table per instruction set.
//
// The kernels write straight into the caller's buffer in the output dtype (no second
// conversion pass):
//   children:        the level step of the published loop for a range of parents, vectorised
//                    over Philox blocks (one block per two consecutive samples);
//   children_window: the same for one kind of child inside a window;
//   window:          samples [offset + begin, offset + end) each from its ancestors
//                    (pj1_sample), vectorised over consecutive indices;
//   seeds:           small requests of many seeds, one seed per vector lane;
//   first:           the first samples of a prefix (below the level kernel's first level).
// The level kernel reads its parents back from the output: a float32 coordinate keeps the top 24
// bits and a float64 all 32, and a child at level k <= 15 needs only its parent's top k + 1
// bits, so every dtype gives the bits of the uint32 loop.
//
// The instruction set is chosen at run time (cpuid), so one binary runs on any x86-64; the
// vector code is compiled for AVX2 and AVX-512 in translation units of its own (isa_tables.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "ppj/ppj.hpp"
#include "sequence.hpp"

namespace ppj::cpu {

enum class Isa { scalar, avx2, avx512 };

struct Kernels {
    Isa isa;
    const char* name;  // "scalar", "avx2", "avx512"
    // Parents per vector group of the level kernel (thread chunks start at multiples of it).
    std::uint64_t parent_group;
    // The first power of 4 with at least parent_group parents: the samples below it are made by
    // the index kernel (as a window at offset 0), the levels from it on by the level kernel.
    std::uint64_t first_level_samples;
    // Children at `level` (N = 4^level) of parents [begin, end), those with index < count,
    // into `out` (rows of dtype). Parents [0, N) must already be in `out`.
    void (*children)(pj1::uvec2 key, unsigned level, std::uint64_t begin, std::uint64_t end, std::uint64_t count,
                     DType dtype, void* out);
    // Children of kind `kind` (1..3) at `level` of parents [begin, end) in a window: row r of
    // `out` holds sample origin + r, and the parents are already there (origin <= begin).
    void (*children_window)(pj1::uvec2 key, unsigned level, unsigned kind, std::uint64_t begin, std::uint64_t end,
                            std::uint64_t origin, DType dtype, void* out);
    // Samples offset + i for i in [begin, end) into rows i of `out`.
    void (*window)(pj1::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                   void* out);
    // `seed_lanes` seeds at once (one per vector lane), requests of at most seeds_max_count
    // samples: rows [offset, offset + count) of seeds[j] into rows j * count .. of `out`, by the
    // level loop (windowed = false, offset 0) or from the ancestors. Null where not vectorised.
    void (*seeds)(const std::uint64_t* seeds, std::uint64_t count, std::uint64_t offset, bool windowed, DType dtype,
                  void* out);
    std::size_t seed_lanes;
    std::uint64_t seeds_max_count;
    // Samples [0, count) of one seed, count <= first_level_samples, by the level loop on
    // scalars fed with vectors of Philox blocks. Null where not vectorised (window is used).
    void (*first)(pj1::uvec2 key, std::uint64_t count, DType dtype, void* out);
};

// Whether this build and this processor can run `isa`.
bool supported(Isa isa) noexcept;

// The kernels of `isa`; `isa` must be supported.
const Kernels& kernels(Isa isa) noexcept;

// The widest supported instruction set, unless PPJ_CPU_ISA (scalar, avx2, avx512) names a
// narrower one that is supported; then the first of it and the narrower ones that passes its
// self-check (checked_kernels), once per process.
const Kernels& best_kernels() noexcept;

// The first-use self-check (self_check.cpp): whether `k` and pmj02_kernels(k.isa) give the scalar
// kernels' bits on a small fixed window of every algorithm, path and dtype. corrupt: one bit of
// the table's output is flipped first (the test hook that proves a mismatch is caught).
bool self_check(const Kernels& k, bool corrupt);

// From `widest` down, the first supported table that passes self_check (scalar last, unchecked);
// each one that fails is reported on stderr (and appended to *warnings when given), by name. The
// table named `corrupt` (null: none) is checked with corrupt = true: best_kernels passes
// PPJ_CPU_SELF_CHECK_CORRUPT, a test hook.
const Kernels& checked_kernels(Isa widest, const char* corrupt, std::string* warnings);

// The portable scalar loops (also the tails of the vector kernels).
void children_scalar(pj1::uvec2 key, unsigned level, std::uint64_t begin, std::uint64_t end, std::uint64_t count,
                     DType dtype, void* out);
void children_window_scalar(pj1::uvec2 key, unsigned level, unsigned kind, std::uint64_t begin, std::uint64_t end,
                            std::uint64_t origin, DType dtype, void* out);
void window_scalar(pj1::uvec2 key, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                   void* out);

}  // namespace ppj::cpu

namespace ppj {
class ThreadPool;
}

namespace ppj::cpu {

// Below this many samples of work (children of one level, window rows, or all rows of a batch)
// one thread does it: waking the pool costs more than it saves. Measured on a 2-core machine;
// see cpu.cpp.
inline constexpr std::uint64_t kParallelSamples = std::uint64_t{1} << 15;

// The whole request, as backend "cpu" does it, with the given kernels and pool (the tests use
// this to run every instruction set and thread count against the reference).
void generate(const Kernels& kernels, ThreadPool& pool, const std::uint64_t* seeds, std::size_t seed_count,
              const Request& request, void* out);

}  // namespace ppj::cpu
