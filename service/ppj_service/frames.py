"""GET /v1/frames: a frame's samples (ppj.generate_frame) for a tile of it, in every format of /v1/samples.

The query is read and checked in full before any work, with the integer grammar of query.py: width and height
1..65536, spp 0..PPJ_MAX_COUNT, the tile x0 0..width-1, y0 0..height-1, w 1..width-x0 and h 1..height-y0 (w and h
default to the rest of the frame, so no tile is the whole frame), and w x h x spp x max(1, dimensions) at most
PPJ_MAX_COUNT. The core's own refusals (the index space: 4^ceil(log2 max(width, height)) x spp rounded up to a power
of two must fit in 2^32) come back as 400 problems with the core's message.

Bodies: bin and npy are the array of shape (h, w, spp, 2) or (h, w, spp, D, 2) (C order, little-endian); json is
the request's parameters then "samples", the array as nested lists; csv is the layout of `ppj frame`: a header
`px,py,s,x,y` (`px,py,s,x0,y0,x1,y1,...` with dimensions), then one line per sample, pixels in C order (row y0 first,
x from x0 to x0 + w - 1 along it, then the pixel's samples s = 0..spp-1). A frame is made whole in a worker thread
and encoded there; the encoded body (every format) is kept in the service's body cache by its ETag, so a repeat is
sent without generating or encoding again. HEAD of bin or npy answers from the parameters alone.
"""

from __future__ import annotations

import asyncio
import dataclasses
import io
from urllib.parse import parse_qsl

import numpy as np
import orjson
from numpy.lib import format as npy_format
from starlette.requests import Request
from starlette.routing import Route

import ppj

from . import encoders
from .negotiation import choose, none_match
from .problems import Problem, invalid_parameter
from .query import _choice, _integer
from .responses import BodyResponse
from .routes import ACCEPTABLE, CACHE_CONTROL, MEDIA_TYPES, OFFERS
from .state import Service, generation_failed

PARAMETERS = ("seed", "width", "height", "spp", "x0", "y0", "w", "h", "algorithm", "dimensions", "dtype", "format")

#: The largest width or height: the Morton square 4^ceil(log2 max(width, height)) fits in 2^32 up to 2^16.
MAX_SIDE = 1 << 16

DEFAULT_ALGORITHM = "pmj02-1"


@dataclasses.dataclass(frozen=True)
class FrameQuery:
    seed: int
    width: int
    height: int
    spp: int
    x0: int
    y0: int
    w: int
    h: int
    algorithm: str
    dimensions: int | None
    dtype: str
    format: str | None  # None: not given, the Accept header decides

    @property
    def tile(self) -> tuple[int, int, int, int]:
        return (self.x0, self.y0, self.w, self.h)

    @property
    def shape(self) -> tuple[int, ...]:
        pairs = () if self.dimensions is None else (self.dimensions,)
        return (self.h, self.w, self.spp, *pairs, 2)

    @property
    def pairs(self) -> int:
        """(x, y) pairs the answer holds: w x h x spp x max(1, dimensions)."""
        return self.w * self.h * self.spp * (self.dimensions or 1)


def _pairs(query_string: bytes) -> dict[str, str]:
    text = query_string.decode("latin-1")
    try:
        pairs = parse_qsl(text, keep_blank_values=True, encoding="utf-8", errors="strict")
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
    for name in ("width", "height", "spp"):
        if name not in raw:
            allowed = "an integer in 1..65536" if name != "spp" else "an integer in 0..PPJ_MAX_COUNT"
            raise invalid_parameter(name, f"{name} is required: {allowed}", allowed)
    return raw


def parse_frame_query(query_string: bytes, max_count: int) -> FrameQuery:
    """The query of /v1/frames, checked in full before any work (see the module's text for the ranges)."""
    raw = _pairs(query_string)
    width = _integer("width", raw["width"], MAX_SIDE, 1)
    height = _integer("height", raw["height"], MAX_SIDE, 1)
    spp = _integer("spp", raw["spp"], max_count)
    seed = _integer("seed", raw["seed"], ppj.MAX_SEED) if "seed" in raw else 0
    x0 = _integer("x0", raw["x0"], width - 1) if "x0" in raw else 0
    y0 = _integer("y0", raw["y0"], height - 1) if "y0" in raw else 0
    w = _integer("w", raw["w"], width - x0, 1) if "w" in raw else width - x0
    h = _integer("h", raw["h"], height - y0, 1) if "h" in raw else height - y0
    algorithm = _choice("algorithm", raw["algorithm"], ppj.ALGORITHMS) if "algorithm" in raw else DEFAULT_ALGORITHM
    dimensions = _integer("dimensions", raw["dimensions"], ppj.MAX_DIMENSIONS, 1) if "dimensions" in raw else None
    dtype = _choice("dtype", raw["dtype"], ppj.DTYPES) if "dtype" in raw else "float32"
    fmt = _choice("format", raw["format"], encoders.FORMATS) if "format" in raw else None
    q = FrameQuery(seed, width, height, spp, x0, y0, w, h, algorithm, dimensions, dtype, fmt)
    if q.pairs > max_count:
        allowed = f"w x h x spp x dimensions <= {max_count}"
        raise invalid_parameter(
            "spp",
            f"w x h x spp x dimensions must be at most {max_count} (this server's limit on the pairs of one request,"
            f" PPJ_MAX_COUNT), got {w} x {h} x {spp} x {dimensions or 1} = {q.pairs}",
            allowed,
        )
    return q


def etag_for(q: FrameQuery, fmt: str) -> str:
    """The strong ETag: "frame-", the algorithm and every parameter that decides the bytes."""
    dims = "" if q.dimensions is None else f"-d{q.dimensions}"
    return (
        f'"frame-{q.algorithm}-s{q.seed}-{q.width}x{q.height}-spp{q.spp}-t{q.x0}.{q.y0}.{q.w}.{q.h}{dims}'
        f'-{q.dtype}-{fmt}"'
    )


# ---- bodies ---------------------------------------------------------------------------------------------------


def npy_header(q: FrameQuery) -> bytes:
    out = io.BytesIO()
    descr = npy_format.dtype_to_descr(np.dtype(q.dtype).newbyteorder("<"))
    npy_format.write_array_header_1_0(out, {"descr": descr, "fortran_order": False, "shape": q.shape})
    return out.getvalue()


def binary_length(q: FrameQuery, fmt: str) -> int:
    body = q.pairs * 2 * encoders.itemsize(q.dtype)
    return body + len(npy_header(q)) if fmt == "npy" else body


def json_body(q: FrameQuery, frame: np.ndarray) -> bytes:
    head: dict[str, object] = {"algorithm": q.algorithm, "seed": q.seed, "width": q.width, "height": q.height}
    head |= {"spp": q.spp, "tile": list(q.tile)}
    if q.dimensions is not None:
        head["dimensions"] = q.dimensions
    head["dtype"] = q.dtype
    samples = orjson.dumps(frame, option=orjson.OPT_SERIALIZE_NUMPY)
    return orjson.dumps(head)[:-1] + b',"samples":' + samples + b"}"


def csv_header(q: FrameQuery) -> bytes:
    columns = "x,y" if q.dimensions is None else ",".join(f"x{d},y{d}" for d in range(q.dimensions))
    return f"px,py,s,{columns}\n".encode()


#: Samples turned into csv lines at a time: bounds the per-line objects that one body's text is made from.
CSV_CHUNK = 1 << 16


def csv_body(q: FrameQuery, frame: np.ndarray) -> bytes:
    """`ppj frame`'s layout: one line per sample, `px,py,s,` then the sample's pairs, pixels in C order."""
    count = q.w * q.h * q.spp
    pieces = [csv_header(q)]
    if count == 0:
        return pieces[0]
    rows = frame.reshape(count, -1)
    for start in range(0, count, CSV_CHUNK):
        end = min(start + CSV_CHUNK, count)
        values = encoders.csv_rows(rows[start:end]).split(b"\n")
        pixel, s = np.divmod(np.arange(start, end, dtype=np.int64), q.spp)
        px = (q.x0 + pixel % q.w).tolist()
        py = (q.y0 + pixel // q.w).tolist()
        pieces.append(b"".join(b"%d,%d,%d,%s\n" % row for row in zip(px, py, s.tolist(), values, strict=False)))
    return b"".join(pieces)


def body_of(q: FrameQuery, fmt: str, frame: np.ndarray) -> bytes:
    if fmt == "json":
        return json_body(q, frame)
    if fmt == "csv":
        return csv_body(q, frame)
    data = bytes(encoders.binary_view(frame))
    return npy_header(q) + data if fmt == "npy" else data


def make_frame(svc: Service, q: FrameQuery) -> np.ndarray:
    """The tile's samples from the core, on the service's backend; the core's refusals as 400 problems."""
    try:
        return ppj.generate_frame(
            q.spp,
            q.seed,
            width=q.width,
            height=q.height,
            tile=q.tile,
            algorithm=q.algorithm,
            dimensions=q.dimensions,
            dtype=q.dtype,
            backend=svc.settings.backend,
        )
    except ValueError as bad:
        allowed = "4^ceil(log2 max(width, height)) x spp rounded up to a power of two <= 2^32"
        raise invalid_parameter("spp", str(bad), allowed) from None


# ---- the route ------------------------------------------------------------------------------------------------


def _format(q: FrameQuery, accept: str | None) -> str:
    if q.format is not None:
        return q.format
    fmt = choose(accept, OFFERS)
    if fmt is None:
        raise Problem(
            406,
            f"no format matches Accept {accept!r}; acceptable: {ACCEPTABLE} (or give ?format=json|npy|bin|csv)",
            kind="not-acceptable",
            headers={"Vary": "Accept"},
            allowed=ACCEPTABLE,
        )
    return fmt


async def _body(svc: Service, q: FrameQuery, fmt: str, etag: str) -> bytes:
    body = svc.bodies.get(etag)
    if body is not None:
        return body
    loop = asyncio.get_running_loop()
    try:
        frame = await loop.run_in_executor(None, make_frame, svc, q)
    except Problem:
        raise
    except Exception as exc:
        if not generation_failed(exc):
            raise
        raise svc.unavailable(exc, q.w * q.h * q.spp) from None
    body = await loop.run_in_executor(None, body_of, q, fmt, frame)
    svc.bodies.put(etag, body)
    return body


async def frames(request: Request) -> BodyResponse:
    scope = request.scope
    svc: Service = scope["app"].service
    q = parse_frame_query(scope["query_string"], svc.settings.max_count)
    fmt = _format(q, request.headers.get("accept"))
    etag = etag_for(q, fmt)
    headers = [(b"etag", etag.encode()), (b"cache-control", CACHE_CONTROL)]
    if q.format is None:
        headers.append((b"vary", b"Accept"))
    inm = request.headers.get("if-none-match")
    if inm is not None and none_match(inm, etag):
        return BodyResponse(304, headers)
    headers.append((b"content-type", MEDIA_TYPES[fmt]))
    head = scope["method"] == "HEAD"
    if head and fmt in ("bin", "npy"):  # the length follows from the parameters: nothing to generate
        headers.append((b"content-length", b"%d" % binary_length(q, fmt)))
        return BodyResponse(200, headers)
    body = await _body(svc, q, fmt, etag)
    headers.append((b"content-length", b"%d" % len(body)))
    return BodyResponse(200, headers, b"" if head else body)


def routes() -> list[Route]:
    return [Route("/v1/frames", frames, methods=["GET", "HEAD"], name="frames")]


__all__ = ["FrameQuery", "etag_for", "parse_frame_query", "routes"]
