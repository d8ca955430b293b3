"""scripts/install-deps.sh on a fresh Debian 12, where nothing was installed by hand: a container from the debootstrap
base image (the one the container tests build on), `install-deps.sh all` in it, then scripts/check-deps.sh all (every
program, file and probe the Makefile and the tests need) and a CMake configure of this tree.

This machine has everything already, so only a fresh container shows what the script leaves out (catatonit, which
podman only recommends, was such a package). The container's apt cache is build-deploy/apt-archives, so a second run
does not download again; runs with `make test-container` (PPJ_TEST_CONTAINER=1), under a minute once the base image
exists.
"""

from __future__ import annotations

import json
import os
import subprocess
import time
from collections.abc import Iterator

import pytest
from container_support import BUILD_DIR, Engine, engine_in_temp_dir
from deploy_support import REPO

pytestmark = [
    pytest.mark.container,
    pytest.mark.skipif(
        os.environ.get("PPJ_TEST_CONTAINER") != "1", reason="fresh Debian 12 container: run `make test-container`"
    ),
]

APT_CACHE = BUILD_DIR / "apt-archives"


@pytest.fixture(scope="module")
def engine() -> Iterator[Engine]:
    with engine_in_temp_dir() as eng:
        yield eng


@pytest.fixture(scope="module")
def base(engine: Engine) -> str:
    return engine.import_base({})


def tail(r: subprocess.CompletedProcess[str], n: int = 3000) -> str:
    """The exit status, the scripts' own lines and apt's errors first, then the end of the output."""
    out = r.stdout + r.stderr
    ours = [ln for ln in out.splitlines() if ln.startswith(("check-deps.sh:", "install-deps.sh:", "E:"))]
    return f"-> {r.returncode}\n" + "\n".join(ours[-40:]) + f"\n--- output tail ---\n{out[-n:]}"


def test_non_root_without_sudo_is_told_what_to_do(engine: Engine, base: str) -> None:
    r = engine.run(
        "podman", "run", "--rm", "--network=host", "--runtime", "runc", "--user", "65534:65534",
        "--volume", f"{REPO}/scripts:/src/scripts:ro", base, "bash", "/src/scripts/install-deps.sh", "deploy",
        check=False, timeout=120,
    )  # fmt: skip
    assert r.returncode == 1, tail(r)
    assert "needs root" in r.stderr and "sudo" in r.stderr, tail(r)


def test_install_deps_all_gives_everything_the_tests_need(engine: Engine, base: str) -> None:
    APT_CACHE.mkdir(parents=True, exist_ok=True)
    name = f"ppj-fresh-{os.getpid()}"
    engine.run(
        "podman", "run", "--detach", "--network=host", "--runtime", "runc", "--name", name,
        "--volume", f"{REPO}:/src:ro", "--volume", f"{APT_CACHE}:/var/cache/apt/archives",
        base, "sleep", "infinity",
    )  # fmt: skip
    try:

        def sh(script: str, timeout: float) -> subprocess.CompletedProcess[str]:
            return engine.run("podman", "exec", name, "bash", "-c", script, check=False, timeout=timeout)

        timings: dict[str, float] = {}
        # Nothing of ppj's is on the base: check-deps.sh says so (the check itself can fail).
        r = sh("bash /src/scripts/check-deps.sh all", 120)
        assert r.returncode == 1 and "missing program podman" in r.stderr, tail(r)

        t0 = time.monotonic()
        r = sh("bash /src/scripts/install-deps.sh all", 1500)
        timings["install_deps_all_s"] = round(time.monotonic() - t0, 1)
        assert r.returncode == 0, f"install-deps.sh all on a fresh Debian 12 {tail(r)}"
        sh("apt-get autoclean -qq", 120)  # the cache keeps only what the mirror still has

        t0 = time.monotonic()
        r = sh("bash /src/scripts/check-deps.sh all", 300)
        timings["check_deps_all_s"] = round(time.monotonic() - t0, 1)
        assert r.returncode == 0, f"check-deps.sh all after install-deps.sh all {tail(r)}"
        assert "checks passed for all" in r.stdout, tail(r)

        # What CMake finds is what make build needs: the Vulkan SDK parts, glslang, GLM, GoogleTest, pybind11, Python.
        r = sh("cmake -S /src -B /tmp/build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPPJ_PYTHON=ON", 300)
        assert r.returncode == 0, f"cmake configure after install-deps.sh all {tail(r)}"

        # A second run finds nothing missing and installs nothing.
        r = sh("bash /src/scripts/install-deps.sh all", 120)
        assert r.returncode == 0 and "installing" not in r.stdout + r.stderr, tail(r)
        (BUILD_DIR / "fresh-install.json").write_text(json.dumps(timings, indent=2) + "\n")
    finally:
        engine.run("podman", "rm", "--force", "--time", "0", name, check=False)
