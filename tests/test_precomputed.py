"""The precomputed methods (Bruneton's single-scattering table, Hillaire's sky-view table)
against the float64 reference."""
import math

import numpy as np
import pytest

from framework import reference
from framework.gl_context import make_current
from framework.metrics import compare
from framework.precomputed import DEFAULT_TABLE, TableSize, smallest_sun_cosine, table_uniforms
from framework.probe import Prober
from framework.renderer import Renderer, TABLE_UNIT
from framework.scene import Method, SceneError, preset, preset_names
from framework.skyview import MARCH_PATH, SPACE_PATH, TABLE_PATH, camera_frame, path
from framework.uniforms import scene_uniforms

SIZE = (64, 48)
# Mean relative error over the displayed pixels against the float64 reference at 64x48, about
# twice what llvmpipe gives (framework/bench/precomputed.py; framework/METHODS.md, "After O'Neil: precomputed methods"); the
# methods' stated bound is 1% (terminator: 0.80% at 64x48, its night side's few lit pixels;
# real_earth: 0.74%, its sun on the horizon, held to the stated 1%).
PRECOMPUTED_BOUND = {"noon_horizon": 0.0015, "twilight": 0.01, "terminator": 0.016,
                     "from_space": 0.001, "real_earth": 0.01}
SKYVIEW_BOUND = {"noon_horizon": 0.004, "sunset": 0.002, "twilight": 0.01, "into_the_sun": 0.004}
PRECOMPUTED_PRESETS = tuple(PRECOMPUTED_BOUND)
SKYVIEW_PRESETS = tuple(SKYVIEW_BOUND)


@pytest.fixture(scope="module")
def truths(float64_renders):
    names = sorted(set(PRECOMPUTED_PRESETS) | set(SKYVIEW_PRESETS))
    return {name: float64_renders(preset(name), *SIZE) for name in names}


@pytest.mark.parametrize("name", PRECOMPUTED_PRESETS)
def test_precomputed_table_matches_the_float64_reference(solution_renderer, truths, name):
    scene = preset(name)
    frame = solution_renderer.render(scene, Method("precomputed"), *SIZE)
    error = compare(frame.hdr, truths[name], scene.exposure)
    assert error.non_finite == 0
    assert error.mean_relative < PRECOMPUTED_BOUND[name], f"{name}: {error}"


@pytest.mark.parametrize("name", SKYVIEW_PRESETS)
def test_skyview_table_matches_the_float64_reference_on_the_ground(solution_renderer, truths, name):
    scene = preset(name)
    assert path(scene) == TABLE_PATH
    frame = solution_renderer.render(scene, Method("skyview"), *SIZE)
    error = compare(frame.hdr, truths[name], scene.exposure)
    assert error.mean_relative < SKYVIEW_BOUND[name], f"{name}: {error}"


@pytest.mark.parametrize("method", ("precomputed", "skyview"))
def test_no_nan_inf_or_negative_radiance_on_any_preset(solution_renderer, method):
    for name in preset_names():
        hdr = solution_renderer.render(preset(name), Method(method), 32, 24).hdr
        assert np.isfinite(hdr).all() and (hdr >= 0.0).all(), name


def test_skyview_at_the_top_of_the_atmosphere_is_the_ray_march(solution_renderer):
    """Above the table's altitude, up to the top of the atmosphere, the sky-view method is the
    LUT's ray march, pixel for pixel."""
    scene = preset("top_of_atmosphere")
    assert path(scene) == MARCH_PATH
    skyview = solution_renderer.render(scene, Method("skyview"), 32, 24).hdr
    assert solution_renderer.pre_passes["skyview"].last_path == MARCH_PATH
    march = solution_renderer.render(scene, Method("lut"), 32, 24).hdr
    np.testing.assert_array_equal(skyview, march)


# Mean relative error over the displayed pixels at 64x48 of the sky-view table from space, about
# 1.5x what llvmpipe gives (0.33%, 0.09%, 0.45%); the ray march it replaces gives 0.27%, 0.10%,
# 0.55% there at the same N = 16.
SKYVIEW_SPACE_BOUND = {"far_away": 0.005, "from_space": 0.0015, "terminator": 0.007}


@pytest.mark.parametrize("name", tuple(SKYVIEW_SPACE_BOUND))
def test_skyview_table_from_space_matches_the_float64_reference(solution_renderer, name):
    scene = preset(name)
    assert path(scene) == SPACE_PATH
    frame = solution_renderer.render(scene, Method("skyview"), *SIZE)
    assert solution_renderer.pre_passes["skyview"].last_path == SPACE_PATH
    error = compare(frame.hdr, reference.render(scene, *SIZE), scene.exposure)
    assert error.non_finite == 0
    assert error.mean_relative < SKYVIEW_SPACE_BOUND[name], f"{name}: {error}"


def test_skyview_space_mapping_by_hand_and_round_trip(ctx, solution_renderer):
    """skyview_space.glsl: the rows' ends are the ray to the centre (p = 0), the limb of the
    ground (p = Ri, from both halves) and the top of the air (p = Ro); every texel's direction
    has the impact parameter its row says and maps back to the texel (the ray to the centre
    to its row: it has no azimuth)."""
    scene = preset("far_away")
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    columns, rows = 12, 8
    u = (np.arange(columns) + 0.5) / columns
    v = np.r_[0.5 / rows, 0.5 - 0.5 / rows, 0.5 + 0.5 / rows, 1.0 - 0.5 / rows]
    uu, vv = (a.ravel() for a in np.meshgrid(u, v))
    uniforms = {**scene_uniforms(scene, Method("skyview"), 1, 1), "u_skyview_frame": camera_frame(scene),
                "u_horizon_zenith_angle": 0.0, "u_skyview_size": (float(columns), float(rows))}
    got = Prober(ctx, solution_renderer.programs).run(
        ["skyview_space.glsl"],
        "float p;\n"
        "vec3 dir = skyview_space_direction(in0.xy, u_eye, skyview_table_of_this_frame(), p);\n"
        "float q = impact_parameter(u_eye, dir);\n"
        "result = vec4(skyview_space_coordinates(dir, q, in0.y < 0.5, skyview_table_of_this_frame()), p, q);",
        [np.c_[uu, vv, np.zeros_like(uu), np.zeros_like(uu)]], uniforms,
        textures={}, defines={"HAS_MIE": 1})
    # By the header's formulas: x = 1 at the outer texel centres of each half, 0 at the inner.
    expected_p = np.select([vv < 0.25, vv < 0.5, vv < 0.75], [0.0, ri, ri], ro)
    np.testing.assert_allclose(got[:, 2], expected_p, atol=1e-5 * ro)
    np.testing.assert_allclose(got[:, 3], got[:, 2], atol=2e-5 * np.linalg.norm(eye))
    centre = expected_p == 0.0            # the ray to the centre: every azimuth is the same ray
    np.testing.assert_allclose(got[~centre, 0], uu[~centre], atol=1e-4)
    # At the limb the rows' square root meets float32's impact parameter (|eye| 6e-8 off, 1e-3
    # of Ri's square root from 1000 away): the texel found is off by under 2e-3 there.
    limb = expected_p == ri
    np.testing.assert_allclose(got[~limb, 1], vv[~limb], atol=1e-4)
    np.testing.assert_allclose(got[limb, 1], vv[limb], atol=2e-3)


def test_scattering_table_is_built_once_per_atmosphere(ctx):
    renderer = Renderer(ctx)
    tables = renderer.pre_passes["precomputed"]
    renderer.render(preset("noon_horizon"), Method("slow", 2, 2), 8, 8)
    assert tables.builds == 0
    for name in ("noon_horizon", "sunset", "twilight"):       # one atmosphere, three views
        renderer.render(preset(name), Method("precomputed"), 8, 8)
    assert tables.builds == 1
    renderer.render(preset("real_earth"), Method("precomputed"), 8, 8)
    assert tables.builds == 2
    renderer.render(preset("sunset"), Method("precomputed"), 8, 8)
    assert tables.builds == 2


def test_skyview_table_is_rendered_every_frame_but_on_the_ray_march(ctx):
    renderer = Renderer(ctx)
    skyview = renderer.pre_passes["skyview"]
    for name in ("noon_horizon", "noon_horizon", "from_space", "top_of_atmosphere"):
        renderer.render(preset(name), Method("skyview"), 8, 8)
    assert skyview.builds == 3
    assert not renderer.repeat_frame_passes(Method("skyview"))      # the ray march: nothing to draw
    renderer.render(preset("sunset"), Method("skyview"), 8, 8)
    assert renderer.repeat_frame_passes(Method("skyview")) and skyview.builds == 5
    assert not renderer.repeat_frame_passes(Method("precomputed"))


def test_smallest_sun_cosine_by_hand():
    # Ri / Ro = cos 10 deg: the sun's zenith angle may reach 90 + 3 * 10 = 120 degrees.
    assert smallest_sun_cosine(math.cos(math.radians(10.0)), 1.0) == pytest.approx(-0.5, abs=1e-12)
    assert smallest_sun_cosine(0.1, 1.0) == -1.0


def test_rays_with_the_sun_below_the_smallest_cosine_are_dark():
    """No sample of a ray that starts with mu_s under the bound is sunlit (float64 reference)."""
    scene = preset("noon_horizon")
    ri, ro = scene.planet.radius, scene.atmosphere.radius
    sun = np.asarray(scene.sun.direction)
    bound = smallest_sun_cosine(ri, ro)
    rng = np.random.default_rng(7)
    dirs = rng.normal(size=(400, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    # Start points at random altitudes with the sun's cosine just under the bound.
    side = np.cross(sun, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    mu_s = bound - 1e-3
    up = mu_s * sun + math.sqrt(1.0 - mu_s * mu_s) * side
    eye = up * rng.uniform(ri, ro, size=(400, 1))
    t_air = reference.ray_sphere(eye, dirs, ro)[1]
    t_ground = reference.ray_sphere(eye, dirs, ri)[0]
    hits = np.isfinite(t_ground) & (t_ground > 0)
    t_end = np.where(hits, t_ground, t_air)
    radiance, _ = reference.in_scattering(scene, eye, dirs, np.zeros(400), np.maximum(t_end, 0.0))
    assert np.all(radiance == 0.0)


def test_segment_ending_in_the_air_by_the_subtraction_trick(ctx, solution_renderer):
    """J(pa -> pb) = J(pa -> end) - exp(-t(pa pb)) J(pb -> end), against the reference's
    integral over the same segments (rays up, down to the ground and along the horizon)."""
    scene = preset("sunset")
    make_current(ctx)
    renderer = solution_renderer
    method = Method("precomputed")
    optical_depth = renderer.tables.get(scene, method.table_size, "lut_build.frag")
    optical_depth.use(TABLE_UNIT)        # the table's build reads it
    table = renderer.pre_passes["precomputed"].get(scene, method.table_size)
    eye = np.array([0.0, 10.02, 0.0])
    dirs = np.array([[0.0, 1.0, 0.0], [0.3, 0.5, -0.8], [0.0, 0.02, -1.0], [0.0, -0.03, -1.0],
                     [0.5, -0.4, -0.7], [-0.9, 0.1, 0.3]])
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    t_air = reference.ray_sphere(eye, dirs, scene.atmosphere.radius)[1]
    t_ground = reference.ray_sphere(eye, dirs, scene.planet.radius)[0]
    t_full = np.where(np.isfinite(t_ground) & (t_ground > 0), t_ground, t_air)
    t_end = 0.4 * t_full
    expected, _ = reference.in_scattering(scene, eye, dirs, np.zeros(len(dirs)), t_end)
    inputs = [np.c_[np.tile(eye, (len(dirs), 1)), np.zeros(len(dirs))], np.c_[dirs, t_end]]
    uniforms = {**scene_uniforms(scene, method, 1, 1), **table_uniforms(scene, DEFAULT_TABLE)}
    got = Prober(ctx, renderer.programs).run(
        ["precomputed_scattering.glsl"],
        "vec3 view_transmittance;\n"
        "result = vec4(in_scattering_precomputed(in0.xyz, in1.xyz, 0.0, in1.w, u_sun_dir, view_transmittance), 1.0);",
        inputs, uniforms, {"u_optical_depth_table": optical_depth, "u_scattering_table": table}, defines={"HAS_MIE": 1})[:, :3]
    np.testing.assert_allclose(got, expected, rtol=0.01)


def test_the_bench_timer_draws_what_the_renderer_draws(ctx, solution_renderer):
    """atmos bench's frame timer binds outside its clock and draws the sky-view table again
    inside it; its images must be the renderer's."""
    from framework.bench.timing import FrameTimer, Job
    timer = FrameTimer(ctx, warmup=1, frames=1)
    scene = preset("sunset")
    for method in (Method("precomputed"), Method("skyview", 6)):
        timer.time_jobs([Job(solution_renderer, scene, method, 24, 16),
                         Job(solution_renderer, preset("from_space"), Method("skyview", 2), 8, 8)])
        drawn = np.frombuffer(timer.framebuffer(24, 16).read(components=4, dtype="f4"), np.float32)
        drawn = drawn.reshape(16, 24, 4)[::-1, :, :3]
        assert np.array_equal(drawn, solution_renderer.render(scene, method, 24, 16).hdr), method.label
    timer.release()


def test_table_sizes_are_checked_with_a_message():
    with pytest.raises(SceneError, match="mu size must be even"):
        TableSize(mu=63)
    with pytest.raises(SceneError, match="nu size must be an integer"):
        TableSize(nu=1)
