"""Grading a submission: each assignment in its own process with a time limit."""
from __future__ import annotations

import json
import math
import os
import re
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..layout import ASSIGNMENTS, PROJECT_DIR, is_bonus
from . import fork_server
from .course import Course
from .spec import PUBLIC_VISIBILITIES, AssignmentSpec, load_specs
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
    def bonus(self) -> bool:
        """A bonus assignment: its points are outside the course's total."""
        return is_bonus(self.assignment)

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

    # The course's score and its maximum (600 for every assignment) leave the bonus
    # assignments out: their points are counted apart, on top.
    @property
    def score(self) -> float:
        return round(sum(a.score for a in self.assignments if not a.bonus), 2)

    @property
    def max_score(self) -> float:
        return sum(a.max_score for a in self.assignments if not a.bonus)

    @property
    def bonus_score(self) -> float:
        return round(sum(a.score for a in self.assignments if a.bonus), 2)

    @property
    def bonus_max_score(self) -> float:
        return sum(a.max_score for a in self.assignments if a.bonus)

    @property
    def blocked_points(self) -> float:
        return round(sum(a.blocked_points for a in self.assignments), 2)

    def to_json(self) -> dict:
        data = asdict(self)
        data.update(score=self.score, max_score=self.max_score, bonus_score=self.bonus_score,
                    bonus_max_score=self.bonus_max_score, blocked_points=self.blocked_points)
        for entry, assignment in zip(data["assignments"], self.assignments):
            entry["blocked_points"] = assignment.blocked_points
            entry["bonus"] = assignment.bonus
        return data


# What the handout's folder holds besides the assignment files: part of the course, never a
# submission's extra files.
COURSE_FILES = {"README.md", "figures"}


def submission_notes(submission: Path, specs: dict[str, AssignmentSpec], graded: list[str]) -> list[str]:
    """What a student should know about the folder itself: extra files, missing files (of
    the assignments graded)."""
    if not submission.is_dir():
        return [f"{submission} is not a folder"]
    present = {p.name for p in submission.iterdir()}
    notes = []
    extra = sorted(present - {spec.file for spec in specs.values()} - COURSE_FILES)
    if extra:
        shown = ", ".join(extra[:10]) + (" ..." if len(extra) > 10 else "")
        notes.append(f"ignored files that are not assignments: {shown}")
    missing = sorted({specs[name].file for name in graded if not is_bonus(name)} - present)
    if missing:
        notes.append(f"missing assignment files (graded 0): {', '.join(missing)}")
    bonus = sorted({specs[name].file for name in graded if is_bonus(name)} - present)
    if bonus:
        notes.append(f"no bonus file {', '.join(bonus)}: the bonus assignments are optional")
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


# Limits of one worker process, the same whatever else the machine runs: CPU seconds (the
# spec's time_limit, RLIMIT_CPU) and address space (RLIMIT_AS, the course's memory_gib). The
# wall clock is only a backstop, the course's wall_clock_factor times the CPU limit.
CPU_GRACE_SECONDS = 5                # from SIGXCPU (the soft limit) to SIGKILL (the hard one)
# Thread counts pinned so that the address space a worker needs does not grow with the
# machine's cores (each thread reserves a stack and a malloc arena: with llvmpipe's default of
# one thread per core, 16 cores need 1.7 GiB). CPU time is the same with 1 or 2 threads.
WORKER_THREADS = {"LP_NUM_THREADS": "2", "OPENBLAS_NUM_THREADS": "1"}
# A worker that crashes after using this share of its memory limit (resident) ran out of it:
# llvmpipe's GLSL compiler does not check its allocations and dies of SIGSEGV.
OUT_OF_MEMORY_SHARE = 1 / 3
STDERR_TAIL_BYTES = 64 * 1024
TEMPORARY_PATH = re.compile(re.escape(tempfile.gettempdir()) + r"/\S*")


@dataclass
class WorkerExit:
    """How a worker process ended."""
    code: int                # exit code, or -signal
    cpu_seconds: float
    peak_resident_bytes: int
    wall_clock_expired: bool
    stderr_tail: str


# A worker's command: started by the fork server (grading/fork_server.py), which has already
# imported what a worker imports; any other command, or any worker when the server cannot
# start or dies, by a process of its own.
WORKER_COMMAND = [sys.executable, "-m", "framework.grading.worker"]


class SpawnedWorker:
    """A worker started as a process of its own, with its limits set right after it starts
    (Python's start-up is far below them), as preexec_fn is unsafe beside the grading threads."""

    def __init__(self, command: list[str], env: dict, cpu_limits: tuple[int, int], memory_bytes: int, stderr):
        self.process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                        stderr=stderr, env=env)
        self.pid = self.process.pid
        self.reaped = threading.Lock()
        try:
            resource.prlimit(self.pid, resource.RLIMIT_CPU, cpu_limits)
            resource.prlimit(self.pid, resource.RLIMIT_AS, (memory_bytes, memory_bytes))
        except (ProcessLookupError, PermissionError):
            pass          # it has already exited

    def stop(self) -> bool:
        """SIGKILL to it unless it has ended; whether it was still running."""
        with self.reaped:       # the pid is still this child's: it is reaped under the same lock
            running = (self.process.returncode is None
                       and os.waitid(os.P_PID, self.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is None)
            if running:
                os.kill(self.pid, signal.SIGKILL)
            return running

    def wait(self) -> tuple[int, float, int]:
        os.waitid(os.P_PID, self.pid, os.WEXITED | os.WNOWAIT)     # ended, not yet reaped
        with self.reaped:
            _, status, usage = os.wait4(self.pid, 0)
            self.process.returncode = os.waitstatus_to_exitcode(status)
        return status, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024

    def close(self) -> None:
        pass


def start_worker(command: list[str], env: dict, cpu_limits: tuple[int, int], memory_bytes: int, stderr,
                 forked: bool):
    """The process of `command`, forked by this environment's fork server where it is a worker's
    (and `forked`), else spawned. A server found dead is replaced once."""
    for _ in range(2 if forked and command[:len(WORKER_COMMAND)] == WORKER_COMMAND else 0):
        server = fork_server.SERVERS.server(env, os.getcwd())
        if server is None:
            break
        try:
            return server.fork(command[len(WORKER_COMMAND):], env, stderr.fileno(), cpu_limits, memory_bytes)
        except fork_server.ServerGone:
            fork_server.SERVERS.discard(server)
    return SpawnedWorker(command, env, cpu_limits, memory_bytes, stderr)


def run_limited(command: list[str], env: dict, cpu_seconds: float, memory_bytes: int,
                wall_seconds: float, stderr_file: Path, forked: bool = True) -> WorkerExit:
    """Run `command` in `env` under RLIMIT_CPU and RLIMIT_AS, killed after `wall_seconds`
    (a worker's forked by the fork server unless not `forked`, grading/fork_server.py)."""
    cpu = max(1, math.ceil(cpu_seconds))
    with stderr_file.open("wb") as stderr:
        worker = start_worker(command, env, (cpu, cpu + CPU_GRACE_SECONDS), memory_bytes, stderr, forked)
    expired = threading.Event()

    def backstop():
        if worker.stop():           # never another process that reused the pid
            expired.set()

    timer = threading.Timer(wall_seconds, backstop)
    timer.start()
    try:
        status, cpu_used, peak_resident = worker.wait()
    except fork_server.ServerGone:
        status = None
    except BaseException:          # interrupted: the worker must not outlive the grader
        backstop()
        raise
    finally:
        timer.cancel()
        timer.join()                # a backstop under way ends before the worker's pidfd is closed
        worker.close()
    if status is None:             # the server died while the worker ran: again, spawned
        fork_server.SERVERS.discard(worker.server)
        return run_limited(command, env, cpu_seconds, memory_bytes, wall_seconds, stderr_file, forked=False)
    with stderr_file.open("rb") as stderr:
        stderr.seek(max(0, stderr_file.stat().st_size - STDERR_TAIL_BYTES))
        tail = stderr.read().decode("utf-8", "replace")
    return WorkerExit(os.waitstatus_to_exitcode(status), cpu_used, peak_resident, expired.is_set(), tail)


def exit_problem(end: WorkerExit, cpu_limit: float, memory_gib: float, wall_seconds: float) -> str:
    """One line on why a worker wrote no complete result; never a temporary path."""
    if end.wall_clock_expired:
        return (f"time limit of {cpu_limit:g} s exceeded: the assignment was stopped after "
                f"{wall_seconds:g} s of waiting (an endless loop, or far too much work per pixel?)")
    if end.code == -signal.SIGXCPU or (end.code == -signal.SIGKILL and end.cpu_seconds >= cpu_limit):
        return (f"time limit of {cpu_limit:g} s exceeded: stopped after {math.ceil(cpu_limit)} CPU seconds "
                f"(an endless loop, or far too much work per pixel?)")
    if ("MemoryError" in end.stderr_tail or "out of memory" in end.stderr_tail.lower()
            or (end.code < 0 and end.peak_resident_bytes >= OUT_OF_MEMORY_SHARE * memory_gib * 2 ** 30)):
        return (f"ran out of memory (limit {memory_gib:g} GiB): a macro, or functions that call "
                f"each other, expanding without bound?")
    if end.code < 0:
        return f"the grader stopped with signal {signal.Signals(-end.code).name} on this assignment"
    tail = [line.strip() for line in end.stderr_tail.splitlines() if line.strip()][-LAST_LINES:]
    last = f" ({TEMPORARY_PATH.sub('<temporary file>', tail[-1])})" if tail else ""
    return f"the grader stopped with exit code {end.code} on this assignment{last}"


def run_worker(spec: AssignmentSpec, submission: Path, images: Path | None,
               time_limit: float | None, leaderboard: bool = False, *, course: Course) -> AssignmentReport:
    """Grade one assignment of `course` (its entry point's, grading/course.py) in a worker
    process limited to `time_limit` (else the spec's) CPU seconds and the course's
    memory_gib of address space, so that its grade does not depend on what else the machine
    runs. A worker stopped by a limit scores 0 with a one-line problem; one stopped while
    measuring for the leaderboard keeps the test results it had written. A file still the
    untouched stub is not graded: each test fails saying so (a stub scores nothing graded:
    tests/test_grading.py and the release's walks grade every stub)."""
    untouched = not_started(spec, submission, course)
    if untouched:
        return report(spec, failed_all(spec, f"{untouched}: fill in its functions; no test of it was run."),
                      0.0, untouched)
    limit = time_limit or spec.time_limit
    memory_gib, wall_seconds = course.memory_gib, course.wall_clock_factor * limit
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="atmos-result-") as folder:
        result_file = Path(folder) / "result.json"
        command = WORKER_COMMAND + [spec.assignment, str(submission.resolve()), str(result_file),
                                    "--course", course.to_json()]
        if images is not None:
            command += ["--images", str(images.resolve())]
        measuring = leaderboard and spec.leaderboard is not None
        if measuring:
            command.append("--leaderboard")
        env = dict(course.environment)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(PROJECT_DIR), env.get("PYTHONPATH")]))
        env.update(WORKER_THREADS)     # whatever the machine or the user sets: the memory limit assumes it
        end = run_limited(command, env, limit, int(memory_gib * 2 ** 30), wall_seconds,
                          Path(folder) / "stderr.txt")
        written = read_result(result_file)
        if end.code == 0 and written is not None:
            return report(spec, written[0], time.perf_counter() - started, "", written[1])
        problem = exit_problem(end, limit, memory_gib, wall_seconds)
        if written is not None and measuring:     # the tests were done; the measurement was not
            from .leaderboard import Measurement, board_method
            board = spec.leaderboard
            measurement = Measurement(board.scene, board_method(board).label, board.size, None, None,
                                      board.max_error, f"not measured: {problem}").to_json()
            return report(spec, written[0], time.perf_counter() - started, "", measurement)
        return report(spec, failed_all(spec, problem), time.perf_counter() - started, problem)


NOT_STARTED = "not started"


def not_started(spec: AssignmentSpec, submission: Path, course: Course) -> str:
    """A note when the student's file, read as the submission rules read it (glsl.reader.decode:
    a byte-order mark, CRLF or CR line ends change nothing), is still the untouched stub, else ""."""
    from ..glsl.reader import ReadError, decode
    from .expected import ExpectedDataError
    path = submission / spec.file
    try:
        if path.is_symlink() or not path.is_file():
            return ""
        text = decode(path.read_bytes(), spec.file).text      # as every program would compile it
        untouched = course.expected_source().is_stub(spec.file, text)
    except (OSError, ReadError, ExpectedDataError):
        return ""
    return f"{NOT_STARTED}: {spec.file} is still the stub" if untouched else ""


def report(spec: AssignmentSpec, tests: list[TestResult], seconds: float, problem: str,
           measurement: dict | None = None) -> AssignmentReport:
    return AssignmentReport(spec.assignment, spec.title, spec.file, round(sum(t.score for t in tests), 2),
                            spec.max_score, round(seconds, 2), problem, tests, measurement)


def release_note(course: Course) -> str | None:
    """In a student release (no solutions/), what the local grade is and is not."""
    from .expected import ExpectedDataError
    try:
        source = course.expected_source()
    except ExpectedDataError as exc:
        return str(exc)
    if not source.stored:
        return None
    return ("graded with the public tests and the stored expected data of this release, on your own "
            "files for the earlier assignments; Gradescope has more tests (README, \"How the local grade works\")")


def failing_assignments(grades: dict[str, AssignmentReport]) -> set[str]:
    """The assignments of `grades` with a test that did not pass (failed or blocked)."""
    return {name for name, a in grades.items() if any(t.status != Status.PASSED for t in a.tests)}


PASSED_BESIDE_A_FAILING_FILE = ("this test passes, but with a file that fails its own tests a test can pass for "
                                "the wrong reason (a stub is right wherever the file it builds on draws nothing)")


def mark_blocked(reports: list[AssignmentReport], failing: set[str]) -> None:
    """In a release a test runs the student's own files for the earlier assignments: a test
    that ran one of those while it fails its own tests (`failing`) is blocked by the first
    such one in the handout's order, whether it failed or passed: its points are neither
    earned nor lost until that is fixed, so no test scores beside a stub."""
    for a in reports:
        for t in a.tests:
            culprits = [name for name in ASSIGNMENTS if name in t.uses and name in failing]
            if t.status == Status.BLOCKED or not culprits:
                continue
            why = f"blocked by {culprits[0]}: fix it first (it fails its own tests)\n"
            if t.status == Status.PASSED:
                why += PASSED_BESIDE_A_FAILING_FILE + "\n"
            t.status, t.blocked_by, t.score = Status.BLOCKED, culprits[0], 0.0
            t.output = why + t.output
        a.score = round(sum(t.score for t in a.tests), 2)


def handout_order(visibilities: list[str]) -> list[int]:
    """The one order of an assignment's tests, for the local grade, the release's and
    Gradescope's alike: the public tests first in their spec's order, then the hidden ones in
    theirs. A release ships the public tests alone, so each keeps there the number it has on
    Gradescope."""
    return sorted(range(len(visibilities)), key=lambda i: (visibilities[i] not in PUBLIC_VISIBILITIES, i))


def numbered(reports: list[AssignmentReport], keep: bool = False) -> None:
    """List each assignment's tests in handout_order and number them: "5.3" is assignment 5
    of the handout, its third test. With `keep`, a number already given is kept."""
    for a in reports:
        prefix = f"{ASSIGNMENTS.index(a.assignment) + 1}." if a.assignment in ASSIGNMENTS else ""
        a.tests[:] = [a.tests[i] for i in handout_order([t.visibility for t in a.tests])]
        for rank, t in enumerate(a.tests, start=1):
            if not (keep and t.number):
                t.number = f"{prefix}{rank}"


def grade_submission(submission: Path, assignments: list[str] | None = None, images: Path | None = None,
                     jobs: int | None = None, time_limit: float | None = None,
                     leaderboard: bool = False, *, course: Course) -> GradeReport:
    """Grade `submission` (a folder of GLSL files) for `course` (its entry point's,
    Course.from_environment at the command line); every assignment runs in its own process,
    `jobs` at a time, so a hang or crash costs only that assignment. `leaderboard` also
    measures the scattering shaders (leaderboard.py)."""
    started = time.perf_counter()
    specs = load_specs()
    chosen = [name for name in ASSIGNMENTS if not assignments or name in assignments]
    jobs = jobs or max(1, min(len(chosen), os.cpu_count() or 1))
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        def grade(names):
            return list(pool.map(lambda name: run_worker(specs[name], submission, images, time_limit,
                                                         leaderboard, course=course), names))
        reports = grade(chosen)
        # A failing test that ran an earlier assignment not graded here needs that grade too.
        needed = sorted({name for a in reports for t in a.tests for name in t.uses} - set(chosen),
                        key=ASSIGNMENTS.index)
        prerequisites = {a.assignment: a for a in reports + grade(needed)}
    notes = submission_notes(submission, specs, chosen)
    note = release_note(course)
    if note:
        notes.append(note)
    return grade_report(str(submission), reports, notes, time.perf_counter() - started, prerequisites)


def grade_report(submission: str, reports: list[AssignmentReport], notes: list[str], seconds: float,
                 prerequisites: dict[str, AssignmentReport] | None = None) -> GradeReport:
    """The grade of a submission from its assignments' reports, the one way every caller (the
    command line, class grading, Gradescope, the throughput bench) makes it: tests numbered in
    the handout's order, tests blocked by a failing earlier assignment marked (with the
    `prerequisites`' reports, by default the graded ones)."""
    mark_blocked(reports, failing_assignments(prerequisites or {a.assignment: a for a in reports}))
    numbered(reports)
    return GradeReport(submission, reports, notes, round(seconds, 2))
