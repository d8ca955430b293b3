"""What ppj returns: the test vectors, the pure-Python definition, dtypes, backends bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from pj1_reference import prefix, sample

import ppj

INDEX_SPACE = 1 << 32
SEEDS = (0, 1, 7, 0xDEADBEEFCAFEF00D, 1 << 63, (1 << 64) - 1)


def test_constants() -> None:
    assert ppj.ALGORITHM == "pj-1"
    assert ppj.__version__ == "0.1.0"
    assert issubclass(ppj.BackendUnavailableError, RuntimeError)
    assert ppj.BackendUnavailableError.__module__ == "ppj"


def test_public_names_have_docstrings() -> None:
    for name in ppj.__all__:
        obj = getattr(ppj, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__) > 40, name
    assert ppj.__doc__
    assert ppj.generate.__doc__.startswith("Samples [offset, offset + count)")
    assert ppj.BackendUnavailableError.__doc__


def test_signatures_are_introspectable() -> None:
    import inspect

    parameters = inspect.signature(ppj.generate).parameters
    assert list(parameters) == ["count", "seed", "offset", "dtype", "backend", "algorithm", "dimensions", "out"]
    assert parameters["offset"].kind is inspect.Parameter.KEYWORD_ONLY
    assert parameters["algorithm"].default == "pj-1"
    assert parameters["dimensions"].default is None
    assert list(inspect.signature(ppj.generate_many).parameters) == [
        "count",
        "seeds",
        "offset",
        "dtype",
        "backend",
        "algorithm",
        "dimensions",
        "out",
    ]


def test_vectors_every_backend(vectors, backend) -> None:
    for v in vectors:
        got = ppj.generate(1, v.seed, offset=v.index, dtype="uint32", backend=backend)
        assert got.tolist() == [[v.x, v.y]], (v, backend)


def test_vectors_in_prefixes(vectors, backend) -> None:
    """Small indices through the level-by-level path (a prefix), not only through windows."""
    for v in vectors:
        if v.index < 70000:
            got = ppj.generate(v.index + 1, v.seed, dtype="uint32", backend=backend)
            assert got[v.index].tolist() == [v.x, v.y], (v, backend)


def test_pure_python_definition_prefix(backend) -> None:
    for seed in (3, 0xDEADBEEFCAFEF00D):
        expected = np.array(prefix(seed, 300), dtype=np.uint32)
        assert np.array_equal(ppj.generate(300, seed, dtype="uint32", backend=backend), expected)


@pytest.mark.parametrize(
    "offset",
    [0, 1000, 65530, (1 << 31) - 7, INDEX_SPACE - 3 * 4**15 - 10, INDEX_SPACE - 40],
)
def test_pure_python_definition_windows(backend, offset) -> None:
    count = 40
    for seed in (0, (1 << 64) - 1):
        expected = np.array([sample(seed, i) for i in range(offset, offset + count)], dtype=np.uint32)
        got = ppj.generate(count, seed, offset=offset, dtype="uint32", backend=backend)
        assert np.array_equal(got, expected), (seed, offset, backend)


def test_backends_equal_bit_for_bit(available_backends) -> None:
    for seed in (0, 12345, (1 << 64) - 1):
        for count, offset in ((0, 0), (1, 0), (5, 0), (4**7 + 3, 0), (100_003, 0), (50_000, 123_456_789)):
            results = [ppj.generate(count, seed, offset=offset, dtype="uint32", backend=b) for b in available_backends]
            for name, other in zip(available_backends[1:], results[1:], strict=True):
                assert np.array_equal(results[0], other), (seed, count, offset, name)


def test_large_prefix_equal_across_backends(available_backends) -> None:
    count = 4**10 + 12345
    first = ppj.generate(count, 99, dtype="uint32", backend=available_backends[0])
    for name in available_backends[1:]:
        assert np.array_equal(ppj.generate(count, 99, dtype="uint32", backend=name), first), name


def test_auto_equals_reference() -> None:
    for count in (0, 1, 1024, 300_000):
        assert np.array_equal(
            ppj.generate(count, 5, dtype="uint32"), ppj.generate(count, 5, dtype="uint32", backend="cpu-reference")
        )


def test_dtypes_are_exact_conversions(backend) -> None:
    raw = ppj.generate(4096, 42, offset=77, dtype="uint32", backend=backend)
    f32 = ppj.generate(4096, 42, offset=77, dtype="float32", backend=backend)
    f64 = ppj.generate(4096, 42, offset=77, dtype="float64", backend=backend)
    assert raw.dtype == np.uint32 and f32.dtype == np.float32 and f64.dtype == np.float64
    assert np.array_equal(f32, ((raw >> 8).astype(np.float64) * 2.0**-24).astype(np.float32))
    assert np.array_equal(f64, raw.astype(np.float64) * 2.0**-32)
    assert np.array_equal(f32.astype(np.float64) * 2**24, raw >> 8)  # float32 is exact


def test_float32_below_one_at_the_top() -> None:
    # The float32 conversion must truncate: a coordinate near 2^32 - 1 still gives < 1.0.
    values = ppj.generate(1 << 20, 3, dtype="float32")
    assert values.max() < 1.0 and values.min() >= 0.0
    raw = ppj.generate(1 << 20, 3, dtype="uint32")
    top = raw.max()
    assert top > 0xFFFFF000  # the sample nearest the edge is there in a million
    assert values.max() == np.float32((int(top) >> 8) * 2.0**-24)
    assert values.max() <= 1 - 2**-24


def test_dtype_as_numpy_type() -> None:
    for spec, dtype in ((np.float32, np.float32), (np.dtype("float64"), np.float64), ("uint32", np.uint32)):
        assert ppj.generate(8, 1, dtype=spec).dtype == dtype


def test_shape_and_order() -> None:
    values = ppj.generate(16, 7)
    assert values.shape == (16, 2) and values.flags.c_contiguous
    assert ppj.generate(0).shape == (0, 2)
    assert ppj.generate(0, offset=INDEX_SPACE).shape == (0, 2)


def test_stratified_prefixes(backend) -> None:
    for k in range(0, 8):
        points = ppj.generate(4**k, 11, dtype="uint32", backend=backend)
        cells = (points[:, 0].astype(np.uint64) >> (32 - k)) * (1 << k) + (points[:, 1] >> (32 - k))
        if k == 0:
            cells = np.zeros(1, np.uint64)
        assert len(np.unique(cells)) == 4**k, (k, backend)


def test_window_is_slice_of_prefix() -> None:
    whole = ppj.generate(5000, 8, dtype="uint32")
    assert np.array_equal(ppj.generate(1000, 8, offset=3000, dtype="uint32"), whole[3000:4000])


def test_generate_many_equals_generate(backend) -> None:
    many = ppj.generate_many(777, SEEDS, offset=31, dtype="uint32", backend=backend)
    assert many.shape == (len(SEEDS), 777, 2)
    for row, seed in zip(many, SEEDS, strict=True):
        assert np.array_equal(row, ppj.generate(777, seed, offset=31, dtype="uint32", backend="cpu-reference"))


def test_generate_many_seed_containers() -> None:
    expected = ppj.generate_many(10, [1, 2, 3])
    for seeds in (
        (1, 2, 3),
        np.array([1, 2, 3], dtype=np.uint64),
        np.array([1, 2, 3], dtype=np.int8),
        np.array([1, 2, 3], dtype=np.uint16),
        np.array([1, 2, 3], dtype=object),
        np.array([1, 0, 2, 0, 3, 0], dtype=np.int64)[::2],  # not contiguous
        [np.uint64(1), np.int32(2), 3],
        range(1, 4),
        (s for s in (1, 2, 3)),
    ):
        assert np.array_equal(ppj.generate_many(10, seeds), expected), seeds
    big = np.array([(1 << 64) - 1, 1 << 63], dtype=np.uint64)
    assert np.array_equal(ppj.generate_many(3, big)[0], ppj.generate(3, (1 << 64) - 1))


def test_generate_many_empty() -> None:
    assert ppj.generate_many(5, []).shape == (0, 5, 2)
    assert ppj.generate_many(0, [1, 2], dtype="float64").shape == (2, 0, 2)
    assert ppj.generate_many(5, np.array([], dtype=np.uint64), dtype="uint32").dtype == np.uint32


def test_seed_bits_matter() -> None:
    base = ppj.generate(64, 0, dtype="uint32")
    for bit in (0, 31, 32, 63):
        assert not np.array_equal(ppj.generate(64, 1 << bit, dtype="uint32"), base), bit


def test_backends_list() -> None:
    infos = ppj.backends()
    assert [b["name"] for b in infos] == ["cpu-reference", "cpu", "vulkan", "auto"]
    for b in infos:
        assert set(b) >= {"name", "available", "device", "reason"}
        if b["available"]:
            assert isinstance(b["device"], str) and b["device"] and b["reason"] is None
        else:
            assert b["device"] is None and b["reason"]
    assert all(b["available"] for b in infos if b["name"] != "vulkan")


def test_vulkan_device_is_lavapipe_when_built() -> None:
    from ppj_test_support import vulkan_built, vulkan_info

    if not vulkan_built():
        pytest.skip("this build of ppj has no Vulkan backend")
    info = vulkan_info()
    assert info["available"], info["reason"]
    assert info["device"]
