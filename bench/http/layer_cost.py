"""Per-request cost of the service's HTTP layer in-process (fake transport, no socket): one keep-alive GET at a
time through HttpConnection and its Cycle, for two versions of the layer alternating in one process (a program, not
a test).

    python bench/http/layer_cost.py OLD_DIR [ROUNDS]

OLD_DIR holds a package `oldlayer` with another version's protocol.py and exchange.py (for instance
`git show REV:service/ppj_service/protocol.py > OLD_DIR/oldlayer/protocol.py`, the same for exchange.py, and an
empty __init__.py); the other version is this tree's ppj_service. Prints the medians per request of each and their
ratio.
"""

import asyncio
import statistics
import sys
import time
from typing import Any

sys.path.insert(0, sys.argv[1])
from oldlayer import protocol as old

from ppj_service import protocol as new
from ppj_service.fakenet import Client, FakeClockLoop
from ppj_service.problems import http_refusals

REFUSALS = http_refusals(15, 65536, 1000, 65536)
HEADERS = [
    (b"content-type", b"application/json"),
    (b"etag", b'"pj-1-s1-o0-c1024-float32-json"'),
    (b"cache-control", b"public, max-age=31536000, immutable"),
    (b"vary", b"Accept"),
    (b"content-length", b"2"),
]
REQUEST = (
    b"GET /v1/samples?count=1024&seed=1 HTTP/1.1\r\nHost: 127.0.0.1:8000\r\nUser-Agent: wrk\r\nAccept: */*\r\n\r\n"
)
PER_ROUND = 5000


async def app(scope: dict[str, Any], receive: Any, send: Any) -> None:
    """What a cached json answer of the service sends (its headers), with a two-byte body."""
    await send({"type": "http.response.start", "status": 200, "headers": HEADERS})
    await send({"type": "http.response.body", "body": b"{}"})


async def drive(client: Client, n: int) -> None:
    conn = client.conn
    for _ in range(n):
        conn.data_received(REQUEST)
        await asyncio.sleep(0)
        await asyncio.sleep(0)
    assert client.transport.chunks[-1].endswith(b"{}"), client.transport.chunks[-1][-50:]
    client.transport.chunks.clear()


def main() -> int:
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    loop = FakeClockLoop()
    clients = {}
    for name, module in (("other", old), ("this tree", new)):
        state = module.ServerState(app, module.Limits(), REFUSALS)
        clients[name] = Client(loop, None, REFUSALS, state=state, connection=module.HttpConnection)
    times: dict[str, list[float]] = {name: [] for name in clients}
    for r in range(rounds):
        for name in list(clients) if r % 2 == 0 else list(clients)[::-1]:
            start = time.perf_counter()
            loop.run_until_complete(drive(clients[name], PER_ROUND))
            times[name].append((time.perf_counter() - start) / PER_ROUND * 1e6)
    loop.shut()
    medians = {name: statistics.median(values) for name, values in times.items()}
    for name, values in times.items():
        print(f"{name}: {medians[name]:.1f} us a request (median of {rounds}), min {min(values):.1f}")
    print(f"this tree / other: {medians['this tree'] / medians['other']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
