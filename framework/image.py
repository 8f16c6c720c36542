"""From HDR radiance to what a screen shows, and the files that hold either.

Tone mapping is display only: every test and grade compares the HDR radiance, never these levels.
Four mappings (`--tone-map`), each of the exposed radiance x = exposure * max(I, 0), per pixel:
  hue     (the default) the brightest channel m = max(x_r, x_g, x_b) follows O'Neil's curve and
          the others keep their ratio to it, c = x (1 - exp(-m)) / m; beyond the white point
          W = 16 the part of m above W turns to white: out = c + (1 - c) max(0, 1 - W / m).
          Sent to the screen as it is, like oneil. A glow brighter than the screen keeps its
          hue (the setting sun's orange halo) and only a source far beyond it (the sun's disc)
          goes white; per channel, every channel of a bright glow reaches 1 and it turns white.
  oneil   1 - exp(-x) per channel, written to the screen as it is, as O'Neil's demo did (the
          screen's own gamma darkens the mid-tones, which keeps skies deep)
  filmic  Narkowicz's fit of the ACES filmic curve, x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14),
          per channel, then the sRGB encoding
  srgb    1 - exp(-x) per channel, then the sRGB encoding (the first version's mapping; pales
          every picture)
The window's display pass (framework/shaders/display.frag) computes the same in float32.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

TONE_MAPS = ("oneil", "hue", "filmic", "srgb")     # the window's key cycles them in this order
DEFAULT_TONE_MAP = "hue"
WHITE_POINT = 16.0        # hue: the exposed radiance of the brightest channel where white begins


def tone_map(hdr: np.ndarray, exposure: float) -> np.ndarray:
    """O'Neil's HDR mapping, in [0, 1): 1 - exp(-exposure * I)."""
    return 1.0 - np.exp(-exposure * np.maximum(np.asarray(hdr, dtype=np.float64), 0.0))


def hue_preserving(hdr: np.ndarray, exposure: float) -> np.ndarray:
    """The hue-keeping mapping, in [0, 1): the brightest channel m of x = exposure * I goes
    through 1 - exp(-m), the others keep their ratio to it, and the fraction of m beyond
    WHITE_POINT, 1 - W / m, blends the colour towards white."""
    x = exposure * np.maximum(np.asarray(hdr, dtype=np.float64), 0.0)
    m = x.max(axis=-1, keepdims=True)
    lit = m > 0.0
    safe = np.where(lit, m, 1.0)
    colour = np.where(lit, x * (-np.expm1(-safe) / safe), 0.0)
    white = np.where(lit, np.maximum(0.0, 1.0 - WHITE_POINT / safe), 0.0)
    return colour + (1.0 - colour) * white


def filmic(hdr: np.ndarray, exposure: float) -> np.ndarray:
    """The ACES filmic curve (Narkowicz 2015 fit) of exposure * I, linear light in [0, 1]."""
    x = exposure * np.maximum(np.asarray(hdr, dtype=np.float64), 0.0)
    return np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) for linear values in [0, 1]."""
    linear = np.clip(linear, 0.0, 1.0)
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * np.power(linear, 1 / 2.4) - 0.055)


def display_values(hdr: np.ndarray, exposure: float, mapping: str = DEFAULT_TONE_MAP) -> np.ndarray:
    """What the screen is sent, in [0, 1], for one of TONE_MAPS."""
    if mapping == "hue":
        return hue_preserving(hdr, exposure)
    if mapping == "oneil":
        return tone_map(hdr, exposure)
    if mapping == "filmic":
        return srgb_encode(filmic(hdr, exposure))
    if mapping == "srgb":
        return srgb_encode(tone_map(hdr, exposure))
    raise ValueError(f"tone map: unknown mapping {mapping!r}; choose one of {', '.join(TONE_MAPS)}")


TILE_PIXELS = 2 ** 20       # pixels mapped at once: bounds the float64 temporaries


def display_levels(hdr: np.ndarray, exposure: float, mapping: str = DEFAULT_TONE_MAP,
                   tile_pixels: int = TILE_PIXELS) -> np.ndarray:
    """8-bit levels (uint8) of an HDR image, as written to PNG. Rows are mapped in tiles of
    about `tile_pixels`, so that a large image needs little more than its own memory."""
    hdr = np.asarray(hdr)
    levels = np.empty(hdr.shape, dtype=np.uint8)
    rows = max(1, tile_pixels // max(1, int(np.prod(hdr.shape[1:-1], dtype=np.int64))))
    for row in range(0, hdr.shape[0], rows):
        tile = slice(row, row + rows)
        levels[tile] = np.round(display_values(hdr[tile], exposure, mapping) * 255.0)
    return levels


def save_png(path: str | Path, hdr: np.ndarray, exposure: float,
             mapping: str = DEFAULT_TONE_MAP) -> None:
    Image.fromarray(display_levels(hdr, exposure, mapping), "RGB").save(path)


def save_hdr(path: str | Path, hdr: np.ndarray) -> None:
    np.save(path, np.asarray(hdr, dtype=np.float32))
