// owen.glsl - Owen scrambling in base 2 as a hash, shared by pmj02-1 (its coordinates) and by
// the padded dimensions of every sequence (their index shuffle).
//
// After B. Burley, "Practical Hash-based Owen Scrambling", Journal of Computer Graphics
// Techniques 9(4), 2020: in the bit-reversed domain (bit 0 the coarsest digit), a nested uniform
// scramble is any map in which bit k of the result is bit k of the input XOR a function of the
// input's bits 0..k-1; a Laine-Karras-style hash (additions and multiplications, whose carries
// only move upwards) is such a map. The hash constants are those of N. Vegdahl, "Building a
// Better LK Hash" (psychopath.io, 2021). docs/ALGORITHM.md states the same in prose.
//
// The common subset of GLSL 4.50 and C++ with GLM, like pj1.glsl. Changing what a function here
// returns is a new name for every algorithm that uses it.

#ifndef PPJ_OWEN_GLSL
#define PPJ_OWEN_GLSL

#ifndef PPJ_FN
#define PPJ_FN
#endif

// The scramble in the bit-reversed domain: a bijection of uint in which bit k of the result
// depends only on bits 0..k of v (and flips with bit k), so it keeps every aligned block of
// 2^m values (low m bits free, high bits fixed) inside an aligned block of the same size.
PPJ_FN uint ppj_owen_hash(uint v, uint key) {
    v ^= v * 0x3d20adeau;
    v += key;
    v *= (key >> 16u) | 1u;
    v ^= v * 0x05526c56u;
    v ^= v * 0x53a22864u;
    return v;
}

// The same scramble in the natural domain (bit 31 the coarsest): bit j of the result depends
// only on bits j..31 of u, so an aligned block [c 2^m, (c+1) 2^m) goes onto an aligned block.
PPJ_FN uint ppj_owen_scramble(uint u, uint key) {
    return bitfieldReverse(ppj_owen_hash(bitfieldReverse(u), key));
}

#endif  // PPJ_OWEN_GLSL
