"""The app factory: the service's shared state (settings, generator, cache) and the Starlette app over it."""

from __future__ import annotations

import contextlib
from collections import Counter
from collections.abc import AsyncIterator
from typing import TYPE_CHECKING, Any

import numpy as np
import orjson
from starlette.applications import Starlette
from starlette.exceptions import HTTPException

from . import docs, openapi, problems
from .cache import BodyCache, Generator, SampleCache
from .limits import RateLimit
from .problems import Problem
from .responses import Slots
from .settings import INDEX_SPACE, Settings

if TYPE_CHECKING:
    from .routes import SampleQuery

BODY_CACHE_MAX = 64 << 20


def ppj_generator(backend: str) -> Generator:
    """The core's generate() bound to one backend, in the cache's calling convention."""
    import ppj

    def generate(count: int, seed: int, offset: int, dtype: str, out: np.ndarray | None) -> np.ndarray:
        return ppj.generate(count, seed, offset=offset, dtype=dtype, backend=backend, out=out)

    return generate


class Service:
    """What the routes share: settings, the cache, what the core says about itself, response counts."""

    def __init__(self, settings: Settings, generate: Generator | None = None) -> None:
        import ppj

        self.settings = settings
        self.algorithm: str = ppj.ALGORITHM
        self.version: str = ppj.__version__
        self.backends: list[dict[str, Any]] = [dict(b) for b in ppj.backends()]
        # PPJ_CACHE_BYTES bounds both caches together: an eighth (at most 64 MiB) for encoded text bodies.
        body_bytes = min(settings.cache_bytes // 8, BODY_CACHE_MAX)
        self.bodies = BodyCache(body_bytes)
        self.cache = SampleCache(settings.cache_bytes - body_bytes, generate or ppj_generator(settings.backend))
        self.responses: Counter[int] = Counter()
        self.streams = Slots(settings.max_streams)
        #: (query string, Accept) -> what they resolve to (routes.samples); bounded there.
        self.resolved: dict[tuple[bytes, bytes | None], Any] = {}
        spec = openapi.document(self)
        self.openapi_bytes = orjson.dumps(spec)
        self.docs = docs.for_service(spec, self.algorithm, settings.max_count)

    async def samples(self, q: SampleQuery) -> np.ndarray:
        """The rows asked for, from the cache or newly made; 503 when no backend can make them."""
        try:
            return await self.cache.get(q.seed, q.offset, q.count, q.dtype)
        except Exception as exc:
            raise self.generation_failed(exc, q.count) from None

    def generation_failed(self, exc: Exception, count: int) -> Problem:
        if isinstance(exc, Problem):
            return exc
        if isinstance(exc, MemoryError):
            return Problem(
                503, f"out of memory making {count} samples; try a smaller count", kind="backend-unavailable"
            )
        # The core's BackendUnavailableError and any other failure to generate.
        return Problem(
            503,
            f"backend {self.settings.backend!r} could not generate: {exc}",
            kind="backend-unavailable",
            headers={"Retry-After": "1"},
        )

    def busy(self) -> Problem:
        """The answer beyond the bound on large responses under way."""
        return Problem(
            503,
            f"the server is sending as many large responses as it is configured to (PPJ_MAX_STREAMS ="
            f" {self.settings.max_streams}); retry later",
            kind="overloaded",
            headers={"Retry-After": "1"},
        )

    def count_response(self, status: int) -> None:
        """Counts an answer the HTTP layer wrote itself (408, 431, 503 beyond the connection bound...)."""
        self.responses[status] += 1

    def backend_info(self) -> dict[str, Any]:
        """The backend requested and its device (for auto, the core names the backend it picks)."""
        name = self.settings.backend
        match = next((b for b in self.backends if b["name"] == name), {})
        return {
            "requested": name,
            "name": name,
            "device": match.get("device"),
            "available": bool(match.get("available")),
        }

    def info(self) -> dict[str, Any]:
        return {
            "service": "ppj",
            "version": self.version,
            "algorithm": self.algorithm,
            "backend": self.backend_info(),
            "backends": self.backends,
            "limits": {
                "max_count": self.settings.max_count,
                "index_space": INDEX_SPACE,
                "cache_bytes": self.settings.cache_bytes,
            },
            "streams": {"under_way": self.streams.held, "max": self.settings.max_streams},
            "cache": {**self.cache.figures(), **self.bodies.figures()},
        }

    def close(self) -> None:
        self.cache.close()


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
    from starlette.middleware import Middleware

    from .routes import routes

    settings = settings or Settings()
    service = Service(settings, generate)
    middleware = [Middleware(_CountResponses, counts=service.responses)]
    if settings.rate_limit:  # inside the counter, so 429s are counted too
        middleware.append(Middleware(RateLimit, rate=settings.rate_limit, burst=settings.burst))

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        yield
        service.close()

    app = Starlette(
        routes=routes(),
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
