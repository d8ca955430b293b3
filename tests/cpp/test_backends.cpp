// test_backends.cpp - every backend and kernel against the specification (cpu-reference's
// published loop): stratification at every power of 4, partial levels, bit identity, prefixes,
// windows, batches and output dtypes. The Vulkan cases run on the real driver (lavapipe here).
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "output.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using test::kMaxSeed;

struct Case {
    const char* backend;
    Kernel kernel;
};

std::string case_name(const testing::TestParamInfo<Case>& info) {
    std::string name = std::string(info.param.backend) + "_" + kernel_name(info.param.kernel);
    for (char& c : name) {
        if (c == '-') {
            c = '_';
        }
    }
    return name;
}

class EveryBackend : public testing::TestWithParam<Case> {
  protected:
    std::vector<std::uint32_t> u32(std::uint64_t seed, std::uint64_t count, std::uint64_t offset = 0) const {
        return generate_u32(GetParam().backend, seed, count, offset, GetParam().kernel);
    }

    // Raw bytes of a request in any dtype, for several seeds.
    std::vector<unsigned char> bytes(const std::vector<std::uint64_t>& seeds, std::uint64_t count, std::uint64_t offset,
                                     DType dtype) const {
        Request request;
        request.count = count;
        request.offset = offset;
        request.dtype = dtype;
        request.kernel = GetParam().kernel;
        std::vector<unsigned char> out(output_bytes(request, seeds.size()));
        generate_into(GetParam().backend, seeds.data(), seeds.size(), request, out.data(), out.size());
        return out;
    }
};

std::vector<std::uint32_t> reference(std::uint64_t seed, std::uint64_t count, std::uint64_t offset = 0) {
    return generate_u32("cpu-reference", seed, count, offset, Kernel::level);
}

TEST_P(EveryBackend, StratifiedAtEveryPowerOfFourUpTo4To12) {
    for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
        const auto xy = u32(seed, std::uint64_t{1} << 24);
        for (unsigned k = 0; k <= 12; ++k) {
            EXPECT_EQ(test::stratification_failures(xy.data(), std::uint64_t{1} << (2 * k), k), 0u)
                << "seed " << seed << " prefix 4^" << k;
        }
    }
}

TEST_P(EveryBackend, StratifiedForMoreSeeds) {
    for (std::uint64_t seed : {std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{0xdeadbeefcafef00d},
                               std::uint64_t{1} << 63, std::uint64_t{0xffffffff}}) {
        const auto xy = u32(seed, std::uint64_t{1} << 16);
        for (unsigned k = 0; k <= 8; ++k) {
            EXPECT_EQ(test::stratification_failures(xy.data(), std::uint64_t{1} << (2 * k), k), 0u)
                << "seed " << seed << " prefix 4^" << k;
        }
    }
}

TEST_P(EveryBackend, PartialLevelsFillOppositeAndDistinctSubQuadrants) {
    const auto xy = u32(7, 3u << 20);
    for (unsigned k = 0; k <= 10; ++k) {
        const std::uint64_t n = std::uint64_t{1} << (2 * k);
        const std::uint64_t cells = std::uint64_t{1} << k;
        // For each cell of the 2^k grid: the sub-quadrant mask of the samples it holds.
        for (std::uint64_t parts : {2u, 3u}) {
            std::vector<unsigned> masks(cells * cells, 0);
            std::vector<unsigned> counts(cells * cells, 0);
            for (std::uint64_t i = 0; i < parts * n; ++i) {
                const std::uint32_t x = xy[2 * i];
                const std::uint32_t y = xy[2 * i + 1];
                const std::uint64_t cell = k == 0 ? 0 : (std::uint64_t{y >> (32 - k)} * cells + (x >> (32 - k)));
                masks[cell] |= 1u << test::sub_quadrant(x, y, k);
                ++counts[cell];
            }
            std::uint64_t bad = 0;
            for (std::uint64_t c = 0; c < cells * cells; ++c) {
                const unsigned m = masks[c];
                const bool ok = parts == 2 ? (counts[c] == 2 && (m == 0x9u || m == 0x6u))
                                           : (counts[c] == 3 && __builtin_popcount(m) == 3);
                bad += !ok;
            }
            EXPECT_EQ(bad, 0u) << parts << " * 4^" << k;
        }
    }
}

TEST_P(EveryBackend, EqualsReferenceForAnyCount) {
    const std::uint64_t largest = (std::uint64_t{1} << 18) + 37;  // 4^9 + 37
    for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{12345}, kMaxSeed}) {
        const auto spec = reference(seed, largest);
        for (std::uint64_t count : {0ull,    1ull,    2ull,     3ull,     4ull,
                                    5ull,    15ull,   16ull,    17ull,    63ull,
                                    64ull,   65ull,   255ull,   256ull,   257ull,
                                    4095ull, 4097ull, 65535ull, 65537ull, static_cast<unsigned long long>(largest)}) {
            const auto got = u32(seed, count);
            ASSERT_EQ(got.size(), 2 * count);
            EXPECT_TRUE(std::equal(got.begin(), got.end(), spec.begin())) << "seed " << seed << " count " << count;
        }
    }
}

TEST_P(EveryBackend, WindowsEqualSlicesOfThePrefix) {
    const std::uint64_t total = (std::uint64_t{1} << 18) + 37;
    const auto spec = reference(99, total);
    const std::pair<std::uint64_t, std::uint64_t> windows[] = {
        {1, 1}, {1, 100}, {3, 1}, {4, 12}, {1000, 3000}, {(1u << 18) - 5, 42}, {(1u << 16) + 3, (1u << 17) + 11}};
    for (auto [offset, count] : windows) {
        const auto got = u32(99, count, offset);
        EXPECT_TRUE(std::equal(got.begin(), got.end(), spec.begin() + 2 * offset))
            << "offset " << offset << " count " << count;
    }
}

TEST_P(EveryBackend, WindowsAtTheEndOfTheIndexSpace) {
    const std::pair<std::uint64_t, std::uint64_t> windows[] = {{kIndexSpace - 1, 1},
                                                               {kIndexSpace - 1000, 1000},
                                                               {kIndexSpace - 4097, 4097},
                                                               {(std::uint64_t{3} << 30) + 12345, 777},
                                                               {std::uint64_t{1} << 30, 64}};
    for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
        for (auto [offset, count] : windows) {
            const auto spec = generate_u32("cpu-reference", seed, count, offset, Kernel::index);
            const auto got = u32(seed, count, offset);
            EXPECT_EQ(got, spec) << "seed " << seed << " offset " << offset << " count " << count;
        }
    }
}

TEST_P(EveryBackend, PrefixesAgree) {
    const auto longer = u32(5, 70000);
    for (std::uint64_t count : {1ull, 4ull, 5ull, 1000ull, 65536ull, 69999ull}) {
        const auto shorter = u32(5, count);
        EXPECT_TRUE(std::equal(shorter.begin(), shorter.end(), longer.begin())) << count;
    }
}

TEST_P(EveryBackend, BatchEqualsOneCallPerSeed) {
    const std::vector<std::uint64_t> seeds = {0, 1, 2, kMaxSeed, 0x8000000000000000ull, 77};
    for (auto [offset, count] : {std::pair<std::uint64_t, std::uint64_t>{0, 1000}, {0, 1}, {12, 300}}) {
        const auto batch = bytes(seeds, count, offset, DType::uint32);
        for (std::size_t j = 0; j < seeds.size(); ++j) {
            const auto one = u32(seeds[j], count, offset);
            EXPECT_EQ(std::memcmp(batch.data() + j * count * 8, one.data(), count * 8), 0)
                << "seed " << seeds[j] << " offset " << offset;
        }
    }
}

TEST_P(EveryBackend, DtypesAreTheConversionOfTheRawCoordinates) {
    for (std::uint64_t offset : {0ull, 1000ull}) {
        const std::uint64_t count = 20000;
        const auto raw = u32(3, count, offset);
        const auto f32 = bytes({3}, count, offset, DType::float32);
        const auto f64 = bytes({3}, count, offset, DType::float64);
        const auto* f = reinterpret_cast<const float*>(f32.data());
        const auto* d = reinterpret_cast<const double*>(f64.data());
        for (std::size_t i = 0; i < raw.size(); ++i) {
            ASSERT_EQ(f[i], to_float32(raw[i])) << i;
            ASSERT_LT(f[i], 1.0f);
            ASSERT_EQ(d[i], to_float64(raw[i])) << i;
        }
    }
}

TEST_P(EveryBackend, SeedsZeroAndMaxDiffer) {
    const auto a = u32(0, 4096);
    const auto b = u32(kMaxSeed, 4096);
    std::size_t same = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        same += a[i] == b[i];
    }
    EXPECT_LT(same, 8u);
}

TEST_P(EveryBackend, EmptyRequestsWriteNothing) {
    Request request;
    request.count = 0;
    request.offset = kIndexSpace;
    request.kernel = GetParam().kernel;
    const std::uint64_t seed = 1;
    EXPECT_NO_THROW(generate_into(GetParam().backend, &seed, 1, request, nullptr, 0));
}

INSTANTIATE_TEST_SUITE_P(Backends, EveryBackend,
                         testing::Values(Case{"cpu-reference", Kernel::level}, Case{"cpu-reference", Kernel::index},
                                         Case{"cpu", Kernel::level}, Case{"cpu", Kernel::index},
                                         Case{"vulkan", Kernel::level}, Case{"vulkan", Kernel::index},
                                         Case{"auto", Kernel::automatic}),
                         case_name);

// 4^13 = 67,108,864 samples (512 MiB) in one call: one cell of the 8192 x 8192 grid each.
TEST(Largest, StratifiedAt4To13OnCpu) {
    const auto xy = generate_u32("cpu", kMaxSeed, std::uint64_t{1} << 26);
    EXPECT_EQ(test::stratification_failures(xy.data(), std::uint64_t{1} << 26, 13), 0u);
}

}  // namespace
}  // namespace ppj
