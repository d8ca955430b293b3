"""Large responses are sent from the cached array without copies, and text formats in blocks.

The app is driven as a raw ASGI callable whose `send` counts and drops the body, so what tracemalloc sees is the
server side alone: at most the sample array itself (when the core allocates it through numpy) plus a few blocks.
"""

from __future__ import annotations

import asyncio
import tracemalloc

import numpy as np
import pytest

from ppj_service import Settings, create_app

COUNT = 1 << 22
ARRAY_BYTES = COUNT * 2 * 4  # float32
SLACK = 8 << 20


async def _drive(app, query: str) -> tuple[int, int]:
    scope = {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "GET",
        "scheme": "http",
        "path": "/v1/samples",
        "raw_path": b"/v1/samples",
        "query_string": query.encode(),
        "root_path": "",
        "headers": [(b"host", b"127.0.0.1")],
        "client": ("127.0.0.1", 1),
        "server": ("127.0.0.1", 80),
    }
    status, total = 0, 0
    requested = False
    never = asyncio.Event()

    async def receive():  # as a server does: the (empty) body once, then wait until the client leaves
        nonlocal requested
        if not requested:
            requested = True
            return {"type": "http.request", "body": b"", "more_body": False}
        await never.wait()
        return {"type": "http.disconnect"}

    async def send(message):
        nonlocal status, total
        if message["type"] == "http.response.start":
            status = message["status"]
        elif message["type"] == "http.response.body":
            total += len(message.get("body", b""))

    await app(scope, receive, send)
    return status, total


@pytest.mark.parametrize(
    ("fmt", "least_body"),
    [("bin", ARRAY_BYTES), ("npy", ARRAY_BYTES), ("json", 2 * ARRAY_BYTES), ("csv", 2 * ARRAY_BYTES)],
)
def test_a_large_response_needs_about_its_array_not_several_times_its_size(fmt, least_body):
    app = create_app(Settings(max_count=COUNT, cache_bytes=2 * ARRAY_BYTES))
    tracemalloc.start()
    try:
        status, sent = asyncio.run(_drive(app, f"count={COUNT}&seed=5&format={fmt}"))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
        app.state.service.close()
    assert status == 200
    assert sent >= least_body
    assert peak <= ARRAY_BYTES + SLACK, f"{fmt}: peak {peak} bytes for a {sent}-byte body"


#: What one response may hold at a time besides the cache: a window of rows and a piece of text made from it.
WINDOW_SLACK = 8 << 20


@pytest.mark.parametrize("fmt", ["bin", "npy", "json", "csv"])
@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_a_response_too_large_to_cache_holds_a_window_not_its_array(fmt, dtype):
    """With a cache far smaller than the array, the body is made a window at a time: the response's peak is a few
    MiB whatever the count (the array here is 32 or 64 MiB)."""
    app = create_app(Settings(max_count=COUNT, cache_bytes=1 << 20))
    tracemalloc.start()
    try:
        status, sent = asyncio.run(_drive(app, f"count={COUNT}&seed=6&dtype={dtype}&format={fmt}"))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
        app.state.service.close()
    assert status == 200
    assert sent >= COUNT * 2 * np.dtype(dtype).itemsize
    assert peak <= WINDOW_SLACK, f"{fmt} {dtype}: peak {peak} bytes for a {sent}-byte body"
    assert app.state.service.cache.figures()["uncached"] == 1
