// inline_sample.hpp - the benchmark's methods inline-pj1 and inline-pmj02: what a renderer pays
// per sample when it calls the header-only API (ppj/sample.hpp) itself, one sample at a time on
// one thread, writing each into the output in the benchmark's dtype.
#pragma once

#include <cstdint>

#include "ppj/ppj.hpp"
#include "ppj/sample.hpp"

namespace ppj::bench {

// Samples [0, count) of `sequence` into `out` as rows of `dtype`.
template <class Sequence>
void inline_window(const Sequence& sequence, std::uint64_t count, DType dtype, void* out) {
    const auto n = static_cast<std::uint32_t>(count);
    if (dtype == DType::uint32) {
        auto* xy = static_cast<std::uint32_t*>(out);
        for (std::uint32_t i = 0; i < n; ++i) {
            const Sample s = sequence(i);
            xy[2 * std::uint64_t{i}] = s[0];
            xy[2 * std::uint64_t{i} + 1] = s[1];
        }
    } else if (dtype == DType::float32) {
        auto* xy = static_cast<float*>(out);
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::array<float, 2> f = to_float32(sequence(i));
            xy[2 * std::uint64_t{i}] = f[0];
            xy[2 * std::uint64_t{i} + 1] = f[1];
        }
    } else {
        auto* xy = static_cast<double*>(out);
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::array<double, 2> f = to_float64(sequence(i));
            xy[2 * std::uint64_t{i}] = f[0];
            xy[2 * std::uint64_t{i} + 1] = f[1];
        }
    }
}

// pj-1: ppj::pj1::Sequence(seed)(i), about log4(i) Philox steps each.
inline void inline_pj1(void* out, std::uint64_t count, std::uint64_t seed, DType dtype) {
    inline_window(pj1::Sequence(seed), count, dtype, out);
}

// pmj02-1: ppj::pmj02::Sequence(seed)(i), two hashes and two bit reversals each.
inline void inline_pmj02(void* out, std::uint64_t count, std::uint64_t seed, DType dtype) {
    inline_window(pmj02::Sequence(seed), count, dtype, out);
}

}  // namespace ppj::bench
