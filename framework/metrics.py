"""How far an image is from the float64 reference."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .image import display_levels

# Radiance below which differences are measured as absolute rather than relative: the
# display value of 1e-3 at exposure 2 is 0.002, under one 8-bit level before sRGB encoding.
RADIANCE_FLOOR = 1e-3


def relative_error(image: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """|image - reference| / max(|reference|, RADIANCE_FLOOR), per pixel and channel;
    NaN or Inf in the image counts as an error of 1e30."""
    image = np.asarray(image, dtype=np.float64)
    reference = np.asarray(reference, dtype=np.float64)
    error = np.abs(image - reference) / np.maximum(np.abs(reference), RADIANCE_FLOOR)
    return np.where(np.isfinite(image), error, 1e30)


@dataclass(frozen=True)
class ImageError:
    mean_relative: float       # mean over pixels and channels
    p99_relative: float        # 99th percentile
    max_display_levels: int    # largest difference in 8-bit sRGB levels after tone mapping
    non_finite: int            # pixels with NaN or Inf

    def __str__(self) -> str:
        return (f"mean {self.mean_relative:.2%}, p99 {self.p99_relative:.2%}, "
                f"max {self.max_display_levels} levels")


def compare(image: np.ndarray, reference: np.ndarray, exposure: float) -> ImageError:
    error = relative_error(image, reference)
    finite = np.isfinite(image).all(axis=-1)
    shown = display_levels(np.where(np.isfinite(image), image, 0.0), exposure).astype(int)
    levels = np.abs(shown - display_levels(reference, exposure).astype(int))
    return ImageError(float(error.mean()), float(np.percentile(error, 99)),
                      int(levels.max()), int((~finite).sum()))
