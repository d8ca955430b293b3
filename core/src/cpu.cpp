// cpu.cpp - backend "cpu": the same sequence, vectorised, on every core.
//
// Prefixes are made level by level with the vector level kernel (cpu_vector.hpp); windows that
// do not start at 0 (and Kernel::index) with the vector index kernel. Both write the output
// dtype directly and use the arithmetic of pj1.glsl, so the result equals cpu-reference bit for
// bit. Work is split over one process-wide pool (thread_pool.hpp):
//   - a request smaller than kParallelSamples runs on the calling thread: no pool, no lock, no
//     allocation;
//   - a batch of many small requests is split across seeds;
//   - a large request is split within each level (the parents of a level in chunks) or, for a
//     window, across rows.
#include <algorithm>
#include <cstdint>
#include <fstream>
#include <string>

#include "backends.hpp"
#include "cpu_kernels.hpp"
#include "output.hpp"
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

// The samples below the first level that the level kernel vectorises, with the index kernel;
// returns the first N of the level loop.
std::uint64_t first_samples(const Kernels& k, uvec2 key, std::uint64_t count, DType dtype, void* out) {
    k.window(key, 0, 0, std::min(count, k.first_level_samples), dtype, out);
    return k.first_level_samples;
}

// Samples [offset, offset + count) of one seed on this thread.
void one_seed(const Kernels& k, uvec2 key, const Request& request, bool windowed, void* out) {
    if (request.count == 0) {
        return;
    }
    if (windowed) {
        k.window(key, request.offset, 0, request.count, request.dtype, out);
        return;
    }
    std::uint64_t n = first_samples(k, key, request.count, request.dtype, out);
    for (unsigned level = pj1::level_of(n); n < request.count; n *= 4, ++level) {
        k.children(key, level, 0, n, request.count, request.dtype, out);
    }
}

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

// One large request of one seed, split over the pool.
void one_seed_parallel(const Kernels& k, ThreadPool& pool, uvec2 key, const Request& request, bool windowed,
                       void* out) {
    const std::uint64_t count = request.count;
    if (windowed) {
        const std::size_t tasks = task_count(pool, count, kParallelWindowSamples / 2);
        pool.run(tasks, [&](std::size_t t) {
            k.window(key, request.offset, chunk_start(count, tasks, t, 64), chunk_start(count, tasks, t + 1, 64),
                     request.dtype, out);
        });
        return;
    }
    std::uint64_t n = first_samples(k, key, count, request.dtype, out);
    for (unsigned level = pj1::level_of(n); n < count; n *= 4, ++level) {
        const std::uint64_t parents = std::min(n, count - n);
        const std::uint64_t children = std::min(3 * n, count - n);
        if (children < kParallelSamples) {
            k.children(key, level, 0, parents, count, request.dtype, out);
            continue;
        }
        const std::size_t tasks = task_count(pool, children, kParallelSamples / 2);
        const std::uint64_t grain = std::max<std::uint64_t>(64, k.parent_group);
        pool.run(tasks, [&](std::size_t t) {
            k.children(key, level, chunk_start(parents, tasks, t, grain), chunk_start(parents, tasks, t + 1, grain),
                       count, request.dtype, out);
        });
    }
}

}  // namespace

void generate(const Kernels& k, ThreadPool& pool, const std::uint64_t* seeds, std::size_t seed_count,
              const Request& request, void* out) {
    const bool windowed = request.offset != 0 || request.kernel == Kernel::index;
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
            one_seed(k, pj1::key_of(seeds[j]), request, windowed, bytes + j * seed_bytes);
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
        one_seed_parallel(k, pool, pj1::key_of(seeds[j]), request, windowed, bytes + j * seed_bytes);
    }
}

}  // namespace cpu

namespace {

std::string cpu_model() {
    std::ifstream cpuinfo("/proc/cpuinfo");
    std::string line;
    while (std::getline(cpuinfo, line)) {
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) {
                return line.substr(line.find_first_not_of(' ', colon + 1));
            }
        }
    }
    return "CPU";
}

class CpuBackend final : public Backend {
  public:
    const char* name() const noexcept override { return "cpu"; }
    std::string device() const override {
        return model_ + " (" + std::to_string(cpu_pool().size()) + " threads, " + cpu::best_kernels().name + ")";
    }

    void generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request,
                  void* out) override {
        cpu::generate(cpu::best_kernels(), cpu_pool(), seeds, seed_count, request, out);
    }

  private:
    std::string model_ = cpu_model();
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend() { return std::make_unique<CpuBackend>(); }

}  // namespace ppj
