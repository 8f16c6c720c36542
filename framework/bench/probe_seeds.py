"""Whether the reference solutions pass every probe test under many seeds, as Gradescope draws
them for each submission (Course.probe_seed: one seed per file and upload):

    python -m framework.bench.probe_seeds [--seeds 60] [--first 0] [--assignments camera ...]

Each seed is a digest of its index (from --first on, so that a run goes on where another
ended), so a run is repeatable; the probe sets are drawn afresh (a cache folder of the run's
own). Prints each seed's failures (the test, the first lines of its message) and how many of
the seeds fail the solutions somewhere: the share of honest, correct uploads that would lose
points on Gradescope.
"""
from __future__ import annotations

import argparse
import dataclasses
import hashlib
import tempfile
import time
from pathlib import Path

from ..grading.course import Course
from ..grading.spec import load_specs
from ..grading.worker import run_assignment
from ..layout import SOLUTIONS_DIR


def seed_of(index: int) -> int:
    """A seed of the size Course.probe_seed draws, from its index."""
    return int.from_bytes(hashlib.sha256(f"probe seed {index}".encode()).digest()[:8], "big")


def failures(course: Course, assignments: list[str]) -> list[tuple[str, str]]:
    """(test, message) of the solutions' probe tests that fail under `course`'s seed."""
    specs, failed = load_specs(), []
    for name in assignments:
        probes = frozenset(t.name for t in specs[name].tests if t.probe)
        tests, _ = run_assignment(name, SOLUTIONS_DIR, only=probes, course=course)
        failed += [(t.name, t.output) for t in tests if t.status != "passed"]
    return failed


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=60, help="how many seeds to try")
    parser.add_argument("--first", type=int, default=0, help="the index of the first seed")
    parser.add_argument("--assignments", nargs="+", default=list(load_specs()), help="by default all")
    args = parser.parse_args()
    started, failing = time.perf_counter(), 0
    with tempfile.TemporaryDirectory(prefix="atmos-seeds-") as cache:
        course = dataclasses.replace(Course.from_environment(), cache_dir=Path(cache))
        for index in range(args.first, args.first + args.seeds):
            seed = seed_of(index)
            failed = failures(dataclasses.replace(course, seed=seed), args.assignments)
            failing += bool(failed)
            for test, message in failed:
                print(f"seed {seed}: {test}: " + " / ".join(message.splitlines()[:2]))
    print(f"{failing} of {args.seeds} seeds fail the solutions on some probe "
          f"({time.perf_counter() - started:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
