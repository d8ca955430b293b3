// test_cpu.cpp - backend "cpu" inside: every instruction set this machine has (scalar, AVX2,
// AVX-512), every dtype and thread count, against cpu-reference bit for bit. Aimed at the edges
// of the vector code: lane tails (counts 1..70), windows at every alignment, level limits that
// cut a vector group, thread chunk boundaries, and batches of many tiny requests.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cpu/cpu_kernels.hpp"
#include "cpu/thread_pool.hpp"
#include "output.hpp"
#include "request.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using test::kMaxSeed;

std::vector<cpu::Isa> isas() {
    std::vector<cpu::Isa> out;
    for (cpu::Isa isa : {cpu::Isa::scalar, cpu::Isa::avx2, cpu::Isa::avx512}) {
        if (cpu::supported(isa)) {
            out.push_back(isa);
        }
    }
    return out;
}

// The reference rows (uint32) of [offset, offset + count), one seed.
std::vector<std::uint32_t> reference(std::uint64_t seed, std::uint64_t count, std::uint64_t offset = 0) {
    return generate_u32("cpu-reference", seed, count, offset, offset == 0 ? Kernel::level : Kernel::index);
}

// The bytes the reference rows give in `dtype`.
std::vector<unsigned char> as_dtype(const std::vector<std::uint32_t>& raw, DType dtype) {
    std::vector<unsigned char> out(raw.size() * dtype_size(dtype));
    convert(raw.data(), raw.size(), dtype, out.data());
    return out;
}

std::vector<unsigned char> run(const cpu::Kernels& k, ThreadPool& pool, const std::vector<std::uint64_t>& seeds,
                               std::uint64_t count, std::uint64_t offset, DType dtype,
                               Kernel kernel = Kernel::automatic) {
    const Request request = request_of(Algorithm::pj1, count, offset, 0, dtype, kernel);
    // Filled with a pattern, so rows that are not written show up.
    std::vector<unsigned char> out(output_bytes(request, seeds.size()), 0xA5);
    cpu::generate(k, pool, seeds.data(), seeds.size(), request, out.data());
    return out;
}

constexpr DType kDtypes[] = {DType::uint32, DType::float32, DType::float64};

TEST(CpuKernels, TheWidestInstructionSetIsChosenAndNamed) {
    const cpu::Kernels& best = cpu::best_kernels();
    EXPECT_TRUE(cpu::supported(best.isa));
    EXPECT_TRUE(cpu::supported(cpu::Isa::scalar));
    EXPECT_EQ(std::string(backend("cpu").device()).find(best.name) != std::string::npos, true)
        << backend("cpu").device();
}

TEST(CpuKernels, EveryCountFrom0To70AndEveryDtype) {
    ThreadPool pool(1);
    for (cpu::Isa isa : isas()) {
        const cpu::Kernels& k = cpu::kernels(isa);
        for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
            const auto spec = reference(seed, 70);
            for (std::uint64_t count = 0; count <= 70; ++count) {
                const std::vector<std::uint32_t> prefix(spec.begin(), spec.begin() + 2 * count);
                for (DType dtype : kDtypes) {
                    EXPECT_EQ(run(k, pool, {seed}, count, 0, dtype), as_dtype(prefix, dtype))
                        << k.name << " seed " << seed << " count " << count << " " << dtype_name(dtype);
                }
            }
        }
    }
}

TEST(CpuKernels, CountsThatCutAVectorGroupInEveryKind) {
    // Counts around 4^k, 2 * 4^k, 3 * 4^k and 4^(k+1) for the levels with vector groups: the
    // last group of a level is cut in kind 1, 2 or 3, or not at all.
    ThreadPool pool(1);
    std::vector<std::uint64_t> counts;
    for (std::uint64_t n : {64ull, 256ull, 1024ull, 4096ull}) {
        for (std::uint64_t t : {1ull, 2ull, 3ull, 4ull}) {
            for (std::int64_t d : {-33, -32, -31, -17, -16, -1, 0, 1, 2, 15, 16, 17, 31, 32, 33}) {
                counts.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(t * n) + d));
            }
        }
    }
    const auto spec = reference(12345, 4 * 4096 + 33);
    for (cpu::Isa isa : isas()) {
        const cpu::Kernels& k = cpu::kernels(isa);
        for (std::uint64_t count : counts) {
            const std::vector<std::uint32_t> prefix(spec.begin(), spec.begin() + 2 * count);
            for (DType dtype : kDtypes) {
                EXPECT_EQ(run(k, pool, {12345}, count, 0, dtype), as_dtype(prefix, dtype))
                    << k.name << " count " << count << " " << dtype_name(dtype);
            }
        }
    }
}

TEST(CpuKernels, WindowsAtEveryAlignment) {
    ThreadPool pool(1);
    const auto spec = reference(99, 200);
    for (cpu::Isa isa : isas()) {
        const cpu::Kernels& k = cpu::kernels(isa);
        for (Kernel kernel : {Kernel::index, Kernel::automatic}) {
            for (std::uint64_t offset = 0; offset < 40; ++offset) {
                for (std::uint64_t count = 1; count <= 70; ++count) {
                    const std::vector<std::uint32_t> want(spec.begin() + 2 * offset,
                                                          spec.begin() + 2 * (offset + count));
                    const DType dtype = kDtypes[(offset + count) % 3];
                    ASSERT_EQ(run(k, pool, {99}, count, offset, dtype, kernel), as_dtype(want, dtype))
                        << k.name << " " << kernel_name(kernel) << " offset " << offset << " count " << count << " "
                        << dtype_name(dtype);
                }
            }
        }
    }
}

TEST(CpuKernels, LargeWindowsWithParentsInsideAndBeforeThem) {
    // A window made level by level: children of parents inside it by the level kernel, of
    // parents before it by the index kernel. Offsets inside and across level boundaries.
    ThreadPool one(1);
    ThreadPool three(3);
    const std::uint64_t total = (std::uint64_t{1} << 20) + 5000;
    const auto spec = reference(kMaxSeed, total);
    const std::pair<std::uint64_t, std::uint64_t> windows[] = {{1, total - 1},
                                                               {3, 70000},
                                                               {1000, 300000},
                                                               {4095, 5000},
                                                               {(1u << 16) - 1, 2},
                                                               {(1u << 16) + 1, 400000},
                                                               {(1u << 18) - 33, (1u << 19) + 77},
                                                               {777777, total - 777777}};
    for (cpu::Isa isa : isas()) {
        const cpu::Kernels& k = cpu::kernels(isa);
        for (auto [offset, count] : windows) {
            const std::vector<std::uint32_t> want(spec.begin() + 2 * offset, spec.begin() + 2 * (offset + count));
            for (ThreadPool* pool : {&one, &three}) {
                const DType dtype = pool == &one ? DType::float32 : DType::uint32;
                EXPECT_EQ(run(k, *pool, {kMaxSeed}, count, offset, dtype, Kernel::level), as_dtype(want, dtype))
                    << k.name << " offset " << offset << " count " << count << " threads " << pool->size();
            }
            const DType dtype = DType::float64;
            EXPECT_EQ(run(k, three, {kMaxSeed}, count, offset, dtype, Kernel::level), as_dtype(want, dtype))
                << k.name << " offset " << offset << " count " << count << " float64";
        }
    }
}

TEST(CpuKernels, WindowsDeepInTheIndexSpace) {
    // Indices with all 16 base-4 digits set, digit 3 at the top, and the last index.
    ThreadPool pool(1);
    const std::uint64_t offsets[] = {(std::uint64_t{3} << 30) + 12345, 0xAAAAAAAAull - 17, kIndexSpace - 70,
                                     (std::uint64_t{1} << 30) - 3};
    for (cpu::Isa isa : isas()) {
        const cpu::Kernels& k = cpu::kernels(isa);
        for (std::uint64_t offset : offsets) {
            for (std::uint64_t count : {1ull, 7ull, 16ull, 33ull, 70ull}) {
                const auto want = reference(kMaxSeed, count, offset);
                for (DType dtype : kDtypes) {
                    for (Kernel kernel : {Kernel::index, Kernel::level}) {
                        EXPECT_EQ(run(k, pool, {kMaxSeed}, count, offset, dtype, kernel), as_dtype(want, dtype))
                            << k.name << " " << kernel_name(kernel) << " offset " << offset << " count " << count << " "
                            << dtype_name(dtype);
                    }
                }
            }
        }
    }
}

TEST(CpuKernels, ThreadCountDoesNotChangeTheResult) {
    // Large enough that every path splits over the pool: levels, windows and batches.
    ThreadPool one(1);
    ThreadPool two(2);
    ThreadPool three(3);
    ThreadPool five(5);
    const std::uint64_t count = (std::uint64_t{1} << 18) + 4097;
    const auto spec = reference(3, count);
    const auto window_spec = reference(3, 3 * cpu::kParallelSamples + 11, 1001);
    for (cpu::Isa isa : isas()) {
        const cpu::Kernels& k = cpu::kernels(isa);
        for (ThreadPool* pool : {&one, &two, &three, &five}) {
            for (DType dtype : {DType::uint32, DType::float32}) {
                EXPECT_EQ(run(k, *pool, {3}, count, 0, dtype), as_dtype(spec, dtype))
                    << k.name << " threads " << pool->size() << " " << dtype_name(dtype);
                EXPECT_EQ(run(k, *pool, {3}, 3 * cpu::kParallelSamples + 11, 1001, dtype), as_dtype(window_spec, dtype))
                    << k.name << " window, threads " << pool->size() << " " << dtype_name(dtype);
            }
        }
    }
}

TEST(CpuKernels, LargeBatchesOfTinyRequests) {
    ThreadPool one(1);
    ThreadPool three(3);
    std::vector<std::uint64_t> seeds(3001);
    for (std::size_t j = 0; j < seeds.size(); ++j) {
        seeds[j] = j * 0x9E3779B97F4A7C15ull;
    }
    for (cpu::Isa isa : isas()) {
        const cpu::Kernels& k = cpu::kernels(isa);
        for (auto [count, offset] :
             {std::pair<std::uint64_t, std::uint64_t>{1, 0}, {5, 0}, {16, 0}, {17, 0}, {64, 0}, {16, 3}}) {
            for (ThreadPool* pool : {&one, &three}) {
                const auto got = run(k, *pool, seeds, count, offset, DType::float32);
                const std::size_t bytes = count * 2 * sizeof(float);
                for (std::size_t j = 0; j < seeds.size(); j += 97) {
                    const auto want = as_dtype(reference(seeds[j], count, offset), DType::float32);
                    ASSERT_EQ(std::memcmp(got.data() + j * bytes, want.data(), bytes), 0)
                        << k.name << " seed #" << j << " count " << count << " offset " << offset << " threads "
                        << pool->size();
                }
                // The last seed, so a split that drops the tail shows.
                const auto last = as_dtype(reference(seeds.back(), count, offset), DType::float32);
                ASSERT_EQ(std::memcmp(got.data() + (seeds.size() - 1) * bytes, last.data(), bytes), 0)
                    << k.name << " last seed, count " << count;
            }
        }
    }
}

TEST(CpuKernels, Float32ParentsReadBackKeepEveryLevel) {
    // Levels up to 9 of a float32 request read their parents back from float32 output.
    ThreadPool pool(2);
    const std::uint64_t count = (std::uint64_t{1} << 20) + 333;
    const auto spec = reference(kMaxSeed, count);
    for (cpu::Isa isa : isas()) {
        const cpu::Kernels& k = cpu::kernels(isa);
        for (DType dtype : {DType::float32, DType::float64}) {
            EXPECT_EQ(run(k, pool, {kMaxSeed}, count, 0, dtype), as_dtype(spec, dtype))
                << k.name << " " << dtype_name(dtype);
        }
    }
}

TEST(CpuKernels, StreamedLevelsAtEveryBufferAlignment) {
    // The largest levels go out with non-temporal stores, which need aligned addresses: the
    // kernel shifts its vector groups to the buffer's alignment or falls back to plain stores.
    ThreadPool pool(2);
    const std::uint64_t count = (std::uint64_t{1} << 20) + 4096 + 5;
    const auto spec = reference(0xdeadbeefcafef00dull, count);
    const cpu::Kernels& k = cpu::best_kernels();
    Request request;
    request.count = count;
    for (DType dtype : kDtypes) {
        request.dtype = dtype;
        const auto want = as_dtype(spec, dtype);
        const std::size_t bytes = output_bytes(request, 1);
        std::vector<unsigned char> storage(bytes + 128);
        const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(storage.data());
        unsigned char* aligned = storage.data() + (64 - base % 64) % 64;
        for (std::size_t shift = 0; shift < 64; shift += dtype_size(dtype)) {
            const std::uint64_t seed = 0xdeadbeefcafef00dull;
            cpu::generate(k, pool, &seed, 1, request, aligned + shift);
            EXPECT_EQ(std::memcmp(aligned + shift, want.data(), bytes), 0)
                << k.name << " " << dtype_name(dtype) << " buffer at 64 * n + " << shift;
        }
    }
}

TEST(ThreadPool, EveryTaskRunsOnceInBackToBackRuns) {
    for (unsigned threads : {1u, 2u, 3u, 8u}) {
        ThreadPool pool(threads);
        EXPECT_EQ(pool.size(), threads);
        for (std::size_t tasks : {0, 1, 2, 7, 64, 1000}) {
            std::vector<std::atomic<int>> hits(tasks);
            for (int run = 0; run < 20; ++run) {
                pool.run(tasks, [&](std::size_t i) { hits[i].fetch_add(1); });
            }
            for (std::size_t i = 0; i < tasks; ++i) {
                ASSERT_EQ(hits[i].load(), 20) << "threads " << threads << " tasks " << tasks << " index " << i;
            }
        }
    }
}

TEST(ThreadPool, RethrowsTheFirstErrorAndStaysUsable) {
    ThreadPool pool(3);
    EXPECT_THROW(pool.run(16,
                          [](std::size_t i) {
                              if (i == 5) {
                                  throw std::runtime_error("task 5");
                              }
                          }),
                 std::runtime_error);
    std::atomic<int> count{0};
    pool.run(16, [&](std::size_t) { count.fetch_add(1); });
    EXPECT_EQ(count.load(), 16);
}

TEST(ThreadPool, ConcurrentCallersAreSerialised) {
    ThreadPool pool(2);
    std::atomic<long> total{0};
    std::vector<std::thread> callers;
    for (int c = 0; c < 4; ++c) {
        callers.emplace_back([&] {
            for (int run = 0; run < 200; ++run) {
                pool.run(5, [&](std::size_t i) { total.fetch_add(static_cast<long>(i) + 1); });
            }
        });
    }
    for (auto& t : callers) {
        t.join();
    }
    EXPECT_EQ(total.load(), 4L * 200 * 15);
}

}  // namespace
}  // namespace ppj
