// cpu_simd.cpp - the pj-1 kernel tables of backend "cpu": scalar here, AVX2 (8 lanes) and
// AVX-512 (16 lanes) in pj1_avx2.cpp and pj1_avx512.cpp, chosen at run time.
//
// This file is baseline x86-64 (or aarch64), like the rest of the library, so the binary runs on
// any processor of its baseline; only the per-instruction-set translation units get wider flags,
// and they export nothing but their tables (isa_tables.hpp).
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "cpu_kernels.hpp"
#include "cpu_scalar.hpp"
#include "environment.hpp"
#include "isa_tables.hpp"
#include "scalar_tails.hpp"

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

namespace tail {

void parent_children(DType dtype, glm::uvec2 key, unsigned level, std::uint64_t n, std::uint64_t s, std::uint64_t count,
                     unsigned first_kind, void* out) noexcept {
    switch (dtype) {
        case DType::uint32:
            return scalar::parent_children<DType::uint32>(key, level, n, s, count, first_kind, out);
        case DType::float32:
            return scalar::parent_children<DType::float32>(key, level, n, s, count, first_kind, out);
        case DType::float64:
            return scalar::parent_children<DType::float64>(key, level, n, s, count, first_kind, out);
    }
}

void window_child(DType dtype, glm::uvec2 key, unsigned level, std::uint64_t n, std::uint64_t s, unsigned kind,
                  std::uint64_t origin, void* out) noexcept {
    switch (dtype) {
        case DType::uint32:
            return scalar::window_child<DType::uint32>(key, level, n, s, kind, origin, out);
        case DType::float32:
            return scalar::window_child<DType::float32>(key, level, n, s, kind, origin, out);
        case DType::float64:
            return scalar::window_child<DType::float64>(key, level, n, s, kind, origin, out);
    }
}

void pj1_row(DType dtype, glm::uvec2 key, std::uint64_t index, std::uint64_t row, void* out) noexcept {
    const glm::uvec2 p = pj1::pj1_sample(key, static_cast<glm::uint>(index));
    switch (dtype) {
        case DType::uint32:
            return scalar::store_row<DType::uint32>(out, row, p);
        case DType::float32:
            return scalar::store_row<DType::float32>(out, row, p);
        case DType::float64:
            return scalar::store_row<DType::float64>(out, row, p);
    }
}

glm::uvec2 pj1_first(glm::uvec2 key) noexcept {
    return pj1::pj1_first(key);
}

}  // namespace tail

namespace {

// Fields in the order of struct Kernels (cpu_kernels.hpp).
const Kernels kScalar = {Isa::scalar,   "scalar", 2, 1, children_scalar, children_window_scalar,
                         window_scalar, nullptr,  1, 0, nullptr};

}  // namespace

bool supported(Isa isa) noexcept {
    switch (isa) {
        case Isa::scalar:
            return true;
#if PPJ_X86_KERNELS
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
#if PPJ_X86_KERNELS
    if (isa == Isa::avx512) {
        return kPj1Avx512;
    }
    if (isa == Isa::avx2) {
        return kPj1Avx2;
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
        return checked_kernels(isa, std::getenv("PPJ_CPU_SELF_CHECK_CORRUPT"), nullptr);
    }();
    return best;
}

}  // namespace ppj::cpu
