"""The app factory: the Starlette app over the service's state (state.py), its routes, middleware and error
handlers, and the OpenAPI document and /docs page made once from the state."""

from __future__ import annotations

import contextlib
from collections import Counter
from collections.abc import AsyncIterator
from typing import Any

import orjson
from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware

from . import docs, frames, openapi, problems
from .cache import Generator
from .limits import RateLimit
from .problems import Problem
from .routes import routes
from .settings import Settings
from .state import Service


class _CountResponses:
    """Pure ASGI middleware: counts responses by status for /metrics, once their head has gone out (the first body
    message was accepted by a server whose `send` raises for a client that is gone)."""

    def __init__(self, app: Any, counts: Counter[int]) -> None:
        self.app = app
        self.counts = counts

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        counts = self.counts
        status = 0

        async def counting_send(message: dict[str, Any]) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = message["status"]
                await send(message)
                return
            await send(message)
            if status:
                counts[status] += 1
                status = 0

        await self.app(scope, receive, counting_send)


def create_app(settings: Settings | None = None, *, generate: Generator | None = None) -> Starlette:
    """The ASGI app. `generate` replaces the core's generator (tests use it to make generation fail)."""
    settings = settings or Settings()
    service = Service(settings, generate)
    spec = openapi.document(service)
    service.openapi_bytes = orjson.dumps(spec)
    service.docs = docs.for_service(spec, service.algorithm, settings.max_count)
    middleware = [Middleware(_CountResponses, counts=service.responses)]
    if settings.rate_limit:  # inside the counter, so 429s are counted too
        middleware.append(Middleware(RateLimit, rate=settings.rate_limit, burst=settings.burst))

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        yield
        service.close()

    app = Starlette(
        routes=[*routes(), *frames.routes()],
        middleware=middleware,
        exception_handlers={
            Problem: problems.handle_problem,
            HTTPException: problems.handle_http_exception,
            Exception: problems.handle_server_error,
        },
        lifespan=lifespan,
    )
    app.router.redirect_slashes = False
    app.state.service = service
    app.service = service  # type: ignore[attr-defined]  # the same, without State's lookup on every request
    return app
