"""Where each closed form can be trusted (O'Neil's, and the framework's closed forms for every
ray where this copy has them): its error over camera altitude and view angle.

The camera stands on the planet's axis at altitude h (fraction of T; above 1 it is in space)
and looks along a vertical fan of rays from straight down to straight up (three cameras of
60 degrees each, one pixel wide). Each ray's radiance is compared with the float64 reference;
the slow integral at the same sample count is measured on the same rays as a control. Two
suns: high (45 degrees, to the side of the fan) and low (5 degrees, ahead).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import reference
from ..markdown_table import table
from ..methods import names as method_names
from ..metrics import relative_error
from ..scene import Method, Scene, preset, sun_direction
from .config import BenchPlan
from .measure import Bench
from .progress import Progress

THRESHOLD = 0.05
COURSE_THICKNESS_RATIO = 0.025       # T / Ri of the scenes mapped (Ri = 10, Ro = 10.25)
CAMERA_ELEVATIONS_DEG = (-60.0, 0.0, 60.0)
CAMERA_FOV_DEG = 60.0
SUNS = {"sun 45 deg, to the side": (45.0, 90.0), "sun 5 deg, ahead": (5.0, 0.0)}
# The closed forms mapped, with what each is (O'Neil's first; the others where the registry has them).
CLOSED_FORMS = {"closed": "O'Neil's scale()", "closed_all": "fitted scale() and the Chapman identity",
                "closed_chapman": "the Chapman function"}


def closed_forms(release: bool = False) -> list[str]:
    """The closed forms this copy has (a student `release` has no staff-only one)."""
    return [name for name in CLOSED_FORMS if name in method_names(release)]


@dataclass(frozen=True)
class ValidityMap:
    altitudes: list[float]                 # fraction of T
    elevations: np.ndarray                 # view elevation of each column, degrees, ascending
    errors: dict[str, dict[str, np.ndarray]]   # method -> sun label -> (altitudes, elevations) error
    slow_max: dict[str, float]             # sun label -> the slow integral's largest error
    samples: int

    @property
    def suns(self) -> list[str]:
        return list(next(iter(self.errors.values())))

    def horizon_dip(self, h: float) -> float:
        """Degrees below the local horizontal at which the planet's silhouette lies, seen
        from altitude h (course proportions, T / Ri = 0.025)."""
        return math.degrees(math.acos(1.0 / (1.0 + COURSE_THICKNESS_RATIO * h))) if h > 0 else 0.0

    def failing_band(self, method: str, sun: str, i: int) -> tuple[float, float] | None:
        """The lowest and highest view elevation (degrees) of the rays at or over THRESHOLD."""
        bad = self.elevations[self.errors[method][sun][i] >= THRESHOLD]
        return (float(bad.min()), float(bad.max())) if len(bad) else None

    def markdown(self) -> list[str]:
        suns = self.suns
        lines = [f"Each closed form (N = {self.samples}) against the float64 reference, per camera altitude "
                 f"h (fraction of T): the view elevations (degrees above the local horizontal, "
                 f"{len(self.elevations)} rays from -90 to +90) where the relative error of the radiance "
                 f"(mean of R, G, B) reaches {THRESHOLD:.0%}, beside the elevation of the planet's "
                 f"silhouette, and the largest error."]
        for method, grids in self.errors.items():
            lines += ["", f"`{method}` ({CLOSED_FORMS[method]}):", ""]
            header = ["h", "silhouette", *(c for s in suns for c in (f"{s}: {THRESHOLD:.0%} or more", "worst"))]
            rows = []
            for i, h in enumerate(self.altitudes):
                cells = [f"{h:g}", f"{0.0 - self.horizon_dip(h):+.1f}" if h > 0 else "0.0"]
                for s in suns:
                    band = self.failing_band(method, s, i)
                    cells.append("none" if band is None else f"{band[0]:+.1f} .. {band[1]:+.1f}")
                    worst = int(np.argmax(grids[s][i]))
                    cells.append(f"{grids[s][i][worst]:.1%} at {self.elevations[worst]:+.1f}")
                rows.append(cells)
            lines += table(header, rows)
        control = ", ".join(f"{s}: {v:.2%}" for s, v in self.slow_max.items())
        lines += ["", f"Control: the slow integral at N = M = {self.samples} on the same rays has a "
                      f"largest error of {control}."]
        return lines

    def csv_rows(self):
        for method, grids in self.errors.items():
            for sun, grid in grids.items():
                for h, row in zip(self.altitudes, grid):
                    for elevation, error in zip(self.elevations, row):
                        yield {"method": method, "sun": sun, "altitude": h,
                               "view_elevation_deg": float(elevation), "relative_error": float(error)}


def validity_steps(plan: BenchPlan) -> int:
    return len(SUNS) * len(plan.validity_altitudes)


def _fan(scene: Scene, h: float) -> list[Scene]:
    radius = scene.planet.radius + h * scene.thickness
    cameras = []
    for elevation in CAMERA_ELEVATIONS_DEG:
        e = np.radians(elevation)
        cameras.append(scene.with_camera(position=(0.0, radius, 0.0),
                                         forward=(0.0, float(np.sin(e)), -float(np.cos(e))),
                                         up=(0.0, 1.0, 0.0), fov_y=CAMERA_FOV_DEG))
    return cameras


def run_validity(bench: Bench, plan: BenchPlan, progress: Progress) -> ValidityMap:
    rows, samples = plan.validity_rows, plan.validity_samples
    closed = [Method(name, samples) for name in closed_forms(plan.release)]
    slow = Method("slow", samples, samples)
    base = preset("noon_horizon")
    elevations = np.concatenate([
        np.degrees(np.arcsin(reference.camera_rays(camera.camera, 1, rows)[::-1, 0, 1]))
        for camera in _fan(base, 0.5)])
    order = np.argsort(elevations, kind="stable")
    errors = {m.name: {} for m in closed}
    slow_max = {}
    for label, (sun_elevation, sun_azimuth) in SUNS.items():
        scene = base.with_sun(sun_direction(sun_elevation, sun_azimuth))
        grids = {m.name: [] for m in closed}
        worst = 0.0
        for h in plan.validity_altitudes:
            progress.step(f"validity: {label}, h = {h:g}")
            row_errors = {m.name: [] for m in closed + [slow]}
            for camera in _fan(scene, h):
                truth = reference.render(camera, 1, rows)[::-1, 0]
                for method in closed + [slow]:
                    image = bench.renderer.render(camera, method, 1, rows).hdr[::-1, 0]
                    row_errors[method.name].append(relative_error(image, truth).mean(axis=-1))
            for m in closed:
                grids[m.name].append(np.concatenate(row_errors[m.name])[order])
            worst = max(worst, float(np.concatenate(row_errors[slow.name]).max()))
        for name, grid in grids.items():
            errors[name][label] = np.array(grid)
        slow_max[label] = worst
    return ValidityMap(list(plan.validity_altitudes), elevations[order], errors, slow_max, samples)
