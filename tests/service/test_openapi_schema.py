"""schemathesis against the service's own /openapi.json: no 5xx, and no response that breaks the document."""

from __future__ import annotations

import schemathesis
from hypothesis import HealthCheck, settings

from ppj_service import Settings, create_app

INDEX_SPACE = 2**32
MAX_COUNT = 4096
# A small limit keeps generated requests (and their bodies) small; the document states this limit.
app = create_app(Settings(max_count=MAX_COUNT, cache_bytes=8 << 20))
schema = schemathesis.openapi.from_asgi("/openapi.json", app)


def _beyond_index_space(case) -> bool:
    """offset + count > 2^32: each value is within its own documented range, but OpenAPI cannot state the rule
    that ties the two, so such a request is schema-valid and still (rightly) refused with 400."""
    query = case.query or {}
    if case.path != "/v1/samples":
        return False
    try:
        return int(query["offset"]) + int(query["count"]) > INDEX_SPACE
    except (KeyError, TypeError, ValueError):
        return False


def _beyond_max_pairs(case) -> bool:
    """count x dimensions > the limit: another rule that ties two parameters (refused with 400 the same way)."""
    query = case.query or {}
    if case.path != "/v1/samples":
        return False
    try:
        return int(query["count"]) * int(query["dimensions"]) > MAX_COUNT
    except (KeyError, TypeError, ValueError):
        return False


def _frame_rules_broken(case) -> bool:
    """/v1/frames' rules that tie parameters (the tile within the frame, w x h x spp x dimensions <= the limit, the
    Morton square times spp rounded up to a power of two within the index space): schema-valid, refused with 400."""
    if case.path != "/v1/frames":
        return False
    query = case.query or {}
    try:
        width, height, spp = int(query["width"]), int(query["height"]), int(query["spp"])
        x0, y0 = int(query.get("x0", 0)), int(query.get("y0", 0))
        w, h = int(query.get("w", width - x0)), int(query.get("h", height - y0))
        pairs = int(query.get("dimensions", 1))
    except (KeyError, TypeError, ValueError):
        return False
    side = max(width, height)
    square = 4 ** (side - 1).bit_length()
    block = 1 << max(spp - 1, 0).bit_length()
    return (
        x0 >= width
        or y0 >= height
        or not 1 <= w <= width - x0
        or not 1 <= h <= height - y0
        or w * h * spp * pairs > MAX_COUNT
        or square * block > INDEX_SPACE
    )


@schema.parametrize()
@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
def test_api_conforms_to_its_openapi_document(case):
    beyond = _frame_rules_broken(case) or _beyond_index_space(case) or _beyond_max_pairs(case)
    excluded = [schemathesis.checks.positive_data_acceptance] if beyond else []
    response = case.call_and_validate(excluded_checks=excluded)
    if beyond:
        assert response.status_code == 400
