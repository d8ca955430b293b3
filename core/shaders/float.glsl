// float.glsl - a sample's uint32 fixed-point coordinates as floating point, by the same rules as
// every ppj output (docs/ALGORITHM.md, "Output dtypes"):
//   float32 = (u >> 8) * 2^-24: the top 24 bits, exact in a float, never 1.0, and as stratified
//             as the raw coordinates (rounding u * 2^-32 to nearest would reach 1.0);
//   float64 = u * 2^-32: exact.
//
// The common subset of GLSL 4.50 and C++ with GLM, like pj1.glsl; includable on its own
// (PPJ_FN defaults to nothing). Both constants are powers of two, exact as a float literal in
// GLSL and as a float or double literal in C++. A shader that never calls ppj_float64 needs no
// float64 support (uncalled functions are not compiled into SPIR-V).

#ifndef PPJ_FLOAT_GLSL
#define PPJ_FLOAT_GLSL

#ifndef PPJ_FN
#define PPJ_FN
#endif

PPJ_FN float ppj_float32(uint u) { return float(u >> 8u) * 5.9604644775390625e-8f; }

PPJ_FN vec2 ppj_float32(uvec2 u) { return vec2(u >> 8u) * 5.9604644775390625e-8f; }

PPJ_FN double ppj_float64(uint u) { return double(u) * 2.3283064365386962890625e-10; }

PPJ_FN dvec2 ppj_float64(uvec2 u) { return dvec2(u) * 2.3283064365386962890625e-10; }

#endif  // PPJ_FLOAT_GLSL
