// glsl.hpp - the shader definitions (pj1.glsl, owen.glsl, pmj02.glsl, padding.glsl, sobol.glsl, frame.glsl,
// float.glsl, installed beside this header) compiled as C++.
//
// Each .glsl file is written in the common subset of GLSL 4.50 and C++ with GLM, which mirrors
// GLSL's names, so C++ and shaders compile the same text: every hash is defined once. This
// header includes each file once per translation unit, into its own namespace, under the same
// function names a shader uses (ppj::pj1::pj1_sample is a shader's pj1_sample). A file's own
// #include lines for the files it builds on are then skipped by their guards, and
// using-declarations stand in for them: include a .glsl file from C++ only through here.
#pragma once

#include <glm/glm.hpp>
#include <glm/integer.hpp>

#define PPJ_FN inline

// pj-1: Philox4x32-10, the sequence's random words, one sample from its ancestors.
namespace ppj::pj1 {
using glm::uint;
using glm::umulExtended;
using glm::uvec2;
using glm::uvec4;
#include "pj1.glsl"
}  // namespace ppj::pj1

// The Owen scramble as a hash, shared by pmj02-1 and the padded pairs.
namespace ppj::owen {
using glm::bitfieldReverse;
using glm::uint;
#include "owen.glsl"
}  // namespace ppj::owen

// pmj02-1: Owen-scrambled Sobol' dimensions 0 and 1.
namespace ppj::pmj02 {
using glm::bitfieldReverse;
using glm::uint;
using glm::uvec2;
using glm::uvec4;
using owen::ppj_owen_hash;
using pj1::pj1_philox4x32_10;
#include "pmj02.glsl"
}  // namespace ppj::pmj02

// Padded pairs: pair d of a sample of any sequence.
namespace ppj::padding {
using glm::uint;
using glm::uvec2;
using glm::uvec4;
using owen::ppj_owen_scramble;
using pj1::pj1_philox4x32_10;
#include "padding.glsl"
}  // namespace ppj::padding

// sobol-1: Owen-scrambled Sobol' dimensions 0..3 in four-dimensional domains of two pairs.
namespace ppj::sobol1 {
using glm::bitfieldReverse;
using glm::uint;
using glm::uvec2;
using glm::uvec4;
using owen::ppj_owen_hash;
using padding::ppj_padding_index;
using padding::ppj_padding_pair;
using pj1::pj1_philox4x32_10;
using pmj02::pmj02_sample;
#include "sobol.glsl"
}  // namespace ppj::sobol1

// Frames: the index map from a pixel's samples to its frame's sequence.
namespace ppj::frame {
using glm::bitfieldReverse;
using glm::uint;
using glm::uvec2;
using glm::uvec4;
using owen::ppj_owen_hash;
using owen::ppj_owen_scramble;
using pj1::pj1_philox4x32_10;
#include "frame.glsl"
}  // namespace ppj::frame

// uint32 coordinates as float32 and float64, by the output dtypes' rules.
namespace ppj::floats {
using glm::dvec2;
using glm::uint;
using glm::uvec2;
using glm::vec2;
#include "float.glsl"
}  // namespace ppj::floats

#undef PPJ_FN
