"""Shared fixtures of the Python tests: the test vectors, the backends, the command line."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest
from ppj_test_support import CONCRETE_BACKENDS, Vector, load_vectors, vulkan_built, vulkan_info


@pytest.fixture(scope="session")
def vectors() -> list[Vector]:
    found = load_vectors()
    assert len(found) >= 50, "the vectors table looks truncated"
    return found


@pytest.fixture(scope="session")
def available_backends() -> list[str]:
    """The concrete backends to compare. Vulkan is required wherever the build has it (lavapipe here)."""
    names = ["cpu-reference", "cpu"]
    if vulkan_built():
        info = vulkan_info()
        assert info["available"], f"the Vulkan backend is built but cannot run: {info['reason']}"
        names.append("vulkan")
    return names


@pytest.fixture(params=CONCRETE_BACKENDS)
def backend(request: pytest.FixtureRequest) -> str:
    """Each concrete backend in turn (vulkan skipped only in a build without it)."""
    name = request.param
    if name == "vulkan" and not vulkan_built():
        pytest.skip("this build of ppj has no Vulkan backend")
    if name == "vulkan":
        info = vulkan_info()
        assert info["available"], f"the Vulkan backend is built but cannot run: {info['reason']}"
    return name


@pytest.fixture(scope="session")
def ppj_command() -> str:
    """The installed `ppj` console script beside this interpreter (.venv/bin/ppj under make)."""
    candidate = Path(sys.executable).with_name("ppj")
    if candidate.exists():
        return str(candidate)
    found = shutil.which("ppj")
    assert found, "the ppj console script is not installed"
    return found


@pytest.fixture
def clean_env() -> dict[str, str]:
    """The environment for subprocesses, with the headless Vulkan loader quiet."""
    env = dict(os.environ)
    env.setdefault("XDG_RUNTIME_DIR", "/tmp")
    return env
