"""The fitted scale() against O'Neil's: on the optical depth, and on rendered images."""
from __future__ import annotations

from dataclasses import dataclass

from ..markdown_table import table
from ..metrics import compare
from ..scale_fit import ONEIL_COEFFICIENTS, curve_error, fit_scale
from ..scene import Method, preset
from .config import BenchPlan
from .measure import Bench
from .progress import Progress

COURSE_THICKNESS_RATIO = 0.025          # T / Ri of the course's scenes (Ri = 10, Ro = 10.25)
SAMPLES = 64                            # enough outer samples that scale() dominates the error


@dataclass(frozen=True)
class CurveRow:
    atmosphere: str
    scale_height: float
    thickness_ratio: float
    coefficients: tuple[float, ...]
    oneil_mean: float
    oneil_max: float
    fitted_mean: float
    fitted_max: float


@dataclass(frozen=True)
class ImageRow:
    atmosphere: str
    scene: str
    oneil_mean: float
    oneil_p99: float
    fitted_mean: float
    fitted_p99: float
    slow_mean: float                    # the slow integral at the same N, M = N: the floor


@dataclass(frozen=True)
class ScaleFitReport:
    curves: list[CurveRow]
    images: list[ImageRow]
    size: tuple[int, int]

    def markdown(self) -> list[str]:
        lines = ["Optical depth from sea level over 0..90 degrees, relative error against the float64 "
                 "integral (mean / max), with O'Neil's coefficients and with coefficients fitted "
                 "to the atmosphere (framework/scale_fit.py):", ""]
        lines += table(["atmosphere", "H0", "T/Ri", "fitted c0..c4", "O'Neil mean / max", "fitted mean / max"],
                       [[c.atmosphere, f"{c.scale_height:.4g}", f"{c.thickness_ratio:.4g}",
                         ", ".join(f"{v:.4g}" for v in c.coefficients), f"{c.oneil_mean:.2%} / {c.oneil_max:.1%}",
                         f"{c.fitted_mean:.2%} / {c.fitted_max:.1%}"] for c in self.curves])
        w, h = self.size
        lines += ["", f"Rendered images, closed form at N = {SAMPLES}, {w}x{h}, mean / p99 relative "
                      f"error against the float64 reference (slow integral at N = M = {SAMPLES} "
                      f"for the floor):", ""]
        lines += table(["atmosphere", "scene", "O'Neil", "fitted", "slow"],
                       [[r.atmosphere, r.scene, f"{r.oneil_mean:.2%} / {r.oneil_p99:.1%}",
                         f"{r.fitted_mean:.2%} / {r.fitted_p99:.1%}", f"{r.slow_mean:.3%}"] for r in self.images])
        return lines


def _cases(plan: BenchPlan):
    """(atmosphere label, H0, T/Ri, scenes): the course's shell at each H0, then the real Earth."""
    for h0 in plan.scale_fit_heights:
        scenes = [(name, preset(name).with_atmosphere(scale_height=h0)) for name in plan.scale_fit_scenes]
        yield f"H0 = {h0:g}", h0, COURSE_THICKNESS_RATIO, scenes
    earth = preset("real_earth")
    yield ("real Earth", earth.atmosphere.scale_height, earth.thickness / earth.planet.radius,
           [("real_earth", earth)])


def scale_fit_steps(plan: BenchPlan) -> int:
    return len(plan.scale_fit_heights) * len(plan.scale_fit_scenes) + 1


def run_scale_fit(bench: Bench, plan: BenchPlan, progress: Progress) -> ScaleFitReport:
    width, height = plan.scale_fit_size
    curves, images = [], []
    for label, h0, ratio, scenes in _cases(plan):
        fitted = fit_scale(h0, ratio)
        oneil, mine = curve_error(ONEIL_COEFFICIENTS, h0, ratio), curve_error(fitted, h0, ratio)
        curves.append(CurveRow(label, h0, ratio, fitted, oneil.mean_relative, oneil.max_relative,
                               mine.mean_relative, mine.max_relative))
        for name, scene in scenes:
            progress.step(f"scale fit: {label} {name}")
            truth = bench.references.get(scene, width, height)
            errors = [compare(bench.renderer.render(scene, method, width, height).hdr, truth,
                              scene.exposure)
                      for method in (Method("closed", SAMPLES), Method("closed", SAMPLES, scale_fit="fitted"),
                                     Method("slow", SAMPLES, SAMPLES))]
            images.append(ImageRow(label, name, errors[0].mean_relative, errors[0].p99_relative,
                                   errors[1].mean_relative, errors[1].p99_relative,
                                   errors[2].mean_relative))
    return ScaleFitReport(curves, images, (width, height))
