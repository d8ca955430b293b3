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

# A block of `name: value CRLF` lines whose names are tokens (RFC 9110 5.6.2) and whose values hold no control byte
# but HTAB. The block is checked whole (one regex call a head); a value that smuggles in a CRLF can still match the
# pattern as two lines, so the number of line ends is compared with the number of fields as well.
_FIELDS = re.compile(rb"(?:[!#$%&'*+\-.^_`|~0-9A-Za-z]+: [^\x00-\x08\x0a-\x1f\x7f]*\r\n)*")


class BadHead(ValueError):
    """A response head that cannot be sent as given (bad status, field name or value, or length)."""


def render_head(status: int, fields: Sequence[tuple[bytes, bytes]], date: bytes) -> bytes:
    """The head `HTTP/1.1 <status> <reason>`, `date` (a whole field line, or b""), the fields and the blank line."""
    if type(status) is not int or not 100 <= status <= 599:
        raise BadHead(f"status {status!r} is not an integer in 100..599")
    try:
        block = b"".join([name + b": " + value + b"\r\n" for name, value in fields])
    except TypeError:
        raise BadHead("a field name or value is not bytes") from None
    if _FIELDS.fullmatch(block) is None or block.count(b"\n") != len(fields):
        raise BadHead(f"a field name that is not a token or a value with a control byte in {bad_field(fields)!r}")
    return STATUS_LINES.get(status, b"HTTP/1.1 %d \r\n" % status) + date + block + b"\r\n"


def bad_field(fields: Sequence[tuple[bytes, bytes]]) -> tuple[bytes, bytes] | None:
    """The first field `render_head` refuses (for its message), or None."""
    for name, value in fields:
        line = name + b": " + value + b"\r\n"
        if _FIELDS.fullmatch(line) is None or line.count(b"\n") != 1:
            return name, value
    return None


def content_length(value: bytes) -> int:
    """An app's Content-Length value (1*DIGIT, RFC 9110 8.6) as an integer."""
    if not value or not value.isdigit() or not value.isascii():
        raise BadHead(f"content-length {value!r} is not a decimal number")
    return int(value)
