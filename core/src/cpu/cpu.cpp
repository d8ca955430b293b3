// cpu.cpp - backend "cpu": the same sequences, vectorised, on every core.
//
// pmj02-1 and padded pairs go to pairs.cpp. For pj-1, three paths, all with the vector kernels of cpu_vector.hpp
// writing the output dtype directly and with the arithmetic of pj1.glsl, so the result equals cpu-reference bit for
// bit:
//   - a prefix (offset 0): the first few samples by the level loop on scalars (Kernels::first;
//     from their ancestors where there is none), then the level kernel;
//   - a window (offset > 0): the level loop restricted to the window, each child made from its
//     parent where the parent is in the window and from its ancestors where it lies before;
//   - Kernel::index: every sample from its ancestors.
// Work is split over one process-wide pool (thread_pool.hpp):
//   - a request smaller than kParallelSamples runs on the calling thread: no pool, no lock, no
//     allocation;
//   - a batch of many small requests is split across seeds (one seed per vector lane where the
//     requests are at most 64 samples);
//   - a large request is split within each level (the parents of a level in chunks).
#include <algorithm>
#include <cstdint>
#include <string>

#include "backends.hpp"
#include "cpu_kernels.hpp"
#include "cpu_model.hpp"
#include "frames.hpp"
#include "output.hpp"
#include "pmj02_kernels.hpp"
#include "sequence.hpp"
#include "thread_pool.hpp"

namespace ppj {
namespace cpu {
namespace {

using pj1::uvec2;

// The index kernel does about ten times the work per sample of the level kernel, so windows
// are split from a smaller size.
constexpr std::uint64_t kParallelWindowSamples = kParallelSamples / 8;

// Chunks per thread: the machine is shared, so a few chunks each let a free core take over.
constexpr std::size_t kChunksPerThread = 4;

// [0, total) in `tasks` chunks whose starts are multiples of `grain`.
std::uint64_t chunk_start(std::uint64_t total, std::size_t tasks, std::size_t t, std::uint64_t grain) {
    if (t >= tasks) {
        return total;
    }
    const std::uint64_t start = total / grain * t / tasks * grain;
    return std::min(start, total);
}

std::size_t task_count(const ThreadPool& pool, std::uint64_t work, std::uint64_t grain_work) {
    const std::uint64_t by_size = std::max<std::uint64_t>(1, work / grain_work);
    return static_cast<std::size_t>(std::min<std::uint64_t>(by_size, pool.size() * kChunksPerThread));
}

// f(begin, end) over [begin, end): on this thread when there is no pool or the range is below
// `parallel_from`, else in chunks (starts at multiples of `grain` from begin) over the pool.
template <typename F>
void split(ThreadPool* pool, std::uint64_t begin, std::uint64_t end, std::uint64_t parallel_from, std::uint64_t grain,
           const F& f) {
    const std::uint64_t total = end - begin;
    if (pool == nullptr || total < parallel_from) {
        f(begin, end);
        return;
    }
    const std::size_t tasks = task_count(*pool, total, parallel_from / 2);
    pool->run(tasks, [&](std::size_t t) {
        f(begin + chunk_start(total, tasks, t, grain), begin + chunk_start(total, tasks, t + 1, grain));
    });
}

// The prefix [0, count) of one seed: the first samples from their ancestors, then the level
// loop (each level split over the pool when there is one and the level is large).
void prefix(const Kernels& k, ThreadPool* pool, uvec2 key, const Request& request, void* out) {
    const std::uint64_t count = request.count;
    if (k.first != nullptr) {
        k.first(key, std::min(count, k.first_level_samples), request.dtype, out);
    } else {
        k.window(key, 0, 0, std::min(count, k.first_level_samples), request.dtype, out);
    }
    std::uint64_t n = k.first_level_samples;
    const std::uint64_t grain = std::max<std::uint64_t>(64, k.parent_group);
    for (unsigned level = pj1::level_of(n); n < count; n *= 4, ++level) {
        const std::uint64_t parents = std::min(n, count - n);
        // Split by parents; each parent has up to three children.
        split(pool, 0, parents, kParallelSamples / 3, grain, [&](std::uint64_t begin, std::uint64_t end) {
            k.children(key, level, begin, end, count, request.dtype, out);
        });
    }
}

// The window [offset, offset + count), offset > 0, level by level as in the prefix: a child
// whose parent is in the window is made from it (the level kernel), one whose parent lies
// before the window from its ancestors (the index kernel). A window that starts far beyond its
// length is therefore almost all index kernel, one that starts near 0 almost all level kernel.
void window_levels(const Kernels& k, ThreadPool* pool, uvec2 key, const Request& request, void* out) {
    const std::uint64_t origin = request.offset;
    const std::uint64_t end = request.offset + request.count;
    for (unsigned level = 0; level < 16; ++level) {
        const std::uint64_t n = std::uint64_t{1} << (2 * level);
        if (n >= end) {
            break;  // this level's children are at n and beyond
        }
        if (4 * n <= origin) {
            continue;  // all of them before the window
        }
        for (unsigned kind = 1; kind <= 3; ++kind) {
            const std::uint64_t base = kind * n;
            // Parents s whose child base + s is in the window.
            const std::uint64_t lo = origin > base ? std::min(n, origin - base) : 0;
            const std::uint64_t hi = end > base ? std::min(n, end - base) : 0;
            if (lo >= hi) {
                continue;
            }
            const std::uint64_t mid = std::min(std::max(origin, lo), hi);
            if (lo < mid) {
                split(pool, base + lo - origin, base + mid - origin, kParallelWindowSamples, 64,
                      [&](std::uint64_t b, std::uint64_t e) { k.window(key, origin, b, e, request.dtype, out); });
            }
            if (mid < hi) {
                split(pool, mid, hi, kParallelSamples, 64, [&](std::uint64_t b, std::uint64_t e) {
                    k.children_window(key, level, kind, b, e, origin, request.dtype, out);
                });
            }
        }
    }
}

enum class Path { prefix, window_levels, window_index };

Path path_of(const Request& request) {
    if (request.kernel == Kernel::index) {
        return Path::window_index;
    }
    return request.offset == 0 ? Path::prefix : Path::window_levels;
}

// One seed, on this thread (pool = nullptr) or split over the pool.
void one_seed(const Kernels& k, ThreadPool* pool, uvec2 key, const Request& request, void* out) {
    if (request.count == 0) {
        return;
    }
    switch (path_of(request)) {
        case Path::prefix:
            return prefix(k, pool, key, request, out);
        case Path::window_levels:
            return window_levels(k, pool, key, request, out);
        case Path::window_index:
            return split(pool, 0, request.count, kParallelWindowSamples, 64, [&](std::uint64_t b, std::uint64_t e) {
                k.window(key, request.offset, b, e, request.dtype, out);
            });
    }
}

}  // namespace

void generate(const Kernels& k, ThreadPool& pool, const std::uint64_t* seeds, std::size_t seed_count,
              const Request& request, void* out) {
    if (request.algorithm != Algorithm::pj1 || pairs_of(request) > 1) {
        return generate_pairs(k, pmj02_kernels(k.isa), pool, seeds, seed_count, request, out);
    }
    const bool windowed = path_of(request) != Path::prefix;
    const std::uint64_t count = request.count;
    const std::size_t seed_bytes = static_cast<std::size_t>(count) * 2 * dtype_size(request.dtype);
    const std::uint64_t grain = windowed ? kParallelWindowSamples : kParallelSamples;
    const std::uint64_t total = count * seed_count;  // fits: the output fits in memory
    auto* bytes = static_cast<unsigned char*>(out);
    // Seeds [begin, end) on this thread: groups of seed_lanes seeds in the vector lanes where the
    // requests are small, the rest one at a time.
    auto seed_range = [&](std::size_t begin, std::size_t end) {
        std::size_t j = begin;
        if (k.seeds != nullptr && count <= k.seeds_max_count) {
            for (; j + k.seed_lanes <= end; j += k.seed_lanes) {
                k.seeds(seeds + j, count, request.offset, windowed, request.dtype, bytes + j * seed_bytes);
            }
        }
        for (; j < end; ++j) {
            one_seed(k, nullptr, pj1::key_of(seeds[j]), request, bytes + j * seed_bytes);
        }
    };
    if (pool.size() == 1 || total < grain) {
        seed_range(0, seed_count);
        return;
    }
    if (count < grain) {
        // Many small requests: whole seeds (whole lane groups) per task.
        const std::size_t tasks = task_count(pool, total, grain / 2);
        const std::uint64_t group = std::max<std::uint64_t>(1, k.seed_lanes);
        pool.run(tasks, [&](std::size_t t) {
            seed_range(static_cast<std::size_t>(chunk_start(seed_count, tasks, t, group)),
                       static_cast<std::size_t>(chunk_start(seed_count, tasks, t + 1, group)));
        });
        return;
    }
    for (std::size_t j = 0; j < seed_count; ++j) {
        one_seed(k, &pool, pj1::key_of(seeds[j]), request, bytes + j * seed_bytes);
    }
}

}  // namespace cpu

namespace {

class CpuBackend final : public Backend {
  public:
    const char* name() const noexcept override { return "cpu"; }
    std::string device() const override {
        const cpu::Kernels& k = cpu::best_kernels();
        const std::string pmj02 = cpu::pmj02_kernels(k.isa).name;
        return model_ + " (" + std::to_string(cpu_pool().size()) + " threads, " + k.name +
               (pmj02 == k.name ? "" : ", pmj02-1 " + pmj02) + ")";
    }

    void generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) override {
        cpu::generate(cpu::best_kernels(), cpu_pool(), seeds, seed_count, request, out);
    }

    void generate_frame(std::uint64_t seed, const FrameRequest& request, void* out) override {
        const cpu::Kernels& k = cpu::best_kernels();
        if (!cpu::generate_frame(k, cpu::pmj02_kernels(k.isa), cpu_pool(), seed, request, out)) {
            Backend::generate_frame(seed, request, out);
        }
    }

  private:
    std::string model_ = cpu_model();
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend() {
    return std::make_unique<CpuBackend>();
}

}  // namespace ppj
