"""Bad input: every error is problem+json with a 4xx (503 when generation fails), and the service goes on."""

from __future__ import annotations

import numpy as np
import pytest

import ppj

from .conftest import TEST_MAX_COUNT, app_client, assert_problem

U64 = 2**64
BIG = 2**32

# (query string, status, parameter named in the problem, a piece of the detail)
BAD_QUERIES = [
    ("", 400, "count", "required"),
    ("count=", 400, "count", "0.."),
    ("count=abc", 400, "count", "integer"),
    ("count=1.5", 400, "count", "integer"),
    ("count=1e3", 400, "count", "integer"),
    ("count=-1", 400, "count", "integer"),
    ("count=+5", 400, "count", "integer"),
    ("count=0x10", 400, "count", "integer"),
    ("count=%20%205", 400, "count", "integer"),
    ("count=%D9%A3", 400, "count", "integer"),  # an Arabic-Indic digit three
    (f"count={TEST_MAX_COUNT + 1}", 400, "count", f"0..{TEST_MAX_COUNT}"),
    ("count=" + "9" * 5000, 400, "count", f"0..{TEST_MAX_COUNT}"),
    ("count=1&count=2", 400, "count", "more than once"),
    ("count=4&seed=-1", 400, "seed", f"0..{U64 - 1}"),
    (f"count=4&seed={U64}", 400, "seed", f"0..{U64 - 1}"),
    (f"count=4&seed={10 * U64}", 400, "seed", f"0..{U64 - 1}"),
    ("count=4&seed=1.0", 400, "seed", "integer"),
    ("count=4&seed=true", 400, "seed", "integer"),
    ("count=4&offset=-3", 400, "offset", "integer"),
    (f"count=4&offset={BIG - 3}", 400, "offset", f"{BIG}"),
    (f"count=4&offset={BIG + 1}", 400, "offset", f"0..{BIG}"),
    ("count=4&offset=1e9", 400, "offset", "integer"),
    ("count=4&dtype=int8", 400, "dtype", "float32, float64, uint32"),
    ("count=4&dtype=FLOAT32", 400, "dtype", "float32, float64, uint32"),
    ("count=4&dtype=", 400, "dtype", "float32, float64, uint32"),
    ("count=4&format=xml", 400, "format", "json, npy, bin, csv"),
    ("count=4&format=JSON", 400, "format", "json, npy, bin, csv"),
    ("count=4&cont=5", 400, "cont", "unknown query parameter"),
    ("count=4&seed=1&Seed=2", 400, "Seed", "unknown query parameter"),
    ("count=4&%FF=1", 400, "query", "UTF-8"),
    ("count=4&algorithm=pj-2", 400, "algorithm", "pj-1, pmj02-1, sobol-1"),
    ("count=4&algorithm=PMJ02-1", 400, "algorithm", "pj-1, pmj02-1, sobol-1"),
    ("count=4&algorithm=SOBOL-1", 400, "algorithm", "pj-1, pmj02-1, sobol-1"),
    ("count=4&algorithm=", 400, "algorithm", "pj-1, pmj02-1, sobol-1"),
    ("count=4&algorithm=pj-1&algorithm=pj-1", 400, "algorithm", "more than once"),
    ("count=4&dimensions=0", 400, "dimensions", "1..64"),
    ("count=4&dimensions=65", 400, "dimensions", "1..64"),
    ("count=4&dimensions=1.5", 400, "dimensions", "1..64"),
    ("count=4&dimensions=abc", 400, "dimensions", "1..64"),
    ("count=4&dimensions=-1", 400, "dimensions", "1..64"),
    ("count=4&dimensions=", 400, "dimensions", "1..64"),
    ("count=4&dimensions=" + "9" * 500, 400, "dimensions", "1..64"),
    (f"count={TEST_MAX_COUNT // 4 + 1}&dimensions=4", 400, "count", "count x dimensions must be at most"),
]


@pytest.mark.parametrize(("query", "status", "parameter", "piece"), BAD_QUERIES)
def test_bad_queries_are_problems_naming_the_parameter(client, query, status, parameter, piece):
    r = client.get("/v1/samples?" + query)
    body = assert_problem(r, status)
    assert body["parameter"] == parameter
    assert piece in body["detail"], body["detail"]
    assert parameter in body["detail"] or parameter == "query"
    assert body["type"] == "/docs#problem-invalid-parameter"
    assert r.headers["cache-control"] == "no-store"
    # ... and the next request is answered normally.
    ok = client.get("/v1/samples?count=3&seed=1")
    assert ok.status_code == 200
    assert len(ok.json()["samples"]) == 3


def test_head_of_a_bad_query_is_a_4xx_without_body(client):
    r = client.head("/v1/samples?count=-1")
    assert r.status_code == 400
    assert r.content == b""


def test_count_over_the_limit_is_refused_before_any_work(client):
    svc = client.app.state.service
    before = svc.cache.figures()
    assert_problem(client.get(f"/v1/samples?count={TEST_MAX_COUNT + 1}&seed=5"), 400)
    after = svc.cache.figures()
    assert after == before


def test_unknown_path_is_404_problem(client):
    body = assert_problem(client.get("/v2/samples?count=3"), 404)
    assert body["type"] == "about:blank"
    assert "/v2/samples" in body["detail"]
    assert_problem(client.get("/v1/samples/"), 404)


@pytest.mark.parametrize("method", ["POST", "PUT", "DELETE", "PATCH"])
@pytest.mark.parametrize("path", ["/v1/samples?count=3", "/healthz", "/v1/info", "/metrics"])
def test_wrong_method_is_405_problem_with_allow(client, method, path):
    r = client.request(method, path)
    body = assert_problem(r, 405)
    assert set(r.headers["allow"].replace(" ", "").split(",")) == {"GET", "HEAD"}
    assert method in body["detail"]


def test_generation_failure_is_503_and_poisons_nothing():
    calls = {"n": 0}

    def flaky(count, seed, offset, dtype, out):
        calls["n"] += 1
        if calls["n"] == 1:
            raise ppj.BackendUnavailableError("vulkan: no device")
        return ppj.generate(count, seed, offset=offset, dtype=dtype, out=out)

    with app_client(generate=flaky) as client:
        r = client.get("/v1/samples?count=100&seed=3")
        body = assert_problem(r, 503)
        assert body["type"] == "/docs#problem-backend-unavailable"
        assert "no device" in body["detail"]
        figures = client.app.state.service.cache.figures()
        assert figures["entries"] == 0 and figures["bytes"] == 0 and figures["generation_failures"] == 1
        r = client.get("/v1/samples?count=100&seed=3&format=bin")
        assert r.status_code == 200
        assert np.array_equal(np.frombuffer(r.content, "<f4").reshape(-1, 2), ppj.generate(100, 3))


def test_unavailable_backend_is_503_not_a_crash():
    def unavailable(count, seed, offset, dtype, out):
        raise ppj.BackendUnavailableError("no backend here")

    with app_client(generate=unavailable) as client:
        for _ in range(3):
            assert_problem(client.get("/v1/samples?count=10&format=npy"), 503)
        assert client.get("/healthz").status_code == 200
