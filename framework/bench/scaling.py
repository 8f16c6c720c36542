"""How the cost grows with the work: time against image size and against sample counts.

Expected: every method costs ~ pixels; per pixel the slow integral costs ~ N M (N outer
samples, each with M inner samples towards the sun and M back to the camera), the LUT and
the closed form ~ N. The growth exponent k of time ~ work^k is fitted on the logarithms
over the largest three work values (small frames carry a fixed cost per draw), and an affine
fit time = a + b work over all of them gives that fixed cost a.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..markdown_table import table
from ..scene import Method, preset
from .analysis import affine_fit, growth_exponent
from .config import BenchPlan
from .measure import Bench
from .progress import Progress

SCENE = "noon_horizon"
SAMPLES = 16
SLOW_SQUARE_LIMIT = 64 * 64      # the slow integral's N = M series stops there (seconds a frame)


@dataclass(frozen=True)
class Series:
    label: str                  # e.g. "slow N=M=16, image size"
    axis: str                   # what grows: "pixels", "N", "M", "N*M"
    expected: float             # the exponent the model predicts
    work: list[float]
    times: list[float]          # median frame time, ms
    queries: list[float]        # median timer query, ms

    @property
    def exponent(self) -> float:
        return growth_exponent(self.work[-3:], self.times[-3:])

    @property
    def query_exponent(self) -> float:
        return growth_exponent(self.work[-3:], self.queries[-3:])

    @property
    def fixed_ms(self) -> float:
        return affine_fit(self.work, self.times)[0]


def _size_series(plan: BenchPlan):
    for method in (Method("slow", SAMPLES, SAMPLES), Method("lut", SAMPLES), Method("closed", SAMPLES)):
        yield f"{method.label}, image size", "pixels", 1.0, [(method, size) for size in plan.scaling_sizes]


def _sample_series(plan: BenchPlan):
    views = plan.scaling_views
    size = plan.size
    yield "slow M=16, N grows", "N", 1.0, [(Method("slow", n, SAMPLES), size) for n in views]
    yield "slow N=16, M grows", "M", 1.0, [(Method("slow", SAMPLES, m), size) for m in views]
    yield "slow N=M grows", "N*M", 1.0, [(Method("slow", n, n), size) for n in views
                                         if n * n <= SLOW_SQUARE_LIMIT]
    yield "lut, N grows", "N", 1.0, [(Method("lut", n), size) for n in views]
    yield "closed, N grows", "N", 1.0, [(Method("closed", n), size) for n in views]


def _series(plan: BenchPlan):
    return [*_size_series(plan), *_sample_series(plan)]


def scaling_steps(plan: BenchPlan) -> int:
    return sum(len(points) for *_, points in _series(plan)) * (plan.warmup + plan.frames)


def _work(axis: str, method: Method, size: tuple[int, int]) -> float:
    return {"pixels": size[0] * size[1], "N": method.view_samples, "M": method.light_samples,
            "N*M": method.view_samples * method.light_samples}[axis]


def run_scaling(bench: Bench, plan: BenchPlan, progress: Progress) -> list[Series]:
    """Every point of every series timed round robin."""
    scene = preset(SCENE)
    series = _series(plan)
    jobs = [bench.job(scene, method, *size) for *_, points in series for method, size in points]
    measured = iter(bench.time(jobs, progress, "scaling"))
    result = []
    for label, axis, expected, points in series:
        times = [next(measured) for _ in points]
        result.append(Series(label, axis, expected, [_work(axis, m, size) for m, size in points],
                             [t.median_ms for t in times], [t.query_ms for t in times]))
    return result


def scaling_markdown(series: list[Series], plan: BenchPlan) -> list[str]:
    w, h = plan.size
    lines = [f"Growth of the frame time with the work ({SCENE}; image-size series at N = M = "
             f"{SAMPLES}, sample series at {w}x{h}). k: fitted exponent of time ~ work^k over the "
             f"largest three points (expected 1 in every row: pixels, N, M or N*M); fixed: the "
             f"per-frame cost a of the affine fit time = a + b work; query k: the same exponent "
             f"from the timer query alone (on llvmpipe only draws after a switch of framebuffer, "
             f"as in the image-size series, get a query of the whole frame: framework/bench/timing.py).", ""]
    return lines + table(["series", "work", "times (ms)", "k", "fixed (ms)", "query k"],
                         [[s.label, f"{s.axis} = " + ", ".join(f"{v:g}" for v in s.work),
                           ", ".join(f"{v:.3g}" for v in s.times), f"{s.exponent:.2f}", f"{s.fixed_ms:.2f}",
                           f"{s.query_exponent:.2f}"] for s in series])
