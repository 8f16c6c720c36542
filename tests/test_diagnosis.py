"""Feedback that diagnoses: a constant factor named with its likely unit, rows that are the
worst, swapped roots only where they are swapped, blocked tests and one numbering."""
import math

import numpy as np
import pytest

from framework.grading.diagnosis import (constant_factor, image_diagnosis, likely_causes, probe_diagnosis, scene_causes,
                                         swapped_roots)
from framework.grading.image_compare import where_in_rows
from framework.grading.runner import AssignmentReport, handout_order, mark_blocked, numbered
from framework.grading import worker
from framework.grading.worker import Status
from framework.layout import SOLUTIONS_DIR
from framework import reference
from framework.scene import Method, preset

# The mistake the handout's readers make: the outer step of the in-scattering sum in world
# units, where the reference divides it by T (atmosphere_thickness()).
STEP_IN_UNITS_OF_T = "    sum *= step / atmosphere_thickness();"
STEP_IN_WORLD_UNITS = "    sum *= step;"


def expected_values(n=40, seed=1):
    return np.random.default_rng(seed).uniform(0.01, 1.0, size=(n, 3))


def test_a_common_ratio_is_found_and_zero_cases_say_nothing():
    expected = expected_values()
    expected[:5] = 0.0                       # shadowed cases: no ratio to read
    actual = 0.25 * expected
    actual[:5] = 0.3                         # whatever they are, they are left out
    assert constant_factor(actual, expected, 0.02) == pytest.approx(0.25)


def test_one_odd_case_in_forty_keeps_the_factor_but_scatter_does_not():
    expected = expected_values()
    actual = 4.0 * expected
    actual[3] *= 2.0
    assert constant_factor(actual, expected, 0.02) == pytest.approx(4.0)
    scattered = expected * np.random.default_rng(2).uniform(0.2, 0.6, size=expected.shape)
    assert constant_factor(scattered, expected, 0.02) is None


def test_a_factor_near_one_or_negative_is_no_diagnosis():
    expected = expected_values()
    assert constant_factor(1.02 * expected, expected, 0.02) is None      # within the tolerance's reach
    assert constant_factor(-0.5 * expected, expected, 0.02) is None      # a sign, not a unit
    assert constant_factor(np.full((2, 1), 0.5), np.ones((2, 1)), 0.02) is None   # too few values


def test_the_factor_is_named_by_the_scenes_constants():
    scene = preset("noon_horizon")           # T = 10.25 - 10 = 0.25, ESun = 20
    causes = scene_causes(scene, (128,))
    assert likely_causes(0.25, causes)[0].name == "T = 0.25"
    assert "world units" in likely_causes(0.25, causes)[0].mistake
    assert likely_causes(4.0, causes)[0].name.startswith("1/T")
    assert likely_causes(1 / (4 * math.pi), causes)[0].name == "1/(4 pi)"
    assert likely_causes(1 / math.pi, causes)[0].name == "1/pi"
    assert likely_causes(128.0, causes)[0].name == "N = 128"
    assert likely_causes(20.0, causes)[0].name == "ESun = 20"
    assert likely_causes(2.7, causes) == []


def test_a_probe_off_by_t_is_told_so_and_an_unmatched_factor_lists_the_usual_causes():
    scene = preset("noon_horizon")
    expected = expected_values()
    told = probe_diagnosis(0.25 * expected, expected, 0.02, scene, (128,))
    assert "0.25 times the expected value (4 times too small)" in told.message
    assert "T = 0.25" in told.message and "world units" in told.message and told.explained
    unmatched = probe_diagnosis(2.7 * expected, expected, 0.02, scene, (128,))
    assert "matches none of this scene's constants" in unmatched.message and "4 pi" in unmatched.message
    assert not unmatched.explained          # the spec's hint may know better: it is shown beside it
    assert probe_diagnosis(expected + 0.1, expected, 0.02, scene) is None


def test_a_picture_uniformly_scaled_over_its_informative_pixels():
    scene = preset("sunset")
    expected = np.random.default_rng(3).uniform(0.05, 1.0, size=(12, 16, 3))
    actual = 0.25 * expected
    informative = np.ones((12, 16), dtype=bool)
    actual[:2] = expected[:2]                # the sun's disc, drawn on top, unscaled (1/6 of the pixels)
    informative[:2] = False
    assert "T = 0.25" in image_diagnosis(actual, expected, informative, 0.03, scene).message
    informative[:2] = True
    assert image_diagnosis(actual, expected, informative, 0.03, scene) is None


def rows_said(mismatch: np.ndarray, parts=None) -> str:
    """where_in_rows of a 48x64 picture whose every pixel the assignment decides (8 bands of 6 rows)."""
    return where_in_rows(mismatch, np.ones((48, 64), dtype=bool), parts)


def test_differences_in_every_row_are_spread_across_the_picture():
    everywhere = np.ones((48, 64), dtype=bool)
    assert rows_said(everywhere) == "The differences are spread across the picture, not gathered in a few rows."
    every_other_row = np.zeros((48, 64), dtype=bool)
    every_other_row[::2] = True
    assert rows_said(every_other_row) == rows_said(everywhere)


def test_differences_in_one_band_name_its_rows_and_share():
    mismatch = np.zeros((48, 64), dtype=bool)
    mismatch[30:36, :40] = True                  # the band of rows 30-35 (48 / 8 rows a band)
    assert rows_said(mismatch) == "Most differences (100%) are in rows 30-35 of 48 (row 0 is the top)."


def test_of_two_bands_the_one_with_more_differences_is_named_not_the_first():
    mismatch = np.zeros((48, 64), dtype=bool)
    mismatch[6:12, :20] = True                   # 120 in rows 6-11
    mismatch[30:36, :50] = True                  # 300 in rows 30-35: 300 / 420 = 71%
    assert rows_said(mismatch) == "Most differences (71%) are in rows 30-35 of 48 (row 0 is the top)."
    mismatch[6:12, :50] = True                   # 300 and 300: neither band holds most, both together
    assert rows_said(mismatch) == "The differences are spread across the picture, not gathered in a few rows."


def test_differences_across_a_band_edge_name_the_two_bands_that_hold_them():
    mismatch = np.zeros((48, 64), dtype=bool)
    mismatch[9:15] = True                        # rows 9-11 and 12-14: half in each band of 6 rows
    assert rows_said(mismatch) == "Most differences (100%) are in rows 6-17 of 48 (row 0 is the top)."


def test_a_wrong_sky_over_a_right_ground_is_spread_across_the_sky():
    sky = np.zeros((48, 64), dtype=bool)
    sky[:32] = True                              # the sky above row 32, the ground below
    parts = {"sky": sky, "ground": ~sky}
    mismatch = sky.copy()
    mismatch[:32:3] = False                      # 2 of 3 sky rows wrong, each band alike
    assert rows_said(mismatch, parts) == "The differences are spread across the sky, not gathered in a few rows."
    assert rows_said(mismatch) == "The differences are spread across the picture, not gathered in a few rows."
    only_sky_decided = where_in_rows(mismatch, sky, parts)   # nothing outside the sky to set it apart
    assert only_sky_decided == "The differences are spread across the picture, not gathered in a few rows."


def test_a_band_that_holds_all_the_decided_pixels_is_not_where_the_differences_gather():
    decided = np.zeros((48, 64), dtype=bool)
    decided[:6] = True                           # only the first band is the assignment's
    mismatch = decided.copy()
    mismatch[:, ::2] = False
    assert where_in_rows(mismatch, decided) == "The differences are spread across the picture, not gathered in a few rows."


def test_swapped_roots_only_where_they_come_far_one_first():
    expected = np.array([[311283.0, 311286.0], [2.0, 5.0]])
    ordered_but_imprecise = np.array([[311280.0, 311286.0], [2.0, 5.0]])
    assert not swapped_roots(ordered_but_imprecise, expected, 1.0)
    assert swapped_roots(expected[:, ::-1], expected, 1.0)


def result(name, status, score, uses=(), visibility="visible"):
    return worker.TestResult(name, score, 10.0, status, "output", visibility, uses=list(uses))


def test_a_passing_test_beside_a_failing_earlier_file_is_blocked_with_no_points():
    tests = [result("probe", Status.PASSED, 10.0), result("scene", Status.PASSED, 10.0, ["ray_sphere"]),
             result("scene 2", Status.FAILED, 4.0, ["camera", "ray_sphere"])]
    graded = AssignmentReport("terrain", "Terrain", "terrain.glsl", 24.0, 30.0, 0.0, "", tests)
    mark_blocked([graded], {"ray_sphere", "camera"})
    assert [t.status for t in tests] == [Status.PASSED, Status.BLOCKED, Status.BLOCKED]
    assert [t.blocked_by for t in tests[1:]] == ["ray_sphere", "camera"]        # the first in the handout
    assert graded.score == 10.0 and graded.blocked_points == 20.0
    assert "this test passes" in tests[1].output and "this test passes" not in tests[2].output


def test_public_tests_are_numbered_first_then_the_hidden_ones():
    assert handout_order(["visible", "hidden", "visible", "after_due_date", "visible"]) == [0, 2, 4, 1, 3]
    tests = [result("a", Status.PASSED, 10.0), result("hidden", Status.PASSED, 10.0, visibility="after_due_date"),
             result("b", Status.PASSED, 10.0)]
    graded = AssignmentReport("ray_sphere", "Ray", "ray_sphere.glsl", 30.0, 30.0, 0.0, "", tests)
    numbered([graded])
    assert [(t.number, t.name) for t in graded.tests] == [("2.1", "a"), ("2.2", "b"), ("2.3", "hidden")]
    # The release ships the public tests alone: the same numbers.
    public = AssignmentReport("ray_sphere", "Ray", "ray_sphere.glsl", 20.0, 20.0, 0.0, "",
                              [result("a", Status.PASSED, 10.0), result("b", Status.PASSED, 10.0)])
    numbered([public])
    assert [(t.number, t.name) for t in public.tests] == [("2.1", "a"), ("2.2", "b")]


@pytest.mark.parametrize("assignment", ["scattering_slow", "scattering_lut"])
def test_a_step_in_world_units_is_told_in_the_first_failing_test(tmp_path, assignment, course):
    from framework.grading.runner import grade_submission
    text = (SOLUTIONS_DIR / f"{assignment}.glsl").read_text()
    assert text.count(STEP_IN_UNITS_OF_T) == 1
    folder = tmp_path / "assignments"
    folder.mkdir()
    (folder / f"{assignment}.glsl").write_text(text.replace(STEP_IN_UNITS_OF_T, STEP_IN_WORLD_UNITS))
    graded = grade_submission(folder, [assignment], course=course).assignments[0]
    first = next(t for t in graded.tests if t.status != Status.PASSED)
    assert "in_scattering" in first.name
    assert "A constant factor: every case is 0.25 times the expected value (4 times too small)" in first.output
    assert "The factor is T = 0.25" in first.output and "world units" in first.output
    assert "Hint:" not in first.output          # the spec's hint on the Mie angle is not the cause
    limb = next(t for t in graded.tests if "limb" in t.name)     # another world: T = 0.6
    assert "The factor is T = 0.6" in limb.output


def test_every_public_test_has_the_same_number_in_the_release_and_on_gradescope():
    """The release grades spec.public() alone, Gradescope every test: numbered by the one rule,
    each public test gets the same number in both."""
    from framework.grading.spec import load_specs

    def numbers(spec):
        tests = [result(t.name, Status.PASSED, 10.0, visibility=t.visibility) for t in spec.tests]
        graded = AssignmentReport(spec.assignment, spec.title, spec.file, 0.0, 0.0, 0.0, "", tests)
        numbered([graded])
        return {t.name: t.number for t in graded.tests}

    for spec in load_specs().values():
        everything, public = numbers(spec), numbers(spec.public())
        assert public == {name: everything[name] for name in public}, spec.assignment
        assert len(public) < len(everything)          # every spec has a hidden test, numbered last


# -- the evidence a hint rests on --------------------------------------------------------------

def test_a_precision_miss_is_rounding_and_a_wrong_formula_is_far_off():
    from framework.grading.diagnosis import probe_evidence
    expected = np.array([[311283.0, 311286.0], [2.0, 5.0], [-1.0, -1.0]])
    imprecise = expected.copy()
    imprecise[0, 0] = 311280.0               # 3 units in 311283: float32's rounding, not a formula
    shown = probe_evidence(imprecise, expected, np.array([0]), 1.0, 1.0)
    assert "rounding" in shown and "far_off" not in shown and "order" not in shown
    swapped = expected[:, ::-1].copy()
    swapped[2] = (3.0, 4.0)                  # a miss answered as a hit
    shown = probe_evidence(swapped, expected, np.array([0, 1, 2]), 1.0, 1.0, roots=True)
    assert {"far_off", "order", "misses"} <= shown and "rounding" not in shown
    # Two components that are not a ray's roots (a table's texel coordinates u, v) swap without
    # being roots in the wrong order.
    shown = probe_evidence(swapped, expected, np.array([0, 1, 2]), 1.0, 1.0)
    assert "far_off" in shown and not {"order", "misses"} & shown


def test_the_sign_of_the_wrong_answers_is_evidence_only_where_most_agree():
    from framework.grading.diagnosis import probe_evidence
    expected = np.ones((6, 1))
    got = np.array([[2.0], [2.0], [2.0], [2.0], [0.5], [1.0]])   # 4 of 5 wrong ones too large
    assert {"too_large", "wrong"} <= probe_evidence(got, expected, np.arange(5))
    assert "too_small" not in probe_evidence(got, expected, np.arange(5))
    mixed = np.array([[2.0], [2.0], [0.5], [0.5], [1.0], [1.0]])
    assert not {"too_large", "too_small"} & probe_evidence(mixed, expected, np.arange(4))
    assert "both_ways" in probe_evidence(mixed, expected, np.arange(4))
    assert "both_ways" not in probe_evidence(got, expected, np.arange(5))           # most too large
    swapped = np.array([[3.0, 1.0], [5.0, 2.0]])                                       # each pair's sum is right
    assert "both_ways" not in probe_evidence(swapped, np.array([[1.0, 3.0], [2.0, 5.0]]), np.arange(2))
    nan = np.array([[np.nan], [1.0], [1.0], [1.0], [1.0], [1.0]])
    assert "not_finite" in probe_evidence(nan, expected, np.array([0]))
    assert probe_evidence(expected, expected, np.array([], dtype=int)) == set()


def test_the_regions_of_a_view_from_space_follow_its_geometry():
    from framework.grading.diagnosis import picture_regions
    scene = preset("from_space")
    regions = picture_regions(scene, 64, 48)
    dirs = reference.camera_rays(scene.camera, 64, 48)
    eye = np.asarray(scene.camera.position)
    # The centre of the picture looks at the planet; every pixel is in exactly one of sky, ground, space.
    assert regions["ground"][24, 32] and not regions["sky"][24, 32]
    assert ((regions["sky"].astype(int) + regions["ground"] + regions["space"]) == 1).all()
    # A ray that misses the air's sphere is space, one that passes through the air only is sky.
    closest = np.linalg.norm(eye - (dirs @ eye)[..., None] * dirs, axis=-1)
    assert (regions["space"] == (closest > scene.atmosphere.radius)).all()
    assert (regions["sky"] == ((closest <= scene.atmosphere.radius) & (closest > scene.planet.radius))).all()
    # The limb: the rays passing within T of tangent to the planet.
    thickness = scene.atmosphere.radius - scene.planet.radius
    assert (regions["horizon"] == (np.abs(closest - scene.planet.radius) <= thickness)).all()
    sun = np.asarray(scene.sun.direction)
    night_ground = regions["night"]
    assert (night_ground <= regions["ground"]).all()
    assert regions["sun"].sum() == 0 or (dirs[regions["sun"]] @ sun >= np.cos(np.radians(10))).all()


def test_a_region_shows_where_a_share_of_it_is_wrong_or_it_holds_most_wrong_pixels():
    from framework.grading.diagnosis import scene_evidence
    sky = np.zeros((10, 10), dtype=bool)
    sky[:5] = True
    regions = {"sky": sky, "ground": ~sky}
    informative = np.ones((10, 10), dtype=bool)
    expected = np.ones((10, 10, 3))
    actual = expected.copy()
    mismatch = np.zeros((10, 10), dtype=bool)
    mismatch[6:9] = True                     # 30 of the 50 ground pixels, too bright
    actual[6:9] = 2.0
    assert scene_evidence(("ground",), regions, informative, mismatch, actual, expected)
    assert scene_evidence(("ground", "brighter"), regions, informative, mismatch, actual, expected)
    assert not scene_evidence(("sky",), regions, informative, mismatch, actual, expected)
    assert not scene_evidence(("ground", "darker"), regions, informative, mismatch, actual, expected)
    assert scene_evidence(("sky|ground",), regions, informative, mismatch, actual, expected)
    few = np.zeros((10, 10), dtype=bool)
    few[0, :3] = True                        # 3 of 50 sky pixels wrong, and no other: all held there
    assert scene_evidence(("sky",), regions, informative, few, actual, expected)
    assert not scene_evidence(("ground",), regions, informative, few, actual, expected)


def test_a_picture_scaled_in_its_sky_only_names_the_factor_of_the_sky():
    from framework.grading.feedback import picture_factor
    from framework.grading.image_compare import compare_images
    from framework.grading.spec import TestSpec
    scene = preset("from_space")
    regions = {"sky": np.zeros((12, 16), dtype=bool)}
    regions["sky"][:4] = True
    regions["ground"] = ~regions["sky"]
    expected = np.random.default_rng(4).uniform(0.05, 1.0, size=(12, 16, 3))
    actual = expected.copy()
    actual[:4] *= 0.25                       # the air's light a quarter of the solution's
    actual[4:] += 0.5 * expected[4:] * np.random.default_rng(5).uniform(0.0, 1.0, size=(8, 16, 1))
    match = compare_images(actual, expected, np.zeros_like(expected), 0.03)
    test = TestSpec("scene", "scene", 1.0, tolerance=0.03)
    assert image_diagnosis(actual, expected, match.decided, 0.03, scene) is None     # not the whole picture
    factor = picture_factor(test, scene, Method(), actual, expected, match, regions)
    assert "the sky, the air with no ground behind it (64 of the 192 pixels" in factor.message
    assert "0.25 times the expected value" in factor.message and "T = 0.25" in factor.message


def test_a_picture_turned_is_told_which_way_it_is_turned():
    from framework.grading.image_compare import compare_images
    rng = np.random.default_rng(3)
    expected = rng.uniform(0.1, 1.0, (8, 12, 3))          # no symmetry: each turn is its own
    for turn, image in [("upside down", expected[::-1]), ("mirrored left-right", expected[:, ::-1]),
                        ("turned half a turn", expected[::-1, ::-1])]:
        match = compare_images(image, expected, np.zeros_like(expected), 0.03)
        assert match.turned_fractions[turn] == 1.0
        assert all(share < 0.5 for name, share in match.turned_fractions.items() if name != turn)


def test_a_ladders_factor_names_its_sample_counts_only_where_it_follows_them():
    from framework.grading.diagnosis import ladder_counts
    assert ladder_counts([2.0, 8.0], (2, 8)) == (2, 8)           # the weight 1/N left out
    assert ladder_counts([0.5, 0.125], (2, 8)) == (2, 8)         # 1/N applied twice
    assert ladder_counts([2.0, 2.0], (2, 8)) == ()               # the same at every count: not 1/N
    assert ladder_counts([2.0, None], (2, 8)) == ()


def test_two_constants_alike_are_both_named_and_neither_explains_the_factor():
    from framework.grading.diagnosis import Cause, factor_message
    t, h0 = Cause(4.0, "1/T = 4", "a length divided by T"), Cause(4.0, "1/H0 = 4", "H0 left out")
    both = factor_message(4.0, [t, h0], "every case")
    assert "The factor is 1/T = 1/H0 = 4: most likely a length divided by T, or H0 left out." in both.message
    assert not both.explained
    one = factor_message(4.0, [t, Cause(0.25, "T = 0.25", "world units")], "every case")
    assert "The factor is 1/T = 4: most likely a length divided by T." in one.message and one.explained


def test_a_ladder_one_sample_off_names_its_sample_counts():
    from framework.grading.diagnosis import ladder_counts
    assert ladder_counts([3 / 2, 9 / 8], (2, 8)) == (2, 8)          # i <= N: N + 1 samples weighted 1/N
    assert ladder_counts([1 / 2, 7 / 8], (2, 8)) == (2, 8)          # one sample too few
    assert ladder_counts([1.5, 1.5], (2, 8)) == ()                  # the same at every count: no count's


def test_one_root_right_and_hits_answered_as_misses_are_told_apart():
    from framework.grading.diagnosis import probe_evidence
    expected = np.array([[1.0, 3.0], [2.0, 5.0], [0.5, 4.0]])
    inverted = np.array([[1.0, 1 / 3.0], [2.0, 0.2], [0.5, 0.25]])    # q / c where c / q belongs (c = t0 t1)
    shown = probe_evidence(np.sort(inverted, axis=1), expected, np.arange(3), roots=True)
    assert {"one_root", "reciprocal_root"} <= shown and "missed_hits" not in shown
    near_at_zero = np.array([[0.0, 3.0], [0.0, 5.0], [0.0, 4.0]])        # one right, the other not its reciprocal
    shown = probe_evidence(near_at_zero, expected, np.arange(3), roots=True)
    assert "one_root" in shown and "reciprocal_root" not in shown
    missed = np.full((3, 2), -1.0)
    shown = probe_evidence(missed, expected, np.arange(3), roots=True)
    assert "missed_hits" in shown and "far_off" not in shown and "one_root" not in shown


def test_misses_answered_as_hits_are_counted_apart_from_hits_answered_as_misses():
    from framework.grading.diagnosis import probe_evidence
    from framework.grading.feedback import root_lines
    expected = np.array([[-1.0, -1.0], [-1.0, -1.0], [2.0, 5.0]])
    got = np.array([[0.0, 0.0], [0.0, 0.0], [-1.0, -1.0]])      # two misses as (0, 0), one hit as a miss
    lines = root_lines(got, expected, probe_evidence(got, expected, np.arange(3), roots=True))
    assert "2 of the wrong cases are rays that miss the sphere, and your function reports a hit" in "\n".join(lines)
    assert "1 of the wrong cases are rays that meet the sphere" in "\n".join(lines)
    hits = np.array([[2.0, 5.0], [1.0, 3.0]])
    lines = root_lines(np.full((2, 2), -1.0), hits, probe_evidence(np.full((2, 2), -1.0), hits, np.arange(2), roots=True))
    assert not any("miss the sphere" in line for line in lines)


CHAIN_FILE = """
float helper(float x) { return 2.0 * x; }
float outer(float x) { return helper(x) + 1.0; }
float other(float x) { return x; }
"""


def chain_test(name, kind="probe"):
    from framework.grading.spec import TestSpec
    return TestSpec(name, kind, 10.0)


def test_a_failing_helper_probe_explains_the_later_failures_of_what_calls_it():
    from framework.grading.diagnosis import FailureChain
    chain = FailureChain(CHAIN_FILE)
    assert chain.note(chain_test("helper"), False, 0.0, "result.x = helper(in0.x);") is None
    assert chain.note(chain_test("outer"), False, 0.0, "result.x = outer(in0.x);").name == "helper"
    assert chain.note(chain_test("other"), False, 0.0, "result.x = other(in0.x);") is None
    assert chain.note(chain_test("scene", "scene"), False, 0.0, None).name == "helper"


def test_a_class_of_cases_speaks_for_itself_only_beside_a_passing_plain_probe_or_where_it_is_concentrated():
    from framework.grading.diagnosis import FailureChain
    body = "result.x = outer(in0.x);"
    plain_fails = FailureChain(CHAIN_FILE)
    plain_fails.note(chain_test("plain"), False, 0.0, body)
    assert plain_fails.note(chain_test("class"), False, 0.0, body).name == "plain"
    plain_passes = FailureChain(CHAIN_FILE)
    plain_passes.note(chain_test("plain"), True, 10.0, body)
    plain_passes.note(chain_test("class"), False, 0.0, body)
    # a probe of one class of cases explains neither a later class nor a picture of the same function
    assert plain_passes.note(chain_test("another class"), False, 0.0, body) is None
    assert plain_passes.note(chain_test("scene", "scene"), False, 0.0, None) is None
    # 1 case in 10 of the helper's wrong (score 8 of 10): half of the later probe's are its own
    concentrated = FailureChain(CHAIN_FILE)
    concentrated.note(chain_test("helper"), False, 8.0, "result.x = helper(in0.x);")
    assert concentrated.note(chain_test("outer"), False, 0.0, body) is None
    assert concentrated.note(chain_test("scene", "scene"), False, 0.0, None).name == "helper"


def test_a_picture_whose_hint_was_told_and_that_is_wrong_far_more_often_than_the_earlier_probe_is_its_own():
    from framework.grading.diagnosis import FailureChain
    scene = chain_test("scene", "scene")

    def after_a_helper_with_one_case_in_16_wrong():
        chain = FailureChain(CHAIN_FILE)
        chain.note(chain_test("helper"), False, 8.75, "result.x = helper(in0.x);")    # (1 - 0.875) / 2 wrong
        return chain
    # half the picture's pixels or more wrong (score 0) beside 1/16 of the probe's cases: its own
    assert after_a_helper_with_one_case_in_16_wrong().note(scene, False, 0.0, None, hinted=True) is None
    # without its hint told, or with 1 - 0.5 - 0.9 x 0.49 = 5.9% of its pixels wrong, the probe's
    assert after_a_helper_with_one_case_in_16_wrong().note(scene, False, 0.0, None).name == "helper"
    assert after_a_helper_with_one_case_in_16_wrong().note(scene, False, 9.0, None, hinted=True).name == "helper"


def test_answers_that_are_not_finite_are_said_so_with_their_cases():
    from framework.grading.feedback import convergence_message
    from framework.grading.probes import ProbeSet
    from framework.grading.spec import TestSpec
    probe = ProbeSet([], "", [], np.ones((3, 1)), ["f(1)", "f(2)", "f(3)"], sample_ladder=(2, 8))
    answers = [np.full((3, 1), 0.5), np.array([[1.0], [np.nan], [np.inf]])]
    message = convergence_message(TestSpec("ladder", "probe", 5.0, rtol=0.1), probe, answers,
                                  [0.5, float("inf")], 1e-3, 2.0)
    assert "not finite (NaN or Inf) in 2 of 3 cases with 8 samples" in message
    assert "With 8 samples the answers are not finite in f(2); f(3)." in message
    assert "inf%" not in message


def test_a_sample_too_many_is_named_only_for_counts_whose_factor_is_far_from_one():
    scene = preset("noon_horizon")
    named = [c.name for c in scene_causes(scene, (), other_counts=(2,))]
    assert "(N+1)/N = 1.5 at N = 2" in named and "(N-1)/N = 0.5 at N = 2" in named
    assert not any("N+1" in c.name or "N-1" in c.name for c in scene_causes(scene, (8, 8)))
    assert likely_causes(1.102, scene_causes(scene, (8, 8))) == []     # no 9/8 for a picture's 1.1


def test_answers_on_another_world_follow_the_course_only_where_they_match_its_constants_values():
    from framework.grading.diagnosis import course_numbers
    expected = expected_values()
    course = {"ESun 20": 1.25 * expected, "radii 10 and 10.25": np.zeros_like(expected)}
    wrong = np.arange(40)
    assert course_numbers(1.25 * expected, expected, wrong, course, 1e-5, 1e-4) == ["ESun 20"]
    # a factor pi with every constant read from its uniform is no course's number written in
    assert course_numbers(math.pi * expected, expected, wrong, course, 1e-5, 1e-4) == []
    # answers all 0 match a course's value of 0 for any reason: that value says nothing
    assert course_numbers(np.zeros_like(expected), expected, wrong, course, 1e-5, 1e-4) == []
    # fewer than most of the wrong answers matching is no evidence
    half = np.where(np.arange(40)[:, None] < 20, 1.25 * expected, 2.0 * expected)
    assert course_numbers(half, expected, wrong, course, 1e-5, 1e-4) == []


def test_the_cases_shown_hold_the_worst_of_each_sign_where_the_answers_err_both_ways():
    from framework.grading.feedback import excess_of, hint_lines, shown_cases
    from framework.grading.spec import TestSpec
    expected = np.ones((6, 1))
    got = np.array([[0.5], [0.6], [0.7], [0.8], [50.0], [90.0]])    # four too small, the two furthest off too large
    wrong = np.arange(6)
    errors = np.abs(got - expected)[:, 0]
    excess = excess_of(got, expected)
    assert shown_cases(wrong, errors, excess) == [5, 4, 0]
    assert shown_cases(wrong[:4], errors[:4], excess[:4]) == [0, 1, 2]   # one sign: the largest errors
    test = TestSpec("probe", "probe", 5.0, hint="a hint that the answers do not bear out", hint_evidence=("too_large",))
    assert hint_lines(test, {"too_small", "far_off"}, False, excess) == [
        "The wrong answers are mostly too small (4 of the 6 wrong answers, 2 too large), "
        "some far off (a formula, not rounding)."]
    assert hint_lines(test, {"too_small", "far_off"}, False, excess[:4]) == [
        "The wrong answers are all too small, some far off (a formula, not rounding)."]


def test_of_several_earlier_failures_the_one_whose_hint_was_told_explains_where_the_plain_probe_fails():
    from framework.grading.diagnosis import FailureChain
    body = "result.x = outer(in0.x);"
    plain_fails = FailureChain(CHAIN_FILE)
    plain_fails.note(chain_test("plain"), False, 9.8, body)                 # 1 case in 100 wrong
    plain_fails.note(chain_test("class"), False, 0.0, body, hinted=True)    # half or more wrong, its hint told
    assert plain_fails.note(chain_test("scene", "scene"), False, 0.0, None).name == "class"
    assert plain_fails.note(chain_test("another class"), False, 4.0, body).name == "class"
    # of two hints told, the one with the larger share of wrong cases; with none told, the first
    two = FailureChain(CHAIN_FILE)
    two.note(chain_test("helper"), False, 9.0, "result.x = helper(in0.x);", hinted=True)
    two.note(chain_test("plain"), False, 0.0, body, hinted=True)
    assert two.note(chain_test("scene", "scene"), False, 0.0, None).name == "plain"
    unhinted = FailureChain(CHAIN_FILE)
    unhinted.note(chain_test("helper"), False, 9.0, "result.x = helper(in0.x);")
    unhinted.note(chain_test("plain"), False, 0.0, body)
    assert unhinted.note(chain_test("scene", "scene"), False, 0.0, None).name == "helper"
    # beside a passing plain probe a class's hint speaks for its class only: not for another
    # probe, nor for a picture whose own hint was told
    plain_passes = FailureChain(CHAIN_FILE)
    plain_passes.note(chain_test("plain"), True, 10.0, body)
    plain_passes.note(chain_test("class"), False, 0.0, body, hinted=True)
    assert plain_passes.note(chain_test("another class"), False, 0.0, body) is None
    assert plain_passes.note(chain_test("scene", "scene"), False, 0.0, None, hinted=True) is None
    # a picture whose own hint's evidence is not there goes back to it: it holds the class's rays
    assert plain_passes.note(chain_test("scene", "scene"), False, 0.0, None).name == "class"
    # and without a hint told before, it stays its own
    unexplained = FailureChain(CHAIN_FILE)
    unexplained.note(chain_test("plain"), True, 10.0, body)
    unexplained.note(chain_test("class"), False, 0.0, body)
    assert unexplained.note(chain_test("scene", "scene"), False, 0.0, None) is None
