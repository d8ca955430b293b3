"""The layout of the Python packages: imports run one way (no cycle among the modules of ppj, ppj_service and
ppj_bench), and no file of the service is over 600 lines.

Every import statement counts, wherever it is: at the top, inside a function, or under `if TYPE_CHECKING:` (a cycle
hidden there is still two modules that each need the other to be read).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = {
    "ppj": ROOT / "bindings" / "python" / "ppj",
    "ppj_service": ROOT / "service" / "ppj_service",
    "ppj_bench": ROOT / "bench" / "ppj_bench",
}
MAX_LINES = 600


def package_modules(packages: dict[str, Path]) -> dict[str, Path]:
    """Module name -> source file, for every .py file of the packages (a package's own name for its __init__)."""
    found = {}
    for package, folder in packages.items():
        for path in sorted(folder.rglob("*.py")):
            parts = [package, *path.relative_to(folder).with_suffix("").parts]
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = path
    return found


def imported(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of `known` that the module `name` (file `path`) imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()

    def add(target: str) -> None:
        while target and target not in known:  # `import a.b.c` of a name inside a module: that module
            target = target.rpartition(".")[0]
        if target and target != name:
            out.add(target)

    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            for alias in node.names:
                full = f"{base}.{alias.name}"
                add(full if full in known else base)
    return out


def import_graph(packages: dict[str, Path]) -> dict[str, set[str]]:
    modules = package_modules(packages)
    known = set(modules)
    return {name: imported(name, path, known) for name, path in modules.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as [a, b, ..., a], or None."""
    state: dict[str, int] = {}  # 1: on the path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state and (cycle := visit(nxt)) is not None:
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)) is not None:
            return cycle
    return None


def test_the_graph_sees_relative_absolute_and_function_level_imports() -> None:
    graph = import_graph(PACKAGES)
    assert {"ppj_service.state", "ppj_service.routes", "ppj_service.settings"} <= graph["ppj_service.app"]
    assert "ppj.integers" in graph["ppj_service.settings"]  # absolute, across the packages
    assert "ppj.integers" in graph["ppj.cli"]
    assert "ppj_service.app" in graph["ppj_service.server"]  # inside main()
    assert "ppj_bench.common" in graph["ppj_bench.accuracy"]
    assert "ppj_bench.accuracy" in graph["ppj_bench.cli"]  # inside main()
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle_among_the_package_modules() -> None:
    cycle = find_cycle(import_graph(PACKAGES))
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_no_service_file_is_over_600_lines() -> None:
    long = {
        str(path.relative_to(ROOT)): n
        for path in sorted((ROOT / "service").rglob("*"))
        if path.is_file() and "__pycache__" not in path.parts and (n := len(path.read_bytes().splitlines())) > MAX_LINES
    }
    assert long == {}, long
