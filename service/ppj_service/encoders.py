"""Encoders: a (count, 2) sample array to the bytes of each format.

- json: orjson writes numpy arrays natively; float32 in the shortest text that reads back as the same float32,
  float64 in the shortest round-trip text, uint32 as integers. Every number parses back exactly.
- csv: a header line `x,y`, then one `x,y` line per sample, numbers as in json.
- bin: the raw little-endian rows (8 bytes per sample for float32 and uint32, 16 for float64).
- npy: the .npy format version 1.0 (the header numpy.lib.format writes, then the same raw rows).

Large bodies are made window by window (a window is the rows of one cache block): binary ones as memoryviews of the
window (no copy), text ones TEXT_ROWS rows at a time, so a response holds a window and a piece of text at most.
"""

from __future__ import annotations

import functools
import io
import sys

import numpy as np
import orjson
from numpy.lib import format as npy_format

FORMATS = ("json", "npy", "bin", "csv")

MEDIA_TYPES = {
    "json": "application/json",
    "npy": "application/x-npy",
    "bin": "application/octet-stream",
    "csv": "text/csv; charset=utf-8; header=present",
}

#: Rows per piece of a streamed text body.
TEXT_ROWS = 1 << 14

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


@functools.lru_cache(maxsize=256)
def npy_header(dtype: str, count: int) -> bytes:
    """The .npy v1.0 header for a C-order little-endian (count, 2) array of `dtype`, as numpy writes it (GET and
    HEAD both measure it here, so their Content-Length agree)."""
    out = io.BytesIO()
    header = {"descr": npy_format.dtype_to_descr(np.dtype(dtype).newbyteorder("<")), "fortran_order": False}
    npy_format.write_array_header_1_0(out, {**header, "shape": (count, 2)})
    return out.getvalue()


def binary_length(fmt: str, dtype: str, count: int) -> int:
    body = count * 2 * itemsize(dtype)
    return body + len(npy_header(dtype, count)) if fmt == "npy" else body


def binary_view(array: np.ndarray) -> memoryview:
    """The rows' bytes; no copy on a little-endian machine."""
    if array.size == 0:
        return memoryview(b"")
    return little_endian(array).data.cast("B")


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


class JsonText:
    """The json body in pieces: `opening`, then `rows(window)` for each window in order, then `closing`."""

    closing = b"]}"

    def __init__(self, seed: int, offset: int, count: int, dtype: str, algorithm: str) -> None:
        self.opening = json_head(seed, offset, count, dtype, algorithm) + b"["
        self._first = True

    def rows(self, array: np.ndarray) -> bytes:
        if len(array) == 0:
            return b""
        sep = b"" if self._first else b","
        self._first = False
        return sep + orjson.dumps(array, option=_OPT)[1:-1]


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


class CsvText:
    """The csv body in pieces, as JsonText."""

    opening = CSV_HEADER
    closing = b""

    def rows(self, array: np.ndarray) -> bytes:
        return csv_rows(array)
