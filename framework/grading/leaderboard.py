"""The leaderboard's measures of a scattering shader: its frame time and its error, on the
same frames.

For each scattering assignment that has a [leaderboard] table in its spec, the grader draws
the student's program (their file, with the reference solutions of the other assignments) at
VIEWS views drawn afresh for every run, from a generator seeded by os.urandom: a preset of
the table's `scene` and `scenes`, its sun moved by up to SUN_ELEVATION_JITTER_DEG in elevation
and SUN_AZIMUTH_JITTER_DEG in azimuth, and an image size within SIZE_JITTER of the table's
`size` in each dimension. A shader therefore cannot recognise the board's view (by its image
size, sun or camera) and take a cheaper path there than where it is graded.

The views are drawn in turn, `warmup` draws in all first (at least one each: the first draw
compiles the program), then `frames` draws in all, each timed to glFinish; every timed frame
is read back and its mean relative error against the float64 reference render of
its view (framework.reference.render, framework.metrics.compare) is measured. The error shown
is that of the worst frame; the frame time, the median over all timed frames, each scaled to the
table's `size` by pixel count, is posted only where that worst error is at most `max_error`.
"""
from __future__ import annotations

import math
import os
import statistics
import time
from dataclasses import asdict, dataclass, field

import moderngl
import numpy as np

from .. import reference
from ..metrics import compare
from ..renderer import Renderer
from ..scene import Method, Scene, preset, sun_direction
from .spec import LeaderboardSpec

# Gauss-Legendre nodes of the reference: orders 8 agree with orders 48 within 1e-6 (relative,
# worst pixel; 3e-8 on average) on the boards' presets sunset, noon_horizon and into_the_sun,
# at a twentieth of the cost (measured), far below the error limits of 1-3%. The views change
# every run, so the reference is rendered every run.
REFERENCE_ORDERS = (8, 8)
VIEWS = 3
SUN_ELEVATION_JITTER_DEG = 0.5
SUN_AZIMUTH_JITTER_DEG = 30.0
SIZE_JITTER = 0.25


@dataclass
class Measurement:
    """What the leaderboard shows of one assignment (None where it could not be measured)."""
    scene: str
    method: str                  # the method's label, e.g. "slow N=32 M=32"
    size: tuple[int, int]        # the size frame times are scaled to
    frame_ms: float | None       # median time of one frame, at `size`
    error: float | None          # mean relative error of the worst frame against the float64 reference
    max_error: float             # the frame time is posted only at or below this error
    note: str = ""               # why something is missing, for the student
    views: list[str] = field(default_factory=list)     # the views drawn, for the student

    def to_json(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class View:
    """One view of a run: a preset with its sun moved, at an image size near the table's."""
    preset: str
    scene: Scene
    width: int
    height: int

    @property
    def label(self) -> str:
        x, y, z = self.scene.sun.direction
        return (f"{self.preset}, sun at {math.degrees(math.asin(y)):.1f} deg elevation, "
                f"{math.degrees(math.atan2(x, -z)):.0f} deg azimuth, {self.width}x{self.height}")


def fresh_generator() -> np.random.Generator:
    """A generator no submission can predict: seeded from the operating system's entropy."""
    return np.random.default_rng(int.from_bytes(os.urandom(16), "little"))


def draw_views(board: LeaderboardSpec, rng: np.random.Generator) -> list[View]:
    names = (board.scene, *board.scenes)
    views = []
    for _ in range(VIEWS):
        name = names[int(rng.integers(len(names)))]
        scene = preset(name)
        x, y, z = scene.sun.direction
        elevation = math.degrees(math.asin(y)) + rng.uniform(-SUN_ELEVATION_JITTER_DEG, SUN_ELEVATION_JITTER_DEG)
        azimuth = math.degrees(math.atan2(x, -z)) + rng.uniform(-SUN_AZIMUTH_JITTER_DEG, SUN_AZIMUTH_JITTER_DEG)
        width, height = (max(8, round(n * rng.uniform(1 - SIZE_JITTER, 1 + SIZE_JITTER))) for n in board.size)
        views.append(View(name, scene.with_sun(sun_direction(elevation, azimuth)), width, height))
    return views


def board_method(board: LeaderboardSpec) -> Method:
    return Method(board.method, board.samples[0], board.samples[1])


def timed_frames(renderer: Renderer, views: list[View], method: Method, warmup: int,
                 frames: int) -> list[list[tuple[float, np.ndarray]]]:
    """For each view, its share of `frames` (milliseconds to glFinish, HDR image) after its
    share of `warmup` draws (at least one of each); the views are drawn in turn, so that a
    change of the machine's load falls on all of them."""
    warmup, frames = (max(1, math.ceil(total / len(views))) for total in (warmup, frames))
    ctx = renderer.ctx
    targets = []
    for view in views:
        color = ctx.texture((view.width, view.height), 4, dtype="f4")
        targets.append((color, ctx.framebuffer(color_attachments=[color])))
    timed: list[list[tuple[float, np.ndarray]]] = [[] for _ in views]
    try:
        for round_ in range(warmup + frames):
            for view, (_, framebuffer), out in zip(views, targets, timed):
                ctx.finish()
                started = time.perf_counter()
                renderer.draw(view.scene, method, framebuffer)
                ctx.finish()
                elapsed_ms = 1e3 * (time.perf_counter() - started)
                if round_ >= warmup:
                    out.append((elapsed_ms, read_hdr(framebuffer, view)))
    finally:
        for color, framebuffer in targets:
            framebuffer.release()
            color.release()
    return timed


def read_hdr(framebuffer: moderngl.Framebuffer, view: View) -> np.ndarray:
    data = framebuffer.read(components=4, dtype="f4")
    return np.frombuffer(data, dtype=np.float32).reshape(view.height, view.width, 4)[::-1, :, :3].copy()


def measure(renderer: Renderer, board: LeaderboardSpec, rng: np.random.Generator | None = None) -> Measurement:
    """Frame time and error of `renderer`'s program on views drawn with `rng` (by default one
    seeded afresh from the system). Compile errors propagate (the caller records them); a
    frame with NaN or Inf gets no entry."""
    views = draw_views(board, rng if rng is not None else fresh_generator())
    method = board_method(board)
    result = Measurement(board.scene, method.label, tuple(board.size), None, None, board.max_error,
                         views=[v.label for v in views])
    errors, scaled_ms = [], []
    for view, frames in zip(views, timed_frames(renderer, views, method, board.warmup, board.frames)):
        truth = reference.render(view.scene, view.width, view.height, REFERENCE_ORDERS)
        previous, error = None, None
        for elapsed_ms, image in frames:
            if not np.isfinite(image).all():
                result.note = (f"not on the leaderboard: {int((~np.isfinite(image).all(axis=-1)).sum())} "
                               f"pixels of the view {view.label} are NaN or Inf")
                return result
            if previous is None or not np.array_equal(image, previous):
                error = compare(image, truth, view.scene.exposure).mean_relative
            previous = image
            errors.append(error)
            scaled_ms.append(elapsed_ms * board.size[0] * board.size[1] / (view.width * view.height))
    result.error = max(errors)
    if result.error > board.max_error:
        result.note = (f"frame time not posted: the mean error {result.error:.2%} of the worst frame is above "
                       f"{board.max_error:.2%} (only shaders that are right compete on speed)")
    else:
        result.frame_ms = statistics.median(scaled_ms)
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
    views = len(measurement.get("views") or ())
    drawn = f", {views} views drawn this run, times scaled to {size}" if views else f", {size}"
    text = f"leaderboard ({measurement['scene']}, {measurement['method']}{drawn}): " + (", ".join(parts) or "-")
    return text + (f"; {measurement['note']}" if measurement.get("note") else "")
