"""A configuration's error against the float64 reference and its frame time: what the
benchmark (framework/bench) and the method chooser (framework/accuracy.py) both measure."""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from . import reference
from .cache_file import made_once, write_atomically
from .frame_timer import FrameTimer, FrameTimes, Job, JobTimer
from .metrics import ImageError, compare
from .renderer import Renderer
from .scene import Method, Scene, scene_to_toml
from .source_digest import framework_digest


class ReferenceCache:
    """Float64 reference images, rendered once per scene and size within a run; with a
    `folder` (`atmos render`'s, in the course's cache folder), once for every run on the same
    sources too: kept there as .npy files (the same float64 array), keyed by the scene, the
    size and the framework's sources, written atomically, rendered by one process at a time
    (cache_file.made_once)."""

    def __init__(self, folder: Path | None = None):
        self.folder = folder
        self._images: dict[tuple[Scene, int, int], np.ndarray] = {}
        self.renders = 0

    def get(self, scene: Scene, width: int, height: int) -> np.ndarray:
        key = (scene, width, height)
        if key not in self._images:
            self._images[key] = self._stored(scene, width, height)
        return self._images[key]

    def _stored(self, scene: Scene, width: int, height: int) -> np.ndarray:
        if self.folder is None:
            return self._rendered(scene, width, height)
        text = "\n".join([scene_to_toml(scene), f"{width}x{height}", framework_digest()])
        name = hashlib.sha256(text.encode()).hexdigest()[:32]
        path = self.folder / f"{name}.npy"

        def read() -> np.ndarray | None:
            try:
                image = np.load(path)
                return image if image.shape == (height, width, 3) else None
            except (OSError, ValueError, EOFError):
                return None     # none yet, or damaged: rendered again
        return made_once(self.folder, name, read, lambda: self._rendered(scene, width, height),
                         lambda image: write_atomically(path, lambda file: np.save(file, image)))

    def _rendered(self, scene: Scene, width: int, height: int) -> np.ndarray:
        self.renders += 1
        return reference.render(scene, width, height)


class Measurement:
    """The renderer, the frame timer and the reference cache that measurements share. `timer`
    replaces the frame timer (a test's simulated clock); by default the GL frame timer."""

    def __init__(self, renderer: Renderer, warmup: int, frames: int, timer: JobTimer | None = None,
                 references: ReferenceCache | None = None):
        self.renderer = renderer
        self.ctx = renderer.ctx
        self.timer = timer or FrameTimer(self.ctx, warmup, frames)
        self.references = references or ReferenceCache()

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
