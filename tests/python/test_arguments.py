"""Argument checking: the right exception, and a message naming the argument and its range."""

from __future__ import annotations

import re

import numpy as np
import pytest

import ppj

INDEX_SPACE = 1 << 32
MAX_SEED = (1 << 64) - 1


@pytest.mark.parametrize(
    "count",
    [1.0, 16.0, np.float32(4), np.float64(4), "16", b"16", None, [4], 4 + 0j],
)
def test_count_wrong_type(count) -> None:
    with pytest.raises(TypeError, match=r"^count must be an integer \(int or numpy integer\); got "):
        ppj.generate(count)


@pytest.mark.parametrize("count", [True, False, np.bool_(True), np.bool_(False)])
def test_count_bool(count) -> None:
    with pytest.raises(TypeError, match=r"^count must be an integer, not bool$"):
        ppj.generate(count)


@pytest.mark.parametrize("count", [-1, -(1 << 70), INDEX_SPACE + 1, 1 << 64, 1 << 100, np.int64(-3)])
def test_count_out_of_range(count) -> None:
    with pytest.raises(ValueError, match=re.escape(f"count must be in 0..4294967296 (2^32); got {int(count)}")):
        ppj.generate(count)


@pytest.mark.parametrize(
    "kind", [np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint16, np.uint32, np.uint64, np.intp]
)
def test_numpy_integers_accepted(kind) -> None:
    expected = ppj.generate(5, 3, offset=2)
    assert np.array_equal(ppj.generate(kind(5), kind(3), offset=kind(2)), expected)
    assert np.array_equal(ppj.generate_many(kind(5), [kind(3)], offset=kind(2))[0], expected)


def test_index_objects_accepted() -> None:
    class Index:
        def __index__(self) -> int:
            return 6

    assert ppj.generate(Index(), Index(), offset=Index()).shape == (6, 2)


def test_count_limits_accepted() -> None:
    assert ppj.generate(0).shape == (0, 2)
    assert ppj.generate(1, offset=INDEX_SPACE - 1).shape == (1, 2)


@pytest.mark.parametrize("seed", [-1, MAX_SEED + 1, 1 << 80, -(1 << 80), np.int64(-1)])
def test_seed_out_of_range(seed) -> None:
    message = f"seed must be in 0..18446744073709551615 (2^64 - 1); got {int(seed)}"
    with pytest.raises(ValueError, match=re.escape(message)):
        ppj.generate(4, seed)


@pytest.mark.parametrize("seed", [1.5, "7", None, np.float64(1)])
def test_seed_wrong_type(seed) -> None:
    with pytest.raises(TypeError, match=r"^seed must be an integer \(int or numpy integer\); got "):
        ppj.generate(4, seed)


@pytest.mark.parametrize("seed", [True, np.bool_(False)])
def test_seed_bool(seed) -> None:
    with pytest.raises(TypeError, match=r"^seed must be an integer, not bool$"):
        ppj.generate(4, seed)


def test_seed_limits_accepted() -> None:
    assert ppj.generate(1, MAX_SEED).shape == (1, 2)
    assert ppj.generate(1, np.uint64(MAX_SEED)).tolist() == ppj.generate(1, MAX_SEED).tolist()


@pytest.mark.parametrize("offset", [-1, INDEX_SPACE + 1, 1 << 64])
def test_offset_out_of_range(offset) -> None:
    with pytest.raises(ValueError, match=re.escape(f"offset must be in 0..4294967296 (2^32); got {offset}")):
        ppj.generate(0, offset=offset)


@pytest.mark.parametrize("offset", [2.0, "1", None, True])
def test_offset_wrong_type(offset) -> None:
    with pytest.raises(TypeError, match=r"^offset must be an integer"):
        ppj.generate(1, offset=offset)


@pytest.mark.parametrize(("count", "offset"), [(2, INDEX_SPACE - 1), (INDEX_SPACE, 1), (1, INDEX_SPACE)])
def test_window_past_index_space(count, offset) -> None:
    message = f"offset + count must be at most 4294967296 (2^32), the index space; got offset {offset} + count {count}"
    with pytest.raises(ValueError, match=re.escape(message)):
        ppj.generate(count, offset=offset)
    with pytest.raises(ValueError, match=re.escape(message)):
        ppj.generate_many(count, [1], offset=offset)


@pytest.mark.parametrize("dtype", ["float16", "int32", "", "Float32", "uint64", np.int64, np.dtype("float16"), complex])
def test_dtype_unknown(dtype) -> None:
    with pytest.raises(ValueError, match=r"^dtype must be one of float32, float64, uint32; got '"):
        ppj.generate(4, dtype=dtype)
    with pytest.raises(ValueError, match=r"^dtype must be one of float32, float64, uint32; got '"):
        ppj.generate_many(4, [1], dtype=dtype)


@pytest.mark.parametrize(
    ("dtype", "name"),
    [
        ("f4", "float32"),
        ("f", "float32"),
        ("=f4", "float32"),
        ("single", "float32"),
        (np.float32, "float32"),
        (np.dtype("float32"), "float32"),
        ("f8", "float64"),
        ("d", "float64"),
        ("double", "float64"),
        ("float", "float64"),
        (float, "float64"),
        (np.float64, "float64"),
        ("u4", "uint32"),
        ("I", "uint32"),
        ("uintc", "uint32"),
        (np.uint32, "uint32"),
        (np.dtype("=u4"), "uint32"),
    ],
)
def test_dtype_numpy_spellings_accepted(dtype, name) -> None:
    # Whatever numpy.dtype() takes for one of the three dtypes is that dtype.
    assert np.dtype(dtype) == np.dtype(name)
    expected = ppj.generate(9, 4, offset=2, dtype=name)
    got = ppj.generate(9, 4, offset=2, dtype=dtype)
    assert got.dtype == np.dtype(name) and np.array_equal(got, expected)
    many = ppj.generate_many(9, [4, 5], offset=2, dtype=dtype)
    assert many.dtype == np.dtype(name) and np.array_equal(many[0], expected)
    assert ppj.generate(9, 4, offset=2, dtype=dtype, out=np.empty((9, 2), name)).dtype == np.dtype(name)


@pytest.mark.parametrize(
    ("dtype", "given"),
    [
        ("f2", "'f2' (numpy: float16)"),
        ("uint", "'uint' (numpy: uint64)"),
        ("i4", "'i4' (numpy: int32)"),
        ("F4", "'F4'"),
    ],
)
def test_dtype_unknown_says_what_numpy_made_of_it(dtype, given) -> None:
    message = f"dtype must be one of float32, float64, uint32; got {given} (numpy.dtype() spellings of the three"
    with pytest.raises(ValueError, match=re.escape(message)):
        ppj.generate(4, dtype=dtype)


@pytest.mark.parametrize("dtype", [None, 5, object()])
def test_dtype_wrong_type(dtype) -> None:
    with pytest.raises(TypeError, match=r"^dtype must be one of 'float32', 'float64', 'uint32'"):
        ppj.generate(4, dtype=dtype)


def test_dtype_byte_order() -> None:
    with pytest.raises(ValueError, match=r"^dtype must be in native byte order; got >f4$"):
        ppj.generate(4, dtype=np.dtype(">f4"))


@pytest.mark.parametrize("backend", ["gpu", "", "CPU", "vulkan ", "cuda"])
def test_backend_unknown(backend) -> None:
    message = f"backend must be one of cpu-reference, cpu, vulkan, auto; got '{backend}'"
    with pytest.raises(ValueError, match=re.escape(message)):
        ppj.generate(4, backend=backend)
    with pytest.raises(ValueError, match=re.escape(message)):
        ppj.generate_many(4, [1], backend=backend)


@pytest.mark.parametrize("backend", [None, 1, b"cpu"])
def test_backend_wrong_type(backend) -> None:
    with pytest.raises(TypeError, match=r"^backend must be a str, one of 'cpu-reference', 'cpu', 'vulkan', 'auto'"):
        ppj.generate(4, backend=backend)


def test_unknown_backend_checked_before_allocating() -> None:
    # 2^32 samples would be 32 GiB: the bad name must fail first, at once.
    with pytest.raises(ValueError, match="backend must be one of"):
        ppj.generate(INDEX_SPACE, backend="nope")


def test_keyword_only_and_unknown_keywords() -> None:
    # Every wrong call is a TypeError in the terms of the signature, never pybind11's generic one.
    with pytest.raises(
        TypeError,
        match=r"^generate\(\) takes 2 positional arguments \(count, seed\) but 3 were given; "
        r"offset, dtype, backend, algorithm, dimensions, out are keyword-only, "
        r"e\.g\. generate\(count, seed, offset=\.\.\.\)$",
    ):
        ppj.generate(16, 7, 3)  # offset is keyword-only
    with pytest.raises(TypeError, match=r"^generate_many\(\) takes 2 positional arguments \(count, seeds\) but 3"):
        ppj.generate_many(4, [1], 0)
    with pytest.raises(
        TypeError,
        match=r"^generate\(\) got an unexpected keyword argument 'sead'; "
        r"its arguments are count, seed, offset, dtype, backend, algorithm, dimensions, out$",
    ):
        ppj.generate(4, sead=1)
    with pytest.raises(TypeError, match=r"^generate\(\) missing required argument 'count'$"):
        ppj.generate()
    with pytest.raises(TypeError, match=r"^generate_many\(\) missing required argument 'seeds'$"):
        ppj.generate_many(4)
    with pytest.raises(TypeError, match=r"^generate\(\) got multiple values for argument 'seed'$"):
        ppj.generate(4, 1, seed=2)
    with pytest.raises(TypeError, match=r"^generate_many\(\) got an unexpected keyword argument 'outt'"):
        ppj.generate_many(4, [1], outt=None)
    with pytest.raises(TypeError, match=r"backends\(\) takes no arguments \(1 given\)$"):
        ppj.backends(1)


def test_every_argument_by_keyword() -> None:
    # Keywords built at run time (not interned) bind as well as literal ones.
    names = ["".join(["co", "unt"]), "".join(["se", "ed"]), "".join(["off", "set"])]
    kwargs = dict(zip(names, [5, 9, 3], strict=True))
    assert np.array_equal(ppj.generate(**kwargs, dtype="uint32"), ppj.generate(5, 9, offset=3, dtype="uint32"))
    many = ppj.generate_many(seeds=[9], count=5, offset=3, dtype="uint32", backend="cpu", out=None)
    assert np.array_equal(many[0], ppj.generate(5, 9, offset=3, dtype="uint32"))
    padded = ppj.generate(**kwargs, dtype="uint32", **{"".join(["algo", "rithm"]): "pmj02-1", "dimensions": 2})
    assert np.array_equal(padded, ppj.generate(5, 9, offset=3, dtype="uint32", algorithm="pmj02-1", dimensions=2))


@pytest.mark.parametrize(
    ("seeds", "error", "pattern"),
    [
        (5, TypeError, r"^seeds must be a sequence of integers \(for one seed use ppj.generate\); got int$"),
        (np.uint64(5), TypeError, r"^seeds must be a sequence of integers \(for one seed use ppj.generate\)"),
        (1.5, TypeError, r"^seeds must be a sequence of integers \(for one seed use ppj.generate\); got float$"),
        ("123", TypeError, r"^seeds must be a sequence of integers; got str$"),
        (b"12", TypeError, r"^seeds must be a sequence of integers; got bytes$"),
        (None, TypeError, r"^seeds must be a sequence of integers; got NoneType$"),
        ([1, 2.5], TypeError, r"^seeds\[1\] must be an integer \(int or numpy integer\); got float$"),
        ([1, True], TypeError, r"^seeds\[1\] must be an integer, not bool$"),
        ([0, 1, -1], ValueError, r"^seeds\[2\] must be in 0..18446744073709551615 \(2\^64 - 1\); got -1$"),
        (
            [1 << 64],
            ValueError,
            r"^seeds\[0\] must be in 0..18446744073709551615 \(2\^64 - 1\); got 18446744073709551616$",
        ),
        (np.array([3, -4]), ValueError, r"^seeds\[1\] must be in 0..18446744073709551615 \(2\^64 - 1\); got -4$"),
        (np.array([1.0, 2.0]), TypeError, r"^seeds must hold integers; got an array of float64$"),
        (np.array([True]), TypeError, r"^seeds must hold integers; got an array of bool$"),
        (np.array(["1"]), TypeError, r"^seeds must hold integers; got an array of <U1$"),
        (
            np.zeros((2, 2), np.uint64),
            ValueError,
            r"^seeds must be a 1-D sequence or array of integers; got an array of shape \(2, 2\)$",
        ),
        (
            np.array(5, np.uint64),
            ValueError,
            r"^seeds must be a 1-D sequence or array of integers; got an array of shape \(\)$",
        ),
        (np.array([1, "a"], dtype=object), TypeError, r"^seeds\[1\] must be an integer"),
    ],
)
def test_seeds_errors(seeds, error, pattern) -> None:
    with pytest.raises(error, match=pattern):
        ppj.generate_many(4, seeds)


def test_generate_many_count_errors() -> None:
    with pytest.raises(TypeError, match=r"^count must be an integer"):
        ppj.generate_many(4.0, [1])
    with pytest.raises(ValueError, match=r"^count must be in 0..4294967296"):
        ppj.generate_many(-1, [1])
    with pytest.raises(ValueError, match=r"^offset must be in 0..4294967296"):
        ppj.generate_many(1, [1], offset=-1)


def test_errors_are_the_documented_classes() -> None:
    # ValueError and TypeError, nothing more exotic (e.g. OverflowError) for big ints.
    for call in (
        lambda: ppj.generate(1 << 200),
        lambda: ppj.generate(1, 1 << 200),
        lambda: ppj.generate(1, -(1 << 200)),
    ):
        with pytest.raises(ValueError, match=r"must be in 0\.\.") as info:
            call()
        assert type(info.value) is ValueError
