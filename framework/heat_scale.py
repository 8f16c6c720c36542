"""The colour scale of every relative-difference picture (the grade report's heat maps, the
demo's difference view): one scale, one legend.

The value shown is |image - reference| / max(|reference|, 1e-3) (metrics.relative_error), the
largest of the three channels, on a logarithmic scale from 1e-4 to 1; NaN or Inf in the image
is white. framework/shaders/display.frag draws the same scale on the GPU.
"""
from __future__ import annotations

import numpy as np

# Colours at relative differences 1e-4, 1e-3, 1e-2, 1e-1 and 1 (sRGB-encoded display values).
HEAT_STOPS = np.array([[0.0, 0.0, 0.0], [0.1, 0.2, 1.0], [0.0, 0.8, 0.2],
                       [1.0, 0.9, 0.0], [1.0, 0.0, 0.0]])
HEAT_LOG10_RANGE = (-4.0, 0.0)
NON_FINITE = 1e29          # relative_error gives 1e30 where the image is NaN or Inf
LEGEND = ("relative difference, largest channel: black <= 0.01%, blue 0.1%, green 1%, "
          "yellow 10%, red >= 100%, white NaN/Inf")


def heat_colors(difference: np.ndarray) -> np.ndarray:
    """uint8 RGB (..., 3) for relative differences (...)."""
    low, high = HEAT_LOG10_RANGE
    with np.errstate(divide="ignore"):
        t = np.clip((np.log10(np.maximum(difference, 1e-30)) - low) / (high - low), 0.0, 1.0) * 4.0
    i = np.minimum(t.astype(int), 3)
    f = (t - i)[..., None]
    color = HEAT_STOPS[i] * (1.0 - f) + HEAT_STOPS[i + 1] * f
    color[difference >= NON_FINITE] = 1.0
    return np.round(color * 255.0).astype(np.uint8)
