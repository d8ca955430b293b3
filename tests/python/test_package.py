"""The package as shipped: stubs that match the module, py.typed, lint-clean sources."""

from __future__ import annotations

import ast
import inspect
import pydoc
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
    assert public == {name for name in stubbed if not name.startswith("_")} | {"__version__"}
    assert stubbed <= set(dir(_core))  # private names too (_resolve, which the service calls), each a real one


def test_package_exports() -> None:
    assert set(ppj.__all__) == {
        "ALGORITHM",
        "ALGORITHMS",
        "BACKENDS",
        "DTYPES",
        "INDEX_SPACE",
        "MAX_DIMENSIONS",
        "MAX_SEED",
        "BackendUnavailableError",
        "__version__",
        "backends",
        "generate",
        "generate_frame",
        "generate_many",
        "shader_include_dir",
    }
    assert (PACKAGE / "py.typed").exists()
    for name in set(ppj.__all__) - {"shader_include_dir"}:
        assert getattr(ppj, name) is getattr(_core, name)
    assert ppj.shader_include_dir is _shaders.shader_include_dir


def test_the_cores_constants() -> None:
    assert ppj.INDEX_SPACE == 2**32 and ppj.MAX_SEED == 2**64 - 1
    assert ppj.DTYPES == ("float32", "float64", "uint32")
    assert ppj.MAX_DIMENSIONS == 64
    assert tuple(b["name"] for b in ppj.backends()) == ppj.BACKENDS
    for dtype in ppj.DTYPES:
        assert ppj.generate(1, ppj.MAX_SEED, offset=ppj.INDEX_SPACE - 1, dtype=dtype).dtype == dtype
    with pytest.raises(ValueError, match="offset"):
        ppj.generate(1, offset=ppj.INDEX_SPACE)
    with pytest.raises((ValueError, OverflowError), match="seed"):
        ppj.generate(1, ppj.MAX_SEED + 1)


def stub_signatures() -> dict[str, list[tuple[str, str, str | None]]]:
    """name -> [(parameter, kind, default source)] of each function in the stub."""
    tree = ast.parse((PACKAGE / "_core.pyi").read_text())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            a = node.args
            positional = [(p.arg, "POSITIONAL_OR_KEYWORD") for p in a.args]
            defaults = [None] * (len(a.args) - len(a.defaults)) + [ast.unparse(d) for d in a.defaults]
            rows = [(name, kind, d) for (name, kind), d in zip(positional, defaults, strict=True)]
            rows += [
                (p.arg, "KEYWORD_ONLY", None if d is None else ast.unparse(d))
                for p, d in zip(a.kwonlyargs, a.kw_defaults, strict=True)
            ]
            found[node.name] = rows
    return found


@pytest.mark.parametrize("name", ["generate", "generate_many", "generate_frame", "backends"])
def test_signatures_match_the_stub(name) -> None:
    signature = inspect.signature(getattr(ppj, name))
    got = [
        (p.name, p.kind.name, None if p.default is inspect.Parameter.empty else repr(p.default))
        for p in signature.parameters.values()
    ]
    expected = [(n, k, None if d is None else repr(ast.literal_eval(d))) for n, k, d in stub_signatures()[name]]
    assert got == expected


@pytest.mark.parametrize("name", ["generate", "generate_many", "generate_frame", "backends"])
def test_help_opens_with_the_signature(name) -> None:
    function = getattr(ppj, name)
    text = pydoc.render_doc(function, renderer=pydoc.plaintext)
    lines = text.splitlines()
    assert lines[0] == f"Python Library Documentation: built-in function {name} in module ppj"
    assert lines[2] == f"{name}{inspect.signature(function)}"  # nothing of the binding's internals
    assert "pybind11" not in text
    assert function.__module__ == "ppj"
    assert len(function.__doc__.splitlines()) > 5  # a docstring, not only a signature


def test_generate_docstring_names_the_rules() -> None:
    doc = ppj.generate.__doc__
    for phrase in ("keyword", "numpy.dtype()", "'f4'", "first vulkan call", "shader cache"):
        assert phrase in doc


@pytest.mark.parametrize("command", [["check"], ["format", "--check"]])
def test_ruff_clean(command) -> None:
    ruff = Path(sys.executable).with_name("ruff")
    ruff_path = str(ruff) if ruff.exists() else shutil.which("ruff")
    assert ruff_path, "ruff is not installed (it is in the dev extra)"
    result = subprocess.run([ruff_path, *command, *OWN_SOURCES], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr


def _readme_section(title: str) -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index(f"\n## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end != -1 else None]


def test_readme_python_example_runs(clean_env) -> None:
    section = _readme_section("Use it")
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    assert len(code.strip().splitlines()) <= 12
    result = subprocess.run([sys.executable, "-c", code], env=clean_env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    mean, names = result.stdout.splitlines()
    assert abs(float(mean) - 0.25) < 0.01
    assert "cpu" in names


def test_readme_picture_is_made_by_ppj_plot() -> None:
    from PIL import Image

    section = _readme_section("Use it")
    assert "](docs/images/progression.png)" in section
    assert "`ppj plot 256 --seed 7 --levels --grid 4 --size 640 -o progression.png`" in section
    with Image.open(ROOT / "docs" / "images" / "progression.png") as image:
        assert image.size == (640, 640)
        assert image.text["Title"] == "pj-1, seed 7, count 256, offset 0, grid 16x16"
        assert image.text["Software"] == "ppj plot"
