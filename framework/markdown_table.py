"""Markdown tables (GitHub's pipe tables) as lines of text: a header, its separator, the rows.

    table(["preset", "ms"], [["sunset", "2.10"]], align="<>")
    -> ["| preset | ms |", "|---|---:|", "| sunset | 2.10 |"]

Cells are written as given (str() of each), a pipe inside one escaped so that it stays in its
cell; an empty cell is written as a single space. `align` holds one character per column:
"<" left (the default, written without a colon), ">" right, "^" centred. A writer that prints
its rows while they are measured prints head() first, then row() for each.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence

SEPARATORS = {"<": "---", ">": "---:", "^": ":---:"}


def row(cells: Iterable[object]) -> str:
    """One line of the table: `| a | b |`."""
    texts = (str(cell).replace("|", r"\|") for cell in cells)
    return "|" + "|".join(f" {text} " if text else " " for text in texts) + "|"


def head(header: Sequence[object], align: str = "") -> list[str]:
    """The header line and the separator line under it."""
    align = align or "<" * len(header)
    if len(align) != len(header) or set(align) - set(SEPARATORS):
        raise ValueError(f"align {align!r}: one of {''.join(SEPARATORS)} for each of {len(header)} columns")
    return [row(header), "|" + "|".join(SEPARATORS[a] for a in align) + "|"]


def table(header: Sequence[object], rows: Iterable[Sequence[object]], align: str = "") -> list[str]:
    """The whole table, every row as wide as the header."""
    lines = head(header, align)
    for cells in rows:
        if len(cells) != len(header):
            raise ValueError(f"row {list(cells)!r}: {len(cells)} cells under a header of {len(header)}")
        lines.append(row(cells))
    return lines

