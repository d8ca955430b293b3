// nets.hpp - the net checks shared by the pmj02-1 and sobol-1 tests: the (0,m,2)-net check and
// the t-value of a point set in any number of coordinates.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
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

// The points first .. first + 2^m of rows of `stride` uint32 words, coordinate c of a row at word
// columns[c], form a (t,m,s)-net in base 2 (s = columns.size()): for every split of m - t binary
// digits over the s coordinates (a_1 + .. + a_s = m - t), each box of 2^a_1 x .. x 2^a_s
// elementary intervals holds exactly 2^t points.
inline bool is_net(const std::uint32_t* rows, std::size_t stride, const std::vector<unsigned>& columns,
                   std::size_t first, unsigned m, unsigned t) {
    const unsigned digits = m - t;
    const std::size_t count = std::size_t{1} << m;
    std::vector<std::uint32_t> hits(std::size_t{1} << digits);
    std::vector<unsigned> a(columns.size(), 0);
    // Every split, the last coordinate taking what is left: true when every box holds 2^t.
    std::function<bool(std::size_t, unsigned)> splits = [&](std::size_t c, unsigned left) {
        if (c + 1 < columns.size()) {
            for (unsigned take = 0; take <= left; ++take) {
                a[c] = take;
                if (!splits(c + 1, left - take)) {
                    return false;
                }
            }
            return true;
        }
        a[c] = left;
        std::fill(hits.begin(), hits.end(), 0u);
        for (std::size_t i = first; i < first + count; ++i) {
            std::size_t box = 0;
            for (std::size_t k = 0; k < columns.size(); ++k) {
                const std::uint32_t u = rows[stride * i + columns[k]];
                box = (box << a[k]) | (a[k] == 0 ? 0 : u >> (32 - a[k]));
            }
            ++hits[box];
        }
        return std::all_of(hits.begin(), hits.end(), [t](std::uint32_t h) { return h == (1u << t); });
    };
    return splits(0, digits);
}

// The smallest t for which those points form a (t,m,s)-net (m for a set that is none).
inline unsigned t_value(const std::uint32_t* rows, std::size_t stride, const std::vector<unsigned>& columns,
                        std::size_t first, unsigned m) {
    for (unsigned t = 0; t < m; ++t) {
        if (is_net(rows, stride, columns, first, m, t)) {
            return t;
        }
    }
    return m;
}

}  // namespace ppj::test
