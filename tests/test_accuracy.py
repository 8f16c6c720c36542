"""`atmos render --max-error` and framework.accuracy: the choice meets its target against the
float64 reference (framework.reference's render, kept for the run by the session's fixture,
whose copies are its arrays to the bit: tests/test_choice_cache.py), costs no more than the slow
integral's cheapest configuration within the target, is the same on repeated runs under a
simulated noisy timer while a clearly faster candidate still wins, and bad targets are refused
in one line."""
import math
import random
import statistics

import numpy as np
import pytest

from framework.accuracy import (TIE_MARGIN, TIMING_BLOCKS, Chooser, Choice, Measured, check_order,
                                ranked, tie_groups)
from framework.frame_timer import FrameTimes
from framework.cli import main
from framework.metrics import compare
from framework.renderer import loop_iterations
from framework.image import display_values
from framework.scene import Method, preset, preset_names

SIZE = (48, 36)
PRESETS = ("noon_horizon", "sunset", "twilight", "from_space")
TARGETS = (0.01, 0.001)
LADDER = (1, 2, 4, 8, 16, 32, 64)


@pytest.fixture(scope="module")
def chooser(solution_renderer, float64_references):
    # These tests check the error and the samples, not the timing (its tests below use a
    # simulated timer): one block of three rounds is enough here.
    return Chooser(solution_renderer, frames=3, blocks=1, references=float64_references)


def _error(renderer, scene, method, truth):
    height, width = truth.shape[:2]
    return compare(renderer.render(scene, method, width, height).hdr, truth, scene.exposure).mean_relative


def _slow_iterations(view: int, light: int) -> int:
    """Nishita's nested sums: N outer samples, each with M inner samples on the sun path and M
    on the path to the camera, plus the outer density."""
    return view * (2 * light + 1)


def _cheapest_slow(renderer, scene, truth, target):
    """The slow integral's configuration with the fewest loop iterations within `target`, or
    None where N, M <= 64 does not reach it (twilight at 0.1%: 0.37% at N = M = 64)."""
    grid = sorted(((n, m) for n in LADDER for m in LADDER), key=lambda nm: _slow_iterations(*nm))
    return next((nm for nm in grid if _error(renderer, scene, Method("slow", *nm), truth) <= target),
                None)


@pytest.mark.parametrize("name", PRESETS)
def test_choice_meets_the_target_and_costs_no_more_than_the_slow_integral(
        solution_renderer, chooser, float64_renders, name):
    scene = preset(name)
    truth = float64_renders(scene, *SIZE)
    for target in TARGETS:
        choice = chooser.choose(scene, target, *SIZE)
        error = _error(solution_renderer, scene, choice.method, truth)
        assert choice.met and error <= target, (name, target, choice.method.label, error)
        assert choice.mean_error == pytest.approx(error)
        slow = _cheapest_slow(solution_renderer, scene, truth, target)
        if slow is not None:
            assert loop_iterations(choice.method) <= _slow_iterations(*slow), (
                name, target, choice.method.label, slow)
    assert name != "twilight" or slow is None       # the slow integral's failure is met


def _displayed_error(image, truth, exposure):
    """The mean relative error over the pixels whose reference reaches half an 8-bit level on
    the screen (the display transform of framework/image.py), computed here from its definition."""
    shown = display_values(truth, exposure).max(axis=-1) >= 0.5 / 255
    error = np.abs(image.astype(np.float64) - truth) / np.maximum(truth, 1e-3)
    return float(error[shown].mean())


@pytest.mark.parametrize("name", preset_names())
def test_max_error_is_met_over_the_displayed_pixels_on_every_preset(solution_renderer, chooser, float64_renders,
                                                                   name):
    # 96x72 is above the chooser's check thumbnail (64x48): the choice is verified at the size
    # rendered, not the size it was checked at.
    scene, size = preset(name), (96, 72)
    truth = float64_renders(scene, *size)
    for target in TARGETS:
        choice = chooser.choose(scene, target, *size)
        image = solution_renderer.render(scene, choice.method, *size).hdr
        assert np.isfinite(image).all()
        error = _displayed_error(image, truth, scene.exposure)
        assert choice.met and error <= target, (name, target, choice.method.label, error)


def test_choice_holds_at_a_size_above_the_check_thumbnail(solution_renderer, chooser, float64_renders):
    scene, size = preset("from_space"), (96, 72)
    choice = chooser.choose(scene, 0.01, *size)
    assert choice.error_size == (64, 48)
    assert _error(solution_renderer, scene, choice.method, float64_renders(scene, *size)) <= 0.01


def test_unreachable_target_gives_the_most_accurate_checked(solution_renderer, chooser, float64_renders):
    # O'Neil's closed form fails at the limb seen from space (0.8% at 48x36 at best).
    scene = preset("from_space")
    choice = chooser.choose(scene, 0.001, *SIZE, methods=["closed"])
    error = _error(solution_renderer, scene, choice.method, float64_renders(scene, *SIZE))
    assert not choice.met and choice.method.name == "closed"
    assert choice.mean_error == pytest.approx(error) and error > 0.001
    assert choice.escalations >= 1


def _choice(method: Method, error: float) -> Choice:
    return Choice(method, error, 1.0, 0.01, error <= 0.01)


def test_check_order_escalates_to_more_samples_then_the_next_method():
    lut = [Method("lut", n) for n in (2, 4, 8, 16, 32, 64)]
    closed = [Method("closed", n) for n in (2, 4)]
    models = {"lut": list(zip(lut, (0.05, 0.012, 0.008, 0.008, 0.004, 0.003))),
              "closed": list(zip(closed, (0.009, 0.02)))}
    ranking = [_choice(lut[2], 0.008), _choice(closed[0], 0.009)]
    # lut N=16 is modelled no better than N=8: skipped; after three steps the next method.
    assert check_order(ranking, models) == [lut[2], lut[4], lut[5], closed[0]]


def test_a_method_testing_the_shadow_per_sample_ranks_last_where_the_shadow_is_in_view():
    # Hand-made figures: the slow integral and the LUT are faster and within the target, but
    # they test the shadow per sample; the precomputed table and the Chapman form do not.
    slow, lut = Method("slow", 4, 4), Method("lut", 4)
    table, chapman, closed = Method("precomputed", 4), Method("closed_chapman", 4), Method("closed", 4)
    measured = [Measured(slow, 0.005, 2.0), Measured(lut, 0.006, 1.0), Measured(table, 0.004, 3.0),
                Measured(chapman, 0.009, 4.0), Measured(closed, 0.3, 0.5)]
    shadowed = ranked(measured, 0.01, shadow_in_view=True)
    assert [c.method for c in shadowed] == [table, chapman, lut, slow, closed]
    assert [c.bands for c in shadowed] == [False, False, True, True, False]
    assert all(c.met for c in shadowed[:4]) and not shadowed[4].met
    lit = ranked(measured, 0.01, shadow_in_view=False)
    assert [c.method for c in lit] == [lut, slow, table, chapman, closed]
    assert not any(c.bands for c in lit)


def _one_line(text: str) -> str:
    lines = text.strip().splitlines()
    assert len(lines) == 1, text
    return lines[0]


def test_cli_prints_the_choice_and_renders_it(tmp_path, capsys, float64_renders):
    png, hdr = tmp_path / "sunset.png", tmp_path / "sunset.npy"
    assert main(["render", "--scene", "sunset", "--max-error", "1", "--size", "48x36",
                 "--out", str(png), "--hdr", str(hdr)]) == 0
    chose, rendered = capsys.readouterr().out.strip().splitlines()
    assert chose.startswith("sunset: --max-error 1%: chose ") and " mean error " in chose
    label = chose.split(" chose ")[1].split(",")[0]
    assert rendered.startswith(f"sunset: {label}, 48x36") and png.exists()
    image = np.load(hdr)
    assert image.shape == (36, 48, 3)
    scene = preset("sunset")
    assert compare(image, float64_renders(scene, *SIZE), scene.exposure).mean_relative <= 0.01


def test_cli_method_constrains_the_choice_and_an_unmet_target_exits_1(tmp_path, capsys):
    assert main(["render", "--scene", "noon_horizon", "--method", "lut", "--max-error", "1",
                 "--size", "48x36", "--out", str(tmp_path / "a.png")]) == 0
    assert " chose lut N=" in capsys.readouterr().out
    out = tmp_path / "b.png"
    assert main(["render", "--scene", "from_space", "--method", "closed", "--max-error", "0.1",
                 "--size", "48x36", "--out", str(out)]) == 1
    assert "no configuration reaches 0.1%" in capsys.readouterr().out and out.exists()


@pytest.mark.parametrize("value", ["-1", "0", "abc", "101", "nan", "inf"])
def test_bad_max_error_is_refused_in_one_line(tmp_path, capsys, value):
    assert main(["render", "--scene", "sunset", f"--max-error={value}",
                 "--out", str(tmp_path / "x.png")]) == 2
    line = _one_line(capsys.readouterr().err)
    assert line == (f"atmos render: --max-error: expected a percentage above 0 and at most 100, "
                    f"e.g. 1 for 1%, got {value!r}")
    assert not (tmp_path / "x.png").exists()


def test_max_error_with_samples_is_refused_in_one_line(tmp_path, capsys):
    assert main(["render", "--scene", "sunset", "--max-error", "1", "--samples", "8",
                 "--out", str(tmp_path / "x.png")]) == 2
    assert "--max-error chooses the sample counts" in _one_line(capsys.readouterr().err)


def test_the_chooser_does_not_import_the_benchmark():
    """framework.accuracy is a library module: the frame timer and the reference cache it
    shares with the benchmark live in framework/ (frame_timer.py, measurement.py)."""
    import subprocess
    import sys
    code = ("import sys, framework.accuracy; "
            "print(sorted(m for m in sys.modules if m.startswith('framework.bench')))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


def test_tie_groups_start_at_the_fastest_remaining_time():
    # Hand-made: 1.0 starts group 0 and takes 1.1 and 1.2 (within 20%); 1.25 starts group 1,
    # which takes 1.5 (= 1.25 x 1.2) but not 1.6; 1.6 and 3.0 are groups of their own.
    times = [1.2, 3.0, 1.0, 1.5, 1.25, 1.1, 1.6]
    assert tie_groups(times, 0.2) == [0, 3, 0, 1, 1, 0, 2]
    assert tie_groups(times, 0.0) == [2, 6, 0, 4, 3, 1, 5]       # no margin: the times' order
    assert tie_groups([], 0.2) == []


def test_a_tie_goes_to_the_most_accurate_then_the_registry_order_and_a_clear_winner_stays_first():
    lut_split, horizon, chapman = Method("lut_split", 4), Method("lut_horizon", 4), Method("closed_chapman", 4)
    closed_all, closed_all_8, slow = Method("closed_all", 4), Method("closed_all", 8), Method("slow", 8, 4)
    measured = [Measured(lut_split, 0.004, 1.00), Measured(horizon, 0.002, 1.15),
                Measured(chapman, 0.002, 1.05), Measured(closed_all, 0.006, 1.10),
                Measured(slow, 0.009, 2.0), Measured(closed_all_8, 0.02, 0.5)]
    order = [c.method for c in ranked(measured, 0.01, shadow_in_view=False, tie_margin=0.2)]
    # 1.00-1.15 are a tie: error 0.002 first, lut_horizon before closed_chapman in the registry;
    # the slow integral is no tie at 2.0; closed_all N=8 misses the target.
    assert order == [horizon, chapman, lut_split, closed_all, slow, closed_all_8]
    faster = [Measured(lut_split, 0.004, 0.80), *measured[1:]]     # 1.05 / 0.80 > 1.2
    order = [c.method for c in ranked(faster, 0.01, shadow_in_view=False, tie_margin=0.2)]
    assert order == [lut_split, horizon, chapman, closed_all, slow, closed_all_8]


class NoisyTimer:
    """A simulated frame timer (no wall clock): a job's frame is its method's cost times the
    load of the block (one call, the rounds of every job: a factor 1 to 3 that round robin
    makes common to them), times a burst of 1.5-3x on three frames in ten, times 0-8% of
    jitter. `slowed` names a method whose every frame is twice as slow in the first
    `slowed_blocks` blocks (another process holding a core through its frames)."""

    rounds = 5

    def __init__(self, costs: dict[str, float], slowed: str = "", slowed_blocks: int = 0):
        self.costs, self.slowed, self.slowed_blocks = costs, slowed, slowed_blocks
        self.rng = random.Random(0)
        self.calls = 0

    def time_jobs(self, jobs, progress=None, label=""):
        load = self.rng.uniform(1.0, 3.0)
        times = []
        for job in jobs:
            slow = 2.0 if job.method.name == self.slowed and self.calls % TIMING_BLOCKS < self.slowed_blocks else 1.0
            frames = [self.costs[job.method.name] * load * slow * self.rng.uniform(1.0, 1.08)
                      * (self.rng.uniform(1.5, 3.0) if self.rng.random() < 0.3 else 1.0)
                      for _ in range(self.rounds)]
            times.append(FrameTimes(statistics.median(frames), min(frames), max(frames), math.nan,
                                    statistics.median(frames), len(frames), "wall"))
        self.calls += 1
        return times


# far_away's methods within 1% at the chooser's thumbnails, all but two within 10% of each
# other's cost (the far_away renders that changed method from run to run on a loaded machine).
FAR_AWAY_COSTS = {"slow": 3.0, "lut": 1.08, "closed": 1.0, "slow_split": 1.1, "lut_split": 1.0,
                  "precomputed": 1.05, "skyview": 4.0, "lut_horizon": 1.02, "closed_all": 1.04,
                  "closed_chapman": 1.06}


def _choices(renderer, timer, runs=12):
    chooser = Chooser(renderer, timer=timer)
    labels = []
    for seed in range(runs):
        timer.rng = random.Random(seed)
        labels.append(chooser.choose(preset("far_away"), 0.01, *SIZE).method.label)
    return labels


def test_repeated_runs_under_a_noisy_timer_choose_the_same_configuration(solution_renderer):
    # The first two of five blocks of the tie's winner slowed twice over: the median keeps it.
    first = _choices(solution_renderer, NoisyTimer(FAR_AWAY_COSTS), runs=1)[0]
    timer = NoisyTimer(FAR_AWAY_COSTS, slowed=first.split()[0], slowed_blocks=2)
    assert set(_choices(solution_renderer, timer)) == {first}


def test_a_clearly_faster_candidate_wins_under_the_same_noise(solution_renderer):
    for name in ("closed_chapman", "lut_split"):
        costs = {**FAR_AWAY_COSTS, name: FAR_AWAY_COSTS[name] / (1.0 + 2 * TIE_MARGIN)}
        labels = _choices(solution_renderer, NoisyTimer(costs), runs=6)
        assert {label.split()[0] for label in labels} == {name}, labels


def test_render_help_states_the_tie_rule(capsys):
    with pytest.raises(SystemExit):
        main(["render", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"within {TIE_MARGIN:.0%} of the fastest's are a tie, taken most accurate first" in text
