"""The /docs page: the OpenAPI document as plain HTML made on the server, with no scripts and nothing fetched from
elsewhere (its Content-Security-Policy allows only its own inline style, by hash).

The descriptions' inline markdown (`code`, [text](url)) is rendered; the examples name the origin the request came
to (its Host header, when that is a well-formed host), so they can be pasted as they are, and are links; one real
response (count=4, seed=7) is shown as it is sent.
"""

from __future__ import annotations

import base64
import hashlib
import html
import re
from collections.abc import Mapping
from typing import Any

from . import encoders

#: Stands for the request's origin in the page made once at start; it cannot occur in escaped text.
_ORIGIN = "\x00origin\x00"
#: The examples: (what it does, the command before the URL, the path and query).
EXAMPLES = [
    ("16 samples of seed 7 as json", "curl", "/v1/samples?count=16&seed=7"),
    ("2^20 samples as .npy (numpy.load reads it)", "curl -o s.npy", "/v1/samples?count=1048576&seed=7&format=npy"),
    ("the first 4 as csv", "curl", "/v1/samples?count=4&seed=7&format=csv"),
    (
        "a 64 x 32 frame, 4 samples per pixel, as .npy",
        "curl -o f.npy",
        "/v1/frames?width=64&height=32&spp=4&seed=7&format=npy",
    ),
]
EXAMPLE_QUERY = "count=4&seed=7"

_STYLE = """
body{font:15px/1.5 system-ui,sans-serif;max-width:60em;margin:2em auto;padding:0 1em;color:#222}
code,pre{font:13px ui-monospace,monospace;background:#f4f4f4}pre{padding:.6em;overflow:auto;white-space:pre-wrap;
word-break:break-all}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .5em;
text-align:left;vertical-align:top}h2{border-bottom:1px solid #ccc;margin-top:2em}.m{font-weight:bold;color:#05a}
"""
POLICY = (
    "default-src 'none'; style-src 'sha256-"
    + base64.b64encode(hashlib.sha256(_STYLE.encode()).digest()).decode()
    + "'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
)

_INLINE = re.compile(r"`([^`]+)`|\[([^\]]+)\]\(([^)\s]+)\)")
#: A Host header that is a host name, IPv4 or bracketed IPv6 address, with an optional port: nothing else is echoed.
_HOST = re.compile(r"(?:[A-Za-z0-9](?:[A-Za-z0-9.-]{0,251}[A-Za-z0-9])?|\[[0-9A-Fa-f:.]{2,45}\])(?::[0-9]{1,5})?")


def inline(text: str) -> str:
    """HTML of a description: `code` and [text](link) rendered (links only to this server's paths or http(s)),
    everything else escaped."""
    out = []
    pos = 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[pos : m.start()]))
        if m.group(1) is not None:
            out.append(f"<code>{html.escape(m.group(1))}</code>")
        elif m.group(3).startswith(("/", "#", "http://", "https://")):
            out.append(f'<a href="{html.escape(m.group(3))}">{inline(m.group(2))}</a>')
        else:
            out.append(html.escape(m.group(0)))
        pos = m.end()
    out.append(html.escape(text[pos:]))
    return "".join(out)


def request_origin(scope: Mapping[str, Any]) -> str:
    """scheme://host[:port] as the client addressed this server: its Host header, else the listening address."""
    scheme = scope.get("scheme", "http")
    for name, value in scope["headers"]:
        if name == b"host":
            host = value.decode("latin-1")
            if _HOST.fullmatch(host):
                return f"{scheme}://{host}"
            break
    server = scope.get("server") or ("127.0.0.1", 8000)
    host, port = server[0], server[1]
    if ":" in host:
        host = f"[{host}]"
    default = {"http": 80, "https": 443}.get(scheme)
    return f"{scheme}://{host}" if port == default else f"{scheme}://{host}:{port}"


def example_response(algorithm: str, max_count: int) -> str:
    """What GET /v1/samples?count=4&seed=7 answers, as `curl -i` shows it (Date and the like left out)."""
    import ppj

    from .query import etag_for, parse_sample_query

    q = parse_sample_query(EXAMPLE_QUERY.encode(), max(max_count, 4))
    text = encoders.JsonText(q.seed, q.offset, q.count, q.dtype, algorithm)
    # Any backend gives the same bits; cpu is always there.
    body = text.opening + text.rows(ppj.generate(q.count, q.seed, backend="cpu")) + text.closing
    head = [
        "HTTP/1.1 200 OK",
        f"etag: {etag_for(q, 'json')}",
        "cache-control: public, max-age=31536000, immutable",
        "vary: Accept",
        f"content-type: {encoders.MEDIA_TYPES['json']}",
        f"content-length: {len(body)}",
    ]
    return "\n".join(head) + "\n\n" + body.decode()


def _schema_text(schema: dict[str, Any]) -> str:
    parts = [str(schema.get("type", ""))]
    if "enum" in schema:
        parts = ["one of " + ", ".join(map(str, schema["enum"]))]
    if "minimum" in schema or "maximum" in schema:
        parts.append(f"{schema.get('minimum', '')}..{schema.get('maximum', '')}")
    if "default" in schema:
        parts.append(f"default {schema['default']}")
    return "; ".join(p for p in parts if p)


def _link(path: str) -> str:
    """An absolute link on the request's origin (filled in per request) to one of this server's paths."""
    url = _ORIGIN + html.escape(path)
    return f'<a href="{url}">{url}</a>'


def _sentence(summary: str, description: str) -> str:
    return inline(summary) + (". " + inline(description) if description else ".")


def _operation(path: str, method: str, op: dict[str, Any], ops: dict[str, Any]) -> list[str]:
    # A path without required parameters links to itself.
    bare = method == "get" and not any(p.get("required") for p in op.get("parameters", []))
    where = (
        f'<a href="{_ORIGIN}{html.escape(path)}"><code>{html.escape(path)}</code></a>'
        if bare
        else (f"<code>{html.escape(path)}</code>")
    )
    out = [f"<h2 id={html.escape(op['operationId'])}><span class=m>{method.upper()}</span> {where}</h2>"]
    if method == "head" and "get" in ops:
        described = inline(op.get("description", ""))
        out.append(f"<p>As <code>GET {html.escape(path)}</code>, without the body. {described}</p>")
        return out
    out.append(f"<p>{_sentence(op.get('summary', ''), op.get('description', ''))}</p>")
    if op.get("parameters"):
        out.append("<table><tr><th>parameter</th><th>in</th><th>required</th><th>schema</th><th>meaning</th></tr>")
        for p in op["parameters"]:
            out.append(
                f"<tr><td><code>{html.escape(p['name'])}</code></td><td>{html.escape(p['in'])}</td>"
                f"<td>{'yes' if p.get('required') else 'no'}</td>"
                f"<td>{html.escape(_schema_text(p['schema']))}</td><td>{inline(p.get('description', ''))}</td></tr>"
            )
        out.append("</table>")
    out.append("<table><tr><th>status</th><th>meaning</th><th>content</th></tr>")
    for code, r in op["responses"].items():
        types = ", ".join(f"<code>{html.escape(t)}</code>" for t in r.get("content", {}))
        out.append(f"<tr><td>{html.escape(code)}</td><td>{inline(r['description'])}</td><td>{types}</td></tr>")
    out.append("</table>")
    return out


def page_template(spec: dict[str, Any], example: str, problem_types: dict[str, tuple[str, str]]) -> str:
    """The page with the origin left as a placeholder (`render` fills it in)."""
    e = html.escape
    info = spec["info"]
    out = [
        f"<!doctype html><html lang=en><head><meta charset=utf-8><title>{e(info['title'])} API</title>"
        f"<style>{_STYLE}</style></head><body>",
        f"<h1>{e(info['title'])} {e(info['version'])}</h1>",
        f"<p>{inline(info['summary'])} {inline(info['description'])}</p>",
        f"<p>Machine-readable: {_link('/openapi.json')} (OpenAPI 3.1). To see the samples drawn, step through a "
        f"sequence's prefix and copy the matching request: the explorer page, {_link('/')}.</p>",
        "<h2 id=examples>Examples</h2><pre>",
    ]
    for what, command, path in EXAMPLES:
        out.append(f"# {e(what)}\n{e(command)} '{_link(path)}'")
    out.append(f"</pre><p>The answer to <code>GET {_link('/v1/samples?' + EXAMPLE_QUERY)}</code>:</p>")
    out.append(f"<pre id=example-response>{e(example)}</pre>")
    for path, ops in spec["paths"].items():
        for method, op in ops.items():
            out += _operation(path, method, op, ops)
    out.append(
        "<h2 id=problems>Problem types</h2><p>Every error is <code>application/problem+json</code> "
        "(RFC 9457) with <code>type</code>, <code>title</code>, <code>status</code> and <code>detail</code>; "
        "404 and 405 use <code>about:blank</code>.</p>"
    )
    for name, (title, text) in problem_types.items():
        anchor = f"problem-{e(name)}"
        out.append(f"<h3 id={anchor}>{e(title)} (<code>/docs#{anchor}</code>)</h3><p>{inline(text)}</p>")
    out.append("</body></html>")
    return "\n".join(out)


class DocsPage:
    """The page for each origin it is asked for, made from one template; a bounded number kept."""

    KEEP = 64

    def __init__(self, template: str) -> None:
        self.template = template
        self.pages: dict[str, tuple[bytes, str]] = {}

    def render(self, origin: str) -> tuple[bytes, str]:
        """(body, strong ETag) of the page with its examples on `origin`."""
        got = self.pages.get(origin)
        if got is None:
            body = self.template.replace(_ORIGIN, html.escape(origin)).encode()
            got = body, f'"docs-{hashlib.sha256(body).hexdigest()[:32]}"'
            if len(self.pages) >= self.KEEP:
                self.pages.clear()
            self.pages[origin] = got
        return got


def for_service(spec: dict[str, Any], algorithm: str, max_count: int) -> DocsPage:
    from .problems import PROBLEM_TYPES

    return DocsPage(page_template(spec, example_response(algorithm, max_count), PROBLEM_TYPES))
