"""Banding: edges in a picture that the float64 reference does not have.

A method that tests the planet's shadow once per view sample (the nested sums at N samples)
lights a whole 1/N of the ray or none of it, so where the shadow's edge crosses from one sample
to the next the radiance steps: curved bands along the shadow, an O(1/N) error that changes
abruptly between neighbouring pixels, where the true sky changes smoothly.

The measure works on what the screen shows: display levels (0..255, unrounded) of the scene's
exposure and O'Neil's tone map. Between two adjacent pixels (along a row or a column) the
error's step is |(shown - true) at one - (shown - true) at the other|; it is a false edge where
it exceeds the true picture's own step between the same pixels. A smooth error (a table's bias,
the closed form's) steps little from pixel to pixel; an error that follows a steep true gradient
(a far planet's limb) steps less than the picture does. Pairs that touch the planet's
silhouette are left out (the picture has a true edge there, which anti-aliasing changes).
"""
from __future__ import annotations

import numpy as np

from .antialias import planet_mask, silhouette
from .image import DEFAULT_TONE_MAP, display_values
from .scene import Scene

LEVELS = 255.0          # display levels of an 8-bit screen
VISIBLE_STEP = 1.0      # a false edge of one display level is the smallest a screen shows


def display_levels_float(hdr: np.ndarray, exposure: float) -> np.ndarray:
    """(H, W, 3) display levels 0..255, not rounded, of the default tone map."""
    return LEVELS * display_values(np.asarray(hdr, dtype=np.float64), exposure, DEFAULT_TONE_MAP)


def _neighbours(image: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel and the next one down its column (axis 0) or along its row (axis 1)."""
    return (image[:-1], image[1:]) if axis == 0 else (image[:, :-1], image[:, 1:])


def largest_false_step(hdr: np.ndarray, truth: np.ndarray, scene: Scene) -> float:
    """The largest step, in display levels (largest channel), of the error between adjacent
    pixels where it exceeds the reference's own step; 0 where there is none. `hdr` and `truth`
    are (H, W, 3) radiance images of `scene`, row 0 at the top."""
    height, width = truth.shape[:2]
    off_edge = ~silhouette(planet_mask(scene, width, height))
    true_levels = display_levels_float(truth, scene.exposure)
    error = display_levels_float(hdr, scene.exposure) - true_levels
    largest = 0.0
    for axis in (0, 1):
        (e0, e1), (t0, t1), (k0, k1) = (_neighbours(a, axis) for a in (error, true_levels, off_edge))
        error_step, true_step = np.abs(e1 - e0).max(axis=-1), np.abs(t1 - t0).max(axis=-1)
        false = k0 & k1 & (error_step > true_step)
        largest = max(largest, float(error_step[false].max(initial=0.0)))
    return largest
