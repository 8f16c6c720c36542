"""The cases a student can read out of the release are not the ones Gradescope grades."""
import dataclasses

import numpy as np
import pytest

from framework.grading.probes import PROBES, make_probe
from framework.grading.runner import grade_submission
from framework.layout import SOLUTIONS_DIR
from test_cases_per_submission import memorised

FAR = "ray_sphere: far camera (1e3 to 1e4 radii)"


def canned_ray_sphere() -> str:
    """The naive b*b - c roots (which cancel for far cameras), and the release's far-camera
    cases answered from a table read out of probes.py."""
    return memorised(make_probe("ray_sphere_far_camera"))


def test_a_course_seed_draws_other_cases():
    release = make_probe("ray_sphere_far_camera", 0).inputs[0]
    graded = make_probe("ray_sphere_far_camera", 7).inputs[0]
    assert not np.allclose(release, graded)


@pytest.mark.parametrize("name", sorted(PROBES))
def test_every_probe_draws_other_cases_under_another_seed(name, probe_sets):
    """Hand-picked cases too are moved by the course seed (within their kind): no probe's
    inputs are the same under two seeds."""
    release, graded = probe_sets(name, 0), probe_sets(name, 7)
    assert any(a.shape != b.shape or not np.allclose(a, b) for a, b in zip(release.inputs, graded.inputs)), name


def test_a_table_of_the_release_cases_does_not_answer_another_seed(tmp_path, course):
    folder = tmp_path / "assignments"
    folder.mkdir()
    (folder / "ray_sphere.glsl").write_text(canned_ray_sphere())
    release = {t.name: t for t in grade_submission(folder, ["ray_sphere"], course=course).assignments[0].tests}
    assert release[FAR].status == "passed", release[FAR].output     # the table answers its own cases
    graded = {t.name: t for t in grade_submission(folder, ["ray_sphere"], course=dataclasses.replace(course, seed=7)).assignments[0].tests}
    assert graded[FAR].score == 0.0


def test_the_solutions_score_full_marks_under_other_course_seeds(course):
    # Seeds whose probe sets the other tests here draw too: the run's cache keeps each set once.
    for seed in (3, 7):
        grade = grade_submission(SOLUTIONS_DIR, course=dataclasses.replace(course, seed=seed))
        assert grade.score == grade.max_score, (seed, [(t.name, t.output) for a in grade.assignments
                                                       for t in a.tests if t.status != "passed"])


@pytest.mark.parametrize("seed", [0, 3, 7, 8, 21])      # under seed 8 half the suns were down
def test_a_constant_answer_earns_nothing_on_any_probe_under_any_seed(seed, probe_sets):
    """A function left returning a constant (0, -1 or 1 in every component: the stubs' values)
    is right in fewer than half of every probe's cases, where partial credit starts."""
    from framework.grading.spec import load_spec
    from framework.grading.kinds.probe import judge_probe
    from framework.layout import ASSIGNMENTS, BONUS_ASSIGNMENTS
    earned = []
    for assignment in ASSIGNMENTS + BONUS_ASSIGNMENTS:
        for test in load_spec(assignment).tests:
            if test.kind != "probe" or test.convergence_gain != 2.0:
                continue
            probe = probe_sets(test.probe, seed)
            for constant in (0.0, -1.0, 1.0):
                score = judge_probe(test, probe, np.full(probe.expected.shape, constant)).score
                if score > 0:
                    earned.append((test.name, constant, score))
    assert earned == []
