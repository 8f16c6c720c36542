"""From HDR radiance to what a screen shows, and the files that hold either."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image


def tone_map(hdr: np.ndarray, exposure: float) -> np.ndarray:
    """Display value in [0, 1), linear light: 1 - exp(-exposure * I) (O'Neil's HDR mapping)."""
    return 1.0 - np.exp(-exposure * np.maximum(np.asarray(hdr, dtype=np.float64), 0.0))


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) for linear values in [0, 1]."""
    linear = np.clip(linear, 0.0, 1.0)
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * np.power(linear, 1 / 2.4) - 0.055)


def display_levels(hdr: np.ndarray, exposure: float) -> np.ndarray:
    """8-bit sRGB levels (uint8) of an HDR image, as written to PNG."""
    return np.round(srgb_encode(tone_map(hdr, exposure)) * 255.0).astype(np.uint8)


def save_png(path: str | Path, hdr: np.ndarray, exposure: float) -> None:
    Image.fromarray(display_levels(hdr, exposure), "RGB").save(path)


def save_hdr(path: str | Path, hdr: np.ndarray) -> None:
    np.save(path, np.asarray(hdr, dtype=np.float32))
