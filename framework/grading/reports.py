"""A grade as a student reads it (terminal, HTML) and as machines read it (JSON, Gradescope)."""
from __future__ import annotations

import html
import json
import shutil
from pathlib import Path

from .leaderboard import describe, entries
from .runner import NOT_STARTED, GradeReport

OUTPUT_LINES_IN_TABLE = 4


def terminal_summary(grade: GradeReport, details: bool = True) -> str:
    lines = [f"{'assignment':28s} {'score':>14s}   {'time':>6s}"]
    for a in grade.assignments:
        lines.append(f"{a.assignment:28s} {a.score:6.1f} / {a.max_score:5.1f}   {a.seconds:5.1f}s"
                     + (f"   {a.problem.splitlines()[0]}" if a.problem else ""))
    percent = 100.0 * grade.score / grade.max_score if grade.max_score else 0.0
    lines.append(f"{'total':28s} {grade.score:6.1f} / {grade.max_score:5.1f}   {grade.seconds:5.1f}s   ({percent:.1f}%)")
    lines += [f"note: {note}" for note in grade.notes]
    lines += [f"{a.assignment}: {describe(a.measurement)}" for a in grade.assignments
              if a.measurement and not a.problem.startswith(NOT_STARTED)]
    if details:
        for a in grade.assignments:
            failing = [t for t in a.tests if t.status != "passed"]
            if not failing or a.problem:
                if a.problem.startswith(NOT_STARTED):
                    continue       # the table says so; the tests' failures say nothing new
                if a.problem:
                    lines += ["", f"{a.assignment}: {a.problem}"]
                    first = a.tests[0].output if a.tests else ""
                    if first and first != a.problem:
                        lines += ["    " + line for line in first.splitlines()]
                continue
            lines += ["", f"{a.assignment}: {len(failing)} of {len(a.tests)} tests lost points"]
            if len(failing) == len(a.tests) and len({t.output for t in failing}) == 1:
                lines += ["      " + line for line in failing[0].output.splitlines()]    # e.g. a compile error
                continue
            for t in failing:
                lines.append(f"  - {t.name}: {t.score:g} / {t.max_score:g}")
                output = t.output.splitlines()
                lines += ["      " + line for line in output[:OUTPUT_LINES_IN_TABLE]]
                if len(output) > OUTPUT_LINES_IN_TABLE:
                    lines.append("      ... (the JSON and HTML reports have everything)")
    return "\n".join(lines)


def write_json(grade: GradeReport, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(grade.to_json(), indent=1))


def leaderboard_entries(grade: GradeReport) -> list[dict]:
    """Gradescope's leaderboard: [{"name", "value", "order"}] for the measured assignments."""
    return [entry for a in grade.assignments for entry in entries(a.title, a.measurement)]


def gradescope_results(grade: GradeReport) -> dict:
    """Gradescope's results.json: per-test name, score, max_score, status, output, visibility."""
    tests = []
    for a in grade.assignments:
        for t in a.tests:
            tests.append({"name": f"{a.title}: {t.name}", "score": t.score, "max_score": t.max_score,
                          "status": t.status, "output": t.output, "visibility": t.visibility})
    output = "\n".join(grade.notes)
    results = {"score": grade.score, "execution_time": grade.seconds, "output": output,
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
.passed { color: #1a7f37; } .failed { color: #c62828; }
pre { background: #f6f8fa; padding: 0.8em; overflow-x: auto; white-space: pre-wrap; }
figure { display: inline-block; margin: 0 1em 1em 0; text-align: center; }
figure img { width: 256px; image-rendering: pixelated; border: 1px solid #ccc; }
"""


def write_html(grade: GradeReport, folder: Path, images: Path | None) -> Path:
    """report.html in `folder`, with the comparison pictures copied into folder/images."""
    folder.mkdir(parents=True, exist_ok=True)
    picture_dir = folder / "images"
    esc = html.escape
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>Grade report</title>"
             f"<style>{STYLE}</style></head><body><h1>Atmospheric scattering: grade report</h1>",
             f"<p>Submission <code>{esc(grade.submission)}</code>: <b>{grade.score:g} / {grade.max_score:g}</b> "
             f"({grade.seconds:.1f} s)</p>"]
    parts += [f"<p>Note: {esc(n)}</p>" for n in grade.notes]
    parts.append("<table><tr><th>assignment</th><th>score</th><th></th></tr>")
    for a in grade.assignments:
        parts.append(f"<tr><td><a href='#{a.assignment}'>{esc(a.title)}</a> (<code>{esc(a.file)}</code>)</td>"
                     f"<td>{a.score:g} / {a.max_score:g}</td><td>{esc(a.problem)}</td></tr>")
    parts.append("</table>")
    for a in grade.assignments:
        parts.append(f"<h2 id='{a.assignment}'>{esc(a.title)}: {a.score:g} / {a.max_score:g}</h2>")
        for t in a.tests:
            parts.append(f"<h3 class='{t.status}'>{'&#10003;' if t.status == 'passed' else '&#10007;'} "
                         f"{esc(t.name)}: {t.score:g} / {t.max_score:g}</h3><pre>{esc(t.output)}</pre>")
            if t.images and images is not None:
                picture_dir.mkdir(exist_ok=True)
                for kind in ("expected", "actual", "difference"):
                    shutil.copyfile(images / t.images[kind], picture_dir / t.images[kind])
                    label = {"expected": "solution", "actual": "yours",
                             "difference": "relative difference (0.1% black .. 100% yellow)"}[kind]
                    parts.append(f"<figure><img src='images/{esc(t.images[kind])}' alt='{label}'>"
                                 f"<figcaption>{label}</figcaption></figure>")
    parts.append("</body></html>")
    path = folder / "report.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
