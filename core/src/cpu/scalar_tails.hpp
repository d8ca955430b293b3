// scalar_tails.hpp - the scalar steps that the vector kernels call for their heads and tails,
// out of line and compiled baseline (cpu_simd.cpp, pmj02_simd.cpp).
//
// A per-instruction-set translation unit calls these rather than the inline definitions
// (cpu_scalar.hpp, the .glsl functions through GLM): an inline function that it compiled with its
// flags and did not inline would be a weak copy the linker may keep for every caller, and baseline
// code would then run AVX-512 instructions (the test cpu.WideObjectsExportOnlyTheirTables).
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

#include "ppj/ppj.hpp"

namespace ppj::cpu {
struct Sobol23Tables;
}

namespace ppj::cpu::tail {

// pj-1: scalar::parent_children<dtype> and scalar::window_child<dtype> (cpu_scalar.hpp).
void parent_children(DType dtype, glm::uvec2 key, unsigned level, std::uint64_t n, std::uint64_t s, std::uint64_t count,
                     unsigned first_kind, void* out) noexcept;
void window_child(DType dtype, glm::uvec2 key, unsigned level, std::uint64_t n, std::uint64_t s, unsigned kind,
                  std::uint64_t origin, void* out) noexcept;
// Sample `index` of pj-1 (pj1_sample) into row `row` of `out` as dtype.
void pj1_row(DType dtype, glm::uvec2 key, std::uint64_t index, std::uint64_t row, void* out) noexcept;
// pj1_first(key): sample 0.
glm::uvec2 pj1_first(glm::uvec2 key) noexcept;

// pmj02-1: sample `index` (pmj02_sample) into row `row` of `out` as dtype.
void pmj02_row(DType dtype, glm::uvec2 key, std::uint64_t index, std::uint64_t row, void* out) noexcept;
// padding::pmj02_pair_sample(key, pair, index).
glm::uvec2 pmj02_pair(glm::uvec2 key, glm::uvec4 pair, std::uint64_t index) noexcept;
// owen::ppj_owen_scramble(index, key).
std::uint32_t owen_scramble(std::uint64_t index, std::uint32_t key) noexcept;

// sobol-1 (sobol_kernels.hpp): sobol_odd_rows_scalar, sobol_window_scalar (plain stores), the
// reversed Sobol' dimensions 2 and 3 of an index, and the byte tables of the shared high part.
void sobol_odd_rows(glm::uvec2 key, std::uint32_t shuffle_key, bool shuffled, std::uint64_t first, std::uint64_t n,
                    std::uint32_t* out, std::size_t stride) noexcept;
void sobol_window(glm::uvec4 keys, std::uint64_t offset, std::uint64_t begin, std::uint64_t end, DType dtype,
                  void* out) noexcept;
glm::uvec2 sobol_dims23_reversed(std::uint32_t index) noexcept;
const Sobol23Tables& sobol23_tables() noexcept;

}  // namespace ppj::cpu::tail
