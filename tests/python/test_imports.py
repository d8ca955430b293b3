"""The imports inside the bench package run one way: no module imports, directly or through others, one that
imports it back (tests/python/import_graph.py reads them with ast)."""

from __future__ import annotations

from pathlib import Path

from import_graph import cycles, graph

ROOT = Path(__file__).resolve().parents[2]


def test_the_helper_finds_cycles_lazy_ones_too(tmp_path: Path) -> None:
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("from pkg.a import run\n")
    (package / "a.py").write_text("from pkg import b\n\ndef run():\n    return b\n")
    (package / "b.py").write_text("def late():\n    from .c import x\n    return x\n")
    (package / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import a\nx = 1\n")
    (package / "d.py").write_text("import pkg.e\n")
    (package / "e.py").write_text("def f():\n    from . import d\n")
    edges = graph(package)
    assert edges == {
        "pkg": {"pkg.a"},
        "pkg.a": {"pkg.b"},
        "pkg.b": {"pkg.c"},
        "pkg.c": set(),
        "pkg.d": {"pkg.e"},
        "pkg.e": {"pkg.d"},
    }
    assert cycles(edges) == [["pkg.d", "pkg.e", "pkg.d"]]
    (package / "c.py").write_text("from pkg import a\nx = 1\n")
    assert cycles(graph(package)) == [["pkg.a", "pkg.b", "pkg.c", "pkg.a"], ["pkg.d", "pkg.e", "pkg.d"]]


def test_bench_package_has_no_import_cycle() -> None:
    edges = graph(ROOT / "bench" / "ppj_bench")
    assert "ppj_bench.cli" in edges and "ppj_bench.accuracy" in edges  # the package was read
    assert cycles(edges) == []
