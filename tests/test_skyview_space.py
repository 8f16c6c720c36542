"""The sky-view table from space (skyview_space.glsl, SPACE_SIZE) and the march that fills the
framework's tables (skyview_march.glsl): the columns by the header's diamond angle, every
texel back to itself, the march against assignment 5's sum, and the frames against the
float64 reference over the displayed pixels."""
import dataclasses
import math

import numpy as np
import pytest

from framework import reference
from framework.metrics import compare
from framework.probe import Prober
from framework.scene import Method, preset
from framework.skyview import SPACE_PATH, SPACE_SIZE, camera_frame, path
from framework.uniforms import scene_uniforms


def _uniforms(scene, size=SPACE_SIZE):
    return {**scene_uniforms(scene, Method("skyview"), 1, 1), "u_skyview_frame": camera_frame(scene),
            "u_horizon_zenith_angle": 0.0, "u_skyview_size": tuple(float(s) for s in size)}


def _space_rays(scene, p, phi):
    """Unit directions from the camera of impact parameter p and azimuth phi (from the sun's
    side, in the table's frame), in float64."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    up, sunward, side = np.asarray(camera_frame(scene)).reshape(3, 3)
    sin_alpha = p / np.linalg.norm(eye)
    cos_alpha = np.sqrt(1.0 - sin_alpha ** 2)
    return (-cos_alpha[:, None] * up + sin_alpha[:, None] * (np.cos(phi)[:, None] * sunward
                                                              + np.sin(phi)[:, None] * side))


def _rows(scene, p, size=SPACE_SIZE):
    """The header's v: x = sqrt(1 - p / Ri) below the limb, sqrt((p - Ri) / T) above, each onto
    the texel centres of its half."""
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    half = size[1] / 2
    ground = p <= ri
    x = np.sqrt(np.where(ground, 1.0 - p / ri, (p - ri) / (ro - ri)))
    return 0.5 + np.where(ground, -0.5, 0.5) * (0.5 / half + x * (1.0 - 1.0 / half))


@pytest.mark.parametrize("name", ["far_away", "from_space"])
def test_columns_follow_the_diamond_angle_by_hand(ctx, solution_renderer, name):
    """u = (1 - s / (|s| + a)) / 2 onto the columns' centres: 0, 1/4, 1/2, 3/4 and 1 of the way
    at phi = 0, 45, 90, 135 and 180 degrees, the same on both sides of the sun's plane."""
    scene = preset(name)
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    phi = np.tile(np.radians([0.0, 45.0, 90.0, 135.0, 180.0, -45.0, -135.0]), 2)
    unit = np.tile([0.0, 0.25, 0.5, 0.75, 1.0, 0.25, 0.75], 2)
    p = np.repeat([0.6 * ri, ri + 0.4 * (ro - ri)], 7)
    dirs = _space_rays(scene, p, phi)
    got = Prober(ctx, solution_renderer.programs).run(
        ["skyview_space.glsl"],
        "float p = impact_parameter(u_eye, in0.xyz);\n"
        "result = vec4(skyview_space_coordinates(in0.xyz, p, p <= u_planet_radius, skyview_table_of_this_frame()), p, 0.0);",
        [np.c_[dirs, np.zeros(len(dirs))]], _uniforms(scene), textures={}, defines={"HAS_MIE": 1})
    columns = SPACE_SIZE[0]
    np.testing.assert_allclose(got[:, 0], 0.5 / columns + unit * (1.0 - 1.0 / columns), atol=1e-5)
    # float32's impact parameter from |eye| = 1000 is good to a few 1e-5 of Ri.
    np.testing.assert_allclose(got[:, 2], p, atol=1e-4 * ri)
    np.testing.assert_allclose(got[:, 1], _rows(scene, p), atol=1e-4)


def test_every_texel_of_the_table_from_space_maps_back_to_itself(ctx, solution_renderer):
    """skyview_space_direction at each texel centre of SPACE_SIZE: a unit direction with the
    impact parameter of its row, on frame[2]'s side of the sun's plane, whose coordinates are
    that centre (the ray to the centre, p = 0, has no azimuth)."""
    scene = preset("far_away")
    columns, rows = SPACE_SIZE
    u, v = (a.ravel() for a in np.meshgrid((np.arange(columns) + 0.5) / columns, (np.arange(rows) + 0.5) / rows))
    zeros = np.zeros_like(u)
    probe = Prober(ctx, solution_renderer.programs)
    common = ("float p;\n"
              "vec3 dir = skyview_space_direction(in0.xy, u_eye, skyview_table_of_this_frame(), p);\n"
              "float q = impact_parameter(u_eye, dir);\n")
    kwargs = dict(uniforms=_uniforms(scene), textures={}, defines={"HAS_MIE": 1})
    back = probe.run(["skyview_space.glsl"], common +
                     "result = vec4(skyview_space_coordinates(dir, q, in0.y < 0.5, skyview_table_of_this_frame()), p, q);",
                     [np.c_[u, v, zeros, zeros]], **kwargs)
    shape = probe.run(["skyview_space.glsl"], common + "result = vec4(length(dir), dot(dir, u_skyview_frame[2]), 0.0, 0.0);",
                      [np.c_[u, v, zeros, zeros]], **kwargs)
    np.testing.assert_allclose(shape[:, 0], 1.0, atol=1e-6)
    assert (shape[:, 1] >= -1e-6).all()
    expected_p = _rows_inverse(scene, v)
    np.testing.assert_allclose(back[:, 2], expected_p, atol=1e-5 * scene.atmosphere.radius)
    np.testing.assert_allclose(back[:, 3], back[:, 2], atol=2e-5 * np.linalg.norm(scene.camera.position))
    centre = expected_p < 1e-6 * scene.planet.radius
    assert centre.sum() == columns                       # the outermost ground row only
    np.testing.assert_allclose(back[~centre, 0], u[~centre], atol=1e-4)
    # Beside the limb float32's impact parameter (|eye| 6e-5 off from 1000 away) meets the rows'
    # square root, whose slope there is 1 / (2 x): within 2e-3 on the three rows each side of
    # the limb, 1e-4 elsewhere.
    limb = np.abs(v - 0.5) < 3.0 / rows
    np.testing.assert_allclose(back[~limb, 1], v[~limb], atol=1e-4)
    np.testing.assert_allclose(back[limb, 1], v[limb], atol=2e-3)


def _rows_inverse(scene, v, size=SPACE_SIZE):
    """p of the texel centres at v, by the header's formulas read backwards."""
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    half = size[1] / 2
    x = (np.abs(2.0 * v - 1.0) - 0.5 / half) / (1.0 - 1.0 / half)
    return np.where(v < 0.5, ri * (1.0 - x * x), ri + (ro - ri) * x * x)


MARCH = "result = skyview_march(in0.xyz, in1.xyz, in1.w, u_sun_dir, u_view_samples, in0.w > 0.5, false);"
ASSIGNMENT_5 = ("vec3 view_t;\n"
                "vec3 radiance = in_scattering_lut(in0.xyz, in1.xyz, 0.0, in1.w, u_sun_dir, u_view_samples, view_t);\n"
                "result = vec4(integral_of_radiance(radiance, in1.xyz, u_sun_dir),"
                " optical_depth_between_lut(in0.xyz, in0.xyz + in1.w * in1.xyz));")


def _segments(scene, count, seed):
    """Random view segments of the scene's camera as render.frag finds them, as (start, 1 where
    the segment ends on the ground) and (direction, length): from the air, directions over the
    whole sphere; from space, half the rays meeting the ground and half passing through the
    air beside it (impact parameters in [0, Ri] and [Ri, Ro]), at random azimuths."""
    rng = np.random.default_rng(seed)
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    if np.linalg.norm(eye) < ro:
        dirs = rng.normal(size=(count, 3))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    else:
        p = np.r_[rng.uniform(0.0, ri, count // 2), rng.uniform(ri, ro, count - count // 2)]
        dirs = _space_rays(scene, p, rng.uniform(-math.pi, math.pi, count))

    def roots(radius):
        b = dirs @ eye
        disc = b * b - (eye @ eye - radius * radius)
        root = np.sqrt(np.maximum(disc, 0.0))
        return disc > 0.0, -b - root, -b + root
    meets_air, t0, t1 = roots(ro)
    hits, g0, _ = roots(ri)
    ground = hits & (g0 > 0.0)
    start = np.maximum(t0, 0.0)
    end = np.where(ground, g0, t1)
    keep = meets_air & (end > start)
    a = eye + start[keep, None] * dirs[keep]
    return np.c_[a, ground[keep].astype(float)], np.c_[dirs[keep], end[keep] - start[keep]]


def _float64_integrals(scene, starts, rays):
    """J (the in-scattered radiance over ESun (K_R F_R + K_M F_M)) and D of the segments by the
    float64 reference."""
    a = scene.atmosphere
    radiance, transmittance = reference.in_scattering(scene, starts[:, :3], rays[:, :3], np.zeros(len(rays)),
                                                      rays[:, 3])
    c = -(rays[:, :3] @ np.asarray(scene.sun.direction, dtype=np.float64))
    scattering = (reference.rayleigh_coefficients(a) * reference.phase(c, 0.0)[:, None]
                  + a.mie * reference.phase(c, a.mie_g)[:, None])
    return radiance / (a.sun_intensity * scattering), -np.log(transmittance[:, 0]) / reference.extinction(a)[0]


# Mean relative error of J against the float64 reference over 300 segments (N = 16): the
# framework's march at most this much above assignment 5's (in_scattering_lut, the view's
# depths by the table's subtraction) on the rays to the ground and on the others. Measured
# (march / assignment 5): sunset 0.185% / 0.181% to the ground, 0.074% / 0.093% the others;
# noon_horizon 0.004% / 0.003%, 0.26% / 0.28%; from space beside the planet from_space 0.32% /
# 0.48%, far_away 0.45% / 0.56%.
MARCH_ALLOWANCE = 1e-4


def marches(ctx, solution_renderer, scene, starts, rays):
    """A function that runs a march's probe body over the segments on the scene's optical-depth
    table, with the sky-view method's uniforms."""
    table = solution_renderer.tables.get(scene, Method("skyview").table_size)
    probe = Prober(ctx, solution_renderer.programs)
    includes = ["skyview_march.glsl", "scattering_lut.glsl", "scattered_sunlight.glsl"]
    kwargs = dict(uniforms=scene_uniforms(scene, Method("skyview"), 1, 1),
                  textures={"u_optical_depth_table": table}, defines={"HAS_MIE": 1})
    return lambda body: probe.run(includes, body, [starts, rays], **kwargs)


@pytest.mark.parametrize("name", ["sunset", "twilight", "noon_horizon", "from_space", "far_away"])
def test_march_against_float64_beside_assignment_5(ctx, solution_renderer, name):
    """skyview_march's J against the float64 reference is as near as assignment 5's sum at the
    same N, nearer from space beside the planet (where the table's subtraction loses the small
    depth near the entry), and its D is optical_depth_between_lut's (the same two reads; from
    the top of the air one read)."""
    scene = preset(name)
    starts, rays = _segments(scene, 300, seed=19)
    ground = starts[:, 3] > 0.5
    assert 0.2 < ground.mean() < 0.8                       # rays to the ground and rays past it
    march = marches(ctx, solution_renderer, scene, starts, rays)
    own, textbook = march(MARCH), march(ASSIGNMENT_5)
    assert np.isfinite(own).all() and (own >= 0.0).all()
    np.testing.assert_allclose(own[:, 3], textbook[:, 3], rtol=1e-4)
    integral, depth = _float64_integrals(scene, starts, rays)
    np.testing.assert_allclose(own[:, 3], depth, rtol=0.02)
    floor = 1e-3 * integral.max()

    def error(got, group):
        return (np.abs(got[group, :3] - integral[group]) / np.maximum(integral[group], floor)).mean()
    for group in (ground, ~ground):
        assert error(own, group) <= error(textbook, group) + MARCH_ALLOWANCE
    if path(scene) == SPACE_PATH:
        assert error(own, ~ground) < error(textbook, ~ground)
        # From the top the far end's path holds no air: one read gives the same D, to what the
        # table holds beside the top for a start float32 puts a rounding inside (under 1e-5).
        from_top = march(MARCH.replace(", false);", ", true);"))
        np.testing.assert_array_equal(from_top[:, :3], own[:, :3])
        np.testing.assert_allclose(from_top[:, 3], own[:, 3], rtol=0.0, atol=1e-5)


@pytest.mark.parametrize("scale_height", [2e-3, 0.02])
@pytest.mark.parametrize("name", ["sunset", "from_space"])
def test_march_at_small_scale_heights_is_finite_and_as_near_as_assignment_5s(ctx, solution_renderer, name,
                                                                            scale_height):
    """Down to the smallest accepted H0, where a step falls by many scale heights and neither
    march resolves the density (both about 50% off at 2e-3, 11-15% at 0.02), the framework's
    march stays finite and non-negative and within a hair of assignment 5's error."""
    base = preset(name)
    scene = dataclasses.replace(base, atmosphere=dataclasses.replace(base.atmosphere, scale_height=scale_height))
    starts, rays = _segments(scene, 300, seed=19)
    march = marches(ctx, solution_renderer, scene, starts, rays)
    own, textbook = march(MARCH), march(ASSIGNMENT_5)
    assert np.isfinite(own).all() and (own >= 0.0).all()
    integral, _ = _float64_integrals(scene, starts, rays)
    floor = 1e-3 * integral.max()

    def error(got):
        return (np.abs(got[:, :3] - integral) / np.maximum(integral, floor)).mean()
    assert error(own) <= error(textbook) + 0.005


# Mean relative error over the displayed pixels at 96x72 against the float64 reference: the
# table from space at most this much above the per-pixel ray march it replaces (assignment 5's
# in_scattering_lut at the same N = 16), and under the methods' stated 1%.
SPACE_ALLOWANCE = 0.0005


@pytest.mark.parametrize("name", ["from_space", "far_away"])
def test_table_from_space_is_as_accurate_as_the_march_it_replaces(solution_renderer, float64_renders, name):
    scene = preset(name)
    assert path(scene) == SPACE_PATH
    size = (96, 72)
    truth = float64_renders(scene, *size)
    own = compare(solution_renderer.render(scene, Method("skyview"), *size).hdr, truth, scene.exposure)
    assert solution_renderer.pre_passes["skyview"].last_size == SPACE_SIZE
    march = compare(solution_renderer.render(scene, Method("lut"), *size).hdr, truth, scene.exposure)
    assert own.non_finite == 0 and own.mean_relative < 0.01, own
    assert own.mean_relative <= march.mean_relative + SPACE_ALLOWANCE, (own, march)
    assert math.isfinite(own.p99_relative)
