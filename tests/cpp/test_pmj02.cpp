// test_pmj02.cpp - the pmj02-1 definition and the padded dimensions of both sequences: the Owen
// hash's nesting, Sobol' dimension 1, the test vectors of docs/ALGORITHM.md, the (0,m,2)-net
// property of prefixes and aligned blocks, and the padded pairs (pair 0, prefix properties kept,
// pairs decorrelated where a new seed alone is not).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "doc_tables.hpp"
#include "nets.hpp"
#include "padding.hpp"
#include "pmj02.hpp"
#include "reference_pmj02.hpp"
#include "sequence.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using glm::uint;
using glm::uvec2;
using glm::uvec4;

const std::uint64_t kSeeds[] = {0, 1, 2, 42, 0xdeadbeefcafef00dull, 0x8000000000000000ull, test::kMaxSeed};

// A fixed stream of test inputs (splitmix64), so every run checks the same values.
struct Stream {
    std::uint64_t state;
    std::uint64_t next() {
        std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    uint word() { return static_cast<uint>(next() >> 32); }
};

using test::net_failures;

// Samples [first, first + count) of pmj02-1 `seed` as interleaved uint32 (x, y).
std::vector<uint> pmj02_block(std::uint64_t seed, std::uint64_t first, std::uint64_t count) {
    const uvec2 key = pmj02::key_of(seed);
    std::vector<uint> xy(2 * count);
    for (std::uint64_t i = 0; i < count; ++i) {
        const uvec2 p = pmj02::pmj02_sample(key, static_cast<uint>(first + i));
        xy[2 * i] = p.x;
        xy[2 * i + 1] = p.y;
    }
    return xy;
}

TEST(NetCheck, FailsForPointsThatAreNotNets) {
    // Random points, and pj-1, whose 4^k prefixes are stratified on the square grid only.
    Stream stream{9};
    std::vector<uint> random(2 << 12);
    for (uint& w : random) {
        w = stream.word();
    }
    EXPECT_GT(net_failures(random, 0, 12), 100u);
    std::vector<uint> pj(2 << 12);
    for (uint i = 0; i < (1u << 12); ++i) {
        const uvec2 p = pj1::pj1_sample(pj1::key_of(1), i);
        pj[2 * i] = p.x;
        pj[2 * i + 1] = p.y;
    }
    EXPECT_EQ(test::stratification_failures(pj.data(), 1u << 12, 6), 0u);
    EXPECT_GT(net_failures(pj, 0, 12), 100u);
}

TEST(OwenHash, BitKDependsOnlyOnBitsUpToK) {
    Stream stream{1};
    for (int trial = 0; trial < 2000; ++trial) {
        const uint v = stream.word();
        const uint key = stream.word();
        const uint h = owen::ppj_owen_hash(v, key);
        for (unsigned j = 0; j < 32; ++j) {
            const uint flipped = owen::ppj_owen_hash(v ^ (1u << j), key);
            const uint below = (j == 0) ? 0u : (0xffffffffu >> (32 - j));
            // Bits below j never move, bit j always flips: a nested uniform scramble.
            ASSERT_EQ((h ^ flipped) & below, 0u) << "v " << v << " key " << key << " bit " << j;
            ASSERT_EQ(((h ^ flipped) >> j) & 1u, 1u) << "v " << v << " key " << key << " bit " << j;
        }
    }
}

TEST(OwenHash, ScrambleMapsAlignedBlocksOntoAlignedBlocks) {
    Stream stream{2};
    for (unsigned m : {0u, 1u, 5u, 12u, 16u}) {
        for (int trial = 0; trial < 8; ++trial) {
            const uint key = stream.word();
            const uint c = (m == 0) ? stream.word() : stream.word() >> m;
            std::set<uint> images;
            uint image_block = 0;
            for (uint r = 0; r < (1u << m); ++r) {
                const uint image = owen::ppj_owen_scramble((c << m) | r, key);
                if (r == 0) {
                    image_block = image >> m;
                }
                ASSERT_EQ(image >> m, image_block) << "m " << m << " key " << key;
                images.insert(image);
            }
            EXPECT_EQ(images.size(), std::size_t{1} << m) << "m " << m << " key " << key;
        }
    }
}

TEST(Pmj02, SobolDimensionOneMatchesItsDirectionNumbers) {
    // Sobol' dimension 1 (primitive polynomial x + 1, m_1 = 1): v_0 = 2^31, v_j = v_(j-1) ^ (v_(j-1) >> 1).
    uint direction[32];
    direction[0] = 0x80000000u;
    for (unsigned j = 1; j < 32; ++j) {
        direction[j] = direction[j - 1] ^ (direction[j - 1] >> 1);
    }
    Stream stream{3};
    for (int trial = 0; trial < 20000; ++trial) {
        const uint index = trial < 4096 ? static_cast<uint>(trial) : stream.word();
        uint y = 0;
        for (unsigned j = 0; j < 32; ++j) {
            if ((index >> j) & 1u) {
                y ^= direction[j];
            }
        }
        ASSERT_EQ(pmj02::pmj02_sobol1_reversed(index), glm::bitfieldReverse(y)) << "index " << index;
    }
}

TEST(Pmj02, KeyIsPhiloxOfTheSeed) {
    const uvec2 key = pmj02::key_of(0x0123456789abcdefull);
    const uvec4 block = pj1::pj1_philox4x32_10(uvec4(0u, 0u, 0u, 0x706d6a30u), uvec2(0x89abcdefu, 0x01234567u));
    EXPECT_EQ(key.x, block.x);
    EXPECT_EQ(key.y, block.y);
    std::set<std::pair<uint, uint>> keys;
    for (std::uint64_t seed : kSeeds) {
        keys.insert({pmj02::key_of(seed).x, pmj02::key_of(seed).y});
    }
    EXPECT_EQ(keys.size(), std::size(kSeeds));
}

TEST(Pmj02, TestVectorsOfAlgorithmDoc) {
    const auto rows = test::load_doc_table("pmj02-vectors", 4);
    ASSERT_GE(rows.size(), 40u) << "docs/ALGORITHM.md should list at least 40 pmj02-1 vectors";
    std::set<std::uint64_t> seeds;
    for (const auto& row : rows) {
        const std::uint64_t seed = test::number(row[0]);
        const std::uint64_t index = test::number(row[1]);
        ASSERT_LT(index, std::uint64_t{1} << 32);
        const uvec2 p = pmj02::pmj02_sample(pmj02::key_of(seed), static_cast<uint>(index));
        EXPECT_EQ(p.x, test::number(row[2])) << "seed " << row[0] << " index " << index;
        EXPECT_EQ(p.y, test::number(row[3])) << "seed " << row[0] << " index " << index;
        seeds.insert(seed);
    }
    EXPECT_TRUE(seeds.count(0) && seeds.count(test::kMaxSeed)) << "the vectors must cover seeds 0 and 2^64-1";
}

TEST(Pmj02, EveryPrefixOfTwoToTheMIsANet) {
    for (std::uint64_t seed : kSeeds) {
        const auto xy = pmj02_block(seed, 0, std::uint64_t{1} << 20);
        for (unsigned m = 0; m <= 20; ++m) {
            EXPECT_EQ(net_failures(xy, 0, m), 0u) << "seed " << seed << " prefix 2^" << m;
        }
    }
}

TEST(Pmj02, EveryAlignedBlockIsANet) {
    Stream stream{4};
    for (std::uint64_t seed : kSeeds) {
        for (unsigned m : {1u, 4u, 7u, 10u, 13u, 16u}) {
            const std::uint64_t blocks = std::uint64_t{1} << (32 - m);
            // The first blocks, the last blocks (ending at 2^32) and some between.
            std::vector<std::uint64_t> starts = {1, 2, 3, blocks - 2, blocks - 1};
            for (int k = 0; k < 4; ++k) {
                starts.push_back(stream.next() % blocks);
            }
            // All the blocks of one 2^20 window at the top of the index space, for small m.
            const auto top = pmj02_block(seed, (std::uint64_t{1} << 32) - (std::uint64_t{1} << 16), 1u << 16);
            for (std::uint64_t b = 0; b < (std::uint64_t{1} << (16 - m)); ++b) {
                ASSERT_EQ(net_failures(top, b << m, m), 0u) << "seed " << seed << " top window block " << b;
            }
            for (std::uint64_t c : starts) {
                const auto xy = pmj02_block(seed, c << m, std::uint64_t{1} << m);
                EXPECT_EQ(net_failures(xy, 0, m), 0u) << "seed " << seed << " block " << c << " of 2^" << m;
            }
        }
        const auto last = pmj02_block(seed, (std::uint64_t{1} << 32) - (std::uint64_t{1} << 20), 1u << 20);
        EXPECT_EQ(net_failures(last, 0, 20), 0u) << "seed " << seed << " the last block of 2^20";
    }
}

TEST(Pmj02, EveryPowerOfFourPrefixIsStratifiedOnItsGrid) {
    const auto xy = pmj02_block(7, 0, std::uint64_t{1} << 20);
    for (unsigned k = 0; k <= 10; ++k) {
        EXPECT_EQ(test::stratification_failures(xy.data(), std::uint64_t{1} << (2 * k), k), 0u) << "4^" << k;
    }
}

TEST(Pmj02, SharedDefinitionEqualsReadableReference) {
    Stream stream{6};
    for (std::uint64_t seed : kSeeds) {
        const std::uint64_t offsets[] = {0, 1000, stream.next() % ((std::uint64_t{1} << 32) - 4096),
                                         (std::uint64_t{1} << 32) - 4096};
        for (std::uint64_t offset : offsets) {
            std::vector<uint> reference(2 * 4096);
            reference::pmj02_window(seed, offset, 4096, reference.data());
            EXPECT_EQ(pmj02_block(seed, offset, 4096), reference) << "seed " << seed << " offset " << offset;
        }
    }
}

// ---- Padded dimensions --------------------------------------------------------------------

TEST(Padding, PairDerivation) {
    for (std::uint64_t seed : kSeeds) {
        const uvec4 zero = padding::pair_of(seed, 0);
        EXPECT_EQ(padding::pair_seed(zero), seed);
        EXPECT_EQ(zero.w, 0u);
        std::set<std::uint64_t> pair_seeds = {seed};
        std::set<uint> shuffle_keys;
        for (uint d = 1; d < padding::kMaxPairs; ++d) {
            const uvec4 pair = padding::pair_of(seed, d);
            const uvec4 block = pj1::pj1_philox4x32_10(uvec4(d, 0u, 0u, 0x70616430u), pj1::key_of(seed));
            EXPECT_EQ(pair, uvec4(block.x, block.y, block.z, 1u)) << "seed " << seed << " pair " << d;
            pair_seeds.insert(padding::pair_seed(pair));
            shuffle_keys.insert(pair.z);
        }
        EXPECT_EQ(pair_seeds.size(), padding::kMaxPairs) << "seed " << seed;
        EXPECT_EQ(shuffle_keys.size(), padding::kMaxPairs - 1) << "seed " << seed;
    }
}

TEST(Padding, PairZeroIsThePlainSequence) {
    Stream stream{5};
    for (std::uint64_t seed : kSeeds) {
        const uvec4 pair = padding::pair_of(seed, 0);
        const uvec2 key = padding::pmj02_pair_key(pair);
        for (int t = 0; t < 3000; ++t) {
            const uint i = t < 1000 ? static_cast<uint>(t) : stream.word();
            EXPECT_EQ(padding::pmj02_pair_sample(key, pair, i), pmj02::pmj02_sample(pmj02::key_of(seed), i));
            if (t % 3 == 0) {
                EXPECT_EQ(padding::pj1_pair_sample(pair, i), pj1::pj1_sample(pj1::key_of(seed), i));
            }
        }
    }
}

TEST(Padding, TestVectorsOfAlgorithmDoc) {
    const auto pairs = test::load_doc_table("padding-pairs", 4);
    ASSERT_GE(pairs.size(), 8u);
    for (const auto& row : pairs) {
        const uvec4 pair = padding::pair_of(test::number(row[0]), static_cast<uint>(test::number(row[1])));
        EXPECT_EQ(padding::pair_seed(pair), test::number(row[2])) << "seed " << row[0] << " pair " << row[1];
        if (row[3] == "-") {  // no shuffle
            EXPECT_EQ(pair.w, 0u) << "seed " << row[0] << " pair " << row[1];
        } else {
            EXPECT_EQ(pair.w, 1u) << "seed " << row[0] << " pair " << row[1];
            EXPECT_EQ(pair.z, test::number(row[3])) << "seed " << row[0] << " pair " << row[1];
        }
    }
    const auto indices = test::load_doc_table("padding-index", 4);
    ASSERT_GE(indices.size(), 8u);
    for (const auto& row : indices) {
        const uvec4 pair = padding::pair_of(test::number(row[0]), static_cast<uint>(test::number(row[1])));
        EXPECT_EQ(padding::ppj_padding_index(pair, static_cast<uint>(test::number(row[2]))), test::number(row[3]))
            << "seed " << row[0] << " pair " << row[1] << " index " << row[2];
    }
    const auto rows = test::load_doc_table("padded-vectors", 6);
    ASSERT_GE(rows.size(), 40u);
    std::set<std::string> algorithms;
    for (const auto& row : rows) {
        const uvec4 pair = padding::pair_of(test::number(row[1]), static_cast<uint>(test::number(row[2])));
        const uint index = static_cast<uint>(test::number(row[3]));
        uvec2 p;
        if (row[0] == "pj-1") {
            p = padding::pj1_pair_sample(pair, index);
        } else {
            ASSERT_EQ(row[0], "pmj02-1");
            p = padding::pmj02_pair_sample(padding::pmj02_pair_key(pair), pair, index);
        }
        const std::string where = row[0] + " seed " + row[1] + " pair " + row[2] + " index " + row[3];
        EXPECT_EQ(p.x, test::number(row[4])) << where;
        EXPECT_EQ(p.y, test::number(row[5])) << where;
        algorithms.insert(row[0]);
    }
    EXPECT_EQ(algorithms.size(), 2u) << "padded vectors for both algorithms";
}

TEST(Padding, Pmj02PairPrefixesAreNets) {
    for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{1}, test::kMaxSeed}) {
        for (uint d : {1u, 2u, 63u}) {
            const uvec4 pair = padding::pair_of(seed, d);
            const uvec2 key = padding::pmj02_pair_key(pair);
            const std::size_t count = std::size_t{1} << 18;
            std::vector<uint> xy(2 * count);
            for (std::size_t i = 0; i < count; ++i) {
                const uvec2 p = padding::pmj02_pair_sample(key, pair, static_cast<uint>(i));
                xy[2 * i] = p.x;
                xy[2 * i + 1] = p.y;
            }
            for (unsigned m = 0; m <= 18; ++m) {
                EXPECT_EQ(net_failures(xy, 0, m), 0u) << "seed " << seed << " pair " << d << " prefix 2^" << m;
            }
        }
    }
}

TEST(Padding, Pj1PairPrefixesAreStratified) {
    for (std::uint64_t seed : {std::uint64_t{0}, test::kMaxSeed}) {
        for (uint d : {1u, 63u}) {
            const uvec4 pair = padding::pair_of(seed, d);
            const std::size_t count = std::size_t{1} << 16;
            std::vector<uint> xy(2 * count);
            for (std::size_t i = 0; i < count; ++i) {
                const uvec2 p = padding::pj1_pair_sample(pair, static_cast<uint>(i));
                xy[2 * i] = p.x;
                xy[2 * i + 1] = p.y;
            }
            for (unsigned k = 0; k <= 8; ++k) {
                const std::size_t n = std::size_t{1} << (2 * k);
                EXPECT_EQ(test::stratification_failures(xy.data(), n, k), 0u) << "seed " << seed << " pair " << d;
                if (k == 8) {
                    break;
                }
                // The prefix of 2 x 4^k: two samples in each cell, in diagonally opposite sub-quadrants.
                std::vector<int> quadrants(n, -1);
                std::uint64_t failures = 0;
                for (std::size_t i = 0; i < 2 * n; ++i) {
                    const std::size_t cx = k == 0 ? 0 : xy[2 * i] >> (32 - k);
                    const std::size_t cy = k == 0 ? 0 : xy[2 * i + 1] >> (32 - k);
                    const int q = static_cast<int>(test::sub_quadrant(xy[2 * i], xy[2 * i + 1], k));
                    int& seen = quadrants[(cy << k) | cx];
                    if (seen == -1) {
                        seen = q;
                    } else if (seen >= 0) {
                        failures += (seen != (q ^ 3));
                        seen = -2;
                    } else {
                        ++failures;
                    }
                }
                EXPECT_EQ(failures, 0u) << "seed " << seed << " pair " << d << " prefix 2 x 4^" << k;
            }
        }
    }
}

TEST(Padding, PairFunctionsEqualReadableReference) {
    const unsigned pairs = 5;
    const std::uint64_t count = 300;
    for (bool pmj02 : {false, true}) {
        for (std::uint64_t seed : {std::uint64_t{3}, test::kMaxSeed}) {
            for (std::uint64_t offset : {std::uint64_t{0}, (std::uint64_t{1} << 32) - count}) {
                std::vector<uint> xy(2 * pairs * count);
                reference::padded_window(pmj02, seed, offset, count, pairs, xy.data());
                for (uint d = 0; d < pairs; ++d) {
                    const uvec4 pair = padding::pair_of(seed, d);
                    const uvec2 key = padding::pmj02_pair_key(pair);
                    for (std::uint64_t i = 0; i < count; ++i) {
                        const uint index = static_cast<uint>(offset + i);
                        const uvec2 p = pmj02 ? padding::pmj02_pair_sample(key, pair, index)
                                              : padding::pj1_pair_sample(pair, index);
                        ASSERT_EQ(p, uvec2(xy[2 * (i * pairs + d)], xy[2 * (i * pairs + d) + 1]))
                            << (pmj02 ? "pmj02-1" : "pj-1") << " seed " << seed << " pair " << d << " index " << index;
                    }
                }
            }
        }
    }
}

// The 4D product integrand x_a y_a x_b y_b (integral 1/16) over pairs a and b of N = 4096
// samples: RMSE over 32 seeds, as a multiple of random sampling's sigma / sqrt(N). Pairs that are
// each stratified but paired at random give sqrt(Var(xy)^2 / Var(xyxy)) = 0.53 (measured
// 0.5-0.65); pairing by index with only a new seed per pair gives 14-17 (both algorithms).
double product_error_vs_random(bool pmj02, uint pair_a, uint pair_b, bool shuffled) {
    const unsigned n = 4096;
    const int seeds = 32;
    double squared = 0;
    for (int s = 1; s <= seeds; ++s) {
        const std::uint64_t seed = static_cast<std::uint64_t>(s) * 0x9e3779b97f4a7c15ull;
        uvec4 a = padding::pair_of(seed, pair_a);
        uvec4 b = padding::pair_of(seed, pair_b);
        if (!shuffled) {  // naive padding: the pair's own seed, the same index
            a.w = 0u;
            b.w = 0u;
        }
        const uvec2 key_a = padding::pmj02_pair_key(a);
        const uvec2 key_b = padding::pmj02_pair_key(b);
        double sum = 0;
        for (uint i = 0; i < n; ++i) {
            const uvec2 p = pmj02 ? padding::pmj02_pair_sample(key_a, a, i) : padding::pj1_pair_sample(a, i);
            const uvec2 q = pmj02 ? padding::pmj02_pair_sample(key_b, b, i) : padding::pj1_pair_sample(b, i);
            sum += std::ldexp(static_cast<double>(p.x) * p.y, -64) * std::ldexp(static_cast<double>(q.x) * q.y, -64);
        }
        const double error = sum / n - 1.0 / 16;
        squared += error * error;
    }
    const double random_rmse = std::sqrt((1.0 / 81 - 1.0 / 256) / n);
    return std::sqrt(squared / seeds) / random_rmse;
}

TEST(Padding, PairsAreDecorrelatedWhereNaivePaddingIsNot) {
    const std::pair<uint, uint> pairs[] = {{0, 1}, {1, 2}, {5, 63}};
    for (bool pmj02 : {false, true}) {
        for (const auto& [a, b] : pairs) {
            const double padded = product_error_vs_random(pmj02, a, b, true);
            const double naive = product_error_vs_random(pmj02, a, b, false);
            std::printf("%-7s pairs %2u,%2u: RMSE / random: shuffled %.2f, naive %.2f\n", pmj02 ? "pmj02-1" : "pj-1", a,
                        b, padded, naive);
            EXPECT_LT(padded, 1.0) << (pmj02 ? "pmj02-1" : "pj-1") << " pairs " << a << ", " << b;
            EXPECT_GT(naive, 3.0) << (pmj02 ? "pmj02-1" : "pj-1") << " pairs " << a << ", " << b
                                  << ": the naive padding should fail this test";
        }
    }
}

}  // namespace
}  // namespace ppj
