"""The service's shared state: settings, the generator and the caches over it, what the core says about itself,
response counts. Routes, /metrics and the OpenAPI document read it; it imports none of them."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np

from .cache import BLOCK_ROWS, BodyCache, Generator, SampleCache
from .problems import Problem
from .query import SampleQuery
from .responses import Slots
from .settings import Settings

BODY_CACHE_MAX = 64 << 20


def ppj_generator(backend: str) -> Generator:
    """The core's generate() bound to one backend, in the cache's calling convention."""
    import ppj

    def generate(count: int, seed: int, offset: int, dtype: str, out: np.ndarray | None) -> np.ndarray:
        return ppj.generate(count, seed, offset=offset, dtype=dtype, backend=backend, out=out)

    return generate


def generation_failed(exc: BaseException) -> bool:
    """Whether `exc` is a failure to make samples (answered 503, retryable) rather than a bug (500).

    The core raises BackendUnavailableError (a RuntimeError) when a backend cannot run and RuntimeError when one
    fails while generating; memory can run out. Python's own RuntimeErrors of bugs are not among them."""
    if isinstance(exc, NotImplementedError | RecursionError):
        return False
    return isinstance(exc, RuntimeError | MemoryError)


class Service:
    """What the routes share: settings, the cache, what the core says about itself, response counts."""

    def __init__(self, settings: Settings, generate: Generator | None = None) -> None:
        import ppj

        self.settings = settings
        self.algorithm: str = ppj.ALGORITHM
        self.version: str = ppj.__version__
        self.backends: list[dict[str, Any]] = [dict(b) for b in ppj.backends()]
        self.serving = _serving_backend(settings.backend)
        # PPJ_CACHE_BYTES bounds both caches together: an eighth (at most 64 MiB) for encoded text bodies.
        body_bytes = min(settings.cache_bytes // 8, BODY_CACHE_MAX)
        self.bodies = BodyCache(body_bytes)
        self.cache = SampleCache(settings.cache_bytes - body_bytes, generate or ppj_generator(settings.backend))
        self.responses: Counter[int] = Counter()
        self.streams = Slots(settings.max_streams)
        #: (query string, Accept) -> what they resolve to (routes.samples); bounded there.
        self.resolved: dict[tuple[bytes, bytes | None], Any] = {}
        #: /openapi.json's body and the /docs page (docs.DocsPage), made from this service by create_app.
        self.openapi_bytes = b""
        self.docs: Any = None

    async def samples(self, q: SampleQuery) -> np.ndarray:
        """The rows asked for, from the cache or newly made; 503 when no backend can make them."""
        try:
            return await self.cache.get(q.seed, q.offset, q.count, q.dtype)
        except Exception as exc:
            if not generation_failed(exc):
                raise  # a bug: the app answers 500 and the server logs the traceback
            raise self.unavailable(exc, q.count) from None

    def unavailable(self, exc: Exception, count: int) -> Problem:
        """The 503 for a failure to generate (see generation_failed)."""
        if isinstance(exc, MemoryError):
            return Problem(
                503, f"out of memory making {count} samples; try a smaller count", kind="backend-unavailable"
            )
        # The core's BackendUnavailableError or a backend's failure while generating.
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
        """The backend requested, the one that serves, and the requested one's device (for auto, the core's words
        for what it picks: "cpu: <device>", or which below what size).

        For `auto`, `name` is the backend it picks for every generation this service asks for (1 to BLOCK_ROWS
        samples); it stays `auto` where the pick depends on the size."""
        requested = self.settings.backend
        match = next((b for b in self.backends if b["name"] == requested), {})
        return {
            "requested": requested,
            "name": self.serving or requested,
            "device": match.get("device"),
            "available": bool(match.get("available")),
        }

    def info(self) -> dict[str, Any]:
        import ppj

        return {
            "service": "ppj",
            "version": self.version,
            "algorithm": self.algorithm,
            "backend": self.backend_info(),
            "backends": self.backends,
            "limits": {
                "max_count": self.settings.max_count,
                "index_space": ppj.INDEX_SPACE,
                "cache_bytes": self.settings.cache_bytes,
            },
            "streams": {"under_way": self.streams.held, "max": self.settings.max_streams},
            "cache": {**self.cache.figures(), **self.bodies.figures()},
        }

    def close(self) -> None:
        self.cache.close()


def _serving_backend(requested: str) -> str | None:
    """The backend that makes this service's samples given `requested`: the core's own choice for the smallest and
    the largest generation the service asks for (one sample, BLOCK_ROWS), where both are the same; else None."""
    import ppj

    try:
        small = ppj._core._resolve(requested, 1)
        large = ppj._core._resolve(requested, BLOCK_ROWS)
    except (RuntimeError, ValueError):  # unknown or unavailable: settings.check_backend says so before serving
        return None
    return small if small == large else None
