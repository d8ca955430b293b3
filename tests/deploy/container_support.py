"""buildah and podman for the container tests: a storage and a configuration of their own, and the Debian 12 base image.

The base image is made locally by deploy/make-base-image.sh (debootstrap from this machine's apt mirror) and cached
as build-deploy/base.tar between runs; all container storage lives in a temporary folder that is removed at the end,
also when a step fails.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from deploy_support import REPO

BUILD_DIR = REPO / "build-deploy"
BASE_TAR = Path(os.environ.get("PPJ_BASE_TAR", BUILD_DIR / "base.tar"))
BASE_IMAGE = "localhost/ppj-base:bookworm"
CONTAINERS_CONF = """\
[containers]
# podman's defaults exceed this machine's limits (ulimit -n 20000).
default_ulimits = ["nofile=20000:20000", "nproc=32768:32768"]

[engine]
# crun fails on this cgroup set-up; runc works.
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"
"""


class Engine:
    """podman and buildah with a configuration and a storage of their own under `root`."""

    def __init__(self, root: Path):
        self.root = root
        (root / "containers.conf").write_text(CONTAINERS_CONF)
        (root / "storage.conf").write_text(
            f'[storage]\ndriver = "overlay"\ngraphroot = "{root}/storage"\nrunroot = "{root}/run"\n'
        )
        self.env = dict(os.environ)
        self.env.update(
            CONTAINERS_CONF=str(root / "containers.conf"),
            CONTAINERS_STORAGE_CONF=str(root / "storage.conf"),
            TMPDIR=str(root / "tmp"),
        )
        (root / "tmp").mkdir()

    def run(self, *cmd: str, check: bool = True, timeout: float = 120, **kw) -> subprocess.CompletedProcess[str]:
        result = subprocess.run(
            list(cmd), env=self.env, capture_output=True, text=True, timeout=timeout, check=False, **kw
        )
        if check and result.returncode != 0:
            raise AssertionError(
                f"{' '.join(cmd)} -> {result.returncode}\n{result.stdout[-4000:]}\n{result.stderr[-4000:]}"
            )
        return result

    def import_base(self, timings: dict[str, float]) -> str:
        """The Debian 12 base image in this engine's storage (made with debootstrap first if it is not cached)."""
        BUILD_DIR.mkdir(exist_ok=True)
        if not BASE_TAR.exists():
            t0 = time.monotonic()
            subprocess.run([str(REPO / "deploy" / "make-base-image.sh"), str(BASE_TAR)], check=True, timeout=1200)
            timings["base_debootstrap_s"] = round(time.monotonic() - t0, 1)
        t0 = time.monotonic()
        self.run("podman", "import", str(BASE_TAR), BASE_IMAGE, timeout=300)
        timings["base_import_s"] = round(time.monotonic() - t0, 1)
        return BASE_IMAGE

    def cleanup(self) -> None:
        for cmd in (
            ("podman", "rm", "--all", "--force", "--time", "0"),
            ("buildah", "rm", "--all"),
            ("podman", "system", "reset", "--force"),
        ):
            with contextlib.suppress(Exception):
                self.run(*cmd, check=False, timeout=120)
        # Anything still mounted under the storage folder would keep rmtree from finishing.
        with contextlib.suppress(Exception):
            mounts = Path("/proc/self/mounts").read_text().splitlines()
            for target in sorted((m.split()[1] for m in mounts if str(self.root) in m.split()[1]), reverse=True):
                subprocess.run(["umount", "-l", target], check=False, capture_output=True)
        shutil.rmtree(self.root, ignore_errors=True)


def require_deploy_tools() -> None:
    """Fail (not skip) when this machine lacks what the container tests run: scripts/check-deps.sh deploy."""
    r = subprocess.run(
        ["bash", str(REPO / "scripts" / "check-deps.sh"), "deploy"], capture_output=True, text=True, timeout=120
    )
    if r.returncode != 0:
        pytest.fail(f"{r.stderr.strip()}\n(make test-container runs scripts/install-deps.sh deploy)")


@contextlib.contextmanager
def engine_in_temp_dir() -> Iterator[Engine]:
    require_deploy_tools()
    eng = Engine(Path(tempfile.mkdtemp(prefix="ppj-containers-", dir="/var/tmp")))
    try:
        yield eng
    finally:
        eng.cleanup()
