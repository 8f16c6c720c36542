"""Comparing a student's HDR render with the solution's, fairly at silhouettes."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import reference
from ..heat_scale import heat_colors
from ..metrics import RADIANCE_FLOOR, relative_error
from ..scene import Scene


@dataclass(frozen=True)
class ImageMatch:
    fraction: float          # share of informative pixels within tolerance
    informative: int         # pixels the assignment decides (see compare_images)
    non_finite: int          # NaN or Inf pixels in the student's image
    worst_rows: tuple[int, int]   # the band of rows with the most mismatches (for the message)
    mismatch: np.ndarray     # (H, W) bool, for the heat map
    turned_fractions: dict[str, float]  # the same measure with the student's image turned (TURNS)
    decided: np.ndarray | None = None   # (H, W) bool: the informative pixels
    spread: bool = False     # the mismatches fill most bands of rows: no band is the place to look


# How close to tangent a ray's line may pass the planet or the top of the atmosphere for
# float32 rounding to change what it meets, relative to the lengths involved (the eye's
# distance from the centre and the distance to the closest approach): float32 resolves 6e-8,
# so this is more than a hundred times what rounding can move a line.
TANGENT_MARGIN = 1e-5


def geometry_edges(scene: Scene, width: int, height: int) -> np.ndarray:
    """Pixels whose ray, in float64, passes within TANGENT_MARGIN of tangent to the planet or
    the top of the atmosphere: only there may a correct float32 render meet something else
    than the solution's (sky for ground, space for air), so only there a neighbour's value is
    accepted."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    dirs = reference.camera_rays(scene.camera, width, height)
    along = dirs @ eye
    closest = np.linalg.norm(eye - along[..., None] * dirs, axis=-1)
    margin = TANGENT_MARGIN * (np.abs(along) + np.linalg.norm(eye))
    edge = np.zeros((height, width), dtype=bool)
    for radius in (scene.planet.radius, scene.atmosphere.radius):
        edge |= np.abs(closest - radius) <= margin
    return edge


def pixel_matches(image: np.ndarray, expected: np.ndarray, tolerance: float,
                  edges: np.ndarray | None = None) -> np.ndarray:
    """Per pixel: all channels within `tolerance` relative (absolute below the radiance floor)
    of the expected pixel, or, on the solution's geometric edges (`edges`, see
    geometry_edges), of one of its 8 neighbours. Only a ray that float32 may send to another
    object is forgiven; a radiance that merely varies (the rim glow, the sun's halo) is not."""
    height, width, _ = expected.shape
    padded = np.pad(expected, ((1, 1), (1, 1), (0, 0)), mode="edge")
    finite = np.isfinite(image).all(axis=-1)
    safe = np.where(np.isfinite(image), image, 0.0)

    def close(neighbour):
        return (np.abs(safe - neighbour) <= tolerance * np.maximum(np.abs(neighbour), RADIANCE_FLOOR)).all(axis=-1)

    good = close(expected)
    if edges is not None and edges.any():
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if dy or dx:
                    good |= edges & close(padded[1 + dy:1 + dy + height, 1 + dx:1 + dx + width])
    return good & finite


def compare_images(image: np.ndarray, expected: np.ndarray, stub: np.ndarray,
                   tolerance: float, baseline: np.ndarray | None = None,
                   edges: np.ndarray | None = None) -> ImageMatch:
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
    good = pixel_matches(image, expected, tolerance, edges)
    decided = ~pixel_matches(np.asarray(stub, dtype=np.float64), expected, tolerance, edges)
    if baseline is not None:
        decided &= ~pixel_matches(np.asarray(baseline, dtype=np.float64), expected, tolerance, edges)
    informative = decided | ~good
    mismatch = informative & ~good
    count = int(informative.sum())
    fraction = 1.0 if count == 0 else 1.0 - float(mismatch.sum()) / count
    turned = {name: 1.0 if count == 0 else
              float((pixel_matches(turn(image), expected, tolerance, edges) & informative).sum()) / count
              for name, turn in TURNS.items()}
    worst, spread = worst_band(mismatch, informative)
    return ImageMatch(fraction, count, int((~finite).sum()), worst, mismatch, turned, informative, spread)


# The ways a camera's picture comes out turned: its y axis, its x axis or both reversed.
TURNS = {"upside down": lambda image: image[::-1], "mirrored left-right": lambda image: image[:, ::-1],
         "turned half a turn": lambda image: image[::-1, ::-1]}


# The picture's rows are cut into this many bands for the message on where the differences are;
# they are "spread" where at least SPREAD_SHARE of the bands holding informative pixels each have
# at least half as many mismatches as the worst band.
ROW_BANDS = 8
SPREAD_SHARE = 0.75


def worst_band(mismatch: np.ndarray, informative: np.ndarray) -> tuple[tuple[int, int], bool]:
    """The first and last row of the band with the most mismatching pixels, and whether the
    mismatches are spread over most of the picture instead (see SPREAD_SHARE)."""
    height = mismatch.shape[0]
    band = max(1, -(-height // ROW_BANDS))
    starts = range(0, height, band)
    wrong = np.array([mismatch[i:i + band].sum() for i in starts])
    seen = np.array([informative[i:i + band].any() for i in starts])
    worst = int(np.argmax(wrong))
    first = worst * band
    spread = bool(wrong[worst] > 0 and (wrong[seen] * 2 >= wrong[worst]).mean() >= SPREAD_SHARE
                  and seen.sum() >= 2)
    return (first, min(first + band, height) - 1), spread


def heat_map(image: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """uint8 RGB picture of the relative difference, on the scale of heat_scale.py (LEGEND)."""
    return heat_colors(relative_error(image, expected).max(axis=-1))
