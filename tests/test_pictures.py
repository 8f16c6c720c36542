"""The pictures `atmos render` writes at its default settings show what the presets promise:
noon ground not clipped, a red-orange sky around the setting sun, a planet from space with dark
oceans and a blue rim (not a white disc). Which pixel is sky, ground or planet, and where the sun
is, comes from the float64 reference's camera rays and ray-sphere test, not from the renderer.
Also the tone maps' formulas and the silhouette's anti-aliasing."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from framework import reference
from framework.image import TONE_MAPS, display_values
from framework.scene import Scene, preset

PROJECT = Path(__file__).resolve().parent.parent
SIZE = (256, 192)
SUN_BAND_DEGREES = 8.0        # the sky within this angle of the sun is "around the sun"
WHITE_CORE = 250              # a pixel with every channel at least this is the sun's white core


def render_png(name: str, folder: Path, *options: str) -> np.ndarray:
    """`atmos render` of a preset at its default settings: the fastest method and samples
    within 1% mean error (chosen for the view), the preset's exposure, the default tone map."""
    out = folder / f"{name}.png"
    result = subprocess.run([sys.executable, "-m", "framework.cli", "render", "--scene", name,
                             "--size", f"{SIZE[0]}x{SIZE[1]}", "--out", str(out), *options],
                            cwd=PROJECT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return np.asarray(Image.open(out).convert("RGB")).astype(np.float64)


def rays(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """The camera's position and each pixel's unit ray direction (H, W, 3), row 0 at the top."""
    return np.asarray(scene.camera.position, dtype=np.float64), \
        reference.camera_rays(scene.camera, *SIZE)


def ground_mask(scene: Scene) -> np.ndarray:
    """Pixels whose ray (through the pixel's centre) meets the planet."""
    eye, directions = rays(scene)
    near, far = reference.ray_sphere(eye, directions, scene.planet.radius)
    return np.isfinite(far) & (far > 0.0)


def interior(mask: np.ndarray) -> np.ndarray:
    """The pixels of `mask` whose whole 3x3 neighbourhood is in it (the silhouette left out)."""
    padded = np.pad(mask, 1, constant_values=False)
    h, w = mask.shape
    return np.logical_and.reduce([padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)])


def saturation(pixels: np.ndarray) -> np.ndarray:
    """(max - min) / max per pixel; 0 for black."""
    top = pixels.max(axis=-1)
    return np.where(top > 0.0, (top - pixels.min(axis=-1)) / np.maximum(top, 1e-12), 0.0)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("pictures")


def test_noon_ground_is_not_clipped(folder):
    image = render_png("noon_horizon", folder)
    clipped = (image == 255).any(axis=-1)
    assert clipped.mean() < 0.02, f"{clipped.mean():.1%} of pixels have a channel at 255"
    ground = interior(ground_mask(preset("noon_horizon")))
    assert ground.mean() > 0.2                                  # the ground is in the picture
    assert image[ground].std(axis=0).max() > 0.5                # and shows shading, not one level


def test_sunset_sky_around_the_sun_is_red_orange(folder):
    scene = preset("sunset")
    image = render_png("sunset", folder)
    eye, directions = rays(scene)
    angle = np.degrees(np.arccos(np.clip(directions @ np.asarray(scene.sun.direction), -1.0, 1.0)))
    band = (angle < SUN_BAND_DEGREES) & ~ground_mask(scene) & (image.min(axis=-1) < WHITE_CORE)
    assert band.sum() > 0.01 * band.size                        # the sun's surroundings are in view
    red, blue = image[band][:, 0].mean(), image[band][:, 2].mean()
    assert red >= 1.25 * blue, f"mean R {red:.1f} / mean B {blue:.1f} = {red / blue:.2f} near the sun"


def test_planet_from_space_has_dark_oceans_and_colour(folder):
    image = render_png("from_space", folder)
    planet = interior(ground_mask(preset("from_space")))
    assert planet.mean() > 0.1
    pixels = image[planet]
    white = (pixels > 200).all(axis=-1).mean()
    assert white <= 0.15, f"{white:.1%} of planet pixels have every channel above 200"
    assert saturation(pixels).mean() >= 0.3
    # The rim: rays that miss the planet but cross the atmosphere glow blue against black space.
    scene = preset("from_space")
    eye, directions = rays(scene)
    _, far = reference.ray_sphere(eye, directions, scene.atmosphere.radius)
    rim = image[np.isfinite(far) & (far > 0.0) & ~ground_mask(scene)]
    assert len(rim) > 100 and rim[:, 2].mean() > 60.0
    assert (rim[:, 2] > rim[:, 0]).mean() > 0.9
    # Oceans (blue the largest channel) are dark: most of them below 60% of the full level.
    ocean = pixels[:, 2] > pixels[:, :2].max(axis=-1)
    assert ocean.mean() > 0.2 and np.median(pixels[ocean].max(axis=-1)) < 0.6 * 255


# --- tone maps and anti-aliasing ---------------------------------------------------------

def test_tone_maps_follow_their_formulas():
    exposure = 0.8
    half = np.full((1, 1, 3), math.log(2.0) / exposure)          # 1 - exp(-exposure I) = 1/2
    assert display_values(half, exposure, "oneil") == pytest.approx(0.5)
    assert display_values(half, exposure, "srgb") == pytest.approx(1.055 * 0.5 ** (1 / 2.4) - 0.055)
    unit = np.full((1, 1, 3), 1.0 / exposure)                    # ACES fit at x = 1: 2.54 / 3.16
    assert display_values(unit, exposure, "filmic") == pytest.approx(
        1.055 * (2.54 / 3.16) ** (1 / 2.4) - 0.055)
    for mapping in TONE_MAPS:
        assert display_values(np.array([[[-1.0, 0.0, 1e6]]]), exposure, mapping).tolist() == \
            [[[0.0, 0.0, pytest.approx(1.0)]]]


def test_silhouette_is_where_the_3x3_neighbourhood_is_mixed():
    from framework.antialias import runs, silhouette
    y, x = np.mgrid[:20, :30]
    disc = (x - 14.3) ** 2 + (y - 9.6) ** 2 < 36.0
    expected = np.zeros_like(disc)
    for j in range(20):
        for i in range(30):
            window = disc[max(j - 1, 0):j + 2, max(i - 1, 0):i + 2]
            expected[j, i] = window.any() and not window.all()
    assert np.array_equal(silhouette(disc), expected)
    assert runs(np.array([0, 1, 1, 0, 1], bool)) == [(1, 3), (4, 5)]


@pytest.fixture(scope="module")
def renderer():
    from framework.gl_context import ContextUnavailable, create_context
    from framework.renderer import Renderer
    try:
        ctx = create_context()
    except ContextUnavailable as exc:
        pytest.skip(str(exc))
    yield Renderer(ctx)
    ctx.release()


def test_antialiasing_averages_nine_samples_on_the_silhouette_only(renderer):
    from framework.antialias import FACTOR, antialiased, planet_mask, silhouette
    from framework.scene import Method
    scene, method, (w, h) = preset("from_space"), Method("closed", 4), (48, 36)
    plain = renderer.render(scene, method, w, h).hdr
    fine = renderer.render(scene, method, w * FACTOR, h * FACTOR).hdr
    blocks = fine.reshape(h, FACTOR, w, FACTOR, 3).mean(axis=(1, 3))
    edge = silhouette(planet_mask(scene, w, h))
    smooth = antialiased(renderer, scene, method, plain)
    assert 0 < edge.sum() < 0.3 * edge.size
    assert np.array_equal(smooth[~edge], plain[~edge])
    np.testing.assert_allclose(smooth[edge], blocks[edge], rtol=1e-5, atol=1e-7)
    assert np.abs(smooth[edge] - plain[edge]).max() > 0.01       # the edge did change


def test_the_hdr_file_is_the_radiance_as_rendered(renderer, tmp_path):
    from framework.scene import Method
    out, npy = tmp_path / "a.png", tmp_path / "a.npy"
    result = subprocess.run([sys.executable, "-m", "framework.cli", "render", "--scene", "from_space",
                             "--method", "closed", "--samples", "4", "--size", "48x36", "--out",
                             str(out), "--hdr", str(npy)], cwd=PROJECT, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    expected = renderer.render(preset("from_space"), Method("closed", 4), 48, 36).hdr
    assert np.array_equal(np.load(npy), expected)


def test_gallery_html_is_a_contact_sheet_with_times_and_errors(renderer, tmp_path):
    import re
    from framework.metrics import compare
    from framework.scene import Method
    out = tmp_path / "gallery"
    result = subprocess.run([sys.executable, "-m", "framework.cli", "gallery", "--html", "--size",
                             "32x24", "--samples", "2", "--scenes", "sunset", "--method", "closed",
                             "lut", "--out", str(out)], cwd=PROJECT, capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, result.stderr
    page = (out / "index.html").read_text()
    pictures = re.findall(r'<img src="([^"]+)"', page)
    assert pictures == ["sunset_reference.png", "sunset_closed.png", "sunset_lut.png"]
    assert all((out / p).exists() for p in pictures)
    scene = preset("sunset")
    truth = reference.render(scene, 32, 24)
    for method in (Method("closed", 2, 2), Method("lut", 2, 2)):
        error = compare(renderer.render(scene, method, 32, 24).hdr, truth, scene.exposure)
        assert f"<b>{method.label}</b><br>" in page
        assert f"mean {error.mean_relative:.2%}, p99 {error.p99_relative:.2%}" in page
    assert len(re.findall(r"[0-9.]+ ms<br>", page)) == 2
