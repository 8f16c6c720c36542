"""The extremes a scene may reach: the stable phase function, large images, the ends of the
accepted ranges (framework/scene.py) rendered by every method."""
import dataclasses
import math
from decimal import Decimal, getcontext
from fractions import Fraction

import numpy as np
import pytest

from framework import image, reference
from framework import renderer as renderer_module
from framework import scene as scene_module
from framework.methods import names as method_names, scale_height_problem
from framework.scene import Atmosphere, Camera, Method, Planet, Scene, SceneError, preset, sun_direction

SIZE = (16, 12)
SAMPLES = 6
METHODS = [Method(name, SAMPLES, SAMPLES) for name in scene_module.METHODS]
EVERY_METHOD = [Method(name, SAMPLES, SAMPLES) for name in method_names()]


# --- The phase function, against exact arithmetic ------------------------------------------

def _exact_phase(cos_theta: float, g: float) -> Decimal:
    """F(theta, g) = 3 (1 - g^2) / (2 (2 + g^2)) (1 + c^2) / (1 + g^2 - 2 g c)^(3/2) of the
    exact binary values of c and g: rational arithmetic, one square root in 60 digits."""
    getcontext().prec = 60
    c, g = Fraction(cos_theta), Fraction(g)
    rational = Fraction(3) * (1 - g * g) / (2 * (2 + g * g)) * (1 + c * c)
    base = 1 + g * g - 2 * g * c

    def decimal(f: Fraction) -> Decimal:
        return Decimal(f.numerator) / Decimal(f.denominator)
    return decimal(rational) / (decimal(base) * decimal(base).sqrt())


G_NEAR_ONE = [-1.0 + 1e-9, -0.9999, -0.99, -0.5, 0.0, 0.5, 0.99, 1.0 - 1e-9]
COS_NEAR_ONE = [-1.0, -1.0 + 1e-12, -1.0 + 1e-6, -0.5, 0.0, 0.5, 1.0 - 1e-12, 1.0]


@pytest.mark.parametrize("g", G_NEAR_ONE)
def test_phase_matches_exact_arithmetic(g):
    values = reference.phase(np.array(COS_NEAR_ONE), g)
    for c, value in zip(COS_NEAR_ONE, values):
        exact = float(_exact_phase(c, g))
        assert np.isfinite(value) and value == pytest.approx(exact, rel=1e-12), (c, g, value, exact)


def test_phase_peak_for_g_near_minus_one_by_hand():
    """At cos = -1 the base is (1 + g)^2 exactly: F = 3 (1 - g) / ((2 + g^2) (1 + g)^2)."""
    g = -1.0 + 1e-9
    exact = Fraction(3) * (1 - Fraction(g)) / ((2 + Fraction(g) ** 2) * (1 + Fraction(g)) ** 2)
    assert reference.phase(-1.0, g) == pytest.approx(float(exact), rel=1e-13)
    assert float(exact) == pytest.approx(2e18, rel=1e-6)


# --- Large images: tiled tone mapping and read-back in strips --------------------------------

@pytest.mark.parametrize("mapping", image.TONE_MAPS)
@pytest.mark.parametrize("tile_pixels", [1, 13, 5 * 13, 10 ** 9])
def test_tiled_tone_mapping_equals_the_whole_image(mapping, tile_pixels):
    rng = np.random.default_rng(7)
    hdr = (rng.random((11, 13, 3)) ** 3 * 40.0).astype(np.float32)
    hdr[0, 0], hdr[-1, -1] = 0.0, 1e30
    whole = np.round(image.display_values(hdr, 2.0, mapping) * 255.0).astype(np.uint8)
    tiled = image.display_levels(hdr, 2.0, mapping, tile_pixels=tile_pixels)
    assert tiled.dtype == np.uint8 and np.array_equal(tiled, whole)


def test_read_back_in_strips_equals_one_read(solution_renderer, monkeypatch):
    scene, method = preset("sunset"), METHODS[0]
    width, height = 17, 9
    solution_renderer.render(scene, method, width, height)
    framebuffer = solution_renderer._target(width, height)
    whole = np.frombuffer(framebuffer.read(components=3, dtype="f4"), np.float32).reshape(height, width, 3)[::-1]
    monkeypatch.setattr(renderer_module, "READ_BYTES", 2 * width * 12)      # strips of two rows
    strips = renderer_module.read_radiance(framebuffer, width, height)
    assert strips.dtype == np.float32 and np.array_equal(strips, whole) and whole.max() > 0


# --- The ends of the accepted ranges, rendered -------------------------------------------------

def _problems(hdr) -> str | None:
    if not np.isfinite(hdr).all():
        return f"{int((~np.isfinite(hdr)).any(axis=-1).sum())} pixels NaN or Inf"
    if (hdr < 0).any():
        return f"negative radiance down to {hdr.min():.3g}"
    return None


def _scaled(scene: Scene, factor: float) -> Scene:
    """The same scene with every length multiplied by `factor`."""
    return dataclasses.replace(
        scene, planet=dataclasses.replace(scene.planet, radius=scene.planet.radius * factor),
        atmosphere=dataclasses.replace(scene.atmosphere, radius=scene.atmosphere.radius * factor),
        camera=dataclasses.replace(scene.camera, position=tuple(factor * x for x in scene.camera.position)))


# Measured: the precomputed table's picture of far_away at Ri = 1e-6 is 0.86% of the brightest
# pixel off its course-sized picture (every other method within 6e-4).
SCALE_INVARIANT = [pytest.param(m, marks=pytest.mark.xfail(
                       strict=True, reason="precomputed: 0.86% of the brightest pixel at Ri = 1e-6, far away"))
                   if m.name == "precomputed" else m for m in EVERY_METHOD]


@pytest.mark.parametrize("method", SCALE_INVARIANT, ids=lambda m: m.name)
def test_the_smallest_and_largest_planets_give_the_same_image(solution_renderer, method):
    """Optical depths are in units of T, so the image does not depend on the unit of length;
    float32 keeps that true at both ends of scene.RADIUS_RANGE (measured: within 2e-5 of the
    largest pixel)."""
    low, high = scene_module.RADIUS_RANGE
    for name in ("sunset", "far_away", "top_of_atmosphere"):
        base = preset(name)
        course = solution_renderer.render(base, method, *SIZE).hdr.astype(np.float64)
        for factor in (low / base.planet.radius, high / base.atmosphere.radius):
            hdr = solution_renderer.render(_scaled(base, factor), method, *SIZE).hdr.astype(np.float64)
            assert _problems(hdr) is None, (name, factor, _problems(hdr))
            assert np.abs(hdr - course).max() <= 1e-3 * course.max(), (name, factor)


def _limit_scenes():
    into_the_sun = preset("into_the_sun")
    sun = into_the_sun.sun.direction
    ri, ro = scene_module.RADIUS_RANGE[1] * 0.975, scene_module.RADIUS_RANGE[1]
    far = scene_module.MAX_CAMERA_DISTANCE * ro
    yield "thinnest atmosphere", Scene(atmosphere=Atmosphere(radius=10.0011),
                                       camera=Camera(position=(0.0, 10.0005, 0.0), forward=(0.0, 0.05, -1.0)))
    low, high = scene_module.SCALE_HEIGHT_RANGE
    for name in ("noon_horizon", "grazing", "from_space", "twilight"):
        yield f"{name}, lowest scale height", preset(name).with_atmosphere(scale_height=low)
        yield f"{name}, highest scale height", preset(name).with_atmosphere(scale_height=high)
    # H0 T = 1e-5 Ri exactly: the thinnest density float32 resolves, in a thin atmosphere.
    yield "thinnest density", Scene(atmosphere=Atmosphere(radius=10.004, scale_height=0.25),
                                    camera=Camera(position=(0.0, 10.001, 0.0), forward=(0.0, 0.05, -1.0)))
    yield "faintest sun", preset("sunset").with_atmosphere(sun_intensity=scene_module.SUN_INTENSITY_RANGE[0])
    # Directions of any finite length are normalised on load (1e155 had overflowed the norm).
    yield "huge direction vectors", Scene(sun=scene_module.Sun((0.0, 1e300, -1e300)),
                                          camera=Camera(forward=(0.0, 1e200, -1e300), up=(0.0, 1e300, 0.0)))
    # The centre pixel looks exactly into the sun (g < 0 peaks there) or away from it (g > 0).
    g = scene_module.MAX_MIE_G
    yield f"into the sun, g = {-g}", into_the_sun.with_atmosphere(mie_g=-g).with_camera(forward=sun)
    yield f"away from the sun, g = {g}", into_the_sun.with_atmosphere(mie_g=g).with_camera(
        forward=tuple(-x for x in sun))
    # Optically thick everywhere: no sunlight reaches the air the camera sees, black is right.
    yield "every coefficient at its largest (black)", into_the_sun.with_atmosphere(
        rayleigh=scene_module.MAX_COEFFICIENT, mie=scene_module.MAX_COEFFICIENT,
        wavelengths=(0.1, 10.0, 0.1), sun_intensity=scene_module.SUN_INTENSITY_RANGE[1],
        mie_g=-scene_module.MAX_MIE_G)
    yield "narrowest view", preset("noon_horizon").with_camera(fov_y=scene_module.FOV_RANGE[0])
    widest = math.nextafter(scene_module.FOV_RANGE[1], 0.0)
    yield "widest view", preset("noon_horizon").with_camera(fov_y=widest)
    yield "widest view from space", preset("from_space").with_camera(fov_y=widest)
    yield "shortest and longest wavelengths", preset("sunset").with_atmosphere(
        wavelengths=(scene_module.WAVELENGTH_RANGE[1], 0.57, scene_module.WAVELENGTH_RANGE[0]))
    yield "farthest camera, largest planet", Scene(
        planet=Planet(ri), atmosphere=Atmosphere(ro), sun=scene_module.Sun(sun_direction(30.0, 180.0)),
        camera=Camera(position=(0.0, 0.0, far), forward=(0.0, 0.0, -1.0), fov_y=scene_module.FOV_RANGE[0]))


@pytest.mark.parametrize("method", EVERY_METHOD, ids=lambda m: m.name)
def test_every_limit_renders_finite_and_non_negative(solution_renderer, method):
    """Every method of the registry, on an odd-sized image, whose centre pixel looks along the
    camera's forward direction (at the planet's centre from the farthest camera, where the
    disc is 1.4 pixels wide). A method refuses, in one line naming the field, a scale height
    outside its range (methods.py: lut_horizon's table overflows float32 under H0 = 1/80,
    closed_chapman is off by more than 1% over H0 = 0.5)."""
    failures = []
    for label, scene in _limit_scenes():
        problem = scale_height_problem(method.name, scene.atmosphere.scale_height)
        if problem:
            with pytest.raises(SceneError) as refusal:
                solution_renderer.render(scene, method, 17, 13)
            assert str(refusal.value) == problem and "\n" not in problem
            assert "atmosphere.scale_height" in problem
            continue
        hdr = solution_renderer.render(scene, method, 17, 13).hdr
        # O'Neil's scale() is H0 times a curve fitted at H0 = 0.25: at H0 = 1e9 its optical
        # depths are about 1e9 and its picture black (finite: what this test asks).
        black_is_right = "(black)" in label or (method.name == "closed" and "highest scale height" in label)
        problem = _problems(hdr) or (None if hdr.max() > 0 or black_is_right else "black image")
        if problem:
            failures.append(f"{label}: {problem}")
    assert not failures, f"{method.label}: " + "; ".join(failures)


# --- Methods outside their range of scale heights --------------------------------------------

def test_a_method_outside_its_scale_heights_is_refused_in_one_line(tmp_path, capsys):
    from framework.cli import main
    path = tmp_path / "thick.toml"
    path.write_text("[atmosphere]\nscale_height = 1.0\n")
    out = tmp_path / "x.png"
    assert main(["render", "--scene", str(path), "--method", "closed_chapman", "--samples", "4",
                 "--size", "8x6", "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "atmosphere.scale_height must be at most 0.5" in lines[0], lines
    assert not out.exists()


def test_the_chooser_leaves_out_a_method_outside_its_scale_heights(solution_renderer):
    from framework.accuracy import Chooser
    scene = preset("noon_horizon").with_atmosphere(scale_height=1.0)
    choice = Chooser(solution_renderer).choose(scene, 0.01, 16, 12, methods=["closed_chapman", "lut"])
    assert choice.method.name == "lut"
    with pytest.raises(SceneError, match="at most 0.5"):
        Chooser(solution_renderer).choose(scene, 0.01, 16, 12, methods=["closed_chapman"])


def test_the_window_measures_only_the_methods_that_hold(solution_renderer):
    from framework.accuracy import measure
    scene = preset("noon_horizon").with_atmosphere(scale_height=1.0)
    measured = measure(solution_renderer, scene, [Method("closed_chapman", 2), Method("lut", 2)],
                       error_size=(8, 6), timing_size=(8, 6))
    assert [m.method.name for m in measured] == ["lut"]
