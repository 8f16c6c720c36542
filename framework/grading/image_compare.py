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
    mismatch: np.ndarray     # (H, W) bool, for the heat map and where_in_rows
    turned_fractions: dict[str, float]  # the same measure with the student's image turned (TURNS)
    decided: np.ndarray | None = None   # (H, W) bool: the informative pixels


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
    return ImageMatch(fraction, count, int((~finite).sum()), mismatch, turned, informative)


# The ways a camera's picture comes out turned: its y axis, its x axis or both reversed.
TURNS = {"upside down": lambda image: image[::-1], "mirrored left-right": lambda image: image[:, ::-1],
         "turned half a turn": lambda image: image[::-1, ::-1]}


# Where a failing picture's differences are, said by bands of rows: the rows are cut into
# ROW_BANDS bands, and the differences are gathered in a place where one band, or up to
# GATHERED_BANDS side by side, holds more than GATHERED_SHARE of them and at least
# GATHERED_DENSITY times its share of the pixels the assignment decides. Otherwise they are
# spread: across the one part of the picture (PARTS) that holds at least PART_SHARE of them
# where the assignment decides pixels outside it too, else across the picture.
ROW_BANDS = 8
GATHERED_BANDS = 2
GATHERED_SHARE = 0.5
GATHERED_DENSITY = 2.0
PART_SHARE = 0.9
PARTS = {"sky": "the sky", "ground": "the ground", "space": "the space around the planet"}


def where_in_rows(mismatch: np.ndarray, informative: np.ndarray,
                  parts: dict[str, np.ndarray] | None = None) -> str:
    """The sentence on where a picture's differences are (`mismatch`, at least one, among the
    `informative` pixels): the rows of the band, or of the bands side by side, that hold most
    of them where they are gathered there (the fewest bands, then the largest share), else the
    part of the picture (`parts`: PARTS' masks, diagnosis.picture_regions) they are spread
    across. Row 0 is the top."""
    height = mismatch.shape[0]
    band = -(-height // ROW_BANDS)
    starts = np.arange(0, height, band)
    wrong = np.add.reduceat(mismatch.sum(axis=1), starts).astype(np.float64)
    decided = np.add.reduceat(informative.sum(axis=1), starts).astype(np.float64)
    for bands in range(1, GATHERED_BANDS + 1):
        held = np.convolve(wrong, np.ones(bands), "valid") / wrong.sum()
        seen = np.convolve(decided, np.ones(bands), "valid") / decided.sum()
        gathered = (held > GATHERED_SHARE) & (held >= GATHERED_DENSITY * seen)
        if gathered.any():
            first = int(np.argmax(np.where(gathered, held, -1.0)))
            last = min((first + bands) * band, height) - 1
            return (f"Most differences ({held[first]:.0%}) are in rows {first * band}-{last} of {height} "
                    f"(row 0 is the top).")
    where = "the picture"
    for name, words in PARTS.items():
        part = (parts or {}).get(name)
        if part is not None and (mismatch & part).sum() >= PART_SHARE * mismatch.sum() and (informative & ~part).any():
            where = words
    return f"The differences are spread across {where}, not gathered in a few rows."


def heat_map(image: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """uint8 RGB picture of the relative difference, on the scale of heat_scale.py (LEGEND)."""
    return heat_colors(relative_error(image, expected).max(axis=-1))
