"""What a request head must satisfy before anything answers it (RFC 9112 and RFC 9110), past what httptools' parser
already refuses (bad syntax, Content-Length with Transfer-Encoding, two lengths, a coding after chunked, obs-fold,
bare CR or LF: all `malformed`).

`check_head` names the refusal a head earns, or none:
- `simple-request`: an HTTP/0.9 request line (no version, or "HTTP/0.9"; the parser lets it through): 400, since such a
  line is not HTTP/1.x syntax (RFC 9112 3: a request-line ends with the protocol version) and no 0.9 response exists;
- `version`: a version other than HTTP/1.0 and HTTP/1.1 that the parser lets through (2.0): 505;
- `target`: the authority-form (CONNECT), `*` with a method other than OPTIONS, an absolute-form of a scheme other
  than http or https (RFC 9112 3.2): 400;
- `host`: an HTTP/1.1 request without Host, any request with two Host lines or a Host value that is not
  `uri-host [":" port]` (RFC 9112 3.2): 400;
- `malformed`: Transfer-Encoding in an HTTP/1.0 request, whose framing RFC 9112 6.1 says to treat as faulty: 400;
- `body-too-large`: a Content-Length over the body bound, refused from the head instead of after the body: 413;
- `expectation`: an Expect member other than 100-continue in an HTTP/1.1 request (RFC 9110 10.1.1): 417.
HTTP/1.0 requests have their Expect ignored, as 10.1.1 requires of 100-continue.
"""

from __future__ import annotations

import re

import httptools

#: Header names the checks read; the connection collects only these for them.
WATCHED = frozenset((b"host", b"expect", b"transfer-encoding", b"content-length"))

# uri-host [":" port] (RFC 3986 3.2.2, 3.2.3): an IP-literal in brackets, or a reg-name (which covers IPv4address):
# unreserved, sub-delims and percent-encodings; the empty value is valid (RFC 9112 3.2).
_HOST = re.compile(
    rb"(?:\[(?:[0-9A-Fa-f:.]+|v[0-9A-Fa-f]+\.[A-Za-z0-9\-._~!$&'()*+,;=:]+)\]"
    rb"|(?:[A-Za-z0-9\-._~!$&'()*+,;=]|%[0-9A-Fa-f]{2})*)(?::[0-9]*)?"
)


class Verdict:
    """What the head decided: a refusal (or None), whether a 100 Continue is owed before the body, and the Host the
    request names when its target is absolute (RFC 9112 3.2.2: that one, not the Host field)."""

    __slots__ = ("authority", "expect", "options", "refuse")

    def __init__(self) -> None:
        self.refuse: str | None = None
        self.expect = False
        self.options = False  # OPTIONS *: the server's own answer, 200 with Allow
        self.authority: bytes | None = None


#: Host values already found valid (the few a server is reached by, checked once each); bounded.
_HOSTS: set[bytes] = set()


def check_head(
    version: str, method: str, target: bytes, watched: list[tuple[bytes, bytes]], max_body: int
) -> Verdict | None:
    """The verdict on a head, or None for the common head that needs nothing: an HTTP/1.1 request for a path with
    one Host already seen valid and no body, Expect or Transfer-Encoding."""
    one_host = len(watched) == 1 and watched[0][0] == b"host"
    if one_host and version == "1.1" and target[:1] == b"/" and watched[0][1] in _HOSTS:
        return None
    verdict = Verdict()
    verdict.refuse = _check(verdict, version, method, target, watched, max_body)
    return verdict


def _check(
    verdict: Verdict, version: str, method: str, target: bytes, watched: list[tuple[bytes, bytes]], max_body: int
) -> str | None:
    if version != "1.1" and version != "1.0":
        return "simple-request" if version.startswith("0.") else "version"
    refuse = _check_target(verdict, method, target)
    if refuse is not None:
        return refuse
    hosts = [value for name, value in watched if name == b"host"]
    if len(hosts) > 1 or (not hosts and version == "1.1"):
        return "host"
    if hosts and hosts[0] not in _HOSTS:
        if _HOST.fullmatch(hosts[0]) is None:
            return "host"
        if len(_HOSTS) < 256:
            _HOSTS.add(hosts[0])
    body = False
    expectations: list[bytes] = []
    for name, value in watched:
        if name == b"transfer-encoding":
            if version == "1.0":
                return "malformed"
            body = True
        elif name == b"content-length":
            length = int(value)  # digits only: the parser refuses any other Content-Length
            if length > max_body:
                return "body-too-large"
            body = body or length > 0
        elif name == b"expect":
            expectations += (e.strip().lower() for e in value.split(b","))
    expectations = [e for e in expectations if e]
    if expectations and version == "1.1":
        if any(e != b"100-continue" for e in expectations):
            return "expectation"
        verdict.expect = body
    return None


def _check_target(verdict: Verdict, method: str, target: bytes) -> str | None:
    if target[:1] == b"/":
        return None
    if target == b"*":
        if method != "OPTIONS":
            return "target"
        verdict.options = True
        return None
    if method == "CONNECT":
        return "target"  # authority-form: this server is no proxy
    parsed = httptools.parse_url(target)  # the parser accepted it as a URL; an absolute-form has a scheme
    if parsed.schema is None or parsed.schema.lower() not in (b"http", b"https") or not parsed.host:
        return "target"
    host = b"[" + parsed.host + b"]" if b":" in parsed.host else parsed.host
    verdict.authority = host if parsed.port is None else host + b":%d" % parsed.port
    return None
