"""How many submissions a machine grades per minute, to size the machines of a course.

    python -m framework.course.throughput [--students 8] [--jobs 1 2] [--json FILE]
    atmos bench-class  (the same)

It makes a class of synthetic submissions, a mix like a real one: complete solutions (as
folders), untouched stubs (as .zip uploads), solutions with one plausible mistake each (from
tests/corpus/mutants.toml, where the staff's repository has it) and one that does not compile;
it grades the class once to fill the caches (the solution's renders and the leaderboard's
float64 references are made once per machine, not once per submission), then again with each
number of jobs, every submission regraded, and reports submissions per minute and the time a
class of 200 would take.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
import tomllib
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING

from ..layout import PROJECT_DIR, SOLUTIONS_DIR

if TYPE_CHECKING:
    from ..grading.course import Course

MUTANTS = PROJECT_DIR / "tests" / "corpus" / "mutants.toml"
CLASS_SIZE = 200


def mutants() -> list[dict]:
    try:
        with open(MUTANTS, "rb") as file:
            return tomllib.load(file).get("mutant", [])
    except (OSError, tomllib.TOMLDecodeError):
        return []


def make_class(root: Path, students: int) -> list[str]:
    """`students` submissions under `root`; returns what each one is."""
    from ..stubs import expected_stubs
    root.mkdir(parents=True, exist_ok=True)
    kinds, edits = [], mutants()
    for i in range(students):
        name = f"student{i:03d}"
        choice = i % 4
        if choice == 1:                        # the untouched stubs, uploaded as a zip
            with zipfile.ZipFile(root / f"{name}.zip", "w") as zf:
                for file, text in expected_stubs().items():
                    zf.writestr(f"assignments/{file}", text)
            kinds.append("stubs (zip)")
            continue
        folder = root / name
        shutil.copytree(SOLUTIONS_DIR, folder)
        if choice == 2 and edits:              # one plausible mistake
            entry = edits[(i // 4) * 5 % len(edits)]     # spread over the assignments
            path = folder / f"{entry['assignment']}.glsl"
            text = path.read_text()
            for edit in entry["replace"]:
                text = text.replace(edit["old"], edit["new"])
            path.write_text(text)
            kinds.append(f"mutant {entry['assignment']}/{entry['name']}")
        elif choice == 3 and i % 8 == 7:       # a file that does not compile
            path = folder / "scattering_lut.glsl"
            path.write_text(path.read_text().replace(";", "", 1))
            kinds.append("compile error")
        else:
            kinds.append("solutions")
    return kinds


def bench(students: int = 8, jobs: list[int] = (1, 2), leaderboard: bool = True,
          log=print, *, course: Course) -> dict:
    from ..gl_context import create_context, renderer_name
    from .class_grading import grade_class
    ctx = create_context()
    renderer = renderer_name(ctx)
    ctx.release()
    results = {"machine": {"cores": os.cpu_count(), "renderer": renderer,
                           "lp_num_threads": os.environ.get("LP_NUM_THREADS", "default")},
               "students": students, "leaderboard": leaderboard, "runs": []}
    with tempfile.TemporaryDirectory(prefix="atmos-bench-class-") as folder:
        root = Path(folder) / "class"
        kinds = make_class(root, students)
        results["mix"] = {k: kinds.count(k) for k in sorted(set(kinds))}
        log(f"{students} submissions: " + ", ".join(f"{n} {k}" for k, n in results["mix"].items()))
        started = time.perf_counter()
        grade_class(root, Path(folder) / "warm", jobs=max(jobs), leaderboard=leaderboard, progress=False,
                    course=course)
        results["warm_up_s"] = round(time.perf_counter() - started, 1)
        log(f"first run (fills the caches): {results['warm_up_s']:.1f} s")
        for n in jobs:
            started = time.perf_counter()
            grade_class(root, Path(folder) / f"jobs{n}", jobs=n, regrade=True, leaderboard=leaderboard,
                        progress=False, course=course)
            seconds = time.perf_counter() - started
            per_minute = 60.0 * students / seconds
            run = {"jobs": n, "seconds": round(seconds, 1), "submissions_per_minute": round(per_minute, 2),
                   "seconds_per_submission": round(seconds / students, 2),
                   f"minutes_for_{CLASS_SIZE}": round(CLASS_SIZE / per_minute, 1)}
            results["runs"].append(run)
            log(f"jobs {n}: {seconds:.1f} s, {per_minute:.1f} submissions/min, "
                f"{CLASS_SIZE} students in {run[f'minutes_for_{CLASS_SIZE}']:.0f} min")
    return results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="atmos bench-class", description=__doc__.split("\n\n")[0])
    parser.add_argument("--students", type=int, default=8, help="synthetic submissions (default 8)")
    parser.add_argument("--jobs", type=int, nargs="+", default=[1, 2], help="job counts to try (default 1 2)")
    parser.add_argument("--no-leaderboard", action="store_true", help="grade without the leaderboard's measures")
    parser.add_argument("--json", type=Path, help="also write the figures as JSON")
    args = parser.parse_args(argv)
    results = bench(args.students, args.jobs, not args.no_leaderboard)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
