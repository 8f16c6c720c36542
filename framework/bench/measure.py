"""One measured configuration: a scene, a method, an image size; its time and its error."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..measurement import Measurement
from ..methods import method_info
from ..metrics import ImageError
from ..scene import Method, Scene
from .config import curve_of
from .timing import FrameTimes


@dataclass(frozen=True)
class Row:
    """A line of the benchmark's CSV."""
    preset: str
    curve: str                   # slow | lut | closed | closed-fitted | a framework method
    label: str
    view_samples: int            # N
    light_samples: int           # M (slow only; empty otherwise in the CSV)
    table: str                   # optical-depth table texels, e.g. 64x256 (methods with one)
    width: int
    height: int
    time_ms: float               # median frame time
    time_min_ms: float
    time_max_ms: float
    query_ms: float              # median timer query
    wall_ms: float               # median wall clock to glFinish
    clock: str                   # which of the two time_ms is
    mean_relative: float         # over the displayed pixels (framework/metrics.py)
    p99_relative: float          # over the displayed pixels
    max_display_levels: int
    non_finite: int
    mean_all_pixels: float       # over every pixel, black space counted exact

    def as_csv(self) -> dict[str, object]:
        values = dataclasses.asdict(self)
        if not method_info(self.label.split(" ")[0]).light_samples:     # the label starts with the method
            values["light_samples"] = ""
        return values


CSV_FIELDS = [f.name for f in dataclasses.fields(Row)]


class Bench(Measurement):
    """A benchmark run's measurements (framework/measurement.py), and its rows."""

    def measure(self, preset_name: str, scene: Scene, methods: list[Method], width: int,
                height: int, progress=None) -> list[Row]:
        """Errors, then frame times (round robin), of the methods on one scene."""
        errors = []
        for method in methods:
            errors.append(self.error(scene, method, width, height))
            if progress:
                progress.step(f"{preset_name} error {method.label}")
        times = self.time([self.job(scene, m, width, height) for m in methods], progress, preset_name)
        return [row(preset_name, m, width, height, t, e) for m, t, e in zip(methods, times, errors)]


def row(preset_name: str, method: Method, width: int, height: int, times: FrameTimes,
        error: ImageError) -> Row:
    return Row(preset_name, curve_of(method), method.label, method.view_samples,
               method.light_samples, f"{method.table_size[0]}x{method.table_size[1]}"
               if method_info(method.name).needs_table else "", width, height,
               times.median_ms, times.min_ms, times.max_ms, times.query_ms, times.wall_ms,
               times.clock, error.mean_relative, error.p99_relative,
               error.max_display_levels, error.non_finite, error.mean_all_pixels)
