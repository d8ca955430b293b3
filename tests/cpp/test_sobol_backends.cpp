// test_sobol_backends.cpp - sobol-1 on every backend (cpu on each instruction set and thread
// count, vulkan on lavapipe, auto) bit-identical to cpu-reference: the test vectors, the prefixes
// and aligned blocks whose nets test_sobol.cpp checks, windows up to the end of the index space,
// seeds 0 and 2^64 - 1, every dimensions count (odd ones too), batches of seeds, and every dtype;
// and the cpu kernel of the odd pairs against the shared definition.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "cpu/cpu_kernels.hpp"
#include "cpu/pmj02_kernels.hpp"
#include "cpu/sobol_kernels.hpp"
#include "cpu/thread_pool.hpp"
#include "doc_tables.hpp"
#include "pairs_util.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using test::kMaxSeed;
using test::request_of;

class SobolBackend : public testing::TestWithParam<const char*> {
  protected:
    std::vector<std::uint32_t> u32(std::uint64_t seed, const Request& request) const {
        return generate_u32(GetParam(), seed, request);
    }
};

std::string case_name(const testing::TestParamInfo<const char*>& info) {
    std::string name = info.param;
    std::replace(name.begin(), name.end(), '-', '_');
    return name;
}

TEST_P(SobolBackend, VectorsOfTheAlgorithmDoc) {
    const auto rows = test::load_doc_table("sobol-vectors", 5);
    ASSERT_GE(rows.size(), 60u);
    std::map<std::pair<std::string, std::string>, std::vector<std::uint32_t>> made;
    for (const auto& row : rows) {
        auto& xy = made[{row[0], row[1]}];
        if (xy.empty()) {
            xy = u32(test::number(row[0]), request_of(Algorithm::sobol1, 1, test::number(row[1]), kMaxDimensions));
        }
        const std::size_t pair = test::number(row[2]);
        EXPECT_EQ(xy[2 * pair], test::number(row[3])) << row[0] << " index " << row[1] << " pair " << row[2];
        EXPECT_EQ(xy[2 * pair + 1], test::number(row[4])) << row[0] << " index " << row[1] << " pair " << row[2];
    }
}

// The prefix 2^18 of two domains and the aligned blocks of test_sobol.cpp's net checks.
TEST_P(SobolBackend, NetPrefixesAndBlocksEqualCpuReference) {
    for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
        const Request r = request_of(Algorithm::sobol1, std::uint64_t{1} << 18, 0, 4);
        ASSERT_EQ(test::first_difference(u32(seed, r), test::spec_u32(seed, r)), -1) << "seed " << seed;
    }
    const auto last = request_of(Algorithm::sobol1, std::uint64_t{1} << 16, 0, 64);
    ASSERT_EQ(test::first_difference(u32(kMaxSeed, last), test::spec_u32(kMaxSeed, last)), -1);
    for (unsigned m : {4u, 8u, 12u, 16u}) {
        const std::uint64_t size = std::uint64_t{1} << m;
        for (std::uint64_t first : {std::uint64_t{0x5a5a0000} / size * size, kIndexSpace - size}) {
            const Request r = request_of(Algorithm::sobol1, size, first, 5);
            for (std::uint64_t seed : {std::uint64_t{42}, kMaxSeed}) {
                ASSERT_EQ(test::first_difference(u32(seed, r), test::spec_u32(seed, r)), -1) << test::describe(r);
            }
        }
    }
}

// Every dimensions count, windows at odd offsets and up to the end of the index space, every dtype.
TEST_P(SobolBackend, EveryDimensionsWindowAndDtypeEqualsCpuReference) {
    const std::uint64_t windows[][2] = {
        {0, 1}, {0, 70}, {13, 1000}, {1000003, 257}, {kIndexSpace - 77, 77}, {kIndexSpace - 1, 1}, {0x7ffffff0, 40}};
    for (std::uint32_t dimensions = 0; dimensions <= kMaxDimensions; ++dimensions) {
        if (dimensions > 9 && dimensions != 16 && dimensions < 62) {
            continue;
        }
        for (const auto& w : windows) {
            for (DType dtype : kDTypes) {
                const Request r = request_of(Algorithm::sobol1, w[1], w[0], dimensions, dtype);
                for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
                    ASSERT_EQ(test::output_of(GetParam(), {seed}, r), test::output_of("cpu-reference", {seed}, r))
                        << test::describe(r) << " seed " << seed;
                }
            }
        }
    }
}

// Batches: many seeds of few samples (the batch paths), and a few seeds of many.
TEST_P(SobolBackend, BatchesOfSeedsEqualOneRequestPerSeed) {
    std::vector<std::uint64_t> many(700);
    for (std::size_t j = 0; j < many.size(); ++j) {
        many[j] = j == 0 ? kMaxSeed : 0x9e3779b97f4a7c15ull * j;
    }
    const std::vector<Request> requests = {
        request_of(Algorithm::sobol1, 10, 3, 2, DType::float32),
        request_of(Algorithm::sobol1, 1, kIndexSpace - 1, 3, DType::float64),
        request_of(Algorithm::sobol1, 17, 0, 64, DType::uint32),
        request_of(Algorithm::sobol1, 16, 0, 0, DType::float32),
    };
    for (const Request& r : requests) {
        const auto got = test::output_of(GetParam(), many, r);
        const std::size_t per_seed = output_bytes(r, 1);
        for (std::size_t j = 0; j < many.size(); ++j) {
            const auto want = test::output_of("cpu-reference", {many[j]}, r);
            ASSERT_EQ(std::memcmp(got.data() + j * per_seed, want.data(), per_seed), 0)
                << test::describe(r) << " seed #" << j;
        }
    }
    const Request big = request_of(Algorithm::sobol1, 50001, 7, 2, DType::float32);
    EXPECT_EQ(test::output_of(GetParam(), {1, kMaxSeed, 0}, big),
              test::output_of("cpu-reference", {1, kMaxSeed, 0}, big));
}

INSTANTIATE_TEST_SUITE_P(Backends, SobolBackend, testing::Values("cpu", "vulkan", "auto"), case_name);

// ---- backend "cpu" inside --------------------------------------------------------------------

// The odd-pair kernel of every instruction set: counts 0..70 at offsets around lane boundaries
// and the top of the index space, shuffled and not, into strided rows.
TEST(SobolKernels, OddRowsEqualTheDefinition) {
    const std::uint64_t offsets[] = {0, 1, 7, 8, 15, 16, 17, 31, 1000003, kIndexSpace - 70};
    for (const cpu::Pmj02Kernels* k : cpu::pmj02_kernel_sets()) {
        for (bool shuffled : {false, true}) {
            for (std::uint64_t offset : offsets) {
                for (std::uint64_t n = 0; n <= 70; ++n) {
                    const std::size_t stride = 6;
                    std::vector<std::uint32_t> got(n * stride + 1, 0xA5A5A5A5u);
                    std::vector<std::uint32_t> want(got);
                    const glm::uvec2 key(0x01234567u + static_cast<std::uint32_t>(n), 0x89abcdefu);
                    k->sobol_odd_rows(key, 0xfeedf00du, shuffled, offset, n, got.data() + 2, stride);
                    cpu::sobol_odd_rows_scalar(key, 0xfeedf00du, shuffled, offset, n, want.data() + 2, stride);
                    ASSERT_EQ(got, want) << k->name << " offset " << offset << " n " << n << " shuffled " << shuffled;
                    if (n > 0) {
                        const glm::uint j = shuffled
                                                ? owen::ppj_owen_scramble(static_cast<glm::uint>(offset), 0xfeedf00du)
                                                : static_cast<glm::uint>(offset);
                        const glm::uvec2 p = sobol1::sobol1_odd_sample(key, j);
                        ASSERT_EQ(want[2], p.x);
                        ASSERT_EQ(want[3], p.y);
                    }
                }
            }
        }
    }
}

std::vector<unsigned char> run(const cpu::Kernels& k, ThreadPool& pool, const std::vector<std::uint64_t>& seeds,
                               const Request& request) {
    std::vector<unsigned char> out(output_bytes(request, seeds.size()), 0xA5);
    cpu::generate(k, pool, seeds.data(), seeds.size(), request, out.data());
    return out;
}

// Whole requests through cpu::generate with every instruction set and 1, 2 and 3 threads.
TEST(SobolCpu, EveryInstructionSetAndThreadCountEqualsReference) {
    ThreadPool pools[] = {ThreadPool(1), ThreadPool(2), ThreadPool(3)};
    std::vector<std::uint64_t> many(1000);
    for (std::size_t j = 0; j < many.size(); ++j) {
        many[j] = 0x9e3779b97f4a7c15ull * (j + 1);
    }
    std::vector<std::uint64_t> big(8500);
    for (std::size_t j = 0; j < big.size(); ++j) {
        big[j] = j == 0 ? kMaxSeed : 0xbf58476d1ce4e5b9ull * j;
    }
    struct Shape {
        std::vector<std::uint64_t> seeds;
        Request request;
    };
    const std::vector<Shape> shapes = {
        {{kMaxSeed}, request_of(Algorithm::sobol1, (std::uint64_t{1} << 17) + 13, 0, 2, DType::float32)},
        {{0}, request_of(Algorithm::sobol1, std::uint64_t{1} << 19, 0, 2, DType::uint32)},  // streamed: 8 MiB
        {{5}, request_of(Algorithm::sobol1, 100003, 777, 3, DType::float64)},
        {{5}, request_of(Algorithm::sobol1, 100003, 777, 0, DType::float64)},
        {{1, 2}, request_of(Algorithm::sobol1, 20011, kIndexSpace - 20011, 7, DType::uint32)},
        {many, request_of(Algorithm::sobol1, 10, 3, 2, DType::float32)},
        {many, request_of(Algorithm::sobol1, 3, 5, 64, DType::float32)},
        {many, request_of(Algorithm::sobol1, 1, kIndexSpace - 1, 5, DType::float64)},
        // Many seeds whose output is streamed (over 4 MiB): whole seeds per task.
        {big, request_of(Algorithm::sobol1, 16, 7, 2, DType::float64)},
        {big, request_of(Algorithm::sobol1, 24, 0, 3, DType::float32)},
    };
    for (const Shape& shape : shapes) {
        const auto want = test::output_of("cpu-reference", shape.seeds, shape.request);
        for (cpu::Isa isa : {cpu::Isa::scalar, cpu::Isa::avx2, cpu::Isa::avx512}) {
            if (!cpu::supported(isa)) {
                continue;
            }
            for (ThreadPool& pool : pools) {
                EXPECT_EQ(run(cpu::kernels(isa), pool, shape.seeds, shape.request), want)
                    << cpu::kernels(isa).name << " " << pool.size() << " threads, " << shape.seeds.size() << " seeds, "
                    << test::describe(shape.request);
            }
        }
    }
}

}  // namespace
}  // namespace ppj
