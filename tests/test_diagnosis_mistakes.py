"""Feedback that names a mistake from evidence of its own: answers that are a known mistake's
(a probe's mistake_expected: the closed form's depth back to Pa left unclamped), a camera's
rays that come right for the pixels mirrored or moved half a pixel (the camera probes'
rechecks), and a density whose exponent is a constant factor off. Each is told in place of the
hints it explains, and only where it is there."""
import numpy as np
import pytest

from framework import reference
from framework.grading import closed_form
from framework.grading.diagnosis import exponent_diagnosis, exponent_factor
from framework.grading.probes.cases import another_world
from framework.grading.feedback import MISTAKES, CAMERA_MISTAKES, probe_message
from framework.grading.probes import ProbeSet, make_probe
from framework.grading.spec import TestSpec as Spec
from framework.scene import preset

NOON = preset("noon_horizon")
HINT = "a hint about something else than the mistake, long enough to be one"


def cases(n=40, seed=2):
    return np.random.default_rng(seed).uniform(0.1, 1.0, size=(n, 3))


def unclamped_probe(expected, unclamped):
    calls = [f"f({i})" for i in range(len(expected))]
    return ProbeSet([], "", [], expected, calls, NOON, mistake_expected={"unclamped_view_depth": unclamped})


def probe_test(evidence):
    return Spec("in_scattering: rays", "probe", 5.0, hint=HINT, hint_evidence=evidence, rtol=1e-3, atol=1e-5)


def test_answers_that_are_the_unclamped_closed_forms_say_so_in_place_of_a_hint_they_explain():
    expected = cases()
    unclamped = expected.copy()
    unclamped[:8] *= 1.3                         # the cases whose depth back to Pa goes below 0
    probe = unclamped_probe(expected, unclamped)
    message = probe_message(probe_test(("far_off",)), probe, unclamped, np.arange(8))
    assert MISTAKES["unclamped_view_depth"] in message and "Hint: " not in message
    # a hint whose evidence names the mistake is told beside it
    named = probe_message(probe_test(("far_off", "too_large|unclamped_view_depth")), probe, unclamped, np.arange(8))
    assert MISTAKES["unclamped_view_depth"] in named and "Hint: " + HINT in named


def test_wrong_answers_that_are_not_the_mistakes_leave_it_unsaid():
    expected = cases()
    unclamped = expected.copy()
    unclamped[:8] *= 1.3
    other = expected.copy()
    other[:8] *= 2.0                             # wrong in the same cases, by another amount
    message = probe_message(probe_test(("far_off",)), unclamped_probe(expected, unclamped), other, np.arange(8))
    assert "unclamped" not in message and "Hint: " + HINT in message
    # fewer than most of the wrong answers matching is no evidence
    half = unclamped.copy()
    half[:5] = other[:5]
    message = probe_message(probe_test(("far_off",)), unclamped_probe(expected, unclamped), half, np.arange(8))
    assert "unclamped" not in message


def test_the_unclamped_model_differs_only_where_a_difference_of_fitted_depths_goes_below_zero():
    scene = NOON.with_sun((0.0, 1.0, 0.0))
    # Straight up from the ground: rho(h) scale(1) falls with h, every difference is above 0.
    up = closed_form.in_scattering(scene, np.array([0.0, 10.001, 0.0]), np.array([0.0, 1.0, 0.0]), 0.0, 0.249)
    up_unclamped = closed_form.in_scattering(scene, np.array([0.0, 10.001, 0.0]), np.array([0.0, 1.0, 0.0]), 0.0,
                                             0.249, view_depth_clamped=False)
    assert np.array_equal(up[0], up_unclamped[0])
    # Past the limb from space: the depth along the ray from Pa, which heads down, is far above
    # the depth from a sample past the ray's lowest point, so the difference goes below 0 and
    # the unclamped sample is brighter.
    eye, direction = np.array([-30.0, 10.1, 0.0]), np.array([1.0, 0.0, 0.0])
    t_start, t_end = reference.ray_sphere(eye, direction, scene.atmosphere.radius)
    limb = closed_form.in_scattering(scene, eye, direction, float(t_start), float(t_end))
    limb_unclamped = closed_form.in_scattering(scene, eye, direction, float(t_start), float(t_end),
                                               view_depth_clamped=False)
    assert (limb_unclamped[0] > 1.01 * limb[0]).all()
    assert np.array_equal(limb[1], limb_unclamped[1])      # the view transmittance keeps its clamp


@pytest.mark.parametrize("turn, words", [("upside_down", "upside down"), ("mirrored_left_right", "mirrored left-right"),
                                         ("turned_half_a_turn", "turned half a turn"),
                                         ("half_a_pixel_added", "without adding 0.5")])
def test_a_camera_whose_rays_come_right_mirrored_or_moved_is_told_so_in_place_of_the_hint(turn, words):
    probe = make_probe("camera_ray_hand_picked")
    got = -probe.expected                       # any wrong answers: the recheck's evidence is what counts
    test = Spec("camera_ray: centre", "probe", 30.0, hint=HINT, hint_evidence=("far_off",), atol=1e-4)
    wrong = np.arange(len(got))
    told = probe_message(test, probe, got, wrong, frozenset({turn}))
    assert CAMERA_MISTAKES[turn] in told and words in told and "Hint: " not in told
    assert "Hint: " + HINT in probe_message(test, probe, got, wrong)


def upside_down_rays(pixel, resolution, forward, up, fov):
    """A camera whose ndc.y runs down the image (its origin at the top-left), by hand."""
    right = np.cross(forward, up)
    right /= np.linalg.norm(right, axis=1, keepdims=True)
    true_up = np.cross(right, forward)
    ndc = np.stack([2.0 * pixel[:, 0] / resolution[:, 0] - 1.0, 1.0 - 2.0 * pixel[:, 1] / resolution[:, 1]], axis=1)
    half = np.tan(np.radians(fov) / 2.0)[:, None]
    aspect = (resolution[:, 0] / resolution[:, 1])[:, None]
    rays = forward + ndc[:, :1] * aspect * half * right + ndc[:, 1:] * half * true_up
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


@pytest.mark.parametrize("name", ["camera_ray_hand_picked", "camera_ray_random"])
def test_an_upside_down_camera_answers_the_mirrored_recheck_right(name):
    probe = make_probe(name)
    pixel, resolution = probe.inputs[0][:, :2], probe.inputs[0][:, 2:]
    forward, fov, up = probe.inputs[1][:, :3], probe.inputs[1][:, 3], probe.inputs[2][:, :3]
    flipped = upside_down_rays(pixel, resolution, forward, up, fov)
    body, asked = probe.rechecks["upside_down"]
    mirrored_pixel = asked[0][:, :2]
    assert np.allclose(flipped, reference.primary_ray(mirrored_pixel, resolution, forward, up, fov), atol=1e-12)
    assert ((mirrored_pixel > 0) & (mirrored_pixel < resolution)).all()
    # and the upside-down camera is wrong on the cases themselves, off the image's middle row
    off_middle = pixel[:, 1] != resolution[:, 1] / 2
    assert (np.abs(flipped - probe.expected).max(axis=1)[off_middle] > 1e-3).all()


def test_a_density_whose_exponent_is_a_constant_factor_off_is_told_the_factor_and_its_units():
    h = np.linspace(-0.1, 1.5, 40)[:, None]
    h0 = NOON.atmosphere.scale_height
    expected = np.exp(-h / h0)
    # H0 in world units: the exponent 1/T times too large; in the course's world 1/T = 1/H0
    world_units = exponent_diagnosis(np.exp(-h / (h0 * NOON.thickness)), expected, 0.02, NOON, "-h / H0")
    assert "the exponent -h / H0 is 4 times the expected one" in world_units.message
    assert "The factor is 1/T = 1/H0 = 4:" in world_units.message and not world_units.explained
    # on another world the two part, and the unit alone is named
    other = another_world()
    there = np.exp(-h / other.atmosphere.scale_height)
    named = exponent_diagnosis(there ** (1.0 / other.thickness), there, 0.02, other, "-h / H0")
    assert named.explained and "H0 in world units (H0 T)" in named.message and "twice" not in named.message
    # a factor of the density itself, answers of 0 and scattered exponents say nothing of one
    assert exponent_diagnosis(2.0 * expected, expected, 0.02, NOON, "-h / H0") is None
    assert exponent_diagnosis(np.zeros_like(expected), expected, 0.02, NOON, "-h / H0") is None
    scattered = np.exp(-h / h0 * np.random.default_rng(3).uniform(1.0, 4.0, h.shape))
    assert exponent_diagnosis(scattered, expected, 0.02, NOON, "-h / H0") is None


def test_an_exponent_scaled_in_every_case_is_the_density_hints_evidence_a_profile_cut_off_is_not():
    h = np.linspace(-0.1, 1.5, 40)
    h0 = NOON.atmosphere.scale_height
    expected = np.exp(-h / h0)
    assert exponent_factor(np.exp(-h / (h0 * NOON.thickness)), expected, 0.02) == pytest.approx(4.0)
    assert exponent_factor(np.exp(-h * h0), expected, 0.02) == pytest.approx(h0 * h0)
    assert exponent_factor(np.exp(h / h0), expected, 0.02) == pytest.approx(-1.0)     # the sign left out
    # right inside the air, cut off below the ground or above the top: no scaled exponent
    assert exponent_factor(np.exp(-np.maximum(h, 0.0) / h0), expected, 0.02) is None
    assert exponent_factor(np.where(h > 1.0, 0.0, expected), expected, 0.02) is None
    assert exponent_factor(expected * (1.0 + 1e-7), expected, 0.02) is None            # rounding
