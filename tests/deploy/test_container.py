"""The Dockerfile built and run for real, with buildah, podman and runc (no Docker engine needed).

The base image is Debian 12 made locally with debootstrap and cached (container_support.py). Run with
`make test-container` (it sets PPJ_TEST_CONTAINER=1); a plain pytest run skips this module because the image build
takes minutes.
"""

from __future__ import annotations

import json
import os
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from container_support import BUILD_DIR, Engine, engine_in_temp_dir
from deploy_support import LOOPBACK, REPO, assert_problem, assert_same, expected, free_port, get

pytestmark = [
    pytest.mark.container,
    pytest.mark.skipif(
        os.environ.get("PPJ_TEST_CONTAINER") != "1", reason="container build: run `make test-container`"
    ),
]

IMAGE = "localhost/ppj:test"


@pytest.fixture(scope="module")
def engine() -> Iterator[Engine]:
    with engine_in_temp_dir() as eng:
        yield eng


@pytest.fixture(scope="module")
def image(engine: Engine) -> str:
    timings: dict[str, float] = {}
    base = engine.import_base(timings)
    # pip inside the build trusts what pip here trusts (a TLS-intercepting proxy's CA, where there is one).
    ca = os.environ.get("PIP_CERT") or "/etc/ssl/certs/ca-certificates.crt"
    secret = ["--secret", f"id=ca_bundle,src={ca}"] if os.path.isfile(ca) else []
    t0 = time.monotonic()
    build = engine.run(
        "buildah", "bud", "--format", "docker", "--network=host", "--runtime", "runc", "--pull=never", *secret,
        "--build-arg", f"BASE={base}", "-t", IMAGE, "-f", str(REPO / "Dockerfile"), str(REPO),
        timeout=2400,
    )  # fmt: skip
    timings["image_build_s"] = round(time.monotonic() - t0, 1)
    size = engine.run("podman", "image", "inspect", "--format", "{{.Size}}", IMAGE).stdout.strip()
    timings["image_size_mb"] = round(int(size) / 1e6, 1)
    (BUILD_DIR / "container-build.json").write_text(json.dumps(timings, indent=2) + "\n")
    (BUILD_DIR / "container-build.log").write_text(build.stdout + build.stderr)
    return IMAGE


class Container:
    def __init__(self, engine: Engine, name: str, port: int):
        self.engine, self.name, self.port = engine, name, port

    def exec(self, *cmd: str, check: bool = False) -> subprocess.CompletedProcess[str]:
        return self.engine.run("podman", "exec", self.name, *cmd, check=check, timeout=60)

    def state(self) -> dict:
        out = self.engine.run("podman", "inspect", "--format", "{{json .State}}", self.name).stdout
        return json.loads(out)

    def logs(self) -> str:
        r = self.engine.run("podman", "logs", self.name, check=False)
        return r.stdout + r.stderr


@pytest.fixture(scope="module")
def container(engine: Engine, image: str) -> Iterator[Container]:
    port = free_port()
    name = f"ppj-test-{os.getpid()}"
    # --network=host: the service's own port on this machine's interfaces; PPJ_PORT picks a free one.
    engine.run(
        "podman", "run", "--detach", "--init", "--network=host", "--runtime", "runc", "--name", name,
        "--env", f"PPJ_PORT={port}", "--env", "PPJ_CACHE_BYTES=67108864", image,
    )  # fmt: skip
    ctr = Container(engine, name, port)
    deadline = time.monotonic() + 120
    while True:
        if not ctr.state().get("Running"):
            raise AssertionError(f"container exited: {ctr.state()}\n{ctr.logs()[-3000:]}")
        try:
            if get(port, "/healthz", timeout=2)[0] == 200:
                break
        except OSError:
            pass
        if time.monotonic() > deadline:
            raise AssertionError(f"container not healthy after 120 s\n{ctr.logs()[-3000:]}")
        time.sleep(0.25)
    yield ctr
    engine.run("podman", "rm", "--force", "--time", "0", name, check=False)


def test_image_metadata(engine: Engine, image: str) -> None:
    out = engine.run("podman", "image", "inspect", "--format", "{{json .Config}}", image).stdout
    config = json.loads(out)
    assert config["User"] not in ("", "0", "root"), config["User"]
    assert "8000/tcp" in config["ExposedPorts"], config
    health = json.loads(engine.run("podman", "image", "inspect", "--format", "{{json .HealthCheck}}", image).stdout)
    assert health, "the image has no HEALTHCHECK"
    assert "/healthz" in " ".join(health["Test"]), health
    assert config["Cmd"][:2] == ["ppj", "serve"], config["Cmd"]


def test_healthz_and_info(container: Container) -> None:
    status, _, body = get(container.port, "/healthz")
    assert status == 200, body
    status, _headers, body = get(container.port, "/v1/info")
    assert status == 200, body
    info = json.loads(body)
    assert info["algorithm"] == "pj-1", info


def test_samples_equal_generate(container: Container) -> None:
    for fmt, dtype in (("bin", "float32"), ("npy", "float64"), ("json", "uint32")):
        status, _headers, body = get(container.port, f"/v1/samples?count=1024&seed=7&dtype={dtype}&format={fmt}")
        assert status == 200, body[:300]
        assert_same(fmt, dtype, body, expected(1024, seed=7, dtype=dtype))


def test_every_backend_in_the_image_equals_the_reference(container: Container) -> None:
    # Inside the image: each available backend (lavapipe for vulkan) against cpu-reference, and cpu-reference
    # against ppj here, so a difference is pinned to a backend or to the build.
    script = (
        "import json, ppj\n"
        "ref = ppj.generate(4096, 7, backend='cpu-reference', dtype='uint32')\n"
        "out = {b['name']: bool((ppj.generate(4096, 7, backend=b['name'], dtype='uint32') == ref).all())\n"
        "       for b in ppj.backends() if b['available']}\n"
        "print(json.dumps({'equal': out, 'ref_head': ref[:4].tolist()}))\n"
    )
    r = container.exec("python3", "-c", script, check=True)
    doc = json.loads(r.stdout.strip().splitlines()[-1])
    assert doc["ref_head"] == expected(4, seed=7, dtype="uint32").tolist(), doc
    assert all(doc["equal"].values()), doc["equal"]
    assert "vulkan" in doc["equal"], "the vulkan backend (lavapipe) is not available in the image"


def test_bad_request_is_problem_json(container: Container) -> None:
    assert_problem(*get(container.port, "/v1/samples?count=-1"))


def test_listens_on_all_interfaces(container: Container) -> None:
    # With --network=host the container's sockets are this machine's: 0.0.0.0:PORT in state LISTEN (0A).
    want = f"00000000:{container.port:04X}"
    rows = [ln.split() for ln in Path("/proc/net/tcp").read_text().splitlines()[1:]]
    assert any(r[1] == want and r[3] == "0A" for r in rows), f"nothing listens on {want}"
    assert get(container.port, "/healthz", host=LOOPBACK)[0] == 200


def test_runs_as_non_root(container: Container) -> None:
    uid = container.exec("id", "-u", check=True).stdout.strip()
    assert uid != "0", uid
    top = container.engine.run("podman", "top", container.name, "user", "args").stdout.splitlines()
    serve = [ln for ln in top if "serve" in ln]
    assert serve, top
    assert all(ln.split()[0] != "root" for ln in serve), top


def test_container_user_cannot_write_outside_its_dirs(container: Container) -> None:
    for path in ("/usr/x", "/opt/ppj/x", "/etc/x", "/x"):
        r = container.exec("touch", path)
        assert r.returncode != 0, f"the service user could write {path}"
    assert container.exec("touch", "/home/ppj/x").returncode == 0
    assert container.exec("touch", "/tmp/x").returncode == 0


def test_healthcheck_run(container: Container) -> None:
    r = container.engine.run("podman", "healthcheck", "run", container.name, check=False)
    assert r.returncode == 0, (r.stdout, r.stderr)


def test_sigterm_stops_promptly(container: Container) -> None:
    # podman stop sends SIGTERM and waits up to --time seconds before SIGKILL; a service that ignored SIGTERM
    # would end with 137 (killed), one that handled it exits 0.
    container.engine.run("podman", "stop", "--time", "30", container.name, timeout=60)
    state = container.state()
    assert not state["Running"], state
    assert state["ExitCode"] == 0, (state, container.logs()[-2000:])
