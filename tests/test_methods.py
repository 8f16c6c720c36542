"""The framework's own methods (framework/methods.py) against the float64 reference."""

import numpy as np
import pytest

from framework import reference
from framework.bench.own_methods import silhouette_mask, tangent_rays
from framework.cli import main as atmos
from framework.methods import ALL_METHODS, listing, method_info, names, registry
from framework.metrics import compare, relative_error
from framework.probe import Prober
from framework.layout import SHADER_DIR, SOLUTIONS_DIR
from framework.programs import scene_defines, view_may_see_shadow
from framework.renderer import Renderer
from framework.scene import Method, preset

SIZE = (48, 36)
SAMPLES = 16
PRESETS = ("twilight", "terminator", "from_space", "real_earth", "sunset", "noon_horizon")
# Mean relative error bound per method at N = M = 16 on PRESETS, over the pixels the display
# shows, about twice the largest measured on llvmpipe at 48x36 (framework/METHODS.md, "The
# framework's own methods"); closed_all is bounded per preset, as its fitted scale() is far better for some
# atmospheres than others (terminator: 0.66% over its lit third, 0.23% over all pixels).
BOUND = {"slow_split": 2e-4, "lut_split": 3e-3, "lut_horizon": 6e-4, "closed_chapman": 5e-3}
CLOSED_ALL_BOUND = {"twilight": 0.025, "terminator": 0.013, "from_space": 0.003,
                    "real_earth": 0.06, "sunset": 0.012, "noon_horizon": 0.008}
OWN = tuple(BOUND) + ("closed_all",)


@pytest.fixture(scope="module")
def truths(float64_renders):
    return {name: float64_renders(preset(name), *SIZE) for name in PRESETS}


def test_registry_names_files_and_defines_are_consistent():
    assert len(set(names())) == len(names())
    assert len({m.define for m in ALL_METHODS}) == len(ALL_METHODS)
    for info in ALL_METHODS:
        root = SOLUTIONS_DIR if info.course else SHADER_DIR
        assert (root / info.scattering_file).is_file(), info.name
        if info.table_builder:
            assert (SHADER_DIR / info.table_builder).is_file(), info.name
        assert info.models and info.cost
    assert set(OWN) <= set(names())
    assert [m.name for m in ALL_METHODS if m.course] == ["slow", "lut", "closed"]


def test_a_release_offers_no_staff_only_method():
    """A student release has none of the staff-only methods' shaders: its registry, its
    names and its `atmos methods` listing leave exactly those out."""
    staff = {"lut_split", "lut_horizon", "closed_all"}
    assert {m.name for m in ALL_METHODS if m.staff_only} == staff
    assert registry(False) == ALL_METHODS
    assert set(names(True)) == set(names()) - staff
    assert [line.split()[0] for line in listing(True)] == list(names(True))


def test_atmos_methods_lists_every_method(capsys):
    assert atmos(["methods"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == list(names())
    for line, info in zip(lines, ALL_METHODS):
        assert info.models in line and info.cost in line


def test_unknown_method_is_one_clear_line(capsys):
    with pytest.raises(SystemExit) as refused:
        atmos(["render", "--scene", "sunset", "--method", "no_such_method"])
    assert refused.value.code == 2
    assert "no_such_method" in capsys.readouterr().err


@pytest.mark.parametrize("method", OWN)
@pytest.mark.parametrize("name", PRESETS)
def test_own_method_matches_the_float64_reference(solution_renderer, truths, name, method):
    scene = preset(name)
    frame = solution_renderer.render(scene, Method(method, SAMPLES, SAMPLES), *SIZE)
    error = compare(frame.hdr, truths[name], scene.exposure)
    bound = CLOSED_ALL_BOUND[name] if method == "closed_all" else BOUND[method]
    assert error.non_finite == 0
    assert error.mean_relative < bound, f"{name} {method}: {error}"


def test_shadow_split_beats_the_per_sample_shadow_test(solution_renderer, truths):
    """The course's slow integral loses an order at the shadow's edge; the split does not."""
    scene = preset("twilight")
    errors = {m: compare(solution_renderer.render(scene, Method(m, SAMPLES, SAMPLES), *SIZE).hdr,
                         truths["twilight"], scene.exposure).mean_relative
              for m in ("slow", "slow_split")}
    assert errors["slow_split"] < 0.01 * errors["slow"], errors


def _random_segments(rng, scene, count):
    """Segments from points in and around the air, in random directions, of random lengths."""
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    radius = scene.planet.radius + scene.thickness * rng.uniform(-2.0, 3.0, count)
    points = rng.normal(size=(count, 3))
    points *= (radius / np.linalg.norm(points, axis=1))[:, None]
    lengths = rng.uniform(0.0, 3.0 * scene.planet.radius, count)
    return points, directions, lengths


@pytest.mark.parametrize("name", ["twilight", "terminator"])
def test_shadow_interval_is_the_reference_one(ctx, solution_renderer, name):
    scene = preset(name)
    points, directions, lengths = _random_segments(np.random.default_rng(7), scene, 2000)
    s_in, s_out = reference.shadow_interval(scene, points, directions, lengths)
    got = Prober(ctx, solution_renderer.programs).run(
        ["shadow_split.glsl"], "result = vec4(shadow_interval(in0.xyz, in1.xyz, in0.w, u_sun_dir), 0.0, 0.0);",
        [np.hstack([points, lengths[:, None]]), np.hstack([directions, np.zeros((len(points), 1))])],
        {"u_planet_radius": scene.planet.radius, "u_sun_dir": scene.sun.direction})
    # float32 geometry: distances to within 1e-4 of the segment's scale
    tolerance = 1e-4 * (np.linalg.norm(points, axis=1) + lengths)
    assert np.all(np.abs(got[:, 0] - s_in) <= tolerance)
    assert np.all(np.abs(got[:, 1] - s_out) <= tolerance)
    assert np.any(s_out > s_in)                       # some segments do cross the shadow


def _depth_probe(ctx, renderer, scene, method, include, function, points, directions):
    info = method_info(method)
    textures = {}
    if info.table_builder:
        textures["u_optical_depth_table"] = renderer.tables.get(scene, (64, 256), info.table_builder)
    pad = np.zeros((len(points), 1))
    return Prober(ctx, renderer.programs).run(
        [include], f"result = vec4({function}(in0.xyz, in1.xyz));",
        [np.hstack([points, pad]), np.hstack([directions, pad])],
        {"u_planet_radius": scene.planet.radius, "u_atmosphere_radius": scene.atmosphere.radius,
         "u_scale_height": scene.atmosphere.scale_height}, textures)[:, 0]


@pytest.mark.parametrize("altitude", [0.0, 0.01, 0.1, 0.5, 0.9, 0.99])
def test_horizon_table_is_accurate_beside_the_tangent(ctx, solution_renderer, altitude):
    """64x256 texels: D within 3e-3 for rays within 1e-2 (in mu) above the tangent."""
    scene = preset("noon_horizon")
    points, directions = tangent_rays(scene, altitude)
    truth = reference.optical_depth_to_top(scene, points, directions, 512)
    got = _depth_probe(ctx, solution_renderer, scene, "lut_horizon", "optical_depth_horizon_table.glsl",
                       "optical_depth_horizon", points, directions)
    assert np.max(np.abs(got / truth - 1.0)) < 3e-3


@pytest.mark.parametrize("name, bound", [("noon_horizon", 4e-3), ("real_earth", 2e-3)])
def test_chapman_depth_for_every_ray_in_the_air(ctx, solution_renderer, name, bound):
    """Every direction from points in the air whose ray misses the planet, up and down."""
    scene = preset(name)
    rng = np.random.default_rng(3)
    points, directions, _ = _random_segments(rng, scene, 4000)
    r = np.linalg.norm(points, axis=1)
    inside = (r > scene.planet.radius) & (r < scene.atmosphere.radius)
    along = np.sum(points * directions, axis=1)
    closest = np.linalg.norm(points - along[:, None] * directions, axis=1)
    in_air = inside & ((along >= 0.0) | (closest > scene.planet.radius))
    points, directions = points[in_air], directions[in_air]
    truth = reference.optical_depth_to_top(scene, points, directions, 512)
    got = _depth_probe(ctx, solution_renderer, scene, "closed_chapman", "scattering_closed_chapman.glsl",
                       "optical_depth_chapman", points, directions)
    relevant = truth > 1e-3                  # near the top along an upward ray D is ~0
    assert np.max(np.abs(got - truth)[relevant] / truth[relevant]) < bound
    assert np.max(np.abs(got - truth)) < 1e-3 + bound * truth.max()


def test_horizon_table_at_the_silhouette(solution_renderer):
    """From space, the rays that just miss the planet: the uniform table's subtraction errs
    by percent there, the horizon table's does not."""
    scene = preset("from_space")
    width, height = 128, 128
    mask = silhouette_mask(scene, width, height)
    assert mask.sum() > 50
    truth = reference.render(scene, width, height)
    error = {m: float(relative_error(solution_renderer.render(scene, Method(m, SAMPLES), width, height).hdr,
                                     truth)[mask].mean()) for m in ("lut", "lut_horizon")}
    assert error["lut_horizon"] < 3e-3 and error["lut_horizon"] < 0.5 * error["lut"], error


@pytest.mark.parametrize("name", ["noon_horizon", "grazing", "into_the_sun", "top_of_atmosphere"])
def test_leaving_the_shadow_out_is_bit_identical(ctx, solution_renderer, name):
    """Where no point of the view can be in shadow, the program without HAS_SHADOW draws the
    same image as the one that looks for the shadow (specialise=False compiles it in)."""
    scene = preset(name)
    generic = Renderer(ctx)
    generic.programs.specialise = False
    for method_name in ("slow_split", "lut_horizon", "closed_chapman"):
        method = Method(method_name, 8, 8)
        specialised = scene_defines(scene, method, SIZE[0] / SIZE[1])
        assert "HAS_SHADOW" not in specialised
        assert set(scene_defines(scene, method, SIZE[0] / SIZE[1], specialise=False)) - set(specialised) \
            == {"HAS_SHADOW"}
        assert np.array_equal(generic.render(scene, method, *SIZE).hdr,
                              solution_renderer.render(scene, method, *SIZE).hdr), method_name


def test_shadow_is_looked_for_wherever_the_reference_finds_one():
    """Random cameras in the air and in space, random suns: where view_may_see_shadow says
    no, no camera ray's segment meets the planet's shadow in the float64 reference."""
    rng = np.random.default_rng(11)
    base = preset("noon_horizon")
    said_no = 0
    for _ in range(300):
        up = rng.normal(size=3)
        up /= np.linalg.norm(up)
        r = base.planet.radius + base.thickness * rng.choice([0.0, 0.3, 1.0, 2.0, 40.0])
        sun = rng.normal(size=3)
        scene = base.with_camera(position=tuple(r * up), forward=tuple(rng.normal(size=3)),
                                 up=(0.0, 1.0, 0.0) if abs(up[1]) < 0.9 else (1.0, 0.0, 0.0),
                                 fov_y=120.0).with_sun(tuple(sun))
        if view_may_see_shadow(scene):
            continue
        said_no += 1
        eye = np.asarray(scene.camera.position)
        dirs = reference.camera_rays(scene.camera, 24, 24).reshape(-1, 3)
        t0, t1 = reference.ray_sphere(eye, dirs, scene.atmosphere.radius)
        start = np.maximum(t0, 0.0)
        seen = t1 > 0.0
        ground_near, ground_far = reference.ray_sphere(eye, dirs, scene.planet.radius)
        end = np.where((dirs @ eye < 0.0) & (ground_far > 0.0), np.maximum(ground_near, 0.0), t1)
        s_in, s_out = reference.shadow_interval(scene, eye + start[:, None] * dirs, dirs,
                                                np.maximum(end - start, 0.0))
        assert not np.any(seen & (s_out > s_in))
    assert said_no > 30


def test_no_jump_where_a_sample_crosses_the_shadow(solution_renderer):
    """The sun sinking 1e-4 degrees at a time where the course's per-sample shadow test makes
    a pixel jump by 0.09 (README, findings): the split methods change like the reference."""
    from framework.scene import Scene, sun_direction
    base = Scene().with_camera(position=(0.0, 10.002, 0.0), forward=(0.0, 0.1, -1.0), up=(0.0, 1.0, 0.0))
    scenes = [base.with_sun(sun_direction(-2.00205 + 1e-4 * k, 90.0)) for k in (-2, -1, 0, 1, 2)]

    def largest_step(images):
        return max(float(np.max(np.abs(b.astype(np.float64) - a))) for a, b in zip(images, images[1:]))

    truth = largest_step([reference.render(s, 16, 12) for s in scenes])        # 1.1e-5
    assert largest_step([solution_renderer.render(s, Method("slow", 6, 6), 16, 12).hdr
                         for s in scenes]) > 0.05                                  # the jump
    for name in OWN:
        step = largest_step([solution_renderer.render(s, Method(name, 6, 6), 16, 12).hdr for s in scenes])
        assert step < 3.0 * truth + 1e-5, (name, step, truth)
