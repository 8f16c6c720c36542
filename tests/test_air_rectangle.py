"""A camera outside the atmosphere shades only the pixels whose rays can meet it (renderer.
atmosphere_outline, the polygon drawn, and its bounding rectangle): the image is the same, bit
for bit, as one shaded everywhere."""
import dataclasses

import numpy as np
import pytest

from framework import reference
from framework.renderer import atmosphere_outline, atmosphere_rectangle, outline_bands
from framework.scene import Camera, Method, preset

SPACE_PRESETS = ("far_away", "from_space", "terminator", "top_of_atmosphere")


def shaded_everywhere(renderer, scene, method, width, height, monkeypatch):
    monkeypatch.setattr("framework.renderer.atmosphere_outline", lambda *args: None)
    hdr = renderer.render(scene, method, width, height).hdr.copy()
    monkeypatch.undo()
    return hdr


@pytest.mark.parametrize("method", ["slow", "precomputed", "closed"])
@pytest.mark.parametrize("name", SPACE_PRESETS)
def test_the_picture_is_the_same_shaded_only_inside_the_rectangle(solution_renderer, monkeypatch, name, method):
    scene, m = preset(name), Method(method, 4, 4)
    whole = shaded_everywhere(solution_renderer, scene, m, 80, 60, monkeypatch)
    assert np.array_equal(solution_renderer.render(scene, m, 80, 60).hdr, whole)


def assert_holds_every_ray_that_meets_the_air(scene, width, height):
    """The rectangle (or the whole image, for None) holds every pixel whose ray meets the air
    (the float64 rays, as reference.camera_rays makes them); returns the rectangle."""
    rays = reference.camera_rays(scene.camera, width, height)
    eye = np.asarray(scene.camera.position, float)
    along = rays @ eye
    meets = (along < 0) & (eye @ eye - along ** 2 <= scene.atmosphere.radius ** 2)
    rect = atmosphere_rectangle(scene, width, height)
    x, y, w, h = rect if rect is not None else (0, 0, width, height)
    rows, cols = np.nonzero(meets)          # row 0 is the top; the rectangle's y the bottom
    assert cols.min() >= x and cols.max() < x + w
    assert (height - 1 - rows).min() >= y and (height - 1 - rows).max() < y + h
    return rect


def test_the_rectangle_holds_every_ray_that_meets_the_air_and_is_small_far_away():
    for name in SPACE_PRESETS + ("noon_horizon",):
        rect = assert_holds_every_ray_that_meets_the_air(preset(name), 160, 120)
        assert (rect is None) == (name == "noon_horizon")          # a camera in the air
    x, y, w, h = atmosphere_rectangle(preset("far_away"), 160, 120)
    assert w * h < 0.5 * 160 * 120          # 94 x 94 of 160 x 120
    # At the top, looking 6.9 degrees down with a 60-degree field: the rows below the
    # horizontal, 40% of the image above it left out (72 of 120 rows, and the margin's).
    assert atmosphere_rectangle(preset("top_of_atmosphere"), 160, 120) == (0, 0, 160, 76)


def test_an_atmosphere_reaching_behind_the_camera_is_bounded_by_the_horizontal():
    """A camera just above the top looking along its horizontal: the air's cone reaches behind
    the camera's plane, and the rectangle is the lower half of the image (and the margins)."""
    scene = preset("from_space")
    beside = dataclasses.replace(scene, camera=Camera(position=(0.0, 0.0, 10.3), forward=(1.0, 0.0, 0.0),
                                                      up=(0.0, 0.0, 1.0), fov_y=60.0))
    assert assert_holds_every_ray_that_meets_the_air(beside, 80, 60) == (0, 0, 80, 33)
    upward = dataclasses.replace(beside, camera=dataclasses.replace(beside.camera, forward=(0.0, 0.0, 1.0),
                                                                     up=(1.0, 0.0, 0.0)))
    assert atmosphere_rectangle(upward, 80, 60) == (0, 0, 0, 0)    # straight up: no ray meets it


def lower_left_triangle(scene, width, height):
    """A stand-in for atmosphere_outline: the triangle below the image's diagonal from its
    top-left to its bottom-right corner (its bounding box the whole image), so that a draw
    that ignores it, or only scissors its box, shows the planet where it keeps black."""
    return np.array([[0.0, 0.0], [float(width), 0.0], [0.0, float(height)]])


def read_rgb(framebuffer, width, height):
    data = np.frombuffer(framebuffer.read(components=4, dtype="f4"), np.float32)
    return data.reshape(height, width, 4)[::-1, :, :3]


def inside_the_triangle(width, height):
    """Pixels (row 0 at the top) whose centres lie a pixel or more inside lower_left_triangle."""
    rows, cols = np.mgrid[0:height, 0:width]
    x, y = cols + 0.5, height - rows - 0.5           # pixel centres from the bottom-left
    return (x / width + y / height - 1.0) * min(width, height) < -1.0


@pytest.mark.parametrize("timed", [False, True])
def test_only_the_outlines_bands_are_shaded_by_the_renderer_and_the_frame_timer(ctx, solution_renderer,
                                                                                monkeypatch, timed):
    """The bench times the frame the renderer draws: with the outline cut to a triangle, the
    frame is the renderer's image inside it and black beyond its bands. At 40x30 the bands are
    rows 0-15 and 16-29 from the bottom; the upper one holds x below 40 (1 - 16 / 30) = 18.7,
    so columns 19 on of the top 14 rows are left black (the bands' box is the whole image)."""
    from framework.frame_timer import FrameTimer, Job
    scene, method = preset("far_away"), Method("precomputed")
    whole = shaded_everywhere(solution_renderer, scene, method, 40, 30, monkeypatch)
    inside = inside_the_triangle(40, 30)
    assert whole[:14, 19:].max() > 0.0 and whole[inside].max() > 0.0    # the planet on both sides
    monkeypatch.setattr("framework.renderer.atmosphere_outline", lower_left_triangle)
    timer = FrameTimer(ctx, warmup=1, frames=1)
    framebuffer = timer.framebuffer(40, 30)
    framebuffer.clear(7.0, 7.0, 7.0, 1.0)
    if timed:
        timer.time_jobs([Job(solution_renderer, scene, method, 40, 30)])
    else:
        solution_renderer.draw(scene, method, framebuffer)
    drawn = read_rgb(framebuffer, 40, 30)
    assert np.array_equal(drawn[inside], whole[inside])
    assert not drawn[:14, 19:].any()
    assert np.array_equal(drawn[:14, :19], whole[:14, :19]) and np.array_equal(drawn[14:], whole[14:])
    timer.release()


def test_bands_by_hand():
    square = np.array([[2.5, 3.0], [10.0, 3.0], [10.0, 40.0], [2.5, 40.0]])
    assert outline_bands(square, 20, 50, rows=16) == [(2, 0, 8, 16), (2, 16, 8, 16), (2, 32, 8, 16)]
    diamond = np.array([[10.0, 0.0], [20.0, 10.0], [10.0, 20.0], [0.0, 10.0]])
    assert outline_bands(diamond, 20, 20, rows=5) == [(5, 0, 10, 5), (0, 5, 20, 5), (0, 10, 20, 5), (5, 15, 10, 5)]


def test_the_outline_holds_every_ray_that_meets_the_air_and_cuts_the_rectangles_corners():
    for name in SPACE_PRESETS:
        scene = preset(name)
        outline = atmosphere_outline(scene, 160, 120)
        rays = reference.camera_rays(scene.camera, 160, 120)
        eye = np.asarray(scene.camera.position, float)
        along = rays @ eye
        meets = (along < 0) & (eye @ eye - along ** 2 <= scene.atmosphere.radius ** 2)
        rows, cols = np.nonzero(meets)
        centres = np.c_[cols + 0.5, 120 - rows - 0.5]
        edges = np.roll(outline, -1, axis=0) - outline
        # Counter-clockwise: every centre is on the left of (or on) every edge.
        cross = edges[:, 0][:, None] * (centres[:, 1][None, :] - outline[:, 1][:, None]) \
            - edges[:, 1][:, None] * (centres[:, 0][None, :] - outline[:, 0][:, None])
        assert cross.min() >= 0.0, name
    x, y, w, h = atmosphere_rectangle(preset("far_away"), 160, 120)
    outline = atmosphere_outline(preset("far_away"), 160, 120)
    area = 0.5 * np.sum(outline[:, 0] * np.roll(outline[:, 1], -1) - np.roll(outline[:, 0], -1) * outline[:, 1])
    assert area < 0.8 * w * h               # a disc's picture: pi / 4 of its square


def test_a_callers_scissor_box_is_kept(ctx, solution_renderer):
    """The demo's split view draws each side within its own scissor box: a camera in space
    shades the air's rectangle inside that box only, clears nothing outside it, and leaves the
    box set as it was."""
    scene, method = preset("from_space"), Method("closed", 4)
    whole = solution_renderer.render(scene, method, 40, 30).hdr
    framebuffer = ctx.framebuffer(color_attachments=[ctx.texture((40, 30), 4, dtype="f4")])
    framebuffer.clear(7.0, 7.0, 7.0, 1.0)
    framebuffer.scissor = (0, 0, 15, 30)
    solution_renderer.draw(scene, method, framebuffer)
    assert framebuffer.scissor == (0, 0, 15, 30)
    framebuffer.scissor = None
    drawn = read_rgb(framebuffer, 40, 30)
    assert np.array_equal(drawn[:, :15], whole[:, :15])
    assert np.all(drawn[:, 15:] == 7.0)
    framebuffer.release()
