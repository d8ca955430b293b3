"""`ppj serve`: read the settings, check them, and run the app on the service's HTTP/1.1 layer."""

from __future__ import annotations

import logging
import sys
from collections.abc import Mapping, Sequence

from .settings import Settings, SettingsError, check_backend, load_settings


def limits_of(settings: Settings):  # -> protocol.Limits
    from .protocol import Limits

    return Limits(
        request_timeout=settings.request_timeout,
        keep_alive_timeout=settings.keep_alive_timeout,
        send_timeout=settings.send_timeout,
        max_head_bytes=settings.max_head_bytes,
        max_connections=settings.max_connections,
    )


def main(argv: Sequence[str] | None = None, env: Mapping[str, str] | None = None) -> int:
    """Run the server until interrupted; returns the exit status (2 for bad settings, with a one-line message)."""
    argv = sys.argv[1:] if argv is None else argv
    try:
        settings = load_settings(argv, env)
        check_backend(settings)
    except SettingsError as exc:
        print(f"ppj serve: error: {exc}", file=sys.stderr)
        return 2

    from .app import create_app

    logging.basicConfig(level=settings.log_level.upper(), format="%(levelname)s: %(message)s", stream=sys.stderr)
    return run_app(create_app(settings), settings)


def run_app(app, settings: Settings) -> int:  # app: the Starlette app of create_app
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
