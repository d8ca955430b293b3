// nets.hpp - the (0,m,2)-net check shared by the pmj02-1 tests (definition and backends).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ppj::test {

// Points xy[first .. first + 2^m) (interleaved uint32 x, y; row stride `stride` words, 2 for
// plain rows) form a (0,m,2)-net: every 2^a x 2^(m-a) grid of elementary intervals of area 2^-m
// holds exactly one. Returns the number of (grid, cell) pairs that do not.
inline std::uint64_t net_failures(const std::uint32_t* xy, std::size_t first, unsigned m, std::size_t stride = 2) {
    const std::size_t count = std::size_t{1} << m;
    std::uint64_t failures = 0;
    std::vector<std::uint8_t> hits(count);
    for (unsigned a = 0; a <= m; ++a) {
        std::fill(hits.begin(), hits.end(), std::uint8_t{0});
        const unsigned b = m - a;
        for (std::size_t i = first; i < first + count; ++i) {
            const std::size_t cx = a == 0 ? 0 : xy[stride * i] >> (32 - a);
            const std::size_t cy = b == 0 ? 0 : xy[stride * i + 1] >> (32 - b);
            std::uint8_t& h = hits[(cx << b) | cy];
            h = static_cast<std::uint8_t>(h < 2 ? h + 1 : 2);
        }
        for (std::uint8_t h : hits) {
            failures += (h != 1);
        }
    }
    return failures;
}

inline std::uint64_t net_failures(const std::vector<std::uint32_t>& xy, std::size_t first, unsigned m) {
    return net_failures(xy.data(), first, m);
}

}  // namespace ppj::test
