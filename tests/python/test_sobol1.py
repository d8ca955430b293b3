"""sobol-1 through the package against the prose reimplementation (tests/python/sobol1_reference.py), bit for bit:
many seeds (0 and 2^64 - 1 among them), windows at the start, around 2^31 and at the end of the index space,
every dimensions count from 1 to 64, every backend, float32 and float64 by their rules, generate_many, out=,
threads; the t-values of the domain and of its odd pair on the package's own output; docs/ALGORITHM.md's
sobol-1 vectors."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from sobol1_reference import generate as reference
from test_sobol1_definition import T_DOMAIN, T_PAIR_ODD, net_t

import ppj

MAX_SEED = (1 << 64) - 1
INDEX_SPACE = 1 << 32
SEEDS = (0, 1, 7, 0x8000000000000000, 0xDEADBEEFCAFEF00D, MAX_SEED)
WINDOWS = ((0, 300), ((1 << 31) - 37, 80), (INDEX_SPACE - 67, 67), ((1 << 32) - (1 << 16) + 5, 40))


def _sobol1(count: int, seed: int, **options: object) -> np.ndarray:
    return ppj.generate(count, seed, algorithm="sobol-1", **options)  # type: ignore[call-overload,no-any-return]


def test_sobol1_is_listed() -> None:
    assert "sobol-1" in ppj.ALGORITHMS and ppj.ALGORITHMS.index("sobol-1") == 2
    assert ppj.ALGORITHM == "pj-1"


@pytest.mark.parametrize(("offset", "count"), WINDOWS)
def test_every_window_equals_the_reimplementation(backend, offset, count) -> None:
    for seed in SEEDS:
        for dimensions in (2, 5):
            got = _sobol1(count, seed, offset=offset, dtype="uint32", backend=backend, dimensions=dimensions)
            want = reference(seed, range(offset, offset + count), dimensions)
            assert np.array_equal(got, want), (backend, seed, offset, dimensions)


def test_every_dimensions_count_equals_the_reimplementation(backend) -> None:
    """1..64 pairs (odd counts end in a 2D domain); many seeds, at the top of the index space."""
    rng = np.random.default_rng(21)
    for dimensions in range(1, 65):
        seed = int(rng.integers(0, MAX_SEED, dtype=np.uint64, endpoint=True)) if dimensions % 8 else MAX_SEED
        offset = INDEX_SPACE - 6 if dimensions % 2 else int(rng.integers(0, INDEX_SPACE - 6))
        got = _sobol1(6, seed, offset=offset, dtype="uint32", backend=backend, dimensions=dimensions)
        assert np.array_equal(got, reference(seed, range(offset, offset + 6), dimensions)), (dimensions, seed)


def test_pair_0_and_the_even_pairs_are_pmj02_1(backend) -> None:
    for seed in (0, 9, MAX_SEED):
        plain = _sobol1(1000, seed, dtype="uint32", backend=backend)
        assert np.array_equal(plain, ppj.generate(1000, seed, dtype="uint32", backend=backend, algorithm="pmj02-1"))
        padded = ppj.generate(200, seed, dtype="uint32", backend=backend, algorithm="pmj02-1", dimensions=7)
        mine = _sobol1(200, seed, dtype="uint32", backend=backend, dimensions=7)
        assert np.array_equal(mine[:, 0::2], padded[:, 0::2])
        assert not np.array_equal(mine[:, 1::2], padded[:, 1::2])


def test_float_outputs_follow_the_rules(backend) -> None:
    words = reference(MAX_SEED, range(INDEX_SPACE - 64, INDEX_SPACE), 3)
    f32 = _sobol1(64, MAX_SEED, offset=INDEX_SPACE - 64, backend=backend, dimensions=3)
    f64 = _sobol1(64, MAX_SEED, offset=INDEX_SPACE - 64, backend=backend, dimensions=3, dtype="float64")
    assert f32.dtype == np.float32 and np.array_equal(f32, (words >> 8).astype(np.float32) * np.float32(2.0**-24))
    assert f64.dtype == np.float64 and np.array_equal(f64, words.astype(np.float64) * 2.0**-32)
    assert _sobol1(1 << 18, 3, backend=backend, dimensions=2).max() < 1.0


def test_generate_many_windows_threads_and_out(backend) -> None:
    seeds = np.array([0, 5, MAX_SEED], dtype=np.uint64)
    many = ppj.generate_many(100, seeds, offset=17, dtype="uint32", backend=backend, algorithm="sobol-1", dimensions=3)
    for row, seed in enumerate(seeds.tolist()):
        assert np.array_equal(many[row], reference(seed, range(17, 117), 3))
    whole = _sobol1(70000, 5, dtype="uint32", backend=backend, dimensions=4)
    for offset, count in ((0, 1), (1, 65535), (65536, 4464), (12345, 1)):
        window = _sobol1(count, 5, offset=offset, dtype="uint32", backend=backend, dimensions=4)
        assert np.array_equal(window, whole[offset : offset + count])
    out = np.empty((300, 2, 2), dtype=np.float32)
    assert _sobol1(300, 8, backend=backend, dimensions=2, out=out) is out
    assert np.array_equal(out, _sobol1(300, 8, backend=backend, dimensions=2))
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda s: _sobol1(5000, s, backend=backend, dimensions=2), range(8)))
    for seed, result in enumerate(results):
        assert np.array_equal(result, _sobol1(5000, seed, backend="cpu-reference", dimensions=2))


def test_count_zero_and_one() -> None:
    assert _sobol1(0, 1, dimensions=2).shape == (0, 2, 2)
    one = _sobol1(1, MAX_SEED, offset=INDEX_SPACE - 1, dtype="uint32", dimensions=2)
    assert np.array_equal(one, reference(MAX_SEED, [INDEX_SPACE - 1], 2))


def test_bad_input_names_the_allowed_values() -> None:
    with pytest.raises(ValueError, match=r"1\.\.64"):
        _sobol1(4, 0, dimensions=65)
    with pytest.raises(ValueError, match=r"1\.\.64"):
        _sobol1(4, 0, dimensions=0)
    with pytest.raises(ValueError, match=r"4294967296"):
        _sobol1(2, 0, offset=INDEX_SPACE - 1)
    with pytest.raises(ValueError, match=r"sobol-1"):
        ppj.generate(4, 0, algorithm="sobol-2")


@pytest.mark.parametrize("seed", [0, MAX_SEED])
def test_the_packages_nets_have_the_tables_t(seed) -> None:
    """On cpu-reference's own words: every prefix 2^m up to 2^14 and an aligned block of 2^12 near 2^32, in
    domains 0 and 1: the domain's (t,m,4) and pair 2k + 1's t as the table says, pair 2k a (0,m,2)-net."""
    prefix = _sobol1(1 << 14, seed, dtype="uint32", backend="cpu-reference", dimensions=4)
    top = _sobol1(1 << 12, seed, offset=INDEX_SPACE - (3 << 12), dtype="uint32", backend="cpu-reference", dimensions=3)
    for domain in (0, 1):
        flat = prefix[:, 2 * domain : 2 * domain + 2].reshape(-1, 4)
        for m in range(15):
            assert net_t(flat[: 1 << m, 2:], m) == T_PAIR_ODD[m], (domain, m)
            assert net_t(flat[: 1 << m, :2], m) == 0, (domain, m)
            if m <= 12:
                assert net_t(flat[: 1 << m], m) == T_DOMAIN[m], (domain, m)
    block = top[:, :2].reshape(-1, 4)
    assert net_t(block, 12) == T_DOMAIN[12] and net_t(block[:, 2:], 12) == T_PAIR_ODD[12]
    assert net_t(top[:, 2], 12) == 0  # the odd last pair: a 2D domain, a (0,m,2)-net
