// test_sequence.cpp - the definition itself: Philox known answers, the test vectors of
// docs/ALGORITHM.md, the index form against the published loop, and the output conversions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "output.hpp"
#include "sequence.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using pj1::uvec2;
using pj1::uvec4;

// Known-answer vectors published with the Philox generator (Random123's kat_vectors, the three
// "philox4x32 10" lines: counter, key -> output).
TEST(Philox, PublishedKnownAnswers) {
    struct Case {
        uvec4 counter;
        uvec2 key;
        uvec4 expected;
    };
    const Case cases[] = {
        {uvec4(0u, 0u, 0u, 0u), uvec2(0u, 0u), uvec4(0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u)},
        {uvec4(0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu), uvec2(0xffffffffu, 0xffffffffu),
         uvec4(0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu)},
        {uvec4(0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u), uvec2(0xa4093822u, 0x299f31d0u),
         uvec4(0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u)},
    };
    for (const Case& c : cases) {
        const uvec4 got = pj1::pj1_philox4x32_10(c.counter, c.key);
        EXPECT_EQ(got.x, c.expected.x);
        EXPECT_EQ(got.y, c.expected.y);
        EXPECT_EQ(got.z, c.expected.z);
        EXPECT_EQ(got.w, c.expected.w);
    }
}

TEST(Sequence, KeyIsTheSeedLowWordFirst) {
    const uvec2 key = pj1::key_of(0x0123456789abcdefull);
    EXPECT_EQ(key.x, 0x89abcdefu);
    EXPECT_EQ(key.y, 0x01234567u);
}

TEST(Sequence, TestVectorsOfAlgorithmDoc) {
    const auto vectors = test::load_vectors();
    ASSERT_GE(vectors.size(), 20u) << "docs/ALGORITHM.md should list at least 20 test vectors";
    for (const auto& v : vectors) {
        const uvec2 p = pj1::pj1_sample(pj1::key_of(v.seed), static_cast<pj1::uint>(v.index));
        EXPECT_EQ(p.x, v.x) << "seed " << v.seed << " index " << v.index;
        EXPECT_EQ(p.y, v.y) << "seed " << v.seed << " index " << v.index;
    }
}

TEST(Sequence, IndexFormEqualsPublishedLoop) {
    for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{42}, test::kMaxSeed}) {
        const auto loop = generate_u32("cpu-reference", seed, 4096 + 77);
        for (std::uint64_t i = 0; i < 4096 + 77; ++i) {
            const uvec2 p = pj1::pj1_sample(pj1::key_of(seed), static_cast<pj1::uint>(i));
            ASSERT_EQ(p.x, loop[2 * i]) << "seed " << seed << " index " << i;
            ASSERT_EQ(p.y, loop[2 * i + 1]) << "seed " << seed << " index " << i;
        }
    }
}

TEST(Sequence, ChildKeepsCellAndTakesItsSubQuadrant) {
    // A parent in the cell (1, 2) of the 4x4 grid (level 2), in its sub-quadrant (x 0, y 1).
    const uvec2 parent(0x40000000u | 0x0u, 0x80000000u | 0x20000000u | 0x1234u);
    for (pj1::uint coin = 0; coin < 2; ++coin) {
        unsigned seen = 1u << test::sub_quadrant(parent.x, parent.y, 2);
        for (pj1::uint which = 1; which <= 3; ++which) {
            const uvec2 child = pj1::pj1_child(parent, 2, which, coin, uvec2(0xffffffffu, 0u));
            EXPECT_EQ(child.x >> 30, parent.x >> 30);
            EXPECT_EQ(child.y >> 30, parent.y >> 30);
            seen |= 1u << test::sub_quadrant(child.x, child.y, 2);
            // Jitter: the top 29 bits of the random word fill the bits below the sub-quadrant bit.
            EXPECT_EQ(child.x & 0x1fffffffu, 0x1fffffffu);
            EXPECT_EQ(child.y & 0x1fffffffu, 0u);
        }
        EXPECT_EQ(seen, 0xfu) << "coin " << coin;
    }
    // which = 1 is the diagonal: both halves flip.
    const uvec2 diagonal = pj1::pj1_child(parent, 2, 1, 0, uvec2(0u, 0u));
    EXPECT_EQ(test::sub_quadrant(diagonal.x, diagonal.y, 2), 3u ^ test::sub_quadrant(parent.x, parent.y, 2));
    // coin = 1 keeps the parent's x half for 2N+s.
    const uvec2 first = pj1::pj1_child(parent, 2, 2, 1, uvec2(0u, 0u));
    EXPECT_EQ((first.x >> 29) & 1u, (parent.x >> 29) & 1u);
    EXPECT_NE((first.y >> 29) & 1u, (parent.y >> 29) & 1u);
}

TEST(Sequence, LevelOf) {
    EXPECT_EQ(pj1::level_of(1), 0u);
    EXPECT_EQ(pj1::level_of(3), 0u);
    EXPECT_EQ(pj1::level_of(4), 1u);
    EXPECT_EQ(pj1::level_of(15), 1u);
    EXPECT_EQ(pj1::level_of(16), 2u);
    EXPECT_EQ(pj1::level_of(0xffffffffull), 15u);
}

TEST(Output, Float32IsTruncationBelowOne) {
    for (std::uint32_t u : {0u, 1u, 255u, 256u, 0x80000000u, 0xfffffeffu, 0xffffff00u, 0xffffffffu}) {
        const float f = to_float32(u);
        EXPECT_LT(f, 1.0f) << u;
        EXPECT_EQ(static_cast<double>(f), std::ldexp(static_cast<double>(u >> 8), -24)) << u;
    }
    EXPECT_EQ(to_float32(0xffffffffu), 1.0f - 0x1p-24f);
}

TEST(Output, Float64IsExact) {
    for (std::uint32_t u : {0u, 1u, 0x80000000u, 0xffffffffu}) {
        EXPECT_EQ(to_float64(u), std::ldexp(static_cast<double>(u), -32));
        EXPECT_EQ(static_cast<std::uint32_t>(to_float64(u) * 0x1p32), u);
    }
}

TEST(Output, ConvertInPlaceGrowsFromTheBack) {
    std::vector<std::uint32_t> raw = {1u, 0x80000000u, 0xffffffffu, 7u};
    std::vector<double> buffer(raw.size());
    std::memcpy(buffer.data(), raw.data(), raw.size() * sizeof(std::uint32_t));
    convert_in_place(buffer.data(), raw.size(), DType::float64);
    for (std::size_t i = 0; i < raw.size(); ++i) {
        EXPECT_EQ(buffer[i], to_float64(raw[i]));
    }
}

}  // namespace
}  // namespace ppj
