"""The leaderboard times the frames whose error it measures, on views a shader cannot predict."""
import dataclasses
import math

import numpy as np
import pytest

from framework.grading import leaderboard
from framework.grading.spec import load_spec
from framework.layout import SOLUTIONS_DIR
from framework.renderer import Renderer
from framework.scene import Method, preset

SLOW = (SOLUTIONS_DIR / "scattering_slow.glsl").read_text()
ENTRY = "    vec3 pa = eye + t_start * dir;\n"
# Recognise the board's view of old (sunset, 128x96) and integrate with 3 light samples there.
CHEAP_AT_BOARD_SIZE = "    if (u_resolution == vec2(128.0, 96.0)) light_samples = 3;\n"
SUNSET_SUN = "vec3({:.9f}, {:.9f}, {:.9f})".format(*preset("sunset").sun.direction)
CHEAP_AT_BOARD_VIEW = (f"    if (u_resolution.x > 100.0 && distance(u_sun_dir, {SUNSET_SUN}) < 1e-5) "
                       f"light_samples = 3;\n")
# Recognise the board by its larger images, and return nothing there.
WRONG_AT_BOARD_SIZES = "    if (u_resolution.x > 90.0) { view_transmittance = vec3(1.0); return vec3(0.0); }\n"


def board(**changes):
    """The slow integral's board, made cheaper for a test (fewer samples and frames)."""
    return dataclasses.replace(load_spec("scattering_slow").leaderboard, samples=(8, 8), warmup=3, frames=3,
                               **changes)


def student(ctx, tmp_path, trick: str) -> Renderer:
    folder = tmp_path / "student"
    folder.mkdir()
    assert SLOW.count(ENTRY) == 1
    (folder / "scattering_slow.glsl").write_text(SLOW.replace(ENTRY, trick + ENTRY))
    return Renderer(ctx, folder)


def errors_by_view(renderer, rng) -> tuple[list[str], float]:
    m = leaderboard.measure(renderer, board(), rng)
    return m.views, m.error


def test_views_change_every_run_and_stay_near_the_spec():
    spec = board()
    draws = [leaderboard.draw_views(spec, leaderboard.fresh_generator()) for _ in range(2)]
    assert [v.label for v in draws[0]] != [v.label for v in draws[1]]
    for view in draws[0] + draws[1]:
        assert view.preset in (spec.scene, *spec.scenes)
        for drawn, nominal in zip((view.width, view.height), spec.size):
            assert abs(drawn - nominal) <= leaderboard.SIZE_JITTER * nominal + 0.5
        base, moved = preset(view.preset).sun.direction, view.scene.sun.direction
        assert math.isclose(np.linalg.norm(moved), 1.0, rel_tol=1e-9)
        elevation = lambda d: math.degrees(math.asin(d[1]))
        assert abs(elevation(moved) - elevation(base)) <= leaderboard.SUN_ELEVATION_JITTER_DEG + 1e-9
        assert view.scene.camera == preset(view.preset).camera


@pytest.mark.parametrize("trick", [CHEAP_AT_BOARD_SIZE, CHEAP_AT_BOARD_VIEW], ids=["size", "view"])
def test_a_shader_that_recognises_the_old_board_view_never_takes_its_cheap_path(ctx, tmp_path, trick):
    cheater, honest = student(ctx, tmp_path, trick), Renderer(ctx)
    # The trick is real: at the board's old view the cheater's image is not the solution's.
    scene, method = preset("sunset"), Method("slow", 8, 8)
    assert not np.array_equal(cheater.render(scene, method, 128, 96).hdr, honest.render(scene, method, 128, 96).hdr)
    # On the views the board draws, it renders exactly what the solution renders: the cheap
    # path never runs, so it cannot earn a faster time.
    for seed in range(3):
        views, error = errors_by_view(cheater, np.random.default_rng(seed))
        assert (views, error) == errors_by_view(honest, np.random.default_rng(seed))


def test_no_time_is_posted_when_the_timed_frames_are_wrong(ctx, tmp_path):
    measured = leaderboard.measure(student(ctx, tmp_path, WRONG_AT_BOARD_SIZES), board())
    assert measured.frame_ms is None and measured.error > board().max_error
    assert "frame time not posted" in measured.note
    assert leaderboard.entries("Slow", measured.to_json()) == [
        {"name": "Slow: error (%)", "value": round(100 * measured.error, 4), "order": "asc"}]
    honest = leaderboard.measure(Renderer(ctx), board())
    assert honest.frame_ms > 0 and honest.error < board().max_error and len(honest.views) == leaderboard.VIEWS
