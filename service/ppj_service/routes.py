"""Routes. Each one parses, asks the service, and encodes; generation itself runs off the event loop."""

from __future__ import annotations

import asyncio
import dataclasses
from collections.abc import AsyncGenerator, AsyncIterator

import numpy as np
import orjson
from starlette.requests import Request
from starlette.responses import Response
from starlette.routing import Route

from . import docs as docs_page
from . import encoders, explorer, metrics
from .negotiation import choose, none_match
from .problems import Problem
from .query import SampleQuery, etag_for, parse_sample_query
from .responses import BodyResponse, LargeResponse
from .state import Service, generation_failed

CACHE_CONTROL = b"public, max-age=31536000, immutable"

#: format -> the media types in an Accept header that select it (the first is the one sent).
OFFERS: list[tuple[str, list[str]]] = [
    ("json", ["application/json"]),
    ("npy", ["application/x-npy", "application/npy"]),
    ("bin", ["application/octet-stream"]),
    ("csv", ["text/csv"]),
]
ACCEPTABLE = ", ".join(m[0] for _, m in OFFERS)
MEDIA_TYPES = {name: media.encode() for name, media in encoders.MEDIA_TYPES.items()}

#: Binary bodies up to this many bytes are made and sent in one piece; larger ones are streamed window by window.
SMALL_BINARY = 1 << 16
#: Text bodies up to this many pairs (samples x max(1, dimensions)) are encoded on the event loop in one piece (well
#: under a millisecond).
TEXT_ON_LOOP = 4096
#: Up to this many, in one piece in a worker thread (sent with Content-Length, which HEAD repeats); beyond, streamed
#: window by window, and HEAD leaves the length out (RFC 9110 9.3.2) rather than encode the body to count it.
TEXT_ONE_PIECE = 1 << 17


def _service(request: Request) -> Service:
    service: Service = request.app.state.service  # set by create_app
    return service


@dataclasses.dataclass(frozen=True)
class _Resolved:
    """What a query string and Accept header come to: kept per service, so a repeated URL skips the parsing."""

    q: SampleQuery
    fmt: str
    etag: str
    headers: tuple[tuple[bytes, bytes], ...]  # ETag, Cache-Control, Vary where it applies


#: Resolved (query string, Accept) pairs a service keeps; the table starts afresh when full.
MAX_RESOLVED = 4096


def _resolve(svc: Service, query_string: bytes, accept: bytes | None) -> _Resolved:
    q = parse_sample_query(query_string, svc.settings.max_count)
    fmt = q.format
    if fmt is None:
        header = accept.decode("latin-1") if accept is not None else None
        fmt = choose(header, OFFERS)
        if fmt is None:
            raise Problem(
                406,
                f"no format matches Accept {header!r}; acceptable: {ACCEPTABLE} (or give ?format=json|npy|bin|csv)",
                kind="not-acceptable",
                headers={"Vary": "Accept"},
                allowed=ACCEPTABLE,
            )
    etag = etag_for(q, fmt)
    headers = [(b"etag", etag.encode()), (b"cache-control", CACHE_CONTROL)]
    if q.format is None:
        headers.append((b"vary", b"Accept"))
    return _Resolved(q, fmt, etag, tuple(headers))


async def samples(request: Request) -> BodyResponse | LargeResponse:
    scope = request.scope
    svc: Service = scope["app"].service
    accept = inm = None
    for name, value in scope["headers"]:
        if name == b"accept":
            accept = value
        elif name == b"if-none-match":
            inm = value
    key = (scope["query_string"], accept)
    resolved = svc.resolved.get(key)
    if resolved is None:
        resolved = _resolve(svc, *key)
        if len(svc.resolved) >= MAX_RESOLVED:
            svc.resolved.clear()
        svc.resolved[key] = resolved
    q, fmt, etag = resolved.q, resolved.fmt, resolved.etag
    headers = list(resolved.headers)
    if inm is not None and none_match(inm.decode("latin-1"), etag):
        return BodyResponse(304, headers)
    head = scope["method"] == "HEAD"
    headers.append((b"content-type", MEDIA_TYPES[fmt]))

    if fmt in ("bin", "npy"):
        length = encoders.binary_length(fmt, q.dtype, q.count, q.dimensions)
        headers.append((b"content-length", str(length).encode()))
        if head:  # the length follows from the parameters: nothing to generate
            return BodyResponse(200, headers)
        npy = encoders.npy_header(q.dtype, q.count, q.dimensions) if fmt == "npy" else b""
        if length <= SMALL_BINARY:  # one message; copying a few KiB costs less than streaming them
            array = await svc.samples(q)
            return BodyResponse(200, headers, npy + bytes(encoders.binary_view(array)))
        return LargeResponse(headers, svc.streams, svc.busy, pieces=lambda: _binary_pieces(svc, q, npy))

    pairs = q.pairs
    if pairs <= TEXT_ONE_PIECE and (body := svc.bodies.get(etag)) is not None:
        headers.append((b"content-length", b"%d" % len(body)))
        return BodyResponse(200, headers, b"" if head else body)
    text: encoders.JsonText | encoders.CsvText = (
        encoders.JsonText(q.seed, q.offset, q.count, q.dtype, q.algorithm, q.dimensions)
        if fmt == "json"
        else encoders.CsvText(q.dimensions)
    )
    if pairs <= TEXT_ON_LOOP:
        array = await svc.samples(q)
        body = text.opening + text.rows(array) + text.closing
        svc.bodies.put(etag, body)
        headers.append((b"content-length", str(len(body)).encode()))
        return BodyResponse(200, headers, b"" if head else body)
    if pairs <= TEXT_ONE_PIECE:

        async def make() -> bytes:
            array = await svc.samples(q)
            loop = asyncio.get_running_loop()
            body = await loop.run_in_executor(None, lambda: text.opening + text.rows(array) + text.closing)
            svc.bodies.put(etag, body)
            return body

        return LargeResponse(headers, svc.streams, svc.busy, make=make)
    if head:
        return BodyResponse(200, headers)
    return LargeResponse(headers, svc.streams, svc.busy, pieces=lambda: _text_pieces(svc, q, text))


async def _windows(svc: Service, q: SampleQuery) -> AsyncIterator[np.ndarray]:
    """The rows of the response for index window [offset, offset + count), a cache block at a time: from the cache
    where the window is kept (made first, once, if it fits), made block by block where it is not."""
    cache = svc.cache
    start, end = q.offset, q.offset + q.count
    form = q.form
    try:
        if cache.keeps(q.seed, q.offset, q.count, form):
            await cache.ensure(q.seed, q.offset, q.count, form)
        else:
            cache.count_uncached()
        async for rows in cache.windows(q.seed, form, start, end):
            yield rows
    except Exception as exc:
        if not generation_failed(exc):
            raise  # a bug: the server logs it and cuts the response short
        raise svc.unavailable(exc, q.count) from None


async def _binary_pieces(svc: Service, q: SampleQuery, npy: bytes) -> AsyncGenerator[bytes | memoryview, None]:
    first = True
    async for rows in _windows(svc, q):
        view = encoders.binary_view(rows)
        if first and npy:
            # Yielded once the first window is made, so a failure to make it is still a clean 503.
            yield npy
        first = False
        yield view


async def _text_pieces(
    svc: Service, q: SampleQuery, text: encoders.JsonText | encoders.CsvText
) -> AsyncGenerator[bytes, None]:
    loop = asyncio.get_running_loop()
    opened = False
    step = encoders.text_rows(q.dimensions)
    async for rows in _windows(svc, q):
        for at in range(0, len(rows), step):
            piece = await loop.run_in_executor(None, text.rows, rows[at : at + step])
            if not opened:
                piece, opened = text.opening + piece, True
            yield piece
    yield text.closing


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


_DOCS_HEADERS = (
    (b"content-type", b"text/html; charset=utf-8"),
    (b"cache-control", b"no-cache"),  # made for the origin asked for: revalidated each time (nginx does not keep it)
    (b"content-security-policy", docs_page.POLICY.encode()),
    (b"x-content-type-options", b"nosniff"),
)


async def docs(request: Request) -> BodyResponse:
    body, etag = _service(request).docs.render(docs_page.request_origin(request.scope))
    headers = [*_DOCS_HEADERS, (b"etag", etag.encode())]
    inm = request.headers.get("if-none-match")
    if inm is not None and none_match(inm, etag):
        return BodyResponse(304, headers)
    headers.append((b"content-length", str(len(body)).encode()))
    return BodyResponse(200, headers, body)


def routes() -> list[Route]:
    return [
        Route("/v1/samples", samples, methods=["GET", "HEAD"], name="samples"),
        Route("/healthz", healthz, methods=["GET", "HEAD"], name="healthz"),
        Route("/v1/info", info, methods=["GET", "HEAD"], name="info"),
        Route("/metrics", prometheus, methods=["GET", "HEAD"], name="metrics"),
        Route("/openapi.json", openapi_json, methods=["GET", "HEAD"], name="openapi"),
        Route("/docs", docs, methods=["GET", "HEAD"], name="docs"),
        *explorer.routes(),
    ]


__all__ = ["routes"]
