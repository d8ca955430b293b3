"""Error responses as RFC 9457 problem details (`application/problem+json`).

Every error the service answers with, its own and the framework's (404, 405), goes through `problem_response`.
Problem types are documented on the service's /docs page; `type` is a reference to the section there.
"""

from __future__ import annotations

from http import HTTPStatus
from typing import Any

import orjson
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import Response

from .exchange import Refusal

PROBLEM_JSON = "application/problem+json"

#: name -> (title, what it means); the /docs page lists these under the anchor `problem-<name>`.
PROBLEM_TYPES: dict[str, tuple[str, str]] = {
    "invalid-parameter": (
        "Invalid query parameter",
        "A query parameter is missing, malformed, out of its range, repeated or unknown. "
        "`parameter` names it and `allowed` gives what it may be.",
    ),
    "not-acceptable": (
        "No acceptable representation",
        "`format` was not given and the Accept header matches none of the media types the service can send; "
        "`allowed` lists them.",
    ),
    "backend-unavailable": (
        "No backend can serve the request",
        "Generation failed or the configured backend cannot run on this machine. Nothing was cached; "
        "the request may be retried.",
    ),
    "rate-limited": (
        "Too many requests",
        "The client (by address) sent more requests than PPJ_RATE_LIMIT a second allows beyond its burst "
        "(PPJ_RATE_BURST). `limit` and `burst` give them; Retry-After says when a request will be served again.",
    ),
    "overloaded": (
        "Server at its bound",
        "The server is serving PPJ_MAX_CONNECTIONS connections already (this one is closed after the answer), or "
        "PPJ_MAX_STREAMS large responses are under way. Retry after the Retry-After seconds.",
    ),
    "request-timeout": (
        "Request not received in time",
        "The client did not send a whole request within PPJ_REQUEST_TIMEOUT seconds of connecting or of the "
        "request's first byte; the server closed the connection.",
    ),
    "head-too-large": (
        "Request head too large",
        "The request line and headers together were longer than PPJ_MAX_HEAD_BYTES; the server stopped reading "
        "them and closed the connection.",
    ),
    "malformed-request": (
        "Malformed HTTP request",
        "The bytes received are not an HTTP/1.1 request (request line, header syntax or framing); the server "
        "closed the connection.",
    ),
    "websocket-refused": (
        "WebSocket not offered",
        "The service speaks plain HTTP/1.1 only; a WebSocket handshake is refused and the connection closed.",
    ),
    "body-too-large": (
        "Request body too large",
        "The service's routes take no request body; one over 64 KiB is refused and the connection closed.",
    ),
    "bad-host": (
        "Missing or invalid Host",
        "An HTTP/1.1 request must carry exactly one Host header, and any request's Host must be a host name or "
        "address with an optional port (RFC 9112 3.2); the server closed the connection.",
    ),
    "bad-target": (
        "Request target not served",
        "The request target must be a path (`/v1/samples?...`), an absolute http or https URL, or `*` with "
        "OPTIONS; the authority form (CONNECT) is for proxies, which this server is not (RFC 9112 3.2).",
    ),
    "expectation-failed": (
        "Expectation not met",
        "The Expect header asked for something other than `100-continue`, the one expectation the server "
        "knows (RFC 9110 10.1.1).",
    ),
    "version-not-supported": (
        "HTTP version not supported",
        "The server speaks HTTP/1.1 and HTTP/1.0 only.",
    ),
}


def problem_type(name: str) -> str:
    return f"/docs#problem-{name}"


def problem_body(
    status: int, detail: str, kind: str | None = None, instance: str | None = None, **extra: Any
) -> dict[str, Any]:
    """The one problem body: type and title (of `kind`, or about:blank and the status phrase), status, detail, the
    instance when given, then the extra members."""
    if kind is not None:
        body: dict[str, Any] = {"type": problem_type(kind), "title": PROBLEM_TYPES[kind][0]}
    else:
        body = {"type": "about:blank", "title": HTTPStatus(status).phrase}
    body["status"] = status
    body["detail"] = detail
    if instance is not None:
        body["instance"] = instance
    body.update(extra)
    return body


def problem_bytes(status: int, detail: str, kind: str | None = None, **extra: Any) -> bytes:
    """A problem+json body as bytes (for answers written below the framework)."""
    return orjson.dumps(problem_body(status, detail, kind, **extra))


def http_refusals(
    request_timeout: float, max_head_bytes: int, max_connections: int, max_body_bytes: int
) -> dict[str, Refusal]:
    """The answers the HTTP layer writes itself, by the reason protocol.HttpConnection names."""
    retry = ((b"retry-after", b"1"),)
    return {
        "timeout": Refusal(
            408,
            problem_bytes(
                408,
                f"the request was not complete within {request_timeout:g} s (PPJ_REQUEST_TIMEOUT)",
                "request-timeout",
            ),
        ),
        "head-too-large": Refusal(
            431,
            problem_bytes(
                431,
                f"the request line and headers exceed {max_head_bytes} bytes (PPJ_MAX_HEAD_BYTES)",
                "head-too-large",
                limit=max_head_bytes,
            ),
        ),
        "malformed": Refusal(400, problem_bytes(400, "the request is not valid HTTP/1.1", "malformed-request")),
        "overloaded": Refusal(
            503,
            problem_bytes(
                503,
                f"the server is serving as many connections as it is configured to (PPJ_MAX_CONNECTIONS"
                f" = {max_connections}); retry later",
                "overloaded",
            ),
            headers=retry,
        ),
        "websocket": Refusal(
            400, problem_bytes(400, "this service offers no WebSocket; use plain HTTP GET", "websocket-refused")
        ),
        "body-too-large": Refusal(
            413,
            problem_bytes(413, f"request bodies are limited to {max_body_bytes} bytes", "body-too-large"),
        ),
        "error": Refusal(500, problem_bytes(500, "internal error")),
        "host": Refusal(
            400,
            problem_bytes(400, "an HTTP/1.1 request needs exactly one valid Host header (RFC 9112 3.2)", "bad-host"),
        ),
        "target": Refusal(
            400,
            problem_bytes(
                400,
                "the request target must be a path, an absolute http(s) URL, or * with OPTIONS",
                "bad-target",
            ),
        ),
        "expectation": Refusal(
            417,
            problem_bytes(417, "the only expectation this server meets is 100-continue", "expectation-failed"),
        ),
        "simple-request": Refusal(
            400,
            problem_bytes(
                400,
                "an HTTP/0.9 request line: the request line must end with HTTP/1.1 or HTTP/1.0",
                "malformed-request",
            ),
        ),
        "version": Refusal(
            505, problem_bytes(505, "the server speaks HTTP/1.1 and HTTP/1.0 only", "version-not-supported")
        ),
    }


class Problem(Exception):
    """Raised by route code; turned into a problem+json response by the app's exception handler."""

    def __init__(
        self, status: int, detail: str, *, kind: str | None = None, headers: dict[str, str] | None = None, **extra: Any
    ) -> None:
        super().__init__(detail)
        self.status = status
        self.detail = detail
        self.kind = kind
        self.headers = headers or {}
        self.extra = extra


def invalid_parameter(parameter: str, detail: str, allowed: str) -> Problem:
    return Problem(400, detail, kind="invalid-parameter", parameter=parameter, allowed=allowed)


def problem_response(
    status: int,
    detail: str,
    *,
    kind: str | None = None,
    instance: str | None = None,
    headers: dict[str, str] | None = None,
    **extra: Any,
) -> Response:
    hdrs = {"Cache-Control": "no-store"}
    hdrs.update(headers or {})
    body = orjson.dumps(problem_body(status, detail, kind, instance, **extra))
    return Response(body, status_code=status, headers=hdrs, media_type=PROBLEM_JSON)


def _instance(request: Request) -> str:
    return request.url.path


async def handle_problem(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, Problem)
    return problem_response(
        exc.status, exc.detail, kind=exc.kind, instance=_instance(request), headers=exc.headers, **exc.extra
    )


async def handle_http_exception(request: Request, exc: Exception) -> Response:
    """The framework's own errors: unknown path (404), wrong method (405, with Allow)."""
    assert isinstance(exc, HTTPException)
    status = exc.status_code
    headers = dict(exc.headers or {})
    if status == 404:
        detail = f"no resource at {request.url.path}; see /docs for the routes"
    elif status == 405:
        allow = headers.get("Allow", headers.get("allow", ""))
        detail = f"method {request.method} is not allowed on {request.url.path}; allowed: {allow}"
    else:
        detail = str(exc.detail)
    if status in (204, 304):  # no body allowed; not expected from the framework
        return Response(status_code=status, headers=headers)
    return problem_response(status, detail, instance=_instance(request), headers=headers)


async def handle_server_error(request: Request, exc: Exception) -> Response:
    """Last resort: a bug must still answer problem+json, never a bare traceback."""
    return problem_response(500, f"internal error: {type(exc).__name__}", instance=_instance(request))
