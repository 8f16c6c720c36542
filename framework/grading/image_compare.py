"""Comparing a student's HDR render with the solution's, fairly at silhouettes."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..heat_scale import heat_colors
from ..metrics import RADIANCE_FLOOR, relative_error


@dataclass(frozen=True)
class ImageMatch:
    fraction: float          # share of informative pixels within tolerance
    informative: int         # pixels the assignment decides (see compare_images)
    non_finite: int          # NaN or Inf pixels in the student's image
    worst_rows: tuple[int, int]   # the band of rows with the most mismatches (for the message)
    mismatch: np.ndarray     # (H, W) bool, for the heat map
    flipped_fraction: float  # the same measure with the student's image upside down


def pixel_matches(image: np.ndarray, expected: np.ndarray, tolerance: float) -> np.ndarray:
    """Per pixel: all channels within `tolerance` relative (absolute below the radiance floor)
    of the expected pixel or of one of its 8 neighbours, so that a silhouette (the planet's
    edge) one pixel off in float32 does not count against a correct submission."""
    height, width, _ = expected.shape
    padded = np.pad(expected, ((1, 1), (1, 1), (0, 0)), mode="edge")
    good = np.zeros((height, width), dtype=bool)
    finite = np.isfinite(image).all(axis=-1)
    safe = np.where(np.isfinite(image), image, 0.0)
    for dy in (0, -1, 1):
        for dx in (0, -1, 1):
            neighbour = padded[1 + dy:1 + dy + height, 1 + dx:1 + dx + width]
            scale = np.maximum(np.abs(neighbour), RADIANCE_FLOOR)
            good |= (np.abs(safe - neighbour) <= tolerance * scale).all(axis=-1)
    return good & finite


def compare_images(image: np.ndarray, expected: np.ndarray, stub: np.ndarray,
                   tolerance: float, baseline: np.ndarray | None = None) -> ImageMatch:
    """Match the student's image with the solution's on the pixels the assignment decides:
    where the solution differs from what the stub renders, or the student's image from the
    solution's. So the stub scores nothing, and sky pixels say nothing about terrain.

    `baseline`, in a student release: the render of the untouched release (every file a
    stub). There the student's own files stand in for the other assignments, so pixels the
    untouched release already gets right (black space, when every file is a stub) are not
    the assignment's to decide either, and the stubs still score nothing."""
    image = np.asarray(image, dtype=np.float64)
    expected = np.asarray(expected, dtype=np.float64)
    finite = np.isfinite(image).all(axis=-1)
    good = pixel_matches(image, expected, tolerance)
    decided = ~pixel_matches(np.asarray(stub, dtype=np.float64), expected, tolerance)
    if baseline is not None:
        decided &= ~pixel_matches(np.asarray(baseline, dtype=np.float64), expected, tolerance)
    informative = decided | ~good
    mismatch = informative & ~good
    count = int(informative.sum())
    fraction = 1.0 if count == 0 else 1.0 - float(mismatch.sum()) / count
    flipped = pixel_matches(image[::-1], expected, tolerance)
    flipped_fraction = 1.0 if count == 0 else float((flipped & informative).sum()) / count
    band = max(1, image.shape[0] // 8)
    per_band = [mismatch[i:i + band].sum() for i in range(0, image.shape[0], band)]
    worst = int(np.argmax(per_band)) * band
    return ImageMatch(fraction, count, int((~finite).sum()), (worst, min(worst + band, image.shape[0]) - 1),
                      mismatch, flipped_fraction)


def heat_map(image: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """uint8 RGB picture of the relative difference, on the scale of heat_scale.py (LEGEND)."""
    return heat_colors(relative_error(image, expected).max(axis=-1))
