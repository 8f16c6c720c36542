"""How far an image is from the float64 reference, over the pixels the display shows.

The error a user asks for (`--max-error`), the method chooser (framework/accuracy.py), the
bench tables and the gallery all use `ImageError.mean_relative`: the mean over the DISPLAYED
pixels, and over their three channels, of |image - reference| / max(|reference|, RADIANCE_FLOOR).
A pixel is displayed where the reference or the image, after the scene's exposure and the
display transform (framework/image.py's display_values), reaches half an 8-bit level in some
channel (DISPLAYED_LEVEL); a NaN or Inf pixel is always displayed. Black space and the night
side are left out: counted as exact, they diluted the error of the rest (57% of terminator's
pixels are black, 30% of twilight's). The mean over all pixels is kept beside it
(`mean_all_pixels`), with the 99th percentile over the displayed pixels and the largest
difference in 8-bit levels anywhere.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .image import display_levels, display_values

# Radiance below which differences are measured as absolute rather than relative: the
# display value of 1e-3 at exposure 2 is 0.002, under one 8-bit level before sRGB encoding.
RADIANCE_FLOOR = 1e-3
# A pixel is displayed where some channel reaches half an 8-bit level on the screen.
DISPLAYED_LEVEL = 0.5 / 255.0


def relative_error(image: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """|image - reference| / max(|reference|, RADIANCE_FLOOR), per pixel and channel;
    NaN or Inf in the image counts as an error of 1e30."""
    image = np.asarray(image, dtype=np.float64)
    reference = np.asarray(reference, dtype=np.float64)
    error = np.abs(image - reference) / np.maximum(np.abs(reference), RADIANCE_FLOOR)
    return np.where(np.isfinite(image), error, 1e30)


def displayed(image: np.ndarray, reference: np.ndarray, exposure: float) -> np.ndarray:
    """The pixels (shape (H, W), bool) the display shows: the reference or the image reaches
    DISPLAYED_LEVEL in some channel after `exposure`, or the image is not finite there."""
    image = np.asarray(image, dtype=np.float64)
    finite = np.isfinite(image).all(axis=-1)
    shown = np.maximum(display_values(np.asarray(reference, dtype=np.float64), exposure).max(axis=-1),
                       display_values(np.where(np.isfinite(image), image, 0.0), exposure).max(axis=-1))
    return (shown >= DISPLAYED_LEVEL) | ~finite


@dataclass(frozen=True)
class ImageError:
    mean_relative: float       # mean over the displayed pixels and their channels
    p99_relative: float        # 99th percentile over the displayed pixels and their channels
    max_display_levels: int    # largest difference in 8-bit levels after tone mapping, any pixel
    non_finite: int            # pixels with NaN or Inf
    mean_all_pixels: float = 0.0     # mean over every pixel and channel (black space counted exact)
    displayed_fraction: float = 1.0  # the fraction of the pixels displayed

    def __str__(self) -> str:
        return (f"mean {self.mean_relative:.2%} over the {self.displayed_fraction:.0%} of pixels "
                f"displayed ({self.mean_all_pixels:.2%} over all), p99 {self.p99_relative:.2%}, "
                f"max {self.max_display_levels} levels")


def compare(image: np.ndarray, reference: np.ndarray, exposure: float) -> ImageError:
    """The image's error against the reference (see the module's note). Where no pixel is
    displayed (a black view), every pixel is measured."""
    error = relative_error(image, reference)
    finite = np.isfinite(image).all(axis=-1)
    mask = displayed(image, reference, exposure)
    shown_error = error[mask] if mask.any() else error.reshape(-1, error.shape[-1])
    levels = np.abs(display_levels(np.where(np.isfinite(image), image, 0.0), exposure).astype(int)
                    - display_levels(reference, exposure).astype(int))
    return ImageError(float(shown_error.mean()), float(np.percentile(shown_error, 99)),
                      int(levels.max()), int((~finite).sum()), float(error.mean()),
                      float(mask.mean()))
