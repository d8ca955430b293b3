// frames.cpp - backend "cpu" for frames (ppj/frame.hpp): a gather of the frame's sequence at
// the mapped indices, on the pmj02 kernels and the process-wide pool.
//
// The tile's rows (row = pixel * spp + s, pixels in C order) are cut into blocks of at most
// kBlockPairs pairs. For each block the rows' sequence indices come from the frame's map
// (frame.glsl: one Owen scramble per pixel, then its block's consecutive indices), every pair
// is made as uint32 into a staging block laid out as the output, and the block is converted
// into the output in one pass, as pairs.cpp does for padded windows:
//   - pmj02-1 pairs by the gather kernel (Pmj02Kernels::pair_at), at their shuffled indices;
//   - pj-1 pairs by the index kernel over the aligned block that a run of consecutive indices
//     (a pixel's, cut at multiples of the block) and its shuffled image lie in, gathered from it;
//   - sobol-1: a domain's even pair is a pmj02-1 pair (the gather kernel), its odd pair is made by
//     runs of the odd-pair kernel (Pmj02Kernels::sobol_odd_rows), both at the domain's shuffle.
// Blocks are split over the pool. Other algorithms take the definition (Backend::generate_frame).
#include "frames.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "padding.hpp"
#include "pmj02.hpp"
#include "ppj/glsl.hpp"
#include "thread_pool.hpp"

namespace ppj::cpu {
namespace {

// Pairs in a staging block: 32 KiB of uint32, which stays in the first-level cache.
constexpr std::uint64_t kBlockPairs = 4096;
// Below this many pairs of work one thread does it (as pairs.cpp's kPairsParallelSamples).
constexpr std::uint64_t kParallelPairs = std::uint64_t{1} << 12;
// Outputs from this size on are written with non-temporal stores.
constexpr std::uint64_t kStreamBytes = std::uint64_t{1} << 22;
constexpr std::size_t kChunksPerThread = 4;

struct Pair {
    glm::uvec4 words;  // ppj_padding_pair(): pair seed, shuffle key, shuffled
    glm::uvec2 key;    // the pair's sequence key (pj-1: the pair seed; pmj02-1: its scramble keys)
};

struct Frame {
    const FrameRequest& request;
    FrameMap map;
    std::array<Pair, kMaxDimensions> pairs;
    std::uint32_t n_pairs;
    std::uint64_t block_rows;  // rows per staging block, a power of two
    std::size_t row_bytes;
    bool stream;
};

std::uint64_t ceil_pow2(std::uint64_t v) {
    std::uint64_t p = 1;
    while (p < v) {
        p <<= 1;
    }
    return p;
}

// The sequence indices of the tile's rows [row, row + n) into index[0, n).
void frame_indices(const Frame& f, std::uint64_t row, std::uint64_t n, std::uint32_t* index) {
    const FrameRequest& r = f.request;
    const std::uint64_t pixel = row / r.spp;
    std::uint64_t s = row % r.spp;
    // The pixel's place in the tile, stepped along (no division per pixel).
    auto tx = static_cast<std::uint32_t>(pixel % r.tile_width);
    auto ty = static_cast<std::uint32_t>(pixel / r.tile_width);
    const auto x0 = static_cast<std::uint32_t>(r.tile_x);
    const auto y0 = static_cast<std::uint32_t>(r.tile_y);
    const auto width = static_cast<std::uint32_t>(r.tile_width);
    for (std::uint64_t i = 0; i < n; s = 0) {
        const std::uint32_t base = f.map.index(x0 + tx, y0 + ty, 0);
        const std::uint64_t take = std::min(r.spp - s, n - i);
        for (std::uint64_t j = 0; j < take; ++j) {
            index[i + j] = base + static_cast<std::uint32_t>(s + j);
        }
        i += take;
        if (++tx == width) {
            tx = 0;
            ++ty;
        }
    }
}

struct Scratch {
    std::vector<std::uint32_t> stage;
    std::vector<std::uint32_t> index;
    std::vector<std::uint32_t> shuffled;
    std::vector<std::uint32_t> samples;
};

// Pair `pair` (pj-1) of the m rows whose indices index[0, m) are consecutive and lie in one
// aligned block of f.block_rows indices, into stage[r * stride ..].
void pj1_run(const Kernels& k, const Pmj02Kernels& p, const Pair& pair, const std::uint32_t* index, std::uint64_t m,
             Scratch& s, std::uint32_t* stage, std::size_t stride) {
    const std::uint64_t lo = index[0];
    if (pair.words.w == 0) {
        k.window(pair.key, lo, 0, m, DType::uint32, s.samples.data());
        for (std::uint64_t r = 0; r < m; ++r) {
            stage[r * stride] = s.samples[2 * r];
            stage[r * stride + 1] = s.samples[2 * r + 1];
        }
        return;
    }
    // The smallest aligned block holding [lo, lo + m); the shuffle maps it onto an aligned block
    // of the same size (docs/ALGORITHM.md, "Padded dimensions").
    const std::uint64_t size = ceil_pow2((lo ^ (lo + m - 1)) + 1);
    p.scrambled(pair.words.z, lo, m, s.shuffled.data());
    const std::uint64_t base = s.shuffled[0] & ~(size - 1);
    k.window(pair.key, base, 0, size, DType::uint32, s.samples.data());
    for (std::uint64_t r = 0; r < m; ++r) {
        const std::uint64_t at = 2 * (s.shuffled[r] - base);
        stage[r * stride] = s.samples[at];
        stage[r * stride + 1] = s.samples[at + 1];
    }
}

// run(r, m) for the runs [r, r + m) of the n rows of a block whose indices are consecutive (a
// pixel's), cut at multiples of the block size.
template <typename Run>
void for_each_run(const Frame& f, const Scratch& s, std::uint64_t n, const Run& run) {
    for (std::uint64_t r = 0; r < n;) {
        std::uint64_t m = 1;
        const std::uint64_t limit = f.block_rows - s.index[r] % f.block_rows;
        while (r + m < n && m < limit && s.index[r + m] == s.index[r] + m) {
            ++m;
        }
        run(r, m);
        r += m;
    }
}

// Pair d of the n rows of a block: pmj02-1 and sobol-1's even pairs by the gather kernel, pj-1 by
// runs of the index kernel, sobol-1's odd pairs by runs of its odd-pair kernel.
void pair_block(const Kernels& k, const Pmj02Kernels& p, const Frame& f, std::uint32_t d, std::uint64_t n, Scratch& s) {
    const std::size_t stride = 2 * static_cast<std::size_t>(f.n_pairs);
    const Pair& pair = f.pairs[d];
    std::uint32_t* stage = s.stage.data() + 2 * d;
    const Algorithm algorithm = f.request.algorithm;
    if (algorithm == Algorithm::pmj02 || (algorithm == Algorithm::sobol1 && d % 2 == 0)) {
        p.pair_at(pair.key, pair.words.z, pair.words.w != 0, s.index.data(), n, stage, stride);
    } else if (algorithm == Algorithm::sobol1) {
        for_each_run(f, s, n, [&](std::uint64_t r, std::uint64_t m) {
            p.sobol_odd_rows(pair.key, pair.words.z, pair.words.w != 0, s.index[r], m, stage + r * stride, stride);
        });
    } else {
        for_each_run(f, s, n, [&](std::uint64_t r, std::uint64_t m) {
            pj1_run(k, p, pair, s.index.data() + r, m, s, stage + r * stride, stride);
        });
    }
}

// The pairs of the frame's sequence: each pair's padding words and sequence key (sobol-1: a
// domain's words for both its pairs, and each pair's half of the domain's keys).
void pairs_of_frame(std::uint64_t seed, Algorithm algorithm, std::uint32_t n_pairs, Frame& f) {
    for (std::uint32_t d = 0; d < n_pairs; ++d) {
        Pair& pair = f.pairs[d];
        if (algorithm == Algorithm::sobol1) {
            pair.words = padding::pair_of(seed, d - d % 2);
            pair.key = sobol1::sobol1_pair_key(sobol1::sobol1_keys(pair.words.x, pair.words.y), d);
        } else {
            pair.words = padding::pair_of(seed, d);
            pair.key = algorithm == Algorithm::pmj02 ? padding::pmj02_pair_key(pair.words)
                                                     : pj1::pj1_key(pair.words.x, pair.words.y);
        }
    }
}

// The tile's rows [begin, end) into `out` (row r at r * row_bytes).
void frame_rows(const Kernels& k, const Pmj02Kernels& p, const Frame& f, std::uint64_t begin, std::uint64_t end,
                void* out) {
    thread_local Scratch s;
    s.stage.resize(f.block_rows * f.n_pairs * 2);
    s.index.resize(f.block_rows);
    s.shuffled.resize(f.block_rows);
    s.samples.resize(f.block_rows * 2);
    const std::size_t stride = 2 * static_cast<std::size_t>(f.n_pairs);
    for (std::uint64_t row = begin; row < end;) {
        const std::uint64_t n = std::min(end - row, f.block_rows);
        frame_indices(f, row, n, s.index.data());
        for (std::uint32_t d = 0; d < f.n_pairs; ++d) {
            pair_block(k, p, f, d, n, s);
        }
        p.convert(s.stage.data(), static_cast<std::size_t>(n) * stride, f.request.dtype, f.stream,
                  static_cast<unsigned char*>(out) + row * f.row_bytes);
        row += n;
    }
}

}  // namespace

bool generate_frame(const Kernels& k, const Pmj02Kernels& p, ThreadPool& pool, std::uint64_t seed,
                    const FrameRequest& r, void* out) {
    if (r.algorithm != Algorithm::pj1 && r.algorithm != Algorithm::pmj02 && r.algorithm != Algorithm::sobol1) {
        return false;
    }
    const std::uint32_t n_pairs = r.dimensions == 0 ? 1u : r.dimensions;
    Frame f{r,    FrameMap(seed, static_cast<std::uint32_t>(r.width), static_cast<std::uint32_t>(r.height), r.spp),
            {},   n_pairs,
            0,    0,
            false};
    pairs_of_frame(seed, r.algorithm, n_pairs, f);
    f.block_rows = std::max<std::uint64_t>(64, kBlockPairs / ceil_pow2(n_pairs));
    f.row_bytes = static_cast<std::size_t>(n_pairs) * 2 * dtype_size(r.dtype);
    const std::uint64_t rows = r.tile_width * r.tile_height * r.spp;
    f.stream = rows * f.row_bytes >= kStreamBytes;
    const std::uint64_t work = rows * n_pairs;
    if (pool.size() == 1 || work < kParallelPairs) {
        frame_rows(k, p, f, 0, rows, out);
        return true;
    }
    // Chunks of whole staging blocks, a few per thread.
    const std::uint64_t blocks = (rows + f.block_rows - 1) / f.block_rows;
    const std::size_t tasks = static_cast<std::size_t>(std::min<std::uint64_t>(
        std::max<std::uint64_t>(1, work / (kParallelPairs / 2)), pool.size() * kChunksPerThread));
    const auto start = [&](std::size_t t) { return std::min(rows, blocks * t / tasks * f.block_rows); };
    pool.run(tasks, [&](std::size_t t) { frame_rows(k, p, f, start(t), start(t + 1), out); });
    return true;
}

}  // namespace ppj::cpu
