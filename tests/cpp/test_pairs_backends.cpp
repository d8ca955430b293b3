// test_pairs_backends.cpp - pmj02-1 and padded dimensions on every backend (cpu-reference, cpu,
// vulkan on lavapipe, auto): the test vectors of docs/ALGORITHM.md, the (0,m,2)-nets of every
// 2^m prefix up to 2^20 and of aligned blocks, bit identity with cpu-reference for counts,
// windows (up to the end of the index space), batches and dtypes, and the padded shapes: pair 0
// is the plain sequence, every pair keeps its sequence's prefix properties.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "doc_tables.hpp"
#include "nets.hpp"
#include "output.hpp"
#include "pairs_util.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using test::kMaxSeed;
using test::request_of;

class EveryBackend : public testing::TestWithParam<const char*> {
  protected:
    std::vector<std::uint32_t> u32(std::uint64_t seed, const Request& request) const {
        return generate_u32(GetParam(), seed, request);
    }
};

std::string backend_case_name(const testing::TestParamInfo<const char*>& info) {
    std::string name = info.param;
    std::replace(name.begin(), name.end(), '-', '_');
    return name;
}

TEST_P(EveryBackend, Pmj02VectorsOfTheAlgorithmDoc) {
    const auto rows = test::load_doc_table("pmj02-vectors", 4);
    ASSERT_GE(rows.size(), 40u);
    for (const auto& row : rows) {
        const auto xy = u32(test::number(row[0]), request_of(Algorithm::pmj02, 1, test::number(row[1])));
        ASSERT_EQ(xy.size(), 2u);
        EXPECT_EQ(xy[0], test::number(row[2])) << "seed " << row[0] << " index " << row[1];
        EXPECT_EQ(xy[1], test::number(row[3])) << "seed " << row[0] << " index " << row[1];
    }
}

TEST_P(EveryBackend, PaddedVectorsOfTheAlgorithmDoc) {
    const auto rows = test::load_doc_table("padded-vectors", 6);
    ASSERT_GE(rows.size(), 40u);
    // One request of 64 pairs per (algorithm, seed, index), read at the row's pair.
    std::map<std::tuple<std::string, std::uint64_t, std::uint64_t>, std::vector<std::uint32_t>> made;
    for (const auto& row : rows) {
        const auto where = std::make_tuple(row[0], test::number(row[1]), test::number(row[3]));
        if (made.count(where) == 0) {
            const Request r = request_of(parse_algorithm(row[0]), 1, std::get<2>(where), kMaxDimensions);
            made[where] = u32(std::get<1>(where), r);
        }
        const auto& xy = made[where];
        ASSERT_EQ(xy.size(), 2u * kMaxDimensions);
        const std::uint64_t d = test::number(row[2]);
        const std::string label = row[0] + " seed " + row[1] + " pair " + row[2] + " index " + row[3];
        EXPECT_EQ(xy[2 * d], test::number(row[4])) << label;
        EXPECT_EQ(xy[2 * d + 1], test::number(row[5])) << label;
    }
}

TEST_P(EveryBackend, Pmj02PrefixesAreNetsUpTo2To20) {
    for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed, std::uint64_t{0xdeadbeefcafef00d}}) {
        const auto xy = u32(seed, request_of(Algorithm::pmj02, std::uint64_t{1} << 20));
        for (unsigned m = 0; m <= 20; ++m) {
            EXPECT_EQ(test::net_failures(xy, 0, m), 0u) << "seed " << seed << " prefix 2^" << m;
        }
        // The 4^k prefixes are stratified on the 2^k grid, as pj-1's.
        for (unsigned k = 0; k <= 10; ++k) {
            EXPECT_EQ(test::stratification_failures(xy.data(), std::uint64_t{1} << (2 * k), k), 0u) << seed;
        }
    }
}

TEST_P(EveryBackend, Pmj02AlignedBlocksAreNets) {
    const std::uint64_t top = kIndexSpace;
    for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
        // Windows of 2^16 in the middle and 2^20 at the very end of the index space: the window
        // and each aligned block inside it.
        for (auto [offset, log2_count] : {std::pair<std::uint64_t, unsigned>{(std::uint64_t{1} << 31) + (5u << 16), 16},
                                          {std::uint64_t{3} << 30, 16},
                                          {top - (std::uint64_t{1} << 20), 20}}) {
            const auto xy = u32(seed, request_of(Algorithm::pmj02, std::uint64_t{1} << log2_count, offset));
            EXPECT_EQ(test::net_failures(xy, 0, log2_count), 0u) << "seed " << seed << " offset " << offset;
            for (unsigned m : {1u, 5u, 10u}) {
                std::uint64_t failures = 0;
                for (std::uint64_t b = 0; b < (std::uint64_t{1} << (log2_count - m)); ++b) {
                    failures += test::net_failures(xy, b << m, m);
                }
                EXPECT_EQ(failures, 0u) << "seed " << seed << " offset " << offset << " blocks of 2^" << m;
            }
        }
    }
}

TEST_P(EveryBackend, Pmj02EqualsReferenceForCountsAndWindows) {
    const std::uint64_t counts[] = {1, 2, 3, 15, 16, 17, 63, 64, 65, 255, 1000, 4097, 70001};
    const std::uint64_t offsets[] = {0, 1, 12345, (std::uint64_t{1} << 31) - 7};
    for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{12345}, kMaxSeed}) {
        for (std::uint64_t offset : offsets) {
            const auto spec = test::spec_u32(seed, request_of(Algorithm::pmj02, 70001, offset));
            for (std::uint64_t count : counts) {
                const auto got = u32(seed, request_of(Algorithm::pmj02, count, offset));
                ASSERT_EQ(got.size(), 2 * count);
                EXPECT_TRUE(std::equal(got.begin(), got.end(), spec.begin()))
                    << "seed " << seed << " offset " << offset << " count " << count;
            }
        }
    }
}

// Both algorithms, padded or not, in the last samples of the index space and across 2^31.
TEST_P(EveryBackend, WindowsAtTheEndOfTheIndexSpaceEqualReference) {
    const std::pair<std::uint64_t, std::uint64_t> windows[] = {
        {kIndexSpace - 1, 1}, {kIndexSpace - 1000, 1000}, {(std::uint64_t{1} << 31) - 300, 600}};
    for (Algorithm algorithm : kAlgorithms) {
        for (std::uint32_t dimensions : {0u, 5u}) {
            for (auto [offset, count] : windows) {
                const Request r = request_of(algorithm, count, offset, dimensions);
                for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
                    EXPECT_EQ(u32(seed, r), test::spec_u32(seed, r)) << "seed " << seed << " " << test::describe(r);
                }
            }
        }
    }
}

TEST_P(EveryBackend, PaddedEqualsReference) {
    const std::pair<std::uint64_t, std::uint64_t> windows[] = {
        {0, 1}, {0, 100}, {5, 300}, {1000, 4096}, {kIndexSpace - 77, 77}};
    for (Algorithm algorithm : kAlgorithms) {
        for (std::uint32_t dimensions : {2u, 3u, 17u, 64u}) {
            for (auto [offset, count] : windows) {
                if (algorithm == Algorithm::pj1 && dimensions == 64 && count > 1000) {
                    continue;  // the reference's pj-1 pairs are slow; 64 pairs are covered by the others
                }
                const Request r = request_of(algorithm, count, offset, dimensions);
                const std::uint64_t seed = 0x0123456789abcdefull;
                EXPECT_EQ(test::first_difference(u32(seed, r), test::spec_u32(seed, r)), -1) << test::describe(r);
            }
        }
    }
}

TEST_P(EveryBackend, DimensionsOneIsThePlainSequence) {
    for (Algorithm algorithm : kAlgorithms) {
        for (auto [offset, count] : {std::pair<std::uint64_t, std::uint64_t>{0, 5000}, {333, 777}}) {
            for (DType dtype : {DType::uint32, DType::float32, DType::float64}) {
                const Request plain = request_of(algorithm, count, offset, 0, dtype);
                const Request one = request_of(algorithm, count, offset, 1, dtype);
                EXPECT_EQ(output_bytes(plain, 3), output_bytes(one, 3));
                const std::vector<std::uint64_t> seeds = {1, 2, kMaxSeed};
                EXPECT_EQ(test::output_of(GetParam(), seeds, one), test::output_of(GetParam(), seeds, plain))
                    << test::describe(one);
            }
        }
    }
}

TEST_P(EveryBackend, PaddedPairZeroIsThePlainSequenceAndEveryPairKeepsItsPrefixProperties) {
    const std::uint32_t pairs = 4;
    for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
        // pmj02-1: every 2^m prefix of every pair is a net.
        {
            const std::uint64_t count = std::uint64_t{1} << 16;
            const auto xy = u32(seed, request_of(Algorithm::pmj02, count, 0, pairs));
            EXPECT_EQ(test::pair_column(xy, pairs, 0), u32(seed, request_of(Algorithm::pmj02, count)));
            for (std::uint32_t d = 0; d < pairs; ++d) {
                const auto column = test::pair_column(xy, pairs, d);
                for (unsigned m = 0; m <= 16; ++m) {
                    EXPECT_EQ(test::net_failures(column, 0, m), 0u) << "seed " << seed << " pair " << d << " 2^" << m;
                }
            }
        }
        // pj-1: every 4^k prefix of every pair is stratified on the 2^k grid.
        {
            const std::uint64_t count = std::uint64_t{1} << 14;
            const auto xy = u32(seed, request_of(Algorithm::pj1, count, 0, pairs));
            EXPECT_EQ(test::pair_column(xy, pairs, 0), u32(seed, request_of(Algorithm::pj1, count)));
            for (std::uint32_t d = 0; d < pairs; ++d) {
                const auto column = test::pair_column(xy, pairs, d);
                for (unsigned k = 0; k <= 7; ++k) {
                    EXPECT_EQ(test::stratification_failures(column.data(), std::uint64_t{1} << (2 * k), k), 0u)
                        << "seed " << seed << " pair " << d << " 4^" << k;
                }
            }
        }
    }
}

TEST_P(EveryBackend, BatchEqualsOneCallPerSeed) {
    const std::vector<std::uint64_t> seeds = {0, 1, 2, kMaxSeed, 0x8000000000000000ull, 77};
    for (Algorithm algorithm : kAlgorithms) {
        for (std::uint32_t dimensions : {0u, 5u}) {
            if (algorithm == Algorithm::pj1 && dimensions == 0) {
                continue;  // test_backends.cpp
            }
            for (auto [offset, count] : {std::pair<std::uint64_t, std::uint64_t>{0, 1000}, {0, 1}, {12, 300}}) {
                const Request r = request_of(algorithm, count, offset, dimensions);
                const auto batch = test::output_of(GetParam(), seeds, r);
                const std::size_t per_seed = output_bytes(r, 1);
                for (std::size_t j = 0; j < seeds.size(); ++j) {
                    const auto one = u32(seeds[j], r);
                    EXPECT_EQ(std::memcmp(batch.data() + j * per_seed, one.data(), per_seed), 0)
                        << "seed " << seeds[j] << " " << test::describe(r);
                }
            }
        }
    }
}

TEST_P(EveryBackend, DtypesAreTheConversionOfTheRawCoordinates) {
    for (Algorithm algorithm : kAlgorithms) {
        for (std::uint32_t dimensions : {0u, 3u}) {
            for (std::uint64_t offset : {std::uint64_t{0}, std::uint64_t{1000}}) {
                Request r = request_of(algorithm, 5000, offset, dimensions);
                const auto raw = u32(3, r);
                r.dtype = DType::float32;
                const auto f32 = test::output_of(GetParam(), {3}, r);
                r.dtype = DType::float64;
                const auto f64 = test::output_of(GetParam(), {3}, r);
                ASSERT_EQ(f32.size(), raw.size() * 4);
                ASSERT_EQ(f64.size(), raw.size() * 8);
                const auto* f = reinterpret_cast<const float*>(f32.data());
                const auto* g = reinterpret_cast<const double*>(f64.data());
                for (std::size_t i = 0; i < raw.size(); ++i) {
                    ASSERT_EQ(f[i], to_float32(raw[i])) << i << " " << test::describe(r);
                    ASSERT_LT(f[i], 1.0f);
                    ASSERT_EQ(g[i], to_float64(raw[i])) << i << " " << test::describe(r);
                }
            }
        }
    }
}

TEST_P(EveryBackend, SeedsAndPairsDiffer) {
    const auto a = u32(0, request_of(Algorithm::pmj02, 4096));
    const auto b = u32(kMaxSeed, request_of(Algorithm::pmj02, 4096));
    const auto pj = u32(0, request_of(Algorithm::pj1, 4096));
    std::size_t same = 0;
    std::size_t same_pj = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        same += a[i] == b[i];
        same_pj += a[i] == pj[i];
    }
    EXPECT_LT(same, 8u);
    EXPECT_LT(same_pj, 8u);
    const auto padded = u32(5, request_of(Algorithm::pmj02, 4096, 0, 2));
    EXPECT_NE(test::pair_column(padded, 2, 0), test::pair_column(padded, 2, 1));
}

TEST_P(EveryBackend, EmptyRequestsWriteNothing) {
    for (Algorithm algorithm : kAlgorithms) {
        Request r = request_of(algorithm, 0, kIndexSpace, kMaxDimensions);
        const std::uint64_t seed = 1;
        EXPECT_NO_THROW(generate_into(GetParam(), &seed, 1, r, nullptr, 0));
        r.count = 3;
        r.offset = 0;
        EXPECT_NO_THROW(generate_into(GetParam(), &seed, 0, r, nullptr, 0));
    }
}

INSTANTIATE_TEST_SUITE_P(Backends, EveryBackend, testing::Values("cpu-reference", "cpu", "vulkan", "auto"),
                         backend_case_name);

}  // namespace
}  // namespace ppj
