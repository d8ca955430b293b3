"""/v1/samples with algorithm= and dimensions=: every format equals ppj.generate, shapes, ETags, cache keys, limits,
and what /v1/info, /openapi.json and /docs say about them."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest

import ppj
from ppj_service.cache import Form

from .conftest import app_client, assert_problem

FORMATS = ("json", "npy", "bin", "csv")
DTYPES = ("float32", "float64", "uint32")


def decode(fmt: str, dtype: str, body: bytes, dimensions: int | None) -> np.ndarray:
    """A body back to (count, 2) or (count, D, 2) with standard parsers only; csv's header is checked."""
    shape: tuple[int, ...] = (2,) if dimensions is None else (dimensions, 2)
    if fmt == "npy":
        return np.load(io.BytesIO(body), allow_pickle=False)
    if fmt == "bin":
        return np.frombuffer(body, dtype=np.dtype(dtype).newbyteorder("<")).reshape(-1, *shape)
    if fmt == "json":
        rows = json.loads(body)["samples"]
        flat = [value for row in rows for value in np.ravel(np.array(row, dtype=object))]
    else:
        reader = csv.reader(io.StringIO(body.decode("utf-8")))
        header = next(reader)
        pairs = dimensions or 1
        want = ["x", "y"] if dimensions is None else [f"{a}{d}" for d in range(pairs) for a in ("x", "y")]
        assert header == want
        rows = list(reader)
        assert all(len(r) == 2 * pairs for r in rows)
        flat = [value for row in rows for value in row]
    if dtype == "uint32":
        return np.array([int(v) for v in flat], dtype=np.uint64).astype(np.uint32).reshape(-1, *shape)
    return np.array([float(v) for v in flat], dtype=np.float64).astype(dtype).reshape(-1, *shape)


def expected(count: int, seed: int, offset: int, dtype: str, algorithm: str, dimensions: int | None) -> np.ndarray:
    return ppj.generate(count, seed, offset=offset, dtype=dtype, algorithm=algorithm, dimensions=dimensions)


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize(
    ("algorithm", "dimensions", "count", "seed", "offset"),
    [
        ("pmj02-1", None, 1000, 7, 0),
        ("pmj02-1", 4, 300, 2**64 - 1, 12345),
        ("pj-1", 3, 77, 5, 2**32 - 77),
        ("pj-1", 1, 50, 9, 3),
        ("pmj02-1", 64, 20, 11, 0),
    ],
)
def test_every_format_decodes_to_generate(client, fmt, dtype, algorithm, dimensions, count, seed, offset):
    params: dict[str, object] = {"count": count, "seed": seed, "offset": offset, "dtype": dtype, "format": fmt}
    params["algorithm"] = algorithm
    if dimensions is not None:
        params["dimensions"] = dimensions
    r = client.get("/v1/samples", params=params)
    assert r.status_code == 200, r.text
    got = decode(fmt, dtype, r.content, dimensions)
    want = expected(count, seed, offset, dtype, algorithm, dimensions)
    assert want.shape == ((count, 2) if dimensions is None else (count, dimensions, 2))
    assert got.dtype == want.dtype and got.shape == want.shape
    assert np.array_equal(got, want)
    assert r.headers["content-length"] == str(len(r.content))


def test_json_names_the_algorithm_and_the_dimensions_when_given(client):
    body = client.get("/v1/samples?count=3&seed=7&algorithm=pmj02-1&dimensions=2").json()
    assert list(body) == ["algorithm", "seed", "offset", "count", "dtype", "dimensions", "samples"]
    assert (body["algorithm"], body["dimensions"]) == ("pmj02-1", 2)
    assert np.array(body["samples"]).shape == (3, 2, 2)  # [[[x0, y0], [x1, y1]], ...]: the array (count, D, 2)
    plain = client.get("/v1/samples?count=3&seed=7&algorithm=pmj02-1").json()
    assert "dimensions" not in plain and np.array(plain["samples"]).shape == (3, 2)
    assert client.get("/v1/samples?count=3&seed=7").json()["algorithm"] == "pj-1"


def test_dimensions_1_is_pair_0_and_pair_0_is_the_plain_sequence(client):
    for algorithm in ppj.ALGORITHMS:
        url = f"/v1/samples?count=500&algorithm={algorithm}&dtype=uint32"
        plain = decode("bin", "uint32", client.get(url + "&format=bin").content, None)
        one = client.get(url + "&dimensions=1&format=npy")
        four = client.get(url + "&dimensions=4&format=npy")
        one_rows = np.load(io.BytesIO(one.content))
        four_rows = np.load(io.BytesIO(four.content))
        assert one_rows.shape == (500, 1, 2) and four_rows.shape == (500, 4, 2)
        assert np.array_equal(one_rows[:, 0], plain) and np.array_equal(four_rows[:, 0], plain)
        assert not np.array_equal(four_rows[:, 1], plain)


@pytest.mark.parametrize("fmt", FORMATS)
def test_large_padded_answers_are_streamed_block_by_block_and_equal_generate(fmt):
    """More pairs than are encoded in one piece (2^17), over several cache blocks of 4-pair rows (2^15 rows each),
    starting inside a block; with a cache too small to keep them, too."""
    count, offset = 40_000, 1000
    want = expected(count, 5, offset, "float32", "pmj02-1", 4)
    for cache_bytes in (256 << 20, 1 << 20):
        with app_client(cache_bytes=cache_bytes) as c:
            r = c.get(f"/v1/samples?count={count}&seed=5&offset={offset}&algorithm=pmj02-1&dimensions=4&format={fmt}")
            assert r.status_code == 200
            assert np.array_equal(decode(fmt, "float32", r.content, 4), want)


def test_head_of_binary_padded_answers_gives_the_length_without_generating(client):
    before = client.app.state.service.cache.figures()["generated_samples"]
    r = client.head("/v1/samples?count=1000&dimensions=5&dtype=float64&format=bin")
    assert r.status_code == 200 and r.content == b""
    assert r.headers["content-length"] == str(1000 * 5 * 2 * 8)
    assert client.app.state.service.cache.figures()["generated_samples"] == before


def test_etags_name_the_algorithm_and_the_dimensions(client):
    def etag(query: str) -> str:
        r = client.get(f"/v1/samples?count=16&seed=7&format=json{query}")
        assert r.status_code == 200
        return r.headers["etag"]

    tags = {
        "": etag(""),
        "pj-1": etag("&algorithm=pj-1"),
        "pmj02-1": etag("&algorithm=pmj02-1"),
        "d1": etag("&dimensions=1"),
        "d2": etag("&dimensions=2"),
        "pmj02-1 d2": etag("&algorithm=pmj02-1&dimensions=2"),
    }
    assert tags[""] == tags["pj-1"] == '"pj-1-s7-o0-c16-float32-json"'  # a plain request keeps its tag
    assert tags["pmj02-1"] == '"pmj02-1-s7-o0-c16-float32-json"'
    assert tags["d1"] == '"pj-1-s7-o0-c16-d1-float32-json"'
    assert tags["pmj02-1 d2"] == '"pmj02-1-s7-o0-c16-d2-float32-json"'
    assert len({tags[k] for k in ("", "pmj02-1", "d1", "d2", "pmj02-1 d2")}) == 5
    # A copy of one answer is current for it alone.
    url = "/v1/samples?count=16&seed=7&format=json"
    assert client.get(url + "&algorithm=pmj02-1", headers={"If-None-Match": tags["pmj02-1"]}).status_code == 304
    assert client.get(url, headers={"If-None-Match": tags["pmj02-1"]}).status_code == 200
    assert client.get(url + "&dimensions=2", headers={"If-None-Match": tags["d1"]}).status_code == 200


def test_each_algorithm_and_dimensions_is_its_own_cache_entry(client):
    svc = client.app.state.service
    queries = ["", "&algorithm=pmj02-1", "&dimensions=2", "&algorithm=pmj02-1&dimensions=2"]
    bodies = [client.get(f"/v1/samples?count=5000&seed=13&format=bin{q}").content for q in queries]
    assert len(set(bodies)) == 4
    held = {(s[0], s[1]) for s in svc.cache.segments()}
    assert held == {
        (13, "float32"),
        (13, Form("float32", "pmj02-1").name),
        (13, Form("float32", "pj-1", 2).name),
        (13, Form("float32", "pmj02-1", 2).name),
    }
    # A window inside a held padded prefix is a hit, and its bytes are that part of the prefix.
    hits = svc.cache.figures()["hits"]
    r = client.get("/v1/samples?count=100&seed=13&offset=4000&algorithm=pmj02-1&dimensions=2&format=bin")
    assert svc.cache.figures()["hits"] == hits + 1
    assert r.content == bodies[3][4000 * 16 : 4100 * 16]
    # The text body cache is keyed the same way: json of the two algorithms differ.
    a = client.get("/v1/samples?count=16&seed=13").content
    b = client.get("/v1/samples?count=16&seed=13&algorithm=pmj02-1").content
    assert a != b and client.get("/v1/samples?count=16&seed=13").content == a


def test_the_limit_bounds_count_times_dimensions():
    with app_client(max_count=1000) as c:
        assert c.get("/v1/samples?count=250&dimensions=4&format=bin").status_code == 200
        assert c.get("/v1/samples?count=1000&format=bin").status_code == 200
        body = assert_problem(c.get("/v1/samples?count=251&dimensions=4"), 400)
        assert body["parameter"] == "count"
        assert body["allowed"] == "count x dimensions <= 1000"
        assert "251 x 4 = 1004" in body["detail"]


@pytest.mark.parametrize(
    ("query", "parameter", "allowed"),
    [
        ("algorithm=pj-3", "algorithm", "pj-1, pmj02-1, sobol-1"),
        ("dimensions=0", "dimensions", "an integer in 1..64"),
        ("dimensions=65", "dimensions", "an integer in 1..64"),
        ("dimensions=2.0", "dimensions", "an integer in 1..64"),
        ("dimensions=%202", "dimensions", "an integer in 1..64"),
    ],
)
def test_bad_values_name_the_allowed_ones(client, query, parameter, allowed):
    body = assert_problem(client.get(f"/v1/samples?count=4&{query}"), 400)
    assert (body["parameter"], body["allowed"]) == (parameter, allowed)
    assert allowed in body["detail"]


def test_info_lists_the_algorithms_and_the_dimensions_limit(client):
    info = client.get("/v1/info").json()
    assert info["algorithm"] == ppj.ALGORITHM == "pj-1"
    assert info["algorithms"] == list(ppj.ALGORITHMS) == ["pj-1", "pmj02-1", "sobol-1"]
    assert info["limits"]["max_dimensions"] == ppj.MAX_DIMENSIONS == 64


def test_the_document_and_the_page_list_the_algorithms_and_dimensions(client):
    spec = client.get("/openapi.json").json()
    parameters = {p["name"]: p for p in spec["paths"]["/v1/samples"]["get"]["parameters"]}
    assert parameters["algorithm"]["schema"]["enum"] == list(ppj.ALGORITHMS)
    assert parameters["algorithm"]["schema"]["default"] == "pj-1"
    assert (parameters["dimensions"]["schema"]["minimum"], parameters["dimensions"]["schema"]["maximum"]) == (1, 64)
    assert spec["components"]["schemas"]["Info"]["properties"]["algorithms"]["items"]["enum"] == list(ppj.ALGORITHMS)
    page = client.get("/docs").text
    assert "pmj02-1" in page and "dimensions" in page and "count x dimensions" in page


@pytest.mark.parametrize("fmt", FORMATS)
def test_live_server_serves_both_algorithms_with_dimensions(server, fmt):
    url = f"/v1/samples?count=3000&seed=21&offset=99&algorithm=pmj02-1&dimensions=3&dtype=float64&format={fmt}"
    status, headers, body = server.get(url)
    assert status == 200
    assert np.array_equal(decode(fmt, "float64", body, 3), expected(3000, 21, 99, "float64", "pmj02-1", 3))
    assert headers["etag"] == f'"pmj02-1-s21-o99-c3000-d3-float64-{fmt}"'
    status, _, body = server.get("/v1/samples?count=4&algorithm=sobol")
    assert status == 400 and json.loads(body)["allowed"] == "pj-1, pmj02-1, sobol-1"
    assert server.info()["algorithms"] == list(ppj.ALGORITHMS)
