"""/v1/samples through the app's test client: formats, dtypes, negotiation, caching headers, HEAD."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ppj
from ppj_service.cache import BLOCK_ROWS

from .conftest import TEST_MAX_COUNT, assert_problem, decode

FORMATS = ("json", "npy", "bin", "csv")
DTYPES = ("float32", "float64", "uint32")


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize(("count", "seed", "offset"), [(1000, 7, 0), (77, 2**64 - 1, 12345), (5, 3, 2**32 - 5)])
def test_every_format_and_dtype_decodes_to_generate(client, fmt, dtype, count, seed, offset):
    r = client.get(
        "/v1/samples", params={"count": count, "seed": seed, "offset": offset, "dtype": dtype, "format": fmt}
    )
    assert r.status_code == 200, r.text
    got = decode(fmt, dtype, r.content)
    want = ppj.generate(count, seed, offset=offset, dtype=dtype)
    assert got.dtype == want.dtype
    assert got.shape == (count, 2)
    assert np.array_equal(got, want)
    assert r.headers["content-length"] == str(len(r.content))


def test_json_body_names_every_parameter(client):
    r = client.get("/v1/samples?count=16&seed=7")
    assert r.headers["content-type"] == "application/json"
    body = r.json()
    assert list(body) == ["algorithm", "seed", "offset", "count", "dtype", "samples"]
    assert body["algorithm"] == ppj.ALGORITHM
    assert (body["seed"], body["offset"], body["count"], body["dtype"]) == (7, 0, 16, "float32")
    assert len(body["samples"]) == 16


def test_defaults_are_seed_0_offset_0_float32_json(client):
    r = client.get("/v1/samples?count=9")
    body = r.json()
    assert (body["seed"], body["offset"], body["dtype"]) == (0, 0, "float32")
    assert np.array_equal(decode("json", "float32", r.content), ppj.generate(9))


def test_float32_json_uses_the_shortest_text_that_round_trips(client):
    body = client.get("/v1/samples?count=4096&seed=11").content.decode()
    numbers = body.split('"samples":')[1].rstrip("}").replace("[", " ").replace("]", " ").replace(",", " ").split()
    want = ppj.generate(4096, 11).ravel()
    assert len(numbers) == len(want)
    for text, value in zip(numbers, want, strict=True):
        assert np.float32(float(text)) == value
        # numpy's str of a float32 is its shortest round-trip text; the service may write the exponent differently
        assert significant_digits(text) == significant_digits(str(value)), (text, str(value))


def significant_digits(text: str) -> str:
    mantissa = text.lower().split("e")[0].replace(".", "").lstrip("0").rstrip("0")
    return mantissa or "0"


def test_uint32_json_numbers_are_integers(client):
    body = client.get("/v1/samples?count=8&seed=5&dtype=uint32").json()
    assert all(isinstance(v, int) for row in body["samples"] for v in row)


def test_npy_header_describes_the_array(client):
    r = client.get("/v1/samples?count=33&dtype=float64&format=npy")
    assert r.content[:6] == b"\x93NUMPY"
    header_len = int.from_bytes(r.content[8:10], "little")
    assert (10 + header_len) % 64 == 0
    assert len(r.content) == 10 + header_len + 33 * 16


def test_zero_count_is_an_empty_set(client):
    for fmt in FORMATS:
        r = client.get(f"/v1/samples?count=0&format={fmt}")
        assert r.status_code == 200
        assert decode(fmt, "float32", r.content).shape == (0, 2)


@pytest.mark.parametrize(
    ("accept", "fmt"),
    [
        (None, "json"),
        ("application/json", "json"),
        ("application/x-npy", "npy"),
        ("application/octet-stream", "bin"),
        ("text/csv", "csv"),
        ("*/*", "json"),
        ("text/*", "csv"),
        ("text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8", "json"),
        ("application/json;q=0.5, text/csv", "csv"),
        ("application/json;q=0, */*", "npy"),
    ],
)
def test_accept_chooses_the_format_and_varies(client, accept, fmt):
    headers = {"Accept": accept} if accept else {}
    r = client.get("/v1/samples?count=10&seed=4", headers=headers)
    assert r.status_code == 200
    assert r.headers["vary"] == "Accept"
    assert r.headers["etag"].endswith(f'-{fmt}"')
    assert np.array_equal(decode(fmt, "float32", r.content), ppj.generate(10, 4))


def test_explicit_format_ignores_accept(client):
    r = client.get("/v1/samples?count=10&format=csv", headers={"Accept": "application/json"})
    assert r.headers["content-type"].startswith("text/csv")
    assert "vary" not in r.headers


def test_accept_that_matches_nothing_is_406(client):
    r = client.get("/v1/samples?count=10", headers={"Accept": "image/png"})
    body = assert_problem(r, 406)
    assert "application/json" in body["detail"]
    assert r.headers["vary"] == "Accept"


def test_etag_names_algorithm_and_every_parameter(client):
    r = client.get("/v1/samples?count=16&seed=7")
    assert r.headers["etag"] == f'"{ppj.ALGORITHM}-s7-o0-c16-float32-json"'
    assert r.headers["cache-control"] == "public, max-age=31536000, immutable"
    r = client.get("/v1/samples?count=3&seed=9&offset=5&dtype=uint32&format=bin")
    assert r.headers["etag"] == f'"{ppj.ALGORITHM}-s9-o5-c3-uint32-bin"'


@pytest.mark.parametrize(
    "if_none_match",
    ['"{tag}"', 'W/"{tag}"', '"other", "{tag}"', '"a",W/"{tag}" , "b"', "*"],
)
def test_if_none_match_gives_304_with_the_caching_headers(client, if_none_match):
    url = "/v1/samples?count=16&seed=7"
    first = client.get(url)
    tag = first.headers["etag"].strip('"')
    r = client.get(url, headers={"If-None-Match": if_none_match.format(tag=tag)})
    assert r.status_code == 304
    assert r.content == b""
    assert r.headers["etag"] == first.headers["etag"]
    assert r.headers["cache-control"] == first.headers["cache-control"]
    assert r.headers["vary"] == "Accept"


@pytest.mark.parametrize("if_none_match", ['"pj-1-s7-o0-c17-float32-json"', "garbage", '"a", "b"'])
def test_if_none_match_that_does_not_match_gives_the_body(client, if_none_match):
    r = client.get("/v1/samples?count=16&seed=7", headers={"If-None-Match": if_none_match})
    assert r.status_code == 200
    assert len(r.json()["samples"]) == 16


def test_304_does_not_generate(client):
    svc = client.app.state.service
    before = svc.cache.figures()
    r = client.get("/v1/samples?count=100000&seed=123456", headers={"If-None-Match": "*"})
    assert r.status_code == 304
    after = svc.cache.figures()
    assert after["generations"] == before["generations"] and after["misses"] == before["misses"]


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("count", [10, 5000, 70000])
def test_head_has_get_headers_and_no_body(client, fmt, count):
    url = f"/v1/samples?count={count}&seed=2&dtype=float64&format={fmt}"
    head = client.head(url)
    get = client.get(url)
    assert head.status_code == 200
    assert head.content == b""
    assert head.headers["content-length"] == str(len(get.content))
    for name in ("etag", "cache-control", "content-type"):
        assert head.headers[name] == get.headers[name]


def test_head_of_a_binary_format_generates_nothing(client):
    svc = client.app.state.service
    before = svc.cache.figures()["generations"]
    r = client.head("/v1/samples?count=1000000&seed=99&format=bin")
    assert r.headers["content-length"] == str(1000000 * 8)
    assert svc.cache.figures()["generations"] == before


def test_large_text_bodies_are_streamed_and_exact(client):
    count = 200_000  # past the one-piece limit: streamed in blocks, without Content-Length
    for fmt in ("json", "csv"):
        r = client.get(f"/v1/samples?count={count}&seed=8&format={fmt}")
        assert r.status_code == 200
        assert "content-length" not in r.headers
        assert np.array_equal(decode(fmt, "float32", r.content), ppj.generate(count, 8))


def test_max_count_is_served(client):
    r = client.head(f"/v1/samples?count={TEST_MAX_COUNT}&format=npy")
    assert r.status_code == 200


def test_json_is_valid_for_a_standard_parser(client):
    r = client.get("/v1/samples?count=1000&dtype=float64&seed=1")
    assert json.loads(r.content)["count"] == 1000


@pytest.mark.parametrize("backend", [b["name"] for b in ppj.backends() if b["available"]])
def test_every_available_backend_serves_the_same_bytes(backend):
    from .conftest import app_client

    with app_client(backend=backend) as client:
        named = client.get("/v1/info").json()["backend"]
        assert named["requested"] == backend
        # What serves: the backend itself; for auto, the one the core picks for every generation the service asks
        # for (1..BLOCK_ROWS samples), or auto where it picks by size.
        picks = {ppj._core._resolve(backend, n) for n in (1, BLOCK_ROWS)}
        assert named["name"] == (picks.pop() if len(picks) == 1 else "auto")
        assert named["name"] == backend or backend == "auto"
        r = client.get("/v1/samples?count=5000&seed=12&offset=99&dtype=uint32&format=bin")
        assert r.status_code == 200
        want = ppj.generate(5000, 12, offset=99, dtype="uint32", backend="cpu-reference")
        assert np.array_equal(decode("bin", "uint32", r.content), want)
