"""sobol-1 through the binding: ppj.generate and ppj.generate_many with algorithm="sobol-1" on every
backend give the test vectors of docs/ALGORITHM.md and cpu-reference's bits, in every shape and dtype;
pair 0, the even pairs and the plain shape are pmj02-1's."""

from __future__ import annotations

import numpy as np
import pytest
from doc_tables import load_table

import ppj

INDEX_SPACE = ppj.INDEX_SPACE
MAX_SEED = ppj.MAX_SEED


def test_the_name_is_listed_and_parsed() -> None:
    assert "sobol-1" in ppj.ALGORITHMS
    assert ppj.ALGORITHM == "pj-1"
    with pytest.raises(ValueError, match="pj-1, pmj02-1, sobol-1"):
        ppj.generate(4, 0, algorithm="sobol-2")


def test_vectors_of_the_algorithm_doc(backend: str) -> None:
    rows = load_table("sobol-vectors", 5)
    assert len(rows) >= 60
    for seed, index, pair, x, y in rows:
        got = ppj.generate(
            1,
            int(seed, 0),
            offset=int(index),
            dtype="uint32",
            backend=backend,
            algorithm="sobol-1",
            dimensions=int(pair) + 1,
        )
        assert got.shape == (1, int(pair) + 1, 2)
        assert got[0, int(pair)].tolist() == [int(x, 0), int(y, 0)], (seed, index, pair)


@pytest.mark.parametrize("dimensions", [None, 1, 2, 3, 4, 7, 64])
@pytest.mark.parametrize(("offset", "count"), [(0, 1), (0, 1000), (13, 257), (INDEX_SPACE - 33, 33)])
@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
def test_every_backend_equals_cpu_reference(
    backend: str, dimensions: int | None, offset: int, count: int, dtype: str
) -> None:
    for seed in (0, MAX_SEED):
        kwargs = {"offset": offset, "dtype": dtype, "algorithm": "sobol-1", "dimensions": dimensions}
        got = ppj.generate(count, seed, backend=backend, **kwargs)
        want = ppj.generate(count, seed, backend="cpu-reference", **kwargs)
        assert got.shape == ((count, 2) if dimensions is None else (count, dimensions, 2))
        assert got.dtype == np.dtype(dtype)
        assert np.array_equal(got, want), (backend, seed, dimensions, offset, count, dtype)
        if dtype == "float32":
            assert float(got.max()) < 1.0


def test_pair_0_even_pairs_and_the_plain_shape_are_pmj02(backend: str) -> None:
    kwargs = {"dtype": "uint32", "backend": backend}
    plain = ppj.generate(4096, 9, algorithm="sobol-1", **kwargs)
    assert np.array_equal(plain, ppj.generate(4096, 9, algorithm="pmj02-1", **kwargs))
    sobol = ppj.generate(4096, 9, algorithm="sobol-1", dimensions=5, **kwargs)
    pmj02 = ppj.generate(4096, 9, algorithm="pmj02-1", dimensions=5, **kwargs)
    assert np.array_equal(sobol[:, 0::2], pmj02[:, 0::2])
    assert not np.array_equal(sobol[:, 1], pmj02[:, 1])


def test_batches_and_out(backend: str) -> None:
    seeds = [0, 1, MAX_SEED, 12345]
    many = ppj.generate_many(100, seeds, offset=5, backend=backend, algorithm="sobol-1", dimensions=3)
    assert many.shape == (4, 100, 3, 2)
    for j, seed in enumerate(seeds):
        one = ppj.generate(100, seed, offset=5, backend="cpu-reference", algorithm="sobol-1", dimensions=3)
        assert np.array_equal(many[j], one)
    out = np.empty((64, 2, 2), np.float64)
    got = ppj.generate(64, 3, dtype="float64", backend=backend, algorithm="sobol-1", dimensions=2, out=out)
    assert got is out
    assert np.array_equal(
        out, ppj.generate(64, 3, dtype="float64", backend="cpu-reference", algorithm="sobol-1", dimensions=2)
    )


def test_a_domain_is_a_4d_net() -> None:
    """The first 2^8 samples of a domain: every 2^a x 2^b x 2^c x 2^d box with a + b + c + d = 8 - t holds 2^t
    points for the t of docs/ALGORITHM.md's table at m = 8, and not for t - 1."""
    table = {int(m): int(t) for m, t, _ in load_table("sobol-t", 3)}
    u = ppj.generate(256, 7, dtype="uint32", algorithm="sobol-1", dimensions=2).reshape(256, 4).astype(np.uint64)

    def holds(t: int) -> bool:
        k = 8 - t
        for a in range(k + 1):
            for b in range(k + 1 - a):
                for c in range(k + 1 - a - b):
                    d = k - a - b - c
                    box = np.zeros(256, np.uint64)
                    for column, digits in enumerate((a, b, c, d)):
                        box = (box << np.uint64(digits)) | (u[:, column] >> np.uint64(32 - digits))
                    if not np.all(np.bincount(box.astype(np.int64), minlength=1 << k) == 1 << t):
                        return False
        return True

    assert table[8] == 3
    assert holds(table[8])
    assert not holds(table[8] - 1)
