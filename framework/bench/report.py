"""Writing the benchmark's files: CSV tables and the Markdown report."""
from __future__ import annotations

import csv
from pathlib import Path

from .measure import CSV_FIELDS, Row
from .scaling import Series


def write_rows(path: Path, rows: list[Row]) -> Path:
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for row in rows:
            writer.writerow(row.as_csv())
    return path


def write_dicts(path: Path, rows) -> Path:
    rows = list(rows)
    with open(path, "w", newline="", encoding="utf-8") as f:
        if rows:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return path


def scaling_dicts(series: list[Series]):
    for s in series:
        for work, t, q in zip(s.work, s.times, s.queries):
            yield {"series": s.label, "axis": s.axis, "work": work, "time_ms": t, "query_ms": q}


def read_rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def write_markdown(path: Path, sections: list[tuple[str, list[str]]], header: list[str]) -> Path:
    lines = list(header)
    for title, body in sections:
        lines += ["", f"## {title}", "", *body]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
