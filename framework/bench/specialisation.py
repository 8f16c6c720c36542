"""What specialising the program to the scene saves: a sky-only view, with and without it.

The unspecialised program compiles everything in (terrain shading, Mie scattering); the
specialised one leaves out the terrain when no primary ray can meet the planet (decided from
the view frustum, framework/programs.py) and the Mie term when Km = 0. The images must be
identical: the ground is opaque either way, and HAS_TERRAIN only shades the surface. The LUT
pass runs only for the LUT method; its one-off cost per atmosphere is measured here too.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..lut import OpticalDepthTables
from ..markdown_table import table
from ..programs import scene_defines
from ..renderer import Renderer
from ..scene import Method, Scene, preset
from .config import BenchPlan
from .measure import Bench
from .progress import Progress

SKY_ELEVATION_DEG = 35.0       # the view's centre; with fov 50 the lowest ray is 10 degrees up
SKY_FOV_DEG = 50.0
TABLE_SIZES = ((16, 64), (32, 128), (64, 256), (128, 512))


def sky_only_scene(mie: bool) -> Scene:
    """noon_horizon turned up to the sky (SKY_ELEVATION_DEG above the local horizontal, in the
    heading of its view): no primary ray meets the planet."""
    e = math.radians(SKY_ELEVATION_DEG)
    scene = preset("noon_horizon")
    up = np.asarray(scene.camera.position, dtype=np.float64)
    up /= np.linalg.norm(up)
    ahead = np.asarray(scene.camera.forward, dtype=np.float64)
    ahead -= np.dot(ahead, up) * up
    ahead /= np.linalg.norm(ahead)
    forward = math.sin(e) * up + math.cos(e) * ahead
    scene = scene.with_camera(forward=tuple(float(x) for x in forward), up=tuple(float(x) for x in up),
                              fov_y=SKY_FOV_DEG)
    scene = scene.with_atmosphere(mie=scene.atmosphere.mie if mie else 0.0)
    return scene


@dataclass(frozen=True)
class SpecialisationRow:
    scene: str
    method: str
    generic_defines: str
    specialised_defines: str
    generic_ms: float
    specialised_ms: float
    max_difference: float        # largest |radiance| difference between the two images

    @property
    def saving(self) -> float:
        return 1.0 - self.specialised_ms / self.generic_ms


@dataclass(frozen=True)
class Specialisation:
    size: tuple[int, int]
    rows: list[SpecialisationRow]
    table_build_ms: dict[tuple[int, int], float]
    builds_without_lut: int

    def markdown(self) -> list[str]:
        w, h = self.size
        lines = [f"Sky-only view (noon_horizon turned {SKY_ELEVATION_DEG:g} degrees up, fov "
                 f"{SKY_FOV_DEG:g}), {w}x{h}, N = M = 16: unspecialised program (every feature) "
                 f"against the one specialised to the scene. Images must be identical.", ""]
        lines += table(["scene", "method", "unspecialised", "specialised", "saving", "max difference"],
                       [[r.scene, r.method, f"{r.generic_ms:.3g} ms ({r.generic_defines})",
                         f"{r.specialised_ms:.3g} ms ({r.specialised_defines})", f"{r.saving:+.1%}",
                         f"{r.max_difference:.3g}"] for r in self.rows])
        builds = ", ".join(f"{a}x{b}: {ms:.3g} ms" for (a, b), ms in self.table_build_ms.items())
        lines += ["", f"LUT pass (once per atmosphere, LUT method only): {builds}. Tables built "
                      f"while rendering with the slow integral and the closed form: "
                      f"{self.builds_without_lut}."]
        return lines


def specialisation_steps(plan: BenchPlan) -> int:
    return 6 * 2 * (plan.warmup + plan.frames) + 6 + len(TABLE_SIZES) + 1


def _defines_label(defines: dict[str, int]) -> str:
    features = [k for k in defines if k.startswith("HAS_")]
    return "+".join(f.removeprefix("HAS_").lower() for f in features) or "sky only"


def run_specialisation(bench: Bench, plan: BenchPlan, progress: Progress) -> Specialisation:
    """Unspecialised and specialised programs timed round robin, pair by pair."""
    width, height = plan.headline_size
    generic = Renderer(bench.ctx, release=bench.renderer.release)
    generic.programs.specialise = False
    cases, jobs = [], []
    for mie in (True, False):
        scene = sky_only_scene(mie)
        label = "sky, Mie" if mie else "sky, Km = 0"
        for method in (Method("slow", 16, 16), Method("lut", 16), Method("closed", 16)):
            progress.step(f"specialisation: {label} {method.name} images")
            a = generic.render(scene, method, width, height).hdr
            b = bench.renderer.render(scene, method, width, height).hdr
            cases.append((label, scene, method, float(np.max(np.abs(a.astype(np.float64) - b)))))
            jobs += [bench.job(scene, method, width, height, generic),
                     bench.job(scene, method, width, height)]
    measured = bench.time(jobs, progress, "specialisation")
    rows = []
    for i, (label, scene, method, difference) in enumerate(cases):
        rows.append(SpecialisationRow(
            label, method.name,
            _defines_label(scene_defines(scene, method, width / height, specialise=False)),
            _defines_label(scene_defines(scene, method, width / height)),
            measured[2 * i].median_ms, measured[2 * i + 1].median_ms, difference))
    scene = preset("noon_horizon")
    warm = OpticalDepthTables(bench.ctx, bench.renderer.programs)
    warm.get(scene, (8, 8))                                  # compiles the LUT pass
    build_ms = {}
    for size in TABLE_SIZES:
        progress.step(f"specialisation: LUT pass {size[0]}x{size[1]}")
        tables = OpticalDepthTables(bench.ctx, bench.renderer.programs)
        bench.ctx.finish()
        started = time.perf_counter()
        tables.get(scene, size)
        bench.ctx.finish()
        build_ms[size] = (time.perf_counter() - started) * 1e3
    progress.step("specialisation: LUT built only for the LUT method")
    fresh = Renderer(bench.ctx, release=bench.renderer.release)
    for method in (Method("slow", 4, 4), Method("closed", 4)):
        fresh.render(scene, method, 8, 8)
    return Specialisation((width, height), rows, build_ms, fresh.tables.builds)
