"""The window draws an unchanged view once: idle frames reuse its images (only the display pass,
the HUD and the swap run), and a change of view, size, progressive level or shader file
renders again."""
import dataclasses
import shutil

import numpy as np

from framework.demo import controls
from framework.demo.views import Compositor
from framework.layout import SOLUTIONS_DIR
from framework.scene import Method

SIZE = (32, 24)


def _state(view: str = "single"):
    state = controls.initial_state("noon_horizon", Method("slow", 2, 2), source_is_solutions=True)
    return dataclasses.replace(state, view=view)


def test_idle_frames_are_not_rendered_again(ctx):
    compositor = Compositor(ctx, None, lambda message: None)
    state = _state()
    first = compositor.draw(state, SIZE, measure=True)
    image = compositor.targets.read_hdr("left")
    for _ in range(5):                                      # five idle frames
        assert compositor.draw(state, SIZE, measure=True) is first
    assert compositor.renders == 1
    np.testing.assert_array_equal(compositor.targets.read_hdr("left"), image)
    # Display-only changes (tone map, HUD) reuse the images too.
    compositor.draw(dataclasses.replace(state, hud=False, tone_map=state.tone_map), SIZE, measure=True)
    assert compositor.renders == 1
    moved = controls.apply(state, ("sun", 5.0, 0.0), SIZE[1])
    compositor.draw(moved, SIZE, measure=True)
    assert compositor.renders == 2
    assert not np.array_equal(compositor.targets.read_hdr("left"), image)
    compositor.draw(moved, SIZE, measure=True, scale=2)        # progressive while moving
    compositor.draw(moved, SIZE, measure=True)                 # back to full resolution
    compositor.draw(moved, (40, 24), measure=True)             # a new window size
    compositor.draw(_state("split"), (40, 24), measure=True)   # another view
    assert compositor.renders == 6
    compositor.release()


def test_an_edited_shader_file_renders_again(ctx, tmp_path):
    source = tmp_path / "student"
    source.mkdir()
    shutil.copy(SOLUTIONS_DIR / "camera.glsl", source / "camera.glsl")
    compositor = Compositor(ctx, source, lambda message: None)
    state = _state()
    compositor.draw(state, SIZE)
    compositor.draw(state, SIZE)
    assert compositor.renders == 1
    text = (source / "camera.glsl").read_text()
    (source / "camera.glsl").write_text(text + "\n// edited\n")
    compositor.draw(state, SIZE)
    assert compositor.renders == 2
    compositor.release()
