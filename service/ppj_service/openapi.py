"""The service's OpenAPI 3.1 document, kept as data (openapi.yaml; docs.py renders it as the /docs page).

The limits in it (the largest count) come from the running service's settings, so the document always states what
this server accepts. The explorer's paths come from explorer.py, which owns those files.
"""

from __future__ import annotations

import copy
import functools
import re
import string
from pathlib import Path
from typing import Any

import yaml

import ppj

from . import encoders, explorer, names
from .problems import PROBLEM_JSON
from .state import Service

#: A string that is one marker alone, e.g. "${max_count}": replaced by the value itself (a number, a list).
_MARKER = re.compile(r"\$\{(\w+)\}")


@functools.cache
def _template() -> dict[str, Any]:
    document: dict[str, Any] = yaml.safe_load(Path(__file__).with_name("openapi.yaml").read_text(encoding="utf-8"))
    return document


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
        "algorithms": list(ppj.ALGORITHMS),
        "algorithm_list": names.listed(),
        "algorithm_descriptions": names.described(),
        "max_dimensions": ppj.MAX_DIMENSIONS,
    }
    spec: dict[str, Any] = _fill(_template(), values)
    spec["paths"].update(explorer.openapi_paths())
    if service.settings.rate_limit:
        for path in ("/v1/samples", "/v1/frames"):
            spec["paths"][path]["get"]["responses"]["429"] = _problem_response(
                f"More than {service.settings.rate_limit} requests a second from this client; see Retry-After."
            )
    return spec
