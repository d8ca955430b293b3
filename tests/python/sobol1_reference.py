"""An independent pure-Python sobol-1, written from the prose of docs/ALGORITHM.md.

It shares no code with the core. Sobol' dimensions 2 and 3 come from Joe and Kuo's primitive
polynomials and initial direction numbers (file new-joe-kuo-6.21201, lines d=3 and d=4), expanded
here by the Bratley-Fox recurrence and applied one index bit at a time; the Owen hash, the padding
words and pmj02-1 come from pmj02_reference (the other prose reimplementation), Philox from
pj1_reference. `sample` is the plain one-sample form in Python ints; `generate` is the same
definition over numpy arrays of indices (uint32 arithmetic, wrapping as the prose says), for the
tests that compare many samples with the package.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pj1_reference import MASK32, philox4x32_10
from pmj02_reference import PMJ02_TAG, owen_scramble, padded_index, padding_pair, sobol0, sobol1

# Joe and Kuo, new-joe-kuo-6.21201: (degree s, polynomial coefficients a, initial m_1..m_s).
# Line d=3 is Sobol' dimension 2 of this project (0-based), line d=4 dimension 3.
JOE_KUO = {2: (2, 1, (1, 3)), 3: (3, 1, (1, 3, 1))}


def direction_numbers(dimension: int) -> list[int]:
    """The 32 direction numbers v_1..v_32 of Sobol' dimension 2 or 3, as uint32 (v_1 is the top bit's)."""
    s, a, m = JOE_KUO[dimension]
    v = [m[i] << (31 - i) for i in range(s)]
    for i in range(s, 32):
        value = v[i - s] ^ (v[i - s] >> s)
        for k in range(1, s):
            if (a >> (s - 1 - k)) & 1:
                value ^= v[i - k]
        v.append(value)
    return v


DIRECTIONS = {2: direction_numbers(2), 3: direction_numbers(3)}


def sobol(dimension: int, index: int) -> int:
    """Sobol' dimension 2 or 3 of `index` as uint32: the XOR of v_{b+1} over the set bits b of the index."""
    value = 0
    for b in range(32):
        if (index >> b) & 1:
            value ^= DIRECTIONS[dimension][b]
    return value


def domain_keys(seed: int, domain: int) -> tuple[int, int, int, int]:
    """The four scramble keys of domain `domain`: the Philox block at counter (0, 0, 0, "pmj0") keyed by the
    words of padded pair 2 * domain."""
    pair_seed, _ = padding_pair(seed, 2 * domain)
    block = philox4x32_10((0, 0, 0, PMJ02_TAG), (pair_seed & MASK32, pair_seed >> 32))
    return block[0], block[1], block[2], block[3]


def sample(seed: int, pair: int, index: int) -> tuple[int, int]:
    """Pair `pair` (0..63) of sample `index` of sobol-1 `seed` as uint32 (x, y)."""
    if not 0 <= index < 1 << 32:
        raise ValueError("index out of range")
    domain, second = divmod(pair, 2)
    j = padded_index(seed, 2 * domain, index)
    keys = domain_keys(seed, domain)
    if second:
        return owen_scramble(sobol(2, j), keys[2]), owen_scramble(sobol(3, j), keys[3])
    return owen_scramble(sobol0(j), keys[0]), owen_scramble(sobol1(j), keys[1])


# ---- the same definition over numpy arrays --------------------------------------------------------------

U32 = np.uint32


def _reverse(v: NDArray[np.uint32]) -> NDArray[np.uint32]:
    """Every word's bits reversed (bit k to bit 31 - k)."""
    out = np.zeros_like(v)
    for k in range(32):
        out |= ((v >> U32(k)) & U32(1)) << U32(31 - k)
    return out


def _owen_hash(v: NDArray[np.uint32], key: int) -> NDArray[np.uint32]:
    """The five steps of the Owen hash in the bit-reversed domain, wrapping modulo 2^32."""
    with np.errstate(over="ignore"):
        v = v ^ (v * U32(0x3D20ADEA))
        v = v + U32(key)
        v = v * U32((key >> 16) | 1)
        v = v ^ (v * U32(0x05526C56))
        v = v ^ (v * U32(0x53A22864))
    return v


def _scramble(v: NDArray[np.uint32], key: int) -> NDArray[np.uint32]:
    """Owen scramble in the natural domain: reverse, hash, reverse."""
    return _reverse(_owen_hash(_reverse(v), key))


def _sobol_columns(index: NDArray[np.uint32], directions: list[int]) -> NDArray[np.uint32]:
    out = np.zeros_like(index)
    for b in range(32):
        out ^= np.where((index >> U32(b)) & U32(1), U32(directions[b]), U32(0))
    return out


# Sobol' dimension 1's direction numbers v_{b+1}: bit 31 - r set when binomial(b, r) is odd.
PASCAL = [sum(1 << (31 - r) for r in range(32) if (b & r) == r) for b in range(32)]


def generate(seed: int, indices: NDArray[np.uint32] | range, dimensions: int) -> NDArray[np.uint32]:
    """Samples `indices` of sobol-1 `seed` with `dimensions` pairs, shape (len(indices), dimensions, 2), uint32."""
    index = np.asarray(indices, dtype=np.uint64)
    if index.size and (index.min() < 0 or index.max() >= 1 << 32):
        raise ValueError("index out of range")
    index = index.astype(U32)
    out = np.empty((index.size, dimensions, 2), dtype=U32)
    for domain in range((dimensions + 1) // 2):
        _, shuffle_key = padding_pair(seed, 2 * domain)
        j = index if shuffle_key is None else _scramble(index, shuffle_key)
        keys = domain_keys(seed, domain)
        out[:, 2 * domain, 0] = _scramble(_reverse(j), keys[0])
        out[:, 2 * domain, 1] = _scramble(_sobol_columns(j, PASCAL), keys[1])
        if 2 * domain + 1 < dimensions:
            out[:, 2 * domain + 1, 0] = _scramble(_sobol_columns(j, DIRECTIONS[2]), keys[2])
            out[:, 2 * domain + 1, 1] = _scramble(_sobol_columns(j, DIRECTIONS[3]), keys[3])
    return out


def _print_tables() -> None:
    """The tables of docs/ALGORITHM.md's sobol-1 section, as this reimplementation computes them."""
    print("| b | dimension 2 | dimension 3 |\n|---|---|---|")
    for b in range(32):
        print(f"| {b} | 0x{DIRECTIONS[2][b]:08x} | 0x{DIRECTIONS[3][b]:08x} |")
    max_seed = (1 << 64) - 1
    print("\n| seed | pair | index | x | y |\n|---|---|---|---|---|")
    for seed in (0, 7, 0xDEADBEEFCAFEF00D, max_seed):
        for pair in (0, 1, 2, 3, 62, 63):
            for index in (0, 1, 2, 3, 15, 16, 1000, 65536, 2**31, 2**32 - 1):
                x, y = sample(seed, pair, index)
                print(f"| 0x{seed:016x} | {pair} | {index} | 0x{x:08x} | 0x{y:08x} |")


if __name__ == "__main__":
    _print_tables()
