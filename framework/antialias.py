"""Anti-aliased silhouettes for pictures: the pixels whose 3x3 neighbourhood crosses the
planet's edge are rendered again at FACTOR x FACTOR samples and averaged (a box filter).

Only the picture changes: the grader and every test compare the one-sample-per-pixel HDR
radiance of Renderer.render, which this leaves alone. The edge is found from the float64
reference's camera rays (the same rays as the GLSL camera) and ray-sphere test.
"""
from __future__ import annotations

import numpy as np

from . import reference
from .renderer import Renderer
from .scene import Method, Scene

FACTOR = 3      # samples per pixel along each axis on the silhouette
BAND = 8        # rows drawn together: each draw costs about 13 ms on llvmpipe however small


def planet_mask(scene: Scene, width: int, height: int) -> np.ndarray:
    """(H, W) True where the ray through the pixel's centre meets the planet, row 0 at the top."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    directions = reference.camera_rays(scene.camera, width, height)
    _, far = reference.ray_sphere(eye, directions, scene.planet.radius)
    return np.isfinite(far) & (far > 0.0)


def silhouette(mask: np.ndarray) -> np.ndarray:
    """Pixels whose 3x3 neighbourhood holds both values of `mask`."""
    h, w = mask.shape
    padded = np.pad(mask, 1, mode="edge")
    window = [padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)]
    return np.logical_or.reduce(window) & ~np.logical_and.reduce(window)


def runs(row: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) column ranges of the True values of a 1-D bool array."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], row.astype(np.int8), [0]])))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))


def antialiased(renderer: Renderer, scene: Scene, method: Method, hdr: np.ndarray) -> np.ndarray:
    """`hdr` (H, W, 3, row 0 at the top) with its silhouette pixels supersampled."""
    height, width = hdr.shape[:2]
    edge = silhouette(planet_mask(scene, width, height))
    if not edge.any():
        return hdr
    ctx = renderer.ctx
    big = ctx.framebuffer([ctx.texture((width * FACTOR, height * FACTOR), 4, dtype="f4")])
    try:
        for top in range(0, height, BAND):
            rows = edge[top:top + BAND]
            y = (height - top - len(rows)) * FACTOR     # the framebuffer's rows start at the bottom
            for start, stop in runs(rows.any(axis=0)):
                big.scissor = (start * FACTOR, y, (stop - start) * FACTOR, len(rows) * FACTOR)
                renderer.draw(scene, method, big)
        data = np.frombuffer(big.read(components=4, dtype="f4"), np.float32)
    finally:
        big.color_attachments[0].release()
        big.release()
    samples = data.reshape(height * FACTOR, width * FACTOR, 4)[::-1, :, :3]
    blocks = samples.reshape(height, FACTOR, width, FACTOR, 3).mean(axis=(1, 3))
    result = hdr.copy()
    result[edge] = blocks[edge]
    return result
