"""`atmos bench`: the quick benchmark runs, writes sane files, and reruns to identical errors;
the program is specialised to what the view can see without changing the image."""
import csv
import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from framework import reference
from framework.bench import BenchPlan, plot, run_bench
from framework.bench.config import CURVES, curve_of
from framework.bench.specialisation import sky_only_scene
from framework.bench.sweep import SLOW_CONVERGED, SLOW_CONVERGED_BOUND
from framework.bench.timing import FrameTimer, Job
from framework.programs import scene_defines, view_may_see_planet, view_may_see_sunlit_ground
from framework.renderer import Renderer
from framework.scene import METHODS, Method, Scene, preset, preset_names

QUICK = BenchPlan.quick()


@pytest.fixture(scope="module")
def quick_run(ctx, tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    lines = []
    result = run_bench(out, QUICK, progress=False, log=lines.append, ctx=ctx)
    return out, result, lines


def _csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_every_configuration_has_a_finite_time_and_error(quick_run):
    out, _, _ = quick_run
    rows = _csv(out / "bench.csv")
    expected = {(name, m.label) for name in QUICK.presets for m in QUICK.sweep.methods()}
    assert {(r["preset"], r["label"]) for r in rows} == expected
    assert len(rows) == len(expected)
    for r in rows:
        low, median, high = float(r["time_min_ms"]), float(r["time_ms"]), float(r["time_max_ms"])
        assert 0 < low <= median <= high < math.inf, r
        assert float(r["wall_ms"]) > 0, r
        for key in ("mean_relative", "p99_relative"):
            assert 0 <= float(r[key]) < math.inf, r
        assert 0 <= int(r["max_display_levels"]) <= 255 and int(r["non_finite"]) == 0, r
        assert r["curve"] in CURVES
        assert (r["width"], r["height"]) == tuple(str(v) for v in QUICK.size)


def test_markdown_report_has_every_section_and_preset(quick_run):
    out, _, _ = quick_run
    text = (out / "bench.md").read_text()
    for title in ("Equal error", "3x faster", "N = M = 64 within 0.5%", "Cost growth",
                  "Specialisation", "closed forms are valid", "Fitted scale()", "Pareto fronts"):
        assert title in text, title
    for name in QUICK.presets:
        assert f"| {name} |" in text
    assert "llvmpipe" in text or "OpenGL" in text          # the machine is named
    assert "nan" not in text.lower().replace("nanoseconds", "")


def test_pictures_when_matplotlib_is_there(quick_run):
    out, _, lines = quick_run
    if plot.matplotlib_missing():
        assert plot.matplotlib_missing() in lines
    else:
        for name in ("pareto.png", "scaling.png", "validity.png"):
            assert (out / name).stat().st_size > 1000


def test_without_matplotlib_it_says_so_in_one_line_and_still_writes_the_tables(ctx, tmp_path, monkeypatch):
    monkeypatch.setattr(plot, "matplotlib_missing", lambda: "matplotlib is not installed")
    plan = dataclasses.replace(QUICK, presets=("noon_horizon",), sections=("sweep",))
    lines = []
    run_bench(tmp_path, plan, progress=False, log=lines.append, ctx=ctx)
    assert lines.count("matplotlib is not installed") == 1
    assert (tmp_path / "bench.csv").exists() and (tmp_path / "bench.md").exists()
    assert not list(tmp_path.glob("*.png"))


def test_errors_are_identical_on_a_rerun(ctx, quick_run, tmp_path, monkeypatch):
    """On a fresh renderer (programs compiled again, tables built again); the rerun's tables only
    (its pictures, half its time, are drawn as if matplotlib were missing)."""
    monkeypatch.setattr(plot, "matplotlib_missing", lambda: "matplotlib is not installed")
    out, _, _ = quick_run
    run_bench(tmp_path, dataclasses.replace(QUICK, sections=("sweep",)), progress=False,
              log=lambda _: None, ctx=ctx)
    first, second = _csv(out / "bench.csv"), _csv(tmp_path / "bench.csv")
    columns = ("preset", "label", "mean_relative", "p99_relative", "max_display_levels", "non_finite")
    assert [[r[c] for c in columns] for r in first] == [[r[c] for c in columns] for r in second]


def test_slow_integral_at_64_is_within_half_a_percent_on_every_preset(quick_run):
    """A correctness property of the slow integral (every benchmark preset is smooth enough)."""
    _, result, _ = quick_run
    converged = [r for r in result.rows if r.curve == "slow"
                 and (r.view_samples, r.light_samples) == SLOW_CONVERGED]
    assert {r.preset for r in converged} == set(QUICK.presets)
    for r in converged:
        assert r.mean_relative < SLOW_CONVERGED_BOUND, (r.preset, r.mean_relative)


def test_specialised_images_are_identical_in_the_run(quick_run):
    _, result, _ = quick_run
    assert result.specialisation.rows
    for row in result.specialisation.rows:
        assert row.max_difference == 0.0, row
        assert "terrain" in row.generic_defines and "terrain" not in row.specialised_defines
    assert result.specialisation.builds_without_lut == 0


def test_the_timer_draws_what_the_renderer_draws(ctx, solution_renderer):
    """The frame timer binds the pass itself (to leave the CPU-side source assembly out of
    the time); its image must be the renderer's."""
    timer = FrameTimer(ctx, warmup=1, frames=1)
    scene = preset("sunset")
    for method in (Method("slow", 4, 3), Method("lut", 5, 16, (32, 64)), Method("closed", 6),
                   Method("closed", 6, scale_fit="fitted")):
        timer.time_jobs([Job(solution_renderer, scene, method, 24, 16),
                         Job(solution_renderer, preset("from_space"), Method("slow", 2, 2), 8, 8)])
        drawn = np.frombuffer(timer.framebuffer(24, 16).read(components=4, dtype="f4"), np.float32)
        drawn = drawn.reshape(16, 24, 4)[::-1, :, :3]
        assert np.array_equal(drawn, solution_renderer.render(scene, method, 24, 16).hdr), method.label
    timer.release()


def test_curves_of_methods():
    assert curve_of(Method("closed", 4, scale_fit="fitted")) == "closed-fitted"
    assert [curve_of(Method(m)) for m in METHODS] == list(METHODS)


def test_cli_bench_runs_a_section(tmp_path):
    """In a child process: the command makes its own OpenGL context."""
    def atmos(*args):
        return subprocess.run([sys.executable, "-m", "framework.cli", "bench", "--quick", *args,
                               "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
    done = atmos("--only", "headline", "--no-progress")
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "bench.md").read_text()
    assert "3x faster" in text and "Pareto" not in text
    assert "atmos bench (quick)" in done.stdout
    for bad, message in ((("--only", "nonsense"), "unknown section"),
                         (("--scenes", "no_such_scene"), "unknown scene"),
                         (("--frames", "0"), "at least 1")):
        done = atmos(*bad)
        assert done.returncode == 2 and message in done.stderr, (bad, done.stderr)


# --- specialisation from the view ---------------------------------------------------------

def _ground_pixels(scene: Scene, width: int, height: int) -> int:
    """Pixels whose primary ray meets the planet, in float64, as the reference decides."""
    eye = np.asarray(scene.camera.position)
    dirs = reference.camera_rays(scene.camera, width, height).reshape(-1, 3)
    _, far = reference.ray_sphere(eye, dirs, scene.planet.radius)
    return int(((dirs @ eye < 0.0) & (far > 0.0)).sum())


def _random_cameras(count: int, seed: int = 5):
    rng = np.random.default_rng(seed)
    base = Scene()
    for _ in range(count):
        kind = rng.integers(3)
        radius = (10.0 + rng.uniform(0, 0.25) if kind == 0 else 10.0 if kind == 1
                  else 10.0 * np.exp(rng.uniform(0, np.log(100))))
        position = rng.normal(size=3)
        position *= radius / np.linalg.norm(position)
        forward = rng.normal(size=3)
        up = rng.normal(size=3)
        if abs(np.dot(forward, up)) > 0.99 * np.linalg.norm(forward) * np.linalg.norm(up):
            continue
        yield base.with_camera(position=tuple(position), forward=tuple(forward), up=tuple(up),
                               fov_y=float(rng.uniform(5, 120)))


def test_terrain_is_left_out_only_where_no_ray_can_meet_the_planet():
    """Conservative: a view judged sky-only has no ground pixel at any image size; and the
    judgement is not vacuous (many random views are judged sky-only)."""
    sky_only = 0
    for scene in _random_cameras(400):
        for width, height in ((33, 17), (64, 64), (17, 40)):
            seen = view_may_see_planet(scene, width / height)
            assert view_may_see_planet(scene, None) or not seen       # unknown aspect: wider
            if not seen:
                sky_only += 1
                assert _ground_pixels(scene, width, height) == 0, scene.camera
    assert sky_only > 100


def _lit_ground_pixels(scene: Scene, width: int, height: int) -> int:
    """Pixels whose primary ray meets the planet where the sun is above its horizon (float64)."""
    eye = np.asarray(scene.camera.position)
    dirs = reference.camera_rays(scene.camera, width, height).reshape(-1, 3)
    near, far = reference.ray_sphere(eye, dirs, scene.planet.radius)
    hits = (dirs @ eye < 0.0) & (far > 0.0)
    ground = eye + np.maximum(np.nan_to_num(near), 0.0)[:, None] * dirs
    return int((hits & (ground @ np.asarray(scene.sun.direction) > 0.0)).sum())


def test_views_of_the_ground_keep_the_terrain():
    for name in preset_names():
        scene = preset(name)
        if _lit_ground_pixels(scene, 64, 48):
            assert "HAS_TERRAIN" in scene_defines(scene, Method("slow"), 64 / 48), name
        elif _ground_pixels(scene, 64, 48):         # twilight: the ground in view is all night
            assert not view_may_see_sunlit_ground(scene), name
    # Sea level exactly, looking along the horizontal: the lower half is ground.
    grazing = preset("grazing")
    assert "HAS_TERRAIN" in scene_defines(grazing, Method("closed"), 4 / 3)
    # Just above the horizon from sea level exactly: within the safety margin, kept.
    up = np.radians(0.03)
    skim = grazing.with_camera(forward=(0.0, np.sin(up + np.radians(25.0)), -np.cos(up + np.radians(25.0))),
                               fov_y=50.0)
    assert "HAS_TERRAIN" in scene_defines(skim, Method("closed"), 4 / 3)


def test_terrain_is_left_out_only_where_no_ground_in_view_is_lit():
    """Conservative: a view judged to see no lit ground has no lit ground pixel; and the
    judgement is not vacuous."""
    rng = np.random.default_rng(11)
    unlit = 0
    for scene in _random_cameras(300):
        sun = rng.normal(size=3)
        scene = dataclasses.replace(scene, sun=dataclasses.replace(scene.sun, direction=tuple(sun / np.linalg.norm(sun))))
        if not view_may_see_sunlit_ground(scene):
            unlit += 1
            assert _lit_ground_pixels(scene, 40, 30) == 0, scene
    assert unlit > 30


def test_a_view_of_the_night_ground_renders_identically_with_and_without_the_terrain(ctx, solution_renderer):
    generic = Renderer(ctx)
    generic.programs.specialise = False
    scene = preset("twilight")
    assert _ground_pixels(scene, 40, 30) > 0 and "HAS_TERRAIN" not in scene_defines(scene, Method("lut"), 4 / 3)
    for method in (Method("slow", 4, 4), Method("lut", 6), Method("precomputed"), Method("skyview", 6)):
        a = generic.render(scene, method, 40, 30).hdr
        b = solution_renderer.render(scene, method, 40, 30).hdr
        assert np.array_equal(a, b), method.label
        assert b.max() > 0.0


def test_sky_only_views_drop_terrain_and_km_zero_drops_mie():
    sky = sky_only_scene(mie=False)
    assert scene_defines(sky, Method("lut"), 4 / 3) == {"METHOD_LUT": 1}
    assert scene_defines(sky, Method("lut"), 4 / 3, specialise=False) == {
        "METHOD_LUT": 1, "HAS_TERRAIN": 1, "HAS_MIE": 1}
    assert "HAS_MIE" in scene_defines(sky_only_scene(mie=True), Method("slow"), 1.0)


@pytest.mark.parametrize("mie", [True, False])
def test_a_sky_only_view_renders_identically_with_and_without_specialisation(ctx, solution_renderer, mie):
    generic = Renderer(ctx)
    generic.programs.specialise = False
    scene = sky_only_scene(mie)
    for method in (Method("slow", 6, 6), Method("lut", 6), Method("closed", 6),
                   Method("closed", 6, scale_fit="fitted")):
        a = generic.render(scene, method, 40, 30).hdr
        b = solution_renderer.render(scene, method, 40, 30).hdr
        assert np.array_equal(a, b), method.label
        assert b.max() > 0.05                   # a real sky, not an empty picture
