"""`ppj serve`: read the settings, check them, and run the app on the service's HTTP/1.1 layer."""

from __future__ import annotations

import logging
import sys
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from .settings import Settings, SettingsError, check_backend, load_settings

if TYPE_CHECKING:
    from starlette.applications import Starlette

    from .protocol import Limits


def limits_of(settings: Settings) -> Limits:
    from .protocol import Limits

    return Limits(
        request_timeout=settings.request_timeout,
        keep_alive_timeout=settings.keep_alive_timeout,
        send_timeout=settings.send_timeout,
        max_head_bytes=settings.max_head_bytes,
        max_connections=settings.max_connections,
    )


def _cannot_listen(host: str, port: int) -> str | None:
    """Why the server could not listen on host:port (e.g. the port is in use), or None.

    Checked before the app starts, so a taken port is one line and exit 1.
    """
    import socket

    try:
        addresses = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except OSError as exc:
        return f"cannot resolve host {host!r}: {exc.strerror or exc}"
    for family, kind, proto, _, address in addresses:
        with socket.socket(family, kind, proto) as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server's own socket
            if family == socket.AF_INET6:
                probe.setsockopt(socket.IPPROTO_IPV6, socket.IPV6_V6ONLY, 1)
            try:
                probe.bind(address)
            except OSError as exc:
                return f"cannot listen on {host}:{port}: {exc.strerror or exc}"
    return None


def main(argv: Sequence[str] | None = None, env: Mapping[str, str] | None = None) -> int:
    """Run the server until interrupted; returns the exit status (2 for bad settings, with a one-line message)."""
    argv = sys.argv[1:] if argv is None else argv
    try:
        settings = load_settings(argv, env)
        check_backend(settings)
    except SettingsError as exc:
        print(f"ppj serve: error: {exc}", file=sys.stderr)
        return 2

    problem = _cannot_listen(settings.host, settings.port)
    if problem is not None:
        print(f"ppj serve: error: {problem}", file=sys.stderr)
        return 1

    from .app import create_app

    logging.basicConfig(level=settings.log_level.upper(), format="%(levelname)s: %(message)s", stream=sys.stderr)
    return run_app(create_app(settings), settings)


def run_app(app: Starlette, settings: Settings) -> int:
    """Serves `app` with the bounds of `settings` until SIGTERM or SIGINT; the exit status."""
    from . import serving
    from .problems import http_refusals
    from .protocol import MAX_BODY_BYTES

    refusals = http_refusals(
        settings.request_timeout, settings.max_head_bytes, settings.max_connections, MAX_BODY_BYTES
    )
    return serving.run(
        app,
        settings.host,
        settings.port,
        limits_of(settings),
        refusals,
        shutdown_timeout=settings.shutdown_timeout,
        count=app.state.service.count_response,
        access_log=settings.access_log,
    )
