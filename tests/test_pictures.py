"""The pictures `atmos render` writes at its default settings show what each preset's
description says (`atmos scenes`): one test per preset, on the PNG the command writes. Which
pixel is sky, ground or planet, and where the sun is, comes from the float64 reference's camera
rays and ray-sphere test and from projecting the sun's direction, never from the renderer or a
search for the brightest pixel. Also the tone maps' formulas (the default keeps hue where a
channel saturates), the window's display pass against them, and the silhouette's anti-aliasing."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from framework import reference
from framework.image import DEFAULT_TONE_MAP, TONE_MAPS, WHITE_POINT, display_levels, display_values
from framework.scene import Scene, preset

PROJECT = Path(__file__).resolve().parent.parent
SIZE = (256, 192)
NEAR_WHITE = 750              # channel sum of a pixel left out of a colour: the sun's white core


def render_png(name: str, folder: Path, size: tuple[int, int] = SIZE, *options: str) -> np.ndarray:
    """`atmos render` of a preset at its default settings: the fastest method and samples
    within 1% mean error (chosen for the view), the preset's exposure, the default tone map."""
    out = folder / f"{name}_{size[0]}x{size[1]}{''.join(options)}.png"
    result = subprocess.run([sys.executable, "-m", "framework.cli", "render", "--scene", name,
                             "--size", f"{size[0]}x{size[1]}", "--out", str(out), *options],
                            cwd=PROJECT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return np.asarray(Image.open(out).convert("RGB")).astype(np.float64)


def rays(scene: Scene, size=SIZE) -> tuple[np.ndarray, np.ndarray]:
    """The camera's position and each pixel's unit ray direction (H, W, 3), row 0 at the top."""
    return np.asarray(scene.camera.position, dtype=np.float64), \
        reference.camera_rays(scene.camera, *size)


def meets(scene: Scene, radius: float, size=SIZE) -> np.ndarray:
    """Pixels whose ray (through the pixel's centre) meets the sphere of `radius` ahead."""
    eye, directions = rays(scene, size)
    _, far = reference.ray_sphere(eye, directions, radius)
    return np.isfinite(far) & (far > 0.0)


def ground_mask(scene: Scene, size=SIZE) -> np.ndarray:
    return meets(scene, scene.planet.radius, size)


def interior(mask: np.ndarray) -> np.ndarray:
    """The pixels of `mask` whose whole 3x3 neighbourhood is in it (the silhouette left out)."""
    padded = np.pad(mask, 1, constant_values=False)
    h, w = mask.shape
    return np.logical_and.reduce([padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)])


def saturation(pixels: np.ndarray) -> np.ndarray:
    """(max - min) / max per pixel; 0 for black."""
    top = pixels.max(axis=-1)
    return np.where(top > 0.0, (top - pixels.min(axis=-1)) / np.maximum(top, 1e-12), 0.0)


def sun_pixel(scene: Scene, size=SIZE) -> tuple[float, float]:
    """(column, row from the top), in pixel-centre coordinates, where the sun's direction
    projects through the camera: the inverse of the pinhole camera of reference.primary_ray."""
    camera, (width, height) = scene.camera, size
    forward = np.asarray(camera.forward)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    sun = np.asarray(scene.sun.direction)
    tan_half = math.tan(math.radians(camera.fov_y) / 2.0)
    ndc_x = (sun @ right) / (sun @ forward) / (tan_half * width / height)
    ndc_y = (sun @ up) / (sun @ forward) / tan_half
    return (ndc_x + 1.0) / 2.0 * width - 0.5, height - (ndc_y + 1.0) / 2.0 * height - 0.5


def sun_band(image: np.ndarray, scene: Scene) -> np.ndarray:
    """The pixels (n, 3) from 10% of the image's height above the sun to 5% below it, a sixth
    of its width either side, near-white ones left out."""
    height, width = image.shape[:2]
    column, row = sun_pixel(scene, (width, height))
    rows = slice(max(0, round(row - 0.10 * height)), round(row + 0.05 * height) + 1)
    columns = slice(max(0, round(column - width / 6)), round(column + width / 6) + 1)
    pixels = image[rows, columns].reshape(-1, 3)
    return pixels[pixels.sum(axis=-1) < NEAR_WHITE]


def red_over_blue(pixels: np.ndarray) -> float:
    return pixels[:, 0].mean() / pixels[:, 2].mean()


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("pictures")


def test_the_sun_projects_to_the_pixel_whose_ray_points_at_it():
    for name in ("sunset", "into_the_sun", "real_earth"):
        scene = preset(name)
        column, row = sun_pixel(scene)
        assert 0 <= column < SIZE[0] and 0 <= row < SIZE[1], name
        _, directions = rays(scene)
        ray = directions[round(row), round(column)]
        pixel_angle = math.radians(scene.camera.fov_y) / SIZE[1]
        assert math.acos(min(1.0, ray @ np.asarray(scene.sun.direction))) < pixel_angle, name
    ahead = preset("into_the_sun")           # its camera looks straight at the sun
    assert sun_pixel(ahead) == pytest.approx((SIZE[0] / 2 - 0.5, SIZE[1] / 2 - 0.5), abs=1e-6)


# --- one test per preset, on what its description claims ----------------------------------

def test_sunset_glow_around_the_sun_is_red_orange_at_640x480(folder):
    """The preset's claim, at the size the course quotes: mean R / mean B at least 1.5 in the
    band around the sun (1.20 with O'Neil's per-channel map, which turns the glow white)."""
    scene = preset("sunset")
    image = render_png("sunset", folder, (640, 480))
    band = sun_band(image, scene)
    assert len(band) > 0.5 * (0.15 * 480) * (640 / 3)           # the band is in view, mostly kept
    assert red_over_blue(band) >= 1.5, f"mean R / mean B = {red_over_blue(band):.2f} around the sun"
    sky = ~ground_mask(scene, (640, 480))
    column, row = sun_pixel(scene, (640, 480))
    above = image[:round(row - 0.10 * 480)][sky[:round(row - 0.10 * 480)]]
    assert above.sum(axis=-1).mean() < band.sum(axis=-1).mean()  # the sky darker above the glow


def test_noon_ground_is_sunlit_land_neither_white_nor_clipped(folder):
    scene = preset("noon_horizon")
    image = render_png("noon_horizon", folder)
    ground = interior(ground_mask(scene))
    assert ground.mean() > 0.2                                  # the ground is in the picture
    pixels = image[ground]
    assert (pixels == 255).any(axis=-1).mean() < 0.01, "ground clipped"
    assert pixels.sum(axis=-1).mean() < 600 and saturation(pixels).mean() > 0.2, "ground near white"
    assert pixels.std(axis=0).max() > 0.5                       # and shows shading, not one level
    assert pixels[:, 0].mean() > pixels[:, 2].mean()            # land, not sea or ice
    sky = interior(~ground_mask(scene))
    top, low = image[:8][sky[:8]], image[sky & np.roll(ground, -6, axis=0) & ~ground]
    assert (top[:, 2] > top[:, 0]).all()                        # the blue sky
    assert saturation(low).mean() < saturation(top).mean()      # paler towards the horizon


def test_grazing_view_shows_sky_over_lit_ground(folder):
    scene = preset("grazing")
    image = render_png("grazing", folder)
    ground = interior(ground_mask(scene))
    assert 0.3 < ground.mean() < 0.7                            # the horizon across the middle
    pixels = image[ground]
    assert pixels.sum(axis=-1).mean() < 600 and (pixels == 255).any(axis=-1).mean() < 0.01
    assert pixels.sum(axis=-1).mean() > 60                      # lit, not the night side
    sky = image[interior(~ground_mask(scene))]
    assert (sky[:, 2] > sky[:, 0]).mean() > 0.95


def test_into_the_sun_shows_a_white_sun_in_a_halo_that_fades(folder):
    scene = preset("into_the_sun")
    image = render_png("into_the_sun", folder)
    column, row = (round(v) for v in sun_pixel(scene))
    assert image[row, column].min() >= 250                       # the disc, white
    _, directions = rays(scene)
    angle = np.degrees(np.arccos(np.clip(directions @ np.asarray(scene.sun.direction), -1.0, 1.0)))
    sky = interior(~ground_mask(scene))
    brightness = [image[sky & (angle > a) & (angle < a + 1.0)].sum(axis=-1).mean() for a in (2.0, 4.0, 8.0)]
    assert brightness[0] > brightness[1] > brightness[2]        # the Mie halo falls off
    far = image[sky & (angle > 12.0)]
    assert (far[:, 2] > far[:, 0]).mean() > 0.95                # blue sky beyond it


def test_planet_from_space_has_dark_oceans_colour_and_a_blue_limb(folder):
    image = render_png("from_space", folder)
    planet = interior(ground_mask(preset("from_space")))
    assert planet.mean() > 0.1
    pixels = image[planet]
    white = (pixels > 200).all(axis=-1).mean()
    assert white <= 0.15, f"{white:.1%} of planet pixels have every channel above 200"
    assert saturation(pixels).mean() >= 0.3
    # The limb: rays that miss the planet but cross the atmosphere glow blue against black space.
    scene = preset("from_space")
    rim = image[meets(scene, scene.atmosphere.radius) & ~ground_mask(scene)]
    assert len(rim) > 100 and rim[:, 2].mean() > 60.0
    assert (rim[:, 2] > rim[:, 0]).mean() > 0.9
    # Oceans (blue the largest channel) are dark: most of them below 60% of the full level.
    ocean = pixels[:, 2] > pixels[:, :2].max(axis=-1)
    assert ocean.mean() > 0.2 and np.median(pixels[ocean].max(axis=-1)) < 0.6 * 255


def test_far_away_planet_is_a_whole_disc_with_a_thin_blue_rim_in_black_space(folder):
    scene = preset("far_away")
    image = render_png("far_away", folder)
    planet, air = ground_mask(scene), meets(scene, scene.atmosphere.radius)
    border = np.ones_like(planet)
    border[1:-1, 1:-1] = False
    assert planet.mean() > 0.1 and not air[border].any()        # the whole disc, space around it
    assert image[~air].max() == 0                               # black space
    rim = air & ~planet
    assert rim.sum() < 0.1 * planet.sum()                       # thin
    # And blue: the automatic choice differs with the machine's load (it takes the fastest method
    # within 1%), and closed_chapman, closed_all, lut_split and lut_horizon each draw the limb's
    # brightest pixel near-white, (239, 247, 235) of 444 lit (measured); slow and precomputed none.
    lit = image[rim][image[rim].sum(axis=-1) > 30]
    assert len(lit) > 10 and (lit[:, 2] > lit[:, 0]).mean() > 0.99
    assert lit[:, 2].mean() > 1.3 * lit[:, 0].mean()


def test_terminator_fades_from_day_through_twilight_to_black_night(folder):
    scene = preset("terminator")
    image = render_png("terminator", folder)
    eye, directions = rays(scene)
    planet = interior(ground_mask(scene))
    near, _ = reference.ray_sphere(eye, directions, scene.planet.radius)
    normal = (eye + near[..., None] * directions) / scene.planet.radius
    cos_sun = normal @ np.asarray(scene.sun.direction)
    facing = -np.sum(normal * directions, axis=-1) > 0.3        # not the air-thick rim
    level = image.max(axis=-1)
    night, day = planet & facing & (cos_sun < -0.3), planet & facing & (cos_sun > 0.3)
    assert night.sum() > 100 and day.sum() > 100
    assert np.percentile(level[night], 99) <= 2                 # the night side is black
    assert np.median(level[day]) > 100                          # the day side lit
    twilight = planet & facing & (np.abs(cos_sun) < 0.05)
    assert 2 < np.median(level[twilight]) < np.median(level[day]) / 2       # a band in between


def test_top_of_atmosphere_sees_black_space_over_a_blue_limb_and_the_ground(folder):
    scene = preset("top_of_atmosphere")
    image = render_png("top_of_atmosphere", folder)
    eye, directions = rays(scene)
    ground = interior(ground_mask(scene))
    space = directions @ (eye / np.linalg.norm(eye)) > 0.02      # rays rising out of the air
    assert image[space].max(axis=-1).mean() < 10                # black space
    limb = ~ground_mask(scene) & ~space & interior(~ground_mask(scene))
    glow = image[limb]
    assert glow[:, 2].mean() > 60 and (glow[:, 2] > glow[:, 0]).mean() > 0.9   # the limb blue
    pixels = image[ground]
    assert ground.mean() > 0.2 and pixels.sum(axis=-1).mean() < 600             # ground not white


def test_twilight_horizon_glows_warm_under_a_darker_zenith(folder):
    scene = preset("twilight")
    image = render_png("twilight", folder)
    sky = interior(~ground_mask(scene))
    rows = np.flatnonzero(sky.any(axis=1))
    horizon = image[rows[-8:]][sky[rows[-8:]]]                 # the sky's lowest rows
    zenith = image[rows[:8]][sky[rows[:8]]]                    # its highest
    assert horizon[:, 0].mean() >= 1.5 * horizon[:, 2].mean()   # warm
    assert zenith.sum(axis=-1).mean() < 0.6 * horizon.sum(axis=-1).mean()   # under a darker sky
    assert image[interior(ground_mask(scene))].max(axis=-1).mean() < 10      # the ground in shadow


def test_real_earth_one_km_up_late_in_the_day(folder):
    scene = preset("real_earth")
    eye = np.asarray(scene.camera.position)
    assert scene.camera_altitude * scene.thickness == pytest.approx(1.0)      # one km up
    elevation = math.degrees(math.asin(np.asarray(scene.sun.direction) @ (eye / np.linalg.norm(eye))))
    assert elevation == pytest.approx(4.0)                                    # the sun four degrees up
    image = render_png("real_earth", folder)
    _, directions = rays(scene)
    angle = np.degrees(np.arccos(np.clip(directions @ np.asarray(scene.sun.direction), -1.0, 1.0)))
    glow = image[(angle > 1.0) & (angle < 4.0) & ~ground_mask(scene)]
    glow = glow[glow.sum(axis=-1) < NEAR_WHITE]
    assert len(glow) > 20 and glow[:, 0].mean() > glow[:, 2].mean() and glow[:, 1].mean() > glow[:, 2].mean()
    top = image[:8].reshape(-1, 3)
    assert (top[:, 2] > top[:, 0]).all()                                      # under a blue sky
    below = image[-8:].reshape(-1, 3)                    # the ground under the camera: dim land
    assert ground_mask(scene)[-8:].all() and (below[:, 0] > below[:, 2]).all()
    assert below.sum(axis=-1).mean() < 0.7 * top.sum(axis=-1).mean()


# --- tone maps and anti-aliasing ---------------------------------------------------------

def test_tone_maps_follow_their_formulas():
    exposure = 0.8
    half = np.full((1, 1, 3), math.log(2.0) / exposure)          # 1 - exp(-exposure I) = 1/2
    assert display_values(half, exposure, "oneil") == pytest.approx(0.5)
    assert display_values(half, exposure, "hue") == pytest.approx(0.5)       # grey stays grey
    assert display_values(half, exposure, "srgb") == pytest.approx(1.055 * 0.5 ** (1 / 2.4) - 0.055)
    unit = np.full((1, 1, 3), 1.0 / exposure)                    # ACES fit at x = 1: 2.54 / 3.16
    assert display_values(unit, exposure, "filmic") == pytest.approx(
        1.055 * (2.54 / 3.16) ** (1 / 2.4) - 0.055)
    for mapping in ("oneil", "filmic", "srgb"):                  # per channel
        assert display_values(np.array([[[-1.0, 0.0, 1e6]]]), exposure, mapping).tolist() == \
            [[[0.0, 0.0, pytest.approx(1.0)]]]
    assert display_values(np.array([[[-1.0, 0.0, 0.0]]]), exposure, "hue").tolist() == [[[0.0, 0.0, 0.0]]]


def test_the_default_keeps_hue_and_whitens_only_beyond_the_white_point():
    assert DEFAULT_TONE_MAP == "hue" and WHITE_POINT == 16.0
    exposure = 2.0
    # Brightest channel m = ln 2: it shows 1/2, the others keep their ratio to it.
    dim = np.array([[[1.0, 0.5, 0.25]]]) * math.log(2.0) / exposure
    assert display_values(dim, exposure, "hue")[0, 0].tolist() == pytest.approx([0.5, 0.25, 0.125])
    # m = 2 W: the colour (1 - e^-32) (1, 1/2, 1/4), then half way to white.
    bright = np.array([[[1.0, 0.5, 0.25]]]) * 2.0 * WHITE_POINT / exposure
    assert display_values(bright, exposure, "hue")[0, 0].tolist() == pytest.approx([1.0, 0.75, 0.625])
    # An orange glow beyond the screen's range (x = 8, 4, 1): per channel it goes pale (R/B
    # (1 - e^-8) / (1 - e^-1) = 1.58), the default keeps R/B = 8.
    glow = np.array([[[8.0, 4.0, 1.0]]]) / exposure
    kept = display_values(glow, exposure, "hue")[0, 0]
    assert kept[0] / kept[2] == pytest.approx(8.0) and kept[0] / kept[1] == pytest.approx(2.0)
    per_channel = display_values(glow, exposure, "oneil")[0, 0]
    assert per_channel[0] / per_channel[2] == pytest.approx((1 - math.exp(-8)) / (1 - math.exp(-1)))
    # Brighter never shows darker, and the sun's disc (m = 1000 W) is white to a level.
    scale = np.geomspace(1e-4, 1e4, 200)[:, None, None]
    ramp = display_values(scale * np.array([[[1.0, 0.6, 0.2]]]), 1.0, "hue")
    assert np.all(np.diff(ramp, axis=0) >= 0.0) and np.all(ramp <= 1.0)
    assert display_levels(np.array([[[1000.0 * WHITE_POINT, 600.0 * WHITE_POINT, 1.0]]]), 1.0).min() >= 254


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
def gl():
    from framework.gl_context import ContextUnavailable, create_context
    try:
        ctx = create_context()
    except ContextUnavailable as exc:
        pytest.skip(str(exc))
    yield ctx
    ctx.release()


@pytest.fixture(scope="module")
def renderer(gl):
    from framework.renderer import Renderer
    return Renderer(gl)


def test_the_window_shows_the_levels_image_py_writes(gl):
    """display.frag's float32 mappings against image.py's float64 ones on colours that
    saturate: a sunset's glow, a blue sky, the sun's disc, black, negative radiance."""
    from framework.demo.display import DisplayPass
    base = np.array([[1.0, 0.55, 0.12], [0.3, 0.5, 0.9], [1.0, 1.0, 1.0], [1.0, 0.0, 0.0]])
    brightness = np.geomspace(1e-3, 1e3, 32)
    hdr = (brightness[:, None, None] * base[None]).astype(np.float32)       # (32, 4, 3)
    hdr = np.concatenate([hdr, np.zeros((1, 4, 3), np.float32), -np.ones((1, 4, 3), np.float32)])
    height, width = hdr.shape[:2]
    texture = gl.texture((width, height), 4, np.dstack([hdr, np.ones((height, width), np.float32)]).tobytes(),
                         dtype="f4")
    out = gl.framebuffer([gl.texture((width, height), 4)])
    display = DisplayPass(gl)
    try:
        for mapping, exposure in ((m, e) for m in TONE_MAPS for e in (0.75, 6.0)):
            display.draw(texture, texture, "single", exposure, out, mapping)
            shown = np.frombuffer(out.read(components=3, alignment=1), np.uint8).reshape(height, width, 3)
            expected = display_levels(hdr, exposure, mapping)
            assert np.abs(shown.astype(int) - expected.astype(int)).max() <= 1, mapping
    finally:
        display.release()
        out.release()
        texture.release()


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


# The window's land texture (TERRAIN_DETAIL in terrain_albedo.glsl): the graded programs and
# the float64 reference leave it out; the window's programs (demo/hot_reload.py) turn it on.
DETAIL_METHOD = ("precomputed", 8)


@pytest.fixture(scope="module")
def window(gl):
    """The window's renderer: the solutions' programs, with the terrain detail."""
    from framework.demo.hot_reload import LiveRenderer
    return LiveRenderer(gl, None, print)


def with_and_without_detail(window, scene: Scene, size) -> tuple[np.ndarray, np.ndarray]:
    from framework.scene import Method
    method = Method(*DETAIL_METHOD)
    detailed = window.renderer.render(scene, method, *size).hdr
    with window.programs.graded_model():
        plain = window.renderer.render(scene, method, *size).hdr
    return detailed, plain


def looking_down(name: str, notches_above_sea_level: int | None = None) -> Scene:
    """A preset as the window opens it, after L (straight down); with `notches_above_sea_level`,
    the wheel first takes it to sea level and then that many notches up (the window's commands)."""
    from framework.demo import controls
    from framework.scene import Method
    state = controls.look_at_planet(controls.initial_state(name, Method(*DETAIL_METHOD), True))
    if notches_above_sea_level is not None:
        state = controls.climb(controls.climb(state, -1000), notches_above_sea_level)
    return state.current_scene()


@pytest.mark.parametrize("notches", [None, 1], ids=["noon_horizon_0.002_up", "one_notch_above_sea_level"])
def test_straight_down_near_the_ground_the_window_shows_land_texture(window, notches):
    """From noon_horizon's camera (0.002 world units up, the lowest preset above the ground)
    and from the wheel's lowest step above sea level (0.000625), looking straight down over
    land: without the detail the picture is one flat colour (every pixel the same level), with
    it the levels' spread is at least 4 (8-bit steps of 1; blotches a few percent of the
    display range apart, plainly visible; 9-11 measured), about the same land colour."""
    scene = looking_down("noon_horizon", notches)
    assert np.linalg.norm(scene.camera.position) - scene.planet.radius < 0.0021      # world units
    detailed, plain = (display_levels(image, scene.exposure).astype(float)
                       for image in with_and_without_detail(window, scene, (160, 120)))
    assert plain.mean(axis=-1).std() < 0.5
    assert detailed.mean(axis=-1).std() >= 4.0
    assert np.abs(detailed.mean(axis=(0, 1)) - plain.mean(axis=(0, 1))).max() < 0.1 * plain.mean()


def test_from_space_the_detail_adds_nothing_the_pixels_cannot_hold(window):
    """from_space at the window's 640x480: an octave whose cells are under two pixels counts
    nothing, so the planet with the detail is the planet without it to within a level (the
    coarsest cell, 0.08 world units, is about 2.5 pixels at the disc's centre here). The same
    octaves unfiltered (the footprint taken as 0) differ by 3.6% on average, 32 levels at the
    99th percentile: the aliasing this test would see."""
    scene = preset("from_space")
    detailed, plain = with_and_without_detail(window, scene, (640, 480))
    planet = meets(scene, scene.planet.radius, (640, 480))
    relative = np.abs(detailed - plain).max(axis=-1) / np.maximum(plain.max(axis=-1), 1e-3)
    assert relative[planet].mean() < 1e-3
    levels = np.abs(display_levels(detailed, scene.exposure).astype(int)
                    - display_levels(plain, scene.exposure).astype(int)).max(axis=-1)
    assert np.quantile(levels[planet], 0.999) <= 1


def test_the_graded_programs_have_no_terrain_detail(window, renderer):
    """The grader's renderer draws the window's graded model bit for bit; the window's own
    picture differs where the ground is near (the foreground of noon_horizon)."""
    from framework.scene import Method
    scene = preset("noon_horizon")
    detailed, plain = with_and_without_detail(window, scene, (64, 48))
    graded = renderer.render(scene, Method(*DETAIL_METHOD), 64, 48).hdr
    assert np.array_equal(plain, graded)
    assert not np.array_equal(detailed, graded)


def test_g_switches_the_window_between_its_land_texture_and_the_graded_model(gl, renderer):
    """The window's state command G (land_texture): off, the window draws what the grader's
    renderer draws, bit for bit; on (the default), its texture; the title says which."""
    from framework.demo import controls
    from framework.demo.views import Compositor
    from framework.scene import Method
    method, size = Method(*DETAIL_METHOD), (64, 48)
    textured_state = controls.initial_state("noon_horizon", method, source_is_solutions=True)
    plain_state = controls.apply(textured_state, ("land_texture",), size[1])
    compositor = Compositor(gl, None, print)
    try:
        images = []
        for state in (textured_state, plain_state):
            compositor.draw(state, size)
            images.append(compositor.targets.read_hdr("left"))
    finally:
        compositor.release()
    graded = renderer.render(textured_state.current_scene(), method, *size).hdr
    assert np.array_equal(images[1], graded) and not np.array_equal(images[0], graded)
    assert "texture" in controls.describe(textured_state) and "texture" not in controls.describe(plain_state)
