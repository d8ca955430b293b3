"""The calibration app of the HTTP benchmark: bare Starlette, on the same server stack as `ppj serve`.

    python bench/http/bare.py PORT [--server ppj|uvicorn]

Two routes: `/healthz` (a small JSON Response, the framework's floor per request) and `/body` (a 32 MiB bytes
Response, the stack's floor per byte). `ppj bench --http` runs it beside `ppj serve` and prints the service's rates
as ratios of these. `--server uvicorn` runs the same app on uvicorn (httptools, uvloop) where it is installed, to
compare server stacks.
"""

from __future__ import annotations

import argparse
import sys

BODY_BYTES = 32 << 20


def app():
    from starlette.applications import Starlette
    from starlette.responses import Response
    from starlette.routing import Route

    health = b'{"status":"ok"}'
    body = bytes(BODY_BYTES)

    async def healthz(request):
        return Response(health, media_type="application/json", headers={"Cache-Control": "no-store"})

    async def big(request):
        return Response(body, media_type="application/octet-stream")

    return Starlette(routes=[Route("/healthz", healthz), Route("/body", big)])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench/http/bare.py", description=__doc__.split("\n\n")[0])
    p.add_argument("port", type=int)
    p.add_argument("--server", choices=("ppj", "uvicorn"), default="ppj")
    args = p.parse_args(argv)
    if args.server == "uvicorn":
        import uvicorn

        uvicorn.run(app(), host="127.0.0.1", port=args.port, log_level="warning", access_log=False)
        return 0
    from ppj_service import serving
    from ppj_service.problems import http_refusals
    from ppj_service.protocol import MAX_BODY_BYTES, Limits

    limits = Limits()
    refusals = http_refusals(limits.request_timeout, limits.max_head_bytes, limits.max_connections, MAX_BODY_BYTES)
    return serving.run(app(), "127.0.0.1", args.port, limits, refusals, shutdown_timeout=5)


if __name__ == "__main__":
    sys.exit(main())
