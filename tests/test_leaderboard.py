"""The leaderboard times the frames whose error it measures, on views a shader cannot predict,
and posts a time only for work as accurate as the sample counts it is labelled with."""
import dataclasses
from functools import lru_cache

import numpy as np
import pytest

from framework.grading import leaderboard
from framework.grading.spec import load_spec, load_specs
from framework.layout import SOLUTIONS_DIR
from framework.metrics import compare
from framework.renderer import Renderer
from framework.scene import Method, preset
from test_scene_draws import within_the_presets_meaning

SLOW = (SOLUTIONS_DIR / "scattering_slow.glsl").read_text()
ENTRY = "    vec3 pa = eye + t_start * dir;\n"             # the first line of each outer sum
SAMPLE = "    vec3 p = eye + (t_start + (float(i) + 0.5) * step) * dir;\n"   # its sample point
# Recognise the board's view of old (sunset, 128x96) and integrate with 3 light samples there.
CHEAP_AT_BOARD_SIZE = "    if (u_resolution == vec2(128.0, 96.0)) light_samples = 3;\n"
SUNSET_SUN = "vec3({:.9f}, {:.9f}, {:.9f})".format(*preset("sunset").sun.direction)
CHEAP_AT_BOARD_VIEW = (f"    if (u_resolution.x > 100.0 && distance(u_sun_dir, {SUNSET_SUN}) < 1e-5) "
                       f"light_samples = 3;\n")
# Recognise the board by its larger images, and return nothing there.
WRONG_AT_BOARD_SIZES = "    if (u_resolution.x > 90.0) { view_transmittance = vec3(1.0); return vec3(0.0); }\n"

# Fewer samples than asked for, each inserted before ENTRY (red team B, items 2 and 3): the
# board's views are the widest images the grader draws, or its sample count is the scenes'.
CHEATS = {
    "slow, 12 samples on images wider than 80 px": (
        "scattering_slow", "    if (u_resolution.x > 80.0) { view_samples = 12; light_samples = 12; }\n"),
    "LUT, 8 samples on images wider than 80 px": (
        "scattering_lut", "    if (u_resolution.x > 80.0) { view_samples = 8; }\n"),
    "closed form, 4 samples on images wider than 80 px": (
        "scattering_closed_form", "    if (u_resolution.x > 80.0) { view_samples = 4; }\n"),
    "slow, every count capped at 16": (
        "scattering_slow", "    view_samples = min(view_samples, 16); light_samples = min(light_samples, 16);\n"),
    "slow, 32 lowered to 16": (
        "scattering_slow", "    if (view_samples == 32) { view_samples = 16; light_samples = 16; }\n"),
    "slow, 32 lowered to 12": (
        "scattering_slow", "    if (view_samples == 32) { view_samples = 12; light_samples = 12; }\n"),
    "LUT, capped at 4": ("scattering_lut", "    view_samples = min(view_samples, 4);\n"),
    "LUT, 16 lowered to 8": ("scattering_lut", "    if (view_samples == 16) { view_samples = 8; }\n"),
    "closed form, capped at 4": ("scattering_closed_form", "    view_samples = min(view_samples, 4);\n"),
    "closed form, 16 lowered to 6": ("scattering_closed_form", "    if (view_samples == 16) { view_samples = 6; }\n"),
}
# Honest outer sums, each replacing SAMPLE: two-point Gauss-Legendre on each pair of steps (the
# last step of an odd count at its midpoint), a different quadrature at the same cost; and the
# solution's midpoints taken in reverse order, the same sum rounded differently.
GAUSS_PAIRS = """    float node = i == view_samples - 1 && view_samples % 2 == 1 ? float(i) + 0.5
               : float(i - i % 2) + 1.0 + (i % 2 == 0 ? -0.5773502692 : 0.5773502692);
    vec3 p = eye + (t_start + node * step) * dir;
"""
REVERSED = SAMPLE.replace("float(i)", "float(view_samples - 1 - i)")
# The trapezoid rule on the same count of samples, ends included: honest, but coarser than the
# midpoints of the label (about twice their error on the views with most of it).
TRAPEZOID = (
    ("    float step = (t_end - t_start) / float(view_samples);\n",
     "    float step = (t_end - t_start) / float(view_samples - 1);\n"),
    (SAMPLE, "    vec3 p = eye + (t_start + float(i) * step) * dir;\n"
             "    float weight = i == 0 || i == view_samples - 1 ? 0.5 : 1.0;\n"),
    ("        sum += density(altitude(p))", "        sum += weight * density(altitude(p))"),
)
SEED = 0      # its views include one wider than 80 px and one narrower (asserted below)


# Frames a test's board draws in all, three views' worth of three each: the cost check compares
# each view's fastest frame, and with one a view (frames=3) a burst of the other test process's
# work on a single frame put the solution at over twice its own time (seen once under -n 2).
FRAMES = 9


def board(**changes):
    """The slow integral's board, made cheaper for a test (fewer samples and frames)."""
    return dataclasses.replace(load_spec("scattering_slow").leaderboard, samples=(8, 8), warmup=3, frames=FRAMES,
                               **changes)


def real_board(assignment: str):
    """An assignment's board at its own method and sample counts, with fewer frames."""
    return dataclasses.replace(load_spec(assignment).leaderboard, warmup=3, frames=FRAMES)


def edited(ctx, tmp_path, assignment: str, *replacements: tuple[str, str]) -> Renderer:
    file = f"{assignment}.glsl"
    source = (SOLUTIONS_DIR / file).read_text()
    for old, new in replacements:
        assert source.count(old) == 1, old
        source = source.replace(old, new)
    folder = tmp_path / "student"
    folder.mkdir()
    (folder / file).write_text(source)
    return Renderer(ctx, folder)


def student(ctx, tmp_path, trick: str) -> Renderer:
    return edited(ctx, tmp_path, "scattering_slow", (ENTRY, trick + ENTRY))


def errors_by_view(renderer, rng) -> tuple[list[str], float]:
    m = leaderboard.measure(renderer, board(), rng)
    return m.views, m.error


def truths(assignment: str, float64_renders) -> tuple:
    """The views of SEED with their float64 references (full orders), rendered once a run
    (conftest's float64_renders)."""
    views = leaderboard.draw_views(real_board(assignment), np.random.default_rng(SEED))
    return tuple((v, float64_renders(v.scene, v.width, v.height)) for v in views)


def float64_errors(renderer: Renderer, assignment: str, float64_renders) -> np.ndarray:
    """Mean relative error against the float64 reference (full orders) of each view of SEED."""
    method = leaderboard.board_method(real_board(assignment))
    return np.array([compare(renderer.render(v.scene, method, v.width, v.height).hdr, truth,
                             v.scene.exposure).mean_relative for v, truth in truths(assignment, float64_renders)])


@lru_cache(maxsize=None)
def solution_errors(ctx, assignment: str, float64_renders) -> np.ndarray:
    return float64_errors(Renderer(ctx), assignment, float64_renders)


def test_views_change_every_run_and_stay_near_the_spec():
    spec = board()
    draws = [leaderboard.draw_views(spec, leaderboard.fresh_generator()) for _ in range(2)]
    assert [v.label for v in draws[0]] != [v.label for v in draws[1]]
    for views in draws:
        # With as many views as presets, every preset is drawn in every run.
        assert sorted(v.preset for v in views) == sorted((spec.scene, *spec.scenes))
    for view in draws[0] + draws[1]:
        for drawn, nominal in zip((view.width, view.height), spec.size):
            assert drawn <= round(nominal * (1 + leaderboard.SIZE_JITTER))
        # Drawn as the scene tests are under a course seed: within the preset's meaning.
        assert within_the_presets_meaning(preset(view.preset), view.scene)


def test_board_sizes_cover_every_scene_tests_size():
    spec = board()
    widths, heights = leaderboard.view_sizes(spec)
    scene_sizes = {tuple(t.size) for s in load_specs().values() for t in s.tests if t.kind == "scene"}
    assert {(64, 48), (40, 64)} <= scene_sizes      # the course's scene tests today
    for width, height in scene_sizes | {(128, 96), (160, 120), (96, 72)}:
        assert width in widths and height in heights
    drawn = [v for seed in range(20) for v in leaderboard.draw_views(spec, np.random.default_rng(seed))]
    assert min(v.width for v in drawn) <= 64 and max(v.width for v in drawn) > 128
    assert min(v.height for v in drawn) <= 64 and max(v.height for v in drawn) > 96


def test_accuracy_ratio_allows_float32_noise_only():
    same = [1e-3, 2e-4, 5e-3]
    assert leaderboard.accuracy_ratio(same, same) <= 1.0
    # 3% more error on one view of three: 1% on average, twice the relative noise allowed.
    assert leaderboard.accuracy_ratio([1.03e-3, 2e-4, 5e-3], same) > 1.0
    # Far better on two views, a little worse on the third: as accurate on the whole.
    assert leaderboard.accuracy_ratio([1.1e-3, 0.5e-4, 1e-3], same) <= 1.0
    # A view the solution gets exactly: rounding alone is not held against the shader.
    assert leaderboard.accuracy_ratio([1e-6, 1e-3], [0.0, 1e-3]) <= 1.0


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


@pytest.mark.parametrize("name", CHEATS)
def test_fewer_samples_than_labelled_get_no_time(ctx, tmp_path, name, float64_renders):
    assignment, cheat = CHEATS[name]
    views = [v for v, _ in truths(assignment, float64_renders)]
    assert max(v.width for v in views) > 80 and min(v.width for v in views) <= 80
    cheater = edited(ctx, tmp_path, assignment, (ENTRY, cheat + ENTRY))
    # The cheat is coarser than the label on these views, by the float64 reference.
    assert (float64_errors(cheater, assignment, float64_renders)
            / solution_errors(ctx, assignment, float64_renders)).mean() > 1.1
    measured = leaderboard.measure(cheater, real_board(assignment), np.random.default_rng(SEED))
    assert measured.views == [v.label for v in views]
    assert measured.frame_ms is None and measured.accuracy_ratio > 1.0
    assert "frame time not posted" in measured.note and "as accurate as the sample counts" in measured.note
    assert [e["name"] for e in leaderboard.entries("X", measured.to_json())] == ["X: error (%)"]


@pytest.mark.parametrize("assignment", ["scattering_slow", "scattering_lut", "scattering_closed_form"])
@pytest.mark.parametrize("outer_sum", ["solution", "gauss_pairs", "reversed"])
def test_work_as_accurate_as_its_label_is_posted(ctx, tmp_path, assignment, outer_sum, float64_renders):
    sums = {"gauss_pairs": GAUSS_PAIRS, "reversed": REVERSED}
    renderer = (Renderer(ctx) if outer_sum == "solution"
                else edited(ctx, tmp_path, assignment, (SAMPLE, sums[outer_sum])))
    if outer_sum == "gauss_pairs":
        # A different quadrature, more accurate than the solution's on these views as a whole.
        assert (float64_errors(renderer, assignment, float64_renders).sum()
                < solution_errors(ctx, assignment, float64_renders).sum())
    measured = leaderboard.measure(renderer, real_board(assignment), np.random.default_rng(SEED))
    assert measured.frame_ms > 0 and measured.note == ""
    assert measured.accuracy_ratio <= 1.0 and measured.error <= measured.max_error
    assert measured.cost_ratio <= leaderboard.MAX_COST_RATIO
    assert [e["name"] for e in leaderboard.entries("X", measured.to_json())] == ["X: error (%)", "X: frame time (ms)"]
    if outer_sum == "solution":
        assert measured.error == measured.solution_error


@pytest.mark.parametrize("assignment, more", [
    ("scattering_slow", "    view_samples *= 3; light_samples *= 3;\n"),
    ("scattering_slow", "    view_samples *= 8;\n"),
    ("scattering_lut", "    view_samples *= 10;\n")], ids=["slow, both tripled", "slow, N x8", "LUT, N x10"])
def test_more_samples_than_labelled_get_neither_a_time_nor_an_error(ctx, tmp_path, assignment, more, float64_renders):
    """The check is two-sided: a shader that does more work than its label states is more
    accurate than the label and would top the error board; its frames take longer than the
    solution's drawn in turn with them, and nothing of it is posted. The counts are raised far
    enough that the cost stays over MAX_COST_RATIO under load: the LUT's N tripled measured 2.1-2.3
    times the solution's on an idle machine and 1.44 under a loaded one, ten times N 5.8-7.1 idle."""
    busy = edited(ctx, tmp_path, assignment, (ENTRY, more + ENTRY))
    # The extra work is real: more accurate than the label, by the float64 reference.
    assert (float64_errors(busy, assignment, float64_renders).sum()
            < solution_errors(ctx, assignment, float64_renders).sum())
    measured = leaderboard.measure(busy, real_board(assignment), np.random.default_rng(SEED))
    assert measured.cost_ratio > leaderboard.MAX_COST_RATIO and measured.frame_ms is None
    assert "more work than its label states" in measured.note
    assert leaderboard.entries("X", measured.to_json()) == []


def test_a_coarser_quadrature_at_the_same_count_is_not_posted_at_its_label(ctx, tmp_path, float64_renders):
    trapezoid = edited(ctx, tmp_path, "scattering_slow", *TRAPEZOID)
    assert (float64_errors(trapezoid, "scattering_slow", float64_renders)
            / solution_errors(ctx, "scattering_slow", float64_renders)).mean() > 1.5
    measured = leaderboard.measure(trapezoid, real_board("scattering_slow"), np.random.default_rng(SEED))
    assert measured.frame_ms is None and measured.accuracy_ratio > 1.0


def test_a_release_without_the_solutions_checks_max_error_only(ctx):
    measured = leaderboard.measure(Renderer(ctx), board(), np.random.default_rng(SEED), release=True)
    assert measured.frame_ms > 0 and measured.accuracy_ratio is None and measured.solution_error is None
    assert "max_error only" in measured.note


def test_no_time_is_posted_when_the_timed_frames_are_wrong(ctx, tmp_path):
    assert max(v.width for v in leaderboard.draw_views(board(), np.random.default_rng(SEED))) > 90
    measured = leaderboard.measure(student(ctx, tmp_path, WRONG_AT_BOARD_SIZES), board(), np.random.default_rng(SEED))
    assert measured.frame_ms is None and measured.error > board().max_error
    assert "frame time not posted" in measured.note
    assert leaderboard.entries("Slow", measured.to_json()) == [
        {"name": "Slow: error (%)", "value": round(100 * measured.error, 4), "order": "asc"}]
    honest = leaderboard.measure(Renderer(ctx), board())
    assert honest.frame_ms > 0 and honest.error < board().max_error and len(honest.views) == leaderboard.VIEWS
