"""An independent pure-Python pmj02-1 and padded dimensions, written from the prose of docs/ALGORITHM.md.

It shares no code with the core: the bit reversal, Sobol' dimension 1 (straight from its definition, one
parity per bit), the Owen hash and the pair derivation in Python ints, slow and plain. Philox4x32-10 comes
from pj1_reference, the other prose reimplementation.
"""

from __future__ import annotations

from pj1_reference import MASK32, philox4x32_10
from pj1_reference import sample as pj1_sample

PMJ02_TAG = 0x706D6A30  # "pmj0"
PADDING_TAG = 0x70616430  # "pad0"


def reverse_bits(value: int) -> int:
    """The 32-bit word with bit k moved to bit 31 - k."""
    return int(f"{value & MASK32:032b}"[::-1], 2)


def owen_hash(value: int, key: int) -> int:
    """The Owen scramble in the bit-reversed domain: the five steps of the prose, modulo 2^32."""
    v = value
    v ^= (v * 0x3D20ADEA) & MASK32
    v = (v + key) & MASK32
    v = (v * ((key >> 16) | 1)) & MASK32
    v ^= (v * 0x05526C56) & MASK32
    v ^= (v * 0x53A22864) & MASK32
    return v


def owen_scramble(value: int, key: int) -> int:
    """The same scramble in the natural domain: reverse, hash, reverse."""
    return reverse_bits(owen_hash(reverse_bits(value), key))


def sobol0(index: int) -> int:
    """Sobol' dimension 0 as uint32: the van der Corput radical inverse, the index bits reversed."""
    return reverse_bits(index)


def sobol1(index: int) -> int:
    """Sobol' dimension 1 as uint32: bit 31 - r is the parity of the index bits j with binomial(j, r) odd."""
    y = 0
    for r in range(32):
        parity = 0
        for j in range(32):
            if (index >> j) & 1 and (j & r) == r:
                parity ^= 1
        y |= parity << (31 - r)
    return y


def pmj02_key(seed: int) -> tuple[int, int]:
    """The scramble keys (kx, ky): words 0 and 1 of Philox at counter (0, 0, 0, "pmj0"), key = the seed."""
    block = philox4x32_10((0, 0, 0, PMJ02_TAG), (seed & MASK32, seed >> 32))
    return block[0], block[1]


def pmj02_sample(seed: int, index: int) -> tuple[int, int]:
    """Sample `index` of pmj02-1 `seed` as uint32 (x, y): each Sobol' coordinate Owen-scrambled."""
    if not 0 <= index < 1 << 32:
        raise ValueError("index out of range")
    kx, ky = pmj02_key(seed)
    return owen_scramble(sobol0(index), kx), owen_scramble(sobol1(index), ky)


def padding_pair(seed: int, pair: int) -> tuple[int, int | None]:
    """(seed of pair `pair`, its shuffle key or None): pair 0 is the sequence itself."""
    if pair == 0:
        return seed, None
    block = philox4x32_10((pair, 0, 0, PADDING_TAG), (seed & MASK32, seed >> 32))
    return block[0] | (block[1] << 32), block[2]


def padded_index(seed: int, pair: int, index: int) -> int:
    """The index at which pair `pair` reads its sequence for sample `index`."""
    _, shuffle_key = padding_pair(seed, pair)
    return index if shuffle_key is None else owen_scramble(index, shuffle_key)


def padded_sample(algorithm: str, seed: int, pair: int, index: int) -> tuple[int, int]:
    """Pair `pair` of sample `index` of `algorithm` ("pj-1" or "pmj02-1") with seed `seed`."""
    sample = {"pj-1": pj1_sample, "pmj02-1": pmj02_sample}[algorithm]
    pair_seed, _ = padding_pair(seed, pair)
    return sample(pair_seed, padded_index(seed, pair, index))


def _print_tables() -> None:
    """The vector tables of docs/ALGORITHM.md, as this reimplementation computes them."""
    max_seed = (1 << 64) - 1
    seeds = [0, 1, 7, 0xDEADBEEFCAFEF00D, 0x8000000000000000, max_seed]
    long_indices = [0, 1, 2, 3, 4, 5, 15, 16, 17, 255, 256, 1000, 65535, 65536, 262181]
    long_indices += [2**31 - 1, 2**31, 3221237772, 2**32 - 2, 2**32 - 1]
    short_indices = [0, 1, 2, 3, 4, 1000, 2**32 - 1]
    print("| seed | index | x | y |\n|---|---|---|---|")
    for seed in seeds:
        for index in long_indices if seed in (0, 0xDEADBEEFCAFEF00D, max_seed) else short_indices:
            x, y = pmj02_sample(seed, index)
            print(f"| 0x{seed:016x} | {index} | 0x{x:08x} | 0x{y:08x} |")
    print("\n| seed | pair | pair seed | shuffle key |\n|---|---|---|---|")
    for seed in (0, 1, 0xDEADBEEFCAFEF00D, max_seed):
        for pair in (0, 1, 2, 63):
            pair_seed, key = padding_pair(seed, pair)
            shown = "-" if key is None else f"0x{key:08x}"
            print(f"| 0x{seed:016x} | {pair} | 0x{pair_seed:016x} | {shown} |")
    print("\n| seed | pair | index | shuffled index |\n|---|---|---|---|")
    for seed in (0, max_seed):
        for pair in (0, 1, 63):
            for index in (0, 1, 2, 3, 15, 16, 65535, 65536, 2**32 - 1):
                print(f"| 0x{seed:016x} | {pair} | {index} | {padded_index(seed, pair, index)} |")
    print("\n| algorithm | seed | pair | index | x | y |\n|---|---|---|---|---|---|")
    for algorithm in ("pj-1", "pmj02-1"):
        for seed in (0, 0xDEADBEEFCAFEF00D, max_seed):
            for pair in (0, 1, 63):
                for index in (0, 1, 15, 16, 65536, 2**32 - 1):
                    x, y = padded_sample(algorithm, seed, pair, index)
                    print(f"| {algorithm} | 0x{seed:016x} | {pair} | {index} | 0x{x:08x} | 0x{y:08x} |")


if __name__ == "__main__":
    _print_tables()
