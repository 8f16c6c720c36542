"""Frame bookkeeping of the demo: the frame rate the HUD shows, per-frame statistics for
`--stats`, the progressive level, and the recording of `--record`.

Progressive rendering: while the camera or the sun moves, a frame is rendered `scale` times
smaller along each axis, the smallest power of two whose estimated time (the last full frame's
render time over scale^2, plus the last frame's time besides rendering) fits the frame budget; once nothing moves, each frame halves the scale until
the full resolution is back.

A recording holds one picture per drawn frame and plays them at a fixed frame rate, so a tour
lasts as long on a slow machine as on a fast one. MP4 needs ffmpeg on the PATH; without it (or
for a .webp or .gif name) Pillow writes an animated WebP or GIF.
"""
from __future__ import annotations

import json
import shutil
import statistics
import subprocess
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageOps

FRAME_BUDGET_MS = 1000.0 / 30.0     # the frame time aimed at while the view moves
SCALES = (1, 2, 4, 8)
RATE_WINDOW_S = 1.0                 # the HUD's frame rate: frames in the last second


@dataclass(frozen=True)
class FrameRecord:
    ms: float                       # the whole frame, input to glFinish after the swap
    render_ms: float                # rendering the radiance images, to glFinish
    scale: int                      # 1: full resolution; s: rendered s times smaller
    method: str                     # the left (or only) view's method label
    right: str | None               # the right half's (or the difference's reference) label
    altitude: float                 # world units above sea level
    sun_elevation: float            # degrees
    antialiased: bool = False       # the whole planet silhouette shown supersampled

    def as_dict(self) -> dict:
        return {"ms": round(self.ms, 3), "render_ms": round(self.render_ms, 3), "scale": self.scale,
                "method": self.method, "right": self.right, "altitude": self.altitude,
                "sun_elevation": round(self.sun_elevation, 4), "antialiased": self.antialiased}


class FrameStats:
    def __init__(self):
        self.records: list[FrameRecord] = []
        self._recent: deque[tuple[float, float]] = deque()     # (end time s, ms)

    def add(self, record: FrameRecord, now: float) -> None:
        self.records.append(record)
        self._recent.append((now, record.ms))
        while self._recent and self._recent[0][0] < now - RATE_WINDOW_S:
            self._recent.popleft()

    def fps(self) -> float | None:
        """Frames per second over the last second's frames (by their times, not the idle gaps
        between them: the window draws only when something changes)."""
        if not self._recent:
            return None
        return 1000.0 / statistics.fmean(ms for _, ms in self._recent)

    def last_ms(self) -> float | None:
        return self.records[-1].ms if self.records else None

    def summary(self) -> dict:
        times = [r.ms for r in self.records]
        if not times:
            return {"frames": 0}
        full = [r.ms for r in self.records if r.scale == 1]
        return {"frames": len(times), "mean_ms": statistics.fmean(times),
                "median_ms": statistics.median(times), "max_ms": max(times),
                "fps": 1000.0 / statistics.fmean(times),
                "full_resolution_frames": len(full),
                "full_resolution_fps": 1000.0 / statistics.fmean(full) if full else None}

    def write(self, path: Path, extra: dict) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        data = {**extra, "summary": self.summary(), "frames": [r.as_dict() for r in self.records]}
        path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


def coarse_scale(full_render_ms: float | None, overhead_ms: float = 0.0,
                 budget_ms: float = FRAME_BUDGET_MS) -> int:
    """The smallest scale whose estimated frame time fits the budget: the full-resolution
    render's time over scale^2, plus what a frame costs besides rendering (display, HUD, swap)."""
    if full_render_ms is None:
        return 1
    return next((s for s in SCALES if full_render_ms / (s * s) + overhead_ms <= budget_ms),
                SCALES[-1])


class RecordingError(ValueError):
    """A recording that cannot be written; the message names the file."""


class Recording:
    """Frames of a recording; written when the tour is over."""

    def __init__(self, path: Path, fps: float):
        self.path = path
        self.fps = fps
        self.frames: list[Image.Image] = []

    def add(self, picture: np.ndarray) -> None:
        """A frame; after a resize, fitted into the first frame's size (black bars)."""
        frame = Image.fromarray(picture, "RGB")
        if self.frames and frame.size != self.frames[0].size:
            frame = ImageOps.pad(frame, self.frames[0].size, color=(0, 0, 0))
        self.frames.append(frame)

    def write(self) -> Path:
        """The file written: `path`, or the same name as .webp when MP4 cannot be written."""
        if not self.frames:
            raise RecordingError(f"{self.path}: the script drew no frame to record")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        suffix = self.path.suffix.lower()
        if suffix in (".mp4", ".mkv", ".mov") and shutil.which("ffmpeg"):
            self._ffmpeg()
            return self.path
        path = self.path if suffix in (".webp", ".gif") else self.path.with_suffix(".webp")
        duration = round(1000.0 / self.fps)         # ms per frame
        options = {"lossless": False, "quality": 90} if path.suffix.lower() == ".webp" else {}
        self.frames[0].save(path, save_all=True, append_images=self.frames[1:], duration=duration,
                            loop=0, **options)
        return path

    def _ffmpeg(self) -> None:
        width, height = self.frames[0].size
        command = ["ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
                   "-s", f"{width}x{height}", "-r", f"{self.fps:g}", "-i", "-",
                   "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p", str(self.path)]
        data = b"".join(frame.tobytes() for frame in self.frames)
        subprocess.run(command, input=data, check=True)
