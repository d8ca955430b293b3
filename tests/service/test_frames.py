"""GET /v1/frames on a real `ppj serve` process on loopback: every format and dtype decodes to ppj.generate_frame's
bits, tiles are crops of the whole frame, the csv layout of `ppj frame`, ETag and 304, HEAD, the PPJ_MAX_COUNT bound,
the core's index-space bound, bad inputs as 400 problems naming the parameter, sobol-1 and dimensions."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys

import numpy as np
import pytest

import ppj

from .conftest import app_client, live_server

MAX_SEED = 2**64 - 1
FORMATS = ["json", "csv", "bin", "npy"]
MAX_COUNT = 1 << 16


@pytest.fixture(scope="module")
def frames_server():
    with live_server("--max-count", str(MAX_COUNT), "--cache-bytes", str(64 << 20)) as s:
        yield s


def _url(**params: object) -> str:
    return "/v1/frames?" + "&".join(f"{k}={v}" for k, v in params.items() if v is not None)


def _numbers(values: list, dtype: str) -> np.ndarray:
    if dtype == "uint32":
        return np.array(values, dtype=np.uint64).astype(np.uint32)
    # Each number read as a double, then rounded to dtype: exact only if the text round-trips.
    return np.array(values, dtype=np.float64).astype(dtype)


def decode(fmt: str, dtype: str, body: bytes, shape: tuple[int, ...], tile: tuple[int, int, int, int]) -> np.ndarray:
    """A /v1/frames body back to the array, with standard parsers only; csv's px, py, s columns checked."""
    if fmt == "npy":
        return np.load(io.BytesIO(body), allow_pickle=False)
    if fmt == "bin":
        return np.frombuffer(body, dtype=np.dtype(dtype).newbyteorder("<")).reshape(shape)
    if fmt == "json":
        return _numbers(json.loads(body)["samples"], dtype).reshape(shape)
    rows = list(csv.reader(io.StringIO(body.decode("utf-8"))))
    pairs = shape[3] if len(shape) == 5 else None
    columns = ["x", "y"] if pairs is None else [f"{c}{d}" for d in range(pairs) for c in "xy"]
    assert rows[0] == ["px", "py", "s", *columns]
    x0, y0, w, h = tile
    spp = shape[2]
    want = [(x0 + x, y0 + y, s) for y in range(h) for x in range(w) for s in range(spp)]
    assert [(int(r[0]), int(r[1]), int(r[2])) for r in rows[1:]] == want
    return _numbers([r[3:] for r in rows[1:]], dtype).reshape(shape)


def _get_frame(server, fmt, dtype="float32", **params):
    spp, width, height = params["spp"], params["width"], params["height"]
    tile = (params.get("x0", 0), params.get("y0", 0))
    tile += (params.get("w", width - tile[0]), params.get("h", height - tile[1]))
    status, headers, body = server.get(_url(format=fmt, dtype=dtype, **params))
    assert status == 200, body
    want = ppj.generate_frame(
        spp,
        params.get("seed", 0),
        width=width,
        height=height,
        tile=tile,
        algorithm=params.get("algorithm", "pmj02-1"),
        dimensions=params.get("dimensions"),
        dtype=dtype,
    )
    got = decode(fmt, dtype, body, want.shape, tile)
    return got, want, headers


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
@pytest.mark.parametrize(
    "params",
    [
        {"width": 7, "height": 5, "spp": 4, "seed": 7},
        {"width": 16, "height": 16, "spp": 1, "seed": MAX_SEED, "x0": 3, "y0": 9, "w": 10, "h": 7},
        {"width": 1, "height": 1, "spp": 1},
        {"width": 9, "height": 4, "spp": 3, "seed": 11, "dimensions": 3, "algorithm": "sobol-1", "x0": 8, "w": 1},
        {"width": 4, "height": 4, "spp": 2, "dimensions": 5, "algorithm": "pj-1"},
    ],
)
def test_every_format_equals_generate_frame(frames_server, fmt, dtype, params):
    got, want, headers = _get_frame(frames_server, fmt, dtype, **params)
    assert got.dtype == want.dtype and got.shape == want.shape and np.array_equal(got, want)
    assert headers["cache-control"] == "public, max-age=31536000, immutable"


@pytest.mark.parametrize("algorithm", ppj.ALGORITHMS)
def test_tiles_are_crops_of_the_whole_frame(frames_server, algorithm):
    whole, _, _ = _get_frame(frames_server, "npy", width=33, height=17, spp=2, seed=5, algorithm=algorithm)
    assert whole.shape == (17, 33, 2, 2)
    for x0, y0, w, h in [(0, 0, 1, 1), (32, 16, 1, 1), (5, 3, 20, 9), (0, 10, 33, 7)]:
        tile, want, _ = _get_frame(
            frames_server, "bin", width=33, height=17, spp=2, seed=5, algorithm=algorithm, x0=x0, y0=y0, w=w, h=h
        )
        assert np.array_equal(tile, want) and np.array_equal(tile, whole[y0 : y0 + h, x0 : x0 + w])
    # w and h default to the rest of the frame from x0, y0
    rest, _, _ = _get_frame(frames_server, "npy", width=33, height=17, spp=2, seed=5, algorithm=algorithm, x0=30, y0=2)
    assert np.array_equal(rest, whole[2:, 30:])


def test_sobol1_dimensions_domains_and_pair0(frames_server):
    got, want, _ = _get_frame(frames_server, "npy", width=8, height=8, spp=4, seed=3, algorithm="sobol-1", dimensions=4)
    assert got.shape == (8, 8, 4, 4, 2) and np.array_equal(got, want)
    pmj, _, _ = _get_frame(frames_server, "npy", width=8, height=8, spp=4, seed=3, algorithm="pmj02-1")
    assert np.array_equal(got[..., 0, :], pmj)  # sobol-1's pair 0 is pmj02-1's
    assert not np.array_equal(got[..., 1, :], got[..., 0, :])


def test_json_body_names_the_request(frames_server):
    status, _, body = frames_server.get(_url(width=6, height=4, spp=2, seed=9, x0=1, y0=2, w=3, dimensions=2))
    assert status == 200
    doc = json.loads(body)
    assert list(doc) == ["algorithm", "seed", "width", "height", "spp", "tile", "dimensions", "dtype", "samples"]
    assert (doc["algorithm"], doc["seed"], doc["width"], doc["height"], doc["spp"]) == ("pmj02-1", 9, 6, 4, 2)
    assert doc["tile"] == [1, 2, 3, 2] and doc["dimensions"] == 2 and doc["dtype"] == "float32"


def test_etag_304_vary_and_head(frames_server):
    url = _url(width=10, height=6, spp=4, seed=7, x0=2, w=5)
    status, headers, body = frames_server.get(url)
    assert status == 200 and headers["content-type"] == "application/json"
    etag = headers["etag"]
    assert etag == '"frame-pmj02-1-s7-10x6-spp4-t2.0.5.6-float32-json"' and headers["vary"] == "Accept"
    assert frames_server.get(url, headers={"If-None-Match": etag})[0] == 304
    assert frames_server.get(url, headers={"If-None-Match": '"other", ' + etag})[0] == 304
    assert frames_server.get(url + "&dimensions=1", {"If-None-Match": etag})[0] == 200
    status, headers, again = frames_server.get(url)  # from the body cache, byte for byte the same
    assert status == 200 and again == body and headers["etag"] == etag
    status, headers, npy = frames_server.get(url, headers={"Accept": "application/x-npy"})
    assert status == 200 and headers["etag"] == etag.replace("-json", "-npy") and npy.startswith(b"\x93NUMPY")
    for fmt in FORMATS:
        fmt_url = url + f"&format={fmt}"
        status, got_headers, full = frames_server.get(fmt_url)
        status, heads, nothing = frames_server.get(fmt_url, method="HEAD")
        assert status == 200 and nothing == b"" and heads["content-length"] == str(len(full))
        assert heads["etag"] == got_headers["etag"] and "vary" not in heads
    tags = {frames_server.get(url + f"&format={fmt}")[1]["etag"] for fmt in FORMATS}
    assert len(tags) == len(FORMATS)
    assert frames_server.get(_url(width=10, height=6, spp=4, seed=7, format="bin", dimensions=2))[1]["etag"] == (
        '"frame-pmj02-1-s7-10x6-spp4-t0.0.10.6-d2-float32-bin"'
    )
    status, _, body = frames_server.get(url, headers={"Accept": "image/png"})
    assert status == 406 and b"acceptable" in body


def test_spp_zero_and_extremes(frames_server):
    got, want, _ = _get_frame(frames_server, "npy", width=3, height=2, spp=0)
    assert got.shape == (2, 3, 0, 2) == want.shape
    status, _, body = frames_server.get(_url(width=3, height=2, spp=0, format="csv"))
    assert status == 200 and body == b"px,py,s,x,y\n"
    # the largest frame side, one pixel of it; the largest spp a 1 x 1 frame takes within the server's limit
    got, want, _ = _get_frame(frames_server, "bin", width=65536, height=65536, spp=1, x0=65535, y0=65535, w=1, h=1)
    assert np.array_equal(got, want)
    got, want, _ = _get_frame(frames_server, "bin", width=1, height=1, spp=MAX_COUNT, seed=MAX_SEED)
    assert got.shape == (1, 1, MAX_COUNT, 2) and np.array_equal(got, want)


def _problem(server, url: str, parameter: str, *words: str) -> dict:
    status, headers, body = server.get(url)
    assert status == 400, body
    assert headers["content-type"] == "application/problem+json"
    doc = json.loads(body)
    assert doc["status"] == 400 and doc["parameter"] == parameter, doc
    for word in words:
        assert word in doc["detail"], doc
    return doc


@pytest.mark.parametrize(
    ("query", "parameter", "words"),
    [
        ("height=4&spp=1", "width", ["width is required", "1..65536"]),
        ("width=4&spp=1", "height", ["height is required"]),
        ("width=4&height=4", "spp", ["spp is required"]),
        ("width=0&height=4&spp=1", "width", ["1..65536", "got 0"]),
        ("width=65537&height=4&spp=1", "width", ["1..65536", "65537"]),
        ("width=4&height=-1&spp=1", "height", ["1..65536"]),
        ("width=4&height=4&spp=1.5", "spp", [f"0..{MAX_COUNT}"]),
        ("width=4&height=4&spp=1&seed=18446744073709551616", "seed", ["0..18446744073709551615"]),
        ("width=4&height=4&spp=1&x0=4", "x0", ["0..3", "got 4"]),
        ("width=4&height=4&spp=1&y0=9", "y0", ["0..3"]),
        ("width=4&height=4&spp=1&x0=1&w=4", "w", ["1..3", "got 4"]),
        ("width=4&height=4&spp=1&w=0", "w", ["1..4", "got 0"]),
        ("width=4&height=4&spp=1&y0=3&h=2", "h", ["1..1"]),
        ("width=4&height=4&spp=1&dimensions=65", "dimensions", ["1..64"]),
        ("width=4&height=4&spp=1&algorithm=sobol", "algorithm", ["pmj02-1", "sobol-1"]),
        ("width=4&height=4&spp=1&dtype=int8", "dtype", ["float32"]),
        ("width=4&height=4&spp=1&format=xml", "format", ["json"]),
        ("width=4&height=4&spp=1&count=3", "count", ["unknown query parameter", "x0, y0, w, h"]),
        ("width=4&height=4&spp=1&spp=2", "spp", ["more than once"]),
    ],
)
def test_bad_inputs_are_400_problems_naming_the_parameter(frames_server, query, parameter, words):
    _problem(frames_server, "/v1/frames?" + query, parameter, *words)


def test_the_bound_in_samples_times_pairs(frames_server):
    # 64 x 64 x 16 = 2^16 samples: at the bound; one pair more is over it
    got, want, _ = _get_frame(frames_server, "bin", width=64, height=64, spp=16)
    assert np.array_equal(got, want)
    doc = _problem(frames_server, _url(width=64, height=64, spp=16, dimensions=2), "spp", str(MAX_COUNT), "= 131072")
    assert doc["allowed"] == f"w x h x spp x dimensions <= {MAX_COUNT}"
    _problem(frames_server, _url(width=64, height=64, spp=17), "spp", "64 x 64 x 17 x 1 = 69632")
    # a tile within the bound of a frame beyond it is served
    got, want, _ = _get_frame(frames_server, "bin", width=1000, height=1000, spp=16, x0=500, y0=500, w=8, h=8)
    assert np.array_equal(got, want)


def test_the_index_space_bound_is_the_cores_message(frames_server):
    doc = _problem(frames_server, _url(width=65536, height=1, spp=2, w=1), "spp", "index space", "2^32")
    assert "at most 1" in doc["detail"]
    # 1920 x 1080: L = 11, spp at most 1024
    assert frames_server.get(_url(width=1920, height=1080, spp=1024, w=1, h=1, format="bin"))[0] == 200
    _problem(frames_server, _url(width=1920, height=1080, spp=1025, w=1, h=1), "spp", "index space")


def test_openapi_documents_the_route(frames_server):
    status, _, body = frames_server.get("/openapi.json")
    assert status == 200
    path = json.loads(body)["paths"]["/v1/frames"]
    names = {p["name"] for p in path["get"]["parameters"]}
    assert names == {"seed", "width", "height", "spp", "x0", "y0", "w", "h", "algorithm", "dimensions", "dtype"} | {
        "format",
        "If-None-Match",
    }
    assert set(path) == {"get", "head"}
    spp = next(p for p in path["get"]["parameters"] if p["name"] == "spp")
    assert spp["schema"]["maximum"] == MAX_COUNT


@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
@pytest.mark.parametrize("flags", [[], ["--dimensions", "3", "--algorithm", "sobol-1"]])
def test_csv_is_the_bytes_of_ppj_frame(frames_server, dtype, flags):
    """The csv body is laid out as `ppj frame` writes it for the same frame and tile: the same header, the same
    px, py, s on every line, the same values (the number text may differ: 0.000043213367 here, 4.3213367e-05 there)."""
    extra = "" if not flags else "&dimensions=3&algorithm=sobol-1"
    status, _, body = frames_server.get(
        _url(width=37, height=29, spp=8, seed=MAX_SEED, x0=3, y0=2, w=30, h=20, dtype=dtype, format="csv") + extra
    )
    assert status == 200
    cli = [sys.executable, "-m", "ppj", "frame", "8", "-W", "37", "-H", "29", "-t", "3", "2", "30", "20"]
    cli += ["-s", str(MAX_SEED), "-d", dtype, *flags]
    written = subprocess.run(cli, capture_output=True, check=True, timeout=120).stdout
    served, cli_rows = body.decode().splitlines(), written.decode().splitlines()
    assert len(served) == len(cli_rows) == 1 + 30 * 20 * 8 and served[0] == cli_rows[0]
    ours = [line.split(",") for line in served[1:]]
    theirs = [line.split(",") for line in cli_rows[1:]]
    assert [r[:3] for r in ours] == [r[:3] for r in theirs]
    assert np.array_equal(_numbers([r[3:] for r in ours], dtype), _numbers([r[3:] for r in theirs], dtype))


def test_docs_page_shows_the_route_and_its_example(frames_server):
    status, _, body = frames_server.get("/docs")
    assert status == 200
    page = body.decode()
    assert "A frame&#x27;s samples, every pixel&#x27;s" in page or "A frame's samples, every pixel's" in page
    link = "/v1/frames?width=64&amp;height=32&amp;spp=4&amp;seed=7&amp;format=npy"
    assert link in page
    status, _, npy = frames_server.get(link.replace("&amp;", "&"))
    assert status == 200 and np.load(io.BytesIO(npy)).shape == (32, 64, 4, 2)


def test_frames_are_rate_limited_and_the_429_documented() -> None:
    with app_client(rate_limit=1, rate_burst=2) as client:
        statuses = [client.get("/v1/frames?width=2&height=2&spp=1").status_code for _ in range(5)]
        assert statuses[:2] == [200, 200] and 429 in statuses
        responses = client.get("/openapi.json")
        assert responses.status_code == 429  # the same bucket
    with app_client(rate_limit=100) as client:
        responses = client.get("/openapi.json").json()["paths"]["/v1/frames"]["get"]["responses"]
        assert "100 requests a second" in responses["429"]["description"]
    with app_client() as client:
        assert "429" not in client.get("/openapi.json").json()["paths"]["/v1/frames"]["get"]["responses"]


@pytest.mark.parametrize("backend", ["cpu-reference", "cpu", "vulkan"])
def test_served_on_every_backend_the_same_bits(backend):
    """A server on each backend answers the same frame (a tile with dimensions), equal to the reference."""
    want = ppj.generate_frame(
        4, 9, width=40, height=24, tile=(7, 5, 20, 11), algorithm="sobol-1", dimensions=3, backend="cpu-reference"
    )
    with live_server("--backend", backend, "--max-count", str(MAX_COUNT)) as server:
        assert server.info()["backend"]["requested"] == backend
        url = _url(width=40, height=24, spp=4, seed=9, x0=7, y0=5, w=20, h=11, algorithm="sobol-1", dimensions=3)
        status, _, body = server.get(url + "&format=npy")
        assert status == 200 and np.array_equal(np.load(io.BytesIO(body)), want)


def test_csv_over_several_pieces_is_one_body():
    """A csv body of more samples than one piece of text (frames.CSV_CHUNK), not a multiple of it: every line, in
    order (through the app in-process, with a limit above the live server's)."""
    from ppj_service.frames import CSV_CHUNK

    w, h, spp = 100, 70, 16
    assert CSV_CHUNK < w * h * spp < 2 * CSV_CHUNK and w * h * spp % CSV_CHUNK
    with app_client(max_count=1 << 18) as client:
        r = client.get(_url(width=w + 3, height=h + 1, spp=spp, x0=3, y0=1, dtype="uint32", format="csv"))
    assert r.status_code == 200
    want = ppj.generate_frame(spp, 0, width=w + 3, height=h + 1, tile=(3, 1, w, h), dtype="uint32")
    assert np.array_equal(decode("csv", "uint32", r.content, want.shape, (3, 1, w, h)), want)
