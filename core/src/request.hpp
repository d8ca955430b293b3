// request.hpp - a Request from its fields in one call, for the programs that make many (the
// benchmark and the C++ tests); the one definition of that helper.
#pragma once

#include <cstdint>

#include "ppj/ppj.hpp"

namespace ppj {

// The Request of `count` samples of `algorithm` from index `offset`, with `dimensions` padded
// pairs (0: plain rows), written as `dtype`, by `kernel` (pj-1 without padding only).
inline Request request_of(Algorithm algorithm, std::uint64_t count, std::uint64_t offset = 0,
                          std::uint32_t dimensions = 0, DType dtype = DType::uint32,
                          Kernel kernel = Kernel::automatic) {
    Request r;
    r.algorithm = algorithm;
    r.count = count;
    r.offset = offset;
    r.dimensions = dimensions;
    r.dtype = dtype;
    r.kernel = kernel;
    return r;
}

}  // namespace ppj
