"""The framework's own sky-view mapping (skyview_mapping.glsl): its texels by the header's
formulas, its inverse, its accuracy against bonus C's, and the bonus form the grader renders."""
import math

import numpy as np
import pytest

from framework import reference
from framework.layout import SOLUTIONS_DIR
from framework.metrics import compare
from framework.probe import Prober
from framework.renderer import Renderer
from framework.scene import Method, SceneError, preset
from framework.skyview import (MAPPED_SIZE, SKYVIEW_SIZE, camera_frame, horizon_zenith_angle, latitude_unit,
                               mapping_uniforms)
from framework.uniforms import scene_uniforms


def _uniforms(scene, size=MAPPED_SIZE):
    return {**scene_uniforms(scene, Method("skyview"), 1, 1), **mapping_uniforms(scene, size)}


def _texels(ctx, renderer, scene, dirs):
    rows = np.c_[dirs, np.zeros(len(dirs))]
    return Prober(ctx, renderer.programs).run(
        ["skyview_mapping.glsl"], "result.xy = skyview_texel(in0.xyz);", [rows], _uniforms(scene))[:, :2]


def _expected_texels(scene, dirs, meets_ground, size=MAPPED_SIZE):
    """The header's formulas in float64: u = (1 - s) / 2 and x from the cosine's distance from
    the horizon's, each onto its texel centres."""
    frame = np.asarray(camera_frame(scene)).reshape(3, 3)
    c, s = dirs @ frame[0], dirs @ frame[1]
    c_h = math.cos(horizon_zenith_angle(scene))
    x = np.sqrt(np.clip(np.where(meets_ground, (c_h - c) / (1 + c_h), (c - c_h) / (1 - c_h)), 0.0, 1.0))
    columns, rows = size
    half = rows / 2
    u = 0.5 / columns + (0.5 - 0.5 * s) * (1.0 - 1.0 / columns)
    v = 0.5 + np.where(meets_ground, -0.5, 0.5) * (0.5 / half + x * (1.0 - 1.0 / half))
    return np.c_[u, v]


def test_texels_of_the_poles_the_horizon_and_the_suns_plane(ctx, solution_renderer):
    scene = preset("sunset")
    frame = np.asarray(camera_frame(scene)).reshape(3, 3)
    up, sunward, side = frame
    horizon = horizon_zenith_angle(scene)
    below, above = horizon + 1e-5, horizon - 1e-5
    dirs = np.array([up, -up, sunward, -sunward, side,
                     math.cos(above) * up + math.sin(above) * sunward,
                     math.cos(below) * up + math.sin(below) * side])
    ground = np.array([False, True, False, False, False, False, True])
    got = _texels(ctx, solution_renderer, scene, dirs)
    columns, rows = MAPPED_SIZE
    # By hand: the zenith and nadir are the outer rows' centres in the middle column (s = 0);
    # the horizontal towards the sun the first column, away from it the last.
    np.testing.assert_allclose(got[0], [0.5, 1 - 0.5 / rows], atol=2e-6)
    np.testing.assert_allclose(got[1], [0.5, 0.5 / rows], atol=2e-6)
    np.testing.assert_allclose(got[2:5, 0], [0.5 / columns, 1 - 0.5 / columns, 0.5], atol=2e-6)
    # 1e-5 rad beside the horizon: within a row of its side's first row, never across it.
    assert 0.5 + 0.5 / rows <= got[5, 1] < 0.5 + 1.5 / rows
    assert 0.5 - 1.5 / rows < got[6, 1] <= 0.5 - 0.5 / rows
    np.testing.assert_allclose(got, _expected_texels(scene, dirs, ground), atol=2e-5)


@pytest.mark.parametrize("name", ["noon_horizon", "twilight", "grazing"])
def test_texels_of_random_directions_follow_the_header(ctx, solution_renderer, name):
    scene = preset(name)
    rng = np.random.default_rng(19)
    dirs = rng.normal(size=(400, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    up = np.asarray(camera_frame(scene)[:3])
    ground = np.arccos(np.clip(dirs @ up, -1, 1)) > horizon_zenith_angle(scene)
    got = _texels(ctx, solution_renderer, scene, dirs)
    expected = _expected_texels(scene, dirs, ground)
    # float32 against float64: the square root beside the horizon multiplies the rounding of c.
    np.testing.assert_allclose(got, expected, atol=2e-4)
    assert np.all((ground & (got[:, 1] < 0.5)) | (~ground & (got[:, 1] > 0.5)))


@pytest.mark.parametrize("name,altitude", [("noon_horizon", None), ("twilight", None), ("grazing", None),
                                           ("real_earth", None), ("sunset", 0.7)])
def test_the_half_a_direction_reads_is_the_side_of_its_horizon(ctx, solution_renderer, name, altitude):
    """skyview_texel chooses the half by the cosine's side of the horizon's: as float64 geometry
    says on random directions and on directions 1e-5 rad (in the zenith angle) either side of the
    horizon at every azimuth, for the presets' cameras (grazing's at sea level, the real Earth's
    size) and one high in the table's range. render.frag's float32 ground_distance() agrees
    wherever a direction is 1e-3 rad or more from the horizon; nearer, at sea level and at the
    real Earth's size, it can miss the ground or meet it on the wrong side (a pixel at 512x512
    on real_earth, where the table's half by the cosine is 1.7% from the float64 reference and
    the other 94%)."""
    scene = preset(name)
    if altitude is not None:
        up = np.asarray(scene.camera.position) / np.linalg.norm(scene.camera.position)
        scene = scene.with_camera(position=tuple(up * (scene.planet.radius + altitude * scene.thickness)))
    frame = np.asarray(camera_frame(scene)).reshape(3, 3)
    horizon = horizon_zenith_angle(scene)
    rng = np.random.default_rng(5)
    zenith = np.r_[np.arccos(rng.uniform(-1.0, 1.0, 2000)), horizon + np.repeat([-1e-5, 1e-5], 500)]
    azimuth = rng.uniform(0.0, 2.0 * math.pi, len(zenith))
    dirs = (np.cos(zenith)[:, None] * frame[0] + np.sin(zenith)[:, None]
            * (np.cos(azimuth)[:, None] * frame[1] + np.sin(azimuth)[:, None] * frame[2]))
    got = Prober(ctx, solution_renderer.programs).run(
        ["skyview_mapping.glsl", "geometry.glsl"],
        "result = vec4(skyview_texel(in0.xyz), ground_distance(u_eye, in0.xyz) >= 0.0 ? 1.0 : 0.0, 0.0);",
        [np.c_[dirs, np.zeros(len(dirs))]], _uniforms(scene))
    below = zenith > horizon
    np.testing.assert_array_equal(got[:, 1] < 0.5, below)
    away = np.abs(zenith - horizon) >= 1e-3
    assert away.sum() > 1900
    np.testing.assert_array_equal(got[away, 2] > 0.5, below[away])


def test_every_texel_centre_maps_back_to_itself(ctx, solution_renderer):
    """skyview_texel_direction at each texel centre gives a unit direction whose texel is that
    centre; beyond the disc s^2 + c^2 <= 1 the direction is the disc's edge, in the sun's plane."""
    scene = preset("noon_horizon")
    columns, rows = MAPPED_SIZE
    u, v = np.meshgrid((np.arange(columns) + 0.5) / columns, (np.arange(rows) + 0.5) / rows)
    u, v = u.ravel(), v.ravel()
    got = Prober(ctx, solution_renderer.programs).run(
        ["skyview_mapping.glsl"],
        "vec3 dir = skyview_texel_direction(in0.xy, u_skyview_frame);\n"
        "result = vec4(skyview_texel(dir), length(dir), dot(dir, u_skyview_frame[2]));",
        [np.c_[u, v, np.zeros_like(u), np.zeros_like(u)]],
        {**_uniforms(scene), "u_skyview_frame": camera_frame(scene)})
    np.testing.assert_allclose(got[:, 2], 1.0, atol=1e-6)
    assert (got[:, 3] >= -1e-6).all()                         # frame[2]'s side of the sun's plane
    # Beside the horizon the square root turns float32's rounding of c (a few 1e-7) into up to
    # sqrt(3e-7) of x: the horizon's rows within 5e-4 (half a tenth of a row), the rest 1e-4.
    # The horizon's rows hold the horizon itself (x = 0, c = c_h), where either half is the
    # direction's by a rounding of c: there the distance from the middle is the texel's.
    horizon_rows = np.abs(np.abs(v - 0.5) - 0.5 / rows) < 1e-9
    np.testing.assert_allclose(got[~horizon_rows, 1], v[~horizon_rows], atol=1e-4)
    np.testing.assert_allclose(np.abs(got[horizon_rows, 1] - 0.5), np.abs(v[horizon_rows] - 0.5), atol=5e-4)
    inside = got[:, 3] > 1e-3
    np.testing.assert_allclose(got[inside, 0], u[inside], atol=1e-4)
    # Beyond the disc: the edge, where s is as far towards the texel's side as the row allows.
    edge = ~inside
    assert edge.any() and (np.abs(got[edge, 0] - 0.5) <= np.abs(u[edge] - 0.5) + 1e-4).all()


def test_latitude_units_of_both_mappings_by_hand():
    horizon = 0.6 * math.pi
    np.testing.assert_allclose(latitude_unit([0.0, horizon], horizon, False), [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(latitude_unit([math.pi, horizon], horizon, True), [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(latitude_unit([0.3 * math.pi], horizon, False, bonus_form=True), math.sqrt(0.5))
    np.testing.assert_allclose(latitude_unit([0.8 * math.pi], horizon, True, bonus_form=True), math.sqrt(0.5))
    c_h = math.cos(horizon)
    half_way = math.acos(0.5 * (1.0 + c_h))                  # the cosine half way from c_h to 1
    np.testing.assert_allclose(latitude_unit([half_way], horizon, False), math.sqrt(0.5))
    np.testing.assert_allclose(latitude_unit([math.acos(0.5 * (c_h - 1.0))], horizon, True), math.sqrt(0.5))


# Mean relative error over the displayed pixels against the float64 reference at 64x48,
# N = 64 (where the ray march's own error is small beside the table's): the framework's table
# at most this much above bonus C's 192x108 (it was below it on every preset, 0.001-0.017%).
MAPPING_ALLOWANCE = 1e-4


@pytest.mark.parametrize("name", ["sunset", "into_the_sun", "grazing"])
def test_the_frameworks_mapping_is_as_accurate_as_bonus_cs(solution_renderer, name):
    scene = preset(name)
    truth = reference.render(scene, 64, 48)
    own, bonus = (compare(solution_renderer.render(scene, Method("skyview", 64, bonus_form=b), 64, 48).hdr,
                          truth, scene.exposure) for b in (False, True))
    assert own.non_finite == 0
    assert own.mean_relative <= bonus.mean_relative + MAPPING_ALLOWANCE, (own, bonus)
    assert own.p99_relative <= bonus.p99_relative + 2 * MAPPING_ALLOWANCE, (own, bonus)


def test_bonus_form_is_the_handouts_lookup_and_the_graders(ctx, solution_renderer, tmp_path):
    """A submission's skyview.glsl changes the bonus form's picture and not the framework's
    method; the grader's scene tests of bonus C render the bonus form."""
    from framework.grading.spec import load_specs
    scene_tests = [t for t in load_specs()["skyview"].tests if t.kind == "scene"]
    assert scene_tests and all(t.render_method.bonus_form for t in scene_tests)
    assert not Method("skyview").bonus_form
    source = tmp_path / "submission"
    source.mkdir()
    text = (SOLUTIONS_DIR / "skyview.glsl").read_text()
    # A mistake in the handout's mapping: the halves of the table swapped.
    wrong = text.replace("v = 0.5 - 0.5 * unit_to_texel(x, half_rows);", "v = 0.5 + 0.5 * unit_to_texel(x, half_rows);", 1)
    assert wrong != text
    (source / "skyview.glsl").write_text(wrong)
    student = Renderer(ctx, source)
    scene = preset("noon_horizon")
    bonus = Method("skyview", bonus_form=True)
    assert not np.array_equal(student.render(scene, bonus, 32, 24).hdr, solution_renderer.render(scene, bonus, 32, 24).hdr)
    own = Method("skyview")
    np.testing.assert_array_equal(student.render(scene, own, 32, 24).hdr, solution_renderer.render(scene, own, 32, 24).hdr)
    assert student.pre_passes["skyview"].table_size(scene, own) == MAPPED_SIZE
    assert student.pre_passes["skyview"].table_size(scene, bonus) == SKYVIEW_SIZE


def test_bonus_form_must_be_a_bool():
    with pytest.raises(SceneError, match="bonus form"):
        Method("skyview", bonus_form=1)
    assert Method("skyview", bonus_form=True).label.endswith("(bonus form)")
