"""The pmj02-1 and padded-dimension definitions: the pure-Python reimplementation of docs/ALGORITHM.md's prose
against the test vectors in the same file (tests/cpp/test_pmj02.cpp checks the C++ definition against them too),
and the properties the prose claims, on the reimplementation itself."""

from __future__ import annotations

import pytest
from doc_tables import load_table
from pmj02_reference import (
    owen_hash,
    owen_scramble,
    padded_index,
    padded_sample,
    padding_pair,
    pmj02_sample,
    reverse_bits,
    sobol1,
)

MAX_SEED = (1 << 64) - 1


def test_pmj02_vectors() -> None:
    rows = load_table("pmj02-vectors", 4)
    assert len(rows) >= 40, "the pmj02-1 vectors table looks truncated"
    seeds = set()
    for seed, index, x, y in ((int(cell, 0) for cell in row) for row in rows):
        assert pmj02_sample(seed, index) == (x, y), f"seed {seed:#x} index {index}"
        seeds.add(seed)
    assert {0, MAX_SEED} <= seeds


def test_padding_pairs() -> None:
    rows = load_table("padding-pairs", 4)
    assert len(rows) >= 8
    for seed, pair, pair_seed, shuffle_key in rows:
        expected_key = None if shuffle_key == "-" else int(shuffle_key, 0)
        assert padding_pair(int(seed, 0), int(pair)) == (int(pair_seed, 0), expected_key), f"seed {seed} pair {pair}"


def test_padding_index() -> None:
    rows = load_table("padding-index", 4)
    assert len(rows) >= 8
    for seed, pair, index, shuffled in ((int(cell, 0) for cell in row) for row in rows):
        assert padded_index(seed, pair, index) == shuffled, f"seed {seed:#x} pair {pair} index {index}"


def test_padded_vectors() -> None:
    rows = load_table("padded-vectors", 6)
    assert len(rows) >= 40
    assert {row[0] for row in rows} == {"pj-1", "pmj02-1"}
    for algorithm, *numbers in rows:
        seed, pair, index, x, y = (int(cell, 0) for cell in numbers)
        got = padded_sample(algorithm, seed, pair, index)
        assert got == (x, y), f"{algorithm} seed {seed:#x} pair {pair} index {index}"


def test_table_reader_names_a_missing_table() -> None:
    with pytest.raises(ValueError, match="no-such-table"):
        load_table("no-such-table", 4)


def _net_failures(points: list[tuple[int, int]], m: int) -> int:
    """Elementary intervals of area 2^-m (every shape) not holding exactly one of the 2^m points."""
    failures = 0
    for a in range(m + 1):
        counts: dict[tuple[int, int], int] = {}
        for x, y in points:
            cell = (x >> (32 - a), y >> (32 - (m - a)))
            counts[cell] = counts.get(cell, 0) + 1
        failures += (1 << m) - sum(1 for count in counts.values() if count == 1)
    return failures


@pytest.mark.parametrize("seed", [0, 5, MAX_SEED])
def test_prose_gives_nets(seed: int) -> None:
    """Prefixes and an aligned block near 2^32, plain and for pair 1: nets, as the prose argues."""
    prefix = [pmj02_sample(seed, i) for i in range(1 << 10)]
    for m in range(11):
        assert _net_failures(prefix[: 1 << m], m) == 0, f"prefix 2^{m}"
    top = [pmj02_sample(seed, (1 << 32) - 256 + i) for i in range(256)]
    assert _net_failures(top, 8) == 0
    pair = [padded_sample("pmj02-1", seed, 1, i) for i in range(1 << 9)]
    for m in range(10):
        assert _net_failures(pair[: 1 << m], m) == 0, f"pair 1 prefix 2^{m}"


def test_owen_hash_is_nested() -> None:
    """Bit k of owen_hash depends on bits 0..k only and flips with bit k; owen_scramble keeps aligned blocks."""
    for v, key in ((0, 0), (0x12345678, 0x9ABCDEF0), (0xFFFFFFFF, 0x0BADF00D), (0x80000001, 0xFFFFFFFF)):
        h = owen_hash(v, key)
        for k in range(32):
            diff = h ^ owen_hash(v ^ (1 << k), key)
            assert diff & ((1 << k) - 1) == 0 and (diff >> k) & 1 == 1, f"v {v:#x} key {key:#x} bit {k}"
    block = {owen_scramble((0xABCD << 12) | r, 0x5EED) for r in range(1 << 12)}
    assert len(block) == 1 << 12 and len({value >> 12 for value in block}) == 1


def test_sobol1_is_the_direction_number_recurrence() -> None:
    directions = [1 << 31]
    for _ in range(31):
        directions.append(directions[-1] ^ (directions[-1] >> 1))
    for index in (*range(64), 1000, 65535, 2**31, 2**32 - 1):
        expected = 0
        for j in range(32):
            if (index >> j) & 1:
                expected ^= directions[j]
        assert sobol1(index) == expected, f"index {index}"
    assert reverse_bits(1) == 1 << 31


def test_pair_zero_is_the_plain_sequence() -> None:
    for seed in (0, MAX_SEED):
        for index in (0, 1, 2**32 - 1):
            assert padded_sample("pmj02-1", seed, 0, index) == pmj02_sample(seed, index)
