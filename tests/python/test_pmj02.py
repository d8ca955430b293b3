"""pmj02-1 and padded dimensions through the package: bit identity with the prose reimplementation
(tests/python/pmj02_reference.py) on small cases for every backend, the doc's vectors, nets, shapes,
generate_many, windows, threads, dtypes and bad input."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from doc_tables import load_table
from pmj02_reference import owen_hash, padded_sample, pmj02_key, pmj02_sample

import ppj

MAX_SEED = (1 << 64) - 1
INDEX_SPACE = 1 << 32
SEEDS = (0, 7, 0xDEADBEEFCAFEF00D, MAX_SEED)


def net_failures(xy: np.ndarray, m: int) -> int:
    """Cells of every 2^a x 2^(m-a) grid not holding exactly one of the 2^m uint32 points xy."""
    x = xy[:, 0].astype(np.uint64)
    y = xy[:, 1].astype(np.uint64)
    failures = 0
    for a in range(m + 1):
        b = m - a
        cx = x >> np.uint64(32 - a) if a else np.zeros_like(x)
        cy = y >> np.uint64(32 - b) if b else np.zeros_like(y)
        counts = np.bincount((cx << np.uint64(b) | cy).astype(np.int64), minlength=1 << m)
        failures += int(np.count_nonzero(counts != 1))
    return failures


def test_algorithm_names() -> None:
    assert ppj.ALGORITHMS == ("pj-1", "pmj02-1", "sobol-1")
    assert ppj.ALGORITHM == "pj-1"
    assert "ALGORITHMS" in ppj.__all__


@pytest.mark.parametrize(("offset", "count"), [(0, 40), (INDEX_SPACE - 20, 20), ((1 << 31) - 10, 20)])
def test_pmj02_equals_the_prose_reimplementation(backend, offset, count) -> None:
    for seed in SEEDS:
        got = ppj.generate(count, seed, offset=offset, dtype="uint32", backend=backend, algorithm="pmj02-1")
        expected = [list(pmj02_sample(seed, offset + i)) for i in range(count)]
        assert got.tolist() == expected, (backend, seed, offset)


@pytest.mark.parametrize("algorithm", ["pj-1", "pmj02-1"])
def test_padded_equals_the_prose_reimplementation(backend, algorithm) -> None:
    for seed in (7, MAX_SEED):
        for offset, count in ((5, 12), (INDEX_SPACE - 4, 4)):
            got = ppj.generate(
                count, seed, offset=offset, dtype="uint32", backend=backend, algorithm=algorithm, dimensions=3
            )
            assert got.shape == (count, 3, 2)
            expected = [[list(padded_sample(algorithm, seed, d, offset + i)) for d in range(3)] for i in range(count)]
            assert got.tolist() == expected, (backend, algorithm, seed, offset)


def test_vectors_of_the_algorithm_doc(backend) -> None:
    for seed, index, x, y in ((int(cell, 0) for cell in row) for row in load_table("pmj02-vectors", 4)):
        got = ppj.generate(1, seed, offset=index, dtype="uint32", backend=backend, algorithm="pmj02-1")
        assert got.tolist() == [[x, y]], (backend, seed, index)
    rows = load_table("padded-vectors", 6)
    for algorithm, *numbers in rows[::5]:
        seed, pair, index, x, y = (int(cell, 0) for cell in numbers)
        got = ppj.generate(
            1, seed, offset=index, dtype="uint32", backend=backend, algorithm=algorithm, dimensions=pair + 1
        )
        assert got[0, pair].tolist() == [x, y], (backend, algorithm, seed, pair, index)


def test_prefixes_are_nets(backend) -> None:
    for seed in (0, MAX_SEED):
        xy = ppj.generate(1 << 16, seed, dtype="uint32", backend=backend, algorithm="pmj02-1")
        for m in range(17):
            assert net_failures(xy[: 1 << m], m) == 0, (backend, seed, m)
        # Every pair of a padded request: its own net at every 2^m prefix.
        padded = ppj.generate(1 << 12, seed, dtype="uint32", backend=backend, algorithm="pmj02-1", dimensions=3)
        for d in range(3):
            for m in range(13):
                assert net_failures(padded[: 1 << m, d], m) == 0, (backend, seed, d, m)
    # pj-1 is stratified on the square grid only: not a net.
    assert net_failures(ppj.generate(1 << 12, 1, dtype="uint32", backend=backend), 12) > 100


def test_backends_agree_and_auto_matches() -> None:
    for algorithm in ppj.ALGORITHMS:
        for dimensions in (None, 5):
            runs = [
                ppj.generate(
                    3000, 11, offset=123, dtype="uint32", backend=b, algorithm=algorithm, dimensions=dimensions
                )
                for b in ("cpu-reference", "cpu", "vulkan", "auto")
            ]
            for other in runs[1:]:
                assert np.array_equal(other, runs[0]), (algorithm, dimensions)


@pytest.mark.parametrize("algorithm", ["pj-1", "pmj02-1"])
def test_dimensions_shapes(algorithm) -> None:
    assert ppj.generate(10, algorithm=algorithm).shape == (10, 2)
    for d in (1, 2, 64):
        assert ppj.generate(10, 3, algorithm=algorithm, dimensions=d).shape == (10, d, 2)
        assert ppj.generate(0, algorithm=algorithm, dimensions=d).shape == (0, d, 2)
        assert ppj.generate_many(10, [1, 2, 3], algorithm=algorithm, dimensions=d).shape == (3, 10, d, 2)
        assert ppj.generate_many(10, [], algorithm=algorithm, dimensions=d).shape == (0, 10, d, 2)
    plain = ppj.generate(500, 9, offset=77, algorithm=algorithm, dtype="float64")
    one = ppj.generate(500, 9, offset=77, algorithm=algorithm, dtype="float64", dimensions=1)
    assert np.array_equal(one[:, 0], plain)
    padded = ppj.generate(500, 9, offset=77, algorithm=algorithm, dtype="float64", dimensions=4)
    assert np.array_equal(padded[:, 0], plain)  # pair 0 is the plain sequence
    assert not np.array_equal(padded[:, 1], plain)
    # A numpy integer is taken wherever an int is.
    assert ppj.generate(4, algorithm=algorithm, dimensions=np.int64(3)).shape == (4, 3, 2)


@pytest.mark.parametrize(("algorithm", "dimensions"), [("pmj02-1", None), ("pmj02-1", 4), ("pj-1", 4)])
def test_generate_many_equals_generate(algorithm, dimensions) -> None:
    seeds = [0, 1, MAX_SEED, 0x8000000000000000]
    for offset, count in ((0, 1000), (12, 300), (INDEX_SPACE - 5, 5)):
        kwargs = {"offset": offset, "dtype": "uint32", "algorithm": algorithm, "dimensions": dimensions}
        batch = ppj.generate_many(count, np.array(seeds, dtype=np.uint64), **kwargs)
        for j, seed in enumerate(seeds):
            assert np.array_equal(batch[j], ppj.generate(count, seed, **kwargs)), (seed, offset)
        out = np.empty_like(batch)
        assert ppj.generate_many(count, seeds, out=out, **kwargs) is out
        assert np.array_equal(out, batch)


@pytest.mark.parametrize("dimensions", [None, 3])
def test_windows_equal_slices_of_the_prefix(backend, dimensions) -> None:
    prefix = ppj.generate(70000, 5, dtype="uint32", backend=backend, algorithm="pmj02-1", dimensions=dimensions)
    for offset, count in ((1, 1), (1, 100), (4, 12), (1000, 3000), (65533, 4467)):
        window = ppj.generate(
            count, 5, offset=offset, dtype="uint32", backend=backend, algorithm="pmj02-1", dimensions=dimensions
        )
        assert np.array_equal(window, prefix[offset : offset + count]), (offset, count)


def test_threads_give_the_serial_results() -> None:
    jobs = [(algorithm, seed, d) for algorithm in ppj.ALGORITHMS for seed in range(6) for d in (None, 2)]

    def one(job):
        algorithm, seed, dimensions = job
        return ppj.generate(20000 + seed, seed, offset=seed * 3, algorithm=algorithm, dimensions=dimensions)

    serial = [one(job) for job in jobs]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(one, jobs * 2))
    for got, want in zip(parallel, serial * 2, strict=True):
        assert np.array_equal(got, want)


@pytest.mark.parametrize("dimensions", [None, 3])
def test_dtypes_are_the_conversion_of_the_raw_coordinates(backend, dimensions) -> None:
    kwargs = {"backend": backend, "algorithm": "pmj02-1", "dimensions": dimensions}
    raw = ppj.generate(1 << 14, 3, dtype="uint32", **kwargs)
    f32 = ppj.generate(1 << 14, 3, dtype="float32", **kwargs)
    f64 = ppj.generate(1 << 14, 3, dtype="float64", **kwargs)
    assert f32.dtype == np.float32 and f64.dtype == np.float64
    assert np.array_equal(f64, raw.astype(np.float64) * 2.0**-32)
    assert np.array_equal(f32, ((raw >> 8).astype(np.float64) * 2.0**-24).astype(np.float32))


def index_with_top_x(seed: int, bits: int) -> int:
    """The index i < 2^bits whose pmj02-1 x has its top `bits` bits set (one exists: a net on 2^bits).

    x = rev(owen_hash(i, kx)), and bit k of owen_hash depends on bits 0..k of i and flips with bit k,
    so i is found bit by bit, lowest first.
    """
    kx, _ = pmj02_key(seed)
    index = 0
    for k in range(bits):
        if not (owen_hash(index, kx) >> k) & 1:
            index |= 1 << k
    return index


def test_float32_is_never_one(backend) -> None:
    # x >= 1 - 2^-25: a double or a rounding conversion would give 1.0; float32 truncates to 1 - 2^-24.
    for seed in SEEDS:
        index = index_with_top_x(seed, 25)
        kwargs = {"offset": index, "backend": backend, "algorithm": "pmj02-1"}
        assert ppj.generate(1, seed, dtype="uint32", **kwargs)[0, 0] >= (1 << 32) - (1 << 7)
        assert np.float32(ppj.generate(1, seed, dtype="float64", **kwargs)[0, 0]) == 1.0  # why truncation matters
        x = ppj.generate(1, seed, dtype="float32", **kwargs)[0, 0]
        assert x < 1.0 and x == np.float32(1 - 2.0**-24), (backend, seed)
    assert ppj.generate(1 << 20, 1, algorithm="pmj02-1", backend=backend, dimensions=2).max() < 1.0


@pytest.mark.parametrize("function", ["generate", "generate_many"])
def test_bad_input(function) -> None:
    call = getattr(ppj, function)
    first = (4,) if function == "generate" else (4, [1, 2])
    for bad in ("pmj02", "PJ-1", "", "sobol"):
        with pytest.raises(ValueError, match=r"algorithm must be one of pj-1, pmj02-1, sobol-1; got '"):
            call(*first, algorithm=bad)
    for bad in (None, 1, b"pj-1"):
        with pytest.raises(TypeError, match=r"algorithm must be a str, one of 'pj-1', 'pmj02-1'"):
            call(*first, algorithm=bad)
    for bad in (0, 65, -1, 1 << 70):
        with pytest.raises(ValueError, match=r"dimensions must be in 1\.\.64; got " + str(bad)):
            call(*first, dimensions=bad)
    for bad in (True, 2.0, "3"):
        with pytest.raises(TypeError, match=r"dimensions must be an integer in 1\.\.64 or None"):
            call(*first, dimensions=bad)


def test_out_must_have_the_padded_shape() -> None:
    with pytest.raises(ValueError, match=r"out must have shape \(count, dimensions, 2\) = \(4, 3, 2\); got \(4, 2\)"):
        ppj.generate(4, dimensions=3, out=np.zeros((4, 2), np.float32))
    with pytest.raises(ValueError, match=r"out must have shape \(count, 2\) = \(4, 2\); got \(4, 3, 2\)"):
        ppj.generate(4, out=np.zeros((4, 3, 2), np.float32))
    with pytest.raises(ValueError, match=r"\(len\(seeds\), count, dimensions, 2\) = \(2, 4, 3, 2\); got \(2, 4, 2\)"):
        ppj.generate_many(4, [1, 2], dimensions=3, out=np.zeros((2, 4, 2), np.float32))
    out = np.zeros((4, 3, 2), np.float32)
    assert ppj.generate(4, 9, algorithm="pmj02-1", dimensions=3, out=out) is out
    assert np.array_equal(out, ppj.generate(4, 9, algorithm="pmj02-1", dimensions=3))
