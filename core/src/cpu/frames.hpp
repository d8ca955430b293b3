// frames.hpp - backend "cpu" for frames (frames.cpp).
#pragma once

#include <cstdint>

#include "cpu_kernels.hpp"
#include "pmj02_kernels.hpp"
#include "ppj/frame.hpp"

namespace ppj::cpu {

// The tile of the frame of `seed` into `out` (validated, sized), with the given kernels and pool
// (the tests run every instruction set and thread count). Returns false, writing nothing, for an
// algorithm without a path here; the caller then uses Backend::generate_frame (the definition).
bool generate_frame(const Kernels& pj1_kernels, const Pmj02Kernels& kernels, ThreadPool& pool, std::uint64_t seed,
                    const FrameRequest& request, void* out);

}  // namespace ppj::cpu
