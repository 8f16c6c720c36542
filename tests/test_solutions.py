"""The reference GLSL solutions against the float64 reference, and against exact values."""
import dataclasses
import math

import numpy as np
import pytest

from framework.methods import names as method_names
from framework.metrics import compare
from framework.probe import Prober
from framework.programs import scene_defines
from framework.scene import METHODS, Method, preset, preset_names
from framework.uniforms import scene_uniforms

SIZE = (64, 48)

# Mean relative error over the displayed pixels (metrics.compare) against the float64 reference
# at N = M = 64 (the LUT at 64 x 256 texels), as measured on llvmpipe, with headroom. The slow
# integral and the LUT are within 0.5% everywhere but at twilight (0.50% and 0.55% there: the
# dim pixels beside the planet's shadow, which the nested sums cut at their sample points). The
# closed form is only as good as O'Neil's fit: it has no explicit planet shadow (twilight,
# terminator, the far side of the limb) and was fitted for H0 = 0.25 and T/Ri = 0.025 (the real
# Earth has 0.133 and 0.0094); measured 0.30 far_away, 0.68 terminator, 1.33 twilight.
CLOSED_FORM_TOLERANCE = {
    "noon_horizon": 0.01, "grazing": 0.01, "into_the_sun": 0.01, "sunset": 0.02,
    "from_space": 0.03, "far_away": 0.40, "top_of_atmosphere": 0.12, "terminator": 0.90,
    "real_earth": 0.20, "twilight": 2.0,
}
TOLERANCE = {"slow": 0.005, "lut": 0.005}
TWILIGHT_TOLERANCE = 0.008


@pytest.fixture(scope="module")
def truths(float64_renders):
    return {name: float64_renders(preset(name), *SIZE) for name in preset_names()}


def test_every_preset_has_a_closed_form_tolerance():
    assert set(CLOSED_FORM_TOLERANCE) == set(preset_names())


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", preset_names())
def test_solution_matches_the_float64_reference(solution_renderer, truths, name, method):
    scene = preset(name)
    frame = solution_renderer.render(scene, Method(method, 64, 64), *SIZE)
    error = compare(frame.hdr, truths[name], scene.exposure)
    bound = (CLOSED_FORM_TOLERANCE[name] if method == "closed"
             else TWILIGHT_TOLERANCE if name == "twilight" else TOLERANCE[method])
    assert error.non_finite == 0
    assert error.mean_relative < bound, f"{name} {method}: {error}"


@pytest.mark.parametrize("samples", [1, 2, 16])
@pytest.mark.parametrize("method", method_names())       # the course's and the framework's own
def test_no_nan_inf_or_negative_radiance_on_any_preset(solution_renderer, method, samples):
    for name in preset_names():
        hdr = solution_renderer.render(preset(name), Method(method, samples, samples), 48, 36).hdr
        assert np.isfinite(hdr).all(), f"{name} {method} N={samples}"
        assert (hdr >= 0).all(), f"{name} {method} N={samples}"


def test_rendering_is_bit_identical_twice(solution_renderer):
    for method in METHODS:
        first = solution_renderer.render(preset("from_space"), Method(method, 8, 8), *SIZE).hdr.copy()
        second = solution_renderer.render(preset("from_space"), Method(method, 8, 8), *SIZE).hdr
        assert np.array_equal(first, second)


def test_image_orientation_sky_up_ground_down(solution_renderer):
    """Row 0 is the top: at sea level looking at the horizon, the top rows are sky (blue
    dominates) and the bottom rows are ground lit by the sun (terrain albedo is not blue)."""
    hdr = solution_renderer.render(preset("noon_horizon"), Method("slow", 8, 8), *SIZE).hdr
    top, bottom = hdr[:4].mean(axis=(0, 1)), hdr[-4:].mean(axis=(0, 1))
    assert top[2] > top[0] and not np.allclose(top, bottom, rtol=0.1)


@pytest.fixture(scope="module")
def prober(ctx, solution_renderer):
    return Prober(ctx, solution_renderer.programs)


def test_ray_sphere_exact_distances(prober):
    cases = [  # origin, direction, radius, expected (t0, t1), by hand
        ((0, 10, -50), (0, 0, 1), 10, (50, 50)),                    # tangent
        ((0, 0, 0), (0.6, 0, 0.8), 10, (-10, 10)),                  # centre, inside
        ((0, 0, 3), (0, 0, 1), 5, (-8, 2)),                         # inside, off centre
        ((0, 0, 20), (0, 0, 1), 10, (-30, -10)),                    # sphere behind
        ((0, 20, 0), (1, 0, 0), 10, (-1, -1)),                      # miss
        ((0, 0, 1e5), (0, 0, -1), 10, (1e5 - 10, 1e5 + 10)),         # far camera, 1e4 Ri
        ((0, 6, 1e5), (0, 0, -1), 10, (1e5 - 8, 1e5 + 8)),           # far camera, off axis
        ((0, 10, 0), (0, 1, 0), 10, (-20, 0)),                       # on the sphere, outwards
        ((0, 10, 0), (0, -1, 0), 10, (0, 20)),                       # on the sphere, inwards
    ]
    origins = [(*o, r) for o, _, r, _ in cases]
    directions = [(*d, 0) for _, d, _, _ in cases]
    result = prober.run(["ray_sphere.glsl"], "result.xy = ray_sphere(in0.xyz, in1.xyz, in0.w);",
                        [np.array(origins), np.array(directions)])
    for (o, d, r, expected), got in zip(cases, result[:, :2]):
        assert got == pytest.approx(expected, rel=2e-7, abs=2e-5), (o, d, r)


def test_vertical_optical_depth_is_exact(prober, solution_renderer):
    """D(sea level -> top, straight up) = H0 (1 - exp(-1/H0)) in units of T."""
    for h0 in (0.25, 0.1, 8 / 60):
        scene = preset("noon_horizon").with_atmosphere(scale_height=h0)
        uniforms = scene_uniforms(scene, Method("slow"), 1, 1)
        exact = h0 * (1 - math.exp(-1 / h0))
        ground = np.array([[0.0, 10.0, 0.0, 0.0]])
        slow = prober.run(["scattering_slow.glsl"], "result.x = optical_depth_to_sun_slow("
                          "in0.xyz, vec3(0, 1, 0), 2048);", [ground], uniforms)[0, 0]
        assert slow == pytest.approx(exact, rel=1e-4)
        table = solution_renderer.tables.get(scene, Method.table_size)
        lut = prober.run(["scattering_lut.glsl"], "result.x = optical_depth_lut(in0.xyz, vec3(0, 1, 0));",
                         [ground], uniforms, {"u_optical_depth_table": table})[0, 0]
        assert lut == pytest.approx(exact, rel=1e-4)
    # O'Neil's fit at the zenith, for the H0 it was made for: scale(1) = 0.25 exp(-0.00287).
    scene = preset("noon_horizon")
    closed = prober.run(["scattering_closed_form.glsl"], "result.x = scale(in0.x);",
                        [np.array([[1.0, 0, 0, 0]])], scene_uniforms(scene, Method("closed"), 1, 1))[0, 0]
    assert closed == pytest.approx(0.25 * math.exp(-0.00287), rel=1e-6)
    assert closed == pytest.approx(0.25 * (1 - math.exp(-4)), rel=0.02)


def test_lut_is_built_only_for_the_lut_method_and_once_per_atmosphere(ctx):
    from framework.renderer import Renderer
    renderer = Renderer(ctx)
    scene = preset("sunset")
    renderer.render(scene, Method("slow", 2, 2), 8, 8)
    renderer.render(scene, Method("closed", 2), 8, 8)
    assert renderer.tables.builds == 0
    renderer.render(scene, Method("lut", 2), 8, 8)
    renderer.render(scene.with_camera(fov_y=30.0), Method("lut", 4), 8, 8)
    assert renderer.tables.builds == 1
    renderer.render(scene.with_atmosphere(scale_height=0.2), Method("lut", 2), 8, 8)
    assert renderer.tables.builds == 2


def test_programs_are_specialised_to_the_scene():
    sky = dataclasses.replace(preset("sunset"), planet=dataclasses.replace(preset("sunset").planet, terrain=False))
    assert "HAS_TERRAIN" not in scene_defines(sky, Method("slow"))
    assert "HAS_TERRAIN" in scene_defines(preset("from_space"), Method("slow"))
    assert "HAS_MIE" not in scene_defines(preset("sunset").with_atmosphere(mie=0.0), Method("lut"))
    assert scene_defines(preset("sunset"), Method("lut"))["METHOD_LUT"] == 1


def test_a_viewport_anywhere_in_the_framebuffer_renders_the_same_image(ctx, solution_renderer):
    """The demo's split view draws into viewports that do not start at (0, 0)."""
    scene, method = preset("from_space"), Method("closed", 4)
    full = solution_renderer.render(scene, method, 32, 24).hdr
    target = ctx.framebuffer(color_attachments=[ctx.texture((80, 60), 4, dtype="f4")])
    target.viewport = (20, 10, 32, 24)
    solution_renderer.draw(scene, method, target)
    data = target.read(viewport=(20, 10, 32, 24), components=4, dtype="f4")
    offset = np.frombuffer(data, dtype=np.float32).reshape(24, 32, 4)[::-1, :, :3]
    assert np.array_equal(offset, full)
