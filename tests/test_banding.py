"""`atmos render` at its default settings draws no bands: no edge in the picture that the float64
reference does not have (framework/banding.py). Checked on the presets whose view holds the
planet's shadow edge, where a per-sample shadow test bands (the twilight sky, the terminator
from space); `python -m framework.bench.banding` prints the measure for every preset. The
measure is shown to fail: the slow integral at N = 16 (the default before the automatic
choice) bands at twilight."""
from __future__ import annotations

import numpy as np
import pytest

from framework.banding import VISIBLE_STEP, largest_false_step
from framework.cli import main as atmos
from framework.scene import preset

SIZE = (128, 96)


@pytest.fixture(scope="module")
def truths(float64_renders):
    """The float64 reference of each preset at SIZE, rendered once a run."""
    return lambda name: float64_renders(preset(name), *SIZE)


def rendered(name: str, folder, *options: str) -> np.ndarray:
    """The radiance `atmos render` writes (--hdr) for a preset at SIZE with `options`."""
    hdr = folder / f"{name}.npy"
    assert atmos(["render", "--scene", name, "--size", f"{SIZE[0]}x{SIZE[1]}",
                  "--out", str(folder / f"{name}.png"), "--hdr", str(hdr), *options]) == 0
    return np.load(hdr)


@pytest.mark.parametrize("name", ["twilight", "terminator"])
def test_default_render_has_no_false_edges(name, truths, tmp_path, capsys):
    hdr = rendered(name, tmp_path)
    assert f"{name}: --max-error 1%: chose " in capsys.readouterr().out     # the automatic choice
    step = largest_false_step(hdr, truths(name), preset(name))
    assert step <= VISIBLE_STEP, f"{name}: a false edge of {step:.2f} display levels"


def test_slow_integral_at_sixteen_samples_bands_at_twilight(truths, tmp_path):
    hdr = rendered("twilight", tmp_path, "--samples", "16")
    step = largest_false_step(hdr, truths("twilight"), preset("twilight"))
    assert step > 3 * VISIBLE_STEP, f"the shadow's bands measured only {step:.2f} display levels"


def test_a_step_the_reference_does_not_have_is_a_false_edge():
    # A hand-made sky: the truth rises smoothly down the picture (0.2 levels a row); one
    # picture is off by a constant 2% (no false edge), the other gets a 5-level step halfway.
    scene = preset("twilight").with_camera(position=(0.0, 10.2, 0.0), forward=(0.0, 1.0, 0.0),
                                           up=(0.0, 0.0, -1.0))      # straight up: no planet
    rows = np.linspace(0.02, 0.03, 24)[:, None, None]
    truth = np.broadcast_to(rows, (24, 32, 3)).copy()
    assert largest_false_step(1.02 * truth, truth, scene) <= 0.2
    stepped = truth.copy()
    stepped[12:] += 5.0 / 255.0 / scene.exposure       # about 5 levels where the display is ~linear
    assert 4.0 < largest_false_step(stepped, truth, scene) < 6.0
