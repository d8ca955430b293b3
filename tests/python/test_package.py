"""The package as shipped: stubs that match the module, py.typed, lint-clean sources."""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import ppj
from ppj import _core, _shaders

PACKAGE = Path(ppj.__file__).resolve().parent
ROOT = Path(__file__).resolve().parents[2]
OWN_SOURCES = ["bindings/python", "bindings/tools", "tests/python"]


def stub_names() -> set[str]:
    tree = ast.parse((PACKAGE / "_core.pyi").read_text())
    names = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names


def test_stubs_match_the_module() -> None:
    public = {name for name in dir(_core) if not name.startswith("_")} | {"__version__"}
    stubbed = stub_names() - {"BackendInfo"}  # a TypedDict for the stub only
    assert public == stubbed


def test_package_exports() -> None:
    assert set(ppj.__all__) == {
        "ALGORITHM",
        "BackendUnavailableError",
        "__version__",
        "backends",
        "generate",
        "generate_many",
        "shader_include_dir",
    }
    assert (PACKAGE / "py.typed").exists()
    for name in set(ppj.__all__) - {"shader_include_dir"}:
        assert getattr(ppj, name) is getattr(_core, name)
    assert ppj.shader_include_dir is _shaders.shader_include_dir


@pytest.mark.parametrize("command", [["check"], ["format", "--check"]])
def test_ruff_clean(command) -> None:
    ruff = Path(sys.executable).with_name("ruff")
    ruff_path = str(ruff) if ruff.exists() else shutil.which("ruff")
    assert ruff_path, "ruff is not installed (it is in the dev extra)"
    result = subprocess.run([ruff_path, *command, *OWN_SOURCES], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
