"""The layout of the product (core/, bindings/, service/, bench/), checked over the whole tree:

- no source file over 600 lines (tests, Markdown, data and the benchmarks' results aside);
- no function over 80 lines: Python by its ast, C++ and GLSL by a scan of the function bodies (layout_scan.py);
- imports run one way: no cycle among the modules of ppj, ppj_service and ppj_bench; ppj imports neither package
  above it (`ppj serve` and `ppj bench` are entry points, found by name), ppj_service not ppj_bench; inside the
  service each module imports only those docs/ARCHITECTURE.md lists before it.
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import layout_scan as scan

# ---------------------------------------------------------------------------------------------
# Files and functions.


def test_no_product_file_is_over_600_lines() -> None:
    files = scan.product_files()
    assert len(files) > 80, "the scan sees the product's files"
    long = {str(p.relative_to(scan.ROOT)): n for p in files if (n := scan.line_count(p)) > scan.MAX_FILE_LINES}
    assert long == {}, f"files over {scan.MAX_FILE_LINES} lines: {long}"


def test_no_product_function_is_over_80_lines() -> None:
    found = [f for p in scan.product_files() for f in scan.functions(p)]
    assert len(found) > 900, "the scan sees the product's functions"
    long = [
        f"{f.path.relative_to(scan.ROOT)}:{f.first} {f.name} ({f.lines} lines)"
        for f in found
        if f.lines > scan.MAX_FUNCTION_LINES
    ]
    assert long == [], f"functions over {scan.MAX_FUNCTION_LINES} lines:\n" + "\n".join(long)


def test_the_file_scan_covers_every_kind_of_source() -> None:
    names = {str(p.relative_to(scan.ROOT)) for p in scan.product_files()}
    for expected in (
        "core/src/registry.cpp",
        "core/include/ppj/sample.hpp",
        "core/shaders/pj1.glsl",
        "core/shaders/ppj_generate.comp",
        "core/CMakeLists.txt",
        "bindings/src/module.cpp",
        "bindings/python/ppj/cli.py",
        "service/ppj_service/static/explorer.js",
        "service/ppj_service/openapi.yaml",
        "bench/core/main.cpp",
        "bench/ppj_bench/accuracy/driver.py",
    ):
        assert expected in names
    assert not any(n.endswith((".md", ".json", ".png")) or "/results/" in n for n in names)


def _c_functions(tmp_path: Path, text: str, suffix: str = ".cpp") -> dict[str, int]:
    path = tmp_path / f"sample{suffix}"
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return {f.name: f.lines for f in scan.c_functions(path)}


def test_the_cpp_scan_finds_a_long_function_and_no_false_one(tmp_path: Path) -> None:
    body = "\n".join(f"    total += {i};" for i in range(85))  # at the indentation of the dedented text
    source = """
        // a comment with braces { and a call f() {
        #define BLOCK(x) { x; } \\
            { more(); }
        namespace ppj {
        struct Shape {
            int a = 0;
            explicit Shape(int v) : a(v), b{v} { check(v); }
            int twice() const noexcept { return 2 * a; }
            int b;
        };
        template <typename T>
        auto long_one(T t) -> T {
            T total = t;
            const char* text = "if (x) { not code }";
            const char c = '{';
        BODY
            if constexpr (sizeof(T) > 4) {
                total += 1;
            }
            for (int i = 0; i < 2; ++i) {
                auto add = [&](int k) { total += k; };
                add(i);
            }
            return total;
        }
        }  // namespace ppj
        """
    found = _c_functions(tmp_path, textwrap.dedent(source).replace("BODY", body))
    assert found["long_one"] == 85 + 14  # from its template line to its closing brace
    assert found["Shape"] == 1 and found["twice"] == 1 and found["(lambda)"] == 1
    assert not {"if", "for", "constexpr", "BLOCK", "Shape::b"} & set(found), found
    assert len(found) == 4, found


def test_the_cpp_scan_reads_the_tree_as_it_is() -> None:
    by_file: dict[str, dict[str, int]] = {}
    for path in scan.product_files():
        if path.suffix in scan.C_FAMILY:
            by_file[str(path.relative_to(scan.ROOT))] = {f.name: f.lines for f in scan.c_functions(path)}
    assert "PYBIND11_MODULE" in by_file["bindings/src/module.cpp"]
    assert "Context::create_device" in by_file["core/src/vulkan/context.cpp"]
    assert "Context::Context" in by_file["core/src/vulkan/context.cpp"]  # a constructor with its initialisers
    assert "main" in by_file["bench/core/main.cpp"]
    assert "pj1_sample" in by_file["core/shaders/pj1.glsl"]
    # Every .cpp has functions; a header of declarations only may have none.
    assert all(by_file[name] for name in by_file if name.endswith(".cpp")), [n for n in by_file if not by_file[n]]


def test_the_python_scan_counts_a_function_from_its_def_to_its_end(tmp_path: Path) -> None:
    path = tmp_path / "sample.py"
    lines = "\n".join(f"    x += {i}" for i in range(90))
    path.write_text(f"def long_one(x):\n{lines}\n    return x\n\n\ndef short(y):\n    return y\n", encoding="utf-8")
    assert {f.name: f.lines for f in scan.python_functions(path)} == {"long_one": 92, "short": 2}


# ---------------------------------------------------------------------------------------------
# Imports.


def test_the_graph_sees_relative_absolute_and_function_level_imports() -> None:
    graph = scan.import_graph(scan.PACKAGES)
    assert {"ppj_service.state", "ppj_service.routes", "ppj_service.settings"} <= graph["ppj_service.app"]
    assert "ppj.integers" in graph["ppj_service.settings"]  # absolute, across the packages
    assert "ppj.integers" in graph["ppj.cli"]
    assert "ppj_service.app" in graph["ppj_service.server"]  # inside main()
    assert "ppj_bench.common" in graph["ppj_bench.accuracy.driver"]
    assert "ppj_bench.accuracy" in graph["ppj_bench.cli"]  # inside main()
    assert scan.find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert scan.find_cycle({"a": {"b"}, "b": set()}) is None


def test_no_import_cycle_among_the_package_modules() -> None:
    cycle = scan.find_cycle(scan.import_graph(scan.PACKAGES))
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_no_package_imports_one_above_it() -> None:
    graph = scan.import_graph(scan.PACKAGES)
    floors = list(scan.PACKAGES)  # ppj, then ppj_service, then ppj_bench
    up = []
    for module, targets in graph.items():
        floor = floors.index(module.partition(".")[0])
        up += [f"{module} -> {t}" for t in targets if floors.index(t.partition(".")[0]) > floor]
    assert up == [], "imports up the floors: " + ", ".join(sorted(up))
    assert any(t.startswith("ppj.") or t == "ppj" for t in graph["ppj_service.settings"])  # downward is fine


def test_the_service_imports_only_what_the_architecture_lists_before_it() -> None:
    floors = scan.service_floors()
    assert len(floors) >= 5 and "exchange" in floors[0] and "server" in floors[-1], floors
    order = [f"ppj_service.{m}" if m != "__init__" else "ppj_service" for floor in floors for m in floor]
    graph = scan.import_graph({"ppj_service": scan.PACKAGES["ppj_service"]})
    unplaced = sorted(set(graph) - set(order) - {"ppj_service.testing"})
    assert unplaced == [], f"service modules docs/ARCHITECTURE.md does not place on a floor: {unplaced}"
    assert graph["ppj_service.testing"] == set(), "testing.py imports none of the service's modules"
    wrong = [
        f"{module} -> {target}"
        for module in order
        for target in sorted(graph.get(module, ()))
        if target in order and order.index(target) >= order.index(module)
    ]
    assert wrong == [], "imports of a module listed at or after the importer: " + ", ".join(wrong)


@pytest.mark.parametrize("package", ["ppj_service", "ppj_bench"])
def test_the_bindings_name_the_packages_above_them_only_as_entry_points(package: str) -> None:
    # pyproject.toml's ppj.commands group names them; no module of ppj imports them.
    pyproject = (scan.ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert '[project.entry-points."ppj.commands"]' in pyproject
    assert f'"{package}:main"' in pyproject
    graph = scan.import_graph(scan.PACKAGES)
    assert not [m for m, targets in graph.items() if m.partition(".")[0] == "ppj" and package in targets]
