// test_pairs_vulkan.cpp - the pmj02 and pairs kernels of the Vulkan backend past the device's
// limits (lavapipe here, with the validation layer): 4^13 samples of pmj02-1 in one call,
// padded rows across chunk boundaries, batches of more seeds than one grid row, writes into the
// caller's memory. Any validation message fails the test that ran the work.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "backends.hpp"
#include "pairs_util.hpp"
#include "test_util.hpp"
#include "validation.hpp"
#include "vulkan/plan.hpp"

namespace ppj {
namespace {

using test::kMaxSeed;
using test::request_of;

class VulkanPairs : public testing::Test {
  protected:
    void SetUp() override { (void)backend("vulkan"); }
    void TearDown() override {
        EXPECT_EQ(vulkan_validation_messages(), 0u) << "last validation message: " << vulkan_validation_last_message();
    }
};

TEST_F(VulkanPairs, RunsWithTheValidationLayer) {
    const char* flag = std::getenv("PPJ_VULKAN_VALIDATION");
    ASSERT_TRUE(flag != nullptr && std::strcmp(flag, "1") == 0) << "the tests must run with PPJ_VULKAN_VALIDATION=1";
    EXPECT_TRUE(vulkan_validation_enabled());
}

// 4^13 = 67,108,864 samples (512 MiB, four of lavapipe's chunks) of pmj02-1 in one call: one
// sample in every cell of the 8192 x 8192 grid, and the cpu backend's bits.
TEST_F(VulkanPairs, Pmj02Largest4To13IsStratifiedAndEqualsCpu) {
    const Request r = request_of(Algorithm::pmj02, std::uint64_t{1} << 26);
    const auto got = generate_u32("vulkan", kMaxSeed, r);
    ASSERT_EQ(got.size(), 2 * r.count);
    EXPECT_EQ(test::stratification_failures(got.data(), r.count, 13), 0u);
    EXPECT_EQ(test::first_difference(got, generate_u32("cpu", kMaxSeed, r)), -1);
}

// Rows of `pairs` pairs make smaller chunks (lavapipe: 2^24 / 64 = 2^18 rows of 64 pairs):
// requests whose rows cross one, prefixes and windows.
TEST_F(VulkanPairs, PaddedRowsAcrossTheChunkBoundaryEqualCpu) {
    const std::uint64_t chunk = std::uint64_t{1} << 24;
    struct Shape {
        Algorithm algorithm;
        std::uint32_t dimensions;
        std::uint64_t offset;
        std::uint64_t count;
    };
    for (const Shape s :
         {Shape{Algorithm::pmj02, 64, 0, chunk / 64 + 100}, Shape{Algorithm::pmj02, 3, 12345, chunk / 4 + 7},
          Shape{Algorithm::pj1, 64, kIndexSpace - chunk / 64 - 3, chunk / 64 + 3}}) {
        for (DType dtype : {DType::uint32, DType::float64}) {
            if (s.algorithm == Algorithm::pj1 && dtype == DType::float64) {
                continue;  // pj-1 pairs are slow on lavapipe; float64's host conversion is the same code
            }
            const Request r = request_of(s.algorithm, s.count, s.offset, s.dimensions, dtype);
            const std::vector<std::uint64_t> seed = {0x0123456789abcdefull};
            EXPECT_EQ(test::output_of("vulkan", seed, r), test::output_of("cpu", seed, r)) << test::describe(r);
        }
    }
}

// More seeds than maxComputeWorkGroupCount[1] (65535), and seeds sharing a chunk.
TEST_F(VulkanPairs, LargeBatchesEqualCpu) {
    std::vector<std::uint64_t> seeds(70000);
    for (std::size_t j = 0; j < seeds.size(); ++j) {
        seeds[j] = 0x9e3779b97f4a7c15ull * (j + 1);
    }
    for (Algorithm algorithm : kAlgorithms) {
        for (std::uint32_t dimensions : {0u, 2u}) {
            if (algorithm == Algorithm::pj1 && dimensions == 0) {
                continue;  // test_vulkan.cpp
            }
            const Request r = request_of(algorithm, 16, 1000, dimensions, DType::float32);
            EXPECT_EQ(test::output_of("vulkan", seeds, r), test::output_of("cpu", seeds, r)) << test::describe(r);
        }
    }
    const std::vector<std::uint64_t> five(seeds.begin(), seeds.begin() + 5);
    const Request shared = request_of(Algorithm::pmj02, (std::uint64_t{1} << 22) + 3);  // three seeds per chunk
    EXPECT_EQ(test::output_of("vulkan", five, shared), test::output_of("cpu", five, shared));
}

// lavapipe imports the caller's page-aligned memory: the pmj02 and pairs kernels then write the
// rows in place (uint32 and float32), and only the rows.
TEST_F(VulkanPairs, DirectWritesIntoCallerMemoryEqualCpu) {
    struct Freer {
        void operator()(void* p) const { std::free(p); }
    };
    for (Algorithm algorithm : kAlgorithms) {
        for (std::uint32_t dimensions : {0u, 3u}) {
            if (algorithm == Algorithm::pj1 && dimensions == 0) {
                continue;  // test_vulkan.cpp
            }
            for (DType dtype : {DType::uint32, DType::float32}) {
                const Request r = request_of(algorithm, 50001, 7, dimensions, dtype);
                const std::vector<std::uint64_t> seeds = {3, 4};
                const std::size_t bytes = output_bytes(r, seeds.size());
                const auto want = test::output_of("cpu", seeds, r);
                std::unique_ptr<unsigned char, Freer> page(
                    static_cast<unsigned char*>(std::aligned_alloc(4096, bytes + 8192)));
                ASSERT_NE(page.get(), nullptr);
                std::memset(page.get(), 0xAB, bytes + 8192);
                const std::size_t before = vulkan_direct_writes();
                generate_into("vulkan", seeds.data(), seeds.size(), r, page.get(), bytes);
                EXPECT_EQ(vulkan_direct_writes(), before + 1) << test::describe(r);
                EXPECT_EQ(std::memcmp(page.get(), want.data(), bytes), 0) << test::describe(r);
                std::size_t touched = 0;
                for (std::size_t i = bytes; i < bytes + 8192; ++i) {
                    touched += page.get()[i] != 0xAB;
                }
                EXPECT_EQ(touched, 0u) << test::describe(r);
            }
        }
    }
}

// The pmj02 and pairs kernels are made at their first use: a new backend whose first requests
// of them come from several threads at once builds each once, and every thread gets the bits.
TEST_F(VulkanPairs, KernelsMadeOnFirstUseFromManyThreadsEqualCpu) {
    std::unique_ptr<VulkanBackend> fresh = make_vulkan_backend();
    const Request requests[] = {request_of(Algorithm::pmj02, 5000, 3), request_of(Algorithm::pmj02, 700, 9, 3),
                                request_of(Algorithm::pj1, 300, 1, 2)};
    std::vector<std::vector<std::uint32_t>> got(9);
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < got.size(); ++t) {
        threads.emplace_back([&, t] {
            const Request& r = requests[t % 3];
            got[t].resize(output_bytes(r, 1) / 4);
            const std::uint64_t seed = t;
            fresh->generate(&seed, 1, r, got[t].data());
        });
    }
    for (std::thread& th : threads) {
        th.join();
    }
    for (std::size_t t = 0; t < got.size(); ++t) {
        EXPECT_EQ(got[t], generate_u32("cpu", t, requests[t % 3])) << t << " " << test::describe(requests[t % 3]);
    }
}

// The plan of padded rows: the same chunk bytes, fewer rows, never below one workgroup.
TEST(VulkanPairsPlan, PairsShapeKeepsTheChunkBytes) {
    vk::Shape shape;
    shape.log2_chunk = 24;
    EXPECT_EQ(vk::pairs_shape(shape, 1).log2_chunk, 24u);
    EXPECT_EQ(vk::pairs_shape(shape, 2).log2_chunk, 23u);
    EXPECT_EQ(vk::pairs_shape(shape, 3).log2_chunk, 22u);
    EXPECT_EQ(vk::pairs_shape(shape, 64).log2_chunk, 18u);
    EXPECT_EQ(vk::samples_per_invocation(shape), 8u);
    EXPECT_EQ(vk::samples_per_invocation(vk::pairs_shape(shape, 64)), 8u);
    shape.log2_chunk = 7;
    EXPECT_EQ(vk::pairs_shape(shape, 64).log2_chunk, 6u);
    EXPECT_EQ(vk::samples_per_invocation(shape), 2u);
    EXPECT_EQ(vk::samples_per_invocation(vk::pairs_shape(shape, 64)), 1u);
    shape.log2_chunk = 8;
    EXPECT_EQ(vk::samples_per_invocation(shape), 4u);
    EXPECT_EQ(vk::key_bytes_per_seed(request_of(Algorithm::pmj02, 1)), 8u);
    EXPECT_EQ(vk::key_bytes_per_seed(request_of(Algorithm::pj1, 1, 0, 1)), 8u);
    EXPECT_EQ(vk::key_bytes_per_seed(request_of(Algorithm::pj1, 1, 0, 5)), 80u);
    EXPECT_FALSE(vk::uses_level_kernel(request_of(Algorithm::pmj02, 100), shape));
    EXPECT_FALSE(vk::uses_level_kernel(request_of(Algorithm::pj1, 100, 0, 2), shape));
    EXPECT_TRUE(vk::uses_level_kernel(request_of(Algorithm::pj1, 100, 0, 1), shape));
}

}  // namespace
}  // namespace ppj
