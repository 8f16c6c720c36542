"""Grading a submission: each assignment in its own process with a time limit."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..programs import ASSIGNMENTS, PROJECT_DIR
from .spec import AssignmentSpec, load_specs
from .worker import Status, TestResult, failed_all

LAST_LINES = 3


@dataclass
class AssignmentReport:
    assignment: str
    title: str
    file: str
    score: float
    max_score: float
    seconds: float
    problem: str                 # "" when graded normally; else why it scored what it did
    tests: list[TestResult]
    measurement: dict | None = None   # the leaderboard's (leaderboard.Measurement), if measured

    @property
    def blocked_points(self) -> float:
        """Points of tests blocked by another assignment: not earned, not lost."""
        return round(sum(t.max_score - t.score for t in self.tests if t.status == Status.BLOCKED), 2)


@dataclass
class GradeReport:
    submission: str
    assignments: list[AssignmentReport]
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def score(self) -> float:
        return round(sum(a.score for a in self.assignments), 2)

    @property
    def max_score(self) -> float:
        return sum(a.max_score for a in self.assignments)

    @property
    def blocked_points(self) -> float:
        return round(sum(a.blocked_points for a in self.assignments), 2)

    def to_json(self) -> dict:
        data = asdict(self)
        data.update(score=self.score, max_score=self.max_score, blocked_points=self.blocked_points)
        for entry, assignment in zip(data["assignments"], self.assignments):
            entry["blocked_points"] = assignment.blocked_points
        return data


def submission_notes(submission: Path, specs: dict[str, AssignmentSpec], graded: list[str]) -> list[str]:
    """What a student should know about the folder itself: extra files, missing files (of
    the assignments graded)."""
    if not submission.is_dir():
        return [f"{submission} is not a folder"]
    present = {p.name for p in submission.iterdir()}
    notes = []
    extra = sorted(present - {spec.file for spec in specs.values()} - {"README.md"})
    if extra:
        shown = ", ".join(extra[:10]) + (" ..." if len(extra) > 10 else "")
        notes.append(f"ignored files that are not assignments: {shown}")
    missing = sorted({specs[name].file for name in graded} - present)
    if missing:
        notes.append(f"missing assignment files (graded 0): {', '.join(missing)}")
    return notes


def read_result(result_file: Path) -> tuple[list[TestResult], dict | None] | None:
    """The tests and measurement a worker wrote, or None if it wrote nothing readable."""
    try:
        data = json.loads(result_file.read_text())
    except (OSError, ValueError):
        return None
    if isinstance(data, list):          # the tests alone
        data = {"tests": data, "measurement": None}
    return [TestResult(**entry) for entry in data["tests"]], data.get("measurement")


def run_worker(spec: AssignmentSpec, submission: Path, images: Path | None,
               time_limit: float | None, leaderboard: bool = False) -> AssignmentReport:
    limit = time_limit or spec.time_limit
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="atmos-result-") as folder:
        result_file = Path(folder) / "result.json"
        command = [sys.executable, "-m", "framework.grading.worker", spec.assignment,
                   str(submission.resolve()), str(result_file)]
        if images is not None:
            command += ["--images", str(images.resolve())]
        if leaderboard and spec.leaderboard is not None:
            command.append("--leaderboard")
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            filter(None, [str(PROJECT_DIR), os.environ.get("PYTHONPATH")])))
        try:
            process = subprocess.run(command, capture_output=True, text=True, timeout=limit,
                                     env=env, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            written = read_result(result_file)
            if written is not None:      # the tests were done; the leaderboard's measurement was not
                measurement = None
                if leaderboard and spec.leaderboard is not None:
                    from .leaderboard import Measurement, board_method
                    board = spec.leaderboard
                    measurement = Measurement(board.scene, board_method(board).label, board.size, None, None,
                                              board.max_error, f"not measured: the time limit of {limit:g} s "
                                              f"ran out").to_json()
                return report(spec, written[0], time.perf_counter() - started, "", measurement)
            problem = (f"time limit of {limit:g} s exceeded: the assignment was stopped "
                       f"(an endless loop, or far too much work per pixel?)")
            return report(spec, failed_all(spec, problem), time.perf_counter() - started, problem)
        written = read_result(result_file) if process.returncode == 0 else None
        if written is None:
            tail = [line for line in process.stderr.strip().splitlines() if line.strip()][-LAST_LINES:]
            problem = (f"the grader stopped with exit code {process.returncode} on this assignment"
                       + (f" ({tail[-1].strip()})" if tail else ""))
            return report(spec, failed_all(spec, problem), time.perf_counter() - started, problem)
    return report(spec, written[0], time.perf_counter() - started, not_started(spec, submission), written[1])


NOT_STARTED = "not started"


def not_started(spec: AssignmentSpec, submission: Path) -> str:
    """A note when the student's file is still the untouched stub, else ""."""
    from .expected import ExpectedDataError, default_source
    path = submission / spec.file
    try:
        if path.is_symlink() or not path.is_file() or path.stat().st_size > 1_000_000:
            return ""
        untouched = path.read_text(encoding="utf-8") == default_source().stub_text(spec.file)
    except (OSError, UnicodeDecodeError, ExpectedDataError):
        return ""
    return f"{NOT_STARTED}: {spec.file} is still the stub" if untouched else ""


def report(spec: AssignmentSpec, tests: list[TestResult], seconds: float, problem: str,
           measurement: dict | None = None) -> AssignmentReport:
    return AssignmentReport(spec.assignment, spec.title, spec.file, round(sum(t.score for t in tests), 2),
                            spec.max_score, round(seconds, 2), problem, tests, measurement)


def release_note() -> str | None:
    """In a student release (no solutions/), what the local grade is and is not."""
    from .expected import ExpectedDataError, default_source
    try:
        source = default_source()
    except ExpectedDataError as exc:
        return str(exc)
    if not source.stored:
        return None
    return ("graded with the public tests and the stored expected data of this release. With no "
            "reference solutions here, a test of an assignment runs your own files for the "
            "assignments before it in the handout (never the later ones): a test that fails while one "
            "of those still fails its own tests is shown as blocked by it. The official grade "
            "(Gradescope) uses the reference solutions for the earlier assignments, and has more tests.")


def mark_blocked(reports: list[AssignmentReport], grades: dict[str, AssignmentReport]) -> None:
    """In a release a test runs the student's own files for the earlier assignments: a test
    that failed while one of those fails its own tests is blocked by the first such one in
    the handout's order (its points neither earned nor lost until that is fixed)."""
    failing = {name for name, a in grades.items() if any(t.status != Status.PASSED for t in a.tests)}
    for a in reports:
        for t in a.tests:
            culprits = [name for name in ASSIGNMENTS if name in t.uses and name in failing]
            if t.status == Status.FAILED and culprits:
                t.status, t.blocked_by = Status.BLOCKED, culprits[0]
                t.output = f"blocked by {culprits[0]}: fix it first (it fails its own tests)\n" + t.output


def numbered(reports: list[AssignmentReport]) -> None:
    """Each test's number in the handout's order: "5.3" is assignment 5's third test."""
    for a in reports:
        for index, t in enumerate(a.tests, start=1):
            t.number = f"{ASSIGNMENTS.index(a.assignment) + 1}.{index}"


def grade_submission(submission: Path, assignments: list[str] | None = None, images: Path | None = None,
                     jobs: int | None = None, time_limit: float | None = None,
                     leaderboard: bool = False) -> GradeReport:
    """Grade `submission` (a folder of GLSL files); every assignment runs in its own process,
    `jobs` at a time, so a hang or crash costs only that assignment. `leaderboard` also
    measures the scattering shaders (leaderboard.py)."""
    started = time.perf_counter()
    specs = load_specs()
    chosen = [name for name in ASSIGNMENTS if not assignments or name in assignments]
    jobs = jobs or max(1, min(len(chosen), os.cpu_count() or 1))
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        def grade(names):
            return list(pool.map(lambda name: run_worker(specs[name], submission, images, time_limit,
                                                         leaderboard), names))
        reports = grade(chosen)
        # A failing test that ran an earlier assignment not graded here needs that grade too.
        needed = sorted({name for a in reports for t in a.tests for name in t.uses} - set(chosen),
                        key=ASSIGNMENTS.index)
        prerequisites = {a.assignment: a for a in reports + grade(needed)}
    mark_blocked(reports, prerequisites)
    numbered(reports)
    notes = submission_notes(submission, specs, chosen)
    note = release_note()
    if note:
        notes.append(note)
    return GradeReport(str(submission), reports, notes, round(time.perf_counter() - started, 2))
