"""The scans of the layout test: the product's files, their lengths, the functions of its Python, C++ and GLSL
sources, and the imports among the Python packages' modules.

C++ and GLSL sources are scanned as text, clang-formatted or not: comments, strings, character literals and
preprocessor lines are blanked first, then every brace is matched, and a block is a function when the text before its
brace (back to the previous `;`, `{` or `}`) ends in a parameter list - `name(...)` with optional qualifiers, a
trailing return type or a constructor's initialiser list after it - and is not a control statement (`if (...) {`,
`for`, `while`, `switch`, `catch`, `if constexpr`). A function's length is from the line of its name to the line of its
closing brace; a function inside another function (a lambda, a local class's method) counts as part of the outer one,
and is checked on its own as well.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# The Python packages, from the lowest floor up: a package imports none above it.
PACKAGES = {
    "ppj": ROOT / "bindings" / "python" / "ppj",
    "ppj_service": ROOT / "service" / "ppj_service",
    "ppj_bench": ROOT / "bench" / "ppj_bench",
}
# The product: the core, the bindings, the service and the benchmarks. Tests, Markdown and data are aside.
PRODUCT = ("core", "bindings", "service", "bench")
MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 80
# Not source: prose, data, images, the results the benchmarks wrote, build and cache folders.
NOT_SOURCE_SUFFIXES = {".md", ".json", ".csv", ".png", ".svg", ".typed", ".txt", ".pyc"}
NOT_SOURCE_FOLDERS = {"results", "__pycache__", "build", ".venv", ".mypy_cache", ".ruff_cache", ".pytest_cache"}
# The sources whose functions are scanned: Python (ast) and the C family (C++ and GLSL, by braces). The explorer's
# JavaScript is one module-wide closure and is held to the file rule only.
C_FAMILY = {".cpp", ".hpp", ".h", ".c", ".cc", ".glsl", ".comp"}
CONTROL = {"if", "for", "while", "switch", "catch", "return", "sizeof", "alignof", "alignas", "decltype", "constexpr"}


def product_files(root: Path = ROOT) -> list[Path]:
    """Every source file of the product (CMake, shell, YAML, HTML and CSS included; data and prose left out)."""
    found = []
    for top in PRODUCT:
        for path in sorted((root / top).rglob("*")):
            parts = set(path.relative_to(root).parts)
            aside = parts & NOT_SOURCE_FOLDERS or any(p.endswith(".egg-info") for p in parts)
            if path.is_file() and not aside and path.suffix not in NOT_SOURCE_SUFFIXES:
                found.append(path)
    found += [p for top in PRODUCT for p in sorted((root / top).rglob("CMakeLists.txt"))]  # .txt, but source
    return sorted(set(found))


def line_count(path: Path) -> int:
    return len(path.read_bytes().splitlines())


@dataclass(frozen=True)
class Function:
    path: Path
    name: str
    first: int  # 1-based line of the name (or the def)
    last: int  # 1-based line of the closing brace (or the body's end)

    @property
    def lines(self) -> int:
        return self.last - self.first + 1


def python_functions(path: Path) -> Iterator[Function]:
    """Every def and async def of a Python file, nested ones too (a nested one counts inside its outer one)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            yield Function(path, node.name, node.lineno, node.end_lineno or node.lineno)


_STRIP = re.compile(r"""//[^\n]*|/\*.*?\*/|R"([^(\s]*)\(.*?\)\1"|"(?:\\.|[^"\\\n])*"|'(?:\\.|[^'\\\n])*'""", re.DOTALL)


def blank(text: str) -> str:
    """The text with comments, strings, character literals and preprocessor lines as spaces (newlines kept)."""

    def spaces(match: re.Match[str]) -> str:
        token = match.group(0)
        if re.fullmatch(r"'[0-9a-fA-F]*'", token):
            return token  # a digit separator (1'000) or a plain character: no brace in it either way
        return re.sub(r"[^\n]", " ", token)

    blanked = _STRIP.sub(spaces, text)
    # Preprocessor lines, with their continuation lines: a macro's braces are not a function's.
    return re.sub(r"(?m)^[ \t]*#(?:[^\n]*\\\n)*[^\n]*", lambda m: re.sub(r"[^\n]", " ", m.group(0)), blanked)


_QUALIFIERS = r"(?:\s*(?:const|noexcept(?:\s*\([^()]*\))?|override|final|mutable|volatile|&&?|throw\s*\(\s*\)))*"
_TRAILING = r"\s*->\s*[\w:<>,\s*&]+$"


def _is_function_header(header: str) -> str | None:
    """The function's name when the text before a `{` opens a function body, else None."""
    text = " ".join(header.split())
    if not text:
        return None
    # A constructor's initialiser list: cut at the ') :' that starts it.
    init = re.search(r"\)" + _QUALIFIERS + r"\s*:(?!:)", text)
    if init:
        text = text[: init.start() + 1]
    text = re.sub(_TRAILING, "", text).strip()
    text = re.sub(_QUALIFIERS + r"$", "", text).strip()
    if not text.endswith(")"):
        return None
    depth = 0
    for i in range(len(text) - 1, -1, -1):  # the '(' that matches the last ')'
        depth += {")": 1, "(": -1}.get(text[i], 0)
        if depth == 0:
            before = text[:i].rstrip()
            break
    else:
        return None
    word = re.search(r"(operator\s*[^\s\w]+|[~\w:]+|\])\s*(?:<[^;{}()]*>)?$", before)
    if not word:
        return None
    name = word.group(1)
    last = name.rpartition("::")[2]
    if last in CONTROL or name in ("else", "do", "try"):
        return None
    if name == "]":
        return "(lambda)"
    if before.endswith("=") or re.search(r"(?:^|\s)(?:return|=)\s*[\w:]+$", before):
        return None  # `x = T(...) {` is not C++; `return f(...) {` neither: not a definition
    return name


def c_functions(path: Path) -> Iterator[Function]:
    """The function bodies of a C++ or GLSL file, by brace matching over the blanked text."""
    text = blank(path.read_text(encoding="utf-8"))
    stack: list[tuple[int, str | None]] = []  # (offset of '{', function name or None)
    header_start = 0
    for i, ch in enumerate(text):
        if ch == "{":
            name = _is_function_header(text[header_start:i])
            if name is not None:
                header = text[header_start:i]
                stack.append((text.count("\n", 0, header_start + len(header) - len(header.lstrip())), name))
            else:
                stack.append((-1, None))
            header_start = i + 1
        elif ch == "}":
            if stack:
                first, name = stack.pop()
                if name is not None:
                    yield Function(path, name, first + 1, text.count("\n", 0, i) + 1)
            header_start = i + 1
        elif ch == ";":
            header_start = i + 1


def functions(path: Path) -> Iterator[Function]:
    if path.suffix in (".py", ".pyi"):
        yield from python_functions(path)
    elif path.suffix in C_FAMILY:
        yield from c_functions(path)


# ---------------------------------------------------------------------------------------------
# Imports. Every import statement counts, wherever it is: at the top, inside a function, or under
# `if TYPE_CHECKING:` (a cycle hidden there is still two modules that each need the other to be read).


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


def service_floors(architecture: Path = ROOT / "docs" / "ARCHITECTURE.md") -> list[list[str]]:
    """The service's modules in the order docs/ARCHITECTURE.md lists them under "Inside the service": one list per
    numbered line, each module's name as it is written there (`exchange.py` -> `exchange`)."""
    text = architecture.read_text(encoding="utf-8")
    start = text.index("### Inside the service")
    ends = [i for i in (text.find("\n## ", start), text.find("\n### ", start + 1)) if i != -1]
    block = text[start : min(ends)]
    floors: list[list[str]] = []
    seen: set[str] = set()  # a module's first mention places it; a later one (in a description) does not
    for line in block.splitlines():
        numbered = re.match(r"^(\d+)\. ", line)
        if numbered:
            floors.append([])
        elif not line.startswith("   "):
            continue  # a paragraph after the list, not a continuation of a numbered line
        if floors:
            for module in re.findall(r"`(\w+)\.py`", line):
                if module not in seen:
                    seen.add(module)
                    floors[-1].append(module)
    return floors
