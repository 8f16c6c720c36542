"""The course as one value (framework/grading/course.py): built from the environment at the
entry points only, handed to the worker processes whole."""
import ast
import csv
import importlib
import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from framework.grading.course import MEMORY_LIMIT_GIB, PROBE_SEED_VARIABLE, Course, CourseError, course_seed
from framework.layout import PACKAGE_DIR
from framework.methods import ALL_METHODS

# Modules that may read the environment or ask whether this copy is a release, and why.
ALLOWED = {
    "grading/course.py": "builds the course from the environment",
    "course/gradescope.py": "an entry point (the autograder's run and self-check)",
    "demo/window.py": "asks the windowing system whether a display is there",
    "course/throughput.py": "records the thread count the bench-class figures were measured with",
    "bench/profile.py": "asks llvmpipe's own LP_NUM_THREADS whether frames run in the calling thread",
    "bench/submission_limits.py": "an entry point (python -m framework.bench.submission_limits)",
    "bench/demo_fps.py": "an entry point (python -m framework.bench.demo_fps)",
    "grading/fork_server.py": "a forked worker takes the environment its request names, as a started one would",
}


def environment_reads(tree: ast.AST) -> list[int]:
    """Lines of a module that read or write the process environment (os.environ, os.getenv,
    os.putenv, `from os import environ`) or call is_release()."""
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr in ("environ", "getenv", "putenv", "environb"):
            lines.append(node.lineno)
        elif isinstance(node, ast.ImportFrom) and node.module == "os" and any(
                alias.name in ("environ", "getenv", "putenv") for alias in node.names):
            lines.append(node.lineno)
        elif isinstance(node, ast.Call):
            called = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
            if called == "is_release":
                lines.append(node.lineno)
    return lines


def test_the_walker_finds_every_way_of_reading_the_environment():
    cases = ["import os\nx = os.environ.get('A')", "import os\nx = os.getenv('A')",
             "from os import environ\nx = environ['A']", "from ..layout import is_release\nif is_release(): pass",
             "from framework import layout\nlayout.is_release()"]
    assert [bool(environment_reads(ast.parse(text))) for text in cases] == [True] * len(cases)
    assert environment_reads(ast.parse("import os\nos.path.join('a', 'b')\nrelease = False")) == []


def by_module(finder) -> dict:
    """What `finder` finds in each module of the framework (by path under it), where it finds anything."""
    found = {}
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        result = finder(ast.parse(path.read_text(encoding="utf-8")))
        if result:
            found[path.relative_to(PACKAGE_DIR).as_posix()] = result
    return found


def test_no_module_below_an_entry_point_reads_the_environment_or_asks_for_a_release():
    found = by_module(environment_reads)
    assert {name: lines for name, lines in found.items() if name not in ALLOWED} == {}
    assert set(ALLOWED) <= set(found), "an allowed module no longer reads it: take it off the list"


def courses_made(tree: ast.AST) -> set[str]:
    """The functions of a module that make a course from the environment (Course.from_environment)."""
    made = set()
    for function in ast.walk(tree):
        if isinstance(function, ast.FunctionDef):
            for node in ast.walk(function):
                if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                        and node.func.attr == "from_environment"):
                    made.add(function.name)
    return made


def test_only_the_entry_points_make_the_course():
    """The command line, the worker, Gradescope, and three `python -m` benches of the grader that
    run as commands of their own (the solutions under many seeds, a Gradescope run's cost, a
    worker's start)."""
    assert by_module(courses_made) == {"cli.py": {"main"}, "grading/worker.py": {"main"},
                                       "course/gradescope.py": {"grading_course"},
                                       "bench/probe_seeds.py": {"main"}, "bench/cases_per_submission.py": {"main"},
                                       "bench/worker_start.py": {"main"}}


@pytest.mark.parametrize("function", ["grading.runner.grade_submission", "grading.runner.run_worker",
                                      "grading.worker.run_assignment", "grading.worker.student_file",
                                      "course.class_grading.grade_class", "course.release.make_release",
                                      "course.throughput.bench"])
def test_below_the_entry_points_the_course_is_a_required_argument(function):
    module, name = function.rsplit(".", 1)
    signature = inspect.signature(getattr(importlib.import_module(f"framework.{module}"), name))
    assert signature.parameters["course"].default is inspect.Parameter.empty


def test_the_course_is_read_from_the_environment_given():
    course = Course.from_environment({"ATMOS_PROBE_SEED": "42", "ATMOS_WORKER_MEMORY_GIB": "2.5",
                                      "ATMOS_CACHE": "/tmp/somewhere", "ATMOS_EXPECTED": "/tmp/stored"})
    assert (course.seed, course.memory_gib, course.cache_dir) == (42, 2.5, Path("/tmp/somewhere"))
    assert course.expected_folder == Path("/tmp/stored") and course.expected_source().stored
    plain = Course.from_environment({"HOME": "/home/student"})
    assert (plain.seed, plain.memory_gib, plain.release, plain.expected_folder) == (0, MEMORY_LIMIT_GIB, False, None)
    assert not plain.expected_source().stored          # the staff's repository: the live solutions
    assert plain.environment == (("HOME", "/home/student"),)
    assert Course.from_environment({}, seed=7).seed == 7


@pytest.mark.parametrize("variable, value, message", [
    ("ATMOS_PROBE_SEED", "-1", "ATMOS_PROBE_SEED must be a whole number >= 0, not '-1'"),
    ("ATMOS_WORKER_MEMORY_GIB", "lots", "ATMOS_WORKER_MEMORY_GIB='lots': expected a number of GiB"),
    ("ATMOS_WORKER_MEMORY_GIB", "0", "ATMOS_WORKER_MEMORY_GIB='0': must be > 0"),
])
def test_a_bad_variable_is_one_line_naming_it(variable, value, message):
    with pytest.raises(CourseError) as refused:
        Course.from_environment({variable: value})
    assert str(refused.value) == message


def test_a_bad_variable_stops_the_command_line_in_one_line(monkeypatch, capsys):
    from framework.cli import main
    monkeypatch.setenv("ATMOS_WORKER_MEMORY_GIB", "lots")
    assert main(["scenes"]) == 2
    assert capsys.readouterr().err == "atmos: ATMOS_WORKER_MEMORY_GIB='lots': expected a number of GiB\n"


def test_the_course_seed_is_read_in_one_line_or_refused():
    assert course_seed("") == 0 and course_seed("42") == 42
    for bad in ("seven", "-3", "1.5"):
        with pytest.raises(ValueError) as error:
            course_seed(bad)
        assert str(error.value) == f"{PROBE_SEED_VARIABLE} must be a whole number >= 0, not {bad!r}"


def test_a_worker_gets_the_course_of_its_parent_whole():
    course = Course.from_environment({"ATMOS_PROBE_SEED": "9", "ATMOS_CACHE": "/tmp/c"}, release=True,
                                     expected_folder=Path("/tmp/e"), memory_gib=0.75)
    again = Course.from_json(course.to_json())
    assert again == course and again.environment == ()
    assert isinstance(again.cache_dir, Path) and isinstance(again.expected_folder, Path)


def test_a_release_without_stored_data_says_there_is_nothing_to_grade_against():
    from framework.grading.expected import ExpectedDataError
    with pytest.raises(ExpectedDataError, match="nothing to grade against"):
        Course(release=True).expected_source()


# -- what a student release offers -----------------------------------------------------------

STAFF_ONLY = {info.name for info in ALL_METHODS if info.staff_only}
RELEASED = {info.name for info in ALL_METHODS if not info.staff_only}


def atmos_in(folder: Path, *args: str) -> subprocess.CompletedProcess:
    """`atmos ARGS` run as a student runs it in `folder` (its own framework, its cwd)."""
    return subprocess.run([sys.executable, "-m", "framework.cli", *args], cwd=folder, capture_output=True,
                          text=True, timeout=300, env={**os.environ, "PYTHONPATH": str(folder)})


def test_the_release_withholds_some_methods():
    assert STAFF_ONLY and RELEASED       # else the tests below check nothing


def test_a_release_gallery_draws_every_method_it_has_and_no_staff_only_one(student_release, tmp_path):
    out = tmp_path / "gallery"
    run = atmos_in(student_release, "gallery", "--html", "--scenes", "noon_horizon", "--size", "4x3",
                   "--samples", "2", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert {p.stem.removeprefix("noon_horizon_") for p in out.glob("*.png")} == RELEASED | {"reference"}


def test_a_release_bench_measures_no_staff_only_method(student_release, tmp_path):
    out = tmp_path / "bench"
    run = atmos_in(student_release, "bench", "--quick", "--only", "sweep", "validity", "methods", "--scenes",
                   "noon_horizon", "--size", "4x3", "--frames", "1", "--no-progress", "--out", str(out))
    assert run.returncode == 0, run.stderr
    with open(out / "bench.csv", newline="") as file:
        swept = {row["curve"] for row in csv.DictReader(file)} - {"closed-fitted"}
    with open(out / "validity.csv", newline="") as file:
        mapped = {row["method"] for row in csv.DictReader(file)}
    assert swept == RELEASED and mapped == {"closed", "closed_chapman"} - STAFF_ONLY
    named = set(re.findall(r"\b\w+\b", (out / "bench.md").read_text()))
    assert named & STAFF_ONLY == set() and RELEASED <= named


def test_a_staff_only_method_in_a_release_is_one_line_naming_the_field(ctx):
    from framework.renderer import Renderer
    from framework.scene import Method, SceneError, preset
    with pytest.raises(SceneError) as refused:
        Renderer(ctx, release=True).render(preset("noon_horizon"), Method("lut_split"), 4, 3)
    assert str(refused.value) == ("method: 'lut_split' is a staff-only method, not in the student release; "
                                  "choose one of slow, lut, closed, slow_split, precomputed, skyview, closed_chapman")
