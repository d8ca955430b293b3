"""An independent pure-Python frame index map, written from the prose of docs/ALGORITHM.md ("Frames").

It shares no code with the core: the Morton index bit by bit, the levels and the block size by their
definitions, the map's keys by Philox4x32-10 (pj1_reference), the trades of x and y digit by digit, and the Owen hash
and scramble of pmj02_reference.
"""

from __future__ import annotations

from pj1_reference import MASK32, philox4x32_10
from pmj02_reference import owen_hash, owen_scramble, reverse_bits

FRAME_TAG = 0x66726D30  # "frm0"


def frame_keys(seed: int) -> tuple[int, int]:
    """Words 0 and 1 of Philox at counter (0, 0, 0, "frm0") under the key (seed mod 2^32, seed div 2^32)."""
    block = philox4x32_10((0, 0, 0, FRAME_TAG), (seed & MASK32, seed >> 32))
    return block[0], block[1]


def levels(width: int, height: int) -> int:
    """L = ceil(log2(max(width, height))): the Morton square's side is 2^L."""
    side = max(width, height)
    level = 0
    while (1 << level) < side:
        level += 1
    return level


def block_log2(spp: int) -> int:
    """b with B = 2^b = spp rounded up to a power of two (0 for spp <= 1)."""
    b = 0
    while (1 << b) < spp:
        b += 1
    return b


def morton(x: int, y: int) -> int:
    """Bit 2j is bit j of x, bit 2j + 1 is bit j of y."""
    m = 0
    for j in range(16):
        m |= ((x >> j) & 1) << (2 * j)
        m |= ((y >> j) & 1) << (2 * j + 1)
    return m


def frame_index(seed: int, width: int, height: int, spp: int, x: int, y: int, s: int) -> int:
    """The sequence index of sample s of pixel (x, y): p(x, y) B + s."""
    level = levels(width, height)
    if level == 0:
        return s
    shift = 32 - 2 * level
    scramble_key, trade_key = frame_keys(seed)
    m = morton(x, y) << shift
    # The trades: digit j's x and y change places when bit 2j + 1 (its y position) of the hash of the bits
    # above reads 1; that bit is the hashed word's bit there XOR the word's own bit (owen_hash keeps the bit).
    reversed_m = reverse_bits(m)
    above = reverse_bits(owen_hash(reversed_m, trade_key) ^ reversed_m)
    for j in range(level):
        low = shift + 2 * j
        x_bit, y_bit = (m >> low) & 1, (m >> (low + 1)) & 1
        if (above >> (low + 1)) & 1 and x_bit != y_bit:
            m ^= 3 << low
    block = owen_scramble(m, scramble_key) >> shift
    return (block << block_log2(spp)) + s
