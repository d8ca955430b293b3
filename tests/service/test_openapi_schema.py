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
    try:
        return int(query["offset"]) + int(query["count"]) > INDEX_SPACE
    except (KeyError, TypeError, ValueError):
        return False


def _beyond_max_pairs(case) -> bool:
    """count x dimensions > the limit: another rule that ties two parameters (refused with 400 the same way)."""
    query = case.query or {}
    try:
        return int(query["count"]) * int(query["dimensions"]) > MAX_COUNT
    except (KeyError, TypeError, ValueError):
        return False


@schema.parametrize()
@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
def test_api_conforms_to_its_openapi_document(case):
    beyond = _beyond_index_space(case) or _beyond_max_pairs(case)
    excluded = [schemathesis.checks.positive_data_acceptance] if beyond else []
    response = case.call_and_validate(excluded_checks=excluded)
    if beyond:
        assert response.status_code == 400
