"""An independent pure-Python pj-1, written from the prose of docs/ALGORITHM.md.

It shares no code with the package: Philox4x32-10 and the construction in Python ints, slow and
plain. The tests compare it with every backend, which cross-checks the definition itself.
"""

from __future__ import annotations

MASK32 = 0xFFFFFFFF
PHILOX_M0 = 0xD2511F53
PHILOX_M1 = 0xCD9E8D57
PHILOX_W0 = 0x9E3779B9
PHILOX_W1 = 0xBB67AE85


def philox4x32_10(counter: tuple[int, int, int, int], key: tuple[int, int]) -> tuple[int, int, int, int]:
    """Philox4x32 with ten rounds (Salmon et al., SC 2011)."""
    c0, c1, c2, c3 = counter
    k0, k1 = key
    for round_index in range(10):
        if round_index:
            k0 = (k0 + PHILOX_W0) & MASK32
            k1 = (k1 + PHILOX_W1) & MASK32
        p0 = PHILOX_M0 * c0
        p1 = PHILOX_M1 * c2
        hi0, lo0 = p0 >> 32, p0 & MASK32
        hi1, lo1 = p1 >> 32, p1 & MASK32
        c0, c1, c2, c3 = hi1 ^ c1 ^ k0, lo1, hi0 ^ c3 ^ k1, lo0
    return c0, c1, c2, c3


def random_words(seed: int, index: int) -> tuple[int, int]:
    """random(i): the (x, y) words of sample i; block i div 2, words 0-1 (even i) or 2-3 (odd i)."""
    block = philox4x32_10((index >> 1, 0, 0, 0), (seed & MASK32, seed >> 32))
    return (block[0], block[1]) if index % 2 == 0 else (block[2], block[3])


def coin(seed: int, index: int) -> int:
    """coin(j): bit 0 of the x word of random(j)."""
    return random_words(seed, index)[0] & 1


def _child(parent: int, quadrant_bit: int, jitter: int, level: int) -> int:
    """Keeps the parent's top `level` bits, sets bit 31 - level, jitters the bits below."""
    top = parent & ~((1 << (32 - level)) - 1) & MASK32
    return top | (quadrant_bit << (31 - level)) | (jitter >> (level + 1))


def sample(seed: int, index: int) -> tuple[int, int]:
    """Sample `index` of sequence `seed` as uint32 (x, y), from its ancestors (base-4 digits)."""
    if not 0 <= index < 1 << 32:
        raise ValueError("index out of range")
    x, y = random_words(seed, 0)
    current = 0
    level = 0
    while index >> (2 * level):
        digit = (index >> (2 * level)) & 3
        if digit:
            n = 4**level
            child = digit * n + current
            px = (x >> (31 - level)) & 1
            py = (y >> (31 - level)) & 1
            if digit == 1:
                qx, qy = 1 - px, 1 - py
            else:
                # The pair (2N + s, 3N + s) shares the coin of 2N + s.
                first = (px, 1 - py) if coin(seed, 2 * n + current) else (1 - px, py)
                qx, qy = first if digit == 2 else (1 - first[0], 1 - first[1])
            jx, jy = random_words(seed, child)
            x, y = _child(x, qx, jx, level), _child(y, qy, jy, level)
            current = child
        level += 1
    return x, y


def prefix(seed: int, count: int) -> list[tuple[int, int]]:
    """The published loop: level after level, each sample's children from it."""
    samples: list[tuple[int, int]] = [random_words(seed, 0)] if count else []
    level = 0
    n = 1
    while n < count:
        out = samples + [(0, 0)] * (min(4 * n, count) - n)
        for s in range(n):
            x, y = samples[s]
            px = (x >> (31 - level)) & 1
            py = (y >> (31 - level)) & 1
            first = (px, 1 - py) if coin(seed, 2 * n + s) else (1 - px, py)
            for digit, (qx, qy) in ((1, (1 - px, 1 - py)), (2, first), (3, (1 - first[0], 1 - first[1]))):
                i = digit * n + s
                if i < count:
                    jx, jy = random_words(seed, i)
                    out[i] = (_child(x, qx, jx, level), _child(y, qy, jy, level))
        samples = out
        level += 1
        n *= 4
    return samples
