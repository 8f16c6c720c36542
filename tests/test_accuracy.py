"""`atmos render --max-error` and framework.accuracy: the choice meets its target against the
float64 reference (rendered here, not by the code under test), costs no more than the slow
integral's cheapest configuration within the target, and bad targets are refused in one line."""
import numpy as np
import pytest

from framework import reference
from framework.accuracy import Chooser, Choice, Measured, check_order, ranked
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
def chooser(solution_renderer):
    return Chooser(solution_renderer)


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
        solution_renderer, chooser, name):
    scene = preset(name)
    truth = reference.render(scene, *SIZE)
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
def test_max_error_is_met_over_the_displayed_pixels_on_every_preset(solution_renderer, chooser, name):
    # 96x72 is above the chooser's check thumbnail (64x48): the choice is verified at the size
    # rendered, not the size it was checked at.
    scene, size = preset(name), (96, 72)
    truth = reference.render(scene, *size)
    for target in TARGETS:
        choice = chooser.choose(scene, target, *size)
        image = solution_renderer.render(scene, choice.method, *size).hdr
        assert np.isfinite(image).all()
        error = _displayed_error(image, truth, scene.exposure)
        assert choice.met and error <= target, (name, target, choice.method.label, error)


def test_choice_holds_at_a_size_above_the_check_thumbnail(solution_renderer, chooser):
    scene, size = preset("from_space"), (96, 72)
    choice = chooser.choose(scene, 0.01, *size)
    assert choice.error_size == (64, 48)
    assert _error(solution_renderer, scene, choice.method, reference.render(scene, *size)) <= 0.01


def test_unreachable_target_gives_the_most_accurate_checked(solution_renderer, chooser):
    # O'Neil's closed form fails at the limb seen from space (0.8% at 48x36 at best).
    scene = preset("from_space")
    choice = chooser.choose(scene, 0.001, *SIZE, methods=["closed"])
    error = _error(solution_renderer, scene, choice.method, reference.render(scene, *SIZE))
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


def test_cli_prints_the_choice_and_renders_it(tmp_path, capsys):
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
    assert compare(image, reference.render(scene, *SIZE), scene.exposure).mean_relative <= 0.01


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
