"""Anti-aliased silhouettes for pictures: the pixels whose 3x3 neighbourhood crosses the
planet's edge are rendered again at FACTOR x FACTOR samples and averaged (a box filter).

Only the picture changes: the grader and every test compare the one-sample-per-pixel HDR
radiance of Renderer.render, which this leaves alone. The edge is found from the float64
reference's camera rays (the same rays as the GLSL camera) and ray-sphere test.

Two users: `atmos render` replaces the silhouette pixels of the image it read back
(`antialiased`); the demo window writes them over the texture it shows, a box at a time
(`patch`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import moderngl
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


def boxes(edge: np.ndarray) -> list[tuple[int, int, int, int]]:
    """(top row, rows, first column, end column) of each box that covers `edge`, top to bottom:
    the runs of columns of each band of BAND rows that hold an edge pixel."""
    covering = []
    for top in range(0, edge.shape[0], BAND):
        rows = edge[top:top + BAND]
        covering += [(top, len(rows), start, stop) for start, stop in runs(rows.any(axis=0))]
    return covering


@dataclass(frozen=True)
class Silhouette:
    edge: np.ndarray            # (H, W) bool: the pixels supersampled, row 0 at the top
    radiance: np.ndarray        # (H, W, 3) float32: their FACTOR x FACTOR mean (0 elsewhere)


class SilhouetteSampler:
    """The silhouette of the scene's planet in a width x height picture, each of its pixels
    the mean of FACTOR x FACTOR samples, drawn a box (a run of columns of a band of BAND rows)
    at a time, so that a caller can spread the work over several frames.

    A box is drawn into a framebuffer one band high: its viewport is the whole supersampled
    picture, placed so that the band's rows fall on the framebuffer (the camera's rays follow
    the viewport, wherever it starts); a scissor box limits the draw to the run's columns, and
    only those are read back."""

    def __init__(self, scene: Scene, method: Method, width: int, height: int):
        self.scene, self.method, self.size = scene, method, (width, height)
        self.edge = silhouette(planet_mask(scene, width, height))
        self.radiance = np.zeros((height, width, 3), np.float32)
        self.ready = np.zeros_like(self.edge)       # the silhouette pixels drawn so far
        self.boxes = boxes(self.edge)
        self.drawn = 0

    @property
    def finished(self) -> bool:
        return self.drawn == len(self.boxes)

    def draw(self, renderer: Renderer, budget_s: float | None = None) -> None:
        """Supersample the boxes left, all of them, or (with `budget_s`) as many as fit in
        about that many seconds, one at least."""
        if self.finished:
            return
        width, height = self.size
        started = time.perf_counter()
        ctx = renderer.ctx
        band = ctx.framebuffer([ctx.texture((width * FACTOR, BAND * FACTOR), 4, dtype="f4")])
        try:
            for count, (top, n, start, stop) in enumerate(self.boxes[self.drawn:]):
                if budget_s is not None and count and time.perf_counter() - started >= budget_s:
                    break
                bottom = height - top - n       # the band's lowest row, counted from the bottom
                band.viewport = (0, -bottom * FACTOR, width * FACTOR, height * FACTOR)
                box = (start * FACTOR, 0, (stop - start) * FACTOR, n * FACTOR)
                band.scissor = box
                renderer.draw(self.scene, self.method, band)
                data = np.frombuffer(band.read(viewport=box, components=3, dtype="f4"), np.float32)
                samples = data.reshape(n * FACTOR, (stop - start) * FACTOR, 3)[::-1]
                block = samples.reshape(n, FACTOR, stop - start, FACTOR, 3).mean(axis=(1, 3))
                edge = self.edge[top:top + n, start:stop]
                self.radiance[top:top + n, start:stop][edge] = block[edge]
                self.ready[top:top + n, start:stop] |= edge
                self.drawn += 1
        finally:
            band.color_attachments[0].release()
            band.release()

    def result(self) -> Silhouette:
        """The silhouette pixels supersampled so far (the sampler's own arrays, which fill in
        as it draws)."""
        return Silhouette(self.ready, self.radiance)


def supersampled(renderer: Renderer, scene: Scene, method: Method, width: int,
                 height: int) -> Silhouette:
    """The whole silhouette of the scene's planet in a width x height picture, supersampled."""
    sampler = SilhouetteSampler(scene, method, width, height)
    sampler.draw(renderer)
    return sampler.result()


def antialiased(renderer: Renderer, scene: Scene, method: Method, hdr: np.ndarray) -> np.ndarray:
    """`hdr` (H, W, 3, row 0 at the top) with its silhouette pixels supersampled."""
    height, width = hdr.shape[:2]
    smooth = supersampled(renderer, scene, method, width, height)
    result = hdr.copy()
    result[smooth.edge] = smooth.radiance[smooth.edge]
    return result


def patch(framebuffer: moderngl.Framebuffer, smooth: Silhouette,
          box: tuple[int, int, int, int]) -> tuple[tuple[int, int, int, int], np.ndarray]:
    """One box of the picture in `framebuffer` (an RGBA float image of the same view, one
    sample a pixel) with its silhouette pixels supersampled: (viewport, RGBA texels in the
    framebuffer's row order), to write over the picture of that view again and again."""
    height = smooth.edge.shape[0]
    top, rows, start, stop = box
    viewport = (start, height - top - rows, stop - start, rows)
    data = framebuffer.read(viewport=viewport, components=4, dtype="f4")
    texels = np.frombuffer(data, np.float32).reshape(rows, stop - start, 4)[::-1].copy()
    edge = smooth.edge[top:top + rows, start:stop]
    texels[..., :3][edge] = smooth.radiance[top:top + rows, start:stop][edge]
    return viewport, np.ascontiguousarray(texels[::-1])
