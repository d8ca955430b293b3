// pmj02.glsl - the definition of the sequence pmj02-1, written once for the host and the shaders.
//
// A progressive (0,2)-sequence in base 2: the first two dimensions of the Sobol' sequence
// (I. M. Sobol', "On the distribution of points in a cube and the approximate evaluation of
// integrals", USSR Comput. Math. Math. Phys. 7(4), 1967), each Owen-scrambled by a hash
// (owen.glsl, after Burley, JCGT 9(4), 2020). Owen-scrambled Sobol' (0,2) points are the PMJ02
// sequence of Christensen, Kensler and Kilpatrick (EGSR 2018) in distribution: A. Helmer,
// P. Christensen, A. Kensler, "Stochastic Generation of (t,s) Sample Sequences", EGSR 2021.
// Coordinates are uint32 fixed point (u stands for u / 2^32); the scramble keys come from
// Philox4x32-10 (pj1.glsl) keyed by the 64-bit seed. docs/ALGORITHM.md states the same in prose.
//
// Both coordinates are computed in the bit-reversed domain, where Sobol' dimension 0 is the
// index itself and dimension 1 a 5-step superset sum, and the hash needs only 32-bit adds and
// multiplies: one bit reversal per coordinate, no loop over the index bits, no 64-bit types.
//
// Includable on its own: PPJ_FN defaults to nothing; a shader needs GL_GOOGLE_include_directive.
// The C++ side includes it through ppj/glsl.hpp. Changing what any function here returns
// for any input is a new algorithm name (pmj02-2).

#ifndef PPJ_PMJ02_GLSL
#define PPJ_PMJ02_GLSL

#ifndef PPJ_FN
#define PPJ_FN
#endif

#include "owen.glsl"
#include "pj1.glsl"

// The scramble keys of a sequence (x, y): words 0 and 1 of the Philox4x32-10 block at counter
// (0, 0, 0, 0x706d6a30 "pmj0") under the key (seed low word, seed high word). pj-1 never uses a
// counter with a nonzero word 3, so the two algorithms' random words never meet.
PPJ_FN uvec2 pmj02_key(uint seed_lo, uint seed_hi) {
    uvec4 block = pj1_philox4x32_10(uvec4(0u, 0u, 0u, 0x706d6a30u), uvec2(seed_lo, seed_hi));
    return uvec2(block.x, block.y);
}

// Sobol' dimension 1 of `index`, bit-reversed: its generator matrix is Pascal's triangle mod 2,
// so bit r of the result is the parity of the index bits j with (j & r) == r (Lucas). The five
// steps are the superset-sum transform over the bit positions, one per bit of r.
PPJ_FN uint pmj02_sobol1_reversed(uint index) {
    uint v = index;
    v ^= (v >> 1u) & 0x55555555u;
    v ^= (v >> 2u) & 0x33333333u;
    v ^= (v >> 4u) & 0x0F0F0F0Fu;
    v ^= (v >> 8u) & 0x00FF00FFu;
    v ^= (v >> 16u) & 0x0000FFFFu;
    return v;
}

// Sample `index` (0 <= index < 2^32) of the sequence with scramble keys `key` (pmj02_key):
// (x, y) = (Owen_x(Sobol'_0(index)), Owen_y(Sobol'_1(index))), each coordinate scrambled in
// the bit-reversed domain and reversed once at the end.
PPJ_FN uvec2 pmj02_sample(uvec2 key, uint index) {
    uint x = ppj_owen_hash(index, key.x);
    uint y = ppj_owen_hash(pmj02_sobol1_reversed(index), key.y);
    return uvec2(bitfieldReverse(x), bitfieldReverse(y));
}

#endif  // PPJ_PMJ02_GLSL
