"""The window's anti-aliased still frames, in the real window under Xvfb: X turns the
supersampled silhouette off and on; only the silhouette's pixels change, and each of them is
the box filter of nine samples (a 3x render of the saved view by the library)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from framework import reference
from framework.antialias import FACTOR, silhouette
from framework.image import display_levels
from framework.scene import Method, load_scene

PROJECT = Path(__file__).resolve().parent.parent
SIZE = (240, 200)        # at least 200 high: the HUD shows every line
METHOD = Method("closed", 4)


@pytest.fixture(scope="module")
def shots(tmp_path_factory):
    if shutil.which("xvfb-run") is None:
        pytest.skip("the window tests need an X server: apt-get install xvfb")
    folder = tmp_path_factory.mktemp("antialias")
    steps = [{"wait": 1}, {"screenshot": "on.png"}, {"status": "on.json"}, {"save_scene": "view.toml"},
             {"key": "x"}, {"screenshot": "off.png"}, {"status": "off.json"},
             {"key": "u"}, {"status": "hud_off.json"}, {"key": "x"}, {"status": "hud_on.json"}]
    (folder / "aa.json").write_text(json.dumps({"size": list(SIZE), "step": steps}))
    command = ["xvfb-run", "-a", "-s", "-screen 0 640x480x24", sys.executable, "-m", "framework.cli",
               "demo", "--scene", "from_space", "--method", METHOD.name, "--samples",
               str(METHOD.view_samples), "--no-hud", "--script", "aa.json"]
    result = subprocess.run(command, cwd=folder, capture_output=True, text=True, timeout=120,
                            env={**os.environ, "PYTHONPATH": str(PROJECT)})
    assert result.returncode == 0, result.stderr
    return folder


def _image(folder: Path, name: str) -> np.ndarray:
    return np.asarray(Image.open(folder / name).convert("RGB")).astype(int)


def _status(folder: Path, name: str) -> dict:
    return json.loads((folder / name).read_text())


def _planet_edge(scene) -> np.ndarray:
    """Pixels whose 3x3 neighbourhood holds rays that meet the planet and rays that miss it."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    _, far = reference.ray_sphere(eye, reference.camera_rays(scene.camera, *SIZE), scene.planet.radius)
    return silhouette(np.isfinite(far) & (far > 0.0))


def test_antialiasing_changes_the_silhouette_only(shots):
    on, off = _image(shots, "on.png"), _image(shots, "off.png")
    assert _status(shots, "on.json")["antialiased"] and not _status(shots, "off.json")["antialias"]
    edge = _planet_edge(load_scene(shots / "view.toml"))
    assert 0 < edge.sum() < 0.2 * edge.size
    assert np.array_equal(on[~edge], off[~edge])
    change = np.abs(on - off)[edge].max(axis=-1)
    assert change.max() >= 20 and (change > 0).mean() > 0.3       # the stair steps are smoothed


def test_antialiased_pixels_are_the_box_filter_of_nine_samples(shots):
    from framework.gl_context import create_context
    from framework.renderer import Renderer
    scene = load_scene(shots / "view.toml")
    (w, h), on = SIZE, _image(shots, "on.png")
    edge = _planet_edge(scene)
    ctx = create_context()
    try:
        fine = Renderer(ctx).render(scene, METHOD, w * FACTOR, h * FACTOR).hdr.astype(np.float64)
    finally:
        ctx.release()
    samples = fine.reshape(h, FACTOR, w, FACTOR, 3)
    expected = display_levels(samples.mean(axis=(1, 3)), scene.exposure).astype(int)
    assert np.abs(on[edge] - expected[edge]).max() <= 1
    # A box filter's brightest channel is at most its brightest sample's, and the display map
    # raises the brightest channel with the radiance's (it keeps hue: the other channels follow
    # it, so no channel alone is bounded by its samples').
    levels = display_levels(fine, scene.exposure).astype(int).reshape(h, FACTOR, w, FACTOR, 3)
    brightest = levels.max(axis=-1).max(axis=(1, 3))
    assert (on[edge].max(axis=-1) <= brightest[edge] + 1).all()


def test_hud_says_whether_antialiasing_is_on(shots):
    off, on = _status(shots, "hud_off.json"), _status(shots, "hud_on.json")
    assert "AA off" in " ".join(off["hud"]["lines"]) and not off["antialias"]
    assert "AA on" in " ".join(on["hud"]["lines"]) and on["antialias"] and on["antialiased"]
