"""The sobol-1 definition: the pure-Python reimplementation of docs/ALGORITHM.md's prose (sobol1_reference)
checked on its own (direction numbers, the two forms, pmj02-1 inside it, the t-values the prose claims) and
against the document's tables (direction numbers, t per m, domain keys, test vectors); test_sobol1.py compares
it with the package."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from doc_tables import load_table
from numpy.typing import NDArray
from pmj02_reference import padded_index, padded_sample, padding_pair, pmj02_sample, sobol1
from sobol1_reference import DIRECTIONS, JOE_KUO, direction_numbers, domain_keys, generate, sample, sobol

MAX_SEED = (1 << 64) - 1

# The t of the 2^m-point nets, measured from the generator matrices (t_of_matrices below) up to 2^18:
# the projection on pair 2k + 1 (Sobol' dimensions 2 and 3) and the whole domain (dimensions 0..3).
T_PAIR_ODD = [0, 0, 1, 2, 0, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 1, 2, 3, 1]
T_DOMAIN = [0, 0, 1, 2, 2, 2, 2, 2, 3, 3, 2, 2, 3, 3, 3, 3, 3, 3, 3]


def test_direction_numbers_follow_joe_kuo() -> None:
    """The first s numbers are m_k 2^(32-k); the rest satisfy the recurrence as the prose writes it."""
    for dimension, (s, a, m) in JOE_KUO.items():
        v = direction_numbers(dimension)
        assert len(v) == 32 and all(0 < x < 1 << 32 for x in v)
        assert [v[k] >> (31 - k) for k in range(s)] == list(m)
        for i in range(s, 32):
            want = v[i - s] ^ (v[i - s] >> s)
            for k in range(1, s):
                want ^= v[i - k] if (a >> (s - 1 - k)) & 1 else 0
            assert v[i] == want, f"dimension {dimension} v_{i + 1}"
    assert [hex(x) for x in DIRECTIONS[2][:4]] == ["0x80000000", "0xc0000000", "0x60000000", "0x90000000"]
    assert [hex(x) for x in DIRECTIONS[3][:4]] == ["0x80000000", "0xc0000000", "0x20000000", "0x50000000"]


def test_dimensions_2_and_3_are_scipys() -> None:
    """An implementation that shares nothing with this one: scipy's unscrambled Sobol' (the same Joe-Kuo file),
    at 32 bits. scipy walks the points in Gray-code order, so its point n is ours at index n ^ (n >> 1)."""
    from scipy.stats import qmc

    points = qmc.Sobol(d=4, scramble=False, bits=32).random(4096)
    words = (points * 2.0**32).astype(np.uint64)
    for n in (*range(300), 1023, 1024, 2047, 4095):
        gray = n ^ (n >> 1)
        assert (int(words[n, 2]), int(words[n, 3])) == (sobol(2, gray), sobol(3, gray)), f"point {n}"
        assert (int(words[n, 0]), int(words[n, 1])) == (int(f"{gray:032b}"[::-1], 2), sobol1(gray)), f"point {n}"


@pytest.mark.parametrize("seed", [0, 7, 0xDEADBEEFCAFEF00D, MAX_SEED])
def test_array_form_is_the_plain_form(seed: int) -> None:
    indices = [0, 1, 2, 3, 15, 16, 17, 1000, 65535, 65536, 2**31 - 1, 2**31, 2**32 - 2, 2**32 - 1]
    got = generate(seed, indices, 5)
    for row, index in enumerate(indices):
        for pair in range(5):
            assert tuple(int(v) for v in got[row, pair]) == sample(seed, pair, index), f"pair {pair} index {index}"
    assert generate(seed, [2**32 - 1], 64)[0, 63].tolist() == list(sample(seed, 63, 2**32 - 1))


def test_index_out_of_range() -> None:
    with pytest.raises(ValueError, match="index out of range"):
        sample(0, 0, 1 << 32)
    with pytest.raises(ValueError, match="index out of range"):
        generate(0, [1 << 32], 1)


@pytest.mark.parametrize("seed", [0, 3, MAX_SEED])
def test_even_pairs_are_pmj02_padded(seed: int) -> None:
    """Pair 0 is pmj02-1 itself; pair 2k is pmj02-1's padded pair 2k, index shuffle and seed alike."""
    for index in (0, 1, 2, 5, 4096, 2**32 - 1):
        assert sample(seed, 0, index) == pmj02_sample(seed, index)
        for pair in (2, 4, 62):
            assert sample(seed, pair, index) == padded_sample("pmj02-1", seed, pair, index), f"pair {pair}"


def test_domains_read_one_index_and_differ() -> None:
    """Pairs 2k and 2k + 1 read the index of padded pair 2k; an odd pair is not pmj02-1's padded pair."""
    seed = 11
    assert padded_index(seed, 0, 5) == 5 and padded_index(seed, 2, 5) != 5
    for pair in (1, 3, 63):
        got = [sample(seed, pair, i) for i in range(64)]
        assert got != [padded_sample("pmj02-1", seed, pair, i) for i in range(64)], f"pair {pair}"
    assert len({sample(seed, pair, 9) for pair in range(64)}) == 64


def _gf2_rank(vectors: list[int]) -> int:
    basis: list[int] = []
    for v in vectors:
        for b in basis:
            v = min(v, v ^ b)
        if v:
            basis.append(v)
    return len(basis)


def _matrix_rows(dimension: int, m: int) -> list[int]:
    """Rows 1..m of the generator matrix of a Sobol' dimension, each a bit mask over index bits 0..m-1."""
    columns = {0: [1 << (31 - b) for b in range(32)], 1: [sobol1(1 << b) for b in range(32)], **DIRECTIONS}
    return [sum(((columns[dimension][b] >> (31 - r)) & 1) << b for b in range(m)) for r in range(m)]


def t_of_matrices(dimensions: tuple[int, ...], m: int) -> int:
    """The least t for which every choice of d_1 + ... + d_s = m - t leading rows is linearly independent."""
    rows = {d: _matrix_rows(d, m) for d in dimensions}
    for t in range(m + 1):
        parts = [p for p in itertools.product(range(m - t + 1), repeat=len(dimensions)) if sum(p) == m - t]
        if all(_gf2_rank([r for d, k in zip(dimensions, p, strict=True) for r in rows[d][:k]]) == m - t for p in parts):
            return t
    return m


def test_t_values_of_the_matrices() -> None:
    assert [t_of_matrices((2, 3), m) for m in range(19)] == T_PAIR_ODD
    assert [t_of_matrices((0, 1, 2, 3), m) for m in range(19)] == T_DOMAIN
    assert max(T_DOMAIN) == 3 and max(T_PAIR_ODD) == 3 and T_PAIR_ODD[17] == 3
    assert all(t_of_matrices((0, 1), m) == 0 for m in range(19))


def net_t(points: NDArray[np.uint32], m: int) -> int:
    """The least t for which every elementary box of volume 2^(t-m) holds exactly 2^t of the 2^m points."""
    assert points.shape[0] == 1 << m
    s = points.shape[1]
    for t in range(m + 1):
        ok = True
        for parts in itertools.product(range(m - t + 1), repeat=s):
            if sum(parts) != m - t:
                continue
            cell = np.zeros(points.shape[0], dtype=np.int64)
            for c, bits in enumerate(parts):
                cell = (cell << bits) | (points[:, c].astype(np.int64) >> (32 - bits))
            if not np.all(np.bincount(cell, minlength=1 << (m - t)) == 1 << t):
                ok = False
                break
        if ok:
            return t
    return m


@pytest.mark.parametrize("seed", [0, 5, MAX_SEED])
def test_scrambled_points_have_the_matrices_t(seed: int) -> None:
    """Owen scrambling keeps t: the reimplementation's prefixes and an aligned block at the top of the index space
    have exactly the table's t, for the domain (4D), pair 2k + 1, and pair 2k ((0, m, 2)-net), domains 0 and 1."""
    prefix = generate(seed, range(1 << 11), 4)
    top = generate(seed, range((1 << 32) - (1 << 9), 1 << 32), 4)
    for domain in (0, 1):
        flat = prefix[:, 2 * domain : 2 * domain + 2].reshape(-1, 4)
        for m in range(12):
            assert net_t(flat[: 1 << m], m) == T_DOMAIN[m], f"domain {domain} prefix 2^{m}"
            assert net_t(flat[: 1 << m, 2:], m) == T_PAIR_ODD[m], f"pair {2 * domain + 1} prefix 2^{m}"
            assert net_t(flat[: 1 << m, :2], m) == 0, f"pair {2 * domain} prefix 2^{m}"
        block = top[:, 2 * domain : 2 * domain + 2].reshape(-1, 4)
        assert net_t(block, 9) == T_DOMAIN[9] and net_t(block[:, 2:], 9) == T_PAIR_ODD[9]


# ---- docs/ALGORITHM.md's sobol-1 tables, against this reimplementation -------------------------------------------


def test_the_direction_numbers_table() -> None:
    rows = load_table("sobol-directions", 3)
    assert [int(bit) for bit, _, _ in rows] == list(range(32))
    assert [int(v2, 0) for _, v2, _ in rows] == DIRECTIONS[2]
    assert [int(v3, 0) for _, _, v3 in rows] == DIRECTIONS[3]


def test_the_t_table() -> None:
    rows = load_table("sobol-t", 3)
    assert [int(m) for m, _, _ in rows] == list(range(19))
    assert [int(t) for _, t, _ in rows] == T_DOMAIN
    assert [int(t) for _, _, t in rows] == T_PAIR_ODD


def test_the_keys_table() -> None:
    rows = load_table("sobol-keys", 7)
    assert len(rows) >= 12
    for seed, domain, k0, k1, k2, k3, shuffle in rows:
        s, d = int(seed, 0), int(domain)
        assert domain_keys(s, d) == tuple(int(k, 0) for k in (k0, k1, k2, k3)), f"seed {seed} domain {domain}"
        assert padding_pair(s, 2 * d)[1] == (None if shuffle == "-" else int(shuffle, 0)), f"seed {seed} domain {d}"


def test_the_vectors_table() -> None:
    rows = load_table("sobol-vectors", 5)
    assert len(rows) >= 40
    seen = set()
    for seed, index, pair, x, y in ((int(cell, 0) for cell in row) for row in rows):
        assert sample(seed, pair, index) == (x, y), f"seed {seed:#x} index {index} pair {pair}"
        seen.add((seed, pair % 2))
    assert {(0, 1), (MAX_SEED, 1), (MAX_SEED, 0)} <= seen
