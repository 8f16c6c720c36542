"""A camera outside the atmosphere shades only the pixels whose rays can meet it (renderer.
atmosphere_rectangle): the image is the same, bit for bit, as one shaded everywhere."""
import dataclasses

import numpy as np
import pytest

from framework import reference
from framework.renderer import atmosphere_rectangle
from framework.scene import Camera, Method, preset

SPACE_PRESETS = ("far_away", "from_space", "terminator", "top_of_atmosphere")


def shaded_everywhere(renderer, scene, method, width, height, monkeypatch):
    monkeypatch.setattr("framework.renderer.atmosphere_rectangle", lambda *args: None)
    hdr = renderer.render(scene, method, width, height).hdr.copy()
    monkeypatch.undo()
    return hdr


@pytest.mark.parametrize("method", ["slow", "precomputed", "closed"])
@pytest.mark.parametrize("name", SPACE_PRESETS)
def test_the_picture_is_the_same_shaded_only_inside_the_rectangle(solution_renderer, monkeypatch, name, method):
    scene, m = preset(name), Method(method, 4, 4)
    whole = shaded_everywhere(solution_renderer, scene, m, 80, 60, monkeypatch)
    assert np.array_equal(solution_renderer.render(scene, m, 80, 60).hdr, whole)


def test_the_rectangle_holds_every_ray_that_meets_the_air_and_is_small_far_away():
    for name in SPACE_PRESETS + ("noon_horizon",):
        scene = preset(name)
        rays = reference.camera_rays(scene.camera, 160, 120)
        eye = np.asarray(scene.camera.position, float)
        along = rays @ eye
        meets = (along < 0) & (eye @ eye - along ** 2 <= scene.atmosphere.radius ** 2)
        rect = atmosphere_rectangle(scene, 160, 120)
        if rect is None:
            assert name in ("noon_horizon", "top_of_atmosphere")      # cameras in or at the air
            continue
        x, y, w, h = rect
        rows, cols = np.nonzero(meets)          # row 0 is the top; the rectangle's y the bottom
        assert cols.min() >= x and cols.max() < x + w
        assert (119 - rows).min() >= y and (119 - rows).max() < y + h
    x, y, w, h = atmosphere_rectangle(preset("far_away"), 160, 120)
    assert w * h < 0.5 * 160 * 120          # 94 x 94 of 160 x 120


def test_an_atmosphere_reaching_behind_the_camera_gets_no_rectangle():
    scene = preset("from_space")
    beside = dataclasses.replace(scene, camera=Camera(position=(0.0, 0.0, 10.3), forward=(1.0, 0.0, 0.0),
                                                      up=(0.0, 0.0, 1.0), fov_y=60.0))
    assert atmosphere_rectangle(beside, 80, 60) is None
