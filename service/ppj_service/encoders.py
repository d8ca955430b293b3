"""Encoders: a (count, 2) sample array, or (count, D, 2) with D padded pairs per sample, to the bytes of each format.

- json: orjson writes numpy arrays natively; float32 in the shortest text that reads back as the same float32,
  float64 in the shortest round-trip text, uint32 as integers. Every number parses back exactly. `samples` nests as
  the array does: [[x, y], ...], or [[[x0, y0], ..., [xD-1, yD-1]], ...] with dimensions.
- csv: a header line `x,y` (with dimensions: `x0,y0,x1,y1,...`), then one line per sample, numbers as in json.
- bin: the raw little-endian rows, C order (8 bytes per pair for float32 and uint32, 16 for float64).
- npy: the .npy format version 1.0 (the header numpy.lib.format writes, then the same raw rows).

Large bodies are made window by window (a window is the rows of one cache block): binary ones as memoryviews of the
window (no copy), text ones text_rows(D) rows at a time (TEXT_ROWS pairs at most), so a response holds a window and
a piece of text at most.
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

#: Pairs per piece of a streamed text body (rows of one pair each without dimensions).
TEXT_ROWS = 1 << 14


def text_rows(dimensions: int | None) -> int:
    """Rows per piece of a streamed text body: TEXT_ROWS pairs, in whole rows (a power of two)."""
    return TEXT_ROWS >> ((dimensions or 1) - 1).bit_length()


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


def shape(count: int, dimensions: int | None) -> tuple[int, ...]:
    return (count, 2) if dimensions is None else (count, dimensions, 2)


@functools.lru_cache(maxsize=256)
def npy_header(dtype: str, count: int, dimensions: int | None = None) -> bytes:
    """The .npy v1.0 header for a C-order little-endian (count, 2) or (count, D, 2) array of `dtype`, as numpy
    writes it (GET and HEAD both measure it here, so their Content-Length agree)."""
    out = io.BytesIO()
    header = {"descr": npy_format.dtype_to_descr(np.dtype(dtype).newbyteorder("<")), "fortran_order": False}
    npy_format.write_array_header_1_0(out, {**header, "shape": shape(count, dimensions)})
    return out.getvalue()


def binary_length(fmt: str, dtype: str, count: int, dimensions: int | None = None) -> int:
    body = count * (dimensions or 1) * 2 * itemsize(dtype)
    return body + len(npy_header(dtype, count, dimensions)) if fmt == "npy" else body


def binary_view(array: np.ndarray) -> memoryview:
    """The rows' bytes; no copy on a little-endian machine."""
    if array.size == 0:
        return memoryview(b"")
    return little_endian(array).data.cast("B")


# ---- json -----------------------------------------------------------------------------------------------------


def json_head(seed: int, offset: int, count: int, dtype: str, algorithm: str, dimensions: int | None = None) -> bytes:
    """The body up to the samples array (the samples come last so that they can be streamed). `dimensions` is
    there only when the request gave it, so a plain body is the one it always was."""
    head: dict[str, object] = {"algorithm": algorithm, "seed": seed, "offset": offset, "count": count, "dtype": dtype}
    if dimensions is not None:
        head["dimensions"] = dimensions
    return orjson.dumps(head)[:-1] + b',"samples":'


def json_rows(array: np.ndarray) -> bytes:
    """`[[x,y],...]` for the whole array."""
    return orjson.dumps(array, option=_OPT)


def json_body(
    array: np.ndarray, seed: int, offset: int, dtype: str, algorithm: str, dimensions: int | None = None
) -> bytes:
    return json_head(seed, offset, len(array), dtype, algorithm, dimensions) + json_rows(array) + b"}"


class JsonText:
    """The json body in pieces: `opening`, then `rows(window)` for each window in order, then `closing`."""

    closing = b"]}"

    def __init__(
        self, seed: int, offset: int, count: int, dtype: str, algorithm: str, dimensions: int | None = None
    ) -> None:
        self.opening = json_head(seed, offset, count, dtype, algorithm, dimensions) + b"["
        self._first = True

    def rows(self, array: np.ndarray) -> bytes:
        if len(array) == 0:
            return b""
        sep = b"" if self._first else b","
        self._first = False
        return sep + orjson.dumps(array, option=_OPT)[1:-1]


# ---- csv ------------------------------------------------------------------------------------------------------

CSV_HEADER = b"x,y\n"


def csv_header(dimensions: int | None = None) -> bytes:
    """`x,y`, or `x0,y0,x1,y1,...` for D pairs per sample."""
    if dimensions is None:
        return CSV_HEADER
    return ",".join(f"x{d},y{d}" for d in range(dimensions)).encode() + b"\n"


def csv_rows(array: np.ndarray) -> bytes:
    """One line per row, no header: `x,y`, or every pair of a row in order on one line."""
    if len(array) == 0:
        return b""
    flat = array.reshape(len(array), -1) if array.ndim == 3 else array
    text = orjson.dumps(flat, option=_OPT)  # [[x,y],[x,y]]: numbers hold no brackets
    return text[2:-2].replace(b"],[", b"\n") + b"\n"


def csv_body(array: np.ndarray) -> bytes:
    return csv_header(array.shape[1] if array.ndim == 3 else None) + csv_rows(array)


class CsvText:
    """The csv body in pieces, as JsonText."""

    closing = b""

    def __init__(self, dimensions: int | None = None) -> None:
        self.opening = csv_header(dimensions)

    def rows(self, array: np.ndarray) -> bytes:
        return csv_rows(array)
