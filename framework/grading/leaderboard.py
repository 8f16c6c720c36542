"""The leaderboard's measures of a scattering shader: its frame time and its error, on the
same frames, against the reference solution's error on those views.

For each scattering assignment that has a [leaderboard] table in its spec, the grader draws
the student's program (their file, with the reference solutions of the other assignments) at
VIEWS views drawn afresh for every run, from a generator seeded by os.urandom: each of the
table's presets `scene` and `scenes` in a shuffled turn (so that every preset is drawn when
there are no more presets than views), its camera and sun moved as the scene tests' are under a
course seed (scene_draws.drawn_scene: a turn about the camera's vertical, the sun moved within
the preset's meaning), and a width and a height drawn from a range that holds every scene test's
size as well as the table's `size` give or take SIZE_JITTER (view_sizes). Neither the board's
image size nor its camera and sun tell it from a scene test.

The views are drawn in turn, `warmup` draws in all first (at least one each: the first draw
compiles the program), then `frames` draws in all, each timed to glFinish; every timed frame
is read back and its mean relative error against the float64 reference render of its view
(framework.reference.render, framework.metrics.compare) is measured. The reference solution
is drawn once at each view with the same method and sample counts, and its error measured
the same way. The frame time is posted only for work as accurate as the configuration it is
labelled with, no less and no more: each view's worst error over the solution's there plus
float32 noise (FLOAT32_NOISE), averaged over the views (accuracy_ratio), at most 1, every
frame's error at most the table's `max_error`, and the fastest frames' time at most
MAX_COST_RATIO times the solution's, drawn in turn with them (cost_ratio). A shader that takes fewer samples
than it is asked for, wherever and however it decides to, is less accurate and gets no time; one
that takes more is as slow as its work and gets neither a time nor an error on the board (its
error would be a larger count's); a different quadrature at the same cost that is at least as
accurate keeps its place. The time posted is the sum of the views' median frame times over the
sum of their pixels, times the table's `size` in pixels.
"""
from __future__ import annotations

import math
import os
import statistics
import time
from dataclasses import asdict, dataclass, field
from functools import lru_cache

import moderngl
import numpy as np

from .. import reference
from ..metrics import compare
from ..renderer import Renderer
from ..scene import Method, Scene, preset
from .scene_draws import drawn_scene
from .spec import LeaderboardSpec, load_specs

# Gauss-Legendre nodes of the reference: orders 8 agree with orders 48 within 1e-6 (relative,
# worst pixel; 3e-8 on average) on the boards' presets sunset, noon_horizon and into_the_sun,
# at a twentieth of the cost (measured), far below the solutions' errors (0.01-0.9%). The views
# change every run, so the reference is rendered every run.
REFERENCE_ORDERS = (8, 8)
VIEWS = 3
SIZE_JITTER = 0.25
# How much longer than the solution's, drawn in turn with them on the same views, a shader's
# fastest frames may take for the work its label states. Three times the slow integral's view
# samples measured 3.2-3.7 times as long on an idle machine, but three times the LUT's only
# 2.1-2.3 (its fixed per-pixel work is a larger share) and 1.44 under load, so a LUT at up to
# about three times its label's N can be posted; ten times measured 5.8-7.1. The solution against
# itself measured 1.5 and 1.6 by median frame times on a machine loaded five times over, and
# 0.90-1.20 by the fastest frames, drawn first and second in turn (12 boards, one frame a view).
MAX_COST_RATIO = 2.0
# How much a frame's mean relative error may exceed the reference solution's on the same view
# for work as accurate as the solution's: (relative, absolute). Rewrites of the solutions that
# are exact in real arithmetic (sample points from Pa, the sum's scale in two steps, the samples
# in reverse order) move the error by at most 0.002% of itself and 4e-9 in absolute terms on
# llvmpipe over 36 views (python -m framework.bench.leaderboard_noise); 0.5% leaves room for a
# GPU's fused multiply-adds and its own exp(), and 2e-6 is the rounding of a 32-term float32 sum
# (32 x 2^-24). Two samples fewer than the board's raise the error by 12-27% on the worst view.
FLOAT32_NOISE = (0.005, 2e-6)


@dataclass
class Measurement:
    """What the leaderboard shows of one assignment (None where it could not be measured)."""
    scene: str
    method: str                  # the method's label, e.g. "slow N=32 M=32"
    size: tuple[int, int]        # the size frame times are scaled to
    frame_ms: float | None       # time of one frame at `size` (see the module's docstring)
    error: float | None          # mean relative error of the worst frame against the float64 reference
    max_error: float             # the frame time is posted only at or below this error
    note: str = ""               # why something is missing, for the student
    views: list[str] = field(default_factory=list)     # the views drawn, for the student
    solution_error: float | None = None   # the reference solution's worst error on the same views
    accuracy_ratio: float | None = None   # error against the solution's (accuracy_ratio()): posted at <= 1
    cost_ratio: float | None = None       # frame time against the solution's: posted at <= MAX_COST_RATIO

    def to_json(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class View:
    """One view of a run: a preset drawn within its meaning, at an image size drawn by view_sizes."""
    preset: str
    scene: Scene
    width: int
    height: int

    @property
    def label(self) -> str:
        x, y, z = self.scene.sun.direction
        fx, _, fz = self.scene.camera.forward
        return (f"{self.preset}, sun at {math.degrees(math.asin(y)):.1f} deg elevation, "
                f"{math.degrees(math.atan2(x, -z)):.0f} deg azimuth, looking towards "
                f"{math.degrees(math.atan2(fx, -fz)):.0f} deg, {self.width}x{self.height}")


def fresh_generator() -> np.random.Generator:
    """A generator no submission can predict: seeded from the operating system's entropy."""
    return np.random.default_rng(int.from_bytes(os.urandom(16), "little"))


@lru_cache(maxsize=1)
def scene_test_sizes() -> frozenset[tuple[int, int]]:
    """The image sizes of every assignment's scene tests."""
    return frozenset(tuple(test.size) for spec in load_specs().values() for test in spec.tests
                     if test.kind == "scene")


def view_sizes(board: LeaderboardSpec) -> tuple[range, range]:
    """The widths and the heights a view is drawn at: from the smallest scene test's to the
    largest of those and of the table's `size` plus SIZE_JITTER."""
    sizes = scene_test_sizes() | {tuple(round(n * (1 + SIZE_JITTER)) for n in board.size)}
    return tuple(range(min(s[axis] for s in sizes), max(s[axis] for s in sizes) + 1) for axis in (0, 1))


def draw_views(board: LeaderboardSpec, rng: np.random.Generator) -> list[View]:
    names = [board.scene, *board.scenes]
    turn = [names[i] for i in rng.permutation(len(names))]
    widths, heights = view_sizes(board)
    views = []
    for index in range(VIEWS):
        name = turn[index % len(turn)]
        width, height = (int(rng.choice(sizes)) for sizes in (widths, heights))
        views.append(View(name, drawn_scene(preset(name), rng), width, height))
    return views


def board_method(board: LeaderboardSpec) -> Method:
    return Method(board.method, board.samples[0], board.samples[1])


def timed_frames(renderers: list[Renderer], views: list[View], method: Method, warmup: int,
                 frames: int) -> list[list[list[tuple[float, np.ndarray]]]]:
    """For each renderer and each view, its share of `frames` (milliseconds to glFinish, HDR
    image) after its share of `warmup` draws (at least one of each); the views and the
    renderers are drawn in turn (the renderers' order reversed every other round), so that a
    change of the machine's load falls on all of them."""
    warmup, frames = (max(1, math.ceil(total / len(views))) for total in (warmup, frames))
    ctx = renderers[0].ctx
    targets = []
    for view in views:
        color = ctx.texture((view.width, view.height), 4, dtype="f4")
        targets.append((color, ctx.framebuffer(color_attachments=[color])))
    timed: list[list[list[tuple[float, np.ndarray]]]] = [[[] for _ in views] for _ in renderers]
    try:
        for round_ in range(warmup + frames):
            turn = list(zip(renderers, timed))
            for renderer, outs in (turn if round_ % 2 == 0 else turn[::-1]):
                for view, (_, framebuffer), out in zip(views, targets, outs):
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


def measure(renderer: Renderer, board: LeaderboardSpec, rng: np.random.Generator | None = None,
            solution: Renderer | None = None, release: bool = False) -> Measurement:
    """Frame time and error of `renderer`'s program on views drawn with `rng` (by default one
    seeded afresh from the system), against the error of `solution` (by default the reference
    solutions; a student's `release` has none, and there only `max_error` is checked) on the same
    views. Compile errors propagate (the caller records them); a frame with NaN or Inf gets no
    entry."""
    views = draw_views(board, rng if rng is not None else fresh_generator())
    method = board_method(board)
    if solution is None and not release:
        solution = Renderer(renderer.ctx)
    result = Measurement(board.scene, method.label, tuple(board.size), None, None, board.max_error,
                         views=[v.label for v in views])
    worst, honest, median_ms, fastest_ms, solution_ms = [], [], [], [], []      # per view
    drawn = timed_frames([renderer] + ([solution] if solution is not None else []), views, method,
                         board.warmup, board.frames)
    for index, (view, frames) in enumerate(zip(views, drawn[0])):
        truth = reference.render(view.scene, view.width, view.height, REFERENCE_ORDERS)
        previous, errors = None, []
        for _, image in frames:
            if not np.isfinite(image).all():
                result.note = (f"not on the leaderboard: {int((~np.isfinite(image).all(axis=-1)).sum())} "
                               f"pixels of the view {view.label} are NaN or Inf")
                return result
            if previous is None or not np.array_equal(image, previous):
                errors.append(compare(image, truth, view.scene.exposure).mean_relative)
            previous = image
        worst.append(max(errors))
        if solution is not None:
            solution_frames = drawn[1][index]
            honest.append(compare(solution_frames[-1][1], truth, view.scene.exposure).mean_relative)
            solution_ms.append(min(elapsed_ms for elapsed_ms, _ in solution_frames))
            fastest_ms.append(min(elapsed_ms for elapsed_ms, _ in frames))
        median_ms.append(statistics.median(elapsed_ms for elapsed_ms, _ in frames))
    result.error = max(worst)
    if honest:
        result.solution_error, result.accuracy_ratio = max(honest), accuracy_ratio(worst, honest)
        result.cost_ratio = sum(fastest_ms) / sum(solution_ms)
    if honest and result.accuracy_ratio <= 1.0 and result.cost_ratio > MAX_COST_RATIO:
        result.note = (f"not on the leaderboard: the frames take {result.cost_ratio:.1f} times the solution's "
                       f"with {method.label} on the same views, more work than its label states (at most "
                       f"{MAX_COST_RATIO:g} times); only the work of the sample counts it is labelled with is posted")
    elif honest and result.accuracy_ratio > 1.0:
        ratio, view = max(zip((w / h for w, h in zip(worst, honest)), views), key=lambda entry: entry[0])
        result.note = (f"frame time not posted: the error is on average {result.accuracy_ratio:.2f} times "
                       f"the solution's with {method.label} on the same views (at {view.label}, {ratio:.2f} "
                       f"times); only work as accurate as the sample counts it is labelled with competes on speed")
    elif result.error > board.max_error:
        result.note = (f"frame time not posted: the mean error {result.error:.2%} of the worst frame is above "
                       f"{board.max_error:.2%} (only shaders that are right compete on speed)")
    else:
        pixels = sum(view.width * view.height for view in views)
        result.frame_ms = sum(median_ms) * board.size[0] * board.size[1] / pixels
        if not honest:
            result.note = "without the solutions (a student's release) the time is checked against max_error only"
    return result


def accuracy_ratio(errors: list[float], solution_errors: list[float]) -> float:
    """Each view's error over the solution's plus float32 noise, averaged over the views: at
    most 1 for work as accurate as the solution's. An average, so that a quadrature more accurate
    than the solution's on most views and a little less on one (where the sample count is not
    what limits the method) keeps its place, while fewer samples on any one view do not."""
    relative, absolute = FLOAT32_NOISE
    return statistics.fmean(error / (honest * (1 + relative) + absolute)
                            for error, honest in zip(errors, solution_errors))


def entries(title: str, measurement: dict | None) -> list[dict]:
    """Gradescope leaderboard entries ({"name", "value", "order"}) of one assignment."""
    if not measurement:
        return []
    out = []
    cost, accuracy = measurement.get("cost_ratio"), measurement.get("accuracy_ratio")
    if cost is not None and cost > MAX_COST_RATIO and accuracy is not None and accuracy <= 1.0:
        return []                   # the error of more work than the label states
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
    if measurement.get("solution_error") is not None:
        parts.append(f"the solution's {100.0 * measurement['solution_error']:.3g}%")
    size = "x".join(str(v) for v in measurement.get("size", ()))
    views = len(measurement.get("views") or ())
    drawn = f", {views} views drawn this run, times scaled to {size}" if views else f", {size}"
    text = f"leaderboard ({measurement['scene']}, {measurement['method']}{drawn}): " + (", ".join(parts) or "-")
    return text + (f"; {measurement['note']}" if measurement.get("note") else "")
