"""The closed form's scene tests draw with the course's coefficients of scale()'s fit
(grading/scene_draws.py): O'Neil's moved by the course seed, the same for the student's picture
and the solution's, so that a file whose depths do not all come from scale() with u_scale_fit
(one that integrates them, one with O'Neil's numbers written in) loses the scene points it
earned while the pictures used O'Neil's own coefficients."""
import numpy as np
import pytest

import framework.grading.kinds.scene as scene_kind
from framework.grading import closed_form
from framework.grading.scene_draws import CourseDraw, course_draw
from framework.grading.spec import load_spec
from framework.layout import SOLUTIONS_DIR
from framework.scene import preset
from framework.uniforms import ONEIL_SCALE_FIT
from test_grading import corpus
from test_lut_scene_table import release_of, scene_scores

CLOSED = load_spec("scattering_closed_form")
SCENES = [test for test in CLOSED.tests if test.kind == "scene"]
SOLUTION = (SOLUTIONS_DIR / CLOSED.file).read_text()


def corpus_cheat(name: str) -> str:
    """The closed form's solution with a cheat of tests/corpus/cheats.toml applied."""
    entry = next(e for e in corpus("cheat") if (e["assignment"], e["name"]) == ("scattering_closed_form", name))
    text = SOLUTION
    for edit in entry["replace"]:
        text = text.replace(edit["old"], edit["new"])
    return text


# scale() with O'Neil's numbers written in instead of read from u_scale_fit: O'Neil's pictures.
WRITTEN_IN = SOLUTION.replace(
    "return u_scale_height * exp(u_scale_fit[0] + x * (u_scale_fit[1] + x * (u_scale_fit[2]\n"
    "                                + x * (u_scale_fit[3] + x * u_scale_fit[4]))));",
    "return u_scale_height * exp(-0.00287 + x * (0.459 + x * (3.83 + x * (-6.80 + x * 5.25))));")


def test_the_course_seed_moves_the_fit_by_a_smooth_factor_within_0_75_and_1_33_from_0_to_90_degrees():
    scene = preset("noon_horizon")
    cos_angle = np.linspace(0.0, 1.0, 91)
    oneil = closed_form.scale(scene, cos_angle)
    fits = {(test.name, seed): course_draw(test, CLOSED.file, seed).scale_fit for test in SCENES for seed in range(40)}
    assert len(set(fits.values())) == len(fits)                       # each test and seed its own
    signs = set()
    for fit in fits.values():
        assert len(fit) == 5 and fit[3:] == ONEIL_SCALE_FIT[3:]       # the fit's higher terms stay O'Neil's
        factor = closed_form.scale(scene, cos_angle, fit) / oneil
        assert 0.75 <= factor.min() and factor.max() <= 1.33
        assert np.abs(np.log(factor)).min() >= 0.1                   # at least 10% from O'Neil's scale()
        assert np.abs(np.diff(np.log(factor))).max() < 0.01          # smooth: within 1% a step
        signs.add(bool(factor[0] > 1.0))
    assert signs == {True, False}                                     # more and less than O'Neil's
    assert course_draw(SCENES[0], CLOSED.file, 3) == course_draw(SCENES[0], CLOSED.file, 3)


@pytest.mark.parametrize("assignment", ["camera", "scattering_lut", "closed_form_all"])
def test_only_the_closed_form_file_s_own_scenes_move_the_fit(assignment):
    # the camera's scenes use the closed form through the reference, bonus B's its own depths
    spec = load_spec(assignment)
    assert [course_draw(t, spec.file, 7).scale_fit for t in spec.tests if t.kind == "scene"] == \
        [()] * sum(t.kind == "scene" for t in spec.tests)
    assert all(not course_draw(test, CLOSED.file, 7).table_field for test in SCENES)


@pytest.mark.parametrize("seed", [0, 7])
def test_the_solution_scores_full_marks_and_a_file_not_built_on_scale_loses_every_scene(tmp_path, seed):
    assert scene_scores(tmp_path, SOLUTION, seed, spec=CLOSED, tests=SCENES) == [t.points for t in SCENES]
    for cheat in (WRITTEN_IN, corpus_cheat("integrates_the_depth_itself")):
        assert cheat != SOLUTION
        assert scene_scores(tmp_path, cheat, seed, spec=CLOSED, tests=SCENES) == [0.0] * len(SCENES)


def test_with_o_neil_s_coefficients_those_files_would_earn_the_scene_points(tmp_path, monkeypatch):
    # What the course's fit closes: drawn with O'Neil's coefficients, the file with them written
    # in draws the solution's pictures and the integrating one most of them.
    monkeypatch.setattr(scene_kind, "course_draw", lambda test, file, seed: CourseDraw())
    assert scene_scores(tmp_path, WRITTEN_IN, 0, spec=CLOSED, tests=SCENES) == [t.points for t in SCENES]
    integrated = scene_scores(tmp_path, corpus_cheat("integrates_the_depth_itself"), 0, spec=CLOSED, tests=SCENES)
    assert sum(integrated) >= 0.5 * sum(t.points for t in SCENES), integrated


def test_a_release_stores_the_scenes_drawn_with_the_seed_0_fit_and_grades_them_alike(tmp_path, ctx):
    source, shown = release_of(tmp_path, ctx, CLOSED)
    assert scene_scores(tmp_path, SOLUTION, 0, source, shown, CLOSED) == [test.points for test in shown]
    assert scene_scores(tmp_path, WRITTEN_IN, 0, source, shown, CLOSED) == [0.0] * len(shown)
