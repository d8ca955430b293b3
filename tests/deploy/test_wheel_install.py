"""The binary wheel (`make wheel`) on a fresh Debian 12 that has python3, python3-venv and ca-certificates and nothing
else: no compiler, no -dev package, no Vulkan. A container from the debootstrap base image (container_support.py):

1. apt installs the three packages; no compiler, no -dev package and no Vulkan loader are there;
2. the wheel goes into a venv: `import ppj`, generate (equal to this machine's ppj, bit for bit), `ppj info`, and
   `ppj.backends()` saying why vulkan is unavailable (libvulkan.so.1 not found);
3. the wheel with the serve extra: `ppj serve` answers a request (equal to this machine's ppj);
4. Debian's libvulkan1 and mesa-vulkan-drivers added: vulkan (lavapipe) is available and bit-identical to
   cpu-reference.

The timings and the wheel's size go to build-deploy/wheel-install.json. Runs with `make test-container`
(PPJ_TEST_CONTAINER=1), after `make wheel`.
"""

from __future__ import annotations

import json
import os
import subprocess
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from container_support import BUILD_DIR, Engine, engine_in_temp_dir
from deploy_support import REPO, assert_same, expected, free_port, get

import ppj

pytestmark = [
    pytest.mark.container,
    pytest.mark.skipif(
        os.environ.get("PPJ_TEST_CONTAINER") != "1", reason="wheel in a fresh Debian 12 container: make test-container"
    ),
]

WHEELHOUSE = REPO / "build-wheel" / "wheelhouse"
APT_CACHE = BUILD_DIR / "apt-archives"
CA_BUNDLE = os.environ.get("PIP_CERT") or "/etc/ssl/certs/ca-certificates.crt"
PIP = "/opt/ppj/bin/pip install --disable-pip-version-check --no-cache-dir --quiet"


@dataclass
class Fresh:
    engine: Engine
    name: str
    wheel: str  # the wheel's path inside the container
    timings: dict[str, float] = field(default_factory=dict)

    def exec(self, *cmd: str, timeout: float = 300, what: str = "") -> subprocess.CompletedProcess[str]:
        """cmd in the container; fails the test with the output when it exits non-zero."""
        t0 = time.monotonic()
        env = ["--env", "PIP_CERT=/run/ppj-ca.crt"] if os.path.isfile(CA_BUNDLE) else []
        r = self.engine.run("podman", "exec", *env, self.name, *cmd, check=False, timeout=timeout)
        if what:
            self.timings[what] = round(time.monotonic() - t0, 1)
        assert r.returncode == 0, f"{cmd}\n-> {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
        return r

    def sh(self, script: str, timeout: float = 300, what: str = "") -> subprocess.CompletedProcess[str]:
        """`bash -c script` in the container."""
        return self.exec("bash", "-c", script, timeout=timeout, what=what)

    def python(self, code: str) -> dict:
        """Runs code with the venv's python; its last line of output is JSON."""
        r = self.exec("/opt/ppj/bin/python", "-c", code, timeout=120)
        return json.loads(r.stdout.strip().splitlines()[-1])


def the_wheel() -> Path:
    found = sorted(WHEELHOUSE.glob("ppj-*-cp311-cp311-manylinux_2_36_x86_64.whl"))
    if len(found) != 1:
        pytest.fail(f"expected one manylinux_2_36 wheel in {WHEELHOUSE}, found {found}: run `make wheel` first")
    return found[0]


@pytest.fixture(scope="module")
def fresh() -> Iterator[Fresh]:
    wheel = the_wheel()
    APT_CACHE.mkdir(parents=True, exist_ok=True)
    with engine_in_temp_dir() as engine:
        base = engine.import_base({})
        name = f"ppj-wheel-{os.getpid()}"
        ca = ["--volume", f"{CA_BUNDLE}:/run/ppj-ca.crt:ro"] if os.path.isfile(CA_BUNDLE) else []
        engine.run(
            "podman", "run", "--detach", "--network=host", "--runtime", "runc", "--name", name,
            "--volume", f"{WHEELHOUSE}:/wheels:ro", "--volume", f"{APT_CACHE}:/var/cache/apt/archives", *ca,
            "--env", "DEBIAN_FRONTEND=noninteractive", "--env", "XDG_RUNTIME_DIR=/tmp",
            base, "sleep", "infinity",
        )  # fmt: skip
        box = Fresh(engine, name, f"/wheels/{wheel.name}")
        box.timings["wheel_bytes"] = wheel.stat().st_size
        try:
            yield box
        finally:
            engine.run("podman", "rm", "--force", "--time", "0", name, check=False)
            BUILD_DIR.mkdir(exist_ok=True)
            (BUILD_DIR / "wheel-install.json").write_text(json.dumps(box.timings, indent=2) + "\n")


@pytest.fixture(scope="module")
def installed(fresh: Fresh) -> Fresh:
    """python3, python3-venv and ca-certificates from apt, then the wheel into /opt/ppj (timed apart)."""
    fresh.sh(
        "apt-get update -qq && apt-get install -y -qq --no-install-recommends python3 python3-venv ca-certificates",
        timeout=900,
        what="apt_python_s",
    )
    fresh.sh("python3 -m venv /opt/ppj", timeout=120)
    fresh.sh(f"{PIP} {fresh.wheel}", timeout=600, what="pip_install_wheel_s")
    return fresh


def test_the_system_has_no_compiler_no_dev_package_and_no_vulkan(installed: Fresh) -> None:
    compilers = installed.sh("for c in cc gcc g++ c++ clang cmake; do command -v $c || true; done").stdout.split()
    assert compilers == [], f"a compiler is installed: {compilers}"
    packages = installed.sh("dpkg-query -W -f='${Package} ${db:Status-Abbrev}\\n'").stdout.splitlines()
    names = [line.split()[0] for line in packages if line.split()[-1].startswith("ii")]
    assert "python3" in names and "python3-venv" in names and "ca-certificates" in names, names
    dev = [n for n in names if n.split(":")[0].endswith("-dev")]
    assert dev == [], f"-dev packages are installed: {dev}"
    libraries = installed.sh("ldconfig -p").stdout
    assert "libvulkan.so.1" not in libraries, "a Vulkan loader is installed"


def test_the_wheel_generates_and_says_why_vulkan_is_unavailable(installed: Fresh) -> None:
    doc = installed.python(
        "import json, sys, ppj\n"
        "a = ppj.generate(1024, 7, dtype='uint32')\n"
        "ref = ppj.generate(1024, 7, dtype='uint32', backend='cpu-reference')\n"
        "p = ppj.generate(256, 2**64 - 1, offset=2**32 - 256, dtype='uint32', algorithm='pmj02-1', dimensions=3)\n"
        "try:\n    import ppj.qmc\n    qmc = 'imported'\nexcept ImportError as e:\n    qmc = str(e)\n"
        "print(json.dumps({'a': a.tolist(), 'ref': ref.tolist(), 'p': p.tolist(), 'backends': ppj.backends(),\n"
        "    'scipy': 'scipy' in sys.modules, 'qmc': qmc}))\n"
    )
    assert doc["a"] == doc["ref"] == expected(1024, seed=7, dtype="uint32").tolist()
    here = ppj.generate(256, 2**64 - 1, offset=2**32 - 256, dtype="uint32", algorithm="pmj02-1", dimensions=3)
    assert np.array_equal(np.array(doc["p"], dtype=np.uint32), here)
    found = {b["name"]: b for b in doc["backends"]}
    assert found["cpu"]["available"] and found["cpu-reference"]["available"], found
    assert not found["vulkan"]["available"], found["vulkan"]
    assert "libvulkan.so.1 not found" in found["vulkan"]["reason"], found["vulkan"]
    assert "libvulkan1" in found["vulkan"]["reason"], found["vulkan"]
    assert found["auto"]["available"], found["auto"]
    # scipy is not installed: ppj.qmc names the extra, and import ppj never touched scipy.
    assert not doc["scipy"] and "ppj[qmc]" in doc["qmc"], doc["qmc"]
    r = installed.sh("/opt/ppj/bin/ppj info")
    assert "cpu-reference" in r.stdout and "libvulkan.so.1 not found" in r.stdout, r.stdout
    r = installed.sh("/opt/ppj/bin/ppj generate 4 --seed 7 --dtype uint32 --format json")
    assert json.loads(r.stdout)["samples"] == expected(4, seed=7, dtype="uint32").tolist(), r.stdout


def test_the_serve_extra_answers_a_request(installed: Fresh) -> None:
    installed.sh(f"{PIP} '{installed.wheel}[serve]'", timeout=600, what="pip_install_serve_extra_s")
    port = free_port()
    installed.engine.run(
        "podman", "exec", "--detach", installed.name, "bash", "-c",
        f"echo $$ > /tmp/serve.pid; exec /opt/ppj/bin/ppj serve --port {port} --cache-bytes 64MiB >/tmp/serve.log 2>&1",
    )  # fmt: skip
    deadline = time.monotonic() + 90
    while True:
        try:
            if get(port, "/healthz", timeout=2)[0] == 200:
                break
        except OSError:
            pass
        if time.monotonic() > deadline:
            log = installed.sh("cat /tmp/serve.log").stdout
            raise AssertionError(f"ppj serve from the wheel not healthy after 90 s\n{log[-3000:]}")
        time.sleep(0.25)
    status, _, body = get(port, "/v1/samples?count=1024&seed=7&dtype=float32&format=bin")
    assert status == 200, body[:300]
    assert_same("bin", "float32", body, expected(1024, seed=7, dtype="float32"))
    status, _, body = get(port, "/v1/info")
    assert status == 200 and json.loads(body)["algorithm"] == "pj-1", body[:300]
    installed.sh("kill -TERM $(cat /tmp/serve.pid)")


def test_with_the_vulkan_loader_and_lavapipe_vulkan_is_bit_identical(installed: Fresh) -> None:
    installed.sh(
        "apt-get install -y -qq --no-install-recommends libvulkan1 mesa-vulkan-drivers",
        timeout=900,
        what="apt_vulkan_s",
    )
    doc = installed.python(
        "import json, numpy as np, ppj\n"
        "cases = [dict(count=1 << 18, seed=7), dict(count=4097, seed=2**64 - 1, offset=2**32 - 4097),\n"
        "         dict(count=5000, seed=0, algorithm='pmj02-1'), dict(count=3000, seed=3, dimensions=4),\n"
        "         dict(count=3000, seed=3, algorithm='pmj02-1', dimensions=3)]\n"
        "equal = []\n"
        "for c in cases:\n"
        "    for dtype in ('uint32', 'float32', 'float64'):\n"
        "        v = ppj.generate(**c, dtype=dtype, backend='vulkan')\n"
        "        r = ppj.generate(**c, dtype=dtype, backend='cpu-reference')\n"
        "        equal.append(bool(np.array_equal(v, r)) and v.dtype == r.dtype)\n"
        "print(json.dumps({'backends': ppj.backends(), 'equal': equal}))\n"
    )
    vulkan = {b["name"]: b for b in doc["backends"]}["vulkan"]
    assert vulkan["available"], vulkan
    assert "llvmpipe" in (vulkan["device"] or ""), vulkan
    assert len(doc["equal"]) == 15 and all(doc["equal"]), doc["equal"]
