"""Any table of docs/ALGORITHM.md between '<!-- NAME:begin -->' and '<!-- NAME:end -->', as rows of cells."""

from __future__ import annotations

import re
from pathlib import Path

ALGORITHM_MD = Path(__file__).resolve().parents[2] / "docs" / "ALGORITHM.md"


def load_table(name: str, columns: int, path: Path = ALGORITHM_MD) -> list[list[str]]:
    """The body rows of table `name` (header and |---| line left out); each row must have `columns` cells."""
    text = path.read_text(encoding="utf-8")
    match = re.search(rf"<!-- {re.escape(name)}:begin -->(.*?)<!-- {re.escape(name)}:end -->", text, re.DOTALL)
    if match is None:
        raise ValueError(f"{path}: no table between the markers '<!-- {name}:begin -->' and '<!-- {name}:end -->'")
    lines = [line.strip() for line in match.group(1).splitlines() if line.strip().startswith("|")]
    rows = []
    for line in lines[1:]:  # the first is the header
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        if set("".join(cells)) <= set("-: "):
            continue
        if len(cells) != columns:
            raise ValueError(f"table {name}: a row without {columns} cells: {line}")
        rows.append(cells)
    return rows
