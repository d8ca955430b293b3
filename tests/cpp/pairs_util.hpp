// pairs_util.hpp - helpers of the pmj02-1 and padded-dimension backend tests (test_pairs*.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ppj/ppj.hpp"
#include "request.hpp"

namespace ppj::test {

// A Request from its fields: the core's one helper (request.hpp), shared with the benchmark.
using ppj::request_of;

// The output bytes of `request` for `seeds` from `backend`, the buffer first filled with a
// pattern so that rows left unwritten show up.
inline std::vector<unsigned char> output_of(const char* backend, const std::vector<std::uint64_t>& seeds,
                                            const Request& request) {
    std::vector<unsigned char> out(output_bytes(request, seeds.size()), 0xA5);
    generate_into(backend, seeds.data(), seeds.size(), request, out.data(), out.size());
    return out;
}

// The specification's rows (cpu-reference) as uint32.
inline std::vector<std::uint32_t> spec_u32(std::uint64_t seed, const Request& request) {
    return generate_u32("cpu-reference", seed, request);
}

// Index of the first differing word, or -1.
template <typename T>
long long first_difference(const std::vector<T>& a, const std::vector<T>& b) {
    if (a.size() != b.size()) {
        return 0;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i] != b[i]) {
            return static_cast<long long>(i);
        }
    }
    return -1;
}

// Pair d of every row of a padded uint32 output (count rows of `pairs` pairs), as plain rows.
inline std::vector<std::uint32_t> pair_column(const std::vector<std::uint32_t>& xy, std::uint32_t pairs,
                                              std::uint32_t d) {
    const std::size_t rows = xy.size() / (2 * pairs);
    std::vector<std::uint32_t> out(2 * rows);
    for (std::size_t i = 0; i < rows; ++i) {
        out[2 * i] = xy[2 * (i * pairs + d)];
        out[2 * i + 1] = xy[2 * (i * pairs + d) + 1];
    }
    return out;
}

inline std::string describe(const Request& r) {
    return std::string(algorithm_name(r.algorithm)) + " dimensions " + std::to_string(r.dimensions) + " offset " +
           std::to_string(r.offset) + " count " + std::to_string(r.count) + " " + dtype_name(r.dtype);
}

}  // namespace ppj::test
