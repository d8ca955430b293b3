// pairs.cpp - backend "cpu" for pmj02-1, sobol-1 and padded pairs of any algorithm.
//
// pmj02-1 without padding: the window kernel (pmj02_kernels.hpp) over row ranges, straight
// into the output dtype; one thread below kPmj02ParallelSamples, else the rows in chunks over
// the pool. Many small seeds go in batches instead (pmj02_batch.hpp): the keys of a batch by
// the Philox kernel with seeds in lanes, then the rows of all its seeds end to end.
// Padded pairs: rows in blocks that are aligned in index space (kBlockPairs pairs per block).
// For each block every pair is made as uint32 into a staging block laid out as the output
// (rows of `pairs` pairs), then the block is converted into the output in one pass (many small
// seeds of pmj02-1: in batches, as above):
//   - pmj02-1 pairs by the pair kernel, at their shuffled indices;
//   - sobol-1 pairs likewise, at their domain's shuffled index: an even pair by the pmj02-1 pair
//     kernel with its domain's first two keys, an odd one by the kernel of Sobol' dimensions 2
//     and 3 (sobol_vector.hpp) with the last two; sobol-1 without dimensions is pmj02-1, and
//     with dimensions = 2 (one domain) has a kernel of its own that writes the output directly;
//   - pj-1 pairs from the pj-1 index kernel: the shuffle maps the block's indices, which share
//     their high bits, onto an aligned block of the same size (docs/ALGORITHM.md, "Padded
//     dimensions"), so that block is made in one vectorised run and the pair's samples are
//     gathered from it.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "cpu_kernels.hpp"
#include "output.hpp"
#include "padding.hpp"
#include "pmj02.hpp"
#include "pmj02_kernels.hpp"
#include "ppj/glsl.hpp"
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
// Pairs of keys in a batch of seeds: 48 KiB of key arrays, which stay in the second-level cache.
constexpr std::size_t kBatchPairs = 4096;
// Word 3 of the Philox counters of pmj02_key() (pmj02.glsl, "pmj0") and of ppj_padding_pair()
// (padding.glsl, "pad0").
constexpr std::uint32_t kPmj02Counter = 0x706d6a30u;
constexpr std::uint32_t kPaddingCounter = 0x70616430u;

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

// ---- batches of seeds ----------------------------------------------------------------------

// Per-thread arrays of a batch of n seeds: their words, and the words of pair d of seed j at
// d * n + j (pmj02-1: the scramble keys x, y and the shuffle key; pj-1: pair seed low, high,
// shuffle key). Pair 0 of pj-1 is the seed itself and is not made.
struct Batch {
    std::vector<std::uint32_t> lo;
    std::vector<std::uint32_t> hi;
    std::vector<std::uint32_t> x;
    std::vector<std::uint32_t> y;
    std::vector<std::uint32_t> shuffle;
};

std::size_t batch_seeds(std::uint32_t pairs) {
    return std::max<std::size_t>(1, kBatchPairs / pairs);
}

void batch_words(const Pmj02Kernels& p, const std::uint64_t* seeds, std::size_t n, std::uint32_t pairs,
                 Algorithm algorithm, Batch& b) {
    b.lo.resize(n);
    b.hi.resize(n);
    b.x.resize(n * pairs + kBatchSlack);
    b.y.resize(n * pairs + kBatchSlack);
    b.shuffle.resize(n * pairs + kBatchSlack);
    for (std::size_t j = 0; j < n; ++j) {
        b.lo[j] = static_cast<std::uint32_t>(seeds[j]);
        b.hi[j] = static_cast<std::uint32_t>(seeds[j] >> 32);
    }
    if (algorithm == Algorithm::pmj02) {
        p.philox(b.lo.data(), b.hi.data(), n, 0, kPmj02Counter, b.x.data(), b.y.data(), nullptr);
    }
    for (std::uint32_t d = 1; d < pairs; ++d) {
        std::uint32_t* x = b.x.data() + d * n;
        std::uint32_t* y = b.y.data() + d * n;
        p.philox(b.lo.data(), b.hi.data(), n, d, kPaddingCounter, x, y, b.shuffle.data() + d * n);
        if (algorithm == Algorithm::pmj02) {
            p.philox(x, y, n, 0, kPmj02Counter, x, y, nullptr);  // pmj02_key() of the pair's seed
        }
    }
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
    // Many small seeds: whole seeds per task, in batches.
    split(pool, seed_count, std::max<std::uint64_t>(1, kPmj02ParallelSamples / count), 1,
          [&](std::uint64_t b, std::uint64_t e) {
              thread_local Batch batch;
              for (std::uint64_t j = b; j < e; j += batch_seeds(1)) {
                  const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(batch_seeds(1), e - j));
                  batch_words(p, seeds + j, n, 1, Algorithm::pmj02, batch);
                  p.seeds(batch.x.data(), batch.y.data(), n, request.offset, count, request.dtype, stream,
                          bytes + j * seed_bytes);
              }
          });
}

// ---- sobol-1 with dimensions = 2: one domain, straight into the output ---------------------

void sobol_plain(const Pmj02Kernels& p, ThreadPool& pool, const std::uint64_t* seeds, std::size_t seed_count,
                 const Request& request, void* out) {
    const std::uint64_t count = request.count;
    const std::size_t seed_bytes = static_cast<std::size_t>(count) * 4 * dtype_size(request.dtype);
    const bool stream = seed_bytes * seed_count >= kStreamBytes;
    auto* bytes = static_cast<unsigned char*>(out);
    const auto rows = [&](std::size_t j, std::uint64_t begin, std::uint64_t end) {
        const glm::uvec4 keys =
            sobol1::sobol1_keys(static_cast<std::uint32_t>(seeds[j]), static_cast<std::uint32_t>(seeds[j] >> 32));
        p.sobol_window(keys, request.offset, begin, end, request.dtype, stream, bytes + j * seed_bytes);
    };
    // Two pairs per sample: half the samples of pmj02-1's threshold.
    const std::uint64_t parallel = kPmj02ParallelSamples / 2;
    if (count >= parallel || seed_count == 1) {
        for (std::size_t j = 0; j < seed_count; ++j) {
            split(pool, count, parallel, 64, [&](std::uint64_t b, std::uint64_t e) { rows(j, b, e); });
        }
        return;
    }
    // Many small seeds: whole seeds per task.
    split(pool, seed_count, std::max<std::uint64_t>(1, parallel / count), 1, [&](std::uint64_t b, std::uint64_t e) {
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

using Pairs = std::array<Pair, kMaxDimensions>;

// sobol-1: pair d takes its domain's words (those of pair d - d % 2) and half of its four keys.
void sobol_pairs_of_seed(std::uint64_t seed, std::uint32_t pairs, Pairs& out) {
    for (std::uint32_t d = 0; d < pairs; d += 2) {
        const glm::uvec4 words = padding::pair_of(seed, d);
        const glm::uvec4 keys = sobol1::sobol1_keys(words.x, words.y);
        for (std::uint32_t e = d; e < std::min(d + 2, pairs); ++e) {
            out[e].words = words;
            out[e].key = sobol1::sobol1_pair_key(keys, e);
        }
    }
}

void pairs_of_seed(std::uint64_t seed, std::uint32_t pairs, Algorithm algorithm, Pairs& out) {
    if (algorithm == Algorithm::sobol1) {
        return sobol_pairs_of_seed(seed, pairs, out);
    }
    for (std::uint32_t d = 0; d < pairs; ++d) {
        out[d].words = padding::pair_of(seed, d);
        out[d].key = algorithm == Algorithm::pmj02 ? padding::pmj02_pair_key(out[d].words)
                                                   : pj1::pj1_key(out[d].words.x, out[d].words.y);
    }
}

// The pj-1 pairs of seed j of a batch of n (batch_words).
void pj1_pairs_of_batch(const Batch& b, std::size_t n, std::size_t j, std::uint32_t pairs, Pairs& out) {
    out[0].words = glm::uvec4(b.lo[j], b.hi[j], 0u, 0u);
    out[0].key = pj1::pj1_key(b.lo[j], b.hi[j]);
    for (std::uint32_t d = 1; d < pairs; ++d) {
        const std::size_t at = d * n + j;
        out[d].words = glm::uvec4(b.x[at], b.y[at], b.shuffle[at], 1u);
        out[d].key = pj1::pj1_key(b.x[at], b.y[at]);
    }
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
void padded_rows(const Kernels& k, const Pmj02Kernels& p, const Pairs& pairs, std::uint32_t n_pairs,
                 Algorithm algorithm, const Request& request, std::uint64_t begin, std::uint64_t end, bool stream,
                 void* out) {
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
            if (algorithm == Algorithm::sobol1 && d % 2 == 1) {
                p.sobol_odd_rows(pairs[d].key, pairs[d].words.z, pairs[d].words.w != 0, lo, n, s.stage.data() + 2 * d,
                                 2 * static_cast<std::size_t>(n_pairs));
            } else if (algorithm != Algorithm::pj1) {
                p.pair_rows(pairs[d].key, pairs[d].words.z, pairs[d].words.w != 0, lo, n, s.stage.data() + 2 * d,
                            2 * static_cast<std::size_t>(n_pairs));
            } else {
                pj1_pair_block(k, p, pairs[d], lo, n, n_pairs, d, s);
            }
        }
        p.convert(s.stage.data(), static_cast<std::size_t>(n) * n_pairs * 2, request.dtype, stream,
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
    const bool stream = seed_bytes * seed_count >= kStreamBytes;
    const std::uint64_t work = count * n_pairs;
    if (work >= kPairsParallelSamples || seed_count == 1) {
        Pairs pairs;
        for (std::size_t j = 0; j < seed_count; ++j) {
            pairs_of_seed(seeds[j], n_pairs, request.algorithm, pairs);
            split(pool, count, std::max<std::uint64_t>(1, kPairsParallelSamples / n_pairs), 64,
                  [&](std::uint64_t b, std::uint64_t e) {
                      padded_rows(k, p, pairs, n_pairs, request.algorithm, request, b, e, stream,
                                  bytes + j * seed_bytes);
                  });
        }
        return;
    }
    // Many small seeds, in batches: pmj02-1 by the batch kernel, pj-1 and sobol-1 seed by seed.
    split(pool, seed_count, std::max<std::uint64_t>(1, kPairsParallelSamples / work), 1,
          [&](std::uint64_t b, std::uint64_t e) {
              thread_local Batch batch;
              const std::size_t most = batch_seeds(n_pairs);
              if (request.algorithm == Algorithm::sobol1) {
                  Pairs pairs;
                  for (std::uint64_t j = b; j < e; ++j) {
                      sobol_pairs_of_seed(seeds[j], n_pairs, pairs);
                      padded_rows(k, p, pairs, n_pairs, request.algorithm, request, 0, count, false,
                                  bytes + j * seed_bytes);
                  }
                  return;
              }
              for (std::uint64_t j = b; j < e; j += most) {
                  const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(most, e - j));
                  batch_words(p, seeds + j, n, n_pairs, request.algorithm, batch);
                  if (request.algorithm == Algorithm::pmj02) {
                      p.padded_seeds(batch.x.data(), batch.y.data(), batch.shuffle.data(), n, n, n_pairs,
                                     request.offset, count, request.dtype, stream, bytes + j * seed_bytes);
                      continue;
                  }
                  // Plain stores: a seed's rows are too few for the aligned streamed run to pay.
                  Pairs pairs;
                  for (std::size_t i = 0; i < n; ++i) {
                      pj1_pairs_of_batch(batch, n, i, n_pairs, pairs);
                      padded_rows(k, p, pairs, n_pairs, request.algorithm, request, 0, count, false,
                                  bytes + (j + i) * seed_bytes);
                  }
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
        // Pair 0 is the plain sequence: only pmj02-1 and sobol-1 (whose pair 0 is pmj02-1) come here.
        pmj02_plain(kernels, pool, seeds, seed_count, request, out);
        return;
    }
    if (request.algorithm == Algorithm::sobol1 && pairs_of(request) == 2) {
        sobol_plain(kernels, pool, seeds, seed_count, request, out);
        return;
    }
    padded(pj1_kernels, kernels, pool, seeds, seed_count, request, out);
}

}  // namespace ppj::cpu
