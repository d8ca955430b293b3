"""The explorer page at `/`: its files and headers (through the app), and the page itself in a real headless
chromium against a live `ppj serve` (the DOM it writes, the pixels it draws, its buttons, and the commands it
offers to copy, run as they are)."""

from __future__ import annotations

import html.parser
import json
import shlex
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import ppj

from . import browser
from .conftest import LiveServer

PAPER = np.array([255, 255, 255])
GRID = np.array([200, 200, 200])  # #c8c8c8
FRAME = np.array([136, 136, 136])  # the canvas border, #888
FILES = {"/": "text/html", "/explorer.js": "text/javascript", "/explorer.css": "text/css"}


# ---- the files, through the app ------------------------------------------------------------------------------


@pytest.mark.parametrize(("path", "media_type"), FILES.items())
def test_the_files_are_served_with_a_strong_etag_that_revalidates(client, path, media_type):
    r = client.get(path)
    assert r.status_code == 200
    assert r.headers["content-type"] == f"{media_type}; charset=utf-8"
    assert r.headers["cache-control"] == "no-cache" and r.headers["x-content-type-options"] == "nosniff"
    etag = r.headers["etag"]
    assert etag.startswith('"') and not etag.startswith("W/")
    assert int(r.headers["content-length"]) == len(r.content) > 100
    again = client.get(path, headers={"If-None-Match": etag})
    assert again.status_code == 304 and again.content == b"" and again.headers["etag"] == etag
    assert client.get(path, headers={"If-None-Match": '"other"'}).status_code == 200
    head = client.head(path)
    assert head.status_code == 200 and head.content == b""
    assert head.headers["content-length"] == r.headers["content-length"] and head.headers["etag"] == etag
    assert client.post(path).status_code == 405


def test_the_page_policy_allows_only_its_own_files_and_api(client):
    policy = client.get("/").headers["content-security-policy"]
    rules = dict(rule.strip().split(" ", 1) for rule in policy.split(";"))
    assert rules["default-src"] == "'none'"
    for kind in ("script-src", "style-src", "connect-src"):
        assert rules[kind] == "'self'", kind  # no 'unsafe-inline', no other origin
    assert rules["frame-ancestors"] == "'none'" and rules["base-uri"] == "'none'"


class _Tags(html.parser.HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.script_text = ""
        self._in_script = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        self._in_script = tag == "script"

    def handle_endtag(self, tag: str) -> None:
        self._in_script = False

    def handle_data(self, data: str) -> None:
        if self._in_script:
            self.script_text += data


def test_the_page_needs_nothing_inline_and_nothing_from_elsewhere(client):
    parser = _Tags()
    parser.feed(client.get("/").text)
    names = [tag for tag, _ in parser.tags]
    assert "style" not in names and parser.script_text.strip() == ""
    assert [a["src"] for t, a in parser.tags if t == "script"] == ["/explorer.js"]
    assert [a["href"] for t, a in parser.tags if t == "link"] == ["/explorer.css"]
    for tag, attrs in parser.tags:
        assert "style" not in attrs, tag
        assert not any(name.startswith("on") for name in attrs), (tag, attrs)
        for name in ("href", "src", "action"):
            if attrs.get(name) is not None:
                assert attrs[name].startswith("/"), (tag, attrs)
    script = client.get("/explorer.js").text
    for word in ("http://", "https://", "eval(", "new Function", "innerHTML", "document.write"):
        assert word not in script, word


def test_the_documents_list_the_pages_files(client):
    paths = client.get("/openapi.json").json()["paths"]
    assert {"/", "/explorer.js", "/explorer.css"} <= set(paths)
    assert "text/html" in paths["/"]["get"]["responses"]["200"]["content"]


# ---- the page in a browser -----------------------------------------------------------------------------------


def crop(shot: np.ndarray, rect: str) -> np.ndarray:
    left, top, width, height = map(int, rect.split(","))
    assert (width, height) == (512, 512)
    assert np.abs(shot[top + height // 2, left - 1].astype(int) - FRAME).max() <= 8, "no canvas frame at the rect"
    return shot[top : top + height, left : left + width].astype(int)


def inked(canvas: np.ndarray) -> np.ndarray:
    """Pixels of a drawn point: dark ink or the accent colour, not paper and not grid lines."""
    return canvas.min(axis=2) < 150


def pixel(canvas: np.ndarray, x: float, y: float) -> tuple[int, int]:
    """(row, column) of the point (x, y) of the unit square; y grows upwards."""
    h, w = canvas.shape[:2]
    return min(h - 1, int((1 - y) * h)), min(w - 1, int(x * w))


def assert_points_drawn(canvas: np.ndarray, points: np.ndarray) -> None:
    ink = inked(canvas)
    missing = [tuple(p) for p in points if not ink[pixel(canvas, *p)]]
    assert not missing, f"{len(missing)} of {len(points)} samples not drawn, e.g. {missing[:3]}"


def test_the_page_draws_the_samples_it_fetched(server: LiveServer, tmp_path: Path) -> None:
    url = f"{server.base}/?count=256&seed=7"
    dom = browser.dump_dom(tmp_path, url)
    assert browser.attribute(dom, "status", "role") == "status"
    assert 'data-state="drawn"' in dom, browser.text(dom, "status")
    assert browser.text(dom, "status") == "drew 256 points of pj-1 seed 7 (float32, 2048 bytes fetched)"
    api = f"{server.base}/v1/samples?count=256&amp;seed=7"
    assert f'href="{api}"' in dom  # the URL is a link, on the origin that served the page
    assert browser.text(dom, "curl") == f"curl '{server.base}/v1/samples?count=256&seed=7'"
    assert f'url = "{server.base}/v1/samples?count=256&seed=7&format=bin"' in browser.text(dom, "python")
    assert browser.text(dom, "level-text").startswith("Showing the first 256 of 256 samples: level 4")
    assert browser.text(dom, "cells-text") == "16 \u00d7 16 = 256 cells: each holds exactly 1 sample."
    rect = browser.attribute(dom, "plot", "data-rect")

    shot = browser.screenshot(tmp_path, url)
    canvas = crop(shot, rect)
    ink = inked(canvas)
    assert 0.05 < ink.mean() < 0.5, ink.mean()  # points drawn, not a blank (or a filled) canvas
    assert_points_drawn(canvas, ppj.generate(256, 7))
    # The 16 x 16 grid: every 32nd column is a grid line where no point covers it.
    columns = [canvas[:, round(i * 512 / 16)] for i in range(1, 16)]
    assert all(np.median(np.abs(c - GRID).max(axis=1)) <= 8 for c in columns)
    assert np.median(np.abs(canvas[:, 16] - PAPER).max(axis=1)) == 0

    other = crop(browser.screenshot(tmp_path, f"{server.base}/?count=256&seed=8"), rect)
    assert_points_drawn(other, ppj.generate(256, 8))
    changed = (inked(other) != ink).mean()
    assert changed > 0.05, changed  # another seed, another picture


@pytest.fixture(scope="module")
def page(server: LiveServer, tmp_path_factory: pytest.TempPathFactory) -> Iterator[browser.DevTools]:
    tools = browser.DevTools(tmp_path_factory.mktemp("chromium"), f"{server.base}/?count=256&seed=7")
    try:
        yield tools
    finally:
        tools.close()


def _open(page: browser.DevTools, server: LiveServer, query: str) -> str:
    page.goto(f"{server.base}/?{query}")
    return page.evaluate("document.getElementById('status').textContent")


def _text(page: browser.DevTools, element_id: str) -> str:
    return page.evaluate(f"document.getElementById({element_id!r}).textContent")


def _canvas(page: browser.DevTools) -> np.ndarray:
    return crop(page.screenshot(), page.evaluate("document.getElementById('plot').dataset.rect"))


def test_the_prefix_steps_through_its_levels(page, server):
    _open(page, server, "count=256&seed=7&show=16")
    assert _text(page, "level-text") == "Showing the first 16 of 256 samples: level 2 (the newest 12 in colour)."
    assert _text(page, "cells-text") == "4 \u00d7 4 = 16 cells: each holds exactly 1 sample."
    canvas = _canvas(page)
    points = ppj.generate(256, 7)
    assert_points_drawn(canvas, points[:16])
    # None of the other 240 is drawn (where no shown point's dot covers its place).
    shown = np.array([pixel(canvas, *p) for p in points[:16]])
    ink = inked(canvas)
    for p in points[16:]:
        at = np.array(pixel(canvas, *p))
        if np.abs(shown - at).max(axis=1).min() > 8:
            assert not ink[tuple(at)], p
    columns = [canvas[:, round(i * 512 / 4)] for i in (1, 2, 3)]
    assert all(np.median(np.abs(c - GRID).max(axis=1)) <= 8 for c in columns)  # the 4 x 4 grid
    assert np.median(np.abs(canvas[:, 64] - PAPER).max(axis=1)) == 0  # no finer lines

    steps = [
        ("level-up", "64 of 256 samples: level 3 (the newest 48"),
        ("level-up", "256 of 256 samples: level 4 (the newest 192"),
        ("level-down", "64 of 256"),
        ("step-up", "65 of 256 samples: level 3 and 1 of level 4's samples (the newest 1 in colour)"),
        ("level-down", "64 of 256"),
        ("step-down", "63 of 256 samples: level 2 and 47 of level 3's samples"),
    ]
    for button, expected in steps:
        page.evaluate(f"document.getElementById({button!r}).click()")
        assert expected in _text(page, "level-text"), (button, _text(page, "level-text"))
    page.evaluate("document.querySelector('#levels [data-show=\"4\"]').click()")
    assert _text(page, "cells-text") == "2 \u00d7 2 = 4 cells: each holds exactly 1 sample."
    page.evaluate("{ const s = document.getElementById('show'); s.value = '100'; s.dispatchEvent(new Event('input')) }")
    page.wait_for("document.getElementById('level-text').textContent.includes('first 100 of 256')")
    assert page.evaluate("location.search") == "?count=256&seed=7&show=100"  # the view can be linked


def test_elementary_intervals_can_replace_the_square_grid(page, server):
    _open(page, server, "count=256&seed=7&show=64&grid=elementary&a=1")
    assert _text(page, "cells-text").startswith("2 \u00d7 32 = 64 cells")
    page.evaluate(
        "{ const g = document.getElementById('grid'); g.value = 'none'; g.dispatchEvent(new Event('change')) }"
    )
    assert _text(page, "cells-text") == ""
    canvas = _canvas(page)
    assert ((np.abs(canvas - GRID).max(axis=2) <= 8).mean(axis=0) < 0.5).all()  # no grid line left


@pytest.mark.parametrize("dtype", ["float64", "uint32"])
def test_every_dtype_draws_the_same_samples(page, server, dtype):
    status = _open(page, server, f"count=256&seed=7&dtype={dtype}")
    size = 256 * 2 * (8 if dtype == "float64" else 4)
    assert status == f"drew 256 points of pj-1 seed 7 ({dtype}, {size} bytes fetched)"
    assert_points_drawn(_canvas(page), ppj.generate(256, 7))
    assert f"dtype={dtype}" in _text(page, "curl")


def test_an_offset_window_is_drawn(page, server):
    status = _open(page, server, "count=64&seed=3&offset=4294967232")
    assert status == "drew 64 points of pj-1 seed 3 offset 4294967232 (float32, 512 bytes fetched)"
    assert_points_drawn(_canvas(page), ppj.generate(64, 3, offset=4294967232))


def test_the_form_fetches_a_new_sequence(page, server):
    _open(page, server, "count=256&seed=7")
    page.evaluate("document.getElementById('seed').value = '12345'; document.getElementById('count').value = '1024'")
    page.evaluate("document.getElementById('draw').click()")
    page.wait_for("document.getElementById('status').textContent.includes('seed 12345')")
    assert _text(page, "status") == "drew 1024 points of pj-1 seed 12345 (float32, 8192 bytes fetched)"
    assert_points_drawn(_canvas(page), ppj.generate(1024, 12345)[:64])
    assert page.evaluate("location.search") == "?count=1024&seed=12345"


def test_the_servers_refusal_is_shown(page, server):
    status = _open(page, server, "count=16&seed=0x10")
    assert status == ("error: seed must be an integer in 0..18446744073709551615 (decimal digits only), got '0x10'")
    assert page.evaluate("document.body.dataset.state") == "error"
    assert not inked(_canvas(page)).any()  # no picture under an error
    status = _open(page, server, "count=16&seed=18446744073709551616")
    assert status == "error: seed must be an integer in 0..18446744073709551615, got 18446744073709551616"
    assert _text(page, "curl") == f"curl '{server.base}/v1/samples?count=16&seed=18446744073709551616'"  # to retry
    # A link's settings never become a command to copy unless they are digits and names.
    status = _open(page, server, "count=16&seed=1%22)%3B%20import%20os%3B%20os.system(%22id")
    assert status.startswith("error: seed must be an integer") and "import os" in status
    assert "import" not in _text(page, "python") and "import" not in _text(page, "curl")
    assert page.evaluate("document.getElementById('url').hasAttribute('href')") is False
    status = _open(page, server, "count=0")
    assert status.startswith("error: count must be an integer in 1..1048576 on this page")


def test_the_choices_come_from_the_servers_info(page, server):
    _open(page, server, "count=16")
    info = server.info()
    names = _algorithms(info)
    options = page.evaluate("[...document.getElementById('algorithm').options].map((o) => o.value)")
    assert options == names
    advertised = bool((info.get("limits") or {}).get("max_dimensions") or info.get("max_dimensions"))
    assert page.evaluate("document.getElementById('dimensions-field').hidden") is (not advertised)
    assert page.evaluate("document.getElementById('pair-field').hidden") is True


def _algorithms(info: dict[str, object]) -> list[str]:
    listed = info.get("algorithms") or [info["algorithm"]]
    return [a if isinstance(a, str) else a["name"] for a in listed]


def test_each_algorithm_the_server_lists_is_drawn(page, server):
    for name in _algorithms(server.info()):
        status = _open(page, server, f"count=256&seed=7&algorithm={name}")
        assert status == f"drew 256 points of {name} seed 7 (float32, 2048 bytes fetched)"
        expected = ppj.generate(256, 7) if name == "pj-1" else ppj.generate(256, 7, algorithm=name)
        assert_points_drawn(_canvas(page), expected)
        assert ("algorithm=" in _text(page, "curl")) is (name != "pj-1")  # the default is left out


def test_a_chosen_pair_of_padded_dimensions_is_drawn(page, server):
    limits = server.info().get("limits") or {}
    if not limits.get("max_dimensions"):
        pytest.skip("this server does not serve dimensions= (its /v1/info states no limits.max_dimensions)")
    status = _open(page, server, "count=256&seed=7&dimensions=4&pair=2")
    assert status == "drew 256 points of pj-1 seed 7, pair 2 of 4 (float32, 8192 bytes fetched)"
    rows = ppj.generate(256, 7, dimensions=4)
    assert_points_drawn(_canvas(page), rows[:, 2])
    page.evaluate("{ const p = document.getElementById('pair'); p.value = '3'; p.dispatchEvent(new Event('change')) }")
    page.wait_for("document.getElementById('status').textContent.includes('pair 3 of 4')")
    assert_points_drawn(_canvas(page), rows[:, 3])


def test_the_copied_commands_give_the_drawn_samples(page, server):
    _open(page, server, "count=300&seed=99&dtype=float64")
    python = _text(page, "python")
    assert '# The same rows without a server: ppj.generate(300, 99, dtype="float64")' in python
    program = python + "\nimport sys\nsys.stdout.buffer.write(samples.tobytes())\n"
    ran = subprocess.run([sys.executable, "-c", program], capture_output=True, timeout=60, check=False)
    assert ran.returncode == 0, ran.stderr.decode()
    expected = ppj.generate(300, 99, dtype="float64")
    assert ran.stdout == expected.tobytes()

    curl = shlex.split(_text(page, "curl"))
    assert curl[0] == "curl"
    got = subprocess.run([*curl, "-sS", "--max-time", "30"], capture_output=True, timeout=60, check=True)
    assert np.array_equal(np.array(json.loads(got.stdout)["samples"], dtype=np.float64), expected)
    assert page.evaluate("document.getElementById('url').href") == (
        f"{server.base}/v1/samples?count=300&seed=99&dtype=float64"
    )
    assert _text(page, "permalink") == f"{server.base}/?count=300&seed=99&dtype=float64"


def test_the_copy_buttons_put_the_text_on_the_clipboard(page, server):
    _open(page, server, "count=16&seed=5")
    page.call(
        "Browser.grantPermissions",
        origin=server.base,
        permissions=["clipboardReadWrite", "clipboardSanitizedWrite"],
    )
    page.call("Emulation.setFocusEmulationEnabled", session=True, enabled=True)
    for name in ("curl", "python", "url"):
        page.evaluate(f"document.querySelector('[data-copy={name}]').click()")
        page.wait_for(f"document.getElementById('copied').textContent === 'copied the {name}'")
        copied = page.evaluate("navigator.clipboard.readText()")
        shown = page.evaluate(f"document.getElementById({name!r}).href") if name == "url" else _text(page, name)
        assert copied == shown, name


def _key(page: browser.DevTools, key: str, code: int) -> None:
    for kind in ("rawKeyDown", "keyUp"):
        page.call("Input.dispatchKeyEvent", session=True, type=kind, key=key, code=key, windowsVirtualKeyCode=code)


def test_the_keys_step_the_prefix(page, server):
    _open(page, server, "count=256&seed=7&show=64")
    page.evaluate("document.activeElement.blur()")
    for key, code, expected in [
        ("PageDown", 34, "first 16 of 256"),
        ("ArrowRight", 39, "first 17 of 256"),
        ("ArrowLeft", 37, "first 16 of 256"),
        ("PageUp", 33, "first 64 of 256"),
    ]:
        _key(page, key, code)
        assert expected in _text(page, "level-text"), (key, _text(page, "level-text"))


def test_the_random_button_draws_a_new_seed(page, server):
    _open(page, server, "count=64&seed=7")
    page.evaluate("document.getElementById('random-seed').click()")
    page.wait_for(
        "document.body.dataset.state === 'drawn' && !document.getElementById('status').textContent.includes('seed 7 ')"
    )
    seed = int(page.evaluate("document.getElementById('seed').value"))
    assert 0 <= seed < 2**64
    assert _text(page, "status") == f"drew 64 points of pj-1 seed {seed} (float32, 512 bytes fetched)"
    assert_points_drawn(_canvas(page), ppj.generate(64, seed))
