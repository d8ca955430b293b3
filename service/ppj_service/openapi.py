"""The service's OpenAPI 3.1 document, kept as data (openapi.yaml), and the /docs page rendered from it.

The limits in it (the largest count) come from the running service's settings, so the document always states what
this server accepts. The /docs page is plain HTML made on the server: no scripts, nothing fetched from elsewhere.
"""

from __future__ import annotations

import copy
import functools
import html
import re
import string
from pathlib import Path
from typing import Any

import yaml

import ppj

from . import encoders
from .problems import PROBLEM_JSON, PROBLEM_TYPES
from .state import Service

#: A string that is one marker alone, e.g. "${max_count}": replaced by the value itself (a number, a list).
_MARKER = re.compile(r"\$\{(\w+)\}")


@functools.cache
def _template() -> dict[str, Any]:
    return yaml.safe_load(Path(__file__).with_name("openapi.yaml").read_text(encoding="utf-8"))  # type: ignore[no-any-return]


def _fill(node: Any, values: dict[str, Any]) -> Any:
    if isinstance(node, dict):
        return {key: _fill(value, values) for key, value in node.items()}
    if isinstance(node, list):
        return [_fill(value, values) for value in node]
    if isinstance(node, str) and "$" in node:
        whole = _MARKER.fullmatch(node)
        return copy.deepcopy(values[whole.group(1)]) if whole else string.Template(node).substitute(values)
    return node


def _problem_response(text: str) -> dict[str, Any]:
    return {"description": text, "content": {PROBLEM_JSON: {"schema": {"$ref": "#/components/schemas/Problem"}}}}


def document(service: Service) -> dict[str, Any]:
    values = {
        "version": service.version,
        "algorithm": service.algorithm,
        "max_count": service.settings.max_count,
        "index_space": ppj.INDEX_SPACE,
        "max_seed": ppj.MAX_SEED,
        "dtypes": list(ppj.DTYPES),
        "formats": list(encoders.FORMATS),
    }
    spec: dict[str, Any] = _fill(_template(), values)
    if service.settings.rate_limit:
        spec["paths"]["/v1/samples"]["get"]["responses"]["429"] = _problem_response(
            f"More than {service.settings.rate_limit} requests a second from this client; see Retry-After."
        )
    return spec


# ---- /docs ----------------------------------------------------------------------------------------------------

_STYLE = """
body{font:15px/1.5 system-ui,sans-serif;max-width:60em;margin:2em auto;padding:0 1em;color:#222}
code,pre{font:13px ui-monospace,monospace;background:#f4f4f4}pre{padding:.6em;overflow:auto}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.25em .5em;text-align:left;
vertical-align:top}h2{border-bottom:1px solid #ccc;margin-top:2em}.m{font-weight:bold;color:#05a}
"""


def _schema_text(schema: dict[str, Any]) -> str:
    parts = [str(schema.get("type", ""))]
    if "enum" in schema:
        parts = ["one of " + ", ".join(map(str, schema["enum"]))]
    if "minimum" in schema or "maximum" in schema:
        parts.append(f"{schema.get('minimum', '')}..{schema.get('maximum', '')}")
    if "default" in schema:
        parts.append(f"default {schema['default']}")
    return "; ".join(p for p in parts if p)


def docs_page(spec: dict[str, Any]) -> str:
    e = html.escape
    out = [
        f"<!doctype html><html lang=en><head><meta charset=utf-8><title>{e(spec['info']['title'])} API</title>"
        f"<style>{_STYLE}</style></head><body>",
        f"<h1>{e(spec['info']['title'])} {e(spec['info']['version'])}</h1>",
        f"<p>{e(spec['info']['summary'])} {e(spec['info']['description'])}</p>",
        "<p>Machine-readable: <a href=/openapi.json>/openapi.json</a> (OpenAPI 3.1).</p>",
        "<pre>curl '127.0.0.1:8000/v1/samples?count=16&amp;seed=7'\n"
        "curl -o s.npy '127.0.0.1:8000/v1/samples?count=1048576&amp;seed=7&amp;format=npy'</pre>",
    ]
    for path, ops in spec["paths"].items():
        for method, op in ops.items():
            out.append(
                f"<h2 id={e(op['operationId'])}><span class=m>{method.upper()}</span> <code>{e(path)}</code>"
                f"</h2><p>{e(op.get('summary', ''))}. {e(op.get('description', ''))}</p>"
            )
            if op.get("parameters"):
                out.append(
                    "<table><tr><th>parameter</th><th>in</th><th>required</th><th>schema</th><th>meaning</th></tr>"
                )
                for p in op["parameters"]:
                    out.append(
                        f"<tr><td><code>{e(p['name'])}</code></td><td>{e(p['in'])}</td>"
                        f"<td>{'yes' if p.get('required') else 'no'}</td>"
                        f"<td>{e(_schema_text(p['schema']))}</td><td>{e(p.get('description', ''))}</td></tr>"
                    )
                out.append("</table>")
            out.append("<table><tr><th>status</th><th>meaning</th><th>content</th></tr>")
            for code, r in op["responses"].items():
                types = ", ".join(r.get("content", {}))
                out.append(f"<tr><td>{e(code)}</td><td>{e(r['description'])}</td><td>{e(types)}</td></tr>")
            out.append("</table>")
    out.append(
        "<h2 id=problems>Problem types</h2><p>Every error is <code>application/problem+json</code> "
        "(RFC 9457) with <code>type</code>, <code>title</code>, <code>status</code> and <code>detail</code>; "
        "404 and 405 use <code>about:blank</code>.</p>"
    )
    for name, (title, text) in PROBLEM_TYPES.items():
        out.append(f"<h3 id=problem-{e(name)}>{e(title)} (<code>/docs#problem-{e(name)}</code>)</h3><p>{e(text)}</p>")
    out.append("</body></html>")
    return "\n".join(out)
