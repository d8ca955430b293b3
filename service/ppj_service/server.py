"""`ppj serve`: read the settings, check them, and run the app on uvicorn."""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence

from .settings import SettingsError, check_backend, load_settings


def _server_class():
    import contextlib
    import signal
    import threading

    import uvicorn

    class Server(uvicorn.Server):
        """uvicorn's server, except that a graceful stop on SIGTERM or SIGINT exits 0.

        uvicorn re-raises the signal after draining, so the process would end as killed by SIGTERM (143) although
        every in-flight request finished; supervisors (Kubernetes, podman, systemd) read that as a failure.
        """

        @contextlib.contextmanager
        def capture_signals(self):
            if threading.current_thread() is not threading.main_thread():
                yield
                return
            handled = (signal.SIGINT, signal.SIGTERM)
            original = {sig: signal.signal(sig, self.handle_exit) for sig in handled}
            try:
                yield
            finally:
                for sig, handler in original.items():
                    signal.signal(sig, handler)

    return Server


def main(argv: Sequence[str] | None = None, env: Mapping[str, str] | None = None) -> int:
    """Run the server until interrupted; returns the exit status (2 for bad settings, with a one-line message)."""
    argv = sys.argv[1:] if argv is None else argv
    try:
        settings = load_settings(argv, env)
        check_backend(settings)
    except SettingsError as exc:
        print(f"ppj serve: error: {exc}", file=sys.stderr)
        return 2

    import uvicorn

    from .app import create_app
    from .limits import protocol_class

    app = create_app(settings)
    config = uvicorn.Config(
        app,
        host=settings.host,
        port=settings.port,
        log_level=settings.log_level,
        access_log=settings.access_log,
        server_header=False,
        proxy_headers=False,
        lifespan="on",
        http=protocol_class(settings.request_timeout),
        # uvicorn answers 503 once `connections >= limit_concurrency`, counting the asking one: +1 serves exactly
        # max_connections at once.
        limit_concurrency=settings.max_connections + 1,
        timeout_keep_alive=settings.keep_alive_timeout,
    )
    server = _server_class()(config)
    server.run()
    # uvicorn leaves the status in `started`/exit paths: a failed bind (port in use) never started.
    return 0 if server.started else 1
