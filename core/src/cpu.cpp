// cpu.cpp - backend "cpu": the same sequence on every core.
//
// Prefixes are made level by level (each level's parents split among the threads of one pool);
// windows that do not start at 0 are made sample by sample from their ancestors. Both use the
// arithmetic of pj1.glsl, so the result equals cpu-reference bit for bit.
#include <algorithm>
#include <cstdint>
#include <fstream>
#include <string>

#include "backends.hpp"
#include "output.hpp"
#include "sequence.hpp"
#include "thread_pool.hpp"

namespace ppj {
namespace {

using pj1::uint;
using pj1::uvec2;

// Below this many samples in one level a single thread is faster than waking the pool.
constexpr std::uint64_t kParallelGrain = 1 << 14;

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

// The children of parents [begin, end) at `level` (n = 4^level), those below count.
void children(uvec2 key, uint level, std::uint64_t n, std::uint64_t begin, std::uint64_t end, std::uint64_t count,
              std::uint32_t* xy) {
    for (std::uint64_t s = begin; s < end; ++s) {
        const uvec2 parent(xy[2 * s], xy[2 * s + 1]);
        const std::uint64_t ids[3] = {n + s, 2 * n + s, 3 * n + s};
        const uint coin = ids[1] < count ? pj1::pj1_coin(key, uint(ids[1])) : 0u;
        for (uint which = 1; which <= 3; ++which) {
            const std::uint64_t i = ids[which - 1];
            if (i >= count) {
                break;
            }
            const uvec2 p = pj1::pj1_child(parent, level, which, coin, pj1::pj1_random(key, uint(i)));
            xy[2 * i] = p.x;
            xy[2 * i + 1] = p.y;
        }
    }
}

void prefix(ThreadPool& pool, uvec2 key, std::uint64_t count, std::uint32_t* xy) {
    if (count == 0) {
        return;
    }
    const uvec2 first = pj1::pj1_first(key);
    xy[0] = first.x;
    xy[1] = first.y;
    uint level = 0;
    for (std::uint64_t n = 1; n < count; n *= 4, ++level) {
        // Parents whose first child is inside the request.
        const std::uint64_t parents = std::min(n, count - n);
        const std::uint64_t tasks = std::max<std::uint64_t>(1, std::min<std::uint64_t>(pool.size() * 4, parents / kParallelGrain));
        pool.run(tasks, [&](std::size_t t) {
            const std::uint64_t begin = parents * t / tasks;
            const std::uint64_t end = parents * (t + 1) / tasks;
            children(key, level, n, begin, end, count, xy);
        });
    }
}

void window(ThreadPool& pool, uvec2 key, std::uint64_t offset, std::uint64_t count, std::uint32_t* xy) {
    const std::uint64_t tasks = std::max<std::uint64_t>(1, std::min<std::uint64_t>(pool.size() * 4, count / kParallelGrain));
    pool.run(tasks, [&](std::size_t t) {
        const std::uint64_t begin = count * t / tasks;
        const std::uint64_t end = count * (t + 1) / tasks;
        for (std::uint64_t i = begin; i < end; ++i) {
            const uvec2 p = pj1::pj1_sample(key, uint(offset + i));
            xy[2 * i] = p.x;
            xy[2 * i + 1] = p.y;
        }
    });
}

class CpuBackend final : public Backend {
  public:
    const char* name() const noexcept override { return "cpu"; }
    std::string device() const override {
        return model_ + " (" + std::to_string(cpu_pool().size()) + " threads)";
    }

    void generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request,
                  void* out) override {
        ThreadPool& pool = cpu_pool();
        const std::size_t values = static_cast<std::size_t>(request.count) * 2;
        auto* raw = static_cast<std::uint32_t*>(out);
        for (std::size_t j = 0; j < seed_count; ++j) {
            const uvec2 key = pj1::key_of(seeds[j]);
            std::uint32_t* xy = raw + j * values;
            if (request.offset == 0 && request.kernel != Kernel::index) {
                prefix(pool, key, request.count, xy);
            } else {
                window(pool, key, request.offset, request.count, xy);
            }
        }
        convert_in_place(out, values * seed_count, request.dtype);
    }

  private:
    std::string model_ = cpu_model();
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend() { return std::make_unique<CpuBackend>(); }

}  // namespace ppj
