// test_sample.cpp - the header-only per-sample API (ppj/sample.hpp), used as a program outside
// the core would use it: only the public headers (plus the test tables), the library only to
// compare with its backends. Expected values: the test vectors of docs/ALGORITHM.md (computed by
// the prose reimplementation in tests/python) and the backends' generate (ppj.generate's calls)
// for both algorithms and padded pairs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "doc_tables.hpp"
#include "ppj/ppj.hpp"
#include "ppj/sample.hpp"
#include "test_util.hpp"

namespace {

constexpr std::uint64_t kSeeds[] = {0, 1, 7, 0x0123456789abcdefULL, ~std::uint64_t{0}};

std::vector<std::string> available_backends() {
    std::vector<std::string> names;
    for (const auto& info : ppj::backends()) {
        if (info.available && info.name != "auto") {
            names.push_back(info.name);
        }
    }
    return names;
}

TEST(Sample, Pj1TestVectorsOfAlgorithmDoc) {
    const auto vectors = ppj::test::load_vectors();
    ASSERT_GE(vectors.size(), 20u);
    for (const auto& v : vectors) {
        ASSERT_LT(v.index, std::uint64_t{1} << 32);
        const auto index = static_cast<std::uint32_t>(v.index);
        const ppj::Sample expected{v.x, v.y};
        EXPECT_EQ(ppj::sample(v.seed, index), expected) << "seed " << v.seed << " index " << v.index;
        EXPECT_EQ(ppj::pj1::sample(v.seed, index), expected) << "seed " << v.seed << " index " << v.index;
        EXPECT_EQ(ppj::pj1::Sequence(v.seed)(index), expected) << "seed " << v.seed << " index " << v.index;
    }
}

TEST(Sample, Pmj02TestVectorsOfAlgorithmDoc) {
    const auto rows = ppj::test::load_doc_table("pmj02-vectors", 4);
    ASSERT_GE(rows.size(), 40u);
    for (const auto& row : rows) {
        const std::uint64_t seed = ppj::test::number(row[0]);
        const auto index = static_cast<std::uint32_t>(ppj::test::number(row[1]));
        const ppj::Sample expected{static_cast<std::uint32_t>(ppj::test::number(row[2])),
                                   static_cast<std::uint32_t>(ppj::test::number(row[3]))};
        EXPECT_EQ(ppj::pmj02::sample(seed, index), expected) << "seed " << row[0] << " index " << row[1];
        EXPECT_EQ(ppj::pmj02::Sequence(seed)(index), expected) << "seed " << row[0] << " index " << row[1];
    }
}

TEST(Sample, Sobol1TestVectorsOfAlgorithmDoc) {
    const auto rows = ppj::test::load_doc_table("sobol-vectors", 5);
    ASSERT_GE(rows.size(), 60u);
    for (const auto& row : rows) {
        const std::uint64_t seed = ppj::test::number(row[0]);
        const auto index = static_cast<std::uint32_t>(ppj::test::number(row[1]));
        const auto pair = static_cast<std::uint32_t>(ppj::test::number(row[2]));
        const ppj::Sample expected{static_cast<std::uint32_t>(ppj::test::number(row[3])),
                                   static_cast<std::uint32_t>(ppj::test::number(row[4]))};
        EXPECT_EQ(ppj::sobol1::sample(seed, index, pair), expected)
            << row[0] << " index " << row[1] << " pair " << pair;
        EXPECT_EQ(ppj::sobol1::Sequence(seed, pair)(index), expected) << row[0] << " index " << row[1];
        EXPECT_EQ(ppj::sample(ppj::Algorithm::sobol1, seed, index, pair), expected) << row[0] << " index " << row[1];
    }
    // Pair 0 and the even pairs are pmj02-1's; both pairs of a domain read one index.
    for (const std::uint64_t seed : kSeeds) {
        for (const std::uint32_t pair : {0u, 2u, 62u}) {
            EXPECT_EQ(ppj::sobol1::Sequence(seed, pair)(77), ppj::pmj02::Sequence(seed, pair)(77));
        }
        EXPECT_NE(ppj::sobol1::Sequence(seed, 1)(77), ppj::pmj02::Sequence(seed, 1)(77));
    }
}

TEST(Sample, PaddedTestVectorsOfAlgorithmDoc) {
    const auto rows = ppj::test::load_doc_table("padded-vectors", 6);
    ASSERT_GE(rows.size(), 40u);
    std::set<std::string> algorithms;
    std::set<std::uint64_t> pairs;
    for (const auto& row : rows) {
        const std::uint64_t seed = ppj::test::number(row[1]);
        const auto pair = static_cast<std::uint32_t>(ppj::test::number(row[2]));
        const auto index = static_cast<std::uint32_t>(ppj::test::number(row[3]));
        const ppj::Sample expected{static_cast<std::uint32_t>(ppj::test::number(row[4])),
                                   static_cast<std::uint32_t>(ppj::test::number(row[5]))};
        const std::string where = row[0] + " seed " + row[1] + " pair " + row[2] + " index " + row[3];
        if (row[0] == "pj-1") {
            EXPECT_EQ(ppj::pj1::sample(seed, index, pair), expected) << where;
            EXPECT_EQ(ppj::pj1::Sequence(seed, pair)(index), expected) << where;
            EXPECT_EQ(ppj::sample(seed, index, pair), expected) << where;
        } else {
            ASSERT_EQ(row[0], "pmj02-1");
            EXPECT_EQ(ppj::pmj02::sample(seed, index, pair), expected) << where;
            EXPECT_EQ(ppj::pmj02::Sequence(seed, pair)(index), expected) << where;
        }
        algorithms.insert(row[0]);
        pairs.insert(pair);
    }
    EXPECT_EQ(algorithms.size(), 2u);
    EXPECT_TRUE(pairs.count(0) && pairs.count(1) && pairs.count(ppj::padding::kMaxPairs - 1));
}

// Every backend here (cpu-reference, cpu, vulkan when a driver is present), both algorithms,
// plain and padded (pairs 0..D-1 of a request with dimensions D), at the start of the sequence
// and at the end of the index space: the windows ppj.generate(..., dtype="uint32") returns.
TEST(Sample, EveryAlgorithmAndPairEqualsEveryBackend) {
    const auto backends = available_backends();
    ASSERT_GE(backends.size(), 2u) << "cpu-reference and cpu are always available";
    struct Window {
        std::uint64_t offset;
        std::uint64_t count;
    };
    const Window windows[] = {{0, 4096}, {12345, 1000}, {(std::uint64_t{1} << 32) - 777, 777}};
    for (const ppj::Algorithm algorithm : ppj::kAlgorithms) {
        for (const std::uint32_t dimensions : {0u, 3u}) {
            for (const std::uint64_t seed : kSeeds) {
                for (const Window w : windows) {
                    ppj::Request request;
                    request.count = w.count;
                    request.offset = w.offset;
                    request.algorithm = algorithm;
                    request.dimensions = dimensions;
                    const std::uint32_t pairs = ppj::pairs_of(request);
                    std::vector<std::uint32_t> inline_xy(2 * w.count * pairs);
                    for (std::uint32_t d = 0; d < pairs; ++d) {
                        for (std::uint64_t i = 0; i < w.count; ++i) {
                            const ppj::Sample s =
                                ppj::sample(algorithm, seed, static_cast<std::uint32_t>(w.offset + i), d);
                            inline_xy[2 * (i * pairs + d)] = s[0];
                            inline_xy[2 * (i * pairs + d) + 1] = s[1];
                        }
                    }
                    for (const auto& name : backends) {
                        EXPECT_EQ(ppj::generate_u32(name, seed, request), inline_xy)
                            << name << " " << ppj::algorithm_name(algorithm) << " dimensions " << dimensions << " seed "
                            << seed << " offset " << w.offset;
                    }
                }
            }
        }
    }
}

// Pair 63, the last one, through Sequence objects, against a request with every pair.
TEST(Sample, LastPairEqualsTheBackends) {
    for (const ppj::Algorithm algorithm : ppj::kAlgorithms) {
        ppj::Request request;
        request.count = 512;
        request.offset = 1000000;
        request.algorithm = algorithm;
        request.dimensions = ppj::kMaxDimensions;
        const std::uint32_t last = ppj::padding::kMaxPairs - 1;
        const std::vector<std::uint32_t> all = ppj::generate_u32("cpu", 42, request);
        const ppj::pj1::Sequence pj1(42, last);
        const ppj::pmj02::Sequence pmj02(42, last);
        const ppj::sobol1::Sequence sobol1(42, last);
        for (std::uint64_t i = 0; i < request.count; ++i) {
            const auto index = static_cast<std::uint32_t>(request.offset + i);
            const ppj::Sample s = algorithm == ppj::Algorithm::pmj02    ? pmj02(index)
                                  : algorithm == ppj::Algorithm::sobol1 ? sobol1(index)
                                                                        : pj1(index);
            const std::uint64_t at = 2 * (i * ppj::kMaxDimensions + last);
            ASSERT_EQ(s, (ppj::Sample{all[at], all[at + 1]})) << ppj::algorithm_name(algorithm) << " index " << index;
        }
    }
}

// The float helpers give the bits of the backends' float32 and float64 output.
TEST(Sample, FloatHelpersEqualTheFloatOutputs) {
    const std::uint64_t count = 4096;
    const std::uint64_t offset = 1000;
    const std::uint64_t seed = 99;
    for (const ppj::Algorithm algorithm : ppj::kAlgorithms) {
        ppj::Request request;
        request.count = count;
        request.offset = offset;
        request.algorithm = algorithm;
        request.dtype = ppj::DType::float32;
        std::vector<float> f32(2 * count);
        ppj::generate_into("cpu-reference", &seed, 1, request, f32.data(), f32.size() * sizeof(float));
        request.dtype = ppj::DType::float64;
        std::vector<double> f64(2 * count);
        ppj::generate_into("cpu-reference", &seed, 1, request, f64.data(), f64.size() * sizeof(double));
        for (std::uint64_t i = 0; i < count; ++i) {
            const ppj::Sample s = ppj::sample(algorithm, seed, static_cast<std::uint32_t>(offset + i));
            const std::array<float, 2> a = ppj::to_float32(s);
            const std::array<double, 2> b = ppj::to_float64(s);
            const std::string where =
                std::string(ppj::algorithm_name(algorithm)) + " index " + std::to_string(offset + i);
            ASSERT_EQ(std::memcmp(a.data(), &f32[2 * i], sizeof a), 0) << "float32, " << where;
            ASSERT_EQ(std::memcmp(b.data(), &f64[2 * i], sizeof b), 0) << "float64, " << where;
            ASSERT_EQ(ppj::to_float32(s[0]), a[0]);
            ASSERT_EQ(ppj::to_float64(s[1]), b[1]);
        }
    }
}

TEST(Sample, FloatHelpersAtTheEdges) {
    EXPECT_EQ(ppj::to_float32(0u), 0.0f);
    EXPECT_EQ(ppj::to_float64(0u), 0.0);
    // The largest coordinate stays below 1 in float32 (truncation, not rounding to nearest).
    EXPECT_EQ(ppj::to_float32(0xFFFFFFFFu), 1.0f - std::ldexp(1.0f, -24));
    EXPECT_LT(ppj::to_float32(0xFFFFFFFFu), 1.0f);
    EXPECT_EQ(ppj::to_float32(0x000000FFu), 0.0f);
    EXPECT_EQ(ppj::to_float32(0x00000100u), std::ldexp(1.0f, -24));
    EXPECT_EQ(ppj::to_float64(0xFFFFFFFFu), 1.0 - std::ldexp(1.0, -32));
    EXPECT_EQ(ppj::to_float64(1u), std::ldexp(1.0, -32));
    EXPECT_EQ(ppj::to_float64(0x80000000u), 0.5);
}

// A Sequence holds no state between calls: any order of indices gives the same samples.
TEST(Sample, SequenceIsAPureFunctionOfTheIndex) {
    std::mt19937 rng(5);
    std::vector<std::uint32_t> indices(2000);
    for (auto& i : indices) {
        i = static_cast<std::uint32_t>(rng());
    }
    for (const std::uint32_t pair : {0u, 1u, 63u}) {
        const ppj::pj1::Sequence pj1(3, pair);
        const ppj::pmj02::Sequence pmj02(3, pair);
        std::vector<ppj::Sample> first;
        for (const std::uint32_t i : indices) {
            first.push_back(pj1(i));
            first.push_back(pmj02(i));
        }
        for (std::size_t k = indices.size(); k-- > 0;) {
            EXPECT_EQ(pmj02(indices[k]), first[2 * k + 1]);
            EXPECT_EQ(pj1(indices[k]), first[2 * k]);
            EXPECT_EQ(ppj::pj1::sample(3, indices[k], pair), first[2 * k]);
            EXPECT_EQ(ppj::pmj02::sample(3, indices[k], pair), first[2 * k + 1]);
        }
    }
}

// The Sequence is written once over the algorithm: each algorithm's Sequence is
// BasicSequence over its traits and names its Algorithm, ppj::sample(Algorithm, ...) reaches
// the same samples, and a further algorithm is one traits struct (here one whose key is not a
// uvec2, as a new algorithm's may not be) with the padding applied by the template.
template <class Sequence>
void expect_same_as_sample_of_its_algorithm(std::uint64_t seed, std::uint32_t pair) {
    const Sequence sequence(seed, pair);
    for (const std::uint32_t i : {0u, 1u, 3u, 4u, 15u, 16u, 1000u, 0xFFFFFFFEu, 0xFFFFFFFFu}) {
        ASSERT_EQ(sequence(i), ppj::sample(Sequence::algorithm, seed, i, pair))
            << ppj::algorithm_name(Sequence::algorithm) << " seed " << seed << " pair " << pair << " index " << i;
    }
}

struct ScalarKeyTraits {
    static constexpr ppj::Algorithm algorithm = ppj::Algorithm::pj1;
    static std::uint32_t key(std::uint32_t lo, std::uint32_t hi) noexcept { return lo ^ hi; }
    static glm::uvec2 sample(std::uint32_t key, std::uint32_t index) noexcept {
        return glm::uvec2(index ^ key, ~index);
    }
};

TEST(Sample, SequenceIsOneTemplateOverTheAlgorithm) {
    static_assert(std::is_same_v<ppj::pj1::Sequence, ppj::BasicSequence<ppj::pj1::Traits>>);
    static_assert(std::is_same_v<ppj::pmj02::Sequence, ppj::BasicSequence<ppj::pmj02::Traits>>);
    static_assert(ppj::pj1::Sequence::algorithm == ppj::Algorithm::pj1);
    static_assert(ppj::pmj02::Sequence::algorithm == ppj::Algorithm::pmj02);
    static_assert(std::is_same_v<ppj::sobol1::Sequence, ppj::BasicSequence<ppj::sobol1::Traits>>);
    static_assert(ppj::sobol1::Sequence::algorithm == ppj::Algorithm::sobol1);
    for (const std::uint64_t seed : kSeeds) {
        for (const std::uint32_t pair : {0u, 1u, ppj::padding::kMaxPairs - 1}) {
            expect_same_as_sample_of_its_algorithm<ppj::pj1::Sequence>(seed, pair);
            expect_same_as_sample_of_its_algorithm<ppj::pmj02::Sequence>(seed, pair);
            expect_same_as_sample_of_its_algorithm<ppj::sobol1::Sequence>(seed, pair);
        }
    }
    // A third traits struct: pair 0 is its plain sample, a padded pair scrambles the index first
    // (the same padded index the library's pairs use), and the pair check comes from the template.
    const ppj::BasicSequence<ScalarKeyTraits> plain(0x0000000500000003ULL);  // seed words 3, 5
    EXPECT_EQ(plain(9), (ppj::Sample{9u ^ 6u, ~9u}));
    const std::uint64_t seed = 0x0000000500000003ULL;
    const ppj::BasicSequence<ScalarKeyTraits> padded(seed, 2);
    const glm::uvec4 words = ppj::padding::ppj_padding_pair(3u, 5u, 2u);
    ASSERT_NE(words.w, 0u) << "pair 2 is a padded pair";
    for (const std::uint32_t i : {0u, 9u, 1u << 20, 0xFFFFFFFFu}) {
        const std::uint32_t scrambled = ppj::padding::ppj_padding_index(words, i);
        EXPECT_EQ(padded(i), (ppj::Sample{scrambled ^ (words.x ^ words.y), ~scrambled})) << "index " << i;
    }
    EXPECT_NE(padded(9), plain(9));
    EXPECT_THROW(ppj::BasicSequence<ScalarKeyTraits>(1, ppj::padding::kMaxPairs), ppj::InvalidArgument);
}

TEST(Sample, PairOutOfRangeIsRejected) {
    for (const std::uint32_t pair : {64u, 1000u, 0xFFFFFFFFu}) {
        try {
            ppj::pj1::Sequence sequence(1, pair);
            ADD_FAILURE() << "pair " << pair << " was accepted";
        } catch (const ppj::InvalidArgument& e) {
            const std::string message = e.what();
            EXPECT_NE(message.find("pair must be in 0..63"), std::string::npos) << message;
            EXPECT_NE(message.find("got " + std::to_string(pair)), std::string::npos) << message;
        }
        EXPECT_THROW(ppj::pmj02::sample(1, 0, pair), ppj::InvalidArgument);
        try {
            ppj::sobol1::Sequence sequence(1, pair);  // its words are those of pair - pair % 2
            ADD_FAILURE() << "sobol-1 pair " << pair << " was accepted";
        } catch (const ppj::InvalidArgument& e) {
            EXPECT_NE(std::string(e.what()).find("got " + std::to_string(pair)), std::string::npos) << e.what();
        }
        EXPECT_THROW(ppj::sample(1, 0, pair), ppj::InvalidArgument);
    }
    EXPECT_NO_THROW(ppj::pmj02::Sequence(1, ppj::padding::kMaxPairs - 1));
}

}  // namespace
