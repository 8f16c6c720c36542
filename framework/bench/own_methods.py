"""Every method of the registry (framework/methods.py) on every preset, and why each one is better.

Three measures, all against the float64 reference (framework/reference.py):
- each method's mean and 99th-percentile error and frame time per preset, N = M = 16;
- the optical depth D(h, mu) of the tabulated and closed-form depths for rays that just miss
  the planet (mu within TANGENT_BAND above the tangent), per altitude: the uniform table
  interpolates across the tangent there, the horizon table does not;
- the image error at the planet's silhouette (rays whose closest approach to the ground is
  below SILHOUETTE_BAND T), from space, where the subtraction trick meets those depths.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import reference
from ..markdown_table import table
from ..methods import method_info
from ..metrics import compare, relative_error
from ..probe import Prober
from ..renderer import Renderer
from ..scene import Method, Scene, preset
from ..uniforms import scale_fit_coefficients
from .config import BenchPlan
from .measure import Bench
from .progress import Progress

TANGENT_BAND = 1e-2                  # mu - mu_horizon of the rays that just miss the planet
TANGENT_RAYS = 64                    # rays per altitude in that band
DEPTH_ALTITUDES = (0.0, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99)
SILHOUETTE_BAND = 0.1                # closest approach above the ground, fraction of T
SILHOUETTE_SCENE = "from_space"
SHADOW_FREE_SCENE = "noon_horizon"
# The depth functions compared, the file that declares each and how the probe calls it.
DEPTH_FUNCTIONS = {
    "lut": ("scattering_lut.glsl", "optical_depth_lut"),
    "lut_horizon": ("optical_depth_horizon_table.glsl", "optical_depth_horizon"),
    "closed_all": ("scattering_closed_all.glsl", "optical_depth_closed_all"),
    "closed_chapman": ("scattering_closed_chapman.glsl", "optical_depth_chapman"),
}


@dataclass(frozen=True)
class MethodRow:
    preset: str
    method: str
    label: str
    mean_relative: float
    p99_relative: float
    time_ms: float
    non_finite: int


@dataclass(frozen=True)
class MethodsReport:
    size: tuple[int, int]
    samples: int
    rows: list[MethodRow]
    depth_errors: dict[str, list[float]]        # method -> largest relative error of D per altitude
    silhouette: dict[str, float]                # method -> mean relative error in the band
    silhouette_pixels: int
    # method -> frame time (ms) with and without HAS_SHADOW, on SHADOW_FREE_SCENE
    shadow_times: dict[str, tuple[float, float]]

    def markdown(self) -> list[str]:
        w, h = self.size
        methods = list(dict.fromkeys(r.method for r in self.rows))
        presets = list(dict.fromkeys(r.preset for r in self.rows))
        cell = {(r.preset, r.method): r for r in self.rows}
        lines = [f"Every method (`atmos methods`) at N = M = {self.samples}, {w}x{h}: mean "
                 f"relative error against the float64 reference, and frame time.", ""]
        lines += table(["preset", *methods], [[p, *(
            f"{cell[p, m].mean_relative:.3%}, {cell[p, m].time_ms:.3g} ms"
            + (f" ({cell[p, m].non_finite} non-finite)" if cell[p, m].non_finite else "")
            for m in methods)] for p in presets])
        if self.depth_errors:
            names = list(self.depth_errors)
            lines += ["", f"Largest relative error of D(h, mu) for rays within {TANGENT_BAND:g} "
                          f"(in mu) above the tangent to the planet, course atmosphere, 64x256 "
                          f"tables:", ""]
            lines += table(["h", *names], [[f"{altitude:g}", *(f"{self.depth_errors[n][i]:.2e}" for n in names)]
                                           for i, altitude in enumerate(DEPTH_ALTITUDES)])
        if self.silhouette:
            lines += ["", f"Mean relative error at the planet's silhouette ({SILHOUETTE_SCENE}, "
                          f"{self.silhouette_pixels} pixels whose ray passes less than "
                          f"{SILHOUETTE_BAND:g} T above the ground): " + ", ".join(
                              f"{m} {e:.3%}" for m, e in self.silhouette.items()) + "."]
        if self.shadow_times:
            lines += ["", f"{SHADOW_FREE_SCENE}, where no point of the view can be in shadow: frame "
                          f"time looking for the shadow (HAS_SHADOW) and not (the same image): " + ", ".join(
                              f"{m} {a:.3g} ms -> {b:.3g} ms" for m, (a, b) in self.shadow_times.items())
                      + "."]
        return lines


def methods_steps(plan: BenchPlan) -> int:
    """Progress steps: an image, then the timed draws, per preset and method; two more."""
    shadow = sum(method_info(m).shadow_split for m in plan.methods)
    return (len(plan.methods_presets) * len(plan.methods) + 2 * shadow) * (1 + plan.warmup + plan.frames) + 2


def tangent_rays(scene: Scene, altitude: float, count: int = TANGENT_RAYS):
    """Points at `altitude` (fraction of T) on the y axis and unit directions whose cosine mu
    to the vertical lies in (mu_h, mu_h + TANGENT_BAND], mu_h = -sqrt(1 - (Ri / r)^2) the
    tangent to the planet: rays that just miss it."""
    ri = scene.planet.radius
    r = ri + altitude * scene.thickness
    mu_horizon = -math.sqrt(max(1.0 - (ri / r) ** 2, 0.0))
    mu = mu_horizon + TANGENT_BAND * np.linspace(1.0 / count, 1.0, count)
    directions = np.stack([np.sqrt(1.0 - mu * mu), mu, np.zeros_like(mu)], axis=-1)
    points = np.broadcast_to(np.array([0.0, r, 0.0]), directions.shape)
    return points, directions


def depth_errors(bench: Bench, scene: Scene, table_size=(64, 256),
                 methods: tuple[str, ...] = tuple(DEPTH_FUNCTIONS)) -> dict[str, list[float]]:
    """The largest relative error of D per altitude of DEPTH_ALTITUDES, per depth function of
    `methods`."""
    renderer = bench.renderer
    prober = Prober(bench.ctx, renderer.programs)
    uniforms = {"u_planet_radius": scene.planet.radius, "u_atmosphere_radius": scene.atmosphere.radius,
                "u_scale_height": scene.atmosphere.scale_height}
    errors: dict[str, list[float]] = {}
    for name, (include, function) in DEPTH_FUNCTIONS.items():
        if name not in methods:
            continue
        info = method_info(name)
        textures = {}
        if info.table_builder:
            textures["u_optical_depth_table"] = renderer.tables.get(scene, table_size, info.table_builder)
        values = dict(uniforms)
        if info.scale_fit or info.fitted_scale:
            values["u_scale_fit"] = scale_fit_coefficients(scene, Method(name))
        errors[name] = []
        for altitude in DEPTH_ALTITUDES:
            points, directions = tangent_rays(scene, altitude)
            truth = reference.optical_depth_to_top(scene, points, directions, 512)
            pad = np.zeros((len(points), 1))
            got = prober.run([include], f"result = vec4({function}(in0.xyz, in1.xyz));",
                             [np.hstack([points, pad]), np.hstack([directions, pad])],
                             values, textures)[:, 0]
            errors[name].append(float(np.max(np.abs(got / truth - 1.0))))
    return errors


def silhouette_mask(scene: Scene, width: int, height: int) -> np.ndarray:
    """Pixels whose ray passes the planet less than SILHOUETTE_BAND T above its surface."""
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    dirs = reference.camera_rays(scene.camera, width, height)
    along = dirs @ eye
    closest = np.linalg.norm(eye - along[..., None] * dirs, axis=-1)
    above = (closest - scene.planet.radius) / scene.thickness
    return (along < 0.0) & (above > 0.0) & (above < SILHOUETTE_BAND)


def run_methods(bench: Bench, plan: BenchPlan, progress: Progress) -> MethodsReport:
    width, height = plan.methods_size
    n = plan.methods_samples
    methods = [Method(name, n, n) for name in plan.methods]
    rows = []
    for name in plan.methods_presets:
        scene = preset(name)
        truth = bench.references.get(scene, width, height)
        errors = []
        for method in methods:
            frame = bench.renderer.render(scene, method, width, height)
            errors.append(compare(frame.hdr, truth, scene.exposure))
            progress.step(f"methods: {name} {method.label}")
        times = bench.time([bench.job(scene, m, width, height) for m in methods], progress, name)
        rows += [MethodRow(name, m.name, m.label, e.mean_relative, e.p99_relative, t.median_ms,
                           e.non_finite) for m, e, t in zip(methods, errors, times)]
    course = preset("noon_horizon")
    depth = depth_errors(bench, course, methods=plan.methods)
    progress.step("methods: optical depths at the tangent")
    scene = preset(SILHOUETTE_SCENE)
    mask = silhouette_mask(scene, width, height)
    silhouette = {}
    if mask.any():
        truth = bench.references.get(scene, width, height)
        for method in methods:
            if method_info(method.name).needs_table:
                hdr = bench.renderer.render(scene, method, width, height).hdr
                silhouette[method.name] = float(relative_error(hdr, truth)[mask].mean())
    progress.step("methods: silhouette")
    return MethodsReport((width, height), n, rows, depth, silhouette, int(mask.sum()),
                         shadow_times(bench, [m for m in methods if method_info(m.name).shadow_split],
                                      width, height, progress))


def shadow_times(bench: Bench, methods: list[Method], width: int, height: int,
                 progress: Progress) -> dict[str, tuple[float, float]]:
    """Frame times of the program with HAS_SHADOW (unspecialised) and without, round robin."""
    scene = preset(SHADOW_FREE_SCENE)
    generic = Renderer(bench.ctx, release=bench.renderer.release)
    generic.programs.specialise = False
    jobs = []
    for method in methods:
        for renderer in (generic, bench.renderer):
            renderer.render(scene, method, width, height)
            progress.step(f"methods: {method.label} with and without the shadow")
            jobs.append(bench.job(scene, method, width, height, renderer))
    times = bench.time(jobs, progress, "shadow")
    return {m.name: (times[2 * i].median_ms, times[2 * i + 1].median_ms) for i, m in enumerate(methods)}
