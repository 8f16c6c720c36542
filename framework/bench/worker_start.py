"""What starting a grading worker costs, spawned (`python -m framework.grading.worker`) and
forked by the fork server (grading/fork_server.py), in one run:

    python -m framework.bench.worker_start [--repeat 10]

Each way grades, one worker at a time, an assignment whose file is missing (the worker starts,
reads the submission and writes its result: its start alone) and the camera of the reference
solutions (a small real assignment), `repeat` times. Prints the wall seconds of a worker and
the CPU seconds (user + system) of all the processes each way started, and their ratios; the
forked ones' are counted once their server has been reaped.
"""
from __future__ import annotations

import argparse
import functools
import resource
import shutil
import tempfile
import time
from pathlib import Path

from ..grading import fork_server, runner
from ..grading.course import Course
from ..grading.spec import load_specs
from ..layout import SOLUTIONS_DIR

RUN_LIMITED = runner.run_limited


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(folder: Path, assignment: str, repeat: int, forked: bool, course: Course) -> tuple[float, float]:
    """Wall and CPU seconds per worker grading `assignment` of `folder`."""
    spec = load_specs()[assignment]
    cpu, wall = children_cpu(), time.perf_counter()
    runner.run_limited = functools.partial(RUN_LIMITED, forked=forked)
    try:
        for _ in range(repeat):
            runner.run_worker(spec, folder, None, None, course=course)
    finally:
        runner.run_limited = RUN_LIMITED
    fork_server.SERVERS.close_all()        # its children's CPU is counted when it is reaped
    return (time.perf_counter() - wall) / repeat, (children_cpu() - cpu) / repeat


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m framework.bench.worker_start")
    parser.add_argument("--repeat", type=int, default=10)
    args = parser.parse_args()
    course = Course.from_environment()
    with tempfile.TemporaryDirectory(prefix="atmos-bench-") as folder:
        missing = Path(folder) / "missing"
        missing.mkdir()
        shutil.copy(SOLUTIONS_DIR / "ray_sphere.glsl", missing)
        for label, submission, assignment in (("camera file missing", missing, "camera"),
                                              ("camera of the solutions", SOLUTIONS_DIR, "camera")):
            spawned = timed(submission, assignment, args.repeat, False, course)
            forked = timed(submission, assignment, args.repeat, True, course)
            print(f"{label:26s} spawned: wall {spawned[0]:.3f} s, CPU {spawned[1]:.3f} s;  forked: wall "
                  f"{forked[0]:.3f} s, CPU {forked[1]:.3f} s;  ratio wall {forked[0] / spawned[0]:.2f}, "
                  f"CPU {forked[1] / spawned[1]:.2f}")


if __name__ == "__main__":
    main()
