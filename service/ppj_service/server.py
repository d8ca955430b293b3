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


def _cannot_listen(host: str, port: int) -> str | None:
    """Why the server could not listen on host:port (e.g. the port is in use), or None.

    Checked before the app starts: uvicorn binds only after the app's startup, then exits with its own status 3.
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
    try:
        server.run()
    except SystemExit:
        if server.started:
            raise
    # A start that failed all the same (the port taken since the check, the app's startup) is 1, not uvicorn's 3.
    return 0 if server.started else 1
