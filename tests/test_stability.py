"""Every method at the extremes: no NaN, no Inf, no negative radiance, and continuity where
the physics is continuous.

Images are tiny and odd-sized (31 x 23: the centre pixel's ray is exactly the camera's forward
direction, so "tangent" views have a truly tangent ray) with few samples; llvmpipe is slow.

Continuity bounds, between neighbouring parameter values, in radiance units (ESun = 20; the
sky in these views is about 0.1 to 2):
- the camera crossing the top of the atmosphere, |eye| = Ro (1 - 1e-6), Ro, Ro (1 + 1e-6):
  no pixel changes by more than TOP_MAX_CHANGE, and the mean absolute change over the image
  is at most TOP_MEAN_CHANGE. (The ray exactly tangent to the top has a path through the air that
  grows as the square root of the camera's depth below it, 0.03 world units at 1e-5 below,
  so its radiance changes by ~1e-3 there: continuous, steeply; the reference agrees.)
- the camera leaving the ground, |eye| = Ri, Ri (1 + 1e-6): the same bounds.
- the sun crossing the horizon, elevations -2 .. +2 degrees in steps of 0.1 degree: no pixel
  changes by more than SUN_MAX_CHANGE, and the mean absolute change is at most
  SUN_MEAN_CHANGE, per step. The single-scattering shadow edge is sharp, so a pixel the shadow sweeps across
  changes by up to 0.16 per step in the float64 reference; the slow integral and the LUT,
  whose shadow test is per sample, change by about twice that as a sample crosses it.
Views whose rays graze the planet's silhouette are left out of the continuity checks: there
the ground, which is opaque, appears or disappears behind a ray, a true discontinuity.
"""
import dataclasses
import functools
import math

import numpy as np
import pytest

from framework import reference
from framework import scene as scene_module
from framework.methods import names as method_names, scale_height_problem
from framework.scene import Method, Scene, SceneError, preset, sun_direction

SIZE = (31, 23)
SAMPLES = 6
METHODS = {
    "slow": Method("slow", SAMPLES, SAMPLES),
    "lut": Method("lut", SAMPLES),
    "closed": Method("closed", SAMPLES),
    "closed-fitted": Method("closed", SAMPLES, scale_fit="fitted"),
}
# The course's methods and every other method of the registry.
EVERY_METHOD = {**METHODS, **{name: Method(name, SAMPLES, SAMPLES) for name in method_names()
                              if name not in METHODS}}
RI, RO = 10.0, 10.25

TOP_MAX_CHANGE = 5e-3
TOP_MEAN_CHANGE = 5e-4
SUN_STEP_DEG = 0.1
SUN_MAX_CHANGE = 0.6
SUN_MEAN_CHANGE = 0.01

EXTREME_PRESETS = ("grazing", "top_of_atmosphere", "far_away", "twilight", "terminator",
                   "into_the_sun", "real_earth", "from_space")
SUN_ELEVATIONS = (90.0, 30.0, 2.0, 0.0, -2.0, -6.0, -20.0)
# Camera distances from the centre: sea level exactly, mid-air, just under, at and just over
# the top of the atmosphere, and far outside (10 and 10^4 planet radii).
CAMERA_RADII = (RI, RI + 0.5 * (RO - RI), RO * (1 - 1e-6), RO, RO * (1 + 1e-6), 2 * RO, 10 * RI, 1e4 * RI)


def _view(radius: float, name: str):
    """Camera orientation on the +y axis at `radius`: forward and up."""
    if name == "zenith":
        return (0.0, 1.0, 0.0), (0.0, 0.0, -1.0)
    if name == "nadir":
        return (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)
    if name == "horizontal":
        return (0.0, 0.0, -1.0), (0.0, 1.0, 0.0)
    if name in ("down_30", "up_20"):
        e = math.radians(-30.0 if name == "down_30" else 20.0)
        return (0.0, math.sin(e), -math.cos(e)), (0.0, 1.0, 0.0)
    sphere = {"tangent_planet": RI, "tangent_atmosphere": RO}[name]
    dip = math.acos(min(sphere / radius, 1.0))          # below the horizontal
    return (0.0, -math.sin(dip), -math.cos(dip)), (0.0, 1.0, 0.0)


def _views(radius: float):
    names = ["zenith", "nadir", "horizontal", "up_20", "down_30", "tangent_planet"]
    if radius >= RO:
        names.append("tangent_atmosphere")
    return names


def _camera(scene: Scene, radius: float, view: str, fov_y: float = 60.0) -> Scene:
    forward, up = _view(radius, view)
    return scene.with_camera(position=(0.0, radius, 0.0), forward=forward, up=up, fov_y=fov_y)


# Views for the continuity checks, with fields of view that keep the planet's silhouette
# (12.7 degrees below the horizontal at the top of the atmosphere) out of the picture; the
# horizontal view's centre ray is tangent to the top of the atmosphere.
CONTINUITY_VIEWS = {"zenith": 60.0, "up_20": 20.0, "horizontal": 20.0, "down_30": 20.0, "nadir": 60.0}


def _problems(hdr: np.ndarray) -> str | None:
    if not np.isfinite(hdr).all():
        return f"{int((~np.isfinite(hdr)).any(axis=-1).sum())} pixels NaN or Inf"
    if (hdr < 0).any():
        return f"negative radiance down to {hdr.min():.3g}"
    return None


def _check_all(renderer, method: Method, scenes: list[tuple[str, Scene]]) -> None:
    """Each scene finite and non-negative, or, outside the method's range of scale heights
    (methods.py), refused in one line naming the field."""
    failures = []
    for label, scene in scenes:
        refusal = scale_height_problem(method.name, scene.atmosphere.scale_height)
        if refusal:
            with pytest.raises(SceneError, match="atmosphere.scale_height") as error:
                renderer.render(scene, method, *SIZE)
            assert "\n" not in str(error.value)
            continue
        problem = _problems(renderer.render(scene, method, *SIZE).hdr)
        if problem:
            failures.append(f"{label}: {problem}")
    assert not failures, f"{method.label}:\n" + "\n".join(failures)


def _changes(images) -> list[tuple[float, float]]:
    """(largest, mean) absolute per-pixel change between neighbouring images."""
    images = [np.asarray(i, dtype=np.float64) for i in images]
    return [(float(np.abs(b - a).max()), float(np.abs(b - a).mean()))
            for a, b in zip(images, images[1:])]


@pytest.mark.parametrize("method", EVERY_METHOD.values(), ids=EVERY_METHOD.keys())
def test_extreme_presets(solution_renderer, method):
    _check_all(solution_renderer, method, [(name, preset(name)) for name in EXTREME_PRESETS])


@pytest.mark.parametrize("method", EVERY_METHOD.values(), ids=EVERY_METHOD.keys())
def test_camera_altitudes_views_and_sun_elevations(solution_renderer, method):
    """Sea level exactly, the top exactly and either side of it, far outside; looking up,
    down, along the horizontal, tangent to the planet and to the atmosphere; the sun from
    the zenith to 20 degrees below the horizon."""
    scenes = []
    for radius in CAMERA_RADII:
        for view in _views(radius):
            for elevation in SUN_ELEVATIONS:
                scene = _camera(Scene(), radius, view).with_sun(sun_direction(elevation, 30.0))
                scenes.append((f"|eye| = {radius!r} {view} sun {elevation:g} deg", scene))
    # A camera 10^4 radii away with a field of view that just holds the planet.
    far = Scene().with_camera(position=(0.0, 0.0, 1e4 * RI), forward=(0.0, 0.0, -1.0), fov_y=0.15)
    scenes += [(f"far, narrow, sun {e:g}", far.with_sun(sun_direction(e, 60.0))) for e in (60.0, -20.0)]
    _check_all(solution_renderer, method, scenes)


@pytest.mark.parametrize("method", EVERY_METHOD.values(), ids=EVERY_METHOD.keys())
def test_mie_asymmetry_from_minus_0999_to_0(solution_renderer, method):
    """Looking straight into the sun (the centre ray is the sun's direction), where the Mie
    phase function peaks at 2 10^6 for g = -0.999."""
    sun = sun_direction(10.0, 0.0)
    base = preset("into_the_sun").with_sun(sun).with_camera(forward=sun)
    scenes = [(f"g = {g}", base.with_atmosphere(mie_g=g)) for g in (-0.999, -0.99, -0.9, -0.5, -0.1, 0.0)]
    scenes += [(f"from space, g = {g}", _camera(base, 2 * RO, "tangent_planet").with_atmosphere(mie_g=g))
               for g in (-0.999, 0.0)]
    _check_all(solution_renderer, method, scenes)


@pytest.mark.parametrize("method", EVERY_METHOD.values(), ids=EVERY_METHOD.keys())
def test_scale_heights_over_the_accepted_range(solution_renderer, method):
    """From the thinnest accepted scale height to the most nearly uniform atmosphere."""
    low, high = scene_module.SCALE_HEIGHT_RANGE
    scenes = []
    for h0 in (low, 0.05, 0.1, 0.25, 0.5, 1.0, high):
        for name in ("noon_horizon", "sunset", "from_space", "top_of_atmosphere", "twilight"):
            scenes.append((f"{name} H0 = {h0}", preset(name).with_atmosphere(scale_height=h0)))
    _check_all(solution_renderer, method, scenes)


def _in_metres(scene: Scene) -> Scene:
    """The same scene with every length multiplied by 1000 (km to m)."""
    c = scene.camera
    return dataclasses.replace(
        scene, planet=dataclasses.replace(scene.planet, radius=scene.planet.radius * 1000.0),
        atmosphere=dataclasses.replace(scene.atmosphere, radius=scene.atmosphere.radius * 1000.0),
        camera=dataclasses.replace(c, position=tuple(1000.0 * x for x in c.position)))


def _earth_views():
    earth = preset("real_earth")
    top = earth.atmosphere.radius
    yield "1 km up at sunset", earth
    yield "sea level, noon", earth.with_camera(position=(0.0, earth.planet.radius, 0.0)).with_sun(
        sun_direction(60.0, 30.0))
    yield "from 20000 km", earth.with_camera(position=(0.0, 0.0, 26000.0), forward=(0.0, 0.0, -1.0),
                                             fov_y=40.0).with_sun(sun_direction(30.0, 60.0))
    # Half a degree above the tangent to the planet: no ray on the silhouette, where float32
    # rounding alone decides between ground and sky.
    dip = math.acos(earth.planet.radius / top) - math.radians(0.5)
    yield "at the top, looking at the limb", earth.with_camera(
        position=(0.0, top, 0.0), forward=(0.0, -math.sin(dip), -math.cos(dip)))


# Measured: the precomputed table's picture at the limb from the top of the real Earth's
# atmosphere changes by 1.08% of its brightest pixel from km to m (every other method within 1%).
IN_ANY_UNIT = [pytest.param(m, id=name, marks=pytest.mark.xfail(
                   strict=True, reason="precomputed: 1.08% at the limb from km to m"))
               if name == "precomputed" else pytest.param(m, id=name) for name, m in EVERY_METHOD.items()]


@pytest.mark.parametrize("method", IN_ANY_UNIT)
def test_real_earth_in_km_and_in_metres(solution_renderer, method):
    """Finite either way, and the same image: optical depths are measured in units of T, so
    scaling every length by 1000 changes nothing but float32 rounding."""
    for label, scene in _earth_views():
        km = solution_renderer.render(scene, method, *SIZE).hdr.astype(np.float64)
        m = solution_renderer.render(_in_metres(scene), method, *SIZE).hdr.astype(np.float64)
        assert _problems(km) is None and _problems(m) is None, (label, _problems(km), _problems(m))
        assert np.abs(m - km).max() <= 0.01 * max(km.max(), 1e-3) + 1e-4, label


@pytest.mark.parametrize("method", METHODS.values(), ids=METHODS.keys())
def test_camera_crossing_the_top_of_the_atmosphere_is_continuous(solution_renderer, method):
    radii = (RO * (1 - 1e-6), RO, RO * (1 + 1e-6))
    for view, fov in CONTINUITY_VIEWS.items():
        for elevation in (45.0, 2.0, -10.0):
            base = Scene().with_sun(sun_direction(elevation, 30.0))
            images = [solution_renderer.render(_camera(base, r, view, fov), method, *SIZE).hdr
                      for r in radii]
            for step, (largest, mean) in enumerate(_changes(images)):
                assert largest <= TOP_MAX_CHANGE and mean <= TOP_MEAN_CHANGE, \
                    (view, elevation, radii[step], radii[step + 1], largest, mean)


@pytest.mark.parametrize("method", METHODS.values(), ids=METHODS.keys())
def test_camera_leaving_the_ground_is_continuous(solution_renderer, method):
    radii = (RI, RI * (1 + 1e-6))
    for view, fov in CONTINUITY_VIEWS.items():
        base = Scene().with_sun(sun_direction(30.0, 30.0))
        images = [solution_renderer.render(_camera(base, r, view, fov), method, *SIZE).hdr
                  for r in radii]
        (largest, mean), = _changes(images)
        assert largest <= TOP_MAX_CHANGE and mean <= TOP_MEAN_CHANGE, (view, largest, mean)


def _sun_crossing(sun_azimuth: float):
    base = preset("sunset").with_camera(position=(0.0, RI + 0.002, 0.0), forward=(0.0, 0.1, -1.0),
                                        up=(0.0, 1.0, 0.0))
    elevations = np.round(np.arange(-2.0, 2.0 + 1e-9, SUN_STEP_DEG), 6)
    return elevations, [base.with_sun(sun_direction(float(e), sun_azimuth)) for e in elevations]


@pytest.mark.parametrize("method", METHODS.values(), ids=METHODS.keys())
def test_sun_crossing_the_horizon_is_continuous(solution_renderer, method):
    """The sun to the side and behind the camera (the Mie halo of a sun in view moves across
    pixels and is tested by the g sweep instead)."""
    for azimuth in (90.0, 180.0):
        elevations, scenes = _sun_crossing(azimuth)
        images = [solution_renderer.render(s, method, *SIZE).hdr for s in scenes]
        for step, (largest, mean) in enumerate(_changes(images)):
            assert largest <= SUN_MAX_CHANGE and mean <= SUN_MEAN_CHANGE, \
                (azimuth, elevations[step], elevations[step + 1], largest, mean)


def test_the_bounds_hold_for_the_float64_reference():
    """The continuity bounds are about the physics: the reference meets them too."""
    for azimuth in (90.0, 180.0):
        _, scenes = _sun_crossing(azimuth)
        for largest, mean in _changes([reference.render(s, *SIZE) for s in scenes[15:26]]):
            assert largest <= SUN_MAX_CHANGE and mean <= SUN_MEAN_CHANGE
    for view in ("horizontal", "down_30"):
        for elevation in (45.0, 2.0, -10.0):
            base = Scene().with_sun(sun_direction(elevation, 30.0))
            images = [reference.render(_camera(base, r, view, CONTINUITY_VIEWS[view]), *SIZE)
                      for r in (RO * (1 - 1e-6), RO, RO * (1 + 1e-6))]
            for largest, mean in _changes(images):
                assert largest <= TOP_MAX_CHANGE and mean <= TOP_MEAN_CHANGE, (view, elevation)


# --- Fine sweeps: every method against the float64 reference over the same steps ----------
#
# The sun through the horizon in SUN_SWEEP_STEP_DEG steps and the camera through the top of the
# atmosphere in TOP_SWEEP_STEP Ro steps (about one float32 ulp of Ro = 10.25), on 16 x 12
# images. Per step, no pixel may change by more than
#   SWEEP_RATIO * (the reference's largest change) + SWEEP_FLOOR * (the reference's largest pixel),
# the floor being float32's rounding when the camera moves by one ulp. Measured (6 samples,
# llvmpipe): the sun sweeps stay within 1.3 times the reference's change for every method; the
# camera sweeps within 3.5 times, except where the bright ground is in view (looking 30 degrees
# down or at the nadir, sun 45 degrees up), where a one-ulp move changes a pixel by up to 8.5e-6
# of the largest one, 30 to 70 times the reference's change.
SWEEP_SIZE = (16, 12)
SWEEP_STEPS = 4
SUN_SWEEP_STEP_DEG = 1e-4
TOP_SWEEP_STEP = 1e-7
SWEEP_RATIO = 4.0
SWEEP_FLOOR = 3e-5
SWEEP_METHODS = {name: Method(name, SAMPLES, SAMPLES) for name in method_names()}      # every method
SUN_WINDOWS = [(azimuth, centre) for azimuth in (90.0, 180.0) for centre in (0.0, 0.5, -0.5, -2.0)]
TOP_WINDOWS = [(view, elevation) for view in CONTINUITY_VIEWS for elevation in (45.0, -10.0)]
# The slow integral and the LUT test the shadow per sample: as the sun sinks 1e-4 degrees
# from -2.0021 to -2.0020 (azimuth 90), a sample on the view ray passes into the planet's
# shadow and a pixel jumps from 0.236 to 0.143, where the reference changes by 1.1e-5.
SHADOW_FLICKER_WINDOW = (90.0, -2.00205)
PER_SAMPLE_SHADOW = ("slow", "lut")


def _sun_sweep(azimuth: float, centre: float) -> list[Scene]:
    base = Scene().with_camera(position=(0.0, RI + 0.002, 0.0), forward=(0.0, 0.1, -1.0),
                               up=(0.0, 1.0, 0.0))
    elevations = centre + SUN_SWEEP_STEP_DEG * (np.arange(SWEEP_STEPS + 1) - SWEEP_STEPS / 2)
    return [base.with_sun(sun_direction(float(e), azimuth)) for e in elevations]


def _top_sweep(view: str, elevation: float) -> list[Scene]:
    base = Scene().with_sun(sun_direction(elevation, 30.0))
    radii = RO * (1.0 + TOP_SWEEP_STEP * (np.arange(SWEEP_STEPS + 1) - SWEEP_STEPS / 2))
    return [_camera(base, float(r), view, CONTINUITY_VIEWS[view]) for r in radii]


@functools.lru_cache(maxsize=None)
def _reference_bound(sweep: str, *window) -> float:
    """The largest per-step change the method may make over this sweep (see SWEEP_RATIO)."""
    scenes = (_sun_sweep if sweep == "sun" else _top_sweep)(*window)
    images = [reference.render(s, *SWEEP_SIZE) for s in scenes]
    return SWEEP_RATIO * max(largest for largest, _ in _changes(images)) + SWEEP_FLOOR * max(
        float(i.max()) for i in images)


def _check_sweep(renderer, method: Method, sweep: str, window) -> None:
    scenes = (_sun_sweep if sweep == "sun" else _top_sweep)(*window)
    images = [renderer.render(s, method, *SWEEP_SIZE).hdr for s in scenes]
    problems = [p for p in map(_problems, images) if p]
    assert not problems, (method.label, sweep, window, problems)
    largest = max(change for change, _ in _changes(images))
    assert largest <= _reference_bound(sweep, *window), (method.label, sweep, window, largest)


@pytest.mark.parametrize("name", SWEEP_METHODS)
def test_sun_through_the_horizon_in_fine_steps(solution_renderer, name):
    for window in SUN_WINDOWS:
        _check_sweep(solution_renderer, SWEEP_METHODS[name], "sun", window)


@pytest.mark.parametrize("name", SWEEP_METHODS)
def test_camera_through_the_top_in_fine_steps(solution_renderer, name):
    for window in TOP_WINDOWS:
        _check_sweep(solution_renderer, SWEEP_METHODS[name], "top", window)


@pytest.mark.parametrize("name", [
    pytest.param(name, marks=pytest.mark.xfail(
        strict=True, reason="finding: the per-sample shadow test jumps as a sample crosses "
                            "the shadow's edge (README, findings)")) if name in PER_SAMPLE_SHADOW
    else name for name in SWEEP_METHODS])
def test_sun_sweep_where_a_sample_crosses_the_shadow(solution_renderer, name):
    _check_sweep(solution_renderer, SWEEP_METHODS[name], "sun", SHADOW_FLICKER_WINDOW)
