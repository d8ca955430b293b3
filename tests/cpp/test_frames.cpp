// test_frames.cpp - frames (ppj/frame.hpp, core/shaders/frame.glsl): the index map's properties
// (a bijection of the Morton square, nested: every 2^k x 2^k cell of pixels takes an aligned
// block of indices), the test vectors of docs/ALGORITHM.md, every backend equal to the
// definition (a pixel's samples are generate's rows at its block, every algorithm, dtype and
// dimensions), tiles equal crops, the cpu path with every instruction set and thread count,
// the extremes of the index space, and every bad request refused with a clear message.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "cpu/frames.hpp"
#include "cpu/thread_pool.hpp"
#include "doc_tables.hpp"
#include "pairs_util.hpp"
#include "ppj/frame.hpp"
#include "test_util.hpp"

namespace ppj {
namespace {

using test::kMaxSeed;

FrameRequest frame_of(std::uint64_t width, std::uint64_t height, std::uint64_t spp, Algorithm algorithm,
                      std::uint32_t dimensions = 0, DType dtype = DType::uint32) {
    FrameRequest r = whole_frame(width, height, spp);
    r.algorithm = algorithm;
    r.dimensions = dimensions;
    r.dtype = dtype;
    return r;
}

FrameRequest tile_of(FrameRequest r, std::uint64_t x0, std::uint64_t y0, std::uint64_t w, std::uint64_t h) {
    r.tile_x = x0;
    r.tile_y = y0;
    r.tile_width = w;
    r.tile_height = h;
    return r;
}

std::vector<unsigned char> frame_bytes(const char* backend, std::uint64_t seed, const FrameRequest& r) {
    std::vector<unsigned char> out(frame_output_bytes(r), 0xA5);
    generate_frame_into(backend, seed, r, out.data(), out.size());
    return out;
}

// The definition, written out: row (y, x, s) of the tile is row map.index(x, y, s) of
// generate_into (cpu-reference) with the same seed, algorithm, dimensions and dtype.
std::vector<unsigned char> definition(std::uint64_t seed, const FrameRequest& r) {
    const FrameMap map(seed, static_cast<std::uint32_t>(r.width), static_cast<std::uint32_t>(r.height), r.spp);
    Request one;
    one.count = 1;
    one.dtype = r.dtype;
    one.algorithm = r.algorithm;
    one.dimensions = r.dimensions;
    const std::size_t row_bytes = output_bytes(one, 1);
    std::vector<unsigned char> out(frame_output_bytes(r));
    std::size_t at = 0;
    for (std::uint64_t y = r.tile_y; y < r.tile_y + r.tile_height; ++y) {
        for (std::uint64_t x = r.tile_x; x < r.tile_x + r.tile_width; ++x) {
            for (std::uint32_t s = 0; s < r.spp; ++s, at += row_bytes) {
                one.offset = map.index(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), s);
                generate_into("cpu-reference", &seed, 1, one, out.data() + at, row_bytes);
            }
        }
    }
    return out;
}

// The tile's bytes cut out of the whole frame's.
std::vector<unsigned char> crop(const std::vector<unsigned char>& whole, const FrameRequest& tile) {
    const std::size_t pixel_bytes = frame_output_bytes(tile_of(tile, 0, 0, 1, 1));
    std::vector<unsigned char> out;
    for (std::uint64_t y = tile.tile_y; y < tile.tile_y + tile.tile_height; ++y) {
        const auto* row = whole.data() + (y * tile.width + tile.tile_x) * pixel_bytes;
        out.insert(out.end(), row, row + tile.tile_width * pixel_bytes);
    }
    return out;
}

std::string describe(std::uint64_t seed, const FrameRequest& r) {
    return "seed " + std::to_string(seed) + " " + std::to_string(r.width) + "x" + std::to_string(r.height) + " spp " +
           std::to_string(r.spp) + " tile (" + std::to_string(r.tile_x) + ", " + std::to_string(r.tile_y) + ", " +
           std::to_string(r.tile_width) + ", " + std::to_string(r.tile_height) + ") " + algorithm_name(r.algorithm) +
           " dimensions " + std::to_string(r.dimensions) + " " + dtype_name(r.dtype);
}

// ---- the map --------------------------------------------------------------------------------

TEST(FrameMap, IsANestedBijectionOfTheMortonSquare) {
    for (std::uint32_t levels = 0; levels <= 6; ++levels) {
        const std::uint32_t side = 1u << levels;
        for (std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{7}, kMaxSeed}) {
            const FrameMap map(seed, side, side, 1);
            ASSERT_EQ(map.levels(), levels);
            std::vector<std::uint32_t> block(std::size_t{side} * side);
            std::set<std::uint32_t> seen;
            for (std::uint32_t y = 0; y < side; ++y) {
                for (std::uint32_t x = 0; x < side; ++x) {
                    const std::uint32_t b = map.block(x, y);
                    ASSERT_LT(b, std::uint64_t{side} * side);
                    block[y * side + x] = b;
                    seen.insert(b);
                }
            }
            ASSERT_EQ(seen.size(), block.size()) << "levels " << levels << ": not a bijection";
            // Every aligned 2^k x 2^k cell of pixels holds one aligned block of 4^k block numbers.
            for (std::uint32_t k = 1; k <= levels; ++k) {
                const std::uint32_t cell = 1u << k;
                for (std::uint32_t cy = 0; cy < side; cy += cell) {
                    for (std::uint32_t cx = 0; cx < side; cx += cell) {
                        const std::uint32_t high = block[cy * side + cx] >> (2 * k);
                        for (std::uint32_t y = cy; y < cy + cell; ++y) {
                            for (std::uint32_t x = cx; x < cx + cell; ++x) {
                                ASSERT_EQ(block[y * side + x] >> (2 * k), high)
                                    << "levels " << levels << " cell " << cell << " at (" << x << ", " << y << ")";
                            }
                        }
                    }
                }
            }
        }
    }
}

// Neither axis is favoured: horizontal and vertical neighbour pairs (2k, 2k + 1) share an aligned
// block of two blocks about equally often (without the trades of x and y, horizontal pairs always
// would and vertical pairs never).
TEST(FrameMap, FavoursNeitherAxis) {
    std::uint64_t horizontal = 0;
    std::uint64_t vertical = 0;
    std::uint64_t pairs = 0;
    for (std::uint64_t seed = 0; seed < 16; ++seed) {
        const FrameMap map(seed, 64, 64, 1);
        for (std::uint32_t y = 0; y < 64; y += 2) {
            for (std::uint32_t x = 0; x < 64; x += 2) {
                horizontal += (map.block(x, y) >> 1) == (map.block(x + 1, y) >> 1);
                vertical += (map.block(x, y) >> 1) == (map.block(x, y + 1) >> 1);
                ++pairs;
            }
        }
    }
    EXPECT_NEAR(static_cast<double>(horizontal) / pairs, 0.5, 0.05);
    EXPECT_NEAR(static_cast<double>(vertical) / pairs, 0.5, 0.05);
}

TEST(FrameMap, IndicesAreTheBlockTimesItsSizePlusTheSample) {
    const FrameMap map(11, 1920, 1080, 16);
    EXPECT_EQ(map.levels(), 11u);
    EXPECT_EQ(map.block_log2(), 4u);
    EXPECT_EQ(FrameMap(11, 5, 3, 3).block_log2(), 2u);  // spp 3 takes blocks of 4
    EXPECT_EQ(FrameMap(11, 1, 1, 0).levels(), 0u);
    EXPECT_EQ(FrameMap::block_log2_of(0), 0u);
    EXPECT_EQ(FrameMap::block_log2_of(1), 0u);
    EXPECT_EQ(FrameMap::block_log2_of((std::uint64_t{1} << 31) + 1), 32u);
    for (std::uint32_t s = 0; s < 16; ++s) {
        EXPECT_EQ(map.index(1919, 1079, s), (map.block(1919, 1079) << 4) | s);
    }
    // The map's key comes from the seed, so frames of different seeds order their pixels differently.
    EXPECT_NE(FrameMap(1, 64, 64, 1).key().x, FrameMap(2, 64, 64, 1).key().x);
    EXPECT_NE(FrameMap(0, 64, 64, 1).key().y, FrameMap(std::uint64_t{1} << 32, 64, 64, 1).key().y);
}

// docs/ALGORITHM.md "Frames", test vectors: seed, width, height, spp, x, y, s -> index.
TEST(FrameMap, DocumentedVectors) {
    const auto rows = test::load_doc_table("frame-vectors", 8);
    ASSERT_GE(rows.size(), 8u);
    for (const auto& row : rows) {
        const FrameMap map(test::number(row[0]), static_cast<std::uint32_t>(test::number(row[1])),
                           static_cast<std::uint32_t>(test::number(row[2])), test::number(row[3]));
        EXPECT_EQ(map.index(static_cast<std::uint32_t>(test::number(row[4])),
                            static_cast<std::uint32_t>(test::number(row[5])),
                            static_cast<std::uint32_t>(test::number(row[6]))),
                  test::number(row[7]))
            << row[0] << " " << row[1] << "x" << row[2] << " spp " << row[3] << " (" << row[4] << ", " << row[5]
            << ") s " << row[6];
    }
}

// docs/ALGORITHM.md "Frames", sample vectors: algorithm, dimensions, pair, seed, frame, pixel,
// s -> uint32 (x, y), on every backend.
TEST(FrameMap, DocumentedSamplesOnEveryBackend) {
    const auto rows = test::load_doc_table("frame-samples", 11);
    ASSERT_GE(rows.size(), 6u);
    for (const char* backend : {"cpu-reference", "cpu", "vulkan"}) {
        for (const auto& row : rows) {
            FrameRequest r = frame_of(test::number(row[4]), test::number(row[5]), test::number(row[6]),
                                      parse_algorithm(row[0]), static_cast<std::uint32_t>(test::number(row[1])));
            r = tile_of(r, test::number(row[7]), test::number(row[8]), 1, 1);
            const std::uint64_t pair = test::number(row[2]);
            const std::uint64_t s = test::number(row[9]);
            std::vector<std::uint32_t> out(frame_output_bytes(r) / 4);
            generate_frame_into(backend, test::number(row[3]), r, out.data(), out.size() * 4);
            const std::uint64_t pairs = r.dimensions == 0 ? 1 : r.dimensions;
            const std::string want = row[10];
            char got[32];
            std::snprintf(got, sizeof(got), "0x%08x 0x%08x", out[2 * (s * pairs + pair)],
                          out[2 * (s * pairs + pair) + 1]);
            EXPECT_EQ(got, want) << backend << " " << describe(test::number(row[3]), r) << " pair " << pair;
        }
    }
}

// ---- every backend against the definition ----------------------------------------------------

struct Case {
    std::uint64_t seed;
    FrameRequest request;
};

std::vector<Case> cases() {
    std::vector<Case> out;
    for (Algorithm a : kAlgorithms) {
        out.push_back({0, frame_of(1, 1, 1, a)});
        out.push_back({kMaxSeed, frame_of(1, 1, 5, a, 3, DType::float32)});
        out.push_back({3, frame_of(7, 3, 3, a, 0, DType::float64)});
        out.push_back({4, frame_of(16, 16, 4, a, 2, DType::uint32)});
        out.push_back({5, frame_of(33, 17, 2, a, 0, DType::float32)});
        out.push_back({6, frame_of(9, 12, 16, a, 4, DType::float32)});
        out.push_back({7, frame_of(5, 5, 17, a, 1, DType::uint32)});
        out.push_back({8, frame_of(20, 11, 1, a, 64, DType::float64)});
        // The end of the index space: 4^16 blocks of one sample, 4^8 blocks of 2^16 samples.
        out.push_back({9, tile_of(frame_of(65536, 3, 1, a, 2), 65530, 1, 6, 2)});
        out.push_back({10, tile_of(frame_of(256, 256, 65536, a, 0), 255, 255, 1, 1)});
        out.push_back({11, tile_of(frame_of(1000, 700, 3, a, 3, DType::float32), 990, 690, 10, 10)});
    }
    return out;
}

class FrameBackends : public testing::TestWithParam<const char*> {};

TEST_P(FrameBackends, EqualTheDefinition) {
    for (const Case& c : cases()) {
        const std::vector<unsigned char> got = frame_bytes(GetParam(), c.seed, c.request);
        ASSERT_TRUE(got == definition(c.seed, c.request)) << GetParam() << " " << describe(c.seed, c.request);
    }
}

TEST_P(FrameBackends, TilesAreCropsOfTheWholeFrame) {
    for (Algorithm a : kAlgorithms) {
        for (std::uint32_t dims : {0u, 3u}) {
            const FrameRequest whole = frame_of(37, 21, 3, a, dims, DType::float32);
            const std::vector<unsigned char> all = frame_bytes(GetParam(), 42, whole);
            for (const auto& t : std::vector<std::array<std::uint64_t, 4>>{
                     {0, 0, 37, 21}, {0, 0, 1, 1}, {36, 20, 1, 1}, {5, 7, 13, 4}, {0, 10, 37, 1}, {16, 0, 16, 21}}) {
                const FrameRequest tile = tile_of(whole, t[0], t[1], t[2], t[3]);
                ASSERT_TRUE(frame_bytes(GetParam(), 42, tile) == crop(all, tile))
                    << GetParam() << " " << describe(42, tile);
            }
        }
    }
}

TEST_P(FrameBackends, ZeroSamplesPerPixelIsAnEmptyOutput) {
    FrameRequest r = frame_of(4, 4, 0, Algorithm::pmj02, 2);
    EXPECT_EQ(frame_output_bytes(r), 0u);
    generate_frame_into(GetParam(), 1, r, nullptr, 0);
}

std::string backend_name(const testing::TestParamInfo<const char*>& info) {
    std::string name = info.param;
    std::replace(name.begin(), name.end(), '-', '_');
    return name;
}

INSTANTIATE_TEST_SUITE_P(Frames, FrameBackends, testing::Values("cpu-reference", "cpu", "vulkan", "auto"),
                         backend_name);

// The cpu path with every instruction set and 1, 2 and 3 threads: blocks cut inside pixels,
// pixels cut by blocks, streamed outputs.
TEST(FrameCpu, EveryInstructionSetAndThreadCountEqualsTheDefinition) {
    ThreadPool pools[] = {ThreadPool(1), ThreadPool(2), ThreadPool(3)};
    std::vector<Case> big;
    for (Algorithm a : kAlgorithms) {
        big.push_back({21, frame_of(64, 48, 16, a, 4, DType::float32)});  // 12 MiB: streamed
        big.push_back({22, frame_of(3, 2, 5000, a, 1, DType::float64)});  // pixels longer than a block
        big.push_back({23, frame_of(130, 7, 3, a, 0, DType::uint32)});
    }
    for (const Case& c : big) {
        const std::vector<unsigned char> want = definition(c.seed, c.request);
        for (cpu::Isa isa : {cpu::Isa::scalar, cpu::Isa::avx2, cpu::Isa::avx512}) {
            if (!cpu::supported(isa)) {
                continue;
            }
            for (ThreadPool& pool : pools) {
                std::vector<unsigned char> got(want.size(), 0xA5);
                ASSERT_TRUE(cpu::generate_frame(cpu::kernels(isa), cpu::pmj02_kernels(isa), pool, c.seed, c.request,
                                                got.data()));
                ASSERT_TRUE(got == want) << cpu::kernels(isa).name << " threads " << pool.size() << " "
                                         << describe(c.seed, c.request);
            }
        }
    }
}

// ---- bad requests -----------------------------------------------------------------------------

void expect_refused(const FrameRequest& r, const std::string& words) {
    try {
        validate_frame(r);
        ADD_FAILURE() << "accepted: " << describe(0, r);
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
}

TEST(FrameErrors, EveryBadRequestIsRefusedClearly) {
    expect_refused(frame_of(0, 4, 1, Algorithm::pmj02), "width and height must be at least 1; got 0 x 4");
    expect_refused(frame_of(4, 0, 1, Algorithm::pmj02), "width and height must be at least 1");
    expect_refused(frame_of(65537, 1, 1, Algorithm::pmj02), "more than the index space 2^32");
    expect_refused(frame_of(65537, 1, 1, Algorithm::pmj02), "width and height may be at most 65536");
    expect_refused(frame_of(256, 256, 65537, Algorithm::pmj02), "at this size spp may be at most 65536");
    expect_refused(frame_of(1920, 1080, 1025, Algorithm::pmj02), "spp may be at most 1024");
    expect_refused(frame_of(std::uint64_t{1} << 40, 1, 1, Algorithm::pmj02), "may be at most 65536");
    expect_refused(tile_of(frame_of(8, 8, 1, Algorithm::pj1), 0, 0, 0, 8), "tile width and height must be at least 1");
    expect_refused(tile_of(frame_of(8, 8, 1, Algorithm::pj1), 0, 0, 8, 0), "got 8 x 0");
    expect_refused(tile_of(frame_of(8, 8, 1, Algorithm::pj1), 4, 0, 5, 8),
                   "tile x0 + width must be at most the frame's width 8; got x0 4 + width 5");
    expect_refused(tile_of(frame_of(8, 8, 1, Algorithm::pj1), 8, 0, 1, 1), "x0 8 + width 1");
    expect_refused(tile_of(frame_of(8, 8, 1, Algorithm::pj1), 0, 7, 1, 2),
                   "tile y0 + height must be at most the frame's height 8");
    expect_refused(tile_of(frame_of(8, 8, 1, Algorithm::pj1), 0, kMaxSeed, 1, 2), "tile y0 + height");
    expect_refused(frame_of(8, 8, 1, Algorithm::pmj02, 65), "dimensions must be in 1..64; got 65");
    // The largest frames that fit are accepted.
    validate_frame(frame_of(65536, 65536, 1, Algorithm::pmj02));
    validate_frame(frame_of(1, 1, std::uint64_t{1} << 32, Algorithm::pmj02));
    validate_frame(frame_of(1920, 1080, 1024, Algorithm::pmj02));
    expect_refused(frame_of(1, 1, (std::uint64_t{1} << 32) + 1, Algorithm::pmj02), "more than the index space");
}

TEST(FrameErrors, TheBufferMustHoldTheTile) {
    const FrameRequest r = frame_of(4, 4, 2, Algorithm::pmj02, 0, DType::float32);
    std::vector<unsigned char> out(frame_output_bytes(r) + 4);
    EXPECT_EQ(frame_output_bytes(r), 4u * 4 * 2 * 2 * 4);
    EXPECT_THROW(generate_frame_into("cpu", 1, r, out.data(), out.size()), InvalidArgument);
    EXPECT_THROW(generate_frame_into("no-such", 1, r, out.data(), out.size() - 4), InvalidArgument);
}

}  // namespace
}  // namespace ppj
