"""Scenes drawn from a preset by a course seed (grading/scene_draws.py) keep the preset's
meaning: the camera stays where it is (at sea level, at the top of the air, in space) and looks
as far up or down, the sun keeps its side of the horizon and its place in the view, within the
stated jitter; under seed 0 a scene test renders its preset as it is."""
import math

import numpy as np
import pytest

from framework.grading import scene_draws
from framework.grading.scene_draws import drawn_scene, scene_of_test
from framework.grading.spec import load_specs
from framework.scene import preset, preset_names


def frame(scene):
    """The sun's elevation above the camera's horizon (degrees), the camera's angle from the
    vertical, and the sun's azimuth from the view's (degrees; from the camera's up where it
    looks straight down, as from space at the planet's centre)."""
    vertical = np.asarray(scene.camera.position, float) / np.linalg.norm(scene.camera.position)
    sun, forward = np.asarray(scene.sun.direction, float), np.asarray(scene.camera.forward, float)
    heading = forward if abs(forward @ vertical) < 1 - 1e-9 else np.asarray(scene.camera.up, float)
    elevation = math.degrees(math.asin(np.clip(sun @ vertical, -1, 1)))
    pitch = math.degrees(math.acos(np.clip(forward @ vertical, -1, 1)))

    def level(v):
        v = v - (v @ vertical) * vertical
        return v / np.linalg.norm(v)
    azimuth = math.degrees(math.atan2(np.cross(level(heading), level(sun)) @ vertical, level(heading) @ level(sun)))
    return elevation, pitch, azimuth


def within_the_presets_meaning(base, drawn) -> bool:
    """Whether `drawn` is `base` with its camera turned about its vertical and its sun moved
    within scene_draws' jitter (everything else the same)."""
    if drawn.camera.position != base.camera.position or drawn.planet != base.planet \
            or drawn.atmosphere != base.atmosphere or drawn.camera.fov_y != base.camera.fov_y:
        return False
    (e0, p0, a0), (e1, p1, a1) = frame(base), frame(drawn)
    turn = abs((a1 - a0 + 180.0) % 360.0 - 180.0)
    return (abs(e1 - e0) <= scene_draws.elevation_jitter_deg(e0) + 1e-6 and abs(p1 - p0) < 1e-6
            and turn <= scene_draws.SUN_AZIMUTH_JITTER_DEG + 1e-6
            and ((e0 > 0) == (e1 > 0) or abs(e0) <= scene_draws.SUN_ELEVATION_FLOOR_DEG))


@pytest.mark.parametrize("name", preset_names())
def test_a_draw_keeps_the_presets_meaning(name):
    base = preset(name)
    draws = [drawn_scene(base, np.random.default_rng(seed)) for seed in range(12)]
    assert all(within_the_presets_meaning(base, drawn) for drawn in draws)
    # The view moves: the camera turns, and the sun moves against it.
    assert len({(d.camera.forward, d.camera.up) for d in draws}) == len(draws)
    assert len({round(frame(d)[2], 6) for d in draws}) == len(draws)


def test_the_meaning_check_refuses_what_a_preset_does_not_mean():
    """within_the_presets_meaning can fail: a sunset whose sun is set, a camera lifted."""
    sunset = preset("sunset")
    assert not within_the_presets_meaning(sunset, sunset.with_sun((0.0, -0.05, -0.9987492)))
    assert not within_the_presets_meaning(sunset, sunset.with_camera(position=(0.0, 10.2, 0.0)))
    assert within_the_presets_meaning(sunset, sunset)


def test_a_sunset_keeps_its_sun_above_the_horizon_and_a_twilight_below():
    for name, above in (("sunset", True), ("twilight", False)):
        for seed in range(40):
            elevation = frame(drawn_scene(preset(name), np.random.default_rng(seed)))[0]
            assert (elevation > 0) == above, (name, seed, elevation)


def scene_tests():
    return [test for spec in load_specs().values() for test in spec.tests if test.kind == "scene"]


def test_under_seed_0_a_scene_test_renders_its_preset():
    for test in scene_tests():
        assert scene_of_test(test, 0) == test.preset_scene


def test_under_another_seed_every_scene_test_draws_its_own_view_the_same_every_time():
    for test in scene_tests():
        drawn = scene_of_test(test, 7)
        assert drawn == scene_of_test(test, 7)
        assert drawn != test.preset_scene and drawn != scene_of_test(test, 8)
        assert within_the_presets_meaning(test.preset_scene, drawn)
