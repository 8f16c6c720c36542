"""The Gradescope autograder: the archive `atmos gradescope OUT.zip` writes, and what runs in
Gradescope's container.

The archive holds, at its root, setup.sh and run_autograder (gradescope_files/), autograder.json
(the options chosen when it was made) and the staff's project: the framework, solutions/ and
every test (hidden ones included). Gradescope unpacks it into /autograder/source, runs setup.sh
once when it builds the image, then run_autograder for every submission, which calls

    python -m framework.course.gradescope run [--root /autograder]

It copies /autograder/submission (GLSL files, a folder of them or a .zip, see
submission_upload.py), grades it with all tests, each assignment in its own process with its
reference solutions for the others, and writes /autograder/results/results.json: per-test
score, status, output and visibility, an overall execution_time, the notes on the upload, and
the leaderboard. Whatever goes wrong, a results.json is written; tracebacks go to stdout,
which Gradescope shows to staff only. AUTOGRADER_ROOT (or --root) replaces /autograder, so the
archive can be tried outside Gradescope (tests/test_course.py does).

The archive has a course seed of its own (autograder.json's probe_seed), in the course that
every worker grades (grading_course): every scene test renders a view drawn from its preset with
it (grading/scene_draws.py: the camera turned about its vertical, the sun moved within the
preset's meaning), and the probes' cases of a submission are drawn with a seed mixed from it and
a digest of the assignment's file (Course.probe_seed), hand-picked ones moved within their kind,
so that neither the release's stored cases and renders nor the expected values a failing test
printed for an earlier upload answer a test here: any edit of a file draws its cases afresh.

`python -m framework.course.gradescope selfcheck` (run by setup.sh) fails unless the solutions
score full marks and the stubs nothing on the image under that seed, and so renders the
solution's images of those drawn views once, into the cache that every run reads (the archive
is staff-only and holds the solutions).
"""
from __future__ import annotations

import argparse
import json
import os
import secrets
import sys
import tempfile
import time
import traceback
import zipfile
from pathlib import Path

from ..layout import ASSIGNMENTS, PROJECT_DIR

FILES_DIR = Path(__file__).parent / "gradescope_files"
CONFIG_NAME = "autograder.json"
# Gradescope stops an autograder after 10 minutes by default; each assignment has its own CPU
# limit in its spec, and the nine at their limits one after another (330 s) stay within this.
DEFAULT_LIMIT_S = 600
ARCHIVE_TOP_LEVEL = ("pyproject.toml", "README.md")
ARCHIVE_FOLDERS = ("framework", "solutions", "assignments")
SKIPPED_PARTS = {"__pycache__", ".pytest_cache", "expected"}
SKIPPED_SUFFIXES = {".pyc", ".pyo", ".so"}


class AutograderError(RuntimeError):
    pass


def available_cores() -> int:
    """CPUs this process may use: its affinity, capped by a cgroup CPU quota (containers
    often see all the host's CPUs but may use only a share of them)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    quota = None
    try:
        text = Path("/sys/fs/cgroup/cpu.max").read_text().split()
        if text[0] != "max":
            quota = int(text[0]) / int(text[1])
    except (OSError, ValueError, IndexError):
        try:
            q = int(Path("/sys/fs/cgroup/cpu/cpu.cfs_quota_us").read_text())
            p = int(Path("/sys/fs/cgroup/cpu/cpu.cfs_period_us").read_text())
            if q > 0 and p > 0:
                quota = q / p
        except (OSError, ValueError):
            pass
    if quota is not None:
        cores = min(cores, max(1, int(quota)))
    return max(1, cores)


# -- the archive -------------------------------------------------------------------------------

def _add(zf: zipfile.ZipFile, path: Path, name: str, executable: bool = False) -> None:
    info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = ((0o755 if executable else 0o644) | 0o100000) << 16
    zf.writestr(info, path.read_bytes())


def make_autograder(out: Path, project: Path = PROJECT_DIR, leaderboard: bool = True,
                    probe_seed: int | None = None) -> list[str]:
    """Write the autograder archive; return the names it holds. `probe_seed`: the course
    seed of the probes' cases and of the scene tests' views (grading/probes/,
    grading/scene_draws.py), drawn afresh when None."""
    if not (project / "solutions").is_dir():
        raise AutograderError(f"{project / 'solutions'} is missing: the autograder is made from the "
                              f"staff's repository")
    from ..grading.spec import load_specs
    load_specs()                    # a malformed spec fails here, not on Gradescope
    out.parent.mkdir(parents=True, exist_ok=True)
    names = []
    partial = out.with_name(out.name + ".partial")
    with zipfile.ZipFile(partial, "w") as zf:
        for name in ("setup.sh", "run_autograder"):
            _add(zf, FILES_DIR / name, name, executable=True)
            names.append(name)
        # The probes' cases and the scene tests' views on Gradescope come from a seed of this
        # archive's own, so that what a student sees in the release is not what is graded.
        config = {"leaderboard": leaderboard, "time_limit_s": DEFAULT_LIMIT_S,
                  "probe_seed": probe_seed if probe_seed is not None else secrets.randbelow(2 ** 31 - 1) + 1}
        info = zipfile.ZipInfo(CONFIG_NAME, date_time=(2020, 1, 1, 0, 0, 0))
        info.external_attr = (0o644 | 0o100000) << 16
        zf.writestr(info, json.dumps(config, indent=1))
        names.append(CONFIG_NAME)
        for name in ARCHIVE_TOP_LEVEL:
            if (project / name).is_file():
                _add(zf, project / name, name)
                names.append(name)
        for folder in ARCHIVE_FOLDERS:
            for path in sorted((project / folder).rglob("*")):
                relative = path.relative_to(project)
                if (path.is_dir() or path.is_symlink() or SKIPPED_PARTS & set(relative.parts)
                        or path.suffix in SKIPPED_SUFFIXES):
                    continue
                _add(zf, path, relative.as_posix(), executable=os.access(path, os.X_OK))
                names.append(relative.as_posix())
    os.replace(partial, out)
    return names


# -- in the container -----------------------------------------------------------------------------

def read_config(source: Path) -> dict:
    try:
        return json.loads((source / CONFIG_NAME).read_text())
    except (OSError, ValueError):
        return {"leaderboard": True}


def failed_grade(message: str, seconds: float):
    """A grade with every test at 0, for an upload with nothing to grade: `message` (what the
    upload holds, what to upload) once, at the top; each test says where to look."""
    from ..grading.runner import GradeReport, report
    from ..grading.spec import load_specs
    from ..grading.worker import failed_all
    specs = load_specs()
    short = ("no assignment files found" if message.startswith("no assignment files found")
             else "nothing gradable")
    reports = []
    for n in ASSIGNMENTS:
        why = f"{specs[n].file} not graded: {short} in the upload (the message at the top says what it holds)"
        reports.append(report(specs[n], failed_all(specs[n], why), 0.0, why))
    return GradeReport("submission", reports, [message], round(seconds, 2))


def grading_course(config: dict, per_submission: bool):
    """The course of this process and the workers it starts (grading/course.py): the archive's
    course seed, for the scene tests' views and the probes' cases, these drawn for each
    submission's files from that seed (Course.cases_per_submission) with `per_submission` (a
    student's run) and from the seed itself without (the self-check); and in this process's
    environment the grader's pinned thread counts (runner.WORKER_THREADS, which owns them),
    whatever the container sets or however many cores it grants. A worker's address space
    grows with llvmpipe's threads: one per core would outgrow its memory limit on a many-core
    machine."""
    from ..grading.course import Course
    from ..grading.runner import WORKER_THREADS
    os.environ.update(WORKER_THREADS)
    seed = config.get("probe_seed")
    return Course.from_environment(cases_per_submission=per_submission,
                                   **({"seed": seed} if isinstance(seed, int) else {}))


def run(root: Path) -> int:
    """Grade root/submission into root/results/results.json (see the module docstring)."""
    from ..grading import reports
    from ..grading.runner import grade_submission
    from .submission_upload import SubmissionError, prepare, with_own_names
    started = time.perf_counter()
    results = root / "results" / "results.json"
    config = read_config(PROJECT_DIR)
    cores = available_cores()                 # assignments graded at once
    try:
        course = grading_course(config, per_submission=True)
        with tempfile.TemporaryDirectory(prefix="atmos-submission-") as work:
            try:
                prepared = prepare(root / "submission", Path(work))
            except SubmissionError as exc:
                grade = failed_grade(str(exc), time.perf_counter() - started)
            else:
                grade = grade_submission(prepared.folder, jobs=cores,
                                         leaderboard=bool(config.get("leaderboard", True)), course=course)
                grade.notes = prepared.notes + grade.notes
                with_own_names(grade, prepared)
        grade.submission = "submission"
        grade.seconds = round(time.perf_counter() - started, 2)
        reports.write_gradescope(grade, results)
        print(reports.terminal_summary(grade))
        return 0
    except Exception:               # a grader bug: staff see stdout; students get a message
        traceback.print_exc(file=sys.stdout)
        results.parent.mkdir(parents=True, exist_ok=True)
        results.write_text(json.dumps({
            "score": 0.0, "execution_time": round(time.perf_counter() - started, 2),
            "output": "The autograder failed on this submission (not your fault): course staff can see "
                      "why in the autograder's output. Please tell them.",
            "visibility": "visible", "stdout_visibility": "hidden", "tests": []}, indent=1))
        return 1


def selfcheck() -> int:
    """The solutions score full marks and the stubs nothing, with every test (setup.sh)."""
    from ..grading import reports
    from ..grading.runner import grade_submission
    from ..stubs import expected_stubs
    course = grading_course(read_config(PROJECT_DIR), per_submission=False)
    solutions = grade_submission(course.solutions_dir, leaderboard=True, course=course)
    print(reports.terminal_summary(solutions, details=False))
    with tempfile.TemporaryDirectory(prefix="atmos-stubs-") as folder:
        stub_dir = Path(folder) / "assignments"
        stub_dir.mkdir()
        for name, text in expected_stubs().items():
            (stub_dir / name).write_text(text)
        stubs = grade_submission(stub_dir, course=course)
    print(reports.terminal_summary(stubs, details=False))
    if (solutions.score != solutions.max_score or solutions.bonus_score != solutions.bonus_max_score
            or stubs.score != 0 or stubs.bonus_score != 0):
        print("self-check failed: the solutions must score full marks and the stubs 0 on this image",
              file=sys.stderr)
        return 1
    print("self-check passed")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m framework.course.gradescope")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="grade /autograder/submission into /autograder/results/results.json")
    p.add_argument("--root", type=Path, default=Path(os.environ.get("AUTOGRADER_ROOT", "/autograder")))
    sub.add_parser("selfcheck", help="the solutions score full marks and the stubs 0 here")
    args = parser.parse_args(argv)
    if args.command == "run":
        return run(args.root)
    return selfcheck()


if __name__ == "__main__":
    sys.exit(main())
