"""The query of /v1/samples: its parameters, read and checked in full before any work."""

from __future__ import annotations

import dataclasses
from urllib.parse import parse_qsl

import ppj
from ppj.integers import IntegerError, parse_decimal

from .encoders import FORMATS
from .problems import invalid_parameter

PARAMETERS = ("count", "seed", "offset", "dtype", "format")


@dataclasses.dataclass(frozen=True)
class SampleQuery:
    count: int
    seed: int
    offset: int
    dtype: str
    format: str | None  # None: not given, the Accept header decides


def _integer(name: str, raw: str, high: int) -> int:
    """Decimal digits only, 0..high: the grammar of ppj.integers, its messages as the problem's detail."""
    try:
        return parse_decimal(raw, name, high)
    except IntegerError as e:
        raise invalid_parameter(e.name, str(e), e.allowed) from None


def _choice(name: str, raw: str, options: tuple[str, ...]) -> str:
    if raw not in options:
        allowed = ", ".join(options)
        raise invalid_parameter(name, f"{name} must be one of {allowed}, got {raw!r}", allowed)
    return raw


def parse_sample_query(query_string: bytes, max_count: int) -> SampleQuery:
    """The query of /v1/samples, checked in full before any work: unknown, repeated and missing parameters,
    ranges (count <= max_count, seed within uint64, offset + count <= 2^32) and the dtype and format names."""
    text = query_string.decode("latin-1")
    try:
        if "%" in text or "+" in text:
            pairs = parse_qsl(text, keep_blank_values=True, encoding="utf-8", errors="strict")
        else:  # the common case, nothing to unquote: the same pairs as parse_qsl, without its cost
            pairs = [(k, v) for k, _, v in (item.partition("=") for item in text.split("&") if item)]
    except (UnicodeDecodeError, ValueError):
        raise invalid_parameter(
            "query", "the query string is not valid UTF-8 form encoding", "count, seed, offset, dtype, format"
        ) from None
    raw: dict[str, str] = {}
    for key, value in pairs:
        if key not in PARAMETERS:
            allowed = ", ".join(PARAMETERS)
            raise invalid_parameter(key, f"unknown query parameter {key!r}; allowed: {allowed}", allowed)
        if key in raw:
            raise invalid_parameter(key, f"{key} is given more than once; give it once", "one value")
        raw[key] = value
    if "count" not in raw:
        allowed = f"an integer in 0..{max_count}"
        raise invalid_parameter("count", f"count is required: {allowed}", allowed)
    index_space = ppj.INDEX_SPACE
    count = _integer("count", raw["count"], max_count)
    seed = _integer("seed", raw["seed"], ppj.MAX_SEED) if "seed" in raw else 0
    offset = _integer("offset", raw["offset"], index_space) if "offset" in raw else 0
    dtype = _choice("dtype", raw["dtype"], ppj.DTYPES) if "dtype" in raw else "float32"
    fmt = _choice("format", raw["format"], FORMATS) if "format" in raw else None
    if offset + count > index_space:
        allowed = f"offset + count <= {index_space}"
        raise invalid_parameter(
            "offset",
            f"offset + count must be at most {index_space} (the index space of the sequence), "
            f"got {offset} + {count} = {offset + count}",
            allowed,
        )
    return SampleQuery(count, seed, offset, dtype, fmt)


def etag_for(algorithm: str, q: SampleQuery, fmt: str) -> str:
    """The strong ETag of a response: the algorithm and every parameter that decides its bytes."""
    return f'"{algorithm}-s{q.seed}-o{q.offset}-c{q.count}-{q.dtype}-{fmt}"'
