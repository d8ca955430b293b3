"""The service's OpenAPI 3.1 document, written by hand, and the /docs page rendered from it.

The limits in it (the largest count) come from the running service's settings, so the document always states what
this server accepts. The /docs page is plain HTML made on the server: no scripts, nothing fetched from elsewhere.
"""

from __future__ import annotations

import html
from typing import TYPE_CHECKING, Any

from . import encoders
from .problems import PROBLEM_JSON, PROBLEM_TYPES
from .settings import INDEX_SPACE

if TYPE_CHECKING:
    from .app import Service

UINT64_MAX = (1 << 64) - 1


def _problem_response(text: str) -> dict[str, Any]:
    return {"description": text, "content": {PROBLEM_JSON: {"schema": {"$ref": "#/components/schemas/Problem"}}}}


def document(service: Service) -> dict[str, Any]:
    max_count = service.settings.max_count
    algorithm = service.algorithm
    cache_headers = {
        "ETag": {
            "description": "Strong tag naming the algorithm and every parameter, e.g. "
            f'"{algorithm}-s7-o0-c16-float32-json".',
            "schema": {"type": "string"},
        },
        "Cache-Control": {
            "description": "public, max-age=31536000, immutable: a sequence never changes.",
            "schema": {"type": "string"},
        },
        "Vary": {
            "description": "Accept, when `format` was not given and the Accept header chose it.",
            "schema": {"type": "string"},
        },
    }
    params = [
        {
            "name": "count",
            "in": "query",
            "required": True,
            "description": f"Number of samples, 0..{max_count} (this server's limit).",
            "schema": {"type": "integer", "minimum": 0, "maximum": max_count},
        },
        {
            "name": "seed",
            "in": "query",
            "required": False,
            "description": "Any unsigned 64-bit integer.",
            "schema": {"type": "integer", "minimum": 0, "maximum": UINT64_MAX, "default": 0},
        },
        {
            "name": "offset",
            "in": "query",
            "required": False,
            "description": f"Index of the first sample; offset + count must be at most {INDEX_SPACE}.",
            "schema": {"type": "integer", "minimum": 0, "maximum": INDEX_SPACE, "default": 0},
        },
        {
            "name": "dtype",
            "in": "query",
            "required": False,
            "description": "uint32: the raw fixed-point coordinates u; float64: u * 2^-32 (exact); "
            "float32: (u >> 8) * 2^-24 (exact, never 1.0).",
            "schema": {"type": "string", "enum": list(encoders.DTYPES), "default": "float32"},
        },
        {
            "name": "format",
            "in": "query",
            "required": False,
            "description": "Body format. When absent, the Accept header chooses (application/json, "
            "application/x-npy, application/octet-stream, text/csv), and json when it does not say.",
            "schema": {"type": "string", "enum": list(encoders.FORMATS)},
        },
        {
            "name": "If-None-Match",
            "in": "header",
            "required": False,
            "description": "Entity tags (or *) of a copy the client holds; a match answers 304.",
            "schema": {"type": "string"},
        },
    ]
    binary = {"schema": {"type": "string", "format": "binary"}}
    sample_content = {
        "application/json": {"schema": {"$ref": "#/components/schemas/SampleSet"}},
        "application/x-npy": binary,
        "application/octet-stream": binary,
        "text/csv": {"schema": {"type": "string"}},
    }
    errors = {
        "400": _problem_response("A parameter is missing, malformed, out of range, repeated or unknown."),
        "406": _problem_response("`format` absent and the Accept header matches no format."),
        "503": _problem_response("No backend could generate the samples, or too many connections."),
    }
    if service.settings.rate_limit:
        errors["429"] = _problem_response(
            f"More than {service.settings.rate_limit} requests a second from this client; see Retry-After."
        )
    samples_get = {
        "operationId": "getSamples",
        "summary": "A window of a pj-1 sample sequence",
        "description": "Rows [offset, offset + count) of the sequence of `seed`, shape (count, 2), as (x, y) in "
        "[0, 1)^2 (or raw uint32). Formats: json (numbers that parse back exactly), npy (the .npy "
        "format), bin (little-endian rows, 8 bytes per sample, 16 for float64), csv (a header "
        "`x,y`, then one line per sample). Unknown query parameters are refused.",
        "parameters": params,
        "responses": {
            "200": {"description": "The samples.", "headers": cache_headers, "content": sample_content},
            "304": {"description": "If-None-Match matched: the client's copy is current.", "headers": cache_headers},
            **errors,
        },
    }
    samples_head = {
        "operationId": "headSamples",
        "summary": "Headers of GET /v1/samples, no body",
        "description": "The same headers as GET, with Content-Length. For bin and npy they follow from the "
        "parameters alone, so nothing is generated.",
        "parameters": params,
        "responses": {
            "200": {"description": "Headers only.", "headers": cache_headers},
            "304": {"description": "If-None-Match matched.", "headers": cache_headers},
            "400": {"description": "Bad parameter (no body)."},
            "406": {"description": "No acceptable format (no body)."},
            "503": {"description": "No backend could generate (no body)."},
        },
    }
    json_ok = {"description": "OK", "content": {"application/json": {"schema": {"type": "object"}}}}
    return {
        "openapi": "3.1.0",
        "info": {
            "title": "ppj",
            "version": service.version,
            "summary": f"Progressive jittered ({algorithm}) 2D sample sequences by count and seed.",
            "description": "Every sequence is a pure function of (seed, index), so responses never change: they "
            "carry a strong ETag and are cacheable for a year. Errors are RFC 9457 problem details.",
            "license": {"name": "see the project's license"},
        },
        "paths": {
            "/v1/samples": {"get": samples_get, "head": samples_head},
            "/healthz": {
                "get": {
                    "operationId": "getHealth",
                    "summary": "Liveness",
                    "responses": {
                        "200": {
                            "description": "The server answers.",
                            "content": {
                                "application/json": {
                                    "schema": {
                                        "type": "object",
                                        "required": ["status"],
                                        "properties": {"status": {"const": "ok"}},
                                    }
                                }
                            },
                        }
                    },
                }
            },
            "/v1/info": {
                "get": {
                    "operationId": "getInfo",
                    "summary": "Version, algorithm, backend and device, limits, cache figures",
                    "responses": {
                        "200": {
                            "description": "About this server.",
                            "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Info"}}},
                        }
                    },
                }
            },
            "/metrics": {
                "get": {
                    "operationId": "getMetrics",
                    "summary": "Counters in the Prometheus text format",
                    "responses": {
                        "200": {
                            "description": "Prometheus text exposition format 0.0.4.",
                            "content": {"text/plain": {"schema": {"type": "string"}}},
                        }
                    },
                }
            },
            "/openapi.json": {
                "get": {"operationId": "getOpenApi", "summary": "This document", "responses": {"200": json_ok}}
            },
            "/docs": {
                "get": {
                    "operationId": "getDocs",
                    "summary": "This document as a page",
                    "responses": {
                        "200": {"description": "HTML.", "content": {"text/html": {"schema": {"type": "string"}}}}
                    },
                }
            },
        },
        "components": {
            "schemas": {
                "SampleSet": {
                    "type": "object",
                    "required": ["algorithm", "seed", "offset", "count", "dtype", "samples"],
                    "additionalProperties": False,
                    "properties": {
                        "algorithm": {"const": algorithm},
                        "seed": {"type": "integer", "minimum": 0, "maximum": UINT64_MAX},
                        "offset": {"type": "integer", "minimum": 0, "maximum": INDEX_SPACE},
                        "count": {"type": "integer", "minimum": 0, "maximum": max_count},
                        "dtype": {"type": "string", "enum": list(encoders.DTYPES)},
                        "samples": {
                            "type": "array",
                            "maxItems": max_count,
                            "items": {
                                "type": "array",
                                "minItems": 2,
                                "maxItems": 2,
                                "items": {"type": "number", "minimum": 0, "maximum": (1 << 32) - 1},
                            },
                        },
                    },
                },
                "Problem": {
                    "type": "object",
                    "required": ["type", "title", "status", "detail"],
                    "properties": {
                        "type": {"type": "string", "format": "uri-reference"},
                        "title": {"type": "string"},
                        "status": {"type": "integer", "minimum": 400, "maximum": 599},
                        "detail": {"type": "string"},
                        "instance": {"type": "string", "format": "uri-reference"},
                        "parameter": {"type": "string", "description": "The parameter at fault."},
                        "allowed": {"type": "string", "description": "What the parameter may be."},
                    },
                },
                "Info": {
                    "type": "object",
                    "required": ["service", "version", "algorithm", "backend", "backends", "limits", "cache"],
                    "properties": {
                        "service": {"const": "ppj"},
                        "version": {"type": "string"},
                        "algorithm": {"type": "string"},
                        "backend": {"type": "object", "required": ["requested"]},
                        "backends": {"type": "array", "items": {"type": "object", "required": ["name", "available"]}},
                        "limits": {"type": "object", "required": ["max_count", "index_space", "cache_bytes"]},
                        "cache": {
                            "type": "object",
                            "required": ["hits", "misses", "evictions", "bytes", "entries"],
                            "additionalProperties": {"type": "integer", "minimum": 0},
                        },
                    },
                },
            }
        },
    }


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
