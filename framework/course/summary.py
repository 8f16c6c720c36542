"""The staff's summary of a class: how the scores spread on each assignment, and which tests
fail most often (what to explain again in the next lecture).

Read from the per-student grade.json files that class_grading.py writes; written as Markdown
(summary.md, also printed), HTML (summary.html: each student's total, blocked points and
problems, linked to their report) and CSV (summary_assignments.csv, summary_failing_tests.csv).
"""
from __future__ import annotations

import csv
import statistics
from dataclasses import dataclass
from pathlib import Path

from ..markdown_table import table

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
    blocked: int = 0            # students for whom another assignment blocked it (not failures)

    def row(self) -> dict:
        return {"assignment": self.assignment, "test": self.test, "failed": self.failed,
                "students": self.students, "share": round(self.failed / self.students, 3) if self.students else "",
                "mean_points_lost": round(self.points_lost / self.failed, 2) if self.failed else 0.0,
                "blocked": self.blocked}


def student_problems(grade: dict) -> list[str]:
    """What went wrong for one student (the problems class.csv lists)."""
    from .class_grading import assignment_problems
    found = [grade["failure"]] if grade.get("failure") else []
    for a in grade.get("assignments", []):
        found += [f"{a['assignment']}: {p}" for p in assignment_problems(a)]
    return found


def attempted(entry: dict) -> bool:
    """Whether a grade.json entry is a real attempt at its assignment: not the untouched stub
    and not a file missing from the submission."""
    from ..grading.runner import NOT_STARTED
    from .submission_upload import MISSING
    said = " ".join([entry.get("problem", "")] + [t.get("output", "") for t in entry.get("tests", [])[:1]])
    return not (entry.get("problem", "").startswith(NOT_STARTED) or f"{entry.get('file', '')} {MISSING}" in said)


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
            if not attempted(a):
                continue          # a stub or a missing file fails every test and says nothing of them
            for t in a["tests"]:
                key = (a["assignment"], t["name"])
                test = failing.setdefault(key, FailingTest(a["assignment"], t["name"], 0, 0, 0.0))
                test.students += 1
                if t["status"] == "blocked":
                    test.blocked += 1
                elif t["status"] != "passed":
                    test.failed += 1
                    test.points_lost += t["max_score"] - t["score"]
    ranked = sorted((t for t in failing.values() if t.failed), key=lambda t: (-t.failed, -t.points_lost, t.test))
    return list(stats.values()), ranked, ungraded


def _bar(count: int, most: int, width: int = 20) -> str:
    return "#" * (round(width * count / most) if most else 0)


def _scores_cells(s: AssignmentStats) -> list:
    r = s.row()
    return [s.assignment, r["students"], f"{r['mean']} / {s.max_score:g}", r["median"], r["min"],
            r["max_scored"], r["full_marks"], r["zero"]]


def _failing_cells(t: FailingTest) -> list:
    r = t.row()
    return [t.assignment, t.test, f"{t.failed} of {t.students}", f"{r['share']:.0%}", r["mean_points_lost"],
            t.blocked]


def markdown(stats: list[AssignmentStats], failing: list[FailingTest], ungraded: list[tuple[str, str]],
             students: int) -> str:
    lines = ["# Class summary", "",
             f"{students} submissions: {students - len(ungraded)} graded, {len(ungraded)} could not be graded.", "",
             "## Scores per assignment", ""]
    lines += table(["assignment", "students", "mean", "median", "min", "max", "full marks", "zero"],
                   [_scores_cells(s) for s in stats], align="<>>>>>>>")
    for s in stats:
        hist = s.histogram
        most = max(hist) if hist else 0
        lines += ["", f"### {s.assignment}: {s.title}", "", "```"]
        for i, n in enumerate(hist):
            label = f"{10 * i:3d}-{10 * (i + 1):3d}%" if i < BINS - 1 else " 90-100%"
            lines.append(f"{label} {n:4d} {_bar(n, most)}")
        lines.append("```")
    lines += ["", f"## Most common failing tests (top {TOP_FAILING}, of the real attempts: stubs and "
              f"missing files left out)", ""]
    lines += table(["assignment", "test", "students failing", "share", "mean points lost", "blocked"],
                   [_failing_cells(t) for t in failing[:TOP_FAILING]], align="<<>>>>")
    if ungraded:
        lines += ["", "## Not graded", ""] + [f"- {student}: {why}" for student, why in ungraded]
    return "\n".join(lines) + "\n"


def problems_markdown(grades: list[dict]) -> str:
    """Per graded student with problems (compile errors, missing files, blocked tests...), one line each."""
    lines = [f"- {g.get('student', '?')}: " + "; ".join(student_problems(g))
             for g in grades if g.get("status") == "graded" and student_problems(g)]
    return "\n".join(["", "## Problems per student", ""] + lines) + "\n" if lines else ""


def html_summary(grades: list[dict]) -> str:
    """summary.html: one row per student (status, total, blocked points, problems), linking
    each graded student's report."""
    import html
    esc = html.escape
    rows = []
    bonus = any(a.get("bonus") for g in grades for a in g.get("assignments", []))
    for g in grades:
        student = str(g.get("student", "?"))
        graded = g.get("status") == "graded"
        assignments = g.get("assignments", [])
        total = sum(a.get("score", 0.0) for a in assignments if not a.get("bonus"))
        blocked = sum(a.get("blocked_points", 0.0) for a in assignments)
        name = (f"<a href='students/{esc(student)}/report.html'>{esc(student)}</a>" if graded
                else esc(student))
        extra = ""
        if bonus:
            earned = sum(a.get("score", 0.0) for a in assignments if a.get("bonus"))
            most = sum(a.get("max_score", 0.0) for a in assignments if a.get("bonus"))
            extra = f"<td class='n'>{earned:g} / {most:g}</td>" if most else "<td></td>"
        rows.append(f"<tr><td>{name}</td><td>{esc(str(g.get('status', '')))}</td>"
                    f"<td class='n'>{total:g} / {g.get('max_score', 0):g}</td>{extra}"
                    f"<td class='n'>{f'{blocked:g}' if blocked else ''}</td>"
                    f"<td>{'<br>'.join(esc(p) for p in student_problems(g))}</td></tr>")
    heads = ["student", "status", "total"] + (["bonus"] if bonus else []) + ["blocked", "problems"]
    return ("<!doctype html><html><head><meta charset='utf-8'><title>Class summary</title><style>"
            "body { font-family: system-ui, sans-serif; margin: 2em; } table { border-collapse: collapse; } "
            "td, th { padding: 0.3em 0.8em; border-bottom: 1px solid #ddd; vertical-align: top; } "
            ".n { white-space: nowrap; text-align: right; }</style>"
            "</head><body><h1>Class summary</h1><p>The statistics are in summary.md. The total is the "
            "course's" + (", the bonus assignments' points are apart" if bonus else "") + ".</p><table><tr>"
            + "".join(f"<th>{h}</th>" for h in heads) + "</tr>\n" + "\n".join(rows) + "</table></body></html>\n")


def write_summary(grades: list[dict], out: Path) -> str:
    """Write summary.md and the two CSV files into `out`; return the Markdown."""
    stats, failing, ungraded = summarise(grades)
    text = markdown(stats, failing, ungraded, len(grades)) + problems_markdown(grades)
    (out / "summary.md").write_text(text, encoding="utf-8")
    (out / "summary.html").write_text(html_summary(grades), encoding="utf-8")
    for name, rows in (("summary_assignments.csv", [s.row() for s in stats]),
                       ("summary_failing_tests.csv", [t.row() for t in failing])):
        with open(out / name, "w", newline="", encoding="utf-8") as file:
            if rows:
                writer = csv.DictWriter(file, fieldnames=list(rows[0]))
                writer.writeheader()
                writer.writerows(rows)
    return text
