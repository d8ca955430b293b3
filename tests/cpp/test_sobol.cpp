// test_sobol.cpp - the sobol-1 definition (core/shaders/sobol.glsl) against docs/ALGORITHM.md and
// the readable loops of cpu-reference: the direction numbers, Sobol' dimensions 2 and 3, the
// domains' keys, the test vectors, pair 0 and the even pairs as pmj02-1, and the guarantees of
// every prefix 2^m up to 2^18 and of aligned blocks: pair 2k a (0,m,2)-net, domain k a
// (t,m,4)-net and pair 2k + 1 a (t,m,2)-net with the t of the measured table.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "doc_tables.hpp"
#include "nets.hpp"
#include "padding.hpp"
#include "pairs_util.hpp"
#include "pmj02.hpp"
#include "reference_sobol.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using glm::uvec2;
using glm::uvec4;
using test::kMaxSeed;
using test::request_of;

std::uint32_t rev(std::uint32_t v) {
    return glm::bitfieldReverse(v);
}

// A stream of test indices: every bit pattern class (low, high, all ones, mixed).
std::vector<std::uint32_t> some_indices() {
    std::vector<std::uint32_t> out = {0u, 1u, 2u, 3u, 7u, 8u, 255u, 256u, 65535u, 65536u, 0x80000000u, 0xffffffffu};
    std::uint32_t x = 0x12345678u;
    for (int i = 0; i < 2000; ++i) {
        x = x * 1664525u + 1013904223u;
        out.push_back(x);
    }
    return out;
}

TEST(Definition, DirectionNumbersAreTheDocsTableAndTheRecurrence) {
    const auto rows = test::load_doc_table("sobol-directions", 3);
    ASSERT_EQ(rows.size(), 32u);
    const std::uint32_t m2[] = {1, 3};
    const std::uint32_t m3[] = {1, 3, 1};
    const auto v2 = reference::sobol_directions(2, 1, m2);
    const auto v3 = reference::sobol_directions(3, 1, m3);
    // Joe and Kuo's initial numbers m_k, as v_k = m_k 2^(32-k).
    EXPECT_EQ(v2[0], 0x80000000u);
    EXPECT_EQ(v2[1], 0xc0000000u);
    EXPECT_EQ(v3[2], 0x20000000u);
    // Dimension 1 from the same recurrence (s = 1, a = 0, m = 1) is the Pascal matrix of pmj02-1.
    const std::uint32_t m1[] = {1};
    const auto v1 = reference::sobol_directions(1, 0, m1);
    for (unsigned b = 0; b < 32; ++b) {
        EXPECT_EQ(rev(v1[b]), pmj02::pmj02_sobol1_reversed(1u << b)) << "bit " << b;
        ASSERT_EQ(test::number(rows[b][0]), b);
        EXPECT_EQ(test::number(rows[b][1]), v2[b]) << "dimension 2, bit " << b;
        EXPECT_EQ(test::number(rows[b][2]), v3[b]) << "dimension 3, bit " << b;
        // The shader's constants are rev(v).
        const uvec2 r = sobol1::sobol1_dims23_reversed(1u << b);
        EXPECT_EQ(r.x, rev(v2[b])) << "bit " << b;
        EXPECT_EQ(r.y, rev(v3[b])) << "bit " << b;
        // In the reversed domain bit b contributes only to bits 0..b: nested, as Owen scrambling needs.
        EXPECT_EQ(r.x >> b, 1u);
        EXPECT_EQ(r.y >> b, 1u);
    }
}

TEST(Definition, DimensionsTwoAndThreeEqualTheReadableSumAndAreLinear) {
    const auto indices = some_indices();
    for (std::size_t n = 0; n < indices.size(); ++n) {
        const std::uint32_t j = indices[n];
        const uvec2 r = sobol1::sobol1_dims23_reversed(j);
        const uvec2 x = reference::sobol_dims23(j);
        ASSERT_EQ(r.x, rev(x.x)) << "index " << j;
        ASSERT_EQ(r.y, rev(x.y)) << "index " << j;
        const std::uint32_t k = indices[(n * 7 + 3) % indices.size()];
        const uvec2 a = sobol1::sobol1_dims23_reversed(j ^ k);
        const uvec2 b = sobol1::sobol1_dims23_reversed(k);
        ASSERT_EQ(a.x, r.x ^ b.x);
        ASSERT_EQ(a.y, r.y ^ b.y);
    }
}

TEST(Definition, KeysOfTheDocsTableAndPmj02Keys) {
    const auto rows = test::load_doc_table("sobol-keys", 7);
    ASSERT_GE(rows.size(), 12u);
    for (const auto& row : rows) {
        const std::uint64_t seed = test::number(row[0]);
        const auto domain = static_cast<std::uint32_t>(test::number(row[1]));
        const uvec4 words = sobol1::sobol1_domain(static_cast<std::uint32_t>(seed),
                                                  static_cast<std::uint32_t>(seed >> 32), 2 * domain + 1);
        EXPECT_EQ(words, padding::pair_of(seed, 2 * domain));
        const uvec4 keys = sobol1::sobol1_keys(words.x, words.y);
        EXPECT_EQ(keys.x, test::number(row[2])) << row[0] << " domain " << row[1];
        EXPECT_EQ(keys.y, test::number(row[3])) << row[0] << " domain " << row[1];
        EXPECT_EQ(keys.z, test::number(row[4])) << row[0] << " domain " << row[1];
        EXPECT_EQ(keys.w, test::number(row[5])) << row[0] << " domain " << row[1];
        EXPECT_EQ(uvec2(keys.x, keys.y), pmj02::pmj02_key(words.x, words.y));
        if (domain == 0) {
            EXPECT_EQ(row[6], "-");
            EXPECT_EQ(words.w, 0u);
        } else {
            EXPECT_EQ(words.z, test::number(row[6]));
            EXPECT_EQ(words.w, 1u);
        }
    }
}

TEST(Definition, VectorsOfTheDocsTableOnTheDefinitionAndCpuReference) {
    const auto rows = test::load_doc_table("sobol-vectors", 5);
    ASSERT_GE(rows.size(), 60u);
    for (const auto& row : rows) {
        const std::uint64_t seed = test::number(row[0]);
        const auto index = static_cast<std::uint32_t>(test::number(row[1]));
        const auto pair = static_cast<std::uint32_t>(test::number(row[2]));
        const uvec2 want(static_cast<std::uint32_t>(test::number(row[3])),
                         static_cast<std::uint32_t>(test::number(row[4])));
        EXPECT_EQ(sobol1::sobol1_pair_sample(static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                                             pair, index),
                  want)
            << row[0] << " index " << row[1] << " pair " << row[2];
        for (std::uint32_t dimensions : {pair + 1, 64u}) {
            const auto xy = test::spec_u32(seed, request_of(Algorithm::sobol1, 1, index, dimensions));
            EXPECT_EQ(uvec2(xy[2 * pair], xy[2 * pair + 1]), want)
                << row[0] << " index " << row[1] << " pair " << row[2];
        }
    }
}

// Without dimensions, and in pair 0 and every even pair, sobol-1 is pmj02-1 (padded).
TEST(Definition, EvenPairsArePmj02AndThePlainShapeIsPmj02) {
    for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{7}, kMaxSeed}) {
        for (std::uint64_t offset : {std::uint64_t{0}, std::uint64_t{12345}, kIndexSpace - 300}) {
            EXPECT_EQ(test::spec_u32(seed, request_of(Algorithm::sobol1, 300, offset)),
                      test::spec_u32(seed, request_of(Algorithm::pmj02, 300, offset)));
            EXPECT_EQ(test::spec_u32(seed, request_of(Algorithm::sobol1, 300, offset, 1)),
                      test::spec_u32(seed, request_of(Algorithm::pmj02, 300, offset)));
            for (std::uint32_t dimensions : {2u, 3u, 7u, 64u}) {
                const auto sobol = test::spec_u32(seed, request_of(Algorithm::sobol1, 300, offset, dimensions));
                const auto pmj02 = test::spec_u32(seed, request_of(Algorithm::pmj02, 300, offset, dimensions));
                for (std::uint32_t d = 0; d < dimensions; d += 2) {
                    EXPECT_EQ(test::pair_column(sobol, dimensions, d), test::pair_column(pmj02, dimensions, d))
                        << "pair " << d << " of " << dimensions;
                }
                // Odd pairs are new points: not pmj02-1's padded pair.
                if (dimensions > 1) {
                    EXPECT_NE(test::pair_column(sobol, dimensions, 1), test::pair_column(pmj02, dimensions, 1));
                }
            }
        }
    }
    // The same pair of a domain does not depend on how many pairs are asked for.
    const auto four = test::spec_u32(9, request_of(Algorithm::sobol1, 64, 0, 4));
    const auto three = test::spec_u32(9, request_of(Algorithm::sobol1, 64, 0, 3));
    EXPECT_EQ(test::pair_column(four, 4, 3),
              test::pair_column(test::spec_u32(9, request_of(Algorithm::sobol1, 64, 0, 64)), 64, 3));
    EXPECT_EQ(test::pair_column(four, 4, 2), test::pair_column(three, 3, 2));
}

// ---- the guarantees: nets and t-values ----------------------------------------------------------

struct TTable {
    std::vector<unsigned> domain;  // t of a domain's 4D points, by m
    std::vector<unsigned> odd;     // t of its odd pair alone, by m
};

TTable t_table() {
    const auto rows = test::load_doc_table("sobol-t", 3);
    TTable t;
    for (std::size_t m = 0; m < rows.size(); ++m) {
        EXPECT_EQ(test::number(rows[m][0]), m);
        t.domain.push_back(static_cast<unsigned>(test::number(rows[m][1])));
        t.odd.push_back(static_cast<unsigned>(test::number(rows[m][2])));
    }
    return t;
}

TEST(Nets, TheDocumentedTableIsWhatTheIssueStates) {
    const TTable t = t_table();
    ASSERT_EQ(t.domain.size(), 19u);
    for (unsigned m = 0; m <= 18; ++m) {
        EXPECT_LE(t.domain[m], 3u) << m;
        EXPECT_LE(t.odd[m], 3u) << m;
        EXPECT_LE(t.domain[m], m) << m;
    }
    EXPECT_EQ(t.odd[17], 3u);
}

// Rows first .. first + 2^m of `xy` (pairs per row: `pairs`), domain k: pair 2k a (0,m,2)-net,
// and when the domain has two pairs, the 4D and the odd pair's t as in the table.
void expect_domain_nets(const std::vector<std::uint32_t>& xy, std::uint32_t pairs, std::uint32_t k, std::size_t first,
                        unsigned m, const TTable& t, const std::string& what) {
    const std::size_t stride = 2 * pairs;
    const unsigned c = 4 * k;
    EXPECT_EQ(test::net_failures(xy.data() + c, first, m, stride), 0u) << what << " pair " << 2 * k << " m " << m;
    if (2 * k + 1 < pairs) {
        EXPECT_EQ(test::t_value(xy.data(), stride, {c, c + 1, c + 2, c + 3}, first, m), t.domain[m])
            << what << " domain " << k << " m " << m;
        EXPECT_EQ(test::t_value(xy.data(), stride, {c + 2, c + 3}, first, m), t.odd[m])
            << what << " pair " << 2 * k + 1 << " m " << m;
    }
}

TEST(Nets, EveryPrefixUpTo2To18) {
    const TTable t = t_table();
    ASSERT_EQ(t.domain.size(), 19u);
    // Domains 0 and 1 (shuffled) of seed 0; domain 31 of the most pairs; the 2D last domain of 3.
    const auto two = test::spec_u32(0, request_of(Algorithm::sobol1, std::uint64_t{1} << 18, 0, 4));
    const auto last = test::spec_u32(kMaxSeed, request_of(Algorithm::sobol1, std::uint64_t{1} << 16, 0, 64));
    const auto odd = test::spec_u32(kMaxSeed, request_of(Algorithm::sobol1, std::uint64_t{1} << 16, 0, 3));
    for (unsigned m = 0; m <= 18; ++m) {
        expect_domain_nets(two, 4, 0, 0, m, t, "seed 0");
        expect_domain_nets(two, 4, 1, 0, m, t, "seed 0");
        if (m <= 16) {
            expect_domain_nets(last, 64, 31, 0, m, t, "seed 2^64-1 of 64 pairs");
            expect_domain_nets(odd, 3, 1, 0, m, t, "seed 2^64-1 of 3 pairs");
        }
    }
}

TEST(Nets, AlignedBlocksInTheMiddleAndAtTheEndOfTheIndexSpace) {
    const TTable t = t_table();
    ASSERT_EQ(t.domain.size(), 19u);
    for (unsigned m : {4u, 8u, 12u, 16u}) {
        const std::uint64_t size = std::uint64_t{1} << m;
        for (std::uint64_t first : {std::uint64_t{0x5a5a0000} / size * size, kIndexSpace - size}) {
            for (std::uint64_t seed : {std::uint64_t{42}, kMaxSeed}) {
                const auto xy = test::spec_u32(seed, request_of(Algorithm::sobol1, size, first, 5));
                const std::string what = "block at " + std::to_string(first) + " seed " + std::to_string(seed);
                for (std::uint32_t k = 0; k < 3; ++k) {
                    expect_domain_nets(xy, 5, k, 0, m, t, what);
                }
            }
        }
    }
}

// The net checks fail on points that are not nets: a window that straddles two aligned blocks,
// and pmj02-1's padded pairs 0 and 1 taken as one 4D point.
TEST(Nets, TheChecksCanFail) {
    const auto straddle = test::spec_u32(3, request_of(Algorithm::sobol1, 4096, 2048 + 100, 2));
    EXPECT_GT(test::t_value(straddle.data(), 4, {0, 1, 2, 3}, 0, 12), 3u);
    const auto padded = test::spec_u32(3, request_of(Algorithm::pmj02, 4096, 0, 2));
    EXPECT_GT(test::t_value(padded.data(), 4, {0, 1, 2, 3}, 0, 12), 3u);
    const auto sobol = test::spec_u32(3, request_of(Algorithm::sobol1, 4096, 0, 2));
    EXPECT_EQ(test::t_value(sobol.data(), 4, {0, 1, 2, 3}, 0, 12), 3u);
}

}  // namespace
}  // namespace ppj
