// methods.hpp - the timed methods of ppj_core_bench: each writes `count` samples of one sequence
// into a buffer (a backend and kernel, the published loop, the inline API, or a memset floor).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "internal.hpp"
#include "options.hpp"

namespace ppj::bench {

// A timed method: run(out, count, seed) writes `count` samples of sequence `seed` into `out`.
struct Method {
    std::string name;
    std::string what;  // one line for the JSON and the README
    std::size_t bytes_per_sample = 0;
    bool available = true;
    bool pj1 = false;              // pj-1 output: must equal cpu-reference's (same dimensions)
    bool pmj02 = false;            // pmj02-1 output: the same
    std::uint32_t dimensions = 0;  // the Request's: 0 (plain rows) or padded pairs per sample
    // The pages of its buffers: huge (2 MiB, as the Python package allocates) or 4 KiB.
    ppj::memory::Pages pages = ppj::memory::Pages::automatic;
    std::string reason;
    std::function<void(void* out, std::uint64_t count, std::uint64_t seed)> run;
};

// The algorithm whose cpu-reference output the method must equal.
ppj::Algorithm algorithm_of(const Method& m);

// The methods o.methods names, in that order (an unavailable one says why in `reason`).
std::vector<Method> make_methods(const Options& o);

}  // namespace ppj::bench
