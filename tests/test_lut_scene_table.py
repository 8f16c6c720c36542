"""The lookup table's scene tests draw with the course's table (grading/scene_draws.py): the
scene's optical-depth table times a smooth factor the course seed draws, the same for the
student's picture and the solution's, so that a file that integrates the depths itself instead
of reading the table loses the scene points it earned while the pictures used the exact table."""
import tempfile
import tomllib
from pathlib import Path

import numpy as np
import pytest

import framework.grading.kinds.scene as scene_kind
from framework.glsl.reader import lex
from framework.grading.course import Course
from framework.grading.expected import ExpectedSource, read_manifest, scene_fingerprint, write_expected
from framework.grading.kinds.scene import SceneTest
from framework.grading.reference_images import ReferenceImages
from framework.grading.scene_draws import CourseDraw, course_draw, scene_table_factors
from framework.grading.spec import load_spec
from framework.grading.worker import AssignmentGrader
from framework.layout import SOLUTIONS_DIR
from framework.scene import Method
from framework.stubs import expected_stubs

CORPUS = Path(__file__).parent / "corpus"
LUT = load_spec("scattering_lut")
SCENES = [test for test in LUT.tests if test.kind == "scene"]


def corpus_cheat(name: str) -> str:
    """The LUT solution with a cheat of tests/corpus/cheats.toml applied."""
    with open(CORPUS / "cheats.toml", "rb") as file:
        entry = next(e for e in tomllib.load(file)["cheat"]
                     if (e["assignment"], e["name"]) == ("scattering_lut", name))
    text = (SOLUTIONS_DIR / LUT.file).read_text()
    for edit in entry["replace"]:
        text = text.replace(edit["old"], edit["new"])
    return text


# The optical depth integrated along the path to the top by the midpoint rule at 512 samples
# (converged far below the scene tests' 2%), not read from the table.
INTEGRATED = (SOLUTIONS_DIR / LUT.file).read_text().replace(
    "return optical_depth_table(altitude(p), dot(normalize(p), dir));",
    "float to_top = max(ray_sphere(p, dir, u_atmosphere_radius).y, 0.0);\n"
    "    float sum = 0.0;\n"
    "    for (int i = 0; i < 512; ++i) {\n"
    "        sum += density(altitude(p + (float(i) + 0.5) / 512.0 * to_top * dir));\n"
    "    }\n"
    "    return sum * to_top / 512.0 / atmosphere_thickness();")


def test_the_course_seed_draws_a_table_within_0_7_and_1_4_of_the_depths_and_never_the_exact_one():
    fields = {(test.name, seed): course_draw(test, LUT.file, seed).table_field for test in SCENES for seed in range(40)}
    assert len(set(fields.values())) == len(fields)                # each test and seed its own
    assert {field[0] for field in fields.values()} == {-1.0, 1.0}  # more and less than the exact depths
    for field in fields.values():
        factors = scene_table_factors(field, Method.table_size)
        assert factors.shape == (Method.table_size[1], Method.table_size[0])
        assert 0.7 <= factors.min() and factors.max() <= 1.4
        assert np.abs(np.log(factors)).min() >= 0.1                # at least 10% from the exact depth
        # smooth: a texel's neighbours within 1%, so that the bilinear lookup reads the table
        assert np.abs(np.diff(np.log(factors), axis=0)).max() < 0.01
        assert np.abs(np.diff(np.log(factors), axis=1)).max() < 0.01
    assert course_draw(SCENES[0], LUT.file, 3) == course_draw(SCENES[0], LUT.file, 3)
    assert all(not course_draw(test, LUT.file, 3).scale_fit for test in SCENES)    # O'Neil's fit is not read


@pytest.mark.parametrize("assignment", ["scattering_slow", "scattering_closed_form", "skyview"])
def test_the_other_methods_scene_tests_draw_with_the_exact_table(assignment):
    spec = load_spec(assignment)
    assert [course_draw(t, spec.file, 7).table_field for t in spec.tests if t.kind == "scene"] == \
        [()] * sum(t.kind == "scene" for t in spec.tests)


def scene_scores(tmp_path: Path, text: str, seed: int, source: ExpectedSource | None = None,
                 tests=tuple(SCENES), spec=LUT) -> list[float]:
    """The scores of the scene `tests` of `spec` (the LUT's) for `text` as its file, graded in this
    process under the course seed."""
    folder = Path(tempfile.mkdtemp(dir=tmp_path))
    (folder / "assignments").mkdir()
    (folder / "assignments" / spec.file).write_text(text)
    (folder / "stub").mkdir()
    (folder / "stub" / spec.file).write_text(expected_stubs()[spec.file])
    course = Course(seed=seed, cache_dir=tmp_path / "cache")
    grader = AssignmentGrader(spec, folder / "assignments", folder / "stub", None,
                              ReferenceImages(course.cache_dir), source or ExpectedSource(), course)
    return [SceneTest(test).run(grader.context).score for test in tests]


@pytest.mark.parametrize("seed", [0, 7])
def test_the_solution_scores_full_marks_and_a_file_that_integrates_the_depth_loses_every_scene(tmp_path, seed):
    for cheat in (INTEGRATED, corpus_cheat("integrates_the_depth_itself")):     # no table read left
        assert "optical_depth_table" not in [token.text for token in lex(cheat) if token.kind == "name"]
    assert scene_scores(tmp_path, (SOLUTIONS_DIR / LUT.file).read_text(), seed) == [t.points for t in SCENES]
    assert scene_scores(tmp_path, INTEGRATED, seed) == [0.0] * len(SCENES)
    assert scene_scores(tmp_path, corpus_cheat("integrates_the_depth_itself"), seed) == [0.0] * len(SCENES)


def test_with_the_exact_table_the_integrating_file_would_earn_the_scene_points(tmp_path, monkeypatch):
    # What the course's table closes: drawn with the scene's own table, the pictures of a file
    # that integrates the depths are the solution's.
    monkeypatch.setattr(scene_kind, "course_draw", lambda test, file, seed: CourseDraw())
    scores = scene_scores(tmp_path, INTEGRATED, 0)
    assert all(score >= 0.99 * test.points for score, test in zip(scores, SCENES)), scores


def release_of(tmp_path: Path, ctx, spec) -> tuple[ExpectedSource, list]:
    """A release's stored data for `spec`, and its public scene tests, each stored with the
    fingerprint of the course's draw at seed 0 (not of the scene's own inputs)."""
    folder = tmp_path / "expected"
    write_expected(folder, {spec.assignment: spec.public()}, ctx, ReferenceImages(tmp_path / "cache"))
    stored = read_manifest(folder)["scenes"][spec.assignment]
    shown = [test for test in spec.tests if test.kind == "scene" and test.name in stored]
    assert shown and all(test.visibility == "visible" for test in shown)
    for test in shown:
        scene, method, (width, height) = test.preset_scene, test.render_method, test.size
        draw = course_draw(test, spec.file, 0)
        assert stored[test.name]["fingerprint"] == scene_fingerprint(scene, method, width, height, draw)
        assert stored[test.name]["fingerprint"] != scene_fingerprint(scene, method, width, height)
    return ExpectedSource(folder), shown


def test_a_release_stores_the_scenes_drawn_with_the_seed_0_table_and_grades_them_alike(tmp_path, ctx):
    source, shown = release_of(tmp_path, ctx, LUT)
    solution = scene_scores(tmp_path, (SOLUTIONS_DIR / LUT.file).read_text(), 0, source, shown)
    assert solution == [test.points for test in shown]
    assert scene_scores(tmp_path, INTEGRATED, 0, source, shown) == [0.0] * len(shown)
