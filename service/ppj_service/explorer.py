"""The explorer page at `/`: three files shipped in the package (static/), read once, served at fixed paths.

No path from a request ever reaches the file system: the routes are the three names below. The page's script and
style are separate same-origin files, so its Content-Security-Policy allows no inline script or style at all and
nothing from anywhere else. Each file has a strong ETag (a hash of its bytes) and `Cache-Control: no-cache`, so a
browser revalidates (a 304, no body) and an upgraded server's page is picked up at once.
"""

from __future__ import annotations

import dataclasses
import hashlib
from importlib import resources
from typing import Any

from starlette.requests import Request
from starlette.routing import Route

from .negotiation import none_match
from .responses import BodyResponse

#: The explorer page's policy: its own script, style and API only; no frames, forms, plugins or base changes.
PAGE_POLICY = (
    "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; img-src 'self'; "
    "base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
)

#: path -> (file in static/, media type, what it is).
FILES = {
    "/": ("explorer.html", "text/html; charset=utf-8", "The explorer page"),
    "/explorer.js": ("explorer.js", "text/javascript; charset=utf-8", "The explorer page's script"),
    "/explorer.css": ("explorer.css", "text/css; charset=utf-8", "The explorer page's style"),
}


@dataclasses.dataclass(frozen=True)
class Asset:
    body: bytes
    etag: str
    headers: tuple[tuple[bytes, bytes], ...]


def load(name: str, media_type: str) -> Asset:
    body = resources.files(__package__).joinpath("static", name).read_bytes()
    etag = f'"{hashlib.sha256(body).hexdigest()[:32]}"'
    headers = [
        (b"content-type", media_type.encode()),
        (b"etag", etag.encode()),
        (b"cache-control", b"no-cache"),
        (b"x-content-type-options", b"nosniff"),
    ]
    if media_type.startswith("text/html"):
        headers += [(b"content-security-policy", PAGE_POLICY.encode()), (b"referrer-policy", b"no-referrer")]
    return Asset(body, etag, tuple(headers))


def _handler(asset: Asset) -> Any:
    async def serve(request: Request) -> BodyResponse:
        headers = list(asset.headers)
        inm = request.headers.get("if-none-match")
        if inm is not None and none_match(inm, asset.etag):
            return BodyResponse(304, headers)
        headers.append((b"content-length", str(len(asset.body)).encode()))
        return BodyResponse(200, headers, asset.body)

    return serve


def routes() -> list[Route]:
    """The three routes, each with its file read now (a missing file fails at start, not on a request)."""
    out = []
    for path, (name, media_type, _) in FILES.items():
        asset = load(name, media_type)
        out.append(Route(path, _handler(asset), methods=["GET", "HEAD"], name=f"static-{name}"))
    return out


def openapi_paths() -> dict[str, Any]:
    """The three paths for the OpenAPI document."""
    out: dict[str, Any] = {}
    for path, (name, media_type, summary) in FILES.items():
        kind = media_type.split(";")[0]
        op_id = "get" + "".join(part.capitalize() for part in name.replace(".", "-").split("-"))
        out[path] = {
            "get": {
                "operationId": op_id,
                "summary": summary,
                "responses": {
                    "200": {"description": "The file.", "content": {kind: {"schema": {"type": "string"}}}},
                    "304": {"description": "If-None-Match matched: the client's copy is current."},
                },
            }
        }
    return out
