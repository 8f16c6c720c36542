"""A correct float32 file passes the in-scattering probes under any seed Gradescope draws for a
submission: no view ray within float32 rounding of a tangent to the planet, and bonus B's view
transmittance expected from the Chapman function's depth, not the exact one, where the two differ
by more than the tolerance (framework/bench/probe_seeds.py measures the share of failing seeds)."""
import numpy as np
import pytest

from framework import reference
from framework.grading.probes import make_probe
from framework.grading.probes.cases import TANGENT_MARGIN, near_a_tangent, view_rays
from framework.grading.spec import load_specs
from framework.scene import preset

SCENE = preset("noon_horizon")
RI, T = SCENE.planet.radius, SCENE.thickness


def ground_eye_and_tangent():
    """An eye 1e-3 T above the ground on +y and the unit direction of its tangent to the planet
    in the x-y plane (it heads down by the horizon's dip)."""
    r = RI + 1e-3 * T
    dip = np.sqrt(1.0 - (RI / r) ** 2)
    return np.array([0.0, r, 0.0]), np.array([np.sqrt(1.0 - dip ** 2), -dip, 0.0])


def passing_at(eye, tangent, height):
    """The ray from `eye` in the x-y plane whose line passes `height` above the planet."""
    r = np.linalg.norm(eye)
    angle = np.arcsin((RI + height) / r) - np.arcsin(RI / r)
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * tangent[0] - s * tangent[1], s * tangent[0] + c * tangent[1], 0.0])


@pytest.mark.parametrize("height, near", [(0.0, True), (1e-6, True), (-1e-6, True),
                                          (0.5 * TANGENT_MARGIN * T, True), (-0.5 * TANGENT_MARGIN * T, True),
                                          (2 * TANGENT_MARGIN * T, False), (-2 * TANGENT_MARGIN * T, False),
                                          (5e-4 * T, False)])
def test_near_a_tangent_marks_rays_within_the_margin_of_touching_the_ground(height, near):
    eye, tangent = ground_eye_and_tangent()
    direction = passing_at(eye, tangent, height)
    assert abs(np.linalg.norm(eye - np.dot(eye, direction) * direction) - (RI + height)) < 1e-9
    assert bool(near_a_tangent(SCENE, eye, direction)) == near


def test_a_ray_heading_away_from_the_planet_is_never_near_a_tangent():
    eye, tangent = ground_eye_and_tangent()
    assert not near_a_tangent(SCENE, eye, -tangent)


def clearance(eye, direction):
    """|closest - Ri| (fraction of T) of each ray whose line ahead of the eye comes closest to
    the planet, from the float32 inputs a probe hands the shader; inf for rays heading away."""
    eye, direction = np.float32(eye).astype(np.float64), np.float32(direction).astype(np.float64)
    along = np.sum(eye * direction, axis=1)
    closest = np.sqrt(np.sum(eye * eye, axis=1) - along ** 2 / np.sum(direction ** 2, axis=1))
    return np.where(along < 0, np.abs(closest - RI) / T, np.inf)


@pytest.mark.parametrize("shadowed", [False, True])
def test_view_rays_keep_clear_of_tangents_under_many_seeds(shadowed):
    """Each float32 ray's line passes the planet by at least the margin, far more than float32
    rounding moves it (1e-6 / T = 4e-6): checked on the drawn rows, as the shader reads them."""
    for seed in range(8):
        eye, direction, *_ = view_rays(np.random.default_rng([seed, 17]), SCENE, 40, shadowed)
        assert clearance(eye, direction).min() > 0.9 * TANGENT_MARGIN, seed


def test_the_closed_form_no_longer_draws_the_ground_cameras_tangent_ray():
    """Under seed 9511708505737603450 "in_scattering_closed_form: follows scale()" drew a ground
    camera's ray 7e-8 above the tangent (float64 passes above the ground, float32 meets it, and
    the closed form jumps from 0.67 to 0.81 in red); every ray of that seed now keeps the margin."""
    probe_set = make_probe("in_scattering_closed_form_follows_scale", 9511708505737603450)
    eye, direction = probe_set.inputs[0][:, :3], probe_set.inputs[1][:, :3]
    assert not np.any(np.all(np.abs(eye - [0.663128, -8.8094, -4.68585]) < 1e-5, axis=1))
    assert clearance(eye, direction).min() > 0.9 * TANGENT_MARGIN


def test_bonus_b_view_transmittance_expects_the_chapman_functions_depth():
    """A twilight ray grazing the ground (D = 7.7, 4.8 in blue), once drawn by the probe (under
    seed 16078799314275050192), has an exact transmittance 1.1% below the Chapman function's in
    blue; bonus B's solution answered (0.235167, 0.0924535, 0.00795638) in float32 on llvmpipe.
    That answer is within the test's tolerance of the value the probe expects (the Chapman
    function's depth, chapman_model), the exact one is not."""
    from framework.grading.chapman_model import in_scattering_chapman
    test = next(t for t in load_specs()["closed_form_all"].tests if t.name == "in_scattering_chapman: view transmittance")
    eye, direction = np.array([-7.889149077295692, -6.129310261234652, -1.7189950487166747]), \
        np.array([0.6995047520104744, -0.48186536027526466, -0.5277299275970182])
    t_end, scene = 3.9047918670389694, SCENE.with_sun([-0.5658719429258228, 0.577579119957418, 0.5883802379402022])
    expected = in_scattering_chapman(scene, eye, direction, 0.0, t_end)[1]
    solution = np.array([0.235167, 0.0924535, 0.00795638])
    assert np.all(np.abs(solution - expected) <= test.atol + test.rtol * np.abs(expected))
    exact = reference.in_scattering(scene, eye, direction, 0.0, t_end)[1]
    assert np.abs(solution[2] - exact[2]) > test.atol + test.rtol * exact[2]
