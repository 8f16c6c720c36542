"""What drawing each submission's probe cases costs a Gradescope run:

    python -m framework.bench.cases_per_submission [--seed 12345] [--repeat 2]

The reference solutions uploaded anew (each file under a comment of its own) and graded (no
leaderboard) under an archive's seed, with its probe sets read back from the course's cache
(which the setup step fills), and as a student's run now grades them (Course.cases_per_submission),
every probe set drawn and computed live from the float64 reference. Prints the CPU seconds of
the workers and the wall clock of each, and their ratio.
"""
from __future__ import annotations

import argparse
import dataclasses
import resource
import tempfile
import time
from pathlib import Path

from ..grading import fork_server
from ..grading.course import Course
from ..grading.runner import grade_submission
from ..layout import SOLUTIONS_DIR


def workers_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(folder: Path, course: Course) -> tuple[float, float]:
    """CPU seconds of the workers and wall seconds of grading `folder` under `course`."""
    cpu, wall = workers_cpu(), time.perf_counter()
    grade = grade_submission(folder, course=course)
    fork_server.SERVERS.close_all()       # the forked workers' CPU is counted once their server is reaped
    if grade.score != grade.max_score:
        raise SystemExit(f"the solutions lost points under {course.seed}: the comparison means nothing")
    return workers_cpu() - cpu, time.perf_counter() - wall


def upload(folder: Path, run: int) -> Path:
    """The solutions as a new upload: each file under a comment of its own (the grader keeps
    nothing of an earlier upload's files, as on Gradescope, where each runs in a fresh container)."""
    folder.mkdir(parents=True)
    for path in SOLUTIONS_DIR.glob("*.glsl"):
        (folder / path.name).write_text(f"// upload {run} at {time.time()}\n" + path.read_text())
    return folder


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=12345, help="the archive's course seed")
    parser.add_argument("--repeat", type=int, default=2, help="runs of each")
    args = parser.parse_args()
    archive = dataclasses.replace(Course.from_environment(), seed=args.seed)
    timed(SOLUTIONS_DIR, archive)           # the setup step: renders and the seed's probe sets cached
    courses = {"archive seed (cached sets)": archive,
               "per submission (drawn live)": dataclasses.replace(archive, cases_per_submission=True)}
    rows = {name: [] for name in courses}
    with tempfile.TemporaryDirectory(prefix="atmos-bench-") as work:
        for run in range(args.repeat):
            for index, (name, course) in enumerate(courses.items()):
                rows[name].append(timed(upload(Path(work) / f"{run}-{index}" / "assignments", run), course))
    best = {name: min(values) for name, values in rows.items()}
    for name, (cpu, wall) in best.items():
        print(f"{name:30s} workers {cpu:6.2f} s CPU, {wall:6.2f} s wall (best of {args.repeat})")
    (cpu_a, wall_a), (cpu_b, wall_b) = best.values()
    print(f"per submission / archive seed: CPU x{cpu_b / cpu_a:.2f} (+{cpu_b - cpu_a:.2f} s), "
          f"wall x{wall_b / wall_a:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
