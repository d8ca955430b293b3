"""Encoders: a (count, 2) sample array to the bytes of each format.

- json: orjson writes numpy arrays natively; float32 in the shortest text that reads back as the same float32,
  float64 in the shortest round-trip text, uint32 as integers. Every number parses back exactly.
- csv: a header line `x,y`, then one `x,y` line per sample, numbers as in json.
- bin: the raw little-endian rows (8 bytes per sample for float32 and uint32, 16 for float64).
- npy: the .npy format version 1.0 (a header padded to 64 bytes, then the same raw rows).

Binary formats are sent as memoryviews of the cached array (no copy of the sample data). Text formats are encoded in
blocks of rows, so a response never holds more than one block of text besides the array itself.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator

import numpy as np
import orjson

FORMATS = ("json", "npy", "bin", "csv")
DTYPES = ("float32", "float64", "uint32")

MEDIA_TYPES = {
    "json": "application/json",
    "npy": "application/x-npy",
    "bin": "application/octet-stream",
    "csv": "text/csv; charset=utf-8; header=present",
}

#: Bytes per block of a binary body.
BINARY_CHUNK = 1 << 20
#: Rows per block of a text body.
TEXT_ROWS = 1 << 15

_OPT = orjson.OPT_SERIALIZE_NUMPY
_LITTLE = sys.byteorder == "little"


def itemsize(dtype: str) -> int:
    return np.dtype(dtype).itemsize


def little_endian(array: np.ndarray) -> np.ndarray:
    """The array in little-endian C order: itself on a little-endian machine."""
    if _LITTLE and array.flags.c_contiguous:
        return array
    return np.ascontiguousarray(array, dtype=array.dtype.newbyteorder("<"))


# ---- npy ------------------------------------------------------------------------------------------------------


def npy_header(dtype: str, count: int) -> bytes:
    """The .npy v1.0 header for a C-order little-endian (count, 2) array of `dtype`."""
    descr = np.dtype(dtype).newbyteorder("<").str
    text = f"{{'descr': '{descr}', 'fortran_order': False, 'shape': ({count}, 2), }}"
    # magic (6) + version (2) + length (2) + text + padding + newline: a multiple of 64 bytes.
    total = -(-(10 + len(text) + 1) // 64) * 64
    text = text + " " * (total - 10 - len(text) - 1) + "\n"
    return b"\x93NUMPY\x01\x00" + (len(text)).to_bytes(2, "little") + text.encode("latin1")


def binary_length(fmt: str, dtype: str, count: int) -> int:
    body = count * 2 * itemsize(dtype)
    return body + len(npy_header(dtype, count)) if fmt == "npy" else body


def binary_chunks(array: np.ndarray, chunk: int = BINARY_CHUNK) -> Iterator[memoryview]:
    """Views of the array's bytes, `chunk` bytes at a time; no copy on a little-endian machine."""
    view = memoryview(little_endian(array)).cast("B")
    for start in range(0, len(view), chunk):
        yield view[start : start + chunk]


# ---- json -----------------------------------------------------------------------------------------------------


def json_head(seed: int, offset: int, count: int, dtype: str, algorithm: str) -> bytes:
    """The body up to the samples array (the samples come last so that they can be streamed)."""
    return (
        orjson.dumps({"algorithm": algorithm, "seed": seed, "offset": offset, "count": count, "dtype": dtype})[:-1]
        + b',"samples":'
    )


def json_rows(array: np.ndarray) -> bytes:
    """`[[x,y],...]` for the whole array."""
    return orjson.dumps(array, option=_OPT)


def json_body(array: np.ndarray, seed: int, offset: int, dtype: str, algorithm: str) -> bytes:
    return json_head(seed, offset, len(array), dtype, algorithm) + json_rows(array) + b"}"


def json_blocks(
    array: np.ndarray, seed: int, offset: int, dtype: str, algorithm: str, rows: int = TEXT_ROWS
) -> Iterator[bytes]:
    """The json body in blocks of `rows` samples; b''.join of them equals json_body."""
    n = len(array)
    if n == 0:
        yield json_head(seed, offset, 0, dtype, algorithm) + b"[]}"
        return
    head = json_head(seed, offset, n, dtype, algorithm) + b"["
    for start in range(0, n, rows):
        inner = orjson.dumps(array[start : start + rows], option=_OPT)[1:-1]
        sep = head if start == 0 else b","
        tail = b"]}" if start + rows >= n else b""
        yield sep + inner + tail


# ---- csv ------------------------------------------------------------------------------------------------------

CSV_HEADER = b"x,y\n"


def csv_rows(array: np.ndarray) -> bytes:
    """`x,y\\n` per row, no header."""
    if len(array) == 0:
        return b""
    text = orjson.dumps(array, option=_OPT)  # [[x,y],[x,y]]: numbers hold no brackets
    return text[2:-2].replace(b"],[", b"\n") + b"\n"


def csv_body(array: np.ndarray) -> bytes:
    return CSV_HEADER + csv_rows(array)


def csv_blocks(array: np.ndarray, rows: int = TEXT_ROWS) -> Iterator[bytes]:
    yield CSV_HEADER
    for start in range(0, len(array), rows):
        yield csv_rows(array[start : start + rows])
