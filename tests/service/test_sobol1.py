"""sobol-1 over HTTP: every format and dtype equals ppj.generate (and the prose reimplementation), its own ETags and
cache entries beside pmj02-1's (whose samples its pair 0 repeats), the json field, /v1/info, /openapi.json and
/docs, a live `ppj serve` process, and the explorer page drawing pair 1 against pair 0 of a domain in chromium."""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path

import numpy as np
import pytest

import ppj
from ppj_service.cache import Form

from .test_algorithms import FORMATS, decode
from .test_explorer import _canvas, _open, _text, assert_points_drawn, page  # noqa: F401 (page: the fixture)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
import sobol1_reference

MAX_SEED = 2**64 - 1


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
@pytest.mark.parametrize(
    ("dimensions", "count", "seed", "offset"),
    [(None, 300, 7, 0), (2, 257, MAX_SEED, 2**32 - 257), (3, 64, 0, 12345), (64, 20, 11, 0)],
)
def test_every_format_decodes_to_generate(client, fmt, dtype, dimensions, count, seed, offset):
    params: dict[str, object] = {"count": count, "seed": seed, "offset": offset, "dtype": dtype, "format": fmt}
    params["algorithm"] = "sobol-1"
    if dimensions is not None:
        params["dimensions"] = dimensions
    r = client.get("/v1/samples", params=params)
    assert r.status_code == 200, r.text
    want = ppj.generate(count, seed, offset=offset, dtype=dtype, algorithm="sobol-1", dimensions=dimensions)
    got = decode(fmt, dtype, r.content, dimensions)
    assert got.dtype == want.dtype and got.shape == want.shape and np.array_equal(got, want)


def test_the_served_words_are_the_prose_definitions(client):
    r = client.get(
        f"/v1/samples?count=40&seed={MAX_SEED}&offset={2**32 - 40}&algorithm=sobol-1&dimensions=5"
        "&dtype=uint32&format=npy"
    )
    assert r.status_code == 200
    want = sobol1_reference.generate(MAX_SEED, range(2**32 - 40, 2**32), 5)
    assert np.array_equal(np.load(io.BytesIO(r.content)), want)


def test_json_etag_and_cache_entry_are_sobol1s_own(client):
    """Without dimensions the samples are pmj02-1's, yet the answer names sobol-1, has its own tag and entry."""
    url = "/v1/samples?count=16&seed=7"
    body = client.get(url + "&algorithm=sobol-1&dimensions=2").json()
    assert list(body) == ["algorithm", "seed", "offset", "count", "dtype", "dimensions", "samples"]
    assert (body["algorithm"], body["dimensions"]) == ("sobol-1", 2)
    assert np.array(body["samples"]).shape == (16, 2, 2)
    plain = client.get(url + "&algorithm=sobol-1")
    pmj02 = client.get(url + "&algorithm=pmj02-1")
    assert plain.json()["algorithm"] == "sobol-1" and plain.json()["samples"] == pmj02.json()["samples"]
    assert plain.headers["etag"] == '"sobol-1-s7-o0-c16-float32-json"' != pmj02.headers["etag"]
    tag = client.get(url + "&algorithm=sobol-1&dimensions=2").headers["etag"]
    assert tag == '"sobol-1-s7-o0-c16-d2-float32-json"'
    assert client.get(url + "&algorithm=sobol-1", headers={"If-None-Match": plain.headers["etag"]}).status_code == 304
    assert client.get(url + "&algorithm=pmj02-1", headers={"If-None-Match": plain.headers["etag"]}).status_code == 200
    svc = client.app.state.service
    for query in ("&algorithm=sobol-1", "&algorithm=pmj02-1", "&algorithm=sobol-1&dimensions=2"):
        assert client.get(f"/v1/samples?count=3000&seed=31&format=bin{query}").status_code == 200
    held = {(s[0], s[1]) for s in svc.cache.segments() if s[0] == 31}
    assert held == {
        (31, Form("float32", "sobol-1").name),
        (31, Form("float32", "pmj02-1").name),
        (31, Form("float32", "sobol-1", 2).name),
    }


def test_info_document_and_page_list_sobol1(client):
    info = client.get("/v1/info").json()
    assert "sobol-1" in info["algorithms"] and info["algorithms"] == list(ppj.ALGORITHMS)
    spec = client.get("/openapi.json").json()
    parameters = {p["name"]: p for p in spec["paths"]["/v1/samples"]["get"]["parameters"]}
    assert "sobol-1" in parameters["algorithm"]["schema"]["enum"]
    assert "four-dimensional domains" in parameters["algorithm"]["description"]
    assert "sobol-1" in spec["paths"]["/v1/samples"]["get"]["summary"]
    page_text = client.get("/docs").text
    assert "sobol-1" in page_text and "four-dimensional domains" in page_text


def test_a_bad_algorithm_lists_sobol1(client):
    r = client.get("/v1/samples?count=4&algorithm=sobol")
    assert r.status_code == 400
    assert r.json()["allowed"] == ", ".join(ppj.ALGORITHMS) and "sobol-1" in r.json()["allowed"]


@pytest.mark.parametrize("fmt", FORMATS)
def test_a_live_server_serves_sobol1(server, fmt):
    url = f"/v1/samples?count=2000&seed=21&offset=99&algorithm=sobol-1&dimensions=4&dtype=float64&format={fmt}"
    status, headers, body = server.get(url)
    assert status == 200
    want = ppj.generate(2000, 21, offset=99, dtype="float64", algorithm="sobol-1", dimensions=4)
    assert np.array_equal(decode(fmt, "float64", body, 4), want)
    assert headers["etag"] == f'"sobol-1-s21-o99-c2000-d4-float64-{fmt}"'
    assert "sobol-1" in server.info()["algorithms"]


def _cells(xs: np.ndarray, ys: np.ndarray, side: int) -> tuple[int, int]:
    counts = np.bincount(np.floor(xs * side).astype(int) * side + np.floor(ys * side).astype(int), minlength=side**2)
    return int(counts.min()), int(counts.max())


def test_the_explorer_draws_pair_1_against_pair_0_of_a_domain(page, server):  # noqa: F811
    """x0 against x1 is Sobol' dimensions 0 and 2 of one point: stratified on the 16 x 16 grid as no padded pair is."""
    status = _open(page, server, "count=256&seed=7&algorithm=sobol-1&dimensions=2&view=xx")
    assert status == "drew 256 points of sobol-1 seed 7, x0 against x1 of 2 pairs (float32, 4096 bytes fetched)"
    rows = ppj.generate(256, 7, algorithm="sobol-1", dimensions=2)
    assert_points_drawn(_canvas(page), np.stack([rows[:, 0, 0], rows[:, 1, 0]], axis=1))
    low, high = _cells(rows[:, 0, 0], rows[:, 1, 0], 16)
    want = "each holds exactly 1 sample." if low == high else f"each holds {low} to {high} samples."
    assert _text(page, "cells-text") == f"16 \u00d7 16 = 256 cells: {want}"
    options = page.evaluate("[...document.getElementById('view').options].map((o) => o.textContent)")
    assert options == ["x, y of the pair", "x0 against x1", "y0 against y1", "x0 against y1", "y0 against x1"]
    assert page.evaluate("location.search").endswith("&view=xx")
    # The same view of pmj02-1's padded pairs: its pair 1 is shuffled, the grid no longer holds one per cell.
    _open(page, server, "count=256&seed=7&algorithm=pmj02-1&dimensions=2&view=xx")
    padded = ppj.generate(256, 7, algorithm="pmj02-1", dimensions=2)
    assert_points_drawn(_canvas(page), np.stack([padded[:, 0, 0], padded[:, 1, 0]], axis=1))
    assert _cells(padded[:, 0, 0], padded[:, 1, 0], 16)[1] > high
    # Pair 3 of 4 against pair 2: the view follows the chosen pair; the plain view comes back.
    status = _open(page, server, "count=64&seed=5&algorithm=sobol-1&dimensions=4&pair=3&view=yx")
    assert "y3 against x2 of 4 pairs" in status
    rows = ppj.generate(64, 5, algorithm="sobol-1", dimensions=4)
    assert_points_drawn(_canvas(page), np.stack([rows[:, 3, 1], rows[:, 2, 0]], axis=1))
    page.evaluate(
        "{ const v = document.getElementById('view'); v.value = 'pair'; v.dispatchEvent(new Event('change')) }"
    )
    page.wait_for("document.getElementById('status').textContent.includes('pair 3 of 4')")
    assert_points_drawn(_canvas(page), rows[:, 3])
    assert json.dumps(page.evaluate("location.search")).count("view") == 0
