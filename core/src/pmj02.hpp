// pmj02.hpp - the pmj02-1 definition (core/shaders/pmj02.glsl) and the Owen hash it shares with
// the padded dimensions (core/shaders/owen.glsl) for C++, through GLM, like sequence.hpp for pj-1.
//
// ppj/glsl.hpp includes each .glsl file once, into its own namespace (ppj::owen, ppj::pmj02).
#pragma once

#include <cstdint>

#include "ppj/glsl.hpp"
#include "sequence.hpp"

namespace ppj::pmj02 {

// The scramble keys (x, y) of a seed.
inline uvec2 key_of(std::uint64_t seed) {
    return pmj02_key(static_cast<uint>(seed), static_cast<uint>(seed >> 32));
}

}  // namespace ppj::pmj02
