"""Header logic of conditional requests and content negotiation (RFC 9110 sections 12.5.1 and 13.1.2)."""

from __future__ import annotations

import re

_ETAG_RE = re.compile(r'\s*(?:W/)?"([\x21\x23-\x7e\x80-\xff]*)"\s*(?:,|$)')
#: Empty list elements and the whitespace around them (RFC 9110 5.6.1: a recipient ignores them).
_EMPTY_RE = re.compile(r"[\s,]*")


def none_match(header: str, etag: str) -> bool:
    """True when If-None-Match `header` matches the strong tag `etag` (quoted): `*`, or any listed tag by weak
    comparison. A malformed header matches nothing (the request is then answered in full)."""
    header = header.strip()
    if header == "*":
        return True
    opaque = etag.strip('"')
    pos = 0
    while (pos := _EMPTY_RE.match(header, pos).end()) < len(header):  # type: ignore[union-attr]  # [\s,]* matches at any position
        m = _ETAG_RE.match(header, pos)
        if m is None:
            return False
        if m.group(1) == opaque:
            return True
        pos = m.end()
    return False


def parse_accept(header: str) -> list[tuple[str, str, float]]:
    """[(type, subtype, q)] of an Accept header; parameters other than q are ignored, bad items skipped."""
    out: list[tuple[str, str, float]] = []
    for item in header.split(","):
        parts = [p.strip() for p in item.split(";")]
        media = parts[0].lower()
        if "/" not in media:
            continue
        typ, _, sub = media.partition("/")
        q = 1.0
        for param in parts[1:]:
            name, _, value = param.partition("=")
            if name.strip().lower() == "q":
                try:
                    q = float(value.strip())
                except ValueError:
                    q = 0.0
                q = q if 0.0 <= q <= 1.0 else 0.0
        out.append((typ.strip(), sub.strip(), q))
    return out


def _quality(ranges: list[tuple[str, str, float]], media: str) -> float:
    """q of the most specific range that matches `media` ("type/subtype"), 0 when none does."""
    typ, _, sub = media.partition("/")
    best, best_rank = 0.0, -1
    for rt, rs, q in ranges:
        if rt == typ and rs == sub:
            rank = 2
        elif rt == typ and rs == "*":
            rank = 1
        elif rt == "*" and rs == "*":
            rank = 0
        else:
            continue
        if rank > best_rank:
            best, best_rank = q, rank
    return best


def choose(header: str | None, offers: list[tuple[str, list[str]]]) -> str | None:
    """The offer (name, media types it answers to) the Accept header prefers; the first offer when there is no
    header; None when the header rules every offer out. Ties go to the earlier offer."""
    if header is None or not header.strip():
        return offers[0][0]
    ranges = parse_accept(header)
    if not ranges:
        return offers[0][0]
    best_name, best_q = None, 0.0
    for name, medias in offers:
        q = max(_quality(ranges, m) for m in medias)
        if q > best_q:
            best_name, best_q = name, q
    return best_name
