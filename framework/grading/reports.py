"""A grade as a student reads it (terminal, HTML) and as machines read it (JSON, Gradescope)."""
from __future__ import annotations

import html
import json
import re
import shutil
from pathlib import Path

from ..heat_scale import LEGEND
from .leaderboard import describe, entries
from .runner import NOT_STARTED, AssignmentReport, GradeReport, numbered
from .worker import Status, TestResult

CASE_LINES_SHOWN = 3        # indented lines (the failing cases) shown per test; every other line is
COMPILE_ERROR = re.compile(r"^(?:\S+:\d+: error:|shader: error:|link error:)")


def fill_numbers(grade: GradeReport) -> GradeReport:
    """Number every test the grader left unnumbered (in place), by the grader's one rule
    (runner.numbered); returns the grade."""
    numbered(grade.assignments, keep=True)
    return grade


def blocked_text(blocked_by: str) -> str:
    return f"blocked by {blocked_by or 'another assignment'}: fix it first"


def problems(a: AssignmentReport) -> list[str]:
    """One line for each thing that went wrong with an assignment as a whole: the runner's
    problem (time limit, crash, not started), a compile error or missing file (the message
    every failing test shares), and the tests blocked by another assignment."""
    found = []
    failing = [t for t in a.tests if t.status == Status.FAILED]
    outputs = {t.output.splitlines()[0] if t.output else "" for t in failing}
    if a.problem:
        found.append(a.problem.splitlines()[0])
    elif len(failing) > 1 and len(failing) == len([t for t in a.tests if t.status != Status.BLOCKED]) \
            and len(outputs) == 1 and outputs != {""}:
        found.append(outputs.pop())          # e.g. a compile error or a missing file, in every test
    else:
        compiled = [line for line in outputs if COMPILE_ERROR.match(line)]
        if compiled:
            found.append(f"compile error: {sorted(compiled)[0]}")
    by = {}
    for t in a.tests:
        if t.status == Status.BLOCKED:
            by.setdefault(t.blocked_by, []).append(t)
    for name, tests in by.items():
        points = round(sum(t.max_score - t.score for t in tests), 2)
        found.append(f"{len(tests)} {'test' if len(tests) == 1 else 'tests'} ({points:g} points) "
                     f"{blocked_text(name)}")
    return found


def test_lines(t: TestResult) -> list[str]:
    """A failing test's output for the terminal: at most CASE_LINES_SHOWN failing cases (the
    indented lines), every other line (the summary, the hint, notes) in full."""
    lines, cases, cut, marker = [], 0, 0, None
    for line in t.output.splitlines():
        if line.startswith((" ", "\t")):
            cases += 1
            if cases > CASE_LINES_SHOWN:
                cut += 1
                if marker is None:
                    marker = len(lines)
                    lines.append("")
                continue
        lines.append(line)
    if marker is not None:
        lines[marker] = f"  ... {cut} more in the JSON and HTML reports"
    return lines


def terminal_summary(grade: GradeReport, details: bool = True) -> str:
    fill_numbers(grade)
    lines = [f"{'assignment':28s} {'score':>14s} {'blocked':>8s}   {'time':>6s}"]

    def row(a: AssignmentReport) -> str:
        blocked = f"{a.blocked_points:8.1f}" if a.blocked_points else " " * 8
        said = problems(a)
        return (f"{a.assignment:28s} {a.score:6.1f} / {a.max_score:5.1f} {blocked}   {a.seconds:5.1f}s"
                + (f"   {'; '.join(said)}" if said else ""))
    course = [a for a in grade.assignments if not a.bonus]
    lines += [row(a) for a in course]
    if course or not grade.assignments:
        percent = 100.0 * grade.score / grade.max_score if grade.max_score else 0.0
        blocked = sum(a.blocked_points for a in course)
        blocked = f"{blocked:8.1f}" if blocked else " " * 8
        lines.append(f"{'total':28s} {grade.score:6.1f} / {grade.max_score:5.1f} {blocked}   "
                     f"{grade.seconds:5.1f}s   ({percent:.1f}%)")
    bonus = [a for a in grade.assignments if a.bonus]
    if bonus:
        lines += [row(a) for a in bonus]
        lines.append(f"{'bonus':28s} {grade.bonus_score:6.1f} / {grade.bonus_max_score:5.1f}"
                     f"   (on top of the total)")
    if grade.blocked_points:
        lines.append(f"{grade.blocked_points:g} points are blocked: neither earned nor lost until the "
                     f"assignment named is fixed")
    lines += [f"note: {note}" for note in grade.notes]
    lines += [f"{a.assignment}: {describe(a.measurement)}" for a in grade.assignments
              if a.measurement and not a.problem.startswith(NOT_STARTED)]
    if details:
        for a in grade.assignments:
            lines += assignment_details(a)
    return "\n".join(lines)


def assignment_details(a: AssignmentReport) -> list[str]:
    """What the terminal says below the table about one assignment's failing and blocked tests."""
    if a.problem.startswith(NOT_STARTED):
        return []            # the table says so; the tests' failures say nothing new
    failing = [t for t in a.tests if t.status == Status.FAILED]
    blocked = [t for t in a.tests if t.status == Status.BLOCKED]
    if not failing and not blocked:
        return []
    lines = [""]
    if a.problem:
        lines.append(f"{a.assignment}: {a.problem}")
        first = a.tests[0].output if a.tests else ""
        if first and first != a.problem:
            lines += ["    " + line for line in first.splitlines()]
        return lines
    lines.append(f"{a.assignment}: {len(failing)} of {len(a.tests)} tests lost points"
                 + (f", {len(blocked)} blocked" if blocked else ""))
    if len(failing) > 1 and len(failing) == len(a.tests) and len({t.output for t in failing}) == 1:
        return lines + ["      " + line for line in failing[0].output.splitlines()]   # e.g. a compile error
    for t in a.tests:
        if t.status == Status.FAILED:
            lines.append(f"  - {t.number} {t.name}: {t.score:g} / {t.max_score:g}")
            lines += ["      " + line for line in test_lines(t)]
        elif t.status == Status.BLOCKED:
            waiting = t.max_score - t.score
            lines.append(f"  - {t.number} {t.name}: {blocked_text(t.blocked_by)} ({waiting:g} points)")
    return lines


def grade_json(grade: GradeReport) -> dict:
    """The full grade as JSON: every test numbered, each assignment with its problems and its
    points lost apart from those blocked."""
    fill_numbers(grade)
    data = grade.to_json()
    for entry, a in zip(data["assignments"], grade.assignments):
        entry["problems"] = problems(a)
        entry["lost_points"] = lost_points(a)
    data["lost_points"] = round(sum(lost_points(a) for a in grade.assignments), 2)
    return data


def lost_points(a: AssignmentReport) -> float:
    """Points lost to the assignment's own work: neither earned nor blocked."""
    return round(a.max_score - a.score - a.blocked_points, 2)


def write_json(grade: GradeReport, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(grade_json(grade), indent=1))


def leaderboard_entries(grade: GradeReport) -> list[dict]:
    """Gradescope's leaderboard: [{"name", "value", "order"}] for the measured assignments."""
    return [entry for a in grade.assignments for entry in entries(a.title, a.measurement)]


def gradescope_results(grade: GradeReport) -> dict:
    """Gradescope's results.json: per-test number (their order on the page), name, score,
    max_score, status, output, visibility."""
    fill_numbers(grade)
    tests = []
    for a in grade.assignments:
        for t in a.tests:
            blocked = t.status == Status.BLOCKED
            output = t.output
            if blocked and not output.startswith("blocked by"):
                output = (blocked_text(t.blocked_by) + "\n" + output).rstrip()
            # A bonus test is Gradescope's extra credit: a score on top of a max_score of 0.
            name = f"{a.title}: {t.name}" + (f" (extra credit, {t.max_score:g} points)" if a.bonus else "")
            tests.append({"number": t.number, "name": name, "score": t.score,
                          "max_score": 0.0 if a.bonus else t.max_score,
                          "status": "failed" if blocked else t.status,
                          "output": output, "visibility": t.visibility})
    output = "\n".join(grade.notes)
    results = {"score": round(grade.score + grade.bonus_score, 2), "execution_time": grade.seconds, "output": output,
               "visibility": "visible", "stdout_visibility": "hidden", "tests": tests}
    board = leaderboard_entries(grade)
    if board:
        results["leaderboard"] = board
    return results


def write_gradescope(grade: GradeReport, path: Path, extra: dict | None = None) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({**gradescope_results(grade), **(extra or {})}, indent=1))


STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em; color: #222; max-width: 72em; }
table { border-collapse: collapse; } td, th { padding: 0.3em 0.8em; border-bottom: 1px solid #ddd; }
td:nth-child(2), td:nth-child(3) { white-space: nowrap; }
.passed { color: #1a7f37; } .failed { color: #c62828; } .blocked { color: #8a6d00; }
pre { background: #f6f8fa; padding: 0.8em; overflow-x: auto; white-space: pre-wrap; }
figure { display: inline-block; margin: 0 1em 1em 0; text-align: center; }
figure img { width: 256px; image-rendering: pixelated; border: 1px solid #ccc; }
"""
MARKS = {Status.PASSED: "&#10003;", Status.FAILED: "&#10007;", Status.BLOCKED: "&#9208;"}


def write_html(grade: GradeReport, folder: Path, images: Path | None) -> Path:
    """report.html in `folder`, with the comparison pictures copied into folder/images."""
    fill_numbers(grade)
    folder.mkdir(parents=True, exist_ok=True)
    picture_dir = folder / "images"
    esc = html.escape
    blocked = f", {grade.blocked_points:g} blocked" if grade.blocked_points else ""
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>Grade report</title>"
             f"<style>{STYLE}</style></head><body><h1>Atmospheric scattering: grade report</h1>",
             f"<p>Submission <code>{esc(grade.submission)}</code>: <b>{grade.score:g} / {grade.max_score:g}</b>"
             f"{blocked} ({grade.seconds:.1f} s)"
             + (f"; bonus <b>{grade.bonus_score:g} / {grade.bonus_max_score:g}</b> on top"
                if grade.bonus_max_score else "") + "</p>"]
    parts += [f"<p>Note: {esc(n)}</p>" for n in grade.notes]
    parts.append("<table><tr><th>assignment</th><th>score</th><th>blocked</th><th>problems</th></tr>")
    for a in grade.assignments:
        parts.append(f"<tr><td><a href='#{a.assignment}'>{esc(a.title)}</a> (<code>{esc(a.file)}</code>)</td>"
                     f"<td>{a.score:g} / {a.max_score:g}</td>"
                     f"<td>{f'{a.blocked_points:g}' if a.blocked_points else ''}</td>"
                     f"<td>{'<br>'.join(esc(p) for p in problems(a))}</td></tr>")
    parts.append("</table>")
    for a in grade.assignments:
        parts.append(f"<h2 id='{a.assignment}'>{esc(a.title)}: {a.score:g} / {a.max_score:g}</h2>")
        for t in a.tests:
            verdict = (f"{blocked_text(t.blocked_by)} ({t.max_score - t.score:g} points)"
                       if t.status == Status.BLOCKED else f"{t.score:g} / {t.max_score:g}")
            parts.append(f"<h3 class='{t.status}'>{MARKS.get(t.status, '')} {esc(t.number)} "
                         f"{esc(t.name)}: {esc(verdict)}</h3><pre>{esc(t.output)}</pre>")
            if t.images and images is not None:
                picture_dir.mkdir(exist_ok=True)
                for kind in ("expected", "actual", "difference"):
                    shutil.copyfile(images / t.images[kind], picture_dir / t.images[kind])
                    label = {"expected": "solution", "actual": "yours", "difference": LEGEND}[kind]
                    parts.append(f"<figure><img src='images/{esc(t.images[kind])}' alt='{esc(label)}'>"
                                 f"<figcaption>{esc(label)}</figcaption></figure>")
    parts.append("</body></html>")
    path = folder / "report.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
