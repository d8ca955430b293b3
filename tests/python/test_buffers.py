"""Memory: returned arrays own the C++ buffer (no copy), out= writes in place, nothing leaks."""

from __future__ import annotations

import gc
import os
import subprocess
import sys

import numpy as np
import pytest

import ppj


def test_returned_array_owns_its_buffer() -> None:
    values = ppj.generate(1000, 3)
    assert type(values) is np.ndarray
    assert not values.flags.owndata  # the memory belongs to a capsule, not to numpy
    assert type(values.base).__name__ == "PyCapsule"
    assert values.flags.writeable and values.flags.c_contiguous and values.flags.aligned
    first = float(values[0, 0])
    values[0, 0] = 2.0  # writeable, and shared with nothing that a later call returns
    assert float(ppj.generate(1000, 3)[0, 0]) == first


@pytest.mark.parametrize("count", [0, 1, 1024, 100_000])
def test_buffer_alignment(count) -> None:
    for dtype in ("float32", "float64", "uint32"):
        values = ppj.generate(count, 1, dtype=dtype)
        assert values.ctypes.data % 64 == 0
        many = ppj.generate_many(count, [1, 2], dtype=dtype)
        assert many.ctypes.data % 64 == 0 and type(many.base).__name__ == "PyCapsule"


def test_large_buffers_are_page_aligned() -> None:
    assert ppj.generate(1 << 16, 1).ctypes.data % 4096 == 0


def test_each_call_gets_its_own_buffer() -> None:
    a = ppj.generate(64, 1)
    b = ppj.generate(64, 1)
    assert not np.shares_memory(a, b)
    assert np.array_equal(a, b)


@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
def test_out_writes_in_place(dtype, backend) -> None:
    out = np.full((777, 2), 3, dtype=dtype)
    pointer = out.ctypes.data
    result = ppj.generate(777, 9, offset=5, dtype=dtype, backend=backend, out=out)
    assert result is out
    assert out.ctypes.data == pointer
    assert np.array_equal(out, ppj.generate(777, 9, offset=5, dtype=dtype, backend="cpu-reference"))


def test_out_view_into_a_larger_buffer() -> None:
    storage = np.zeros((10, 2), dtype=np.uint32)
    view = storage[2:7]  # C-contiguous rows of a bigger array
    ppj.generate(5, 4, dtype="uint32", out=view)
    assert np.shares_memory(view, storage)
    assert np.array_equal(storage[2:7], ppj.generate(5, 4, dtype="uint32"))
    assert not storage[:2].any() and not storage[7:].any()


def test_out_empty() -> None:
    out = np.empty((0, 2), np.float32)
    assert ppj.generate(0, out=out) is out


@pytest.mark.parametrize(
    ("out", "pattern"),
    [
        (
            np.empty((4, 2), np.float64),
            r"^out must have dtype float32 \(the dtype argument\) in native byte order; got float64$",
        ),
        (np.empty((4, 2), np.int32), r"^out must have dtype float32 .*; got int32$"),
        (np.empty((4, 2), ">f4"), r"^out must have dtype float32 .*; got >f4$"),
        (np.empty((5, 2), np.float32), r"^out must have shape \(count, 2\) = \(4, 2\); got \(5, 2\)$"),
        (np.empty((4, 3), np.float32), r"^out must have shape \(count, 2\) = \(4, 2\); got \(4, 3\)$"),
        (np.empty(8, np.float32), r"^out must have shape \(count, 2\) = \(4, 2\); got \(8,\)$"),
        (np.empty((1, 4, 2), np.float32), r"^out must have shape \(count, 2\) = \(4, 2\); got \(1, 4, 2\)$"),
        (np.empty((2, 4), np.float32).T, r"^out must be C-contiguous \(a row-major array of shape \(4, 2\)\)$"),
        (np.empty((8, 2), np.float32)[::2], r"^out must be C-contiguous"),
        (np.frombuffer(bytes(33), np.float32, offset=1).reshape(4, 2), r"^out must be aligned to its dtype$"),
    ],
)
def test_out_rejected(out, pattern) -> None:
    with pytest.raises(ValueError, match=pattern):
        ppj.generate(4, out=out)


def test_out_read_only() -> None:
    out = np.zeros((4, 2), np.float32)
    out.flags.writeable = False
    with pytest.raises(ValueError, match=r"^out must be writeable; got a read-only array$"):
        ppj.generate(4, out=out)
    assert not out.any()


@pytest.mark.parametrize("out", [[[0.0, 0.0]], (1, 2), 3, "x", memoryview(bytearray(32))])
def test_out_not_an_array(out) -> None:
    with pytest.raises(TypeError, match=r"^out must be a numpy.ndarray or None; got "):
        ppj.generate(1, out=out)


def test_out_dtype_follows_the_dtype_argument() -> None:
    out = np.empty((4, 2), np.uint32)
    assert ppj.generate(4, 2, dtype="uint32", out=out) is out
    assert ppj.generate(4, 2, dtype=np.uint32, out=out) is out


def _resident_bytes() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_no_leak_on_repeated_large_generate() -> None:
    size = 1 << 21  # 16 MiB of float32 pairs per call
    for _ in range(3):  # warm up the allocator and the thread pool
        ppj.generate(size, 1)
    gc.collect()
    before = _resident_bytes()
    for i in range(60):  # ~1 GiB in all: a leak of one buffer per call would show as hundreds of MiB
        values = ppj.generate(size, i)
        many = ppj.generate_many(size // 8, [i, i + 1])
        assert values.shape == (size, 2) and many.shape == (2, size // 8, 2)
        del values, many
    gc.collect()
    grown = _resident_bytes() - before
    assert grown < 48 * 2**20, f"resident memory grew by {grown / 2**20:.1f} MiB"


MIB = 1 << 20


def test_a_freed_large_array_is_reused_for_the_next_one() -> None:
    """Large arrays' buffers are kept when freed (up to PPJ_SPARE_BYTES) and serve the next array of a close size."""
    count = 3 << 20  # 24 MiB of float32 pairs, a size no other test leaves behind
    values = ppj.generate(count, 5)
    address = values.ctypes.data
    before = ppj._core._spares()
    del values
    kept = ppj._core._spares()
    assert kept["blocks"] == before["blocks"] + 1 and kept["bytes"] == before["bytes"] + 24 * MIB
    again = ppj.generate(count, 6)  # every word is written: nothing of seed 5 is left
    assert again.ctypes.data == address
    assert ppj._core._spares() == before
    expected = np.empty_like(again)
    ppj.generate(count, 6, out=expected)
    assert np.array_equal(again, expected)


def test_the_spares_stay_within_their_limit() -> None:
    arrays = [ppj.generate(1 << 21, i) for i in range(8)]  # 8 x 16 MiB, all alive at once
    del arrays
    spares = ppj._core._spares()
    assert spares["limit"] == 64 * MIB
    assert 0 < spares["bytes"] <= spares["limit"] and spares["blocks"] <= 4


@pytest.mark.parametrize(
    ("setting", "limit", "warning"),
    [
        ("0", 0, ""),
        ("8388608", 8 * MIB, ""),
        ("lots", 64 * MIB, "ppj: ignoring PPJ_SPARE_BYTES=lots (allowed: a whole number in 0..1099511627776)"),
    ],
)
def test_spare_bytes_setting(setting: str, limit: int, warning: str, clean_env: dict[str, str]) -> None:
    script = (
        "import ppj\n"
        "a = ppj.generate(1 << 20)\n"  # 8 MiB
        "del a\n"
        "print(ppj._core._spares())\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script],
        env={**clean_env, "PPJ_SPARE_BYTES": setting},
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    kept = 8 * MIB if limit >= 8 * MIB else 0
    assert result.stdout.strip() == str({"blocks": 1 if kept else 0, "bytes": kept, "limit": limit})
    assert result.stderr.strip() == warning


def test_no_leak_on_errors() -> None:
    out = np.empty((1 << 20, 2), np.float64)
    gc.collect()
    before = _resident_bytes()
    for _ in range(2000):
        with pytest.raises(ValueError, match="out must have dtype float32"):
            ppj.generate(1 << 20, out=out)  # wrong dtype for float32
        with pytest.raises(ValueError, match=r"seeds\[1\] must be in"):
            ppj.generate_many(1 << 20, [1, -1])
    gc.collect()
    assert _resident_bytes() - before < 16 * 2**20


def test_allocation_failure_is_memory_error() -> None:
    """64 GiB of float64 samples: more than this machine has, refused at once (never filled)."""
    with open("/proc/meminfo") as meminfo:
        kib = {line.split(":")[0]: int(line.split()[1]) for line in meminfo}
    with open("/proc/sys/vm/overcommit_memory") as policy:
        overcommit = policy.read().strip()
    if (kib["MemTotal"] + kib.get("SwapTotal", 0)) * 1024 >= 64 << 30 or overcommit == "1":
        pytest.skip("this machine could grant 64 GiB: the request would really be filled")
    with pytest.raises(MemoryError, match=r"^cannot allocate 68719476736 bytes for the samples$"):
        ppj.generate(1 << 32, dtype="float64")


@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
def test_generate_many_out_writes_in_place(dtype, backend) -> None:
    seeds = [3, 0, 1 << 63]
    out = np.full((3, 333, 2), 7, dtype=dtype)
    pointer = out.ctypes.data
    result = ppj.generate_many(333, seeds, offset=11, dtype=dtype, backend=backend, out=out)
    assert result is out and out.ctypes.data == pointer
    assert np.array_equal(out, ppj.generate_many(333, seeds, offset=11, dtype=dtype, backend="cpu-reference"))
    empty = np.empty((0, 5, 2), dtype)
    assert ppj.generate_many(5, [], dtype=dtype, out=empty) is empty


@pytest.mark.parametrize(
    ("out", "pattern"),
    [
        (np.empty((2, 4, 2), np.float64), r"^out must have dtype float32 \(the dtype argument\) .*; got float64$"),
        (np.empty((4, 2), np.float32), r"^out must have shape \(len\(seeds\), count, 2\) = \(2, 4, 2\); got \(4, 2\)$"),
        (np.empty((3, 4, 2), np.float32), r"^out must have shape \(len\(seeds\), count, 2\) = \(2, 4, 2\); got \(3, 4"),
        (np.empty((2, 4, 2, 1), np.float32), r"^out must have shape .*; got \(2, 4, 2, 1\)$"),
        (
            np.empty((2, 8, 2), np.float32)[:, ::2],
            r"^out must be C-contiguous \(a row-major array of shape \(2, 4, 2\)\)$",
        ),
        (np.frombuffer(bytes(65), np.float32, offset=1).reshape(2, 4, 2), r"^out must be aligned to its dtype$"),
    ],
)
def test_generate_many_out_rejected(out, pattern) -> None:
    with pytest.raises(ValueError, match=pattern):
        ppj.generate_many(4, [1, 2], out=out)


def test_generate_many_out_errors_are_short() -> None:
    # The message names what is wrong; it never prints the array (pybind11's generic TypeError did).
    big = np.zeros((2, 1000, 2), np.float32)
    for call in (
        lambda: ppj.generate_many(1000, [1, 2], out=big[:1]),
        lambda: ppj.generate_many(1000, [1, 2], out=big, bogus=1),
        lambda: ppj.generate_many(1000, [1, 2], big),
        lambda: ppj.generate_many(1000, [1, 2], out=big.tolist()),
    ):
        with pytest.raises((TypeError, ValueError)) as info:
            call()
        assert len(str(info.value)) < 200 and "0." not in str(info.value)
    read_only = np.zeros((1, 4, 2), np.float32)
    read_only.flags.writeable = False
    with pytest.raises(ValueError, match=r"^out must be writeable; got a read-only array$"):
        ppj.generate_many(4, [1], out=read_only)
    assert not read_only.any()
