"""Process-level behaviour, each in a fresh interpreter: no Vulkan driver, lazy device, import."""

from __future__ import annotations

import subprocess
import sys
import textwrap

from ppj_test_support import vulkan_built


def run_python(code: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], env=env, capture_output=True, text=True, timeout=120
    )


def test_no_vulkan_driver(clean_env) -> None:
    """A named vulkan backend fails cleanly; auto (any size) and the CPU backends still work."""
    env = {**clean_env, "VK_ICD_FILENAMES": "/nonexistent", "VK_DRIVER_FILES": "/nonexistent"}
    result = run_python(
        """
        import numpy as np
        import ppj
        for call in (lambda: ppj.generate(16, backend="vulkan"),
                     lambda: ppj.generate_many(16, [1, 2], backend="vulkan"),
                     lambda: ppj.generate(0, backend="vulkan")):
            try:
                call()
            except ppj.BackendUnavailableError as e:
                assert isinstance(e, RuntimeError)
                assert str(e).startswith("backend 'vulkan' is not available: "), str(e)
            else:
                raise AssertionError("no BackendUnavailableError")
        for count in (16, 1 << 20):
            a = ppj.generate(count, 3, dtype="uint32")
            b = ppj.generate(count, 3, dtype="uint32", backend="cpu-reference")
            assert np.array_equal(a, b)
        info = {b["name"]: b for b in ppj.backends()}
        assert not info["vulkan"]["available"] and info["vulkan"]["device"] is None
        assert info["auto"]["available"] and info["cpu"]["available"]
        print("ok")
        """,
        env,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"


def _loaded(libraries: str) -> str:
    return f"any(name in line for line in open('/proc/self/maps') for name in {libraries!r})"


def test_import_does_not_open_vulkan(clean_env) -> None:
    """The Vulkan driver (its ICD library) is loaded on first use, not by import or small requests."""
    drivers = ("libvulkan_lvp", "libvulkan_radeon", "libvulkan_intel", "libvulkan_nouveau", "libnvidia")
    result = run_python(
        f"""
        import ppj
        assert not {_loaded(drivers)}, "import ppj loaded a Vulkan driver"
        ppj.generate(1024)
        ppj.generate(1000, backend="cpu")
        assert not {_loaded(drivers)}, "a small CPU request loaded a Vulkan driver"
        info = {{b["name"]: b for b in ppj.backends()}}
        print(info["vulkan"]["available"], {_loaded(drivers)})
        """,
        clean_env,
    )
    assert result.returncode == 0, result.stderr
    available, driver_loaded = result.stdout.split()
    if vulkan_built():
        assert available == "True"
        assert driver_loaded == "True"  # backends() did open it, so the check above can see a driver


def test_import_does_not_import_heavy_modules(clean_env) -> None:
    result = run_python(
        """
        import sys
        import ppj
        heavy = [m for m in ("matplotlib", "scipy", "ppj.cli", "ppj_service", "ppj_bench") if m in sys.modules]
        print(heavy)
        """,
        clean_env,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def test_unusable_tuning_settings_warn_and_keep_defaults(clean_env) -> None:
    """PPJ_CPU_THREADS / PPJ_CPU_ISA / PPJ_AUTO_GPU_MIN_SAMPLES that cannot be used: a warning, same bits."""
    env = {**clean_env, "PPJ_CPU_THREADS": "abc", "PPJ_CPU_ISA": "sse9", "PPJ_AUTO_GPU_MIN_SAMPLES": "-5"}
    result = run_python(
        """
        import numpy as np
        import ppj
        a = ppj.generate(1 << 20, 9, dtype="uint32", backend="auto")
        b = ppj.generate(1 << 20, 9, dtype="uint32", backend="cpu-reference")
        assert np.array_equal(a, b)
        print("ok")
        """,
        env,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "ok"
    for name in ("PPJ_CPU_THREADS=abc", "PPJ_CPU_ISA=sse9", "PPJ_AUTO_GPU_MIN_SAMPLES=-5"):
        assert f"ppj: ignoring {name} (allowed: " in result.stderr, result.stderr
