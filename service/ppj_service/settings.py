"""Service settings: one typed, immutable object read from command-line flags and the environment.

A flag wins over its environment variable, which wins over the default. Every value is checked here, before the
server starts; a bad one raises `SettingsError` whose message names the flag or variable and the allowed range.

Each setting is described once, in `OPTIONS`: its field of `Settings`, how its text reads and what it may be. The
flags (`--cache-bytes`), the variables (`PPJ_CACHE_BYTES`), `--help` and the checks of `Settings` itself all come
from that description.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import re
from collections.abc import Mapping, Sequence
from typing import Any

import ppj
from ppj.integers import IntegerError, parse_decimal

from .names import described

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
MAX_BYTES = 1 << 62
LOG_LEVELS = ("critical", "error", "warning", "info", "debug")
_SWITCH_WORDS = {
    "1": True,
    "true": True,
    "yes": True,
    "on": True,
    "0": False,
    "false": False,
    "no": False,
    "off": False,
}

_BYTE_UNITS = {"": 1, "b": 1, "k": 1 << 10, "kib": 1 << 10, "m": 1 << 20, "mib": 1 << 20, "g": 1 << 30, "gib": 1 << 30}
_BYTES_RE = re.compile(r"\s*([0-9]+)\s*([a-z]*)\s*", re.IGNORECASE)


class SettingsError(ValueError):
    """A setting that the service cannot start with; the message is one line meant for the user."""


# ---- how a setting's text reads --------------------------------------------------------------------------------


def parse_int(text: str, source: str, low: int, high: int) -> int:
    """A decimal integer in low..high, in the one grammar of ppj.integers (digits only: no sign, no spaces);
    `source` names the flag or variable in the error."""
    try:
        return parse_decimal(text, source, high, low)
    except IntegerError as e:
        why = "out of range" if e.out_of_range else "not an integer"
        raise SettingsError(f"{source}={text!r}: {why}; allowed: {low}..{high}") from None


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
    if value > MAX_BYTES:
        raise SettingsError(f"{source}={text!r}: out of range; allowed: 0..{MAX_BYTES} bytes")
    return value


@dataclasses.dataclass(frozen=True)
class Option:
    """One setting: the field of `Settings` it fills, how its text reads, and (for --help) what it is."""

    field: str
    kind: str  # "int", "bytes", "name" (non-empty text), "choice", "switch"
    help: str
    default_shown: str  # the default as --help writes it
    low: int = 0
    high: int = 0
    choices: tuple[str, ...] = ()
    empty: str = ""  # for "name": what the value must be, when it is empty

    @property
    def flag(self) -> str:
        return "--" + self.field.replace("_", "-")

    @property
    def variable(self) -> str:
        return "PPJ_" + self.field.upper()

    def read(self, text: str, source: str) -> object:
        """The value `text` (from the flag or variable `source`) stands for; SettingsError if none."""
        if self.kind == "int":
            return parse_int(text, source, self.low, self.high)
        if self.kind == "bytes":
            size = parse_bytes(text, source)
            if not self.low <= size <= self.high:
                raise SettingsError(f"{source}={text!r}: out of range; allowed: {self.low}..{self.high} bytes")
            return size
        if self.kind == "choice":
            choice = text.strip().lower()
            if choice not in self.choices:
                raise SettingsError(f"{source}={text!r}: allowed: {', '.join(self.choices)}")
            return choice
        if self.kind == "switch":
            word = text.strip().lower()
            if word not in _SWITCH_WORDS:
                raise SettingsError(f"{source}={text!r}: allowed: 1 or 0")
            return _SWITCH_WORDS[word]
        value = text.strip()
        if not value:
            raise SettingsError(f"{source}={text!r}: must be {self.empty}")
        return value

    def check(self, value: object) -> None:
        """Settings' own check of a value given in code (not read from text)."""
        if self.kind in ("int", "bytes"):
            if isinstance(value, bool) or not isinstance(value, int) or not self.low <= value <= self.high:
                raise SettingsError(f"{self.field} {value!r}: must be an integer in {self.low}..{self.high}")
        elif self.kind == "choice":
            if value not in self.choices:
                raise SettingsError(f"{self.field} {value!r}: must be one of {', '.join(self.choices)}")
        elif self.kind == "name" and (not isinstance(value, str) or not value or any(c.isspace() for c in value)):
            raise SettingsError(f"{self.field} {value!r}: must be {self.empty} without spaces")


def _count(field: str, help: str, low: int, high: int, default: int) -> Option:
    return Option(field, "int", f"{help}, {low}..{high}", str(default), low, high)


OPTIONS: tuple[Option, ...] = (
    Option("host", "name", "address to bind", DEFAULT_HOST, empty="a host name or IP address"),
    _count("port", "TCP port", 1, 65535, DEFAULT_PORT),
    Option(
        "backend",
        "name",
        "generator backend: auto or a name from `ppj info`",
        DEFAULT_BACKEND,
        empty="'auto' or a backend name (see `ppj info`)",
    ),
    Option(
        "cache_bytes",
        "bytes",
        "bound on the sample cache, e.g. 536870912 or 512MiB; 0 disables it",
        "512MiB",
        0,
        MAX_BYTES,
    ),
    _count("max_count", "largest count one request may ask for", 1, ppj.INDEX_SPACE, DEFAULT_MAX_COUNT),
    Option("log_level", "choice", "critical, error, warning, info or debug", "info", choices=LOG_LEVELS),
    Option("access_log", "switch", "log one line per request; the variable is 1 or 0", "on"),
    _count("rate_limit", "requests per second per client address; 0 is no limit", 0, MAX_RATE, DEFAULT_RATE_LIMIT),
    _count("rate_burst", "requests a client may send at once; 0 is twice the rate", 0, MAX_RATE, 0),
    _count(
        "max_connections",
        "connections served at once; requests beyond get 503",
        1,
        MAX_CONNECTIONS,
        DEFAULT_MAX_CONNECTIONS,
    ),
    _count("keep_alive_timeout", "seconds an idle connection stays open", 1, MAX_TIMEOUT, DEFAULT_KEEP_ALIVE_TIMEOUT),
    _count("request_timeout", "seconds a client has to send a whole request", 1, MAX_TIMEOUT, DEFAULT_REQUEST_TIMEOUT),
    _count(
        "send_timeout",
        "seconds a client may read nothing of a response before it is cut off",
        1,
        MAX_TIMEOUT,
        DEFAULT_SEND_TIMEOUT,
    ),
    _count(
        "shutdown_timeout",
        "seconds from SIGTERM to exit; what has not finished by then is closed",
        1,
        MAX_TIMEOUT,
        DEFAULT_SHUTDOWN_TIMEOUT,
    ),
    Option(
        "max_head_bytes",
        "bytes",
        f"longest request head (request line and headers), e.g. 65536 or 64KiB, {MIN_HEAD_BYTES}..{MAX_HEAD_BYTES}",
        "64KiB",
        MIN_HEAD_BYTES,
        MAX_HEAD_BYTES,
    ),
    _count("max_streams", "large responses under way at once; beyond, 503", 1, MAX_STREAMS, DEFAULT_MAX_STREAMS),
)


# ---- the settings ----------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Settings:
    """Everything the service is configured by (OPTIONS says what each may be)."""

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
        for option in OPTIONS:
            option.check(getattr(self, option.field))

    @property
    def burst(self) -> int:
        """The token bucket's size: rate_burst, or twice the rate when that is 0."""
        return self.rate_burst or 2 * self.rate_limit


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ppj serve",
        description=f"Serve sample sequences over HTTP: {described()} (default {ppj.ALGORITHM}). Flags override the"
        " PPJ_* environment variables.",
    )
    for option in OPTIONS:
        text = f"{option.help} (env {option.variable}, default {option.default_shown})"
        if option.kind == "switch":
            p.add_argument(option.flag, dest=option.field, action=argparse.BooleanOptionalAction, help=text)
        else:
            p.add_argument(option.flag, dest=option.field, help=text)
    return p


def load_settings(argv: Sequence[str] | None = None, env: Mapping[str, str] | None = None) -> Settings:
    """Settings from flags (argv, without the program name) over environment variables over defaults.

    Raises SettingsError for a bad value; argparse itself exits with status 2 on an unknown flag.
    """
    env = os.environ if env is None else env
    args = _parser().parse_args(list(argv or []))
    values: dict[str, Any] = {}  # each of its field's type, as Option.read made it
    for option in OPTIONS:
        given = getattr(args, option.field)
        if given is not None:
            values[option.field] = given if option.kind == "switch" else option.read(given, option.flag)
        elif option.variable in env:
            values[option.field] = option.read(env[option.variable], option.variable)
    return Settings(**values)


def check_backend(settings: Settings) -> None:
    """Refuse a backend that is unknown or cannot run here; 'auto' needs at least one available backend."""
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
        why = info.get("reason") or "not available on this machine"
        raise SettingsError(f"backend {settings.backend!r}: {why}; available: auto, {', '.join(available) or '(none)'}")
