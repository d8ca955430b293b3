// ppj_samples.comp - a user's compute shader with ppj samples made inline, per invocation:
// it includes only the installed definitions (glslangValidator -I <prefix>/include, or
// -I $(python -c 'import ppj; print(ppj.shader_include_dir())')).
//
// Invocation i writes sample offset + i of the sequence (seed, algorithm), pair `pair` of its
// padded output, as raw uint32 (x, y) and as float32 by the dtype rule: the bits ppj.generate
// returns. A renderer would instead call pj1_sample / pmj02_sample where it needs the sample.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "ppj/float.glsl"
#include "ppj/padding.glsl"
#include "ppj/pj1.glsl"
#include "ppj/pmj02.glsl"

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(push_constant) uniform Params {
    uint seed_lo;    // the 64-bit seed, low word
    uint seed_hi;    // high word
    uint offset;     // index of invocation 0
    uint count;      // samples to write
    uint algorithm;  // 0: pj-1, 1: pmj02-1
    uint pair;       // 0: the sequence itself, 1..63: a padded pair
} params;

layout(std430, set = 0, binding = 0) writeonly buffer Raw { uvec2 raw[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Float32 { vec2 f32[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= params.count) {
        return;
    }
    // Per (seed, pair), not per sample: a renderer would compute these once on the host and
    // pass them in (the pair words, and the pmj02-1 key, which costs one Philox block).
    uvec4 pair = ppj_padding_pair(params.seed_lo, params.seed_hi, params.pair);
    uint index = ppj_padding_index(pair, params.offset + i);
    uvec2 xy;
    if (params.algorithm == 0u) {
        xy = pj1_sample(pj1_key(pair.x, pair.y), index);
    } else {
        xy = pmj02_sample(pmj02_key(pair.x, pair.y), index);
    }
    raw[i] = xy;
    f32[i] = ppj_float32(xy);
}
