"""The imports between the modules of one package, read with ast (nothing is imported), and the cycles among them.

``graph(Path("bench/ppj_bench"))`` maps each module of the package (``ppj_bench.cli``, ``ppj_bench`` for its
``__init__``) to the modules of the same package it imports. Every import statement counts, at the top or inside a
function (a lazy import closes a cycle all the same when it runs), except those under ``if TYPE_CHECKING:``, which
never run. ``from pkg import name`` is an edge to ``pkg.name`` where that is a module, else to ``pkg``; relative
imports are resolved. Importing ``pkg.sub`` runs ``pkg/__init__.py`` first, but that is not counted as an edge to
``pkg`` (else every package whose ``__init__`` imports a submodule would be a cycle). ``cycles(graph)`` lists each
cycle once, as the modules along it with the first repeated last.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path


def modules(package_dir: Path) -> dict[str, Path]:
    """Dotted name -> file of every module in the package (subpackages included)."""
    package_dir = package_dir.resolve()
    root = package_dir.parent
    found: dict[str, Path] = {}
    for path in sorted(package_dir.rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(node: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    """The import statements under ``node``, skipping the bodies of ``if TYPE_CHECKING:``."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.Import | ast.ImportFrom):
            yield child
        elif isinstance(child, ast.If) and _is_type_checking(child.test):
            for other in child.orelse:
                yield from _imports(ast.Module(body=[other], type_ignores=[]))
        else:
            yield from _imports(child)


def _targets(statement: ast.Import | ast.ImportFrom, module: str, is_package: bool) -> Iterator[str]:
    """The dotted names ``statement`` in ``module`` may import (modules or attributes of them)."""
    if isinstance(statement, ast.Import):
        for alias in statement.names:
            yield alias.name
        return
    base = statement.module or ""
    if statement.level:
        anchor = module.split(".") if is_package else module.split(".")[:-1]
        anchor = anchor[: len(anchor) - (statement.level - 1)]
        base = ".".join([*anchor, base] if base else anchor)
    for alias in statement.names:
        yield f"{base}.{alias.name}"
        yield base


def graph(package_dir: Path) -> dict[str, set[str]]:
    """Module -> the modules of the same package it imports."""
    known = modules(package_dir)
    edges: dict[str, set[str]] = {name: set() for name in known}
    for name, path in known.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        is_package = path.name == "__init__.py"
        for statement in _imports(tree):
            names = list(_targets(statement, name, is_package))
            if isinstance(statement, ast.ImportFrom):
                # Pairs (base.name, base): the submodule where there is one, else the module the name lives in.
                for submodule, base in zip(names[::2], names[1::2], strict=True):
                    target = submodule if submodule in known else base
                    if target in known and target != name:
                        edges[name].add(target)
            else:
                for target in names:
                    if target in known and target != name:
                        edges[name].add(target)
    return edges


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Every elementary cycle's modules in order, the first repeated at the end, each cycle once."""
    found: list[list[str]] = []

    def walk(start: str, node: str, path: list[str]) -> None:
        for nxt in sorted(edges.get(node, ())):
            if nxt == start:
                found.append([*path, start])
            elif nxt not in path and nxt > start:  # each cycle from its smallest module only
                walk(start, nxt, [*path, nxt])

    for start in sorted(edges):
        walk(start, start, [start])
    return found
