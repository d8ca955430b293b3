// ppj_jitter.frag - a user's fragment shader with ppj samples inline: each pixel is its own
// pmj02-1 sequence (seed = pixel), and its first `samples` points average a procedural image
// (a disk) over the pixel's area: antialiasing with a (0,2)-sequence per pixel.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "ppj/float.glsl"
#include "ppj/pmj02.glsl"

layout(push_constant) uniform Params {
    uint samples;   // points per pixel
    uint frame;     // the seed's high word: a new frame, a new sequence per pixel
    float radius;   // the disk's radius in pixels
    vec2 center;    // the disk's center in pixels
} params;

layout(location = 0) out vec4 color;

void main() {
    uvec2 pixel = uvec2(gl_FragCoord.xy);
    uvec2 key = pmj02_key((pixel.y << 16u) | pixel.x, params.frame);
    float inside = 0.0;
    for (uint i = 0u; i < params.samples; ++i) {
        vec2 p = floor(gl_FragCoord.xy) + ppj_float32(pmj02_sample(key, i));
        inside += (distance(p, params.center) < params.radius) ? 1.0 : 0.0;
    }
    color = vec4(vec3(inside / float(max(params.samples, 1u))), 1.0);
}
