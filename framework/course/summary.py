"""The staff's summary of a class: how the scores spread on each assignment, and which tests
fail most often (what to explain again in the next lecture).

Read from the per-student grade.json files that class_grading.py writes; written as Markdown
(summary.md, also printed) and CSV (summary_assignments.csv, summary_failing_tests.csv).
"""
from __future__ import annotations

import csv
import statistics
from dataclasses import dataclass
from pathlib import Path

BINS = 10
TOP_FAILING = 15


@dataclass
class AssignmentStats:
    assignment: str
    title: str
    max_score: float
    scores: list[float]

    @property
    def histogram(self) -> list[int]:
        """Students per tenth of the maximum (the last bin holds full marks)."""
        counts = [0] * BINS
        for score in self.scores:
            share = score / self.max_score if self.max_score else 0.0
            counts[min(int(share * BINS), BINS - 1)] += 1
        return counts

    def row(self) -> dict:
        s = self.scores
        return {"assignment": self.assignment, "students": len(s), "max": self.max_score,
                "mean": round(statistics.fmean(s), 2) if s else "", "median": statistics.median(s) if s else "",
                "min": min(s) if s else "", "max_scored": max(s) if s else "",
                "stdev": round(statistics.pstdev(s), 2) if s else "",
                "full_marks": sum(1 for v in s if v >= self.max_score), "zero": sum(1 for v in s if v <= 0),
                **{f"{10 * i}-{10 * (i + 1)}%": n for i, n in enumerate(self.histogram)}}


@dataclass
class FailingTest:
    assignment: str
    test: str
    failed: int
    students: int
    points_lost: float          # summed over the students who failed it

    def row(self) -> dict:
        return {"assignment": self.assignment, "test": self.test, "failed": self.failed,
                "students": self.students, "share": round(self.failed / self.students, 3) if self.students else "",
                "mean_points_lost": round(self.points_lost / self.failed, 2) if self.failed else 0.0}


def summarise(grades: list[dict]) -> tuple[list[AssignmentStats], list[FailingTest], list[tuple[str, str]]]:
    """From grade.json records: per-assignment statistics of the graded students, failing
    tests by how many students failed them, and the (student, why) that could not be graded."""
    stats: dict[str, AssignmentStats] = {}
    failing: dict[tuple[str, str], FailingTest] = {}
    ungraded = []
    graded = [g for g in grades if g.get("status") == "graded"]
    for g in grades:
        if g.get("status") != "graded":
            ungraded.append((g.get("student", "?"), g.get("failure", "")))
    for g in graded:
        for a in g["assignments"]:
            entry = stats.setdefault(a["assignment"], AssignmentStats(a["assignment"], a["title"], a["max_score"], []))
            entry.scores.append(a["score"])
            for t in a["tests"]:
                key = (a["assignment"], t["name"])
                test = failing.setdefault(key, FailingTest(a["assignment"], t["name"], 0, 0, 0.0))
                test.students += 1
                if t["status"] != "passed":
                    test.failed += 1
                    test.points_lost += t["max_score"] - t["score"]
    ranked = sorted((t for t in failing.values() if t.failed), key=lambda t: (-t.failed, -t.points_lost, t.test))
    return list(stats.values()), ranked, ungraded


def _bar(count: int, most: int, width: int = 20) -> str:
    return "#" * (round(width * count / most) if most else 0)


def markdown(stats: list[AssignmentStats], failing: list[FailingTest], ungraded: list[tuple[str, str]],
             students: int) -> str:
    lines = ["# Class summary", "",
             f"{students} submissions: {students - len(ungraded)} graded, {len(ungraded)} could not be graded.", "",
             "## Scores per assignment", "",
             "| assignment | students | mean | median | min | max | full marks | zero |",
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for s in stats:
        r = s.row()
        lines.append(f"| {s.assignment} | {r['students']} | {r['mean']} / {s.max_score:g} | {r['median']} | "
                     f"{r['min']} | {r['max_scored']} | {r['full_marks']} | {r['zero']} |")
    for s in stats:
        hist = s.histogram
        most = max(hist) if hist else 0
        lines += ["", f"### {s.assignment}: {s.title}", "", "```"]
        for i, n in enumerate(hist):
            label = f"{10 * i:3d}-{10 * (i + 1):3d}%" if i < BINS - 1 else " 90-100%"
            lines.append(f"{label} {n:4d} {_bar(n, most)}")
        lines.append("```")
    lines += ["", f"## Most common failing tests (top {TOP_FAILING})", "",
              "| assignment | test | students failing | share | mean points lost |", "|---|---|---:|---:|---:|"]
    for t in failing[:TOP_FAILING]:
        r = t.row()
        lines.append(f"| {t.assignment} | {t.test} | {t.failed} of {t.students} | {r['share']:.0%} | "
                     f"{r['mean_points_lost']} |")
    if ungraded:
        lines += ["", "## Not graded", ""] + [f"- {student}: {why}" for student, why in ungraded]
    return "\n".join(lines) + "\n"


def write_summary(grades: list[dict], out: Path) -> str:
    """Write summary.md and the two CSV files into `out`; return the Markdown."""
    stats, failing, ungraded = summarise(grades)
    text = markdown(stats, failing, ungraded, len(grades))
    (out / "summary.md").write_text(text, encoding="utf-8")
    for name, rows in (("summary_assignments.csv", [s.row() for s in stats]),
                       ("summary_failing_tests.csv", [t.row() for t in failing])):
        with open(out / name, "w", newline="", encoding="utf-8") as file:
            if rows:
                writer = csv.DictWriter(file, fieldnames=list(rows[0]))
                writer.writeheader()
                writer.writerows(rows)
    return text
