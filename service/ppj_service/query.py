"""The query of /v1/samples: its parameters, read and checked in full before any work."""

from __future__ import annotations

import dataclasses
from urllib.parse import parse_qsl

import ppj
from ppj.integers import IntegerError, parse_decimal

from .cache import Form
from .encoders import FORMATS
from .problems import invalid_parameter

PARAMETERS = ("count", "seed", "offset", "dtype", "format", "algorithm", "dimensions")


@dataclasses.dataclass(frozen=True)
class SampleQuery:
    count: int
    seed: int
    offset: int
    dtype: str
    format: str | None  # None: not given, the Accept header decides
    algorithm: str = "pj-1"
    dimensions: int | None = None  # None: not given, plain (count, 2) rows

    @property
    def form(self) -> Form:
        """What a row of the answer is (the sample cache's key beside the seed)."""
        return Form(self.dtype, self.algorithm, self.dimensions)

    @property
    def pairs(self) -> int:
        """(x, y) pairs the answer holds: count x max(1, dimensions)."""
        return self.count * (self.dimensions or 1)


def _integer(name: str, raw: str, high: int, low: int = 0) -> int:
    """Decimal digits only, low..high: the grammar of ppj.integers, its messages as the problem's detail."""
    try:
        return parse_decimal(raw, name, high, low)
    except IntegerError as e:
        raise invalid_parameter(e.name, str(e), e.allowed) from None


def _choice(name: str, raw: str, options: tuple[str, ...]) -> str:
    if raw not in options:
        allowed = ", ".join(options)
        raise invalid_parameter(name, f"{name} must be one of {allowed}, got {raw!r}", allowed)
    return raw


def parse_sample_query(query_string: bytes, max_count: int) -> SampleQuery:
    """The query of /v1/samples, checked in full before any work: unknown, repeated and missing parameters,
    ranges (count x max(1, dimensions) <= max_count, seed within uint64, offset + count <= 2^32, dimensions
    1..64) and the dtype, format and algorithm names."""
    text = query_string.decode("latin-1")
    try:
        if "%" in text or "+" in text:
            pairs = parse_qsl(text, keep_blank_values=True, encoding="utf-8", errors="strict")
        else:  # the common case, nothing to unquote: the same pairs as parse_qsl, without its cost
            pairs = [(k, v) for k, _, v in (item.partition("=") for item in text.split("&") if item)]
    except (UnicodeDecodeError, ValueError):
        raise invalid_parameter(
            "query", "the query string is not valid UTF-8 form encoding", ", ".join(PARAMETERS)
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
    algorithm = _choice("algorithm", raw["algorithm"], ppj.ALGORITHMS) if "algorithm" in raw else ppj.ALGORITHM
    dimensions = _integer("dimensions", raw["dimensions"], ppj.MAX_DIMENSIONS, 1) if "dimensions" in raw else None
    if dimensions is not None and count * dimensions > max_count:
        allowed = f"count x dimensions <= {max_count}"
        raise invalid_parameter(
            "count",
            f"count x dimensions must be at most {max_count} (this server's limit on the pairs of one request), "
            f"got {count} x {dimensions} = {count * dimensions}",
            allowed,
        )
    if offset + count > index_space:
        allowed = f"offset + count <= {index_space}"
        raise invalid_parameter(
            "offset",
            f"offset + count must be at most {index_space} (the index space of the sequence), "
            f"got {offset} + {count} = {offset + count}",
            allowed,
        )
    return SampleQuery(count, seed, offset, dtype, fmt, algorithm, dimensions)


def etag_for(q: SampleQuery, fmt: str) -> str:
    """The strong ETag of a response: the algorithm and every parameter that decides its bytes (dimensions only
    when given, so a plain request keeps the tag it always had)."""
    dims = "" if q.dimensions is None else f"-d{q.dimensions}"
    return f'"{q.algorithm}-s{q.seed}-o{q.offset}-c{q.count}{dims}-{q.dtype}-{fmt}"'
