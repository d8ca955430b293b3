"""The one writer of response heads (RFC 9112 section 4 and 5): the status line and the fields, each checked on the
way out, for the app's responses and the HTTP layer's own answers alike.

A field name must be a token and a value may hold no CR, LF, NUL or other control byte but HTAB (RFC 9110 5.1 and
5.5): a value with a line end in it would end the head early and let what follows it be read as another field or
another response. A head that breaks either rule raises `BadHead`; the exchange answers 500 instead and no byte of
the bad head is sent.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from http import HTTPStatus

STATUS_LINES = {s.value: b"HTTP/1.1 %d %s\r\n" % (s.value, s.phrase.encode()) for s in HTTPStatus}
#: The interim answer to `Expect: 100-continue` (RFC 9110 10.1.1), never sent to an HTTP/1.0 client (15.2).
CONTINUE = b"HTTP/1.1 100 Continue\r\n\r\n"

_TOKEN = re.compile(rb"[!#$%&'*+\-.^_`|~0-9a-z]+")
# The bytes a field line may hold: any but the control bytes (HTAB aside); CR and LF are counted apart, since each
# line ends in one CRLF of this module's own.
_LINE_BYTES = bytes(c for c in range(256) if c in (9, 10, 13) or 32 <= c < 127 or c > 127)
#: Field names already found to be tokens (the few an app sends, checked once each); bounded.
_TOKENS: set[bytes] = set()
#: Field blocks already checked whole (a server sends the same few heads again and again); bounded.
_BLOCKS: set[bytes] = set()


class BadHead(ValueError):
    """A response head that cannot be sent as given (bad status, field name or value, or length)."""


def render_head(status: int, fields: Sequence[tuple[bytes, bytes]], date: bytes) -> bytes:
    """The head `HTTP/1.1 <status> <reason>`, `date` (a whole field line, or b""), the fields and the blank line."""
    parts: list[bytes] = []
    for name, value in fields:
        parts += (name, b": ", value, b"\r\n")
    return render_parts(status, parts, date)


def render_parts(status: int, parts: list[bytes], date: bytes) -> bytes:
    """`render_head` of fields given as the flat list [name, b": ", value, b"\r\n", ...] (what a caller that walks
    its fields anyway builds at no cost)."""
    if type(status) is not int or not 100 <= status <= 599:
        raise BadHead(f"status {status!r} is not an integer in 100..599")
    try:
        block = b"".join(parts)
    except TypeError:
        raise BadHead("a field name or value is not bytes") from None
    if block in _BLOCKS:  # the same fields as a head sent before (a repeated response): checked then
        return STATUS_LINES.get(status, b"HTTP/1.1 %d \r\n" % status) + date + block + b"\r\n"
    lines = len(parts) // 4
    if block.translate(None, _LINE_BYTES) or block.count(b"\n") != lines or block.count(b"\r") != lines:
        raise BadHead(f"a control byte, CR or LF in the field {bad_field(parts)!r}")
    for name in parts[::4]:
        if name not in _TOKENS:
            if _TOKEN.fullmatch(name) is None:
                raise BadHead(f"the field name {name!r} is not a lowercase token (ASGI asks for lowercase names)")
            if len(_TOKENS) < 256:
                _TOKENS.add(name)
    if len(_BLOCKS) >= 1024:
        _BLOCKS.clear()
    _BLOCKS.add(block)
    return STATUS_LINES.get(status, b"HTTP/1.1 %d \r\n" % status) + date + block + b"\r\n"


def bad_field(parts: list[bytes]) -> tuple[bytes, bytes] | None:
    """The first field whose line `render_parts` refuses (for its message), or None."""
    for i in range(0, len(parts) - 3, 4):
        line = parts[i] + b": " + parts[i + 2]
        if line.translate(None, _LINE_BYTES) or b"\r" in line or b"\n" in line:
            return parts[i], parts[i + 2]
    return None
