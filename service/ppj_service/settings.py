"""Service settings: one typed, immutable object read from command-line flags and the environment.

A flag wins over its environment variable, which wins over the default. Every value is checked here, before the
server starts; a bad one raises `SettingsError` whose message names the flag or variable and the allowed range.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import re
from collections.abc import Mapping, Sequence

#: The sequence's index space: 0 <= index < 2^32, so offset + count <= 2^32.
INDEX_SPACE = 1 << 32

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8000
DEFAULT_BACKEND = "auto"
DEFAULT_CACHE_BYTES = 512 * 1024 * 1024
DEFAULT_MAX_COUNT = 16_777_216
#: Off: behind the cache tier every request comes from the proxy's address; deploy/nginx.conf limits per client.
DEFAULT_RATE_LIMIT = 0
MAX_RATE = 1_000_000
DEFAULT_MAX_CONNECTIONS = 1000
MAX_CONNECTIONS = 1_000_000
DEFAULT_KEEP_ALIVE_TIMEOUT = 5
DEFAULT_REQUEST_TIMEOUT = 15
#: A client that accepts no byte of a response for this long is cut off.
DEFAULT_SEND_TIMEOUT = 30
#: The stop deadline: with Kubernetes' 5 s preStop sleep, 20 s ends well inside its 30 s grace period.
DEFAULT_SHUTDOWN_TIMEOUT = 20
MAX_TIMEOUT = 3600
DEFAULT_MAX_HEAD_BYTES = 64 << 10
MIN_HEAD_BYTES = 1 << 10
MAX_HEAD_BYTES = 16 << 20
#: Large responses (streamed, or text encoded in one piece) under way at once; each holds at most a window.
DEFAULT_MAX_STREAMS = 32
MAX_STREAMS = 4096
LOG_LEVELS = ("critical", "error", "warning", "info", "debug")

_BYTE_UNITS = {"": 1, "b": 1, "k": 1 << 10, "kib": 1 << 10, "m": 1 << 20, "mib": 1 << 20, "g": 1 << 30, "gib": 1 << 30}
_BYTES_RE = re.compile(r"\s*([0-9]+)\s*([a-z]*)\s*", re.IGNORECASE)


class SettingsError(ValueError):
    """A setting that the service cannot start with; the message is one line meant for the user."""


@dataclasses.dataclass(frozen=True)
class Settings:
    """Everything the service is configured by."""

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT
    backend: str = DEFAULT_BACKEND
    cache_bytes: int = DEFAULT_CACHE_BYTES
    max_count: int = DEFAULT_MAX_COUNT
    log_level: str = "info"
    access_log: bool = True
    #: Requests per second per client address (token bucket); 0: no limit.
    rate_limit: int = DEFAULT_RATE_LIMIT
    #: Requests a client may send at once before the rate applies; 0: twice the rate.
    rate_burst: int = 0
    #: Connections served at once; a request on a connection beyond them is answered 503.
    max_connections: int = DEFAULT_MAX_CONNECTIONS
    #: Seconds an idle keep-alive connection stays open.
    keep_alive_timeout: int = DEFAULT_KEEP_ALIVE_TIMEOUT
    #: Seconds a client has to send a whole request (head and body), from its first byte or from connecting.
    request_timeout: int = DEFAULT_REQUEST_TIMEOUT
    #: Seconds a client may accept no byte of a response before the connection is aborted.
    send_timeout: int = DEFAULT_SEND_TIMEOUT
    #: Seconds from SIGTERM to exit: responses under way finish within it, what is left is closed.
    shutdown_timeout: int = DEFAULT_SHUTDOWN_TIMEOUT
    #: Bytes of a request line and headers together; a longer head is answered 431.
    max_head_bytes: int = DEFAULT_MAX_HEAD_BYTES
    #: Large responses under way at once; beyond, 503 with Retry-After.
    max_streams: int = DEFAULT_MAX_STREAMS

    def __post_init__(self) -> None:
        if not self.host or any(c.isspace() for c in self.host):
            raise SettingsError(f"host {self.host!r}: must be a host name or IP address without spaces")
        _check_range("port", self.port, 1, 65535)
        if not self.backend:
            raise SettingsError("backend: must be 'auto' or a backend name (see `ppj info`)")
        _check_range("cache_bytes", self.cache_bytes, 0, 1 << 62)
        _check_range("max_count", self.max_count, 1, INDEX_SPACE)
        if self.log_level not in LOG_LEVELS:
            raise SettingsError(f"log_level {self.log_level!r}: must be one of {', '.join(LOG_LEVELS)}")
        _check_range("rate_limit", self.rate_limit, 0, MAX_RATE)
        _check_range("rate_burst", self.rate_burst, 0, MAX_RATE)
        _check_range("max_connections", self.max_connections, 1, MAX_CONNECTIONS)
        _check_range("keep_alive_timeout", self.keep_alive_timeout, 1, MAX_TIMEOUT)
        _check_range("request_timeout", self.request_timeout, 1, MAX_TIMEOUT)
        _check_range("send_timeout", self.send_timeout, 1, MAX_TIMEOUT)
        _check_range("shutdown_timeout", self.shutdown_timeout, 1, MAX_TIMEOUT)
        _check_range("max_head_bytes", self.max_head_bytes, MIN_HEAD_BYTES, MAX_HEAD_BYTES)
        _check_range("max_streams", self.max_streams, 1, MAX_STREAMS)

    @property
    def burst(self) -> int:
        """The token bucket's size: rate_burst, or twice the rate when that is 0."""
        return self.rate_burst or 2 * self.rate_limit


def _check_range(name: str, value: object, low: int, high: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise SettingsError(f"{name} {value!r}: must be an integer in {low}..{high}")


def parse_int(text: str, source: str, low: int, high: int) -> int:
    """A plain decimal integer in low..high; `source` names the flag or variable in the error."""
    s = text.strip()
    if not s.isdigit() or not s.isascii():
        raise SettingsError(f"{source}={text!r}: not an integer; allowed: {low}..{high}")
    value = int(s) if len(s) <= 30 else high + 1
    if not low <= value <= high:
        raise SettingsError(f"{source}={text!r}: out of range; allowed: {low}..{high}")
    return value


def parse_bytes(text: str, source: str) -> int:
    """A byte count: an integer with an optional binary unit (B, K/KiB, M/MiB, G/GiB), e.g. '512MiB'."""
    m = _BYTES_RE.fullmatch(text)
    unit = m.group(2).lower() if m else None
    if m is None or unit not in _BYTE_UNITS:
        raise SettingsError(
            f"{source}={text!r}: not a byte count; use an integer with an optional unit B, KiB, MiB or GiB"
            " (e.g. 536870912 or 512MiB)"
        )
    value = int(m.group(1)) * _BYTE_UNITS[unit] if len(m.group(1)) <= 30 else 1 << 63
    if value > 1 << 62:
        raise SettingsError(f"{source}={text!r}: out of range; allowed: 0..{1 << 62} bytes")
    return value


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ppj serve",
        description="Serve pj-1 sample sequences over HTTP (flags override the PPJ_* environment variables).",
    )
    p.add_argument("--host", help=f"address to bind (env PPJ_HOST, default {DEFAULT_HOST})")
    p.add_argument("--port", help=f"TCP port, 1..65535 (env PPJ_PORT, default {DEFAULT_PORT})")
    p.add_argument(
        "--backend", help="generator backend: auto or a name from `ppj info` (env PPJ_BACKEND, default auto)"
    )
    p.add_argument(
        "--cache-bytes",
        help="bound on the sample cache, e.g. 536870912 or 512MiB; 0 disables it (env PPJ_CACHE_BYTES, default 512MiB)",
    )
    p.add_argument(
        "--max-count",
        help=f"largest count one request may ask for, 1..{INDEX_SPACE}"
        f" (env PPJ_MAX_COUNT, default {DEFAULT_MAX_COUNT})",
    )
    p.add_argument("--log-level", help="critical, error, warning, info or debug (env PPJ_LOG_LEVEL, default info)")
    p.add_argument(
        "--access-log",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="log one line per request (env PPJ_ACCESS_LOG=1|0, default on)",
    )
    p.add_argument(
        "--rate-limit",
        help=f"requests per second per client address, 0..{MAX_RATE}; 0 is no limit"
        f" (env PPJ_RATE_LIMIT, default {DEFAULT_RATE_LIMIT})",
    )
    p.add_argument(
        "--rate-burst",
        help=f"requests a client may send at once, 0..{MAX_RATE}; 0 is twice the rate (env PPJ_RATE_BURST, default 0)",
    )
    p.add_argument(
        "--max-connections",
        help=f"connections served at once, 1..{MAX_CONNECTIONS}; requests beyond get 503"
        f" (env PPJ_MAX_CONNECTIONS, default {DEFAULT_MAX_CONNECTIONS})",
    )
    p.add_argument(
        "--keep-alive-timeout",
        help=f"seconds an idle connection stays open, 1..{MAX_TIMEOUT}"
        f" (env PPJ_KEEP_ALIVE_TIMEOUT, default {DEFAULT_KEEP_ALIVE_TIMEOUT})",
    )
    p.add_argument(
        "--request-timeout",
        help=f"seconds a client has to send a whole request, 1..{MAX_TIMEOUT}"
        f" (env PPJ_REQUEST_TIMEOUT, default {DEFAULT_REQUEST_TIMEOUT})",
    )
    p.add_argument(
        "--send-timeout",
        help=f"seconds a client may read nothing of a response before it is cut off, 1..{MAX_TIMEOUT}"
        f" (env PPJ_SEND_TIMEOUT, default {DEFAULT_SEND_TIMEOUT})",
    )
    p.add_argument(
        "--shutdown-timeout",
        help=f"seconds from SIGTERM to exit; what has not finished by then is closed, 1..{MAX_TIMEOUT}"
        f" (env PPJ_SHUTDOWN_TIMEOUT, default {DEFAULT_SHUTDOWN_TIMEOUT})",
    )
    p.add_argument(
        "--max-head-bytes",
        help=f"longest request head (request line and headers), e.g. 65536 or 64KiB, {MIN_HEAD_BYTES}..{MAX_HEAD_BYTES}"
        " (env PPJ_MAX_HEAD_BYTES, default 64KiB)",
    )
    p.add_argument(
        "--max-streams",
        help=f"large responses under way at once, 1..{MAX_STREAMS}; beyond, 503"
        f" (env PPJ_MAX_STREAMS, default {DEFAULT_MAX_STREAMS})",
    )
    return p


def load_settings(argv: Sequence[str] | None = None, env: Mapping[str, str] | None = None) -> Settings:
    """Settings from flags (argv, without the program name) over environment variables over defaults.

    Raises SettingsError for a bad value; argparse itself exits with status 2 on an unknown flag.
    """
    env = os.environ if env is None else env
    args = _parser().parse_args(list(argv or []))

    def pick(flag: str | None, var: str) -> tuple[str | None, str]:
        if flag is not None:
            return flag, "--" + var[4:].lower().replace("_", "-")
        return env.get(var), var

    values: dict[str, object] = {}
    text, src = pick(args.host, "PPJ_HOST")
    if text is not None:
        values["host"] = text.strip()
        if not values["host"]:
            raise SettingsError(f"{src}={text!r}: must be a host name or IP address")
    text, src = pick(args.port, "PPJ_PORT")
    if text is not None:
        values["port"] = parse_int(text, src, 1, 65535)
    text, src = pick(args.backend, "PPJ_BACKEND")
    if text is not None:
        values["backend"] = text.strip()
        if not values["backend"]:
            raise SettingsError(f"{src}={text!r}: must be 'auto' or a backend name (see `ppj info`)")
    text, src = pick(args.cache_bytes, "PPJ_CACHE_BYTES")
    if text is not None:
        values["cache_bytes"] = parse_bytes(text, src)
    text, src = pick(args.max_count, "PPJ_MAX_COUNT")
    if text is not None:
        values["max_count"] = parse_int(text, src, 1, INDEX_SPACE)
    text, src = pick(args.log_level, "PPJ_LOG_LEVEL")
    if text is not None:
        level = text.strip().lower()
        if level not in LOG_LEVELS:
            raise SettingsError(f"{src}={text!r}: allowed: {', '.join(LOG_LEVELS)}")
        values["log_level"] = level
    if args.access_log is not None:
        values["access_log"] = args.access_log
    elif "PPJ_ACCESS_LOG" in env:
        flag = env["PPJ_ACCESS_LOG"].strip().lower()
        if flag not in ("1", "0", "true", "false", "yes", "no", "on", "off"):
            raise SettingsError(f"PPJ_ACCESS_LOG={env['PPJ_ACCESS_LOG']!r}: allowed: 1 or 0")
        values["access_log"] = flag in ("1", "true", "yes", "on")
    for name, low, high in (
        ("rate_limit", 0, MAX_RATE),
        ("rate_burst", 0, MAX_RATE),
        ("max_connections", 1, MAX_CONNECTIONS),
        ("keep_alive_timeout", 1, MAX_TIMEOUT),
        ("request_timeout", 1, MAX_TIMEOUT),
        ("send_timeout", 1, MAX_TIMEOUT),
        ("shutdown_timeout", 1, MAX_TIMEOUT),
        ("max_streams", 1, MAX_STREAMS),
    ):
        text, src = pick(getattr(args, name), "PPJ_" + name.upper())
        if text is not None:
            values[name] = parse_int(text, src, low, high)
    text, src = pick(args.max_head_bytes, "PPJ_MAX_HEAD_BYTES")
    if text is not None:
        value = parse_bytes(text, src)
        if not MIN_HEAD_BYTES <= value <= MAX_HEAD_BYTES:
            raise SettingsError(f"{src}={text!r}: out of range; allowed: {MIN_HEAD_BYTES}..{MAX_HEAD_BYTES} bytes")
        values["max_head_bytes"] = value
    return Settings(**values)  # type: ignore[arg-type]


def check_backend(settings: Settings) -> None:
    """Refuse a backend that is unknown or cannot run here; 'auto' needs at least one available backend."""
    import ppj

    infos = ppj.backends()
    names = [b["name"] for b in infos if b["name"] != "auto"]  # ppj.backends() lists auto itself; named once below
    available = [b["name"] for b in infos if b.get("available") and b["name"] != "auto"]
    if settings.backend == "auto":
        if not available:
            raise SettingsError("backend auto: no backend is available on this machine (see `ppj info`)")
        return
    if settings.backend not in names:
        raise SettingsError(f"backend {settings.backend!r}: unknown; allowed: auto, {', '.join(names)}")
    if settings.backend not in available:
        info = next(b for b in infos if b["name"] == settings.backend)
        why = info.get("reason") or info.get("error") or "not available on this machine"
        raise SettingsError(f"backend {settings.backend!r}: {why}; available: auto, {', '.join(available) or '(none)'}")
