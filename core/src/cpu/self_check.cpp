// self_check.cpp - the first-use self-check of backend "cpu"'s vector tables.
//
// The first time a process chooses a vector table (best_kernels), the table computes a small
// fixed window of every algorithm (pj-1 prefixes, windows and seed batches; pmj02-1 windows and
// seed batches; padded pairs of both; sobol-1 domains, odd and padded; every dtype; and the gather
// kernel of frames) on one thread, and the bits are compared with the scalar kernels'. A table that
// differs is not used: the next narrower one is checked instead, with a warning on stderr that
// names the table. So a kernel that no test machine could run (an AVX-512 change made on an AVX2
// machine) is still checked on the machine that runs it. It costs under a millisecond, once
// (0.8-0.9 ms for avx2 on a 2-vCPU AMD EPYC, mostly the scalar side).
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cpu_kernels.hpp"
#include "pmj02_kernels.hpp"
#include "thread_pool.hpp"

namespace ppj::cpu {
namespace {

struct Case {
    std::uint64_t count;
    std::uint64_t offset;
    Algorithm algorithm;
    std::uint32_t dimensions;
    std::size_t seeds;
};

// Every path of cpu::generate at sizes of microseconds: the pj-1 prefix (first samples, then the
// level kernel from 4^2 or 4^3 on), a window (its levels and the index kernel), lane batches of
// small requests from the prefix and from an offset, pmj02-1 windows and seed batches, and padded
// pairs of both algorithms, one seed and a batch; sobol-1 with one domain, with an odd last pair,
// and a batch. The offsets end near the top of the index space.
constexpr Case kCases[] = {
    {1100, 0, Algorithm::pj1, 0, 1},
    {300, 1000003, Algorithm::pj1, 0, 1},
    {70, kIndexSpace - 70, Algorithm::pj1, 0, 1},
    {40, 0, Algorithm::pj1, 0, 17},
    {40, 5, Algorithm::pj1, 0, 17},
    {300, 12345, Algorithm::pmj02, 0, 1},
    {30, kIndexSpace - 30, Algorithm::pmj02, 0, 17},
    {24, 77, Algorithm::pj1, 2, 1},
    {200, 77, Algorithm::pmj02, 3, 1},
    {20, 9, Algorithm::pmj02, 3, 17},
    {100, 33, Algorithm::sobol1, 2, 1},
    {60, kIndexSpace - 60, Algorithm::sobol1, 5, 1},
    {20, 9, Algorithm::sobol1, 3, 17},
};

constexpr DType kCheckedDtypes[] = {DType::uint32, DType::float32, DType::float64};

std::vector<unsigned char> run(const Kernels& k, ThreadPool& pool, const Case& c, DType dtype) {
    std::vector<std::uint64_t> seeds(c.seeds);
    for (std::size_t s = 0; s < c.seeds; ++s) {
        // Seeds with high and low words set, and the largest.
        seeds[s] = s == 0 ? ~std::uint64_t{0} : 0x9E3779B97F4A7C15ull * s;
    }
    Request request;
    request.count = c.count;
    request.offset = c.offset;
    request.dtype = dtype;
    request.algorithm = c.algorithm;
    request.dimensions = c.dimensions;
    std::vector<unsigned char> out(output_bytes(request, seeds.size()), 0);
    generate(k, pool, seeds.data(), seeds.size(), request, out.data());
    return out;
}

// The gather kernel of frames (Pmj02Kernels::pair_at, frames.cpp), which cpu::generate does not
// reach: 37 indices over the whole index space, plain and shuffled, against the scalar table's.
bool pair_at_agrees(const Kernels& k) {
    const Pmj02Kernels& wide = pmj02_kernels(k.isa);
    const Pmj02Kernels& scalar = pmj02_kernels(Isa::scalar);
    constexpr std::uint64_t kRows = 37;
    std::uint32_t index[kRows];
    for (std::uint64_t r = 0; r < kRows; ++r) {
        index[r] = static_cast<std::uint32_t>(0x9E3779B9ull * r + (r == kRows - 1 ? 0xFFFFFFFFull : 0));
    }
    for (bool shuffled : {false, true}) {
        std::uint32_t got[2 * kRows] = {};
        std::uint32_t want[2 * kRows] = {};
        wide.pair_at(glm::uvec2(0x9abcdef0u, 0x12345678u), 0x2468ace1u, shuffled, index, kRows, got, 2);
        scalar.pair_at(glm::uvec2(0x9abcdef0u, 0x12345678u), 0x2468ace1u, shuffled, index, kRows, want, 2);
        if (std::memcmp(got, want, sizeof(got)) != 0) {
            return false;
        }
    }
    return true;
}

}  // namespace

bool self_check(const Kernels& k, bool corrupt) {
    ThreadPool one_thread(1);
    const Kernels& scalar = kernels(Isa::scalar);
    for (const Case& c : kCases) {
        for (DType dtype : kCheckedDtypes) {
            std::vector<unsigned char> got = run(k, one_thread, c, dtype);
            if (corrupt) {
                got[got.size() / 2] ^= 1u;
            }
            if (got != run(scalar, one_thread, c, dtype)) {
                return false;
            }
        }
    }
    return pair_at_agrees(k);
}

const Kernels& checked_kernels(Isa widest, const char* corrupt, std::string* warnings) {
    for (int i = static_cast<int>(widest); i > static_cast<int>(Isa::scalar); --i) {
        const Kernels& k = kernels(static_cast<Isa>(i));
        if (!supported(k.isa)) {
            continue;
        }
        const bool corrupted = corrupt != nullptr && std::strcmp(corrupt, k.name) == 0;
        if (self_check(k, corrupted)) {
            return k;
        }
        const std::string pmj02 = pmj02_kernels(k.isa).name;
        const std::string warning = std::string("ppj: the cpu backend's ") + k.name + " kernels (pmj02-1: " + pmj02 +
                                    ") gave other bits than the scalar kernels in their self-check; not using them\n";
        std::fputs(warning.c_str(), stderr);
        if (warnings != nullptr) {
            *warnings += warning;
        }
    }
    return kernels(Isa::scalar);
}

}  // namespace ppj::cpu
