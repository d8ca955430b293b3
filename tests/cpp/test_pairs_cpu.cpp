// test_pairs_cpu.cpp - backend "cpu" inside for pmj02-1 and padded pairs: every pmj02 kernel
// table this machine runs (scalar, AVX2, AVX-512, AVX-512 with GFNI), every dtype, lane tails,
// output alignments, streamed stores, and thread counts, against the shared definition and
// cpu-reference bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "cpu/cpu_kernels.hpp"
#include "cpu/pmj02_kernels.hpp"
#include "cpu/thread_pool.hpp"
#include "output.hpp"
#include "padding.hpp"
#include "pairs_util.hpp"
#include "pmj02.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using test::kMaxSeed;
using test::request_of;

constexpr DType kDtypes[] = {DType::uint32, DType::float32, DType::float64};

std::vector<unsigned char> as_dtype(const std::vector<std::uint32_t>& raw, DType dtype) {
    std::vector<unsigned char> out(raw.size() * dtype_size(dtype));
    convert(raw.data(), raw.size(), dtype, out.data());
    return out;
}

// Samples [offset, offset + count) of pmj02-1 by the shared definition.
std::vector<std::uint32_t> definition(std::uint64_t seed, std::uint64_t offset, std::uint64_t count) {
    std::vector<std::uint32_t> xy(2 * count);
    const glm::uvec2 key = pmj02::key_of(seed);
    for (std::uint64_t i = 0; i < count; ++i) {
        const glm::uvec2 p = pmj02::pmj02_sample(key, static_cast<glm::uint>(offset + i));
        xy[2 * i] = p.x;
        xy[2 * i + 1] = p.y;
    }
    return xy;
}

TEST(Pmj02Kernels, TheWidestAreChosenAndNamed) {
    const auto sets = cpu::pmj02_kernel_sets();
    ASSERT_GE(sets.size(), 1u);
    EXPECT_STREQ(sets[0]->name, "scalar");
    const cpu::Pmj02Kernels& best = cpu::pmj02_kernels(cpu::best_kernels().isa);
    EXPECT_EQ(&best, sets.back()) << best.name;
    EXPECT_EQ(&cpu::pmj02_kernels(cpu::Isa::scalar), sets[0]);
    EXPECT_NE(backend("cpu").device().find(cpu::best_kernels().name), std::string::npos) << backend("cpu").device();
}

// The window kernel: counts 0..70 at offsets around lane boundaries and the top of the index
// space, into buffers at every alignment of 4 bytes, plain and streamed.
TEST(Pmj02Kernels, WindowEveryCountOffsetAlignmentAndDtype) {
    const std::uint64_t offsets[] = {0, 1, 7, 15, 16, 17, 31, 1000003, kIndexSpace - 70};
    for (const cpu::Pmj02Kernels* k : cpu::pmj02_kernel_sets()) {
        for (std::uint64_t seed : {std::uint64_t{0}, kMaxSeed}) {
            for (std::uint64_t offset : offsets) {
                const auto spec = definition(seed, offset, 70);
                for (std::uint64_t count = 0; count <= 70; ++count) {
                    const std::vector<std::uint32_t> want_raw(spec.begin(), spec.begin() + 2 * count);
                    for (DType dtype : kDtypes) {
                        const auto want = as_dtype(want_raw, dtype);
                        for (std::size_t shift : {0u, 4u, 8u, 36u}) {
                            for (bool stream : {false, true}) {
                                std::vector<unsigned char> buffer(want.size() + 128, 0xA5);
                                unsigned char* out = buffer.data() +
                                                     (64 - reinterpret_cast<std::uintptr_t>(buffer.data()) % 64) % 64 +
                                                     shift;
                                k->window(pmj02::key_of(seed), offset, 0, count, dtype, stream, out);
                                ASSERT_EQ(std::memcmp(out, want.data(), want.size()), 0)
                                    << k->name << " seed " << seed << " offset " << offset << " count " << count << " "
                                    << dtype_name(dtype) << " shift " << shift << " stream " << stream;
                                ASSERT_EQ(out[want.size()], 0xA5) << k->name << ": wrote past the rows";
                            }
                        }
                    }
                }
            }
        }
    }
}

TEST(Pmj02Kernels, WindowRowRangesInsideABuffer) {
    // [begin, end) of the rows only: the rows before and after stay as they were.
    for (const cpu::Pmj02Kernels* k : cpu::pmj02_kernel_sets()) {
        const auto spec = definition(9, 500, 200);
        for (auto [begin, end] : {std::pair<std::uint64_t, std::uint64_t>{3, 170}, {16, 48}, {0, 200}, {199, 200}}) {
            std::vector<std::uint32_t> out(400, 7u);
            k->window(pmj02::key_of(9), 500, begin, end, DType::uint32, false, out.data());
            for (std::uint64_t r = 0; r < 200; ++r) {
                const bool inside = r >= begin && r < end;
                ASSERT_EQ(out[2 * r], inside ? spec[2 * r] : 7u) << k->name << " row " << r;
                ASSERT_EQ(out[2 * r + 1], inside ? spec[2 * r + 1] : 7u) << k->name << " row " << r;
            }
        }
    }
}

TEST(Pmj02Kernels, PairRowsAndShuffledIndicesEqualTheDefinition) {
    for (const cpu::Pmj02Kernels* k : cpu::pmj02_kernel_sets()) {
        for (std::uint64_t seed : {std::uint64_t{1}, kMaxSeed}) {
            for (glm::uint d : {0u, 1u, 63u}) {
                const glm::uvec4 pair = padding::pair_of(seed, d);
                const glm::uvec2 key = padding::pmj02_pair_key(pair);
                for (std::uint64_t first : {std::uint64_t{0}, std::uint64_t{13}, kIndexSpace - 70}) {
                    for (std::uint64_t n : {0u, 1u, 15u, 16u, 17u, 70u}) {
                        const std::size_t stride = 6;
                        std::vector<std::uint32_t> out(n * stride + 2, 9u);
                        k->pair_rows(key, pair.z, pair.w != 0, first, n, out.data(), stride);
                        std::vector<std::uint32_t> index(n + 1, 9u);
                        k->scrambled(pair.z, first, n, index.data());
                        for (std::uint64_t r = 0; r < n; ++r) {
                            const glm::uint i = static_cast<glm::uint>(first + r);
                            const glm::uvec2 p = padding::pmj02_pair_sample(key, pair, i);
                            ASSERT_EQ(out[r * stride], p.x) << k->name << " pair " << d << " index " << i;
                            ASSERT_EQ(out[r * stride + 1], p.y) << k->name << " pair " << d << " index " << i;
                            ASSERT_EQ(out[r * stride + 2], 9u) << k->name << ": wrote between the pairs";
                            ASSERT_EQ(index[r], owen::ppj_owen_scramble(i, pair.z)) << k->name << " index " << i;
                        }
                        ASSERT_EQ(index[n], 9u);
                    }
                }
            }
        }
    }
}

// ---- the batch kernels (many seeds of few samples) ------------------------------------------

// Seeds whose words differ in every bit position and both halves.
std::vector<std::uint64_t> some_seeds(std::size_t n) {
    std::vector<std::uint64_t> seeds(n);
    for (std::size_t j = 0; j < n; ++j) {
        seeds[j] = j == 0 ? kMaxSeed : 0x9e3779b97f4a7c15ull * j + (j << 40);
    }
    return seeds;
}

// A buffer of `bytes` at 64-byte alignment + shift, filled with 0xA5 after it.
struct Out {
    std::vector<unsigned char> buffer;
    unsigned char* at;
    Out(std::size_t bytes, std::size_t shift) : buffer(bytes + 128, 0xA5) {
        at = buffer.data() + (64 - reinterpret_cast<std::uintptr_t>(buffer.data()) % 64) % 64 + shift;
    }
};

TEST(Pmj02Kernels, PhiloxWithKeysInLanesEqualsTheDefinition) {
    for (const cpu::Pmj02Kernels* k : cpu::pmj02_kernel_sets()) {
        for (std::size_t n : {0u, 1u, 7u, 8u, 15u, 16u, 17u, 40u}) {
            const auto seeds = some_seeds(n);
            std::vector<std::uint32_t> lo(n + 1, 3u);
            std::vector<std::uint32_t> hi(n + 1, 3u);
            for (std::size_t j = 0; j < n; ++j) {
                lo[j] = static_cast<std::uint32_t>(seeds[j]);
                hi[j] = static_cast<std::uint32_t>(seeds[j] >> 32);
            }
            for (auto [c0, c3] : {std::pair<std::uint32_t, std::uint32_t>{0u, 0x706d6a30u}, {63u, 0x70616430u}}) {
                std::vector<std::uint32_t> w0(n + 1, 9u);
                std::vector<std::uint32_t> w1(n + 1, 9u);
                std::vector<std::uint32_t> w2(n + 1, 9u);
                k->philox(lo.data(), hi.data(), n, c0, c3, w0.data(), w1.data(), w2.data());
                // In place, word 2 left out: as the pmj02-1 keys of a pair are made.
                std::vector<std::uint32_t> a = lo;
                std::vector<std::uint32_t> b = hi;
                k->philox(a.data(), b.data(), n, c0, c3, a.data(), b.data(), nullptr);
                for (std::size_t j = 0; j < n; ++j) {
                    const glm::uvec4 want =
                        pj1::pj1_philox4x32_10(glm::uvec4(c0, 0u, 0u, c3), glm::uvec2(lo[j], hi[j]));
                    ASSERT_EQ(glm::uvec3(w0[j], w1[j], w2[j]), glm::uvec3(want)) << k->name << " n " << n << " j " << j;
                    ASSERT_EQ(glm::uvec2(a[j], b[j]), glm::uvec2(want))
                        << k->name << " in place, n " << n << " j " << j;
                }
                EXPECT_EQ(w0[n] + w1[n] + w2[n], 27u) << k->name << ": wrote past n";
                EXPECT_EQ(a[n], 3u) << k->name << ": wrote past n";
            }
        }
    }
}

// Seeds [0, n) of a batch as the kernels take them: pair d of seed j at d * n + j, with slack.
struct BatchKeys {
    std::vector<std::uint32_t> x;
    std::vector<std::uint32_t> y;
    std::vector<std::uint32_t> shuffle;
    BatchKeys(const std::vector<std::uint64_t>& seeds, std::uint32_t pairs)
        : x(seeds.size() * pairs + cpu::kBatchSlack, 1u), y(x.size(), 2u), shuffle(x.size(), 3u) {
        const std::size_t n = seeds.size();
        for (std::uint32_t d = 0; d < pairs; ++d) {
            for (std::size_t j = 0; j < n; ++j) {
                const glm::uvec4 pair = padding::pair_of(seeds[j], d);
                const glm::uvec2 key = padding::pmj02_pair_key(pair);
                x[d * n + j] = key.x;
                y[d * n + j] = key.y;
                shuffle[d * n + j] = pair.z;
            }
        }
    }
};

// Counts around the lane widths, several seeds per vector and several vectors per seed, at
// offsets near the top of the index space, every dtype and alignment, plain and streamed.
TEST(Pmj02Kernels, SeedsEqualTheWindowOfEachSeed) {
    for (const cpu::Pmj02Kernels* k : cpu::pmj02_kernel_sets()) {
        for (std::size_t n : {1u, 3u, 37u}) {
            const auto seeds = some_seeds(n);
            const BatchKeys keys(seeds, 1);
            for (std::uint64_t count : {1u, 2u, 3u, 7u, 8u, 15u, 16u, 17u, 33u}) {
                for (std::uint64_t offset : {std::uint64_t{0}, std::uint64_t{13}, kIndexSpace - 33}) {
                    std::vector<std::uint32_t> want_raw;
                    for (std::uint64_t seed : seeds) {
                        const auto rows = definition(seed, offset, count);
                        want_raw.insert(want_raw.end(), rows.begin(), rows.end());
                    }
                    for (DType dtype : kDtypes) {
                        const auto want = as_dtype(want_raw, dtype);
                        for (std::size_t shift : {0u, 8u, 36u}) {
                            for (bool stream : {false, true}) {
                                Out out(want.size(), shift);
                                k->seeds(keys.x.data(), keys.y.data(), n, offset, count, dtype, stream, out.at);
                                ASSERT_EQ(std::memcmp(out.at, want.data(), want.size()), 0)
                                    << k->name << " seeds " << n << " count " << count << " offset " << offset << " "
                                    << dtype_name(dtype) << " shift " << shift << " stream " << stream;
                                ASSERT_EQ(out.at[want.size()], 0xA5) << k->name << ": wrote past the rows";
                            }
                        }
                    }
                }
            }
        }
    }
}

// Padded pairs of a batch: several staging blocks (100 seeds x 17 rows of 3 pairs), the most
// pairs, the lanes past the last row.
TEST(Pmj02Kernels, PaddedSeedsEqualTheDefinition) {
    struct Shape {
        std::size_t seeds;
        std::uint32_t pairs;
        std::uint64_t count;
    };
    const Shape shapes[] = {{1, 2, 1}, {3, 2, 5}, {5, 3, 16}, {100, 3, 17}, {7, 64, 3}, {2, 5, 40}};
    for (const cpu::Pmj02Kernels* k : cpu::pmj02_kernel_sets()) {
        for (const Shape& shape : shapes) {
            const auto seeds = some_seeds(shape.seeds);
            const BatchKeys keys(seeds, shape.pairs);
            for (std::uint64_t offset : {std::uint64_t{0}, kIndexSpace - 40}) {
                std::vector<std::uint32_t> want_raw;
                for (std::uint64_t seed : seeds) {
                    for (std::uint64_t r = 0; r < shape.count; ++r) {
                        for (glm::uint d = 0; d < shape.pairs; ++d) {
                            const glm::uvec4 pair = padding::pair_of(seed, d);
                            const glm::uvec2 p = padding::pmj02_pair_sample(padding::pmj02_pair_key(pair), pair,
                                                                            static_cast<glm::uint>(offset + r));
                            want_raw.push_back(p.x);
                            want_raw.push_back(p.y);
                        }
                    }
                }
                for (DType dtype : kDtypes) {
                    const auto want = as_dtype(want_raw, dtype);
                    for (std::size_t shift : {0u, 4u}) {
                        for (bool stream : {false, true}) {
                            Out out(want.size(), shift);
                            k->padded_seeds(keys.x.data(), keys.y.data(), keys.shuffle.data(), shape.seeds, shape.seeds,
                                            shape.pairs, offset, shape.count, dtype, stream, out.at);
                            ASSERT_EQ(std::memcmp(out.at, want.data(), want.size()), 0)
                                << k->name << " seeds " << shape.seeds << " pairs " << shape.pairs << " count "
                                << shape.count << " offset " << offset << " " << dtype_name(dtype) << " shift " << shift
                                << " stream " << stream;
                            ASSERT_EQ(out.at[want.size()], 0xA5) << k->name << ": wrote past the rows";
                        }
                    }
                }
            }
        }
    }
}

TEST(Pmj02Kernels, ConvertEqualsTheDtypeRules) {
    std::vector<std::uint32_t> raw(70);
    for (std::size_t i = 0; i < raw.size(); ++i) {
        raw[i] = i < 3 ? std::uint32_t{0xFFFFFFFFu - static_cast<std::uint32_t>(i)}
                       : static_cast<std::uint32_t>(0x9e3779b9ull * i);
    }
    for (const cpu::Pmj02Kernels* k : cpu::pmj02_kernel_sets()) {
        for (std::size_t values = 0; values <= raw.size(); ++values) {
            const std::vector<std::uint32_t> part(raw.begin(), raw.begin() + static_cast<std::ptrdiff_t>(values));
            for (DType dtype : kDtypes) {
                const auto want = as_dtype(part, dtype);
                for (std::size_t shift : {0u, 4u, 8u, 36u}) {
                    for (bool stream : {false, true}) {
                        Out out(want.size(), shift);
                        k->convert(part.data(), values, dtype, stream, out.at);
                        ASSERT_EQ(std::memcmp(out.at, want.data(), want.size()), 0)
                            << k->name << " values " << values << " " << dtype_name(dtype) << " shift " << shift
                            << " stream " << stream;
                        ASSERT_EQ(out.at[want.size()], 0xA5) << k->name << ": wrote past the values";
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

std::vector<unsigned char> reference(const std::vector<std::uint64_t>& seeds, const Request& request) {
    return test::output_of("cpu-reference", seeds, request);
}

// Whole requests through cpu::generate with every instruction set and 1, 2 and 3 threads:
// chunk boundaries inside a seed, many small seeds split over threads, streamed outputs.
TEST(Pmj02Cpu, EveryInstructionSetAndThreadCountEqualsReference) {
    ThreadPool pools[] = {ThreadPool(1), ThreadPool(2), ThreadPool(3)};
    struct Shape {
        std::vector<std::uint64_t> seeds;
        Request request;
    };
    std::vector<std::uint64_t> many(1000);
    for (std::size_t j = 0; j < many.size(); ++j) {
        many[j] = 0x9e3779b97f4a7c15ull * (j + 1);
    }
    const std::vector<Shape> shapes = {
        {{kMaxSeed}, request_of(Algorithm::pmj02, (std::uint64_t{1} << 17) + 13, 0, 0, DType::float32)},
        {{5}, request_of(Algorithm::pmj02, 100003, 777, 0, DType::float64)},
        {{0}, request_of(Algorithm::pmj02, std::uint64_t{1} << 20, 0, 0, DType::uint32)},  // streamed: 8 MiB
        {many, request_of(Algorithm::pmj02, 10, 3, 0, DType::float32)},
        {many, request_of(Algorithm::pmj02, 10, 3, 3, DType::float32)},
        // Batches: one sample per seed, counts that cut vectors, the most pairs, streamed outputs.
        {many, request_of(Algorithm::pmj02, 1, kIndexSpace - 1, 0, DType::float64)},
        {many, request_of(Algorithm::pmj02, 17, 0, 2, DType::uint32)},
        {many, request_of(Algorithm::pmj02, 3, 5, 64, DType::float32)},
        {many, request_of(Algorithm::pj1, 5, 9, 4, DType::float64)},
        {some_seeds(20000), request_of(Algorithm::pmj02, 16, 0, 0, DType::float64)},  // 5 MiB: streamed
        {some_seeds(5000), request_of(Algorithm::pmj02, 16, 0, 4, DType::float64)},   // 5 MiB: streamed
        {{1, 2}, request_of(Algorithm::pmj02, 20011, 0, 3, DType::uint32)},
        {{1, 2}, request_of(Algorithm::pj1, 20011, 5, 3, DType::float32)},
        {{kMaxSeed}, request_of(Algorithm::pj1, 3000, kIndexSpace - 3000, 64, DType::float64)},
    };
    for (const Shape& shape : shapes) {
        const auto want = reference(shape.seeds, shape.request);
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
