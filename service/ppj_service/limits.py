"""The request rate per client: ASGI middleware with a token bucket per address.

The other bounds (connections, request and send timeouts, head size) are kept by the HTTP layer (protocol.py); the
bound on large responses under way by `responses.Slots`.
"""

from __future__ import annotations

import itertools
import math
import time
from typing import Any

from .problems import problem_response

#: Paths never rate-limited: liveness and readiness probes must see the service as it is.
UNLIMITED_PATHS = frozenset({"/healthz"})
#: Client buckets kept at most; beyond, full buckets go first, then the longest unused.
MAX_BUCKETS = 65536


class RateLimit:
    """Pure ASGI middleware: a token bucket per client address, `rate` tokens a second up to `burst`.

    A request takes one token; without one it is answered 429 with Retry-After. A full bucket is the same as none,
    so pruning drops those first, and the table never holds more than `max_buckets` addresses.
    """

    def __init__(self, app: Any, rate: int, burst: int, max_buckets: int = MAX_BUCKETS) -> None:
        if rate <= 0 or burst < 1:
            raise ValueError(f"rate {rate} and burst {burst} must be positive")
        self.app = app
        self.rate = float(rate)
        self.burst = float(burst)
        self.max_buckets = max_buckets
        #: address -> (tokens, when they were counted); insertion order is the order of last use.
        self.buckets: dict[str, tuple[float, float]] = {}
        self.clock = time.monotonic

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] != "http" or scope["path"] in UNLIMITED_PATHS:
            await self.app(scope, receive, send)
            return
        client = scope.get("client")
        address = client[0] if client else ""
        wait = self.take(address)
        if wait <= 0.0:
            await self.app(scope, receive, send)
            return
        retry = max(1, math.ceil(wait))
        response = problem_response(
            429,
            f"more than {int(self.rate)} requests per second (burst {int(self.burst)}) from this client;"
            f" retry after {retry} s",
            kind="rate-limited",
            instance=scope["path"],
            headers={"Retry-After": str(retry)},
            limit=int(self.rate),
            burst=int(self.burst),
        )
        await response(scope, receive, send)

    def take(self, address: str) -> float:
        """Takes a token for `address`: 0.0 if it had one, else the seconds until it will have one."""
        now = self.clock()
        buckets = self.buckets
        entry = buckets.pop(address, None)
        tokens = self.burst if entry is None else min(self.burst, entry[0] + (now - entry[1]) * self.rate)
        if tokens >= 1.0:
            buckets[address] = (tokens - 1.0, now)
            wait = 0.0
        else:
            buckets[address] = (tokens, now)
            wait = (1.0 - tokens) / self.rate
        if len(buckets) > self.max_buckets:
            self.prune(now)
        return wait

    def prune(self, now: float) -> None:
        """Down to three quarters of the bound: full buckets first, then the least recently used."""
        buckets = self.buckets
        for address in [a for a, (tokens, t) in buckets.items() if tokens + (now - t) * self.rate >= self.burst]:
            del buckets[address]
        excess = len(buckets) - self.max_buckets * 3 // 4
        if excess > 0:
            for address in list(itertools.islice(buckets, excess)):
                del buckets[address]
