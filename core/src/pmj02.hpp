// pmj02.hpp - the pmj02-1 definition (core/shaders/pmj02.glsl) and the Owen hash it shares with
// the padded dimensions (core/shaders/owen.glsl) for C++, through GLM, like sequence.hpp for pj-1.
//
// Each .glsl file is included once, into its own namespace; a file's own #include lines for the
// files it builds on are then skipped by their guards, and using-declarations stand in for them.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>
#include <glm/integer.hpp>

#include "sequence.hpp"

namespace ppj::owen {

using glm::bitfieldReverse;
using glm::uint;

#define PPJ_FN inline
#include "owen.glsl"
#undef PPJ_FN

}  // namespace ppj::owen

namespace ppj::pmj02 {

using glm::bitfieldReverse;
using glm::uint;
using glm::uvec2;
using glm::uvec4;
using owen::ppj_owen_hash;
using pj1::pj1_philox4x32_10;

#define PPJ_FN inline
#include "pmj02.glsl"
#undef PPJ_FN

// The scramble keys (x, y) of a seed.
inline uvec2 key_of(std::uint64_t seed) {
    return pmj02_key(static_cast<uint>(seed), static_cast<uint>(seed >> 32));
}

}  // namespace ppj::pmj02
