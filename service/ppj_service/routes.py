"""Routes. Each one parses, asks the service, and encodes; generation itself runs off the event loop."""

from __future__ import annotations

import asyncio
import dataclasses
from collections.abc import Iterator
from typing import TYPE_CHECKING
from urllib.parse import parse_qsl

import orjson
from starlette.requests import Request
from starlette.responses import HTMLResponse, Response
from starlette.routing import Route

from . import encoders, metrics, openapi
from .negotiation import choose, none_match
from .problems import Problem, invalid_parameter
from .responses import BodyResponse
from .settings import INDEX_SPACE

if TYPE_CHECKING:
    from .app import Service

UINT64_MAX = (1 << 64) - 1
PARAMETERS = ("count", "seed", "offset", "dtype", "format")
CACHE_CONTROL = b"public, max-age=31536000, immutable"

#: format -> the media types in an Accept header that select it (the first is the one sent).
OFFERS: list[tuple[str, list[str]]] = [
    ("json", ["application/json"]),
    ("npy", ["application/x-npy", "application/npy"]),
    ("bin", ["application/octet-stream"]),
    ("csv", ["text/csv"]),
]
ACCEPTABLE = ", ".join(m[0] for _, m in OFFERS)

#: Binary bodies up to this many bytes are sent as one bytes message, larger ones as views of the cached array.
SMALL_BINARY = 1 << 16
#: Text bodies up to this many samples are encoded on the event loop in one piece (well under a millisecond).
TEXT_ON_LOOP = 4096
#: Up to this many, in one piece in a worker thread (sent with Content-Length); beyond, streamed in blocks.
TEXT_ONE_PIECE = 1 << 16


@dataclasses.dataclass(frozen=True)
class SampleQuery:
    count: int
    seed: int
    offset: int
    dtype: str
    format: str | None  # None: not given, the Accept header decides


def _integer(name: str, raw: str, high: int) -> int:
    allowed = f"an integer in 0..{high}"
    if not (raw.isascii() and raw.isdigit()):
        raise invalid_parameter(name, f"{name} must be {allowed} (decimal digits only), got {raw!r}", allowed)
    value = int(raw) if len(raw) <= 40 else high + 1
    if value > high:
        raise invalid_parameter(name, f"{name} must be {allowed}, got {raw}", allowed)
    return value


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
    count = _integer("count", raw["count"], max_count)
    seed = _integer("seed", raw["seed"], UINT64_MAX) if "seed" in raw else 0
    offset = _integer("offset", raw["offset"], INDEX_SPACE) if "offset" in raw else 0
    dtype = _choice("dtype", raw["dtype"], encoders.DTYPES) if "dtype" in raw else "float32"
    fmt = _choice("format", raw["format"], encoders.FORMATS) if "format" in raw else None
    if offset + count > INDEX_SPACE:
        allowed = f"offset + count <= {INDEX_SPACE}"
        raise invalid_parameter(
            "offset",
            f"offset + count must be at most {INDEX_SPACE} (the index space of the sequence), "
            f"got {offset} + {count} = {offset + count}",
            allowed,
        )
    return SampleQuery(count, seed, offset, dtype, fmt)


def etag_for(algorithm: str, q: SampleQuery, fmt: str) -> str:
    return f'"{algorithm}-s{q.seed}-o{q.offset}-c{q.count}-{q.dtype}-{fmt}"'


def _service(request: Request) -> Service:
    return request.app.state.service  # type: ignore[no-any-return]


async def samples(request: Request) -> BodyResponse:
    svc = _service(request)
    q = parse_sample_query(request.scope["query_string"], svc.settings.max_count)
    fmt = q.format
    vary = fmt is None
    if fmt is None:
        fmt = choose(request.headers.get("accept"), OFFERS)
        if fmt is None:
            raise Problem(
                406,
                f"no format matches Accept {request.headers.get('accept')!r}; acceptable: "
                f"{ACCEPTABLE} (or give ?format=json|npy|bin|csv)",
                kind="not-acceptable",
                headers={"Vary": "Accept"},
                allowed=ACCEPTABLE,
            )
    etag = etag_for(svc.algorithm, q, fmt)
    headers = [(b"etag", etag.encode()), (b"cache-control", CACHE_CONTROL)]
    if vary:
        headers.append((b"vary", b"Accept"))
    inm = request.headers.get("if-none-match")
    if inm is not None and none_match(inm, etag):
        return BodyResponse(304, headers)
    headers.append((b"content-type", encoders.MEDIA_TYPES[fmt].encode()))
    head = request.method == "HEAD"

    if fmt in ("bin", "npy"):
        length = encoders.binary_length(fmt, q.dtype, q.count)
        headers.append((b"content-length", str(length).encode()))
        if head:  # the length follows from the parameters: nothing to generate
            return BodyResponse(200, headers)
        array = await svc.samples(q)
        blocks: list[bytes | memoryview] = list(encoders.binary_chunks(array)) if len(array) else []
        if fmt == "npy":
            blocks.insert(0, encoders.npy_header(q.dtype, q.count))
        if length <= SMALL_BINARY:  # one message; copying a few KiB costs less than streaming them
            return BodyResponse(200, headers, b"".join(blocks))
        return BodyResponse(200, headers, blocks=blocks)

    small = q.count <= TEXT_ONE_PIECE
    if small and (body := svc.bodies.get(etag)) is not None:
        headers.append((b"content-length", str(len(body)).encode()))
        return BodyResponse(200, headers, b"" if head else body)
    array = await svc.samples(q)
    if fmt == "json":

        def one_piece() -> bytes:
            return encoders.json_body(array, q.seed, q.offset, q.dtype, svc.algorithm)

        def text_blocks() -> Iterator[bytes]:
            return encoders.json_blocks(array, q.seed, q.offset, q.dtype, svc.algorithm)
    else:

        def one_piece() -> bytes:
            return encoders.csv_body(array)

        def text_blocks() -> Iterator[bytes]:
            return encoders.csv_blocks(array)

    if q.count <= TEXT_ON_LOOP:
        body = one_piece()
    elif q.count <= TEXT_ONE_PIECE:
        body = await asyncio.get_running_loop().run_in_executor(None, one_piece)
    else:
        if head:  # the length of a streamed text body is only known by encoding it (block by block, in a thread)
            length = await asyncio.get_running_loop().run_in_executor(None, lambda: sum(map(len, text_blocks())))
            headers.append((b"content-length", str(length).encode()))
            return BodyResponse(200, headers)
        return BodyResponse(200, headers, blocks=text_blocks(), encode_in_thread=True)
    svc.bodies.put(etag, body)
    headers.append((b"content-length", str(len(body)).encode()))
    return BodyResponse(200, headers, b"" if head else body)


_HEALTH = orjson.dumps({"status": "ok"})


async def healthz(request: Request) -> Response:
    return Response(_HEALTH, media_type="application/json", headers={"Cache-Control": "no-store"})


async def info(request: Request) -> Response:
    svc = _service(request)
    return Response(orjson.dumps(svc.info()), media_type="application/json", headers={"Cache-Control": "no-store"})


async def prometheus(request: Request) -> Response:
    svc = _service(request)
    return Response(metrics.render(svc), media_type=metrics.CONTENT_TYPE, headers={"Cache-Control": "no-store"})


async def openapi_json(request: Request) -> Response:
    svc = _service(request)
    return Response(svc.openapi_bytes, media_type="application/json")


async def docs(request: Request) -> HTMLResponse:
    svc = _service(request)
    return HTMLResponse(svc.docs_html)


def routes() -> list[Route]:
    return [
        Route("/v1/samples", samples, methods=["GET", "HEAD"], name="samples"),
        Route("/healthz", healthz, methods=["GET", "HEAD"], name="healthz"),
        Route("/v1/info", info, methods=["GET", "HEAD"], name="info"),
        Route("/metrics", prometheus, methods=["GET", "HEAD"], name="metrics"),
        Route("/openapi.json", openapi_json, methods=["GET", "HEAD"], name="openapi"),
        Route("/docs", docs, methods=["GET", "HEAD"], name="docs"),
    ]


__all__ = ["SampleQuery", "openapi", "parse_sample_query", "routes"]
