"""The leaderboard's measures of a scattering shader: its frame time and its error.

For each scattering assignment that has a [leaderboard] table in its spec, the grader draws
the student's program (their file, with the reference solutions of the other assignments) at
that view: the frame time is the median GPU time (timer query) of several draws after a few
warm-up draws (the first draw of a program has no time on llvmpipe, whose 32-bit query wraps;
Renderer.draw then says NaN), and the error is the mean relative error of the image against
the float64 reference renderer (framework.reference.render, framework.metrics.compare).

The reference image is cached on disk like the solution's renders (reference_images.py), by a
hash of the scene, the image size and the reference's own source, so it is computed once per
machine, not once per submission.
"""
from __future__ import annotations

import hashlib
import math
import os
import statistics
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .. import reference
from ..metrics import compare
from ..renderer import Renderer
from ..scene import Method, Scene, preset, scene_to_toml
from .reference_images import default_cache_dir
from .spec import LeaderboardSpec

REFERENCE_ORDERS = (48, 48)


@dataclass
class Measurement:
    """What the leaderboard shows of one assignment (None where it could not be measured)."""
    scene: str
    method: str                  # the method's label, e.g. "slow N=32 M=32"
    size: tuple[int, int]
    frame_ms: float | None       # median GPU time of one frame
    error: float | None          # mean relative error against the float64 reference
    max_error: float             # the frame time is posted only at or below this error
    note: str = ""               # why something is missing, for the student

    def to_json(self) -> dict:
        return asdict(self)


def reference_image(scene: Scene, width: int, height: int, cache_dir: Path | None = None) -> np.ndarray:
    """framework.reference.render of the scene, cached on disk (float64, H x W x 3)."""
    source = Path(reference.__file__).read_bytes()
    key = hashlib.sha256(b"\n".join([scene_to_toml(scene).encode(), f"{width}x{height}".encode(),
                                     repr(REFERENCE_ORDERS).encode(), source])).hexdigest()[:32]
    folder = (cache_dir or default_cache_dir()) / "reference-renders"
    path = folder / f"{key}.npy"
    if path.exists():
        try:
            return np.load(path)
        except (OSError, ValueError):
            pass          # a damaged entry is computed again
    image = reference.render(scene, width, height, REFERENCE_ORDERS)
    folder.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(f".{os.getpid()}.tmp.npy")
    np.save(partial, image)
    os.replace(partial, path)
    return image


def board_method(board: LeaderboardSpec) -> Method:
    return Method(board.method, board.samples[0], board.samples[1])


def median_frame_ms(renderer: Renderer, scene: Scene, method: Method, width: int, height: int,
                    warmup: int, frames: int) -> float | None:
    """Median GPU time of `frames` draws after `warmup` draws; None if no draw had a time."""
    ctx = renderer.ctx
    color = ctx.texture((width, height), 4, dtype="f4")
    framebuffer = ctx.framebuffer(color_attachments=[color])
    try:
        for _ in range(warmup):
            renderer.draw(scene, method, framebuffer)
        times = [renderer.draw(scene, method, framebuffer) for _ in range(frames)]
    finally:
        framebuffer.release()
        color.release()
    finite = [t for t in times if math.isfinite(t) and t >= 0.0]
    return statistics.median(finite) if finite else None


def measure(renderer: Renderer, board: LeaderboardSpec) -> Measurement:
    """Frame time and error of `renderer`'s program at the leaderboard's view. Compile errors
    propagate (the caller records them); a NaN image gets no entry."""
    scene = preset(board.scene)
    method = board_method(board)
    width, height = board.size
    result = Measurement(board.scene, method.label, (width, height), None, None, board.max_error)
    image = renderer.render(scene, method, width, height).hdr
    if not np.isfinite(image).all():
        result.note = (f"not on the leaderboard: {int((~np.isfinite(image).all(axis=-1)).sum())} "
                       f"pixels of the {board.scene} view are NaN or Inf")
        return result
    error = compare(image, reference_image(scene, width, height), scene.exposure)
    result.error = error.mean_relative
    result.frame_ms = median_frame_ms(renderer, scene, method, width, height, board.warmup, board.frames)
    if result.frame_ms is None:
        result.note = "the GPU timer gave no time for any frame"
    elif result.error > board.max_error:
        result.note = (f"frame time not posted: the mean error {result.error:.2%} is above "
                       f"{board.max_error:.2%} (only shaders that are right compete on speed)")
    return result


def entries(title: str, measurement: dict | None) -> list[dict]:
    """Gradescope leaderboard entries ({"name", "value", "order"}) of one assignment."""
    if not measurement:
        return []
    out = []
    if measurement.get("error") is not None:
        out.append({"name": f"{title}: error (%)",
                    "value": round(100.0 * measurement["error"], 4), "order": "asc"})
        if measurement.get("frame_ms") is not None and measurement["error"] <= measurement["max_error"]:
            out.append({"name": f"{title}: frame time (ms)",
                        "value": round(measurement["frame_ms"], 3), "order": "asc"})
    return out


def describe(measurement: dict | None) -> str:
    """One line for a student: what was measured, and why anything is missing."""
    if not measurement:
        return ""
    parts = []
    if measurement.get("frame_ms") is not None:
        parts.append(f"frame {measurement['frame_ms']:.2f} ms")
    if measurement.get("error") is not None:
        parts.append(f"error {100.0 * measurement['error']:.3g}%")
    size = "x".join(str(v) for v in measurement.get("size", ()))
    text = f"leaderboard ({measurement['scene']}, {measurement['method']}, {size}): " + (", ".join(parts) or "-")
    return text + (f"; {measurement['note']}" if measurement.get("note") else "")
