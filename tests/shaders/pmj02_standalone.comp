// pmj02_standalone.comp - core/shaders/pmj02.glsl and padding.glsl included with nothing else
// defined, as a public shader include is used: compiled by glslangValidator in ctest
// (pmj02.Shader.IncludesCompileOnTheirOwn). Pair `pair` of pmj02-1 and pj-1 for one index each.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "padding.glsl"
#include "pmj02.glsl"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = 0) writeonly buffer Out { uvec4 xy[]; };

layout(push_constant) uniform Request {
    uvec2 seed;
    uint pair;
    uint first_index;
} request;

void main() {
    uint index = request.first_index + gl_GlobalInvocationID.x;
    uvec4 pair_words = ppj_padding_pair(request.seed.x, request.seed.y, request.pair);
    uint shuffled = ppj_padding_index(pair_words, index);
    uvec2 pmj02 = pmj02_sample(pmj02_key(pair_words.x, pair_words.y), shuffled);
    uvec2 pj1 = pj1_sample(pj1_key(pair_words.x, pair_words.y), shuffled);
    xy[gl_GlobalInvocationID.x] = uvec4(pmj02, pj1);
}
