"""A configuration's error against the float64 reference and its frame time: what the
benchmark (framework/bench) and the method chooser (framework/accuracy.py) both measure."""
from __future__ import annotations

import numpy as np

from . import reference
from .frame_timer import FrameTimer, FrameTimes, Job, JobTimer
from .metrics import ImageError, compare
from .renderer import Renderer
from .scene import Method, Scene


class ReferenceCache:
    """Float64 reference images, rendered once per scene and size within a run."""

    def __init__(self):
        self._images: dict[tuple[Scene, int, int], np.ndarray] = {}
        self.renders = 0

    def get(self, scene: Scene, width: int, height: int) -> np.ndarray:
        key = (scene, width, height)
        if key not in self._images:
            self._images[key] = reference.render(scene, width, height)
            self.renders += 1
        return self._images[key]


class Measurement:
    """The renderer, the frame timer and the reference cache that measurements share. `timer`
    replaces the frame timer (a test's simulated clock); by default the GL frame timer."""

    def __init__(self, renderer: Renderer, warmup: int, frames: int, timer: JobTimer | None = None):
        self.renderer = renderer
        self.ctx = renderer.ctx
        self.timer = timer or FrameTimer(self.ctx, warmup, frames)
        self.references = ReferenceCache()

    def job(self, scene: Scene, method: Method, width: int, height: int,
            renderer: Renderer | None = None) -> Job:
        return Job(renderer or self.renderer, scene, method, width, height)

    def time(self, jobs: list[Job], progress=None, label: str = "") -> list[FrameTimes]:
        return self.timer.time_jobs(jobs, progress, label)

    def error(self, scene: Scene, method: Method, width: int, height: int) -> ImageError:
        """Error of one frame against the reference (rendering is deterministic); this is
        also each program's first, JIT-compiling, draw."""
        truth = self.references.get(scene, width, height)
        frame = self.renderer.render(scene, method, width, height)
        return compare(frame.hdr, truth, scene.exposure)
