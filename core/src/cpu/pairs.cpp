// pairs.cpp - backend "cpu" for pmj02-1 and for padded pairs of any algorithm.
//
// pmj02-1 without padding: the window kernel (pmj02_kernels.hpp) over row ranges, straight
// into the output dtype; one thread below kPmj02ParallelSamples, else the rows (or, for many
// small seeds, the seeds) in chunks over the pool.
// Padded pairs: rows in blocks that are aligned in index space (kBlockPairs pairs per block).
// For each block every pair is made as uint32 into a staging block laid out as the output
// (rows of `pairs` pairs), then the block is converted into the output in one pass:
//   - pmj02-1 pairs by the pair kernel, at their shuffled indices;
//   - pj-1 pairs from the pj-1 index kernel: the shuffle maps the block's indices, which share
//     their high bits, onto an aligned block of the same size (docs/ALGORITHM.md, "Padded
//     dimensions"), so that block is made in one vectorised run and the pair's samples are
//     gathered from it.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "cpu_kernels.hpp"
#include "output.hpp"
#include "padding.hpp"
#include "pmj02.hpp"
#include "pmj02_kernels.hpp"
#include "thread_pool.hpp"

namespace ppj::cpu {
namespace {

// Below this many samples of pmj02-1 one thread does the work: about 15 us of it on one core
// of the development machine (as kParallelSamples of the pj-1 level kernel).
constexpr std::uint64_t kPmj02ParallelSamples = std::uint64_t{1} << 14;
// The same for padded pairs (count x pairs); a pj-1 pair costs the index kernel.
constexpr std::uint64_t kPairsParallelSamples = std::uint64_t{1} << 12;
// Pairs in a staging block: 32 KiB of uint32, which stays in the first-level cache.
constexpr std::uint64_t kBlockPairs = 4096;
// Outputs from this size on are written with non-temporal stores (as the pj-1 levels are).
constexpr std::uint64_t kStreamBytes = std::uint64_t{1} << 22;
constexpr std::size_t kChunksPerThread = 4;

// The smallest power of two >= v (v >= 1).
std::uint64_t ceil_pow2(std::uint64_t v) {
    std::uint64_t p = 1;
    while (p < v) {
        p <<= 1;
    }
    return p;
}

// f(begin, end) for the chunks [begin, end) of [0, total) (starts at multiples of grain) over
// the pool, or f(0, total) on this thread below `parallel_from`.
template <typename F>
void split(ThreadPool& pool, std::uint64_t total, std::uint64_t parallel_from, std::uint64_t grain, const F& f) {
    if (pool.size() == 1 || total < parallel_from) {
        f(std::uint64_t{0}, total);
        return;
    }
    const std::uint64_t by_size = std::max<std::uint64_t>(1, total / std::max<std::uint64_t>(1, parallel_from / 2));
    const std::size_t tasks =
        static_cast<std::size_t>(std::min<std::uint64_t>(by_size, pool.size() * kChunksPerThread));
    const auto start = [&](std::size_t t) {
        return t >= tasks ? total : std::min(total, total / grain * t / tasks * grain);
    };
    pool.run(tasks, [&](std::size_t t) { f(start(t), start(t + 1)); });
}

// ---- pmj02-1 -----------------------------------------------------------------------------

void pmj02_plain(const Pmj02Kernels& p, ThreadPool& pool, const std::uint64_t* seeds, std::size_t seed_count,
                 const Request& request, void* out) {
    const std::uint64_t count = request.count;
    const std::size_t seed_bytes = static_cast<std::size_t>(count) * 2 * dtype_size(request.dtype);
    const bool stream = seed_bytes * seed_count >= kStreamBytes;
    auto* bytes = static_cast<unsigned char*>(out);
    const auto rows = [&](std::size_t j, std::uint64_t begin, std::uint64_t end) {
        p.window(pmj02::key_of(seeds[j]), request.offset, begin, end, request.dtype, stream, bytes + j * seed_bytes);
    };
    if (count >= kPmj02ParallelSamples || seed_count == 1) {
        for (std::size_t j = 0; j < seed_count; ++j) {
            split(pool, count, kPmj02ParallelSamples, 64, [&](std::uint64_t b, std::uint64_t e) { rows(j, b, e); });
        }
        return;
    }
    // Many small seeds: whole seeds per task.
    split(pool, seed_count, std::max<std::uint64_t>(1, kPmj02ParallelSamples / count), 1,
          [&](std::uint64_t b, std::uint64_t e) {
              for (std::uint64_t j = b; j < e; ++j) {
                  rows(static_cast<std::size_t>(j), 0, count);
              }
          });
}

// ---- padded pairs ------------------------------------------------------------------------

struct Pair {
    glm::uvec4 words;  // ppj_padding_pair(): pair seed, shuffle key, shuffled
    glm::uvec2 key;    // the pair's sequence key (pj-1: the pair seed; pmj02-1: its scramble keys)
};

std::vector<Pair> pairs_of_seed(std::uint64_t seed, std::uint32_t pairs, Algorithm algorithm) {
    std::vector<Pair> out(pairs);
    for (std::uint32_t d = 0; d < pairs; ++d) {
        out[d].words = padding::pair_of(seed, d);
        out[d].key = algorithm == Algorithm::pmj02 ? padding::pmj02_pair_key(out[d].words)
                                                   : pj1::pj1_key(out[d].words.x, out[d].words.y);
    }
    return out;
}

// Per-thread buffers of a block: the staging rows, and for pj-1 pairs the shuffled indices and
// the aligned block of samples they are gathered from.
struct Scratch {
    std::vector<std::uint32_t> stage;
    std::vector<std::uint32_t> index;
    std::vector<std::uint32_t> samples;
};

// Pair d (a pj-1 pair) of the samples [lo, lo + n), which lie in one aligned block of indices,
// into stage[(r * pairs + d) * 2 ..].
void pj1_pair_block(const Kernels& k, const Pmj02Kernels& p, const Pair& pair, std::uint64_t lo, std::uint64_t n,
                    std::uint32_t pairs, std::uint32_t d, Scratch& s) {
    std::uint32_t* stage = s.stage.data() + 2 * d;
    const std::size_t stride = 2 * static_cast<std::size_t>(pairs);
    if (pair.words.w == 0) {
        k.window(pair.key, lo, 0, n, DType::uint32, s.samples.data());
        for (std::uint64_t r = 0; r < n; ++r) {
            stage[r * stride] = s.samples[2 * r];
            stage[r * stride + 1] = s.samples[2 * r + 1];
        }
        return;
    }
    // The smallest aligned block of indices holding [lo, lo + n); the shuffle maps it onto the
    // aligned block of the same size that holds its image.
    const std::uint64_t size = ceil_pow2((lo ^ (lo + n - 1)) + 1);
    p.scrambled(pair.words.z, lo, n, s.index.data());
    const std::uint64_t base = s.index[0] & ~(size - 1);
    k.window(pair.key, base, 0, size, DType::uint32, s.samples.data());
    for (std::uint64_t r = 0; r < n; ++r) {
        const std::uint64_t at = 2 * (s.index[r] - base);
        stage[r * stride] = s.samples[at];
        stage[r * stride + 1] = s.samples[at + 1];
    }
}

// Rows [begin, end) of one seed (row r: sample offset + r, `pairs` pairs) into `out` as dtype.
void padded_rows(const Kernels& k, const Pmj02Kernels& p, const std::vector<Pair>& pairs, Algorithm algorithm,
                 const Request& request, std::uint64_t begin, std::uint64_t end, void* out) {
    const std::uint32_t n_pairs = static_cast<std::uint32_t>(pairs.size());
    const std::uint64_t block = std::max<std::uint64_t>(64, kBlockPairs / ceil_pow2(n_pairs));
    thread_local Scratch s;
    s.stage.resize(block * n_pairs * 2);
    s.index.resize(block);
    s.samples.resize(block * 2);
    const std::size_t row_bytes = static_cast<std::size_t>(n_pairs) * 2 * dtype_size(request.dtype);
    for (std::uint64_t r = begin; r < end;) {
        const std::uint64_t lo = request.offset + r;
        const std::uint64_t n = std::min(end - r, block - lo % block);  // up to the next multiple of block
        for (std::uint32_t d = 0; d < n_pairs; ++d) {
            if (algorithm == Algorithm::pmj02) {
                p.pair_rows(pairs[d].key, pairs[d].words.z, pairs[d].words.w != 0, lo, n, s.stage.data() + 2 * d,
                            2 * static_cast<std::size_t>(n_pairs));
            } else {
                pj1_pair_block(k, p, pairs[d], lo, n, n_pairs, d, s);
            }
        }
        convert(s.stage.data(), static_cast<std::size_t>(n) * n_pairs * 2, request.dtype,
                static_cast<unsigned char*>(out) + r * row_bytes);
        r += n;
    }
}

void padded(const Kernels& k, const Pmj02Kernels& p, ThreadPool& pool, const std::uint64_t* seeds,
            std::size_t seed_count, const Request& request, void* out) {
    const std::uint64_t count = request.count;
    const std::uint32_t n_pairs = pairs_of(request);
    const std::size_t seed_bytes = static_cast<std::size_t>(count) * n_pairs * 2 * dtype_size(request.dtype);
    auto* bytes = static_cast<unsigned char*>(out);
    const std::uint64_t work = count * n_pairs;
    if (work >= kPairsParallelSamples || seed_count == 1) {
        for (std::size_t j = 0; j < seed_count; ++j) {
            const std::vector<Pair> pairs = pairs_of_seed(seeds[j], n_pairs, request.algorithm);
            split(pool, count, std::max<std::uint64_t>(1, kPairsParallelSamples / n_pairs), 64,
                  [&](std::uint64_t b, std::uint64_t e) {
                      padded_rows(k, p, pairs, request.algorithm, request, b, e, bytes + j * seed_bytes);
                  });
        }
        return;
    }
    split(pool, seed_count, std::max<std::uint64_t>(1, kPairsParallelSamples / work), 1,
          [&](std::uint64_t b, std::uint64_t e) {
              for (std::uint64_t j = b; j < e; ++j) {
                  const std::vector<Pair> pairs = pairs_of_seed(seeds[j], n_pairs, request.algorithm);
                  padded_rows(k, p, pairs, request.algorithm, request, 0, count, bytes + j * seed_bytes);
              }
          });
}

}  // namespace

void generate_pairs(const Kernels& pj1_kernels, const Pmj02Kernels& kernels, ThreadPool& pool,
                    const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) {
    if (request.count == 0 || seed_count == 0) {
        return;
    }
    if (pairs_of(request) == 1) {
        // Pair 0 is the plain sequence: only pmj02-1 comes here.
        pmj02_plain(kernels, pool, seeds, seed_count, request, out);
        return;
    }
    padded(pj1_kernels, kernels, pool, seeds, seed_count, request, out);
}

}  // namespace ppj::cpu
