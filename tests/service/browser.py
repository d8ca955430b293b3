"""A real headless browser for the explorer page's tests: Debian's chromium (scripts/install-deps.sh, test group).

Two ways in: the command line's --dump-dom and --screenshot (the DOM and the pixels once the page's fetches are done,
under a virtual-time budget), and the DevTools protocol over a pipe (--remote-debugging-pipe: JSON messages ended
by NUL on file descriptors 3 and 4) to click through the page. Every run has its own profile directory and a bound
in real time.
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import os
import re
import select
import shutil
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

CHROMIUM = shutil.which("chromium")
WINDOW = (1200, 1000)
#: Virtual milliseconds the page may use; virtual time waits while a fetch is pending, so this bounds timers only.
BUDGET_MS = 30000
#: Real seconds one browser run may take (a loaded 2-core machine starts chromium in 1..5 s).
RUN_TIMEOUT = 120
FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
    f"--window-size={WINDOW[0]},{WINDOW[1]}",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-extensions",
    "--disable-sync",
    "--disable-background-networking",
    "--disable-component-update",
    "--mute-audio",
]


def require_chromium() -> str:
    """chromium's path; a test is skipped without it only outside `make test` (which sets PPJ_REQUIRE_BROWSER=1
    and installs it) and outside CI."""
    if CHROMIUM is not None:
        return CHROMIUM
    if os.environ.get("PPJ_REQUIRE_BROWSER") == "1" or os.environ.get("CI"):
        pytest.fail("chromium is not installed: run `bash scripts/install-deps.sh test`")
    pytest.skip("chromium is not installed (bash scripts/install-deps.sh test); make test requires it")


def _environment(profile: Path) -> dict[str, str]:
    env = dict(os.environ, HOME=str(profile))
    env.pop("DBUS_SESSION_BUS_ADDRESS", None)
    return env


def run(profile: Path, *args: str) -> subprocess.CompletedProcess[bytes]:
    """One chromium command line with a fresh profile under `profile`."""
    binary = require_chromium()
    profile.mkdir(parents=True, exist_ok=True)
    cmd = [binary, *FLAGS, f"--user-data-dir={profile / 'chromium'}", f"--virtual-time-budget={BUDGET_MS}", *args]
    return subprocess.run(cmd, capture_output=True, timeout=RUN_TIMEOUT, env=_environment(profile), check=False)


def dump_dom(profile: Path, url: str) -> str:
    done = run(profile, "--dump-dom", url)
    assert done.returncode == 0, done.stderr.decode(errors="replace")[-3000:]
    return done.stdout.decode()


def screenshot(profile: Path, url: str) -> np.ndarray:
    """The window as an (height, width, 3) uint8 RGB array."""
    path = profile / "shot.png"
    path.unlink(missing_ok=True)
    done = run(profile, f"--screenshot={path}", url)
    assert done.returncode == 0 and path.exists(), done.stderr.decode(errors="replace")[-3000:]
    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"))


def attribute(dom: str, element_id: str, name: str) -> str:
    """An attribute of the element with id `element_id` in a dumped DOM."""
    tag = re.search(rf"<[a-z]+\b[^>]*\bid=\"{re.escape(element_id)}\"[^>]*>", dom)
    assert tag is not None, f"no element #{element_id} in the page"
    value = re.search(rf"\b{re.escape(name)}=\"([^\"]*)\"", tag.group(0))
    assert value is not None, f"#{element_id} has no {name}: {tag.group(0)}"
    return value.group(1)


def text(dom: str, element_id: str) -> str:
    """The text of the element with id `element_id` (no nested elements expected), entities decoded."""
    import html

    m = re.search(rf"<([a-z]+)\b[^>]*\bid=\"{re.escape(element_id)}\"[^>]*>(.*?)</\1>", dom, re.S)
    assert m is not None, f"no element #{element_id} in the page"
    return html.unescape(m.group(2))


class DevTools:
    """chromium driven over --remote-debugging-pipe: one page, commands answered in order, each within a bound."""

    def __init__(self, profile: Path, url: str, timeout: float = 60.0) -> None:
        binary = require_chromium()
        profile.mkdir(parents=True, exist_ok=True)
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()
        self.timeout = timeout
        self._buffer = b""
        self._next = 0
        cmd = [binary, *FLAGS, f"--user-data-dir={profile / 'chromium'}", "--remote-debugging-pipe", "about:blank"]

        def plumbing() -> None:
            # The browser reads commands on fd 3 and writes answers on fd 4 (copies first: either may be 3 or 4).
            read_end, write_end = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        self.process = subprocess.Popen(
            cmd,
            env=_environment(profile),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            pass_fds=(3, 4),
            preexec_fn=plumbing,
        )
        os.close(to_browser_r)
        os.close(from_browser_w)
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self.session = self.call("Target.attachToTarget", targetId=page["targetId"], flatten=True)["sessionId"]
        self.call("Page.enable", session=True)
        self.goto(url)

    def call(self, method: str, session: bool = False, **params: Any) -> dict[str, Any]:
        self._next += 1
        message: dict[str, Any] = {"id": self._next, "method": method, "params": params}
        if session:
            message["sessionId"] = self.session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self._next:
                    assert "error" not in reply, (method, reply["error"])
                    return reply.get("result", {})
            left = deadline - time.monotonic()
            assert left > 0, f"chromium did not answer {method} within {self.timeout} s"
            ready, _, _ = select.select([self._from_browser], [], [], left)
            if ready:
                chunk = os.read(self._from_browser, 1 << 16)
                assert chunk, f"chromium closed the pipe during {method}"
                self._buffer += chunk

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (a promise is awaited)."""
        result = self.call(
            "Runtime.evaluate", session=True, expression=expression, awaitPromise=True, returnByValue=True
        )
        assert "exceptionDetails" not in result, result["exceptionDetails"]
        return result["result"].get("value")

    def wait_for(self, condition: str, timeout: float = 30.0) -> None:
        """Until `condition` (a JavaScript expression) is true in the page, checked every 20 ms of the page's time."""
        ok = self.evaluate(
            f"new Promise((done) => {{ const end = Date.now() + {int(timeout * 1000)};"
            f" const check = () => {{ if ({condition}) done(true); else if (Date.now() > end) done(false);"
            f" else setTimeout(check, 20); }}; check(); }})"
        )
        assert ok, f"the page did not reach {condition!r} within {timeout} s: " + str(
            self.evaluate("document.getElementById('status').textContent")
        )

    def goto(self, url: str) -> None:
        """Loads `url` and waits until the new page has drawn or failed (the old page is marked, so its state is
        never taken for the new one's)."""
        self.evaluate("window.previousPage = true")
        self.call("Page.navigate", session=True, url=url)
        self.wait_for(
            "!window.previousPage && document.body && document.body.dataset.state"
            " && document.body.dataset.state !== 'loading'"
        )

    def screenshot(self) -> np.ndarray:
        data = self.call("Page.captureScreenshot", session=True, format="png")["data"]
        with Image.open(io.BytesIO(base64.b64decode(data))) as image:
            return np.asarray(image.convert("RGB"))

    def close(self) -> None:
        with contextlib.suppress(AssertionError, OSError):
            self.call("Browser.close")
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)
