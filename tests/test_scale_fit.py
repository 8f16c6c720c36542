"""The scale() polynomial fitted to any atmosphere, against O'Neil's and the float64 truth."""
import dataclasses
import math

import numpy as np
import pytest

from framework import reference
from framework.metrics import compare
from framework.probe import Prober
from framework.scale_fit import (ONEIL_COEFFICIENTS, curve_error, fit_for_scene, fit_scale,
                                 grows_past_the_horizon, scale_curve, sea_level_optical_depth)
from framework.scene import Atmosphere, Method, Planet, Scene, SceneError, preset
from framework.uniforms import ONEIL_SCALE_FIT, scene_uniforms

EARTH = preset("real_earth")
EARTH_RATIO = EARTH.thickness / EARTH.planet.radius
ANGLES = np.radians(np.linspace(0.0, 90.0, 361))


def test_sea_level_optical_depth_is_exact_straight_up_and_converged():
    for h0 in (0.1, 0.25, 0.5, 8 / 60):
        d = sea_level_optical_depth(h0, 0.025, np.array([0.0]))[0]
        assert d == pytest.approx(h0 * (1 - math.exp(-1 / h0)), rel=1e-12)
    horizontal = np.array([math.pi / 2])
    for h0, ratio in ((0.25, 0.025), (EARTH.atmosphere.scale_height, EARTH_RATIO)):
        shell = Scene(planet=Planet(radius=10.0),
                      atmosphere=Atmosphere(radius=10.0 * (1 + ratio), scale_height=h0))
        finer = reference.optical_depth_to_top(shell, np.array([[0.0, 10.0, 0.0]]),
                                               np.array([[1.0, 0.0, 0.0]]), 1024)[0]
        assert sea_level_optical_depth(h0, ratio, horizontal)[0] == pytest.approx(finer, rel=1e-10)


def test_the_fit_for_oneils_atmosphere_reproduces_his_curve():
    """H0 = 0.25, T/Ri = 0.025 is what O'Neil fitted: the refit lands on his curve."""
    fitted = fit_scale(0.25, 0.025)
    cosines = np.cos(ANGLES)
    ours, his = scale_curve(fitted, 0.25, cosines), scale_curve(ONEIL_COEFFICIENTS, 0.25, cosines)
    assert np.max(np.abs(ours / his - 1)) < 0.02
    assert fitted[0] == pytest.approx(ONEIL_COEFFICIENTS[0], abs=0.01)       # scale(1) = H0 e^c0
    mine, oneil = curve_error(fitted, 0.25, 0.025), curve_error(ONEIL_COEFFICIENTS, 0.25, 0.025)
    assert mine.max_relative <= oneil.max_relative < 0.025                    # 1.6% against 2.4%


@pytest.mark.parametrize("h0, ratio, bound", [(0.1, 0.025, 0.05), (0.25, 0.025, 0.02),
                                              (0.5, 0.025, 0.01), (8 / 60, 60 / 6360, 0.08)])
def test_fits_for_other_atmospheres_beat_oneils(h0, ratio, bound):
    fitted = fit_scale(h0, ratio)
    mine, oneil = curve_error(fitted, h0, ratio), curve_error(ONEIL_COEFFICIENTS, h0, ratio)
    assert mine.max_relative < bound
    assert mine.max_relative < oneil.max_relative
    assert grows_past_the_horizon(fitted, h0)        # the closed form's approximate shadow stays


def test_minimax_weights_lower_the_largest_error_of_plain_least_squares():
    for h0, ratio in ((0.1, 0.025), (8 / 60, 60 / 6360)):
        plain = curve_error(fit_scale(h0, ratio, minimax=False), h0, ratio)
        minimax = curve_error(fit_scale(h0, ratio), h0, ratio)
        assert minimax.max_relative < plain.max_relative


def test_the_fit_depends_only_on_the_proportions():
    metres = dataclasses.replace(
        EARTH, planet=dataclasses.replace(EARTH.planet, radius=6.36e6),
        atmosphere=dataclasses.replace(EARTH.atmosphere, radius=6.42e6),
        camera=dataclasses.replace(EARTH.camera, position=(0.0, 6.361e6, 0.0)))
    assert fit_for_scene(metres) == pytest.approx(fit_for_scene(EARTH), rel=1e-6, abs=1e-9)
    assert fit_for_scene(preset("noon_horizon")) == fit_scale(0.25, 0.025)


def test_the_method_passes_the_fitted_coefficients_as_the_uniform():
    assert scene_uniforms(EARTH, Method("closed", 8), 4, 4)["u_scale_fit"] == ONEIL_SCALE_FIT
    fitted = scene_uniforms(EARTH, Method("closed", 8, scale_fit="fitted"), 4, 4)["u_scale_fit"]
    assert fitted == fit_for_scene(EARTH) and len(fitted) == 5
    assert Method("closed", 8, scale_fit="fitted").label == "closed N=8 fit=fitted"
    with pytest.raises(SceneError, match="scale fit"):
        Method("closed", scale_fit="mine")


def test_the_shader_evaluates_the_fitted_curve(ctx, solution_renderer):
    method = Method("closed", 8, scale_fit="fitted")
    uniforms = scene_uniforms(EARTH, method, 1, 1)
    cosines = np.cos(np.radians(np.linspace(0.0, 100.0, 64)))
    inputs = np.zeros((len(cosines), 4))
    inputs[:, 0] = cosines
    got = Prober(ctx, solution_renderer.programs).run(
        ["scattering_closed_form.glsl"], "result.x = scale(in0.x);", [inputs], uniforms)[:, 0]
    expected = scale_curve(uniforms["u_scale_fit"], EARTH.atmosphere.scale_height, cosines)
    assert got == pytest.approx(expected, rel=1e-4)


def test_fitted_closed_form_on_the_real_earth_is_much_better_than_oneils(solution_renderer):
    size = (64, 48)
    truth = reference.render(EARTH, *size)
    errors = {fit: compare(solution_renderer.render(EARTH, Method("closed", 64, scale_fit=fit), *size).hdr,
                           truth, EARTH.exposure) for fit in ("oneil", "fitted")}
    assert errors["fitted"].mean_relative < 0.05                       # measured 3%
    assert errors["oneil"].mean_relative > 3 * errors["fitted"].mean_relative   # measured 14%
    assert errors["fitted"].p99_relative < errors["oneil"].p99_relative


def test_a_program_reading_part_of_the_coefficients_gets_them(ctx):
    # The compiler shortens u_scale_fit to the highest element read: writing all five to a
    # program that reads only c1 was an error that failed a submission's every test.
    from framework.uniforms import set_uniforms
    program = ctx.program(vertex_shader="#version 330 core\nvoid main() { gl_Position = vec4(0.0); }",
                         fragment_shader="#version 330 core\nuniform float u_scale_fit[5];\nout vec4 o;\n"
                                         "void main() { o = vec4(u_scale_fit[1]); }")
    assert program["u_scale_fit"].array_length == 2
    set_uniforms(program, {"u_scale_fit": (-0.00287, 0.459, 3.83, -6.80, 5.25)})
    assert program["u_scale_fit"].value == pytest.approx([-0.00287, 0.459])
