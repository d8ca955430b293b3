"""The other routes: health, info, metrics, the OpenAPI document and the docs page."""

from __future__ import annotations

import pytest
from prometheus_client.parser import text_string_to_metric_families

import ppj
from ppj_service.problems import PROBLEM_TYPES

from .conftest import TEST_MAX_COUNT, app_client


def test_healthz(client):
    r = client.get("/healthz")
    assert r.status_code == 200 and r.json() == {"status": "ok"}


def test_info_names_version_algorithm_backend_limits_and_cache(client):
    info = client.get("/v1/info").json()
    assert (info["version"], info["algorithm"]) == (ppj.__version__, ppj.ALGORITHM)
    assert info["backend"]["requested"] == "auto" and info["backend"]["device"]
    assert {b["name"] for b in info["backends"]} >= {"cpu", "cpu-reference"}
    assert info["limits"] == {"max_count": TEST_MAX_COUNT, "index_space": 2**32, "cache_bytes": 256 << 20}
    for key in ("hits", "misses", "evictions", "bytes", "entries", "generations", "coalesced"):
        assert isinstance(info["cache"][key], int)


def test_metrics_count_what_happened(client):
    client.get("/v1/samples?count=100&seed=1&format=bin")
    client.get("/v1/samples?count=50&seed=1&format=bin")
    client.get("/v1/samples?count=-1")
    text = client.get("/metrics").text
    # Read with prometheus_client's own parser: the exposition writes every value as a float ("1.0").
    values = {
        sample.name + "".join(f'{{{k}="{v}"}}' for k, v in sample.labels.items()): sample.value
        for family in text_string_to_metric_families(text)
        for sample in family.samples
    }
    assert values["ppj_cache_misses_total"] == 1
    assert values["ppj_cache_hits_total"] == 1
    assert values["ppj_cache_bytes"] == 100 * 8
    assert values['ppj_http_responses_total{code="400"}'] == 1
    for line in text.splitlines():  # every sample line belongs to a declared metric
        if line and not line.startswith("#"):
            name = line.split("{")[0].split(" ")[0]
            assert f"# TYPE {name} " in text


def test_openapi_document_is_openapi_31_and_covers_every_route(client):
    doc = client.get("/openapi.json").json()
    assert doc["openapi"] == "3.1.0"
    routes = {route.path for route in client.app.routes}
    assert routes == set(doc["paths"])
    count = next(p for p in doc["paths"]["/v1/samples"]["get"]["parameters"] if p["name"] == "count")
    assert count["schema"]["maximum"] == TEST_MAX_COUNT
    # (test_openapi_schema.py validates every kind of response against the document with schemathesis.)
    body = client.get("/v1/samples?count=5&seed=3").json()
    assert set(body) == set(doc["components"]["schemas"]["SampleSet"]["required"])
    problem = client.get("/v1/samples?count=x").json()
    assert set(doc["components"]["schemas"]["Problem"]["required"]) <= set(problem)


@pytest.mark.parametrize("max_count", [10, 2**32])
def test_the_document_states_the_servers_own_limit(max_count):
    with app_client(max_count=max_count) as client:
        doc = client.get("/openapi.json").json()
        count = next(p for p in doc["paths"]["/v1/samples"]["get"]["parameters"] if p["name"] == "count")
        assert count["schema"]["maximum"] == max_count


def test_docs_page_lists_every_operation_and_problem_type(client):
    r = client.get("/docs")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    doc = client.get("/openapi.json").json()
    for ops in doc["paths"].values():
        for op in ops.values():
            assert f"id={op['operationId']}" in r.text
    for name in PROBLEM_TYPES:
        assert f"id=problem-{name}" in r.text
    assert "<script" not in r.text
