"""The precomputed single-scattering table (Bruneton and Neyret 2008, parameterised as in
Bruneton's 2017 reimplementation): built on the GPU once per atmosphere, then reused.

The table is J(r, mu, mu_s, nu), the in-scattering integral without its phase factor, per
colour channel (framework/shaders/precomputed_table.glsl). Each texel is the ray march of
assignment 5 (optical depths from the D(h, mu) table, bound before the build)
for the texel's ray, so the planet's shadow is inside the table. It is rendered
into a 2D atlas (the build pass cannot draw into the layers of a 3D texture here), read back
and uploaded as a 3D texture whose trilinear filtering interpolates r, mu and mu_s.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import moderngl
import numpy as np

from .programs import ProgramCache
from .scene import Method, SceneError, Scene
from .uniforms import set_uniforms


@dataclass(frozen=True)
class TableSize:
    """Texels along each of the table's four coordinates."""
    # Bruneton's 2017 texel count (32 x 128 x 32 x 8), with texels moved from mu to mu_s,
    # where the planet's shadow makes the table steep (README, "After O'Neil").
    r: int = 32
    mu: int = 64            # even: one half for rays that meet the ground, one for the others
    mu_s: int = 64
    nu: int = 8

    def __post_init__(self):
        for name in ("r", "mu", "mu_s", "nu"):
            value = getattr(self, name)
            if not (isinstance(value, int) and 2 <= value <= 1024):
                raise SceneError(f"precomputed table: {name} size must be an integer in 2..1024, got {value!r}")
        if self.mu % 2 or self.mu < 4:
            raise SceneError(f"precomputed table: mu size must be even and at least 4, got {self.mu!r}")

    @property
    def atlas(self) -> tuple[int, int]:
        """The build pass's 2D atlas: (nu * mu_s, mu * r) texels."""
        return self.nu * self.mu_s, self.mu * self.r

    @property
    def texels(self) -> int:
        return self.r * self.mu * self.mu_s * self.nu

    def __str__(self) -> str:
        return f"{self.r}x{self.mu}x{self.mu_s}x{self.nu}"


DEFAULT_TABLE = TableSize()


BUILD_SAMPLES = 64      # samples of the LUT's march along each table ray


def smallest_sun_cosine(planet_radius: float, atmosphere_radius: float) -> float:
    """The smallest mu_s at which any sample of a ray can still be sunlit.

    A sample at radius r' sees the sun only while its sun zenith angle is below
    90 deg + acos(Ri / r') <= 90 deg + acos(Ri / Ro); along a ray inside the atmosphere the
    local vertical turns by at most 2 acos(Ri / Ro) (a chord of the shell that grazes the
    ground), and the sun's zenith angle by no more than that. So a ray that starts with the
    sun's zenith angle past 90 deg + 3 acos(Ri / Ro) is dark all along."""
    angle = 0.5 * math.pi + 3.0 * math.acos(planet_radius / atmosphere_radius)
    return math.cos(min(angle, math.pi))


def table_uniforms(scene: Scene, size: TableSize) -> dict[str, object]:
    """The uniforms precomputed_table.glsl reads, for the build and for the lookups."""
    return {"u_table_r_size": size.r, "u_table_mu_size": size.mu, "u_table_mu_s_size": size.mu_s,
            "u_table_nu_size": size.nu,
            "u_mu_s_min": smallest_sun_cosine(scene.planet.radius, scene.atmosphere.radius)}


SCATTERING_TABLE_UNIT = 1      # texture unit of the table (the optical-depth table is unit 0)


class ScatteringTables:
    """J tables as 3D float textures, keyed by the atmosphere, the planet, the size and the
    build's sample count and the optical-depth table it reads. `size` and `build_samples` are
    what bind() uses (the bench varies them)."""

    def __init__(self, ctx: moderngl.Context, programs: ProgramCache, optical_depth_unit: int):
        self.ctx = ctx
        self.programs = programs
        self.optical_depth_unit = optical_depth_unit
        self.size = DEFAULT_TABLE
        self.build_samples = BUILD_SAMPLES
        self._tables: dict[tuple, tuple[moderngl.Texture3D, float]] = {}
        self.builds = 0                  # how many tables were built (the cache is tested on it)
        self.last_build_s = math.nan     # wall-clock seconds (to glFinish) that the table get()
                                         # returned last took to build

    def bind(self, program: moderngl.Program, scene: Scene, method: Method) -> None:
        """The precomputed method's pre-pass: the scene's table (built on first use), bound."""
        self.get(scene, method.table_size, self.size, self.build_samples).use(SCATTERING_TABLE_UNIT)
        set_uniforms(program, {"u_scattering_table": SCATTERING_TABLE_UNIT,
                               **table_uniforms(scene, self.size)})

    def get(self, scene: Scene, optical_depth_size: tuple[int, int], size: TableSize = DEFAULT_TABLE,
            build_samples: int = BUILD_SAMPLES) -> moderngl.Texture3D:
        """The table for the scene's atmosphere, built with the optical-depth table of
        `optical_depth_size` bound at optical_depth_unit (Renderer.bind_table binds it first)."""
        defines = {"HAS_MIE": 1} if scene.atmosphere.mie > 0.0 else {}
        program = self.programs.get("precomputed_build.frag", defines)
        key = (scene.planet.radius, dataclasses.astuple(scene.atmosphere), tuple(optical_depth_size),
               size, build_samples, program.glo)
        if key not in self._tables:
            started = time.perf_counter()
            table = self._build(program, scene, size, build_samples)
            self._tables[key] = (table, time.perf_counter() - started)
        table, self.last_build_s = self._tables[key]
        return table

    def _build(self, program: moderngl.Program, scene: Scene, size: TableSize,
               build_samples: int) -> moderngl.Texture3D:
        a = scene.atmosphere
        largest = int(self.ctx.info["GL_MAX_TEXTURE_SIZE"])
        if max(size.atlas) > largest:
            raise SceneError(f"precomputed table: {size} needs a {size.atlas[0]}x{size.atlas[1]} atlas; "
                             f"this driver's textures stop at {largest} texels a side")
        atlas = self.ctx.texture(size.atlas, 4, dtype="f4")
        framebuffer = self.ctx.framebuffer(color_attachments=[atlas])
        set_uniforms(program, {
            "u_optical_depth_table": self.optical_depth_unit,
            "u_planet_radius": scene.planet.radius, "u_atmosphere_radius": a.radius,
            "u_scale_height": a.scale_height, "u_wavelength": a.wavelengths,
            "u_rayleigh": a.rayleigh, "u_mie": a.mie, "u_mie_g": a.mie_g,
            "u_sun_intensity": a.sun_intensity,
            "u_build_samples": build_samples,
            **table_uniforms(scene, size),
        })
        framebuffer.use()
        vao = self.ctx.vertex_array(program, [])
        vao.render(moderngl.TRIANGLES, vertices=3)
        data = np.frombuffer(framebuffer.read(components=4, dtype="f4"), dtype=np.float32)
        vao.release()
        framebuffer.release()
        atlas.release()
        table = self.ctx.texture3d((size.nu * size.mu_s, size.mu, size.r), 4, data.tobytes(), dtype="f4")
        table.filter = (moderngl.LINEAR, moderngl.LINEAR)
        table.repeat_x = table.repeat_y = table.repeat_z = False
        self.ctx.finish()
        self.builds += 1
        return table
