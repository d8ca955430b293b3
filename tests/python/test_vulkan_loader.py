"""The Vulkan loader is opened at run time: a process where it cannot be opened (PPJ_VULKAN_LOADER names a library
that is not there, as libvulkan.so.1 is missing where no loader is installed) imports ppj, generates on the CPU, and
says why vulkan is unavailable: in ppj.backends(), in the error of backend="vulkan", and in `ppj info`."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from ppj_test_support import vulkan_built

pytestmark = pytest.mark.skipif(not vulkan_built(), reason="this build of ppj has no Vulkan backend")

ABSENT = "libppj-absent-loader.so.1"


def run(code: str, loader: str) -> dict:
    env = dict(os.environ, PPJ_VULKAN_LOADER=loader)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_without_the_loader_the_cpu_serves_and_vulkan_says_why() -> None:
    code = (
        "import json, ppj\n"
        "try:\n    ppj.generate(16, 7, backend='vulkan'); error = None\n"
        "except ppj.BackendUnavailableError as e:\n    error = str(e)\n"
        "same = bool((ppj.generate(4096, 7) == ppj.generate(4096, 7, backend='cpu-reference')).all())\n"
        "print(json.dumps({'backends': ppj.backends(), 'error': error, 'same': same}))\n"
    )
    doc = run(code, ABSENT)
    found = {b["name"]: b for b in doc["backends"]}
    assert not found["vulkan"]["available"]
    assert f"{ABSENT} not found" in found["vulkan"]["reason"] and "libvulkan1" in found["vulkan"]["reason"], found
    assert found["cpu"]["available"] and found["auto"]["available"], found
    assert doc["error"] is not None and f"{ABSENT} not found" in doc["error"], doc["error"]
    assert doc["same"]


def test_a_library_that_is_no_loader_is_named() -> None:
    doc = run("import json, ppj; print(json.dumps(ppj.backends()))", "libm.so.6")
    vulkan = next(b for b in doc if b["name"] == "vulkan")
    assert not vulkan["available"] and "libm.so.6 has no vkGetInstanceProcAddr" in vulkan["reason"], vulkan


def test_ppj_info_prints_the_reason() -> None:
    exe = Path(sys.executable).parent / "ppj"
    env = dict(os.environ, PPJ_VULKAN_LOADER=ABSENT)
    out = subprocess.run([str(exe), "info"], capture_output=True, text=True, env=env, timeout=120, check=True)
    assert f"{ABSENT} not found" in out.stdout, out.stdout
