// reference.cpp - backend "cpu-reference": the published progressive jittered loop, and the
// readable loops of pmj02-1 and of padded dimensions (reference_pmj02.hpp).
//
// Christensen, Kensler and Kilpatrick (2018) build the sequence level by level: sample 0
// anywhere, then for N = 1, 4, 16, ... and each old sample s, the samples N+s, 2N+s and 3N+s
// in the three other sub-quadrants of s's cell. This file follows that loop in that order, with
// the integer arithmetic and the random numbers of pj1.glsl. pmj02-1 is Sobol' from its direction
// numbers, Owen-scrambled; a padded pair is its sequence read at its shuffled index; sobol-1 is
// Sobol' dimensions 0..3 from their direction numbers, in domains of two pairs (reference_sobol.hpp). It is all
// written to be read, not to be fast: every other backend is tested equal to it bit for bit.
#include <algorithm>
#include <cstdint>
#include <string>

#include "backends.hpp"
#include "output.hpp"
#include "reference_pmj02.hpp"
#include "reference_sobol.hpp"
#include "sequence.hpp"

namespace ppj {
namespace {

using pj1::uint;
using pj1::uvec2;

// Samples [0, count) of one sequence into xy (x0, y0, x1, y1, ...).
void published_loop(uvec2 key, std::uint64_t count, std::uint32_t* xy) {
    if (count == 0) {
        return;
    }
    auto store = [xy](std::uint64_t i, uvec2 p) {
        xy[2 * i] = p.x;
        xy[2 * i + 1] = p.y;
    };
    auto load = [xy](std::uint64_t s) { return uvec2(xy[2 * s], xy[2 * s + 1]); };

    store(0, pj1::pj1_first(key));
    uint level = 0;
    for (std::uint64_t n = 1; n < count; n *= 4, ++level) {
        for (std::uint64_t s = 0; s < n; ++s) {
            const uvec2 parent = load(s);
            const std::uint64_t diagonal = n + s;
            const std::uint64_t first = 2 * n + s;
            const std::uint64_t last = 3 * n + s;
            // Only what was asked: the last level may be cut short.
            if (diagonal < count) {
                store(diagonal, pj1::pj1_child(parent, level, 1, 0, pj1::pj1_random(key, uint(diagonal))));
            }
            if (first < count) {
                const uint coin = pj1::pj1_coin(key, uint(first));
                store(first, pj1::pj1_child(parent, level, 2, coin, pj1::pj1_random(key, uint(first))));
                if (last < count) {
                    store(last, pj1::pj1_child(parent, level, 3, coin, pj1::pj1_random(key, uint(last))));
                }
            }
        }
    }
}

class ReferenceBackend final : public Backend {
  public:
    const char* name() const noexcept override { return "cpu-reference"; }
    std::string device() const override { return "CPU, one thread"; }

    void generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) override {
        const std::uint32_t pairs = pairs_of(request);
        const std::size_t values = static_cast<std::size_t>(request.count) * pairs * 2;
        auto* raw = static_cast<std::uint32_t*>(out);
        for (std::size_t j = 0; j < seed_count; ++j) {
            const uvec2 key = pj1::key_of(seeds[j]);
            std::uint32_t* xy = raw + j * values;
            if (request.algorithm == Algorithm::sobol1) {
                reference::sobol_window(seeds[j], request.offset, request.count, pairs, xy);
            } else if (pairs > 1) {
                reference::padded_window(request.algorithm == Algorithm::pmj02, seeds[j], request.offset, request.count,
                                         pairs, xy);
            } else if (request.algorithm == Algorithm::pmj02) {
                reference::pmj02_window(seeds[j], request.offset, request.count, xy);
            } else if (request.offset == 0 && request.kernel != Kernel::index) {
                published_loop(key, request.count, xy);
            } else {
                // A window: each sample from its ancestors, the same definition in index form.
                for (std::uint64_t i = 0; i < request.count; ++i) {
                    const uvec2 p = pj1::pj1_sample(key, uint(request.offset + i));
                    xy[2 * i] = p.x;
                    xy[2 * i + 1] = p.y;
                }
            }
        }
        convert_in_place(out, values * seed_count, request.dtype);
    }
};

}  // namespace

std::unique_ptr<Backend> make_reference_backend() {
    return std::make_unique<ReferenceBackend>();
}

}  // namespace ppj
