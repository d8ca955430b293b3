"""What machine the benchmark ran on, and a file-name label for it that does not depend on the host name."""

from __future__ import annotations

import datetime
import os
import platform
import re
import shutil
import subprocess
from typing import Any

# Backend "cpu"'s device is the core's ppj::cpu_model() and then " (N threads, kernels)".
_CPU_DEVICE_SUFFIX = re.compile(r" \(\d+ threads?, [^()]*\)$")


def cpu_model(backends: list[dict[str, Any]]) -> str:
    """The processor's model name as the core reads it (ppj::cpu_model()), from backend "cpu"'s device in
    ``ppj.backends()``; the core's own "unknown CPU" where there is no such entry (ppj not importable)."""
    for backend in backends:
        if backend.get("name") == "cpu" and backend.get("device"):
            return _CPU_DEVICE_SUFFIX.sub("", str(backend["device"]))
    return "unknown CPU"


def _run(command: list[str], timeout: float = 20.0) -> str:
    if shutil.which(command[0]) is None:
        return ""
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return done.stdout if done.returncode == 0 else ""


def vulkan_summary() -> list[dict[str, str]]:
    """Devices from ``vulkaninfo --summary``: deviceName, deviceType, driverName, driverInfo, apiVersion."""
    text = _run(["vulkaninfo", "--summary"])
    devices: list[dict[str, str]] = []
    current: dict[str, str] | None = None
    for line in text.splitlines():
        if re.match(r"^GPU\d+:", line.strip()):
            current = {}
            devices.append(current)
            continue
        match = re.match(r"^\s*(\w+)\s*=\s*(.*)$", line)
        if current is not None and match:
            key, value = match.groups()
            if key in ("deviceName", "deviceType", "driverName", "driverInfo", "apiVersion", "driverVersion"):
                current[key] = value.strip()
    return devices


def nvidia_smi() -> str:
    return _run(["nvidia-smi", "--query-gpu=name,driver_version,memory.total", "--format=csv,noheader"]).strip()


def package_version(name: str) -> str | None:
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover
        return None
    try:
        return version(name)
    except PackageNotFoundError:
        return None


def describe(ppj_module: Any | None) -> dict[str, Any]:
    backends: list[dict[str, Any]] = []
    backends_error = None
    if ppj_module is not None:
        try:
            backends = [dict(b) for b in ppj_module.backends()]
        except Exception as error:  # a broken driver must not stop the benchmark
            backends_error = str(error)
    info: dict[str, Any] = {
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "cpu": cpu_model(backends),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "os": platform.platform(),
        "numpy": package_version("numpy"),
        "scipy": package_version("scipy"),
        "ppj": getattr(ppj_module, "__version__", None),
        "vulkan_devices": vulkan_summary(),
        "nvidia_smi": nvidia_smi() or None,
        # numpy's random() uses no BLAS; the variable is recorded because it is set on some machines.
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
    }
    if ppj_module is not None:
        if backends_error is None:
            info["ppj_backends"] = backends
        else:
            info["ppj_backends_error"] = backends_error
    return info


def sanitise(text: str) -> str:
    """A file-name-safe lower-case form: trademarks and the clock suffix dropped, runs of other characters -> '-'."""
    text = re.sub(r"\((R|TM)\)", "", text, flags=re.IGNORECASE)
    text = re.sub(r"@.*$", "", text)
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def label(info: dict[str, Any]) -> str:
    """e.g. intel-xeon-processor-2cpu, or ...-nvidia-geforce-rtx-4090 where a GPU Vulkan device is present."""
    parts = [sanitise(str(info.get("cpu", "cpu"))), f"{info.get('cpu_count') or 0}cpu"]
    for device in info.get("vulkan_devices", []):
        if "CPU" not in device.get("deviceType", "CPU"):
            parts.append(sanitise(device.get("deviceName", "gpu")))
            break
    return "-".join(p for p in parts if p)[:80]
