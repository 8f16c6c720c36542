"""What a test gives back: its score, status and message (TestResult), one way for every kind."""
from __future__ import annotations

from dataclasses import dataclass, field

from ..spec import AssignmentSpec, TestSpec


class Status:
    """What became of a test: PASSED (full points), FAILED (points lost to this assignment's
    own work) or BLOCKED (it needs another assignment's file, which still fails its own tests:
    its points are neither earned nor lost until that is fixed)."""
    PASSED = "passed"
    FAILED = "failed"
    BLOCKED = "blocked"


@dataclass
class TestResult:
    name: str
    score: float
    max_score: float
    status: str              # a Status value
    output: str
    visibility: str
    images: dict[str, str] | None = None   # expected / actual / difference PNGs, relative paths
    uses: list[str] = field(default_factory=list)   # in a release: the student's other assignments it ran
    blocked_by: str = ""     # with Status.BLOCKED: the assignment to fix first
    number: str = ""         # "5.3": assignment 5 of the handout, its third test


def result(test: TestSpec, score: float, output: str, images=None) -> TestResult:
    """The result of `test` at `score`, a share of its points (clipped to 0..1)."""
    score = round(min(max(score, 0.0), 1.0) * test.points, 2)
    status = Status.PASSED if score >= test.points else Status.FAILED
    return TestResult(test.name, score, float(test.points), status, output, test.visibility, images)


def failed_all(spec: AssignmentSpec, message: str) -> list[TestResult]:
    return [result(t, 0.0, message) for t in spec.tests]
