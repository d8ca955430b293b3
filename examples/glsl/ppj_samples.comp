// ppj_samples.comp - a user's compute shader with ppj samples made inline, per invocation:
// it includes only the installed definitions (glslangValidator -I <prefix>/include, or
// -I $(python -c 'import ppj; print(ppj.shader_include_dir())')).
//
// Invocation i writes sample offset + i of the sequence (seed, algorithm), pair `pair` of its
// padded output, as raw uint32 (x, y) and as float32 by the dtype rule: the bits ppj.generate
// returns. A renderer would instead call pj1_sample / pmj02_sample / sobol1_sample where it needs
// the sample.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "ppj/float.glsl"
#include "ppj/padding.glsl"
#include "ppj/pj1.glsl"
#include "ppj/pmj02.glsl"
#include "ppj/sobol.glsl"

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(push_constant) uniform Params {
    uint seed_lo;    // the 64-bit seed, low word
    uint seed_hi;    // high word
    uint offset;     // index of invocation 0
    uint count;      // samples to write
    uint algorithm;  // 0: pj-1, 1: pmj02-1, 2: sobol-1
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
    // sobol-1: pairs 2k and 2k + 1 share the words and the index of their domain (padded pair 2k)
    // and take two of its four keys each.
    uvec4 pair = (params.algorithm == 2u) ? sobol1_domain(params.seed_lo, params.seed_hi, params.pair)
                                          : ppj_padding_pair(params.seed_lo, params.seed_hi, params.pair);
    uint index = ppj_padding_index(pair, params.offset + i);
    uvec2 xy;
    if (params.algorithm == 0u) {
        xy = pj1_sample(pj1_key(pair.x, pair.y), index);
    } else if (params.algorithm == 1u) {
        xy = pmj02_sample(pmj02_key(pair.x, pair.y), index);
    } else {
        xy = sobol1_sample(sobol1_pair_key(sobol1_keys(pair.x, pair.y), params.pair), params.pair, index);
    }
    raw[i] = xy;
    f32[i] = ppj_float32(xy);
}
