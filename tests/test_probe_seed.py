"""The cases a student can read out of the release are not the ones Gradescope grades."""
import dataclasses

import numpy as np
import pytest

from framework.grading.probes import PROBES, make_probe
from framework.grading.runner import grade_submission
from framework.layout import SOLUTIONS_DIR

FAR = "ray_sphere: far camera (1e3 to 1e4 radii)"


def vec3s(rows) -> str:
    return ",\n    ".join(f"vec3({x:.9g}, {y:.9g}, {z:.9g})" for x, y, z in rows)


def canned_ray_sphere() -> str:
    """The naive b*b - c roots (which cancel for far cameras), and the release's far-camera
    cases answered from a table read out of probes.py."""
    probe = make_probe("ray_sphere_far_camera")
    origins, dirs, n = probe.inputs[0][:, :3], probe.inputs[1][:, :3], len(probe.expected)
    answers = ",\n    ".join(f"vec2({a:.9g}, {b:.9g})" for a, b in probe.expected)
    return f"""
const vec3 CASE_ORIGIN[{n}] = vec3[]({vec3s(origins)});
const vec3 CASE_DIR[{n}] = vec3[]({vec3s(dirs)});
const vec2 CASE_ANSWER[{n}] = vec2[]({answers});

vec2 ray_sphere(vec3 origin, vec3 dir, float radius) {{
    for (int i = 0; i < {n}; ++i) {{
        if (distance(origin, CASE_ORIGIN[i]) < 1e-5 * length(origin) && distance(dir, CASE_DIR[i]) < 1e-5) {{
            return CASE_ANSWER[i];
        }}
    }}
    float b = dot(origin, dir);
    float c = dot(origin, origin) - radius * radius;
    float discriminant = b * b - c;
    if (discriminant < 0.0) {{
        return vec2(-1.0);
    }}
    float h = sqrt(discriminant);
    return vec2(-b - h, -b + h);
}}
"""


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
    for seed in (3, 5):
        grade = grade_submission(SOLUTIONS_DIR, course=dataclasses.replace(course, seed=seed))
        assert grade.score == grade.max_score, (seed, [(t.name, t.output) for a in grade.assignments
                                                       for t in a.tests if t.status != "passed"])


@pytest.mark.parametrize("seed", [0, 3, 8, 21, 55])      # under seed 8 half the suns were down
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
