// nets.hpp - the net checks shared by the pmj02-1 and sobol-1 tests: the (0,m,2)-net check and
// the t-value of a point set in any number of coordinates.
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

// The points first .. first + 2^m of rows of `stride` uint32 words, coordinate c of a row at word
// columns[c], form a (t,m,s)-net in base 2 (s = columns.size()): for every split of m - t binary
// digits over the s coordinates (a_1 + .. + a_s = m - t), each box of 2^a_1 x .. x 2^a_s
// elementary intervals holds exactly 2^t points.
inline bool is_net(const std::uint32_t* rows, std::size_t stride, const std::vector<unsigned>& columns,
                   std::size_t first, unsigned m, unsigned t) {
    const unsigned digits = m - t;
    const std::size_t count = std::size_t{1} << m;
    const std::size_t s = columns.size();
    // The coordinates column by column, as 64-bit words so that a shift by 32 takes no digit.
    std::vector<std::uint64_t> u(s * count);
    for (std::size_t c = 0; c < s; ++c) {
        for (std::size_t i = 0; i < count; ++i) {
            u[c * count + i] = rows[stride * (first + i) + columns[c]];
        }
    }
    std::vector<std::uint32_t> hits(std::size_t{1} << digits);
    std::vector<std::uint32_t> box(count);
    std::vector<unsigned> a(s, 0);
    a[s - 1] = digits;
    while (true) {
        std::fill(box.begin(), box.end(), 0u);
        for (std::size_t c = 0; c < s; ++c) {
            const std::uint64_t* col = u.data() + c * count;
            const unsigned shift = 32 - a[c];
            for (std::size_t i = 0; i < count; ++i) {
                box[i] = static_cast<std::uint32_t>((std::uint64_t{box[i]} << a[c]) | (col[i] >> shift));
            }
        }
        std::fill(hits.begin(), hits.end(), 0u);
        for (std::uint32_t b : box) {
            ++hits[b];
        }
        if (!std::all_of(hits.begin(), hits.end(), [t](std::uint32_t h) { return h == (1u << t); })) {
            return false;
        }
        // The next split: move one digit from the last coordinate's left neighbour chain (odometer).
        std::size_t c = s - 1;
        while (c > 0 && a[c] == 0) {
            --c;
        }
        if (c == 0) {
            return true;  // every digit is in coordinate 0: that was the last split
        }
        // a[c] > 0: give one digit to coordinate c - 1, the rest of a[c] back to the last.
        const unsigned rest = a[c] - 1;
        a[c] = 0;
        ++a[c - 1];
        a[s - 1] = rest;
    }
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
