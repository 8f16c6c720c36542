"""On Gradescope the probes' cases of a submission are drawn from the archive's seed mixed with a
digest of the file they grade: a failing probe prints expected values, and no later upload that
writes them into the file meets those cases again, while the same upload always gets the same
cases and score. The scene tests' views stay on the archive's seed."""
import dataclasses
import os
import re

import numpy as np
import pytest

from framework.course import gradescope
from framework.grading import runner
from framework.grading.course import Course
from framework.grading.expected import ExpectedSource
from framework.grading.kinds import scene as scene_kind
from framework.grading.probes import make_probe
from framework.grading.runner import WORKER_THREADS, grade_submission
from framework.grading.worker import run_assignment
from framework.layout import SOLUTIONS_DIR
from framework.stubs import expected_stubs

ARCHIVE_SEED = 12345
FAR = "ray_sphere: far camera (1e3 to 1e4 radii)"
FAR_PROBE = "ray_sphere_far_camera"

# Roots by b*b - c, which cancel for far cameras: the far-camera probe fails and prints cases.
NAIVE_ROOTS = """
    float b = dot(origin, dir);
    float c = dot(origin, origin) - radius * radius;
    float discriminant = b * b - c;
    if (discriminant < 0.0) {
        return vec2(-1.0);
    }
    float h = sqrt(discriminant);
    return vec2(-b - h, -b + h);
"""
NAIVE = f"vec2 ray_sphere(vec3 origin, vec3 dir, float radius) {{{NAIVE_ROOTS}}}\n"


def memorised(cases) -> str:
    """The naive roots, and the far-camera cases `cases` (a ProbeSet) answered from a table."""
    def vec3s(rows) -> str:
        return ",\n    ".join(f"vec3({x:.9g}, {y:.9g}, {z:.9g})" for x, y, z in rows)

    origins, dirs, n = cases.inputs[0][:, :3], cases.inputs[1][:, :3], len(cases.expected)
    answers = ",\n    ".join(f"vec2({a:.9g}, {b:.9g})" for a, b in cases.expected)
    return f"""const vec3 CASE_ORIGIN[{n}] = vec3[]({vec3s(origins)});
const vec3 CASE_DIR[{n}] = vec3[]({vec3s(dirs)});
const vec2 CASE_ANSWER[{n}] = vec2[]({answers});

vec2 ray_sphere(vec3 origin, vec3 dir, float radius) {{
    for (int i = 0; i < {n}; ++i) {{
        if (distance(origin, CASE_ORIGIN[i]) < 1e-5 * length(origin) && distance(dir, CASE_DIR[i]) < 1e-5) {{
            return CASE_ANSWER[i];
        }}
    }}{NAIVE_ROOTS}}}
"""


@pytest.fixture(scope="module")
def archive(course) -> Course:
    """The course of a student's run on Gradescope: the archive's seed, cases per submission."""
    return dataclasses.replace(course, seed=ARCHIVE_SEED, cases_per_submission=True)


def graded(tmp_path, text: str, course: Course, assignment: str = "ray_sphere") -> dict:
    folder = tmp_path / "assignments"
    folder.mkdir(exist_ok=True)
    (folder / f"{assignment}.glsl").write_text(text)
    return {t.name: t for t in grade_submission(folder, [assignment], course=course).assignments[0].tests}


def printed_roots(output: str) -> np.ndarray:
    """The expected root pairs a failing ray_sphere probe printed."""
    pairs = re.findall(r"expected \(([-\d.e+]+), ([-\d.e+]+)\)", output)
    assert pairs, output
    return np.array(pairs, float)


def test_the_probes_seed_is_the_course_seed_unless_drawn_per_submission():
    plain = Course(seed=ARCHIVE_SEED)
    assert plain.probe_seed(NAIVE) == plain.probe_seed(NAIVE + "// x\n") == ARCHIVE_SEED
    own = dataclasses.replace(plain, cases_per_submission=True)
    assert own.probe_seed(NAIVE) == own.probe_seed(NAIVE)
    seeds = {own.probe_seed(NAIVE), own.probe_seed(NAIVE + "// x\n"), own.probe_seed(NAIVE.replace("h)", "h )")),
             dataclasses.replace(own, seed=ARCHIVE_SEED + 1).probe_seed(NAIVE), ARCHIVE_SEED}
    assert len(seeds) == 5
    assert Course.from_json(own.to_json()).cases_per_submission is True


def test_a_students_run_draws_cases_per_submission_and_the_self_check_does_not(tmp_path, monkeypatch):
    courses = []

    def grade(folder, assignments=None, *args, course, **options):
        courses.append(course)
        return runner.GradeReport("x", [], [], 0.0)

    monkeypatch.setattr(runner, "grade_submission", grade)
    for name in WORKER_THREADS:             # grading_course sets them in this process
        monkeypatch.setenv(name, os.environ.get(name, ""))
    monkeypatch.setattr(gradescope, "read_config", lambda source: {"probe_seed": ARCHIVE_SEED, "leaderboard": False})
    (tmp_path / "submission").mkdir()
    (tmp_path / "submission" / "ray_sphere.glsl").write_text(NAIVE)
    assert gradescope.run(tmp_path) == 0
    gradescope.selfcheck()
    assert [(c.seed, c.cases_per_submission) for c in courses] == [(ARCHIVE_SEED, True)] + [(ARCHIVE_SEED, False)] * 2


def test_one_comment_draws_other_cases_and_the_same_upload_the_same(tmp_path, archive):
    first = graded(tmp_path, NAIVE, archive)[FAR]
    again = graded(tmp_path, NAIVE, archive)[FAR]
    commented = graded(tmp_path, "// roots of |origin + t dir| = radius\n" + NAIVE, archive)[FAR]
    assert first.score == 0.0 and (again.score, again.output) == (first.score, first.output)
    assert commented.score == 0.0
    assert not np.isin(printed_roots(first.output), printed_roots(commented.output)).any()


def test_a_file_that_memorises_an_uploads_cases_loses_them(tmp_path, archive):
    first = graded(tmp_path, NAIVE, archive)[FAR]
    cases = make_probe(FAR_PROBE, archive.probe_seed(NAIVE))
    printed = printed_roots(first.output)               # the cases printed are the ones drawn for it
    assert all(np.abs(cases.expected - pair).max(axis=1).min() < 1e-3 * np.abs(pair).max() for pair in printed)
    assert graded(tmp_path, memorised(cases), archive)[FAR].score == 0.0
    # Where the cases do not move with the file, such a table answers them all.
    fixed = dataclasses.replace(archive, cases_per_submission=False)
    table = memorised(make_probe(FAR_PROBE, fixed.seed))
    assert graded(tmp_path, table, fixed)[FAR].status == "passed"
    assert graded(tmp_path, table, archive)[FAR].score == 0.0


def test_the_probes_draw_the_files_seed_and_the_scenes_the_archives(tmp_path, archive, monkeypatch):
    """Graded in this process: every probe set is drawn with the file's own seed, every scene
    test's view with the archive's seed (its solution renders are made in the archive's setup)."""
    drawn = {"probe": set(), "scene": set()}
    probe, scene_of_test = ExpectedSource.probe, scene_kind.scene_of_test

    def probe_seed(source, name, seed):
        drawn["probe"].add(seed)
        return probe(source, name, seed)

    def scene_seed(test, seed):
        drawn["scene"].add(seed)
        return scene_of_test(test, seed)

    monkeypatch.setattr(ExpectedSource, "probe", probe_seed)
    monkeypatch.setattr(scene_kind, "scene_of_test", scene_seed)
    folder = tmp_path / "assignments"
    folder.mkdir()
    (folder / "ray_sphere.glsl").write_text(NAIVE)
    tests, _ = run_assignment("ray_sphere", folder, course=archive)
    assert any(t.name.startswith("scene:") for t in tests)
    assert archive.probe_seed(NAIVE) != ARCHIVE_SEED
    assert drawn == {"probe": {archive.probe_seed(NAIVE)}, "scene": {ARCHIVE_SEED}}


def test_honest_files_score_as_atmos_grade_does_under_the_archive_seed(tmp_path, archive):
    solutions = grade_submission(SOLUTIONS_DIR, course=archive)
    assert (solutions.score, solutions.bonus_score) == (solutions.max_score, solutions.bonus_max_score), [
        (t.name, t.output) for a in solutions.assignments for t in a.tests if t.status != "passed"]
    stubs = tmp_path / "stubs"
    stubs.mkdir()
    for name, text in expected_stubs().items():
        (stubs / name).write_text(text)
    graded_stubs = grade_submission(stubs, course=archive)
    assert (graded_stubs.score, graded_stubs.bonus_score) == (0, 0)


def test_the_archive_grades_each_upload_with_cases_of_its_own(autograder_without_leaderboard):
    """Through run_autograder: the same upload twice gets the same results, one comment more
    other printed cases."""
    def far_camera(results: dict) -> dict:
        return next(t for t in results["tests"] if t["name"].endswith(FAR))

    first = autograder_without_leaderboard.run({"ray_sphere.glsl": NAIVE.encode()})
    again = autograder_without_leaderboard.run({"ray_sphere.glsl": NAIVE.encode()})
    commented = autograder_without_leaderboard.run({"ray_sphere.glsl": ("// roots\n" + NAIVE).encode()})
    assert first["tests"] == again["tests"] and first["score"] == again["score"]
    assert far_camera(first)["score"] == 0.0 == far_camera(commented)["score"]
    assert not np.isin(printed_roots(far_camera(first)["output"]), printed_roots(far_camera(commented)["output"])).any()
