// sobol.glsl - the definition of the sequence sobol-1, written once for the host and the shaders.
//
// Owen-scrambled Sobol' in four-dimensional domains. `dimensions` D still counts 2D pairs; pairs
// 2k and 2k + 1 together are domain k, one point of Sobol' dimensions 0, 1, 2, 3, each
// coordinate Owen-scrambled (owen.glsl) with a key of its own. Domain k reads the index of
// padded pair 2k (padding.glsl: its own seed and nested index shuffle; domain 0 the seed itself,
// unshuffled), so domains are decorrelated as padded pairs are. An odd last pair is a 2D domain.
// Pair 2k is pmj02_sample() (pmj02.glsl) at that index with the first two words of the domain's
// keys: pair 0 IS pmj02-1, and sobol-1 without dimensions is pmj02-1 bit for bit.
//
// Dimensions 2 and 3 are those of S. Joe and F. Y. Kuo, "Constructing Sobol sequences with
// better two-dimensional projections", SIAM J. Sci. Comput. 30 (2008), file new-joe-kuo-6.21201,
// lines d = 3 (s = 2, a = 1, m = 1 3) and d = 4 (s = 3, a = 1, m = 1 3 1), expanded to 32 bits
// by the recurrence of P. Bratley and B. L. Fox (ACM TOMS 14(1), 1988):
//   v_i = v_(i-s) ^ (v_(i-s) >> s) ^ XOR_(k=1..s-1) a_k v_(i-k),  v_k = m_k 2^(32-k).
// They are used in the bit-reversed domain (bit 0 the coarsest digit, as pmj02.glsl): index bit
// b contributes rev(v_(b+1)). docs/ALGORITHM.md lists the same numbers and states the rest.
//
// Includable on its own: PPJ_FN defaults to nothing; a shader needs GL_GOOGLE_include_directive.
// The C++ side includes it through ppj/glsl.hpp. Changing what any function here returns for
// any input is a new algorithm name (sobol-2).

#ifndef PPJ_SOBOL_GLSL
#define PPJ_SOBOL_GLSL

#ifndef PPJ_FN
#define PPJ_FN
#endif

#include "owen.glsl"
#include "padding.glsl"
#include "pj1.glsl"
#include "pmj02.glsl"

// The four scramble keys of a domain whose (pair) seed is (seed_lo, seed_hi): the whole
// Philox4x32-10 block at counter (0, 0, 0, 0x706d6a30 "pmj0") under that key. Words 0 and 1 are
// pmj02_key(); words 2 and 3 scramble Sobol' dimensions 2 and 3.
PPJ_FN uvec4 sobol1_keys(uint seed_lo, uint seed_hi) {
    return pj1_philox4x32_10(uvec4(0u, 0u, 0u, 0x706d6a30u), uvec2(seed_lo, seed_hi));
}

// One index bit b of the unrolled product: every lane of m is bit b of j, so the XORs take the
// two direction numbers or nothing, without a branch.
#define PPJ_SOBOL1_BIT(b, c2, c3) \
    m = 0u - ((j >> b) & 1u);     \
    v2 ^= m & c2;                 \
    v3 ^= m & c3;

// Sobol' dimensions 2 and 3 of index j, bit-reversed: (rev(x2), rev(x3)), x_d the XOR of the
// direction numbers v_(b+1) of dimension d over the set bits b of j. The constants are rev(v).
PPJ_FN uvec2 sobol1_dims23_reversed(uint j) {
    uint m;
    uint v2 = 0u;
    uint v3 = 0u;
    PPJ_SOBOL1_BIT(0u, 0x00000001u, 0x00000001u)
    PPJ_SOBOL1_BIT(1u, 0x00000003u, 0x00000003u)
    PPJ_SOBOL1_BIT(2u, 0x00000006u, 0x00000004u)
    PPJ_SOBOL1_BIT(3u, 0x00000009u, 0x0000000au)
    PPJ_SOBOL1_BIT(4u, 0x00000017u, 0x0000001fu)
    PPJ_SOBOL1_BIT(5u, 0x0000003au, 0x0000002eu)
    PPJ_SOBOL1_BIT(6u, 0x00000071u, 0x00000045u)
    PPJ_SOBOL1_BIT(7u, 0x000000a3u, 0x000000c9u)
    PPJ_SOBOL1_BIT(8u, 0x00000116u, 0x0000011bu)
    PPJ_SOBOL1_BIT(9u, 0x00000339u, 0x000002a4u)
    PPJ_SOBOL1_BIT(10u, 0x00000677u, 0x0000079au)
    PPJ_SOBOL1_BIT(11u, 0x000009aau, 0x00000b67u)
    PPJ_SOBOL1_BIT(12u, 0x00001601u, 0x0000101eu)
    PPJ_SOBOL1_BIT(13u, 0x00003903u, 0x0000302du)
    PPJ_SOBOL1_BIT(14u, 0x00007706u, 0x00004041u)
    PPJ_SOBOL1_BIT(15u, 0x0000aa09u, 0x0000a0c3u)
    PPJ_SOBOL1_BIT(16u, 0x00010117u, 0x0001f104u)
    PPJ_SOBOL1_BIT(17u, 0x0003033au, 0x0002e28au)
    PPJ_SOBOL1_BIT(18u, 0x00060671u, 0x000457dfu)
    PPJ_SOBOL1_BIT(19u, 0x000909a3u, 0x000c9baeu)
    PPJ_SOBOL1_BIT(20u, 0x00171616u, 0x0011a105u)
    PPJ_SOBOL1_BIT(21u, 0x003a3939u, 0x002a7289u)
    PPJ_SOBOL1_BIT(22u, 0x00717777u, 0x0079e7dbu)
    PPJ_SOBOL1_BIT(23u, 0x00a3aaaau, 0x00b6dba4u)
    PPJ_SOBOL1_BIT(24u, 0x01170001u, 0x0100011au)
    PPJ_SOBOL1_BIT(25u, 0x033a0003u, 0x030002a7u)
    PPJ_SOBOL1_BIT(26u, 0x06710006u, 0x0400079eu)
    PPJ_SOBOL1_BIT(27u, 0x09a30009u, 0x0a000b6du)
    PPJ_SOBOL1_BIT(28u, 0x16160017u, 0x1f001001u)
    PPJ_SOBOL1_BIT(29u, 0x3939003au, 0x2e003003u)
    PPJ_SOBOL1_BIT(30u, 0x77770071u, 0x45004004u)
    PPJ_SOBOL1_BIT(31u, 0xaaaa00a3u, 0xc900a00au)
    return uvec2(v2, v3);
}

#undef PPJ_SOBOL1_BIT

// The odd pair 2k + 1 of a domain at its index j, with the domain keys' words 2 and 3 (key):
// Sobol' dimensions 2 and 3, each Owen-scrambled in the bit-reversed domain, reversed once.
PPJ_FN uvec2 sobol1_odd_sample(uvec2 key, uint j) {
    uvec2 r = sobol1_dims23_reversed(j);
    return uvec2(bitfieldReverse(ppj_owen_hash(r.x, key.x)), bitfieldReverse(ppj_owen_hash(r.y, key.y)));
}

// The padding words (ppj_padding_pair) of the domain that holds pair `pair`: those of pair
// 2k for pairs 2k and 2k + 1, so both pairs of a domain read one shuffled index.
PPJ_FN uvec4 sobol1_domain(uint seed_lo, uint seed_hi, uint pair) {
    return ppj_padding_pair(seed_lo, seed_hi, pair - (pair & 1u));
}

// The scramble keys of pair `pair` from its domain's keys (sobol1_keys of the domain's seed):
// words 0 and 1 for an even pair, 2 and 3 for an odd one.
PPJ_FN uvec2 sobol1_pair_key(uvec4 keys, uint pair) {
    return ((pair & 1u) == 0u) ? uvec2(keys.x, keys.y) : uvec2(keys.z, keys.w);
}

// Pair `pair` of a sample at its domain's index j (ppj_padding_index of the domain's words),
// with key = sobol1_pair_key(): Sobol' dimensions 0 and 1 (pmj02_sample) for an even pair,
// 2 and 3 for an odd one.
PPJ_FN uvec2 sobol1_sample(uvec2 key, uint pair, uint j) {
    return ((pair & 1u) == 0u) ? pmj02_sample(key, j) : sobol1_odd_sample(key, j);
}

// Pair `pair` (0..63) of sample `index` of sobol-1 with seed (seed_lo, seed_hi), from scratch:
// two Philox blocks (one for pairs 0 and 1) per call; a caller keeps the keys per sequence.
PPJ_FN uvec2 sobol1_pair_sample(uint seed_lo, uint seed_hi, uint pair, uint index) {
    uvec4 domain = sobol1_domain(seed_lo, seed_hi, pair);
    uvec4 keys = sobol1_keys(domain.x, domain.y);
    return sobol1_sample(sobol1_pair_key(keys, pair), pair, ppj_padding_index(domain, index));
}

#endif  // PPJ_SOBOL_GLSL
